/* Status codes and version: the contract every other module relies on. */
#include "racs_test.h"
#include "racs/racs.h"

#include <stdio.h>
#include <string.h>

START_TEST(test_version_matches_header)
{
    ck_assert_int_eq(racs_version_number(), RACS_VERSION_NUMBER);
    ck_assert_str_eq(racs_version_string(), RACS_VERSION_STRING);
    char buf[32];
    snprintf(buf, sizeof buf, "%d.%d.%d", RACS_VERSION_MAJOR, RACS_VERSION_MINOR, RACS_VERSION_PATCH);
    ck_assert_str_eq(buf, RACS_VERSION_STRING);
}
END_TEST

START_TEST(test_every_status_has_distinct_text)
{
    ck_assert_str_eq(racs_strerror(RACS_OK), "success");
    for (int a = RACS_STATUS_MIN_; a <= 0; a++) {
        ck_assert_str_ne(racs_strerror(a), "unknown error");
        ck_assert_str_ne(racs_status_name(a), "RACS_UNKNOWN");
        for (int b = RACS_STATUS_MIN_; b < a; b++) {
            ck_assert_str_ne(racs_strerror(a), racs_strerror(b));
            ck_assert_str_ne(racs_status_name(a), racs_status_name(b));
        }
    }
}
END_TEST

START_TEST(test_unknown_status)
{
    ck_assert_str_eq(racs_strerror(RACS_STATUS_MIN_ - 1), "unknown error");
    ck_assert_str_eq(racs_strerror(7), "unknown error");
    ck_assert_str_eq(racs_status_name(-1000), "RACS_UNKNOWN");
}
END_TEST

int main(void)
{
    Suite *s = suite_create("common");
    TCase *tc = tcase_create("core");
    tcase_add_test(tc, test_version_matches_header);
    tcase_add_test(tc, test_every_status_has_distinct_text);
    tcase_add_test(tc, test_unknown_status);
    suite_add_tcase(s, tc);
    return racs_test_run(s);
}
