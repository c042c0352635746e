/* Calibration solvers (thesis 3.3, 3.4.2); see racs/calib.h. */
#include "racs/calib.h"
#include "linalg.h"

#include <math.h>

#define HALF_PI 1.57079632679489661923

int racs_calib_focal_from_lens(double image_diameter, double half_angle, double *f)
{
    if (!f) return RACS_EINVAL;
    if (!isfinite(image_diameter) || !isfinite(half_angle)) return RACS_ENONFINITE;
    if (!(image_diameter > 0.0) || !(half_angle > 0.0 && half_angle < HALF_PI)) return RACS_ERANGE;
    *f = 0.5 * image_diameter / tan(half_angle);
    return RACS_OK;
}

int racs_calib_focal_mean(const double *u, const double *tan_gamma, size_t n, double *f,
                          double *rms)
{
    if (!u || !tan_gamma || !f) return RACS_EINVAL;
    double s = 0.0;
    size_t m = 0;
    for (size_t i = 0; i < n; i++) {
        if (!isfinite(u[i]) || !isfinite(tan_gamma[i])) return RACS_ENONFINITE;
        if (fabs(tan_gamma[i]) > 1e-6) {
            s += fabs(u[i] / tan_gamma[i]);
            m++;
        }
    }
    if (m == 0) return RACS_EDEGENERATE;
    double fm = s / m, e = 0.0;
    for (size_t i = 0; i < n; i++)
        if (fabs(tan_gamma[i]) > 1e-6) {
            double r = fm * fabs(tan_gamma[i]) - fabs(u[i]);
            e += r * r;
        }
    *f = fm;
    if (rms) *rms = sqrt(e / m);
    return RACS_OK;
}

int racs_calib_error_samples(double f, const double *tan_gamma, const double *tan_beta,
                             const double *u, const double *v, size_t n, double *eu, double *ev)
{
    if (!tan_gamma || !tan_beta || !u || !v || !eu || !ev) return RACS_EINVAL;
    if (!isfinite(f)) return RACS_ENONFINITE;
    if (!(f > 0.0)) return RACS_ERANGE;
    for (size_t i = 0; i < n; i++)
        if (!isfinite(tan_gamma[i]) || !isfinite(tan_beta[i]) || !isfinite(u[i]) || !isfinite(v[i]))
            return RACS_ENONFINITE;
    for (size_t i = 0; i < n; i++) {
        eu[i] = f * tan_gamma[i] - u[i]; /* eq. 3-2 */
        ev[i] = f * tan_beta[i] - v[i];  /* eq. 3-3 */
    }
    return RACS_OK;
}

static int nga_args(double f, double alpha)
{
    if (!isfinite(f) || !isfinite(alpha)) return RACS_ENONFINITE;
    if (!(f > 0.0) || !(alpha > 0.0 && alpha < 2.0 * HALF_PI)) return RACS_ERANGE;
    return RACS_OK;
}

int racs_calib_nga_baseline(double f, double alpha, const double *u, const double *z, size_t n,
                            double *b, double *rms)
{
    if (!u || !z || !b) return RACS_EINVAL;
    int rc = nga_args(f, alpha);
    if (rc) return rc;
    if (n < 1) return RACS_EDEGENERATE;
    double fcot = f / tan(alpha), sww = 0.0, swz = 0.0;
    for (size_t i = 0; i < n; i++) {
        if (!isfinite(u[i]) || !isfinite(z[i])) return RACS_ENONFINITE;
        double den = fcot - u[i];
        if (fabs(den) < 1e-9 * f) return RACS_EDEGENERATE; /* stripe at the vanishing column */
        double w = f / den;                               /* z = b w */
        sww += w * w;
        swz += w * z[i];
    }
    if (!(sww > 0.0)) return RACS_EDEGENERATE;
    double bb = swz / sww, e = 0.0;
    if (!(bb > 0.0)) return RACS_EDEGENERATE;
    for (size_t i = 0; i < n; i++) {
        double r = bb * f / (fcot - u[i]) - z[i];
        e += r * r;
    }
    *b = bb;
    if (rms) *rms = sqrt(e / n);
    return RACS_OK;
}

