/* Height grids: binning, resampling, patching, blind-spot fills (4.4),
 * nugget selection (3.4.1), crucible ring circle fit (5.2). */
#include "racs_test.h"
#include "racs/grid.h"

#include <math.h>
#include <stdlib.h>

#define DEG (3.14159265358979323846 / 180.0)

START_TEST(test_from_points_modes_and_unknown)
{
    double pts[] = {0.1, 0.2, 5.0, -0.3, 0.4, 7.0, 2.0, 1.0, 3.0, NAN, 0, 0, 100, 100, 1, 0.0, 0.0, NAN};
    double z[3 * 2];
    uint32_t cnt[6];
    long used = racs_grid_from_points(pts, 3, 6, 3, 2, 0.0, 0.0, 1.0, RACS_GRID_MAX, z, cnt);
    ck_assert_int_eq(used, 3);
    ck_assert_double_eq(z[0], 7.0);
    ck_assert_int_eq(cnt[0], 2);
    ck_assert_double_eq(z[1 * 3 + 2], 3.0);
    ck_assert(isnan(z[1]) && isnan(z[3]));
    racs_grid_from_points(pts, 3, 6, 3, 2, 0.0, 0.0, 1.0, RACS_GRID_MIN, z, NULL);
    ck_assert_double_eq(z[0], 5.0);
    racs_grid_from_points(pts, 3, 6, 3, 2, 0.0, 0.0, 1.0, RACS_GRID_MEAN, z, cnt);
    ck_assert_double_eq(z[0], 6.0);
    ck_assert_int_eq(racs_grid_from_points(pts, 3, 6, 3, 2, 0, 0, 1.0, RACS_GRID_MEAN, z, NULL), RACS_EINVAL);
    ck_assert_int_eq(racs_grid_from_points(pts, 3, 6, 3, 2, 0, 0, 0.0, RACS_GRID_MAX, z, NULL), RACS_ERANGE);
    ck_assert_int_eq(racs_grid_from_points(pts, 3, 6, 0, 2, 0, 0, 1.0, RACS_GRID_MAX, z, NULL), RACS_ESIZE);
    ck_assert_int_eq(racs_grid_count_known(z, 3, 2), 2);
}
END_TEST

START_TEST(test_resample_bilinear_plane_is_exact)
{
    /* a plane z = 0.3 x - 0.2 y + 4 sampled at 3 mm is resampled to 1 mm exactly */
    enum { SN = 20, DN = 55 };
    double src[SN * SN], dst[DN * DN];
    for (int j = 0; j < SN; j++)
        for (int i = 0; i < SN; i++) src[j * SN + i] = 0.3 * (3.0 * i) - 0.2 * (3.0 * j) + 4;
    long k = racs_grid_resample(src, SN, SN, 0, 0, 3.0, dst, DN, DN, 1.0, 1.0, 1.0);
    ck_assert_int_eq(k, DN * DN);
    for (int j = 0; j < DN; j++)
        for (int i = 0; i < DN; i++)
            ck_assert_double_eq_tol(dst[j * DN + i], 0.3 * (1.0 + i) - 0.2 * (1.0 + j) + 4, 1e-12);
    /* unknown source cells: neighbours renormalise, far cells become unknown */
    for (int i = 0; i < SN * SN; i++)
        if (i % SN > 10) src[i] = NAN;
    k = racs_grid_resample(src, SN, SN, 0, 0, 3.0, dst, DN, DN, 1.0, 1.0, 1.0);
    ck_assert(k > 0 && k < DN * DN);
    ck_assert(isnan(dst[5 * DN + 50]));
    ck_assert(!isnan(dst[5 * DN + 29]));
    for (int i = 0; i < DN * DN; i++) ck_assert(isnan(dst[i]) || isfinite(dst[i]));
    ck_assert_int_eq(racs_grid_resample(src, SN, SN, 0, 0, 3.0, src, SN, SN, 0, 0, 3.0), RACS_EINVAL);
}
END_TEST

