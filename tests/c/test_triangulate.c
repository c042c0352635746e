/* Triangulation: every model's project -> triangulate round trip within 1e-9
 * relative, the general ray-plane form against Model II, and bad input. */
#include "racs_test.h"
#include "racs/camera.h"
#include "racs/triangulate.h"

#include <math.h>

#define DEG (3.14159265358979323846 / 180.0)

static double rel_err3(const double *a, const double *b)
{
    double d = sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                    (a[2] - b[2]) * (a[2] - b[2]));
    return d / sqrt(b[0] * b[0] + b[1] * b[1] + b[2] * b[2]);
}

static unsigned rng = 99;
static double urand(void)
{
    rng = rng * 1664525u + 1013904223u;
    return (rng >> 8) / 16777216.0;
}

START_TEST(test_model1_round_trip_and_skew)
{
    double f1 = 800, f2 = 780, t1 = -40 * DEG, t2 = 42 * DEG, B = 300;
    enum { N = 200 };
    double p[N * 3], uv1[N * 2], uv2[N * 2], q[N * 3], e[N];
    uint8_t v[N];
    for (int i = 0; i < N; i++) {
        p[3 * i] = B / 2 + (urand() - 0.5) * 200;
        p[3 * i + 1] = (urand() - 0.5) * 200;
        p[3 * i + 2] = 300 + urand() * 200;
    }
    ck_assert_int_eq(racs_triangulate_model1_project(f1, f2, t1, t2, B, p, 3, N, uv1, 2, uv2, 2, v), N);
    ck_assert_int_eq(racs_triangulate_model1(f1, f2, t1, t2, B, uv1, 2, uv2, 2, N, q, 3, e, v), N);
    for (int i = 0; i < N; i++) {
        ck_assert(v[i]);
        ck_assert(rel_err3(q + 3 * i, p + 3 * i) < 1e-9);
        ck_assert(e[i] < 1e-9 * 500);
    }
    /* a v error on camera 2 makes the rays skew: |e| grows, p stays central */
    uv2[1] += 2.0;
    racs_triangulate_model1(f1, f2, t1, t2, B, uv1, 2, uv2, 2, 1, q, 3, e, v);
    ck_assert(v[0] && e[0] > 0.5);
    /* parallel rays (both along the baseline normal with t1 = t2 = 0, u1 = u2 = 0... at infinity) */
    double a[2] = {0, 0}, b[2] = {0, 0};
    ck_assert_int_eq(racs_triangulate_model1(f1, f1, 0, 0, B, a, 2, b, 2, 1, q, 3, e, v), 0);
    ck_assert(!v[0] && isnan(q[0]) && isnan(e[0]));
    ck_assert_int_eq(racs_triangulate_model1(f1, f2, 2.0, t2, B, uv1, 2, uv2, 2, 1, q, 3, e, v), RACS_ERANGE);
    ck_assert_int_eq(racs_triangulate_model1(f1, f2, t1, t2, 0.0, uv1, 2, uv2, 2, 1, q, 3, e, v), RACS_EDEGENERATE);
    ck_assert_int_eq(racs_triangulate_model1(NAN, f2, t1, t2, B, uv1, 2, uv2, 2, 1, q, 3, e, v), RACS_ENONFINITE);
}
END_TEST

