/* Calibration solvers recover synthetic parameters from noisy data within
 * the tolerances stated per test, and refuse degenerate input. */
#include "racs_test.h"
#include "racs/calib.h"
#include "racs/triangulate.h"

#include <math.h>

#define PI 3.14159265358979323846
#define DEG (PI / 180.0)

static unsigned long long rs = 88172645463325252ULL;
static double urand(void)
{
    rs ^= rs << 13;
    rs ^= rs >> 7;
    rs ^= rs << 17;
    return (rs >> 11) * (1.0 / 9007199254740992.0);
}
static double grand(void)
{
    double u = urand(), v = urand();
    return sqrt(-2.0 * log(u + 1e-300)) * cos(2 * PI * v);
}

START_TEST(test_focal_table_3_3_and_eq_3_4)
{
    double f;
    ck_assert_int_eq(racs_calib_focal_from_lens(6.477, 20.6 * DEG, &f), RACS_OK);
    ck_assert_double_eq_tol(f, 8.616, 0.001); /* Table 3-3 */
    /* eq. 3-4 with 0.1 px noise on u: f within 0.2 px of 650 (tolerance) */
    double u[50], tg[50], rms;
    for (int i = 0; i < 50; i++) {
        tg[i] = (i % 2 ? 1 : -1) * (0.1 + 0.25 * i / 49.0); /* eq. 3-4 divides by tan: keep away from 0 */
        u[i] = 650.0 * tg[i] + 0.1 * grand();
    }
    ck_assert_int_eq(racs_calib_focal_mean(u, tg, 50, &f, &rms), RACS_OK);
    ck_assert(fabs(f - 650.0) < 0.2);
    ck_assert(rms < 0.2);
    double zero[3] = {0, 0, 0};
    ck_assert_int_eq(racs_calib_focal_mean(zero, zero, 3, &f, &rms), RACS_EDEGENERATE);
    /* eqs. 3-2, 3-3: a lens that images 0.5 px short in u gives E_u = +0.5 */
    double tgam[2] = {0.1, -0.2}, tbet[2] = {0.05, 0.0}, um[2] = {64.5, -130.5}, vm[2] = {32.5, 1.0}, eu[2], ev[2];
    ck_assert_int_eq(racs_calib_error_samples(650.0, tgam, tbet, um, vm, 2, eu, ev), RACS_OK);
    ck_assert_double_eq_tol(eu[0], 0.5, 1e-12);
    ck_assert_double_eq_tol(eu[1], 0.5, 1e-12);
    ck_assert_double_eq_tol(ev[1], -1.0, 1e-12);
    um[0] = NAN;
    ck_assert_int_eq(racs_calib_error_samples(650.0, tgam, tbet, um, vm, 2, eu, ev), RACS_ENONFINITE);
}
END_TEST

START_TEST(test_nga_baseline_from_step_block)
{
    /* lab NGA: f = 651.3 px, alpha = 70 deg, b = 43.18 mm, block at 254 mm */
    double f = 651.3, a = 70 * DEG, b = 43.18, z0 = 254.0;
    double u[8], dz[8], z[8], bb, zz, rms;
    for (int k = 0; k < 8; k++) {
        dz[k] = -k; /* 1 mm steps towards the camera */
        z[k] = z0 + dz[k];
        u[k] = f / tan(a) - f * b / z[k] + 0.02 * grand(); /* 0.02 px: a tread's mean stripe */
    }
    ck_assert_int_eq(racs_calib_nga_baseline(f, a, u, z, 8, &bb, &rms), RACS_OK);
    ck_assert(fabs(bb - b) < 0.01); /* known distances pin b to 0.01 mm */
    ck_assert_int_eq(racs_calib_nga_stepblock(f, a, u, dz, 8, &bb, &zz, &rms), RACS_OK);
    /* relative steps only: b to 2 % and z0 to 2 % (the scale is set by 7 mm of depth) */
    ck_assert_msg(fabs(bb - b) < 0.02 * b, "b %g", bb);
    ck_assert(fabs(zz - z0) < 0.02 * z0);
    ck_assert(rms < 0.1);
    /* one depth only: no way to separate b and z0 */
    double u1[3] = {u[0], u[0], u[0]}, d1[3] = {0, 0, 0};
    ck_assert_int_eq(racs_calib_nga_stepblock(f, a, u1, d1, 3, &bb, &zz, &rms), RACS_EDEGENERATE);
    u1[1] = NAN;
    ck_assert_int_eq(racs_calib_nga_baseline(f, a, u1, z, 3, &bb, &rms), RACS_ENONFINITE);
    ck_assert_int_eq(racs_calib_nga_baseline(f, 0.0, u, z, 3, &bb, &rms), RACS_ERANGE);
}
END_TEST