int racs_calib_nga_stepblock(double f, double alpha, const double *u, const double *dz, size_t n,
                             double *b, double *z0, double *rms)
{
    if (!u || !dz || !b || !z0) return RACS_EINVAL;
    int rc = nga_args(f, alpha);
    if (rc) return rc;
    if (n < 2) return RACS_EDEGENERATE;
    double fcot = f / tan(alpha), sw = 0.0, sww = 0.0, sd = 0.0, swd = 0.0;
    for (size_t i = 0; i < n; i++) {
        if (!isfinite(u[i]) || !isfinite(dz[i])) return RACS_ENONFINITE;
        double den = fcot - u[i];
        if (fabs(den) < 1e-9 * f) return RACS_EDEGENERATE;
        double w = f / den;
        sw += w;
        sww += w * w;
        sd += dz[i];
        swd += w * dz[i];
    }
    /* b w_i - z0 = dz_i: normal equations in (b, z0) */
    double mw = sw / n, var = sww / n - mw * mw;
    if (!(var > 1e-14 * mw * mw)) return RACS_EDEGENERATE; /* all at one depth */
    double cov = swd / n - mw * sd / n;
    double bb = cov / var, zz = bb * mw - sd / n;
    if (!(bb > 0.0) || !isfinite(bb)) return RACS_EDEGENERATE;
    double e = 0.0;
    for (size_t i = 0; i < n; i++) {
        double r = bb * f / (fcot - u[i]) - (zz + dz[i]);
        e += r * r;
    }
    *b = bb;
    *z0 = zz;
    if (rms) *rms = sqrt(e / n);
    return RACS_OK;
}

int racs_calib_sga(double g, double alpha, double beta, double dh, double out[6])
{
    if (!out) return RACS_EINVAL;
    if (!isfinite(g) || !isfinite(alpha) || !isfinite(beta) || !isfinite(dh))
        return RACS_ENONFINITE;
    if (!(g > 0.0) || !(dh > 0.0) || !(alpha > 0.0 && alpha < HALF_PI) ||
        !(beta > 0.0 && beta < HALF_PI))
        return RACS_ERANGE;
    double gap = fabs(beta - alpha);
    if (!(gap > 1e-6)) return RACS_EDEGENERATE; /* one beam: 3-13, not solvable */
    double l = g / sin(alpha);                  /* 3-6 */
    double x = l * sin(gap) / sin(beta);        /* 3-11: sin(pi - beta) = sin beta */
    double rl = dh * cos(beta) / sin(gap);      /* 3-9: sin(pi/2 - beta) = cos beta */
    double r = rl - l;
    if (!(r > 0.0)) return RACS_EDEGENERATE;
    double z = r * sin(alpha), b_axis = r * cos(alpha); /* 3-7 with 3-8 */
    out[0] = l;
    out[1] = x;
    out[2] = r;
    out[3] = z;
    out[4] = b_axis;
    out[5] = b_axis - l * cos(alpha);
    return RACS_OK;
}

int racs_calib_sga_focal(double z, double b, double alpha, double u, double *f)
{
    if (!f) return RACS_EINVAL;
    if (!isfinite(z) || !isfinite(b) || !isfinite(alpha) || !isfinite(u)) return RACS_ENONFINITE;
    if (!(z > 0.0) || !(b > 0.0) || !(alpha > 0.0 && alpha < 2.0 * HALF_PI)) return RACS_ERANGE;
    double den = z / tan(alpha) - b;
    if (fabs(den) < 1e-9 * (z + b) || fabs(u) < 1e-9) return RACS_EDEGENERATE; /* spot on the axis */
    double ff = u * z / den;
    if (!(ff > 0.0)) return RACS_EDEGENERATE;
    *f = ff;
    return RACS_OK;
}

/* ---- plane fit ---- */

typedef struct {
    const double *p;
    size_t stride;
    const double *pl;
} plane_ctx;

static double plane_res(const void *ctx, size_t i)
{
    const plane_ctx *c = ctx;
    const double *q = c->p + i * c->stride;
    return c->pl[0] * q[0] + c->pl[1] * q[1] + c->pl[2] * q[2] - c->pl[3];
}

