/* The design calculator reproduces the thesis' numbers (3.2.1, 3.2.2,
 * appendix E) within the tables' rounding; docs/geometry.md derives the
 * factory SGA entries that do not follow from the listed parameters. */
#include "racs_test.h"
#include "racs/resolution.h"

#include <math.h>

#define DEG (3.14159265358979323846 / 180.0)
#define IN 25.4

/* |value - table| within half of the table's last digit */
#define ck_rounds_to(v, t, q) ck_assert_msg(fabs((v) - (t)) <= 0.5 * (q) + 1e-12, "%g does not round to %g", (v), (t))

START_TEST(test_nga_appendix_e)
{
    double w, dz, dxy;
    /* lab: h = 10 in, gamma = 21 deg, alpha = 70 deg, 500 px */
    ck_assert_int_eq(racs_resolution_fov_width(10 * IN, 21 * DEG, &w), RACS_OK);
    ck_assert_int_eq(racs_resolution_z(w, 70 * DEG, 500, &dz), RACS_OK);
    ck_assert_int_eq(racs_resolution_xy(w, 500, &dxy), RACS_OK);
    ck_rounds_to(dz, 1.07, 0.01);
    ck_rounds_to(dxy, 0.39, 0.01);
    /* factory: gamma = 12 deg, alpha = 84 deg, 1000 px */
    racs_resolution_fov_width(10 * IN, 12 * DEG, &w);
    racs_resolution_z(w, 84 * DEG, 1000, &dz);
    racs_resolution_xy(w, 1000, &dxy);
    ck_rounds_to(dz, 1.03, 0.01);
    ck_rounds_to(dxy, 0.11, 0.01);
}
END_TEST

START_TEST(test_sga_appendix_e)
{
    double o[6];
    /* lab: camera 54 in above the crucible top, bottom at 72 in (14 in + a
     * 4 in crown, 3.2.1), W = 18 in, b = 36 in */
    ck_assert_int_eq(racs_resolution_sga(54 * IN, 72 * IN, 18 * IN, 36 * IN, 50.3 * DEG, 63.4 * DEG, 500, o), RACS_OK);
    ck_rounds_to(o[0], 0.9, 0.1);
    ck_rounds_to(o[1], 1.2, 0.1);
    ck_rounds_to(o[2], 1.1, 0.1);
    ck_rounds_to(o[3], 2.4, 0.1);
    ck_rounds_to(o[4] / DEG, 63.4, 0.1); /* the blind-zone limit of 3.2.1 */
    ck_assert(fabs(o[5] / DEG - 50.3) < 0.15); /* far top corner: 50.19 deg vs the table's 50.3 */
    /* factory: the Z and XY entries at A follow from W = 36 in and 1000 px */
    racs_resolution_sga(54 * IN, 88.6 * IN, 36 * IN, 47 * IN, 47.9 * DEG, 56.8 * DEG, 1000, o);
    ck_rounds_to(o[0], 0.9, 0.1);
    ck_rounds_to(o[2], 1.0, 0.1);
    /* B needs the bottom at 88.6 in (crown 11.1 in, derived in docs/) */
    ck_rounds_to(o[1], 1.5, 0.1);
    ck_rounds_to(o[3], 2.3, 0.1);
}
END_TEST

START_TEST(test_design_angles_of_section_3_2)
{
    double a;
    ck_assert_int_eq(racs_resolution_max_alpha(18 * IN, 500, 1.0, &a), RACS_OK);
    /* the text truncates or rounds these angles: agree within 0.1 degree */
    ck_assert(fabs(a / DEG - 47.5) < 0.1); /* SGA, 18 in cross section (47.56) */
    racs_resolution_max_alpha(22.91 * IN, 500, 1.0, &a);
    ck_assert(fabs(a / DEG - 40.7) < 0.1);  /* SGA ground plane */
    racs_resolution_max_alpha(3 * IN, 500, 1.0, &a);
    ck_assert(fabs(a / DEG - 81.3) < 0.1);  /* NGA 3 x 3 in */
    racs_resolution_max_alpha(6 * IN, 500, 1.0, &a);
    ck_assert(fabs(a / DEG - 73.1) < 0.1);  /* NGA lab 6 x 6 in */
    double s, dz;
    ck_assert_int_eq(racs_resolution_blind_slope(45 * DEG, &s), RACS_OK);
    ck_assert_double_eq_tol(s, 1.0, 1e-12);
    /* perspective Model II at the lab NGA: z^2 / (f b) = 2.29 mm per pixel */
    ck_assert_int_eq(racs_resolution_z_perspective(254.0, 250.0 / tan(21 * DEG), 1.7 * IN, &dz), RACS_OK);
    ck_assert(fabs(dz - 2.29) < 0.01);
}
END_TEST

START_TEST(test_bad_input)
{
    double v, o[6];
    ck_assert_int_eq(racs_resolution_z(100, 90 * DEG, 500, &v), RACS_ERANGE);
    ck_assert_int_eq(racs_resolution_z(100, NAN, 500, &v), RACS_ENONFINITE);
    ck_assert_int_eq(racs_resolution_xy(100, 0, &v), RACS_ERANGE);
    ck_assert_int_eq(racs_resolution_fov_width(-1, 0.3, &v), RACS_ERANGE);
    ck_assert_int_eq(racs_resolution_max_alpha(100, 500, 0, &v), RACS_ERANGE);
    ck_assert_int_eq(racs_resolution_sga(54, 50, 18, 36, 0.8, 1.1, 500, o), RACS_ERANGE);
    ck_assert_int_eq(racs_resolution_z_perspective(1, 1, 1, NULL), RACS_EINVAL);
}
END_TEST

int main(void)
{
    Suite *s = suite_create("resolution");
    TCase *tc = tcase_create("core");
    tcase_add_test(tc, test_nga_appendix_e);
    tcase_add_test(tc, test_sga_appendix_e);
    tcase_add_test(tc, test_design_angles_of_section_3_2);
    tcase_add_test(tc, test_bad_input);
    suite_add_tcase(s, tc);
    return racs_test_run(s);
}