/* Build the SGA geometry of figure 3-8 by coordinates: mounting centre G a
 * height g above the nodal plane, beams at alpha and beta, ground spot P at
 * beam length r + l, block of height dh on P. */
static double sga_beta(double g, double alpha, double r, double dh, double *x_out)
{
    double Gx = 0, Gy = -g; /* y down */
    double l = g / sin(alpha);
    double Px = Gx + (r + l) * cos(alpha), Py = Gy + (r + l) * sin(alpha);
    double Qx = Px, Qy = Py - dh;
    double beta = atan2(Qy - Gy, Qx - Gx);
    double Ax = Gx + g / tan(alpha), Bx = Gx + g / tan(beta);
    *x_out = hypot(Ax - Bx, 0.0);
    return beta;
}

START_TEST(test_sga_eqs_3_6_to_3_11)
{
    double g = 153.03, alpha = 41.2 * DEG, r = 1000.0, dh = 101.6, x, o[6];
    double beta = sga_beta(g, alpha, r, dh, &x);
    ck_assert_int_eq(racs_calib_sga(g, alpha, beta, dh, o), RACS_OK);
    ck_assert_double_eq_tol(o[0], g / sin(alpha), 1e-9);
    ck_assert_double_eq_tol(o[2], r, 1e-6);
    ck_assert_double_eq_tol(o[1], x, 1e-6);
    ck_assert_double_eq_tol(o[3], r * sin(alpha), 1e-6);
    ck_assert_double_eq_tol(o[4], r * cos(alpha), 1e-6);
    /* 10 urad on beta (the galvo's 16-bit step): r within 6 mm (dr/dbeta = 0.57 mm/urad) */
    ck_assert_int_eq(racs_calib_sga(g, alpha, beta + 10e-6, dh, o), RACS_OK);
    ck_assert(fabs(o[2] - r) < 6.0);
    /* f from the image of P at u = 120 px */
    double z = r * sin(alpha), bm = 300.0, f;
    double u = 700.0 * (z / tan(alpha) - bm) / z;
    ck_assert_int_eq(racs_calib_sga_focal(z, bm, alpha, u, &f), RACS_OK);
    ck_assert_double_eq_tol(f, 700.0, 1e-9);
    ck_assert_int_eq(racs_calib_sga(g, alpha, alpha, dh, o), RACS_EDEGENERATE);
    ck_assert_int_eq(racs_calib_sga(g, alpha, 1.6, dh, o), RACS_ERANGE);
    ck_assert_int_eq(racs_calib_sga_focal(z, z / tan(alpha), alpha, u, &f), RACS_EDEGENERATE);
}
END_TEST