START_TEST(test_patch_and_merge)
{
    double map[10 * 10], band[30 * 6];
    for (int i = 0; i < 100; i++) map[i] = 1.0;
    for (int i = 0; i < 180; i++) band[i] = 9.0;
    band[0] = NAN;
    /* a 30 x 6 band of 1 mm cells at x 20..49, y 40..45 into 5 mm cells */
    long k = racs_grid_patch(map, 10, 10, 0, 0, 5.0, band, 30, 6, 20, 40, 1.0);
    ck_assert(k > 0);
    ck_assert_double_eq(map[8 * 10 + 5], 9.0); /* (25, 40) */
    ck_assert_double_eq(map[2 * 10 + 2], 1.0); /* outside: unchanged */
    ck_assert_double_eq(map[9 * 10 + 3], 1.0); /* (15, 45): left of the band */
    ck_assert_double_eq(map[9 * 10 + 9], 9.0); /* (45, 45): its last row */
    double a[4] = {1, NAN, 3, NAN}, b[4] = {2, 5, NAN, NAN};
    ck_assert_int_eq(racs_grid_merge(a, 2, 2, b, 2, 2, RACS_GRID_MAX), 3);
    ck_assert_double_eq(a[0], 2);
    ck_assert_double_eq(a[1], 5);
    ck_assert_double_eq(a[2], 3);
    ck_assert(isnan(a[3]));
    ck_assert_int_eq(racs_grid_merge(a, 2, 2, b, 4, 1, RACS_GRID_MAX), RACS_ESIZE);
}
END_TEST

START_TEST(test_blind_spot_extrapolations)
{
    /* a row: 10 mm plateau, 6 unknown cells of shadow, floor at 2 mm */
    double r[12] = {10, 10, 10, NAN, NAN, NAN, NAN, NAN, NAN, 2, 2, 2};
    double s[12], v[12];
    for (int i = 0; i < 12; i++) s[i] = v[i] = r[i];
    double alpha = 70 * DEG; /* drop tan(70) = 2.75 mm per 1 mm cell */
    ck_assert_int_eq(racs_grid_fill_blind(s, 12, 1, 1.0, 0, RACS_BLIND_SLOPE, alpha, 0), 6);
    ck_assert_double_eq_tol(s[3], 10 - tan(alpha), 1e-12);
    ck_assert_double_eq_tol(s[4], 10 - 2 * tan(alpha), 1e-12);
    ck_assert_double_eq(s[5], 2.0); /* reached the next visible level */
    ck_assert_double_eq(s[8], 2.0);
    ck_assert_int_eq(racs_grid_fill_blind(v, 12, 1, 1.0, 0, RACS_BLIND_VERTICAL, alpha, 0), 6);
    for (int i = 3; i < 9; i++) ck_assert_double_eq(v[i], 2.0);
    /* the slope fill is the worst case: never below the vertical one */
    for (int i = 0; i < 12; i++) ck_assert(s[i] >= v[i]);
    /* shadow on the other side, along columns; border runs and long gaps stay unknown */
    double c[6] = {NAN, 1, NAN, NAN, 8, NAN};
    ck_assert_int_eq(racs_grid_fill_blind(c, 1, 6, 1.0, 1, RACS_BLIND_SLOPE, 45 * DEG, 0), 2);
    ck_assert_double_eq_tol(c[3], 7.0, 1e-12);
    ck_assert_double_eq_tol(c[2], 6.0, 1e-12);
    ck_assert(isnan(c[0]) && isnan(c[5]));
    double g[12];
    for (int i = 0; i < 12; i++) g[i] = r[i];
    ck_assert_int_eq(racs_grid_fill_blind(g, 12, 1, 1.0, 0, RACS_BLIND_SLOPE, alpha, 5), 0);
    ck_assert_int_eq(racs_grid_fill_blind(g, 12, 1, 1.0, 0, RACS_BLIND_SLOPE, 95 * DEG, 0), RACS_ERANGE);
}
END_TEST

