/* Camera model: OpenCV-order distortion, project/undistort round trips, error map. */
#include "racs_test.h"
#include "racs/camera.h"

#include <math.h>

static racs_camera *make_cam(double k1, double k2, double p1, double p2, double k3)
{
    racs_camera *c = NULL;
    ck_assert_int_eq(racs_camera_create_simple(640, 480, 600.0, 605.0, 321.3, 238.7, k1, k2, p1, p2,
                                               k3, 0, 0, &c),
                     RACS_OK);
    return c;
}

START_TEST(test_distortion_matches_opencv_formula)
{
    /* OpenCV's projectPoints formula written out independently */
    double k1 = -0.21, k2 = 0.08, p1 = 0.0012, p2 = -0.0007, k3 = -0.01;
    racs_camera *c = make_cam(k1, k2, p1, p2, k3);
    double x = 0.3, y = -0.2, r2 = x * x + y * y;
    double rad = 1 + k1 * r2 + k2 * r2 * r2 + k3 * r2 * r2 * r2;
    double xd = x * rad + 2 * p1 * x * y + p2 * (r2 + 2 * x * x);
    double yd = y * rad + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y;
    double p[3] = {x * 2.0, y * 2.0, 2.0}, uv[2];
    ck_assert_int_eq(racs_camera_project(c, p, 3, 1, uv, 2, NULL), 1);
    ck_assert_double_eq_tol(uv[0], 600.0 * xd + 321.3, 1e-9);
    ck_assert_double_eq_tol(uv[1], 605.0 * yd + 238.7, 1e-9);
    double g[11];
    ck_assert_int_eq(racs_camera_get(c, g), RACS_OK);
    ck_assert_double_eq(g[6], k1);
    ck_assert_double_eq(g[8], p1);
    ck_assert_double_eq(g[10], k3);
    racs_camera_destroy(c);
}
END_TEST

START_TEST(test_project_undistort_round_trip)
{
    racs_camera *c = make_cam(-0.28, 0.09, 0.001, -0.0015, -0.012);
    enum { N = 400 };
    double xyz[N * 3], uv[N * 2], xy[N * 2];
    uint8_t valid[N];
    unsigned s = 12345;
    for (int i = 0; i < N; i++) {
        s = s * 1103515245u + 12345u;
        double a = ((s >> 8) & 0xffff) / 65535.0 - 0.5;
        s = s * 1103515245u + 12345u;
        double b = ((s >> 8) & 0xffff) / 65535.0 - 0.5;
        xyz[3 * i] = a * 0.9 * 500;
        xyz[3 * i + 1] = b * 0.7 * 500;
        xyz[3 * i + 2] = 500.0;
    }
    ck_assert_int_eq(racs_camera_project(c, xyz, 3, N, uv, 2, valid), N);
    ck_assert_int_eq(racs_camera_undistort(c, uv, 2, N, xy, 2, valid), N);
    for (int i = 0; i < N; i++) {
        ck_assert(valid[i]);
        ck_assert_double_eq_tol(xy[2 * i], xyz[3 * i] / 500.0, 1e-12);
        ck_assert_double_eq_tol(xy[2 * i + 1], xyz[3 * i + 1] / 500.0, 1e-12);
    }
    racs_camera_destroy(c);
}
END_TEST

START_TEST(test_bad_points_are_marked_invalid)
{
    racs_camera *c = make_cam(-0.3, 0.0, 0, 0, 0);
    double p[12] = {0, 0, -1, NAN, 0, 1, 0.1, 0.1, 1, 5.0, 0.0, 1.0}; /* behind, NaN, ok, past fold */
    double uv[8];
    uint8_t v[4];
    ck_assert_int_eq(racs_camera_project(c, p, 3, 4, uv, 2, v), 1);
    ck_assert(!v[0] && isnan(uv[0]));
    ck_assert(!v[1] && isnan(uv[2]));
    ck_assert(v[2] && isfinite(uv[4]));
    ck_assert(!v[3]); /* k1 = -0.3 folds at r^2 = 1/0.9 */
    double px[4] = {NAN, 10, 100, 100}, xy[4];
    ck_assert_int_eq(racs_camera_undistort(c, px, 2, 2, xy, 2, v), 1);
    ck_assert(!v[0] && isnan(xy[0]) && v[1]);
    ck_assert_int_eq(racs_camera_project(c, p, 2, 1, uv, 2, v), RACS_ESIZE);
    ck_assert_int_eq(racs_camera_project(NULL, p, 3, 1, uv, 2, v), RACS_EINVAL);
    racs_camera_destroy(c);
}
END_TEST