START_TEST(test_plane_fit_with_outliers)
{
    enum { N = 600 };
    double p[N * 3], n0[3] = {0.3, -0.2, 0.9}, l = sqrt(0.09 + 0.04 + 0.81), d0 = 250.0, pl[4], rms;
    for (int k = 0; k < 3; k++) n0[k] /= l;
    double e1[3] = {0.9, 0.0, -0.3}, e2[3];
    double dd = e1[0] * n0[0] + e1[2] * n0[2];
    for (int k = 0; k < 3; k++) e1[k] -= dd * n0[k];
    l = sqrt(e1[0] * e1[0] + e1[1] * e1[1] + e1[2] * e1[2]);
    for (int k = 0; k < 3; k++) e1[k] /= l;
    e2[0] = n0[1] * e1[2] - n0[2] * e1[1];
    e2[1] = n0[2] * e1[0] - n0[0] * e1[2];
    e2[2] = n0[0] * e1[1] - n0[1] * e1[0];
    uint8_t in[N];
    for (int i = 0; i < N; i++) {
        double a = (urand() - 0.5) * 200, b = (urand() - 0.5) * 100;
        double off = i % 10 == 0 ? 5 + 20 * urand() : 0.05 * grand(); /* 10 % outliers */
        for (int k = 0; k < 3; k++) p[3 * i + k] = d0 * n0[k] + a * e1[k] + b * e2[k] + off * n0[k];
    }
    size_t m;
    ck_assert_int_eq(racs_calib_fit_plane(p, 3, N, 3.0, 0.0, 10, pl, &rms, &m, in), RACS_OK);
    double dot = pl[0] * n0[0] + pl[1] * n0[1] + pl[2] * n0[2];
    ck_assert(acos(fmin(1.0, dot)) < 1e-3); /* normal within 1 mrad */
    ck_assert(fabs(pl[3] - d0) < 0.02);
    ck_assert(rms < 0.07 && rms > 0.03);
    for (int i = 0; i < N; i += 10) ck_assert(!in[i]);
    ck_assert(m >= 520 && m <= 540);
    /* plain TLS (no rejection) is pulled off by the outliers */
    ck_assert_int_eq(racs_calib_fit_plane(p, 3, N, 3.0, 0.0, 0, pl, &rms, &m, NULL), RACS_OK);
    ck_assert(fabs(pl[3] - d0) > 0.5);
    /* collinear points and NaN */
    double line[30];
    for (int i = 0; i < 10; i++) {
        line[3 * i] = i;
        line[3 * i + 1] = 2 * i;
        line[3 * i + 2] = 3 * i;
    }
    ck_assert_int_eq(racs_calib_fit_plane(line, 3, 10, 3.0, 0.0, 5, pl, &rms, NULL, NULL), RACS_EDEGENERATE);
    line[4] = NAN;
    ck_assert_int_eq(racs_calib_fit_plane(line, 3, 10, 3.0, 0.0, 5, pl, &rms, NULL, NULL), RACS_ENONFINITE);
}
END_TEST

START_TEST(test_galvo_fit)
{
    double a[3] = {-880.0, 12.0, 35.0}, w[3] = {0.02, 0.999, -0.03}, nom[3] = {0, 0, -1};
    double wl = sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
    for (int k = 0; k < 3; k++) w[k] /= wl;
    double scale = DEG / 1638.0, offset = 0.0123, cz = 32768;
    double planes[9 * 4], cmd[9];
    for (int i = 0; i < 9; i++) {
        cmd[i] = cz + (i - 4) * 2500.0;
        ck_assert_int_eq(racs_triangulate_galvo_plane(a, w, nom, scale, cz, offset, 20 * DEG, cmd[i], planes + 4 * i), RACS_OK);
        for (int k = 0; k < 3; k++) planes[4 * i + k] += 2e-5 * grand(); /* fitted-plane noise */
        if (i % 2) for (int k = 0; k < 4; k++) planes[4 * i + k] = -planes[4 * i + k]; /* sign free */
    }
    double ap[3], ad[3], e1[3], s, o, rr, rd;
    ck_assert_int_eq(racs_calib_fit_galvo(planes, cmd, 9, cz, nom, ap, ad, e1, &s, &o, &rr, &rd), RACS_OK);
    double c = fabs(ad[0] * w[0] + ad[1] * w[1] + ad[2] * w[2]);
    ck_assert(acos(fmin(1.0, c)) < 1e-3);      /* axis within 1 mrad */
    ck_assert(fabs(s / scale - 1.0) < 1e-3);   /* scale within 0.1 % */
    ck_assert(fabs(fabs(o) - offset) < 1e-4);  /* offset within 0.1 mrad */
    ck_assert(rr < 1e-4);
    /* the axis point: on the true axis within 1 mm */
    double dv[3] = {ap[0] - a[0], ap[1] - a[1], ap[2] - a[2]};
    double along = dv[0] * w[0] + dv[1] * w[1] + dv[2] * w[2];
    for (int k = 0; k < 3; k++) dv[k] -= along * w[k];
    ck_assert(sqrt(dv[0] * dv[0] + dv[1] * dv[1] + dv[2] * dv[2]) < 1.0);
    /* the fitted model reproduces a plane */
    double pl[4], tr[4];
    racs_triangulate_galvo_plane(ap, ad, e1, s, cz, o, 20 * DEG, cz + 3000, pl);
    racs_triangulate_galvo_plane(a, w, nom, scale, cz, offset, 20 * DEG, cz + 3000, tr);
    ck_assert(fabs(pl[0] * tr[0] + pl[1] * tr[1] + pl[2] * tr[2]) > 1 - 1e-6);
    /* one plane three times, and one command only */
    double same[12], cc[3] = {1, 2, 3};
    for (int i = 0; i < 3; i++) for (int k = 0; k < 4; k++) same[4 * i + k] = planes[k];
    ck_assert_int_eq(racs_calib_fit_galvo(same, cc, 3, cz, nom, ap, ad, e1, &s, &o, &rr, &rd), RACS_EDEGENERATE);
    double c1[9];
    for (int i = 0; i < 9; i++) c1[i] = cz;
    ck_assert_int_eq(racs_calib_fit_galvo(planes, c1, 9, cz, nom, ap, ad, e1, &s, &o, &rr, &rd), RACS_EDEGENERATE);
    ck_assert_int_eq(racs_calib_fit_galvo(planes, cmd, 2, cz, nom, ap, ad, e1, &s, &o, &rr, &rd), RACS_EDEGENERATE);
}
END_TEST

