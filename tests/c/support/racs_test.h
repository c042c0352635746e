/*
 * racs_test.h - small helpers shared by the Check suites.
 */
#ifndef RACS_TEST_H
#define RACS_TEST_H

#include <check.h>
#include <stdlib.h>

/* Run one suite with CK_NORMAL output and return the process exit code. */
static inline int racs_test_run(Suite *s)
{
    SRunner *sr = srunner_create(s);
    srunner_run_all(sr, CK_NORMAL);
    int failed = srunner_ntests_failed(sr);
    srunner_free(sr);
    return failed == 0 ? EXIT_SUCCESS : EXIT_FAILURE;
}

/* The fast packer search and brute force chose the same placement (two
 * racs_pack_result values): same orientation, same cell, same cost. A macro so
 * a failure names the caller's line. */
#define ck_assert_same_placement(a, b)                         \
    do {                                                      \
        ck_assert_int_eq((a).orientation, (b).orientation);   \
        ck_assert_int_eq((a).cell_x, (b).cell_x);             \
        ck_assert_int_eq((a).cell_y, (b).cell_y);             \
        ck_assert((a).cost == (b).cost);                      \
    } while (0)

/* ck_assert_msg for loops over many cells: fails the same way (the message
 * and the caller's line), but a passed check records nothing. Check writes
 * the location of every passed ck_assert* to its message file, one write(2)
 * each, which over millions of cells costs more than the code under test. */
#define ck_require_msg(expr, ...)                               \
    do {                                                        \
        if (!(expr)) _ck_assert_failed(__FILE__, __LINE__, "Assertion '" #expr "' failed", __VA_ARGS__); \
    } while (0)

/* Path of a file under ../shared relative to the project root, or NULL with a
 * clear message on stderr when the shared data folder is absent. The buffer is
 * the caller's. */
const char *racs_test_shared_path(const char *rel, char *buf, size_t size);

/* A scratch folder /tmp/racs_TAG_PID for the calling test process (make it
 * in a fixture's setup, remove it in its teardown), and PATH inside it; the
 * path buffers rotate through four, so up to four paths stay valid at once. */
void racs_test_tmp_dir_make(const char *tag);
void racs_test_tmp_dir_remove(void);
const char *racs_test_tmp(const char *name);

#endif