START_TEST(test_create_rejects_bad_config)
{
    racs_camera *c = NULL;
    racs_camera_config cfg = racs_camera_config_default();
    cfg.fx = -1;
    ck_assert_int_eq(racs_camera_create(&cfg, &c), RACS_ERANGE);
    cfg = racs_camera_config_default();
    cfg.dist[0] = NAN;
    ck_assert_int_eq(racs_camera_create(&cfg, &c), RACS_ENONFINITE);
    cfg = racs_camera_config_default();
    cfg.errmap_nu = 1;
    cfg.errmap_nv = 5;
    ck_assert_int_eq(racs_camera_create(&cfg, &c), RACS_ERANGE);
    ck_assert_int_eq(racs_camera_create(NULL, &c), RACS_EINVAL);
    ck_assert_ptr_null(c);
    racs_camera_destroy(NULL);
}
END_TEST

START_TEST(test_error_map_bilinear_and_round_trip)
{
    racs_camera *c = NULL;
    ck_assert_int_eq(racs_camera_create_simple(640, 480, 600, 600, 320, 240, -0.1, 0, 0, 0, 0, 5, 4, &c),
                     RACS_OK);
    /* E_u = 0.002 (u - 320), E_v = -0.5 + 0.001 v: linear, so bilinear is exact */
    double eu[20], ev[20];
    for (int j = 0; j < 4; j++)
        for (int i = 0; i < 5; i++) {
            double u = i * 160.0, v = j * 160.0;
            eu[j * 5 + i] = 0.002 * (u - 320);
            ev[j * 5 + i] = -0.5 + 0.001 * v;
        }
    ck_assert_int_eq(racs_camera_set_error_map(c, eu, ev, 4, 5, 0, 0, 160, 160), RACS_ESIZE);
    eu[3] = NAN;
    ck_assert_int_eq(racs_camera_set_error_map(c, eu, ev, 5, 4, 0, 0, 160, 160), RACS_ENONFINITE);
    eu[3] = 0.002 * (480 - 320);
    ck_assert_int_eq(racs_camera_set_error_map(c, eu, ev, 5, 4, 0, 0, 160, 160), RACS_OK);
    double a, b;
    ck_assert_int_eq(racs_camera_error_at(c, 400.0, 100.0, &a, &b), RACS_OK);
    ck_assert_double_eq_tol(a, 0.16, 1e-12);
    ck_assert_double_eq_tol(b, -0.4, 1e-12);
    double p[3] = {50, -30, 400}, uv[2], xy[2];
    ck_assert_int_eq(racs_camera_project(c, p, 3, 1, uv, 2, NULL), 1);
    ck_assert_int_eq(racs_camera_undistort(c, uv, 2, 1, xy, 2, NULL), 1);
    ck_assert_double_eq_tol(xy[0], 50.0 / 400, 1e-12);
    ck_assert_double_eq_tol(xy[1], -30.0 / 400, 1e-12);
    /* the map changes the pixel: without it the projection differs */
    double uv2[2];
    racs_camera_clear_error_map(c);
    racs_camera_project(c, p, 3, 1, uv2, 2, NULL);
    ck_assert(fabs(uv2[1] - uv[1]) > 0.1);
    racs_camera_destroy(c);
}
END_TEST

int main(void)
{
    Suite *s = suite_create("camera");
    TCase *tc = tcase_create("core");
    tcase_add_test(tc, test_distortion_matches_opencv_formula);
    tcase_add_test(tc, test_project_undistort_round_trip);
    tcase_add_test(tc, test_bad_points_are_marked_invalid);
    tcase_add_test(tc, test_create_rejects_bad_config);
    tcase_add_test(tc, test_error_map_bilinear_and_round_trip);
    suite_add_tcase(s, tc);
    return racs_test_run(s);
}