START_TEST(test_nugget_selection_against_z_prime)
{
    /* NGA looks up: nugget below z' = 50, gripper parts above */
    double z[6] = {10, 20, 55, 60, NAN, 49.9};
    double pl[4] = {0, 0, 1, 50};
    ck_assert_int_eq(racs_grid_select_plane(z, 3, 2, 0, 0, 1, pl, -1), 3);
    ck_assert(!isnan(z[0]) && !isnan(z[5]) && isnan(z[2]) && isnan(z[3]));
    double pts[9] = {0, 0, 10, 0, 0, 70, 0, 0, NAN};
    uint8_t keep[3];
    ck_assert_int_eq(racs_grid_select_points(pts, 3, 3, pl, -1, keep), 1);
    ck_assert(keep[0] && !keep[1] && !keep[2]);
    double bad[4] = {0, 0, 0, 1};
    ck_assert_int_eq(racs_grid_select_plane(z, 3, 2, 0, 0, 1, bad, 1), RACS_EDEGENERATE);
    ck_assert_int_eq(racs_grid_select_plane(z, 3, 2, 0, 0, 1, pl, 0), RACS_EINVAL);
}
END_TEST

START_TEST(test_crucible_ring_circle_fit)
{
    /* an 18 in crucible (228.6 mm radius) seen as a ring of 1 mm cells at
     * height 400 +- 2 mm, plus specular junk inside (5.2) */
    enum { N = 501 };
    static double z[N * N];
    double cx = 251.3, cy = 247.9, R = 228.6;
    for (int j = 0; j < N; j++)
        for (int i = 0; i < N; i++) {
            double d = hypot(i - cx, j - cy);
            z[j * N + i] = fabs(d - R) < 3.0 ? 400.0 : (d < R ? 100.0 : NAN);
        }
    for (int k = 0; k < 40; k++) z[(200 + k) * N + 200] = 400.0; /* spurious reflection streak */
    static double xy[20000 * 2];
    size_t n;
    ck_assert_int_eq(racs_grid_band_points(z, N, N, 0, 0, 1, 398, 402, xy, 2, 10, &n), RACS_ENOSPACE);
    ck_assert_int_eq(racs_grid_band_points(z, N, N, 0, 0, 1, 398, 402, xy, 2, 20000, &n), RACS_OK);
    double c[3], rms;
    size_t m;
    ck_assert_int_eq(racs_grid_fit_circle(xy, 2, n, 3.0, 0.5, 10, c, &rms, &m, NULL), RACS_OK);
    ck_assert(fabs(c[0] - cx) < 0.1 && fabs(c[1] - cy) < 0.1 && fabs(c[2] - R) < 0.2);
    ck_assert(m < n); /* the streak was rejected */
    long left = racs_grid_mask_circle(z, N, N, 0, 0, 1, c[0], c[1], c[2] - 4, 1);
    ck_assert(left > 0);
    ck_assert(isnan(z[(int)cy * N + 10])); /* the wall region is gone */
    /* collinear points */
    double line[20];
    for (int i = 0; i < 10; i++) {
        line[2 * i] = i;
        line[2 * i + 1] = 2 * i;
    }
    ck_assert_int_eq(racs_grid_fit_circle(line, 2, 10, 3, 0, 5, c, &rms, NULL, NULL), RACS_EDEGENERATE);
    line[3] = INFINITY;
    ck_assert_int_eq(racs_grid_fit_circle(line, 2, 10, 3, 0, 5, c, &rms, NULL, NULL), RACS_ENONFINITE);
}
END_TEST

int main(void)
{
    Suite *s = suite_create("grid");
    TCase *tc = tcase_create("core");
    tcase_add_test(tc, test_from_points_modes_and_unknown);
    tcase_add_test(tc, test_resample_bilinear_plane_is_exact);
    tcase_add_test(tc, test_patch_and_merge);
    tcase_add_test(tc, test_blind_spot_extrapolations);
    tcase_add_test(tc, test_nugget_selection_against_z_prime);
    tcase_add_test(tc, test_crucible_ring_circle_fit);
    suite_add_tcase(s, tc);
    return racs_test_run(s);
}