START_TEST(test_model2_round_trip_eq_2_8)
{
    double f = 651.3, b = 43.18;
    enum { N = 300 };
    double p[N * 3], uva[N * 3], q[3];
    uint8_t v[N];
    for (int i = 0; i < N; i++) {
        p[3 * i] = (urand() - 0.5) * 150;
        p[3 * i + 1] = (urand() - 0.5) * 150;
        p[3 * i + 2] = 200 + urand() * 100;
    }
    ck_assert_int_eq(racs_triangulate_model2_project(f, b, p, 3, N, uva, 3, v), N);
    for (int i = 0; i < N; i++) {
        double *a = uva + 3 * i;
        ck_assert_int_eq(racs_triangulate_model2(f, b, a[2], a, 3, 1, q, 3, v), 1);
        ck_assert(rel_err3(q, p + 3 * i) < 1e-9);
        /* eq. 2-8 written out */
        double s = b / (f / tan(a[2]) - a[0]);
        ck_assert_double_eq_tol(q[2], s * f, 1e-9 * q[2]);
    }
    double uv[2] = {f / tan(1.0), 3};
    ck_assert_int_eq(racs_triangulate_model2(f, b, 1.0, uv, 2, 1, q, 3, v), 0); /* den = 0 */
    ck_assert(!v[0] && isnan(q[2]));
    ck_assert_int_eq(racs_triangulate_model2(f, b, 0.0, uv, 2, 1, q, 3, v), RACS_ERANGE);
    ck_assert_int_eq(racs_triangulate_model2(f, b, 3.2, uv, 2, 1, q, 3, v), RACS_ERANGE);
    ck_assert_int_eq(racs_triangulate_model2(f, -1, 1.0, uv, 2, 1, q, 3, v), RACS_ERANGE);
    ck_assert_int_eq(racs_triangulate_model2(f, b, 1.0, uv, 1, 1, q, 3, v), RACS_ESIZE);
}
END_TEST

START_TEST(test_model3_round_trip_eq_2_11)
{
    double f = 20, d = 100, l = 500;
    enum { N = 200 };
    double xz[N * 2], pt[N * 2], q[2];
    uint8_t v[N];
    for (int i = 0; i < N; i++) {
        xz[2 * i] = d / 2 + (urand() - 0.5) * 120;
        xz[2 * i + 1] = 350 + urand() * 300;
    }
    ck_assert_int_eq(racs_triangulate_model3_project(f, d, l, xz, 2, N, pt, 2, v), N);
    for (int i = 0; i < N; i++) {
        ck_assert_int_eq(racs_triangulate_model3(f, d, l, pt[2 * i + 1], pt + 2 * i, 2, 1, q, 2, v), 1);
        double e = hypot(q[0] - xz[2 * i], q[1] - xz[2 * i + 1]) / hypot(xz[2 * i], xz[2 * i + 1]);
        ck_assert(e < 1e-9);
    }
    /* the reference point (d/2, l) at theta = 0 images at p = -d f / (2 (l - f)) */
    double ref[2] = {d / 2, l};
    racs_triangulate_model3_project(f, d, l, ref, 2, 1, pt, 2, v);
    ck_assert_double_eq_tol(pt[1], 0.0, 1e-12);
    ck_assert_double_eq_tol(pt[0], -d * f / (2 * (l - f)), 1e-12);
    ck_assert_int_eq(racs_triangulate_model3(f, d, 10, 0.0, pt, 2, 1, q, 2, v), RACS_ERANGE); /* l < f */
    ck_assert_int_eq(racs_triangulate_model3(f, d, l, 1.6, pt, 2, 1, q, 2, v), RACS_ERANGE);
}
END_TEST