/* TLS plane of the masked points; RACS_OK or EDEGENERATE. */
static int tls_plane(const double *xyz, size_t stride, size_t n, const uint8_t *mask, double *pl,
                     size_t *m_out)
{
    double c[3] = {0, 0, 0};
    size_t m = 0;
    for (size_t i = 0; i < n; i++)
        if (!mask || mask[i]) {
            for (int k = 0; k < 3; k++) c[k] += xyz[i * stride + k];
            m++;
        }
    if (m < 3) return RACS_EDEGENERATE;
    for (int k = 0; k < 3; k++) c[k] /= m;
    double cov[9] = {0};
    for (size_t i = 0; i < n; i++)
        if (!mask || mask[i]) {
            double d[3];
            for (int k = 0; k < 3; k++) d[k] = xyz[i * stride + k] - c[k];
            for (int r = 0; r < 3; r++)
                for (int k = 0; k < 3; k++) cov[r * 3 + k] += d[r] * d[k];
        }
    double ev[3], V[9];
    racs_la_symeig(cov, 3, ev, V);
    if (!(ev[1] > 1e-12 * ev[2]) || !(ev[2] > 0.0)) return RACS_EDEGENERATE; /* collinear */
    double nrm[3] = {V[0], V[3], V[6]};
    double d = nrm[0] * c[0] + nrm[1] * c[1] + nrm[2] * c[2];
    if (d < 0) {
        d = -d;
        for (int k = 0; k < 3; k++) nrm[k] = -nrm[k];
    }
    for (int k = 0; k < 3; k++) pl[k] = nrm[k];
    pl[3] = d;
    *m_out = m;
    return RACS_OK;
}

int racs_calib_fit_plane(const double *xyz, size_t stride, size_t n, double k_sigma,
                         double min_tol, int max_iter, double plane[4], double *rms,
                         size_t *n_inliers, uint8_t *inliers)
{
    if (!xyz || !plane) return RACS_EINVAL;
    if (stride < 3) return RACS_ESIZE;
    if (!isfinite(k_sigma) || !isfinite(min_tol)) return RACS_ENONFINITE;
    if (!(k_sigma > 0.0) || min_tol < 0.0 || max_iter < 0) return RACS_ERANGE;
    for (size_t i = 0; i < n; i++)
        if (!isfinite(xyz[i * stride]) || !isfinite(xyz[i * stride + 1]) ||
            !isfinite(xyz[i * stride + 2]))
            return RACS_ENONFINITE;
    double pl[4];
    size_t m;
    int rc = tls_plane(xyz, stride, n, NULL, pl, &m);
    if (rc) return rc;
    /* No buffer for a mask: each round recomputes the residuals against the
     * current plane (ctx points at pl, which every round updates). */
    plane_ctx ctx = {xyz, stride, pl};
    for (int it = 0; it < max_iter; it++) {
        double med = racs_la_abs_median(plane_res, &ctx, n, NULL);
        double tol = k_sigma * 1.4826 * med;
        if (tol < min_tol) tol = min_tol;
        /* refit on the points within tol of the current plane */
        double c[3] = {0, 0, 0}, cov[9] = {0};
        size_t mm = 0;
        for (size_t i = 0; i < n; i++)
            if (fabs(plane_res(&ctx, i)) <= tol) {
                for (int k = 0; k < 3; k++) c[k] += xyz[i * stride + k];
                mm++;
            }
        if (mm < 3) return RACS_EDEGENERATE;
        for (int k = 0; k < 3; k++) c[k] /= mm;
        for (size_t i = 0; i < n; i++)
            if (fabs(plane_res(&ctx, i)) <= tol) {
                double d[3];
                for (int k = 0; k < 3; k++) d[k] = xyz[i * stride + k] - c[k];
                for (int r = 0; r < 3; r++)
                    for (int k = 0; k < 3; k++) cov[r * 3 + k] += d[r] * d[k];
            }
        double ev[3], V[9];
        racs_la_symeig(cov, 3, ev, V);
        if (!(ev[1] > 1e-12 * ev[2]) || !(ev[2] > 0.0)) return RACS_EDEGENERATE;
        double nrm[3] = {V[0], V[3], V[6]};
        double d = nrm[0] * c[0] + nrm[1] * c[1] + nrm[2] * c[2];
        if (d < 0) {
            d = -d;
            for (int k = 0; k < 3; k++) nrm[k] = -nrm[k];
        }
        double change = fabs(d - pl[3]) + fabs(nrm[0] - pl[0]) + fabs(nrm[1] - pl[1]) +
                        fabs(nrm[2] - pl[2]);
        for (int k = 0; k < 3; k++) pl[k] = nrm[k];
        pl[3] = d;
        m = mm;
        if (change < 1e-13 * (1.0 + d)) break;
    }
    /* final inlier set and residual against the final plane */
    double tol = min_tol;
    if (max_iter > 0) {
        double med = racs_la_abs_median(plane_res, &ctx, n, NULL);
        tol = k_sigma * 1.4826 * med;
        if (tol < min_tol) tol = min_tol;
    }
    double e = 0.0;
    m = 0;
    for (size_t i = 0; i < n; i++) {
        double r = plane_res(&ctx, i);
        int in = max_iter == 0 || fabs(r) <= tol;
        if (inliers) inliers[i] = (uint8_t)in;
        if (in) {
            e += r * r;
            m++;
        }
    }
    for (int k = 0; k < 4; k++) plane[k] = pl[k];
    if (rms) *rms = m ? sqrt(e / m) : 0.0;
    if (n_inliers) *n_inliers = m;
    return RACS_OK;
}