static void random_rotation(double *R)
{
    double q[4], l = 0;
    for (int k = 0; k < 4; k++) {
        q[k] = grand();
        l += q[k] * q[k];
    }
    l = sqrt(l);
    double w = q[0] / l, x = q[1] / l, y = q[2] / l, z = q[3] / l;
    double m[9] = {1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
                   2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
                   2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)};
    for (int k = 0; k < 9; k++) R[k] = m[k];
}

static double det3(const double *m)
{
    return m[0] * (m[4] * m[8] - m[5] * m[7]) - m[1] * (m[3] * m[8] - m[5] * m[6]) +
           m[2] * (m[3] * m[7] - m[4] * m[6]);
}

START_TEST(test_rigid_random_rotations)
{
    enum { N = 12 };
    for (int trial = 0; trial < 50; trial++) {
        double R[9], t[3] = {grand() * 500, grand() * 500, grand() * 500}, src[N * 3], dst[N * 3];
        random_rotation(R);
        double s_true = trial % 2 ? 1.0 : 0.5 + urand();
        for (int i = 0; i < N; i++) {
            for (int k = 0; k < 3; k++) src[3 * i + k] = grand() * 100;
            for (int r = 0; r < 3; r++)
                dst[3 * i + r] = s_true * (R[3 * r] * src[3 * i] + R[3 * r + 1] * src[3 * i + 1] + R[3 * r + 2] * src[3 * i + 2]) + t[r];
        }
        double Rf[9], tf[3], sf, rms;
        ck_assert_int_eq(racs_calib_rigid(src, 3, dst, 3, N, trial % 2 == 0, Rf, tf, &sf, &rms), RACS_OK);
        for (int k = 0; k < 9; k++) ck_assert_double_eq_tol(Rf[k], R[k], 1e-9);
        for (int k = 0; k < 3; k++) ck_assert_double_eq_tol(tf[k], t[k], 1e-7);
        ck_assert_double_eq_tol(sf, s_true, 1e-9);
        ck_assert(rms < 1e-8);
        ck_assert_double_eq_tol(det3(Rf), 1.0, 1e-12);
    }
    /* with 0.1 mm noise on 3 points: rotation within 5 mrad */
    double R[9], src[9] = {0, 0, 0, 200, 0, 0, 0, 150, 30}, dst[9], Rf[9], tf[3], rms;
    random_rotation(R);
    for (int i = 0; i < 3; i++)
        for (int r = 0; r < 3; r++)
            dst[3 * i + r] = R[3 * r] * src[3 * i] + R[3 * r + 1] * src[3 * i + 1] + R[3 * r + 2] * src[3 * i + 2] + 0.1 * grand();
    ck_assert_int_eq(racs_calib_rigid(src, 3, dst, 3, 3, 0, Rf, tf, NULL, &rms), RACS_OK);
    double tr = 0;
    for (int r = 0; r < 3; r++)
        for (int k = 0; k < 3; k++) tr += Rf[3 * r + k] * R[3 * r + k]; /* trace(Rf R^T) */
    ck_assert(acos(fmin(1.0, (tr - 1) / 2)) < 5e-3);
}
END_TEST