START_TEST(test_rayplane_matches_model2_and_round_trips_with_distortion)
{
    racs_camera *cam = NULL;
    ck_assert_int_eq(racs_camera_create_simple(500, 500, 651.3, 651.3, 249.5, 249.5, -0.12, 0.05,
                                               0.0008, -0.0005, -0.01, 0, 0, &cam),
                     RACS_OK);
    double b = 43.18, alpha = 70 * DEG, plane[4];
    ck_assert_int_eq(racs_triangulate_model2_plane(b, alpha, plane), RACS_OK);
    enum { N = 500 };
    double p[N * 3], uv[N * 2], q[N * 3], q2[N * 3];
    uint8_t v[N];
    int m = 0;
    for (int i = 0; i < N; i++) { /* points on the laser plane inside the view */
        double z = 200 + urand() * 100, y = (urand() - 0.5) * 0.6 * z;
        double x = z / tan(alpha) - b;
        p[3 * m] = x;
        p[3 * m + 1] = y;
        p[3 * m + 2] = z;
        m++;
    }
    ck_assert_int_eq(racs_camera_project(cam, p, 3, m, uv, 2, v), m);
    racs_rayplane *fast = NULL, *exact = NULL;
    ck_assert_int_eq(racs_rayplane_create_simple(cam, 4, 1, &fast), RACS_OK);
    ck_assert_int_eq(racs_rayplane_create_simple(cam, 0, 0, &exact), RACS_OK);
    racs_camera_destroy(cam); /* the triangulators keep their own copy */
    ck_assert_int_eq(racs_rayplane_points(exact, plane, uv, 2, m, NULL, q, 3, v), m);
    ck_assert_int_eq(racs_rayplane_points(fast, plane, uv, 2, m, NULL, q2, 3, v), m);
    for (int i = 0; i < m; i++) {
        ck_assert(rel_err3(q + 3 * i, p + 3 * i) < 1e-9);
        ck_assert(rel_err3(q2 + 3 * i, p + 3 * i) < 1e-9);
    }
    /* without distortion, ray-plane equals Model II on (u - cx, v - cy) */
    racs_camera *c0 = NULL;
    racs_camera_create_simple(500, 500, 651.3, 651.3, 249.5, 249.5, 0, 0, 0, 0, 0, 0, 0, &c0);
    racs_rayplane *r0 = NULL;
    racs_rayplane_create_simple(c0, 4, 1, &r0);
    double pix[2] = {380.25, 100.5}, rel[2] = {380.25 - 249.5, 100.5 - 249.5}, a[3], bq[3];
    ck_assert_int_eq(racs_rayplane_points(r0, plane, pix, 2, 1, NULL, a, 3, v), 1);
    ck_assert_int_eq(racs_triangulate_model2(651.3, b, alpha, rel, 2, 1, bq, 3, v), 1);
    ck_assert(rel_err3(a, bq) < 1e-12);
    /* profile form: one u per row, NaN = no peak; offset added */
    double us[4] = {380.0, NAN, 381.0, 382.0}, off[3];
    double dir[3] = {2, 0, 0};
    ck_assert_int_eq(racs_triangulate_motion_offset(dir, 30.0, 1.5, 0.5, off), RACS_OK);
    ck_assert_double_eq_tol(off[0], -30.0, 1e-12);
    double out[12];
    ck_assert_int_eq(racs_rayplane_profile(r0, plane, us, 1, 4, RACS_PROFILE_ROWS, 10.0, 1.0, off, out, 3, v), 3);
    ck_assert(!v[1] && isnan(out[3]));
    double pix2[2] = {382.0, 13.0}, chk[3];
    racs_rayplane_points(r0, plane, pix2, 2, 1, off, chk, 3, NULL);
    ck_assert(rel_err3(out + 9, chk) < 1e-15);
    ck_assert_int_eq(racs_rayplane_profile(r0, plane, us, 1, 4, 7, 0, 1, NULL, out, 3, v), RACS_EINVAL);
    double badpl[4] = {0, 0, 0, 1};
    ck_assert_int_eq(racs_rayplane_points(r0, badpl, pix, 2, 1, NULL, a, 3, v), RACS_EDEGENERATE);
    /* a plane met behind the camera, and a ray parallel to a plane */
    double pp[2] = {249.5, 249.5}, beh[4] = {0, 0, 1, -100};
    ck_assert_int_eq(racs_rayplane_points(r0, beh, pp, 2, 1, NULL, a, 3, v), 0);
    ck_assert(!v[0] && isnan(a[0]));
    double axis_ray[2] = {0.0, 0.0}, plx[4] = {1, 0, 0, 10}; /* ray (0,0,1) lies parallel to x = 10 */
    ck_assert_int_eq(racs_triangulate_rayplane(plx, axis_ray, 2, 1, NULL, a, 3, v), 0);
    ck_assert(!v[0] && isnan(a[2]));
    racs_rayplane_destroy(fast);
    racs_rayplane_destroy(exact);
    racs_rayplane_destroy(r0);
    racs_camera_destroy(c0);
    racs_rayplane_destroy(NULL);
}
END_TEST