/* ---- galvanometer ---- */

static void cross3(const double *a, const double *b, double *o)
{
    o[0] = a[1] * b[2] - a[2] * b[1];
    o[1] = a[2] * b[0] - a[0] * b[2];
    o[2] = a[0] * b[1] - a[1] * b[0];
}

static double dot3(const double *a, const double *b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

/* Mechanical angle of a plane: half its normal's angle from e1 towards e2
 * (the normal oriented towards e1 first, since a fitted normal's sign is free). */
static double plane_mech(const double *p, const double *e1, const double *e2)
{
    double c = dot3(p, e1), s = dot3(p, e2);
    if (c < 0) {
        c = -c;
        s = -s;
    }
    return 0.5 * atan2(s, c);
}

int racs_calib_fit_galvo(const double *planes, const double *cmd, size_t n, double cmd_zero,
                         const double n_nominal[3], double axis_point[3], double axis_dir[3],
                         double e1_out[3], double *scale, double *offset, double *rms_rad,
                         double *rms_dist)
{
    if (!planes || !cmd || !n_nominal || !axis_point || !axis_dir || !e1_out || !scale || !offset)
        return RACS_EINVAL;
    if (!isfinite(cmd_zero) || !isfinite(n_nominal[0]) || !isfinite(n_nominal[1]) ||
        !isfinite(n_nominal[2]))
        return RACS_ENONFINITE;
    if (n < 3) return RACS_EDEGENERATE;
    double S[9] = {0}, sb[3] = {0, 0, 0};
    for (size_t i = 0; i < n; i++) {
        const double *p = planes + 4 * i;
        for (int k = 0; k < 4; k++)
            if (!isfinite(p[k])) return RACS_ENONFINITE;
        if (!isfinite(cmd[i])) return RACS_ENONFINITE;
        double l = sqrt(dot3(p, p));
        if (!(l > 0.0)) return RACS_EDEGENERATE;
        double nn[3] = {p[0] / l, p[1] / l, p[2] / l};
        for (int r = 0; r < 3; r++)
            for (int k = 0; k < 3; k++) S[r * 3 + k] += nn[r] * nn[k];
    }
    double ev[3], V[9];
    racs_la_symeig(S, 3, ev, V);
    /* normals must span a plane (not all parallel: a single laser plane) */
    if (!(ev[1] > 1e-10 * ev[2])) return RACS_EDEGENERATE;
    double w[3] = {V[0], V[3], V[6]};
    double dn = dot3(n_nominal, w);
    double e1[3] = {n_nominal[0] - dn * w[0], n_nominal[1] - dn * w[1], n_nominal[2] - dn * w[2]};
    double el = sqrt(dot3(e1, e1));
    if (!(el > 1e-6 * sqrt(dot3(n_nominal, n_nominal)))) return RACS_EDEGENERATE;
    for (int k = 0; k < 3; k++) e1[k] /= el;
    /* axis point: n_i.a = d_i for all i and w.a = 0 */
    double A[9], B[3] = {0, 0, 0};
    for (int r = 0; r < 3; r++)
        for (int k = 0; k < 3; k++) A[r * 3 + k] = w[r] * w[k];
    for (size_t i = 0; i < n; i++) {
        const double *p = planes + 4 * i;
        double l = sqrt(dot3(p, p));
        double nn[3] = {p[0] / l, p[1] / l, p[2] / l}, d = p[3] / l;
        if (dot3(nn, e1) < 0) { /* orient like the nominal normal */
            for (int k = 0; k < 3; k++) nn[k] = -nn[k];
            d = -d;
        }
        for (int r = 0; r < 3; r++) {
            for (int k = 0; k < 3; k++) A[r * 3 + k] += nn[r] * nn[k];
            sb[r] += nn[r] * d;
        }
    }
    for (int k = 0; k < 3; k++) B[k] = sb[k];
    double a[3];
    if (!racs_la_solve3(A, B, 1e-12, a)) return RACS_EDEGENERATE;
    for (int pass = 0; pass < 2; pass++) {
        double e2[3];
        cross3(w, e1, e2);
        double sc = 0, scc = 0, sm = 0, scm = 0;
        for (size_t i = 0; i < n; i++) {
            double mech = plane_mech(planes + 4 * i, e1, e2), c = cmd[i] - cmd_zero;
            sc += c;
            scc += c * c;
            sm += mech;
            scm += c * mech;
        }
        double var = scc / n - (sc / n) * (sc / n);
        if (!(var > 0.0)) return RACS_EDEGENERATE; /* one command only */
        double k = (scm / n - (sc / n) * (sm / n)) / var;
        double o = sm / n - k * sc / n;
        if (k < 0 && pass == 0) { /* flip the axis so that scale > 0 */
            for (int q = 0; q < 3; q++) w[q] = -w[q];
            continue;
        }
        double e = 0, ed = 0;
        for (size_t i = 0; i < n; i++) {
            const double *p = planes + 4 * i;
            double r = plane_mech(p, e1, e2) - (k * (cmd[i] - cmd_zero) + o);
            e += r * r;
            double rd = (dot3(p, a) - p[3]) / sqrt(dot3(p, p));
            ed += rd * rd;
        }
        for (int q = 0; q < 3; q++) {
            axis_point[q] = a[q];
            axis_dir[q] = w[q];
            e1_out[q] = e1[q];
        }
        *scale = k;
        *offset = o;
        if (rms_rad) *rms_rad = sqrt(e / n);
        if (rms_dist) *rms_dist = sqrt(ed / n);
        return RACS_OK;
    }
    return RACS_EDEGENERATE;
}

/* ---- rigid / similarity transform (Horn 1987, unit quaternions) ---- */

int racs_calib_rigid(const double *src, size_t src_stride, const double *dst, size_t dst_stride,
                     size_t n, int with_scale, double R[9], double t[3], double *scale,
                     double *rms)
{
    if (!src || !dst || !R || !t) return RACS_EINVAL;
    if (src_stride < 3 || dst_stride < 3) return RACS_ESIZE;
    if (n < 3) return RACS_EDEGENERATE;
    double cs[3] = {0, 0, 0}, cd[3] = {0, 0, 0};
    for (size_t i = 0; i < n; i++)
        for (int k = 0; k < 3; k++) {
            double a = src[i * src_stride + k], b = dst[i * dst_stride + k];
            if (!isfinite(a) || !isfinite(b)) return RACS_ENONFINITE;
            cs[k] += a;
            cd[k] += b;
        }
    for (int k = 0; k < 3; k++) {
        cs[k] /= n;
        cd[k] /= n;
    }
    double M[9] = {0}, C[9] = {0}, ss = 0.0;
    for (size_t i = 0; i < n; i++) {
        double a[3], b[3];
        for (int k = 0; k < 3; k++) {
            a[k] = src[i * src_stride + k] - cs[k];
            b[k] = dst[i * dst_stride + k] - cd[k];
        }
        for (int r = 0; r < 3; r++)
            for (int k = 0; k < 3; k++) {
                M[r * 3 + k] += a[r] * b[k];
                C[r * 3 + k] += a[r] * a[k];
            }
        ss += dot3(a, a);
    }
    double ev[4], V[16];
    racs_la_symeig(C, 3, ev, V);
    if (!(ev[1] > 1e-12 * ev[2]) || !(ev[2] > 0.0)) return RACS_EDEGENERATE; /* collinear */
    double Sxx = M[0], Sxy = M[1], Sxz = M[2], Syx = M[3], Syy = M[4], Syz = M[5], Szx = M[6],
           Szy = M[7], Szz = M[8];
    double N[16] = {Sxx + Syy + Szz, Syz - Szy,        Szx - Sxz,        Sxy - Syx,
                    Syz - Szy,       Sxx - Syy - Szz,  Sxy + Syx,        Szx + Sxz,
                    Szx - Sxz,       Sxy + Syx,        -Sxx + Syy - Szz, Syz + Szy,
                    Sxy - Syx,       Szx + Sxz,        Syz + Szy,        -Sxx - Syy + Szz};
    racs_la_symeig(N, 4, ev, V);
    /* a unique best rotation needs a gap between the two largest eigenvalues */
    if (!(ev[3] - ev[2] > 1e-12 * (fabs(ev[3]) + fabs(ev[0])))) return RACS_EDEGENERATE;
    double q0 = V[0 * 4 + 3], qx = V[1 * 4 + 3], qy = V[2 * 4 + 3], qz = V[3 * 4 + 3];
    double Rm[9] = {q0 * q0 + qx * qx - qy * qy - qz * qz, 2 * (qx * qy - q0 * qz),
                    2 * (qx * qz + q0 * qy),               2 * (qy * qx + q0 * qz),
                    q0 * q0 - qx * qx + qy * qy - qz * qz, 2 * (qy * qz - q0 * qx),
                    2 * (qz * qx - q0 * qy),               2 * (qz * qy + q0 * qx),
                    q0 * q0 - qx * qx - qy * qy + qz * qz};
    double s = with_scale ? ev[3] / ss : 1.0; /* Umeyama: sum b.(R a) / sum |a|^2 */
    if (!(s > 0.0)) return RACS_EDEGENERATE;
    double tt[3];
    for (int r = 0; r < 3; r++)
        tt[r] = cd[r] - s * (Rm[r * 3] * cs[0] + Rm[r * 3 + 1] * cs[1] + Rm[r * 3 + 2] * cs[2]);
    double e = 0.0;
    for (size_t i = 0; i < n; i++) {
        const double *a = src + i * src_stride, *b = dst + i * dst_stride;
        for (int r = 0; r < 3; r++) {
            double p = s * (Rm[r * 3] * a[0] + Rm[r * 3 + 1] * a[1] + Rm[r * 3 + 2] * a[2]) + tt[r];
            e += (p - b[r]) * (p - b[r]);
        }
    }
    for (int k = 0; k < 9; k++) R[k] = Rm[k];
    for (int k = 0; k < 3; k++) t[k] = tt[k];
    if (scale) *scale = s;
    if (rms) *rms = sqrt(e / n);
    return RACS_OK;
}

int racs_calib_transform_apply(const double R[9], const double t[3], double s, const double *xyz,
                               size_t stride, size_t n, double *out, size_t out_stride)
{
    if (!R || !t || (n && (!xyz || !out))) return RACS_EINVAL;
    if (stride < 3 || out_stride < 3) return RACS_ESIZE;
    for (int k = 0; k < 9; k++)
        if (!isfinite(R[k])) return RACS_ENONFINITE;
    if (!isfinite(t[0]) || !isfinite(t[1]) || !isfinite(t[2]) || !isfinite(s)) return RACS_ENONFINITE;
    for (size_t i = 0; i < n; i++) {
        const double *a = xyz + i * stride;
        double p[3];
        for (int r = 0; r < 3; r++)
            p[r] = s * (R[r * 3] * a[0] + R[r * 3 + 1] * a[1] + R[r * 3 + 2] * a[2]) + t[r];
        double *o = out + i * out_stride;
        o[0] = p[0];
        o[1] = p[1];
        o[2] = p[2];
    }
    return RACS_OK;
}