START_TEST(test_rigid_reflection_and_degenerate)
{
    /* mirrored non-coplanar points: no rotation maps them; we still get det +1 */
    double src[15] = {0, 0, 0, 100, 0, 0, 0, 100, 0, 0, 0, 100, 50, 60, 70}, dst[15], R[9], t[3], rms;
    for (int i = 0; i < 5; i++) {
        dst[3 * i] = -src[3 * i];
        dst[3 * i + 1] = src[3 * i + 1];
        dst[3 * i + 2] = src[3 * i + 2];
    }
    ck_assert_int_eq(racs_calib_rigid(src, 3, dst, 3, 5, 0, R, t, NULL, &rms), RACS_OK);
    ck_assert_double_eq_tol(det3(R), 1.0, 1e-12);
    ck_assert(rms > 10.0);
    /* mirrored coplanar points are a rotation in disguise: exact fit, det +1 */
    double ps[12] = {0, 0, 0, 100, 0, 0, 0, 100, 0, 70, 40, 0}, pd[12];
    for (int i = 0; i < 4; i++) {
        pd[3 * i] = -ps[3 * i];
        pd[3 * i + 1] = ps[3 * i + 1];
        pd[3 * i + 2] = ps[3 * i + 2];
    }
    ck_assert_int_eq(racs_calib_rigid(ps, 3, pd, 3, 4, 0, R, t, NULL, &rms), RACS_OK);
    ck_assert_double_eq_tol(det3(R), 1.0, 1e-12);
    ck_assert(rms < 1e-9);
    double line[9] = {0, 0, 0, 1, 1, 1, 2, 2, 2};
    ck_assert_int_eq(racs_calib_rigid(line, 3, line, 3, 3, 0, R, t, NULL, &rms), RACS_EDEGENERATE);
    ck_assert_int_eq(racs_calib_rigid(src, 3, dst, 3, 2, 0, R, t, NULL, &rms), RACS_EDEGENERATE);
    src[2] = NAN;
    ck_assert_int_eq(racs_calib_rigid(src, 3, dst, 3, 5, 0, R, t, NULL, &rms), RACS_ENONFINITE);
    /* apply */
    double I[9] = {0, -1, 0, 1, 0, 0, 0, 0, 1}, tt[3] = {1, 2, 3}, p[3] = {1, 0, 0}, o[3];
    ck_assert_int_eq(racs_calib_transform_apply(I, tt, 2.0, p, 3, 1, o, 3), RACS_OK);
    ck_assert_double_eq_tol(o[0], 1.0, 1e-15);
    ck_assert_double_eq_tol(o[1], 4.0, 1e-15);
}
END_TEST

int main(void)
{
    Suite *s = suite_create("calib");
    TCase *tc = tcase_create("core");
    tcase_add_test(tc, test_focal_table_3_3_and_eq_3_4);
    tcase_add_test(tc, test_nga_baseline_from_step_block);
    tcase_add_test(tc, test_sga_eqs_3_6_to_3_11);
    tcase_add_test(tc, test_plane_fit_with_outliers);
    tcase_add_test(tc, test_galvo_fit);
    tcase_add_test(tc, test_rigid_random_rotations);
    tcase_add_test(tc, test_rigid_reflection_and_degenerate);
    suite_add_tcase(s, tc);
    return racs_test_run(s);
}