START_TEST(test_rayplane_with_error_map)
{
    racs_camera *cam = NULL;
    ck_assert_int_eq(racs_camera_create_simple(500, 500, 651.3, 651.3, 249.5, 249.5, -0.1, 0, 0, 0, 0, 6, 6, &cam), RACS_OK);
    double eu[36], ev[36];
    for (int i = 0; i < 36; i++) {
        eu[i] = 0.3 * sin(i * 0.7);
        ev[i] = -0.2 * cos(i * 0.3);
    }
    ck_assert_int_eq(racs_camera_set_error_map(cam, eu, ev, 6, 6, 0, 0, 100, 100), RACS_OK);
    double plane[4], p[60 * 3], uv[60 * 2], q[60 * 3];
    racs_triangulate_model2_plane(43.18, 70 * DEG, plane);
    for (int i = 0; i < 60; i++) {
        double z = 230 + i, y = (i - 30) * 2.5;
        p[3 * i] = z / tan(70 * DEG) - 43.18;
        p[3 * i + 1] = y;
        p[3 * i + 2] = z;
    }
    ck_assert_int_eq(racs_camera_project(cam, p, 3, 60, uv, 2, NULL), 60);
    racs_rayplane *rp = NULL;
    ck_assert_int_eq(racs_rayplane_create_simple(cam, 4, 1, &rp), RACS_OK);
    ck_assert_int_eq(racs_rayplane_points(rp, plane, uv, 2, 60, NULL, q, 3, NULL), 60);
    for (int i = 0; i < 60; i++) ck_assert(rel_err3(q + 3 * i, p + 3 * i) < 1e-9);
    racs_rayplane_destroy(rp);
    racs_camera_destroy(cam);
}
END_TEST

START_TEST(test_galvo_plane)
{
    double a[3] = {-900, 0, 0}, w[3] = {0, 1, 0}, nref[3] = {0, 0, -1}, pl[4];
    /* 1638 counts per degree (appendix C), centre 32768, mechanical 5 deg -> optical 10 deg */
    double scale = (3.14159265358979323846 / 180.0) / 1638.0;
    ck_assert_int_eq(racs_triangulate_galvo_plane(a, w, nref, scale, 32768, 0, 20 * DEG, 32768 + 5 * 1638, pl), RACS_OK);
    double ang = atan2(pl[0], -pl[2]);
    ck_assert_double_eq_tol(fabs(ang), 10 * DEG, 1e-12);
    ck_assert_double_eq_tol(pl[0] * a[0] + pl[1] * a[1] + pl[2] * a[2], pl[3], 1e-9);
    ck_assert_double_eq_tol(pl[1], 0.0, 1e-15); /* contains the axis */
    ck_assert_int_eq(racs_triangulate_galvo_plane(a, w, nref, scale, 32768, 0, 20 * DEG, 32768 + 21 * 1638, pl), RACS_ERANGE);
    ck_assert_int_eq(racs_triangulate_galvo_plane(a, w, w, scale, 32768, 0, 20 * DEG, 32768, pl), RACS_EDEGENERATE);
    double z3[3] = {0, 0, 0};
    ck_assert_int_eq(racs_triangulate_galvo_plane(a, z3, nref, scale, 32768, 0, 20 * DEG, 32768, pl), RACS_EDEGENERATE);
    ck_assert_int_eq(racs_triangulate_motion_offset(z3, 30, 1, 0, pl), RACS_EDEGENERATE);
}
END_TEST

int main(void)
{
    Suite *s = suite_create("triangulate");
    TCase *tc = tcase_create("core");
    tcase_add_test(tc, test_model1_round_trip_and_skew);
    tcase_add_test(tc, test_model2_round_trip_eq_2_8);
    tcase_add_test(tc, test_model3_round_trip_eq_2_11);
    tcase_add_test(tc, test_rayplane_matches_model2_and_round_trips_with_distortion);
    tcase_add_test(tc, test_rayplane_with_error_map);
    tcase_add_test(tc, test_galvo_plane);
    suite_add_tcase(s, tc);
    return racs_test_run(s);
}
