/* Triangulation Models I-III (thesis 2.3.1, appendices A, B) and the general
 * camera-ray / laser-plane form with its table-driven fast path. */
#include "racs/triangulate.h"
#include "camera_impl.h"

#include <math.h>
#include <stdlib.h>

#define HALF_PI 1.57079632679489661923

static int finite3(const double *p) { return isfinite(p[0]) && isfinite(p[1]) && isfinite(p[2]); }

/* ---------------- Model I ---------------- */

static int model1_args(double f1, double f2, double t1, double t2, double bx)
{
    if (!isfinite(f1) || !isfinite(f2) || !isfinite(t1) || !isfinite(t2) || !isfinite(bx))
        return RACS_ENONFINITE;
    if (!(f1 > 0.0) || !(f2 > 0.0) || !(fabs(t1) < HALF_PI) || !(fabs(t2) < HALF_PI))
        return RACS_ERANGE;
    if (bx == 0.0) return RACS_EDEGENERATE;
    return RACS_OK;
}

/* R = M(theta) R' with M of eq. 2-2 (rotation about Y). */
static void rot_y(double t, const double *in, double *out)
{
    double c = cos(t), s = sin(t);
    out[0] = c * in[0] - s * in[2];
    out[1] = in[1];
    out[2] = s * in[0] + c * in[2];
}

long racs_triangulate_model1(double f1, double f2, double theta1, double theta2, double baseline,
                             const double *uv1, size_t uv1_stride, const double *uv2,
                             size_t uv2_stride, size_t n, double *xyz, size_t xyz_stride,
                             double *skew, uint8_t *valid)
{
    if (n && (!uv1 || !uv2 || !xyz)) return RACS_EINVAL;
    if (uv1_stride < 2 || uv2_stride < 2 || xyz_stride < 3) return RACS_ESIZE;
    int rc = model1_args(f1, f2, theta1, theta2, baseline);
    if (rc) return rc;
    long nv = 0;
    for (size_t i = 0; i < n; i++) {
        const double *a1 = uv1 + i * uv1_stride, *a2 = uv2 + i * uv2_stride;
        double *o = xyz + i * xyz_stride;
        double r1p[3] = {a1[0], a1[1], f1}, r2p[3] = {a2[0], a2[1], f2}, r1[3], r2[3];
        int ok = isfinite(a1[0]) && isfinite(a1[1]) && isfinite(a2[0]) && isfinite(a2[1]);
        double e = NAN;
        o[0] = o[1] = o[2] = NAN;
        if (ok) {
            rot_y(theta1, r1p, r1);
            rot_y(theta2, r2p, r2);
            double A = r1[0] * r1[0] + r1[1] * r1[1] + r1[2] * r1[2];
            double B = r2[0] * r2[0] + r2[1] * r2[1] + r2[2] * r2[2];
            double C = r1[0] * r2[0] + r1[1] * r2[1] + r1[2] * r2[2];
            double d1 = r1[0] * baseline, d2 = r2[0] * baseline; /* R_d = (baseline, 0, 0) */
            double det = A * B - C * C;
            ok = det > 1e-12 * A * B; /* rays more than ~1 urad apart */
            if (ok) {
                double s1 = (d1 * B - d2 * C) / det; /* appendix A */
                double s2 = (C * d1 - A * d2) / det;
                ok = s1 > 0.0 && s2 > 0.0;
                if (ok) {
                    double ev[3];
                    for (int k = 0; k < 3; k++) {
                        double rd = k == 0 ? baseline : 0.0;
                        ev[k] = s1 * r1[k] - s2 * r2[k] - rd;         /* eq. 2-4 */
                        o[k] = 0.5 * (s1 * r1[k] + s2 * r2[k] + rd);  /* eq. 2-6 */
                    }
                    e = sqrt(ev[0] * ev[0] + ev[1] * ev[1] + ev[2] * ev[2]);
                    ok = finite3(o) && isfinite(e);
                }
            }
        }
        if (!ok) o[0] = o[1] = o[2] = e = NAN;
        if (skew) skew[i] = e;
        if (valid) valid[i] = (uint8_t)ok;
        nv += ok;
    }
    return nv;
}

long racs_triangulate_model1_project(double f1, double f2, double theta1, double theta2,
                                     double baseline, const double *xyz, size_t xyz_stride,
                                     size_t n, double *uv1, size_t uv1_stride, double *uv2,
                                     size_t uv2_stride, uint8_t *valid)
{
    if (n && (!uv1 || !uv2 || !xyz)) return RACS_EINVAL;
    if (uv1_stride < 2 || uv2_stride < 2 || xyz_stride < 3) return RACS_ESIZE;
    int rc = model1_args(f1, f2, theta1, theta2, baseline);
    if (rc) return rc;
    long nv = 0;
    for (size_t i = 0; i < n; i++) {
        const double *p = xyz + i * xyz_stride;
        double *o1 = uv1 + i * uv1_stride, *o2 = uv2 + i * uv2_stride;
        double q1[3], q2[3], t[3] = {p[0] - baseline, p[1], p[2]};
        rot_y(-theta1, p, q1); /* R' = M^T R */
        rot_y(-theta2, t, q2);
        int ok = finite3(p) && q1[2] > 0.0 && q2[2] > 0.0;
        if (ok) {
            o1[0] = f1 * q1[0] / q1[2];
            o1[1] = f1 * q1[1] / q1[2];
            o2[0] = f2 * q2[0] / q2[2];
            o2[1] = f2 * q2[1] / q2[2];
        } else {
            o1[0] = o1[1] = o2[0] = o2[1] = NAN;
        }
        if (valid) valid[i] = (uint8_t)ok;
        nv += ok;
    }
    return nv;
}

/* ---------------- Model II ---------------- */

static int model2_args(double f, double b)
{
    if (!isfinite(f) || !isfinite(b)) return RACS_ENONFINITE;
    if (!(f > 0.0) || !(b > 0.0)) return RACS_ERANGE;
    return RACS_OK;
}

long racs_triangulate_model2(double f, double b, double alpha, const double *uv, size_t uv_stride,
                             size_t n, double *xyz, size_t xyz_stride, uint8_t *valid)
{
    if (n && (!uv || !xyz)) return RACS_EINVAL;
    if (uv_stride < 2 || xyz_stride < 3) return RACS_ESIZE;
    int rc = model2_args(f, b);
    if (rc) return rc;
    if (!isfinite(alpha)) return RACS_ENONFINITE;
    if (!(alpha > 0.0 && alpha < 2.0 * HALF_PI)) return RACS_ERANGE;
    double fcot = f * cos(alpha) / sin(alpha);
    long nv = 0;
    for (size_t i = 0; i < n; i++) {
        const double *a = uv + i * uv_stride;
        double *o = xyz + i * xyz_stride;
        double den = fcot - a[0];
        int ok = isfinite(a[0]) && isfinite(a[1]) && fabs(den) > 1e-12 * f;
        if (ok) {
            double s = b / den; /* eq. 2-8 */
            o[0] = s * a[0];
            o[1] = s * a[1];
            o[2] = s * f;
            ok = o[2] > 0.0 && finite3(o);
        }
        if (!ok) o[0] = o[1] = o[2] = NAN;
        if (valid) valid[i] = (uint8_t)ok;
        nv += ok;
    }
    return nv;
}

long racs_triangulate_model2_project(double f, double b, const double *xyz, size_t xyz_stride,
                                     size_t n, double *uva, size_t uva_stride, uint8_t *valid)
{
    if (n && (!uva || !xyz)) return RACS_EINVAL;
    if (uva_stride < 3 || xyz_stride < 3) return RACS_ESIZE;
    int rc = model2_args(f, b);
    if (rc) return rc;
    long nv = 0;
    for (size_t i = 0; i < n; i++) {
        const double *p = xyz + i * xyz_stride;
        double *o = uva + i * uva_stride;
        int ok = finite3(p) && p[2] > 0.0;
        if (ok) {
            o[0] = f * p[0] / p[2]; /* appendix B: u/f = x/z, v/f = y/z */
            o[1] = f * p[1] / p[2];
            o[2] = atan2(p[2], p[0] + b); /* tan(alpha) = z / (x + b) */
        } else {
            o[0] = o[1] = o[2] = NAN;
        }
        if (valid) valid[i] = (uint8_t)ok;
        nv += ok;
    }
    return nv;
}

int racs_triangulate_model2_plane(double b, double alpha, double plane[4])
{
    if (!plane) return RACS_EINVAL;
    if (!isfinite(b) || !isfinite(alpha)) return RACS_ENONFINITE;
    if (!(alpha > 0.0 && alpha < 2.0 * HALF_PI)) return RACS_ERANGE;
    /* The plane through (-b, 0, 0) containing Y and the direction (cos a, 0, sin a). */
    plane[0] = sin(alpha);
    plane[1] = 0.0;
    plane[2] = -cos(alpha);
    plane[3] = -b * sin(alpha);
    return RACS_OK;
}

/* ---------------- Model III ---------------- */

static int model3_args(double f, double d, double l)
{
    if (!isfinite(f) || !isfinite(d) || !isfinite(l)) return RACS_ENONFINITE;
    if (!(f > 0.0) || !(l > f)) return RACS_ERANGE;
    if (d == 0.0) return RACS_EDEGENERATE;
    return RACS_OK;
}

long racs_triangulate_model3(double f, double d, double l, double theta, const double *p,
                             size_t p_stride, size_t n, double *xz, size_t xz_stride,
                             uint8_t *valid)
{
    if (n && (!p || !xz)) return RACS_EINVAL;
    if (p_stride < 1 || xz_stride < 2) return RACS_ESIZE;
    int rc = model3_args(f, d, l);
    if (rc) return rc;
    if (!isfinite(theta)) return RACS_ENONFINITE;
    if (!(fabs(theta) < HALF_PI)) return RACS_ERANGE;
    double t = tan(theta), qd = d * t - 2.0 * l;
    if (fabs(qd) < 1e-12 * (fabs(d * t) + 2.0 * l)) return RACS_EDEGENERATE;
    double q = (2.0 * l * t + d) / qd;
    double k = (l - f) / (f * l);
    long nv = 0;
    for (size_t i = 0; i < n; i++) {
        double pi_ = p[i * p_stride];
        double *o = xz + i * xz_stride;
        int ok = isfinite(pi_);
        if (ok) {
            double den_z = pi_ * k + q, den_x = pi_ + q / k; /* eq. 2-11 */
            ok = fabs(den_z) > 1e-15 && fabs(den_x) > 1e-15 * (fabs(pi_) + fabs(q / k));
            if (ok) {
                o[0] = d * pi_ / den_x;
                o[1] = -d / den_z;
                ok = isfinite(o[0]) && isfinite(o[1]) && o[1] > 0.0;
            }
        }
        if (!ok) o[0] = o[1] = NAN;
        if (valid) valid[i] = (uint8_t)ok;
        nv += ok;
    }
    return nv;
}

long racs_triangulate_model3_project(double f, double d, double l, const double *xz,
                                     size_t xz_stride, size_t n, double *ptheta,
                                     size_t ptheta_stride, uint8_t *valid)
{
    if (n && (!ptheta || !xz)) return RACS_EINVAL;
    if (ptheta_stride < 2 || xz_stride < 2) return RACS_ESIZE;
    int rc = model3_args(f, d, l);
    if (rc) return rc;
    double k = (l - f) / (f * l);
    long nv = 0;
    for (size_t i = 0; i < n; i++) {
        const double *a = xz + i * xz_stride;
        double *o = ptheta + i * ptheta_stride;
        int ok = isfinite(a[0]) && isfinite(a[1]) && a[1] > 0.0;
        if (ok) {
            double q = (a[0] - d) / a[1];          /* from the z part of eq. 2-11 */
            double den = q * d - 2.0 * l;
            ok = fabs(den) > 1e-15 * (fabs(q * d) + 2.0 * l);
            if (ok) {
                o[0] = -a[0] / (a[1] * k);          /* x/z = -p (l - f) / (f l) */
                o[1] = atan((d + 2.0 * l * q) / den);
            }
        }
        if (!ok) o[0] = o[1] = NAN;
        if (valid) valid[i] = (uint8_t)ok;
        nv += ok;
    }
    return nv;
}

/* ---------------- general form ---------------- */

static int plane_check(const double *pl)
{
    if (!isfinite(pl[0]) || !isfinite(pl[1]) || !isfinite(pl[2]) || !isfinite(pl[3]))
        return RACS_ENONFINITE;
    if (pl[0] == 0.0 && pl[1] == 0.0 && pl[2] == 0.0) return RACS_EDEGENERATE;
    return RACS_OK;
}

/* Ray (x, y, 1) meets the plane; 1 when valid. */
static inline int ray_plane(const double *pl, double nn2, double x, double y, const double *off,
                            double *o)
{
    double den = pl[0] * x + pl[1] * y + pl[2];
    double s = pl[3] / den;
    /* sin(angle between ray and plane) > 1e-9 and in front of the camera */
    int ok = den * den > 1e-18 * nn2 * (x * x + y * y + 1.0) && s > 0.0;
    o[0] = s * x + off[0];
    o[1] = s * y + off[1];
    o[2] = s + off[2];
    ok = ok && isfinite(o[0]) && isfinite(o[1]) && isfinite(o[2]);
    if (!ok) o[0] = o[1] = o[2] = NAN;
    return ok;
}

static const double zero3[3] = {0.0, 0.0, 0.0};

long racs_triangulate_rayplane(const double plane[4], const double *xy, size_t xy_stride, size_t n,
                               const double offset[3], double *xyz, size_t xyz_stride,
                               uint8_t *valid)
{
    if (!plane || (n && (!xy || !xyz))) return RACS_EINVAL;
    if (xy_stride < 2 || xyz_stride < 3) return RACS_ESIZE;
    int rc = plane_check(plane);
    if (rc) return rc;
    if (offset && !finite3(offset)) return RACS_ENONFINITE;
    const double *off = offset ? offset : zero3;
    double nn2 = plane[0] * plane[0] + plane[1] * plane[1] + plane[2] * plane[2];
    long nv = 0;
    for (size_t i = 0; i < n; i++) {
        const double *a = xy + i * xy_stride;
        int ok = ray_plane(plane, nn2, a[0], a[1], off, xyz + i * xyz_stride);
        if (valid) valid[i] = (uint8_t)ok;
        nv += ok;
    }
    return nv;
}

int racs_triangulate_galvo_plane(const double axis_point[3], const double axis_dir[3],
                                 const double n_ref[3], double scale, double cmd_zero,
                                 double offset, double max_mech, double cmd, double plane[4])
{
    if (!axis_point || !axis_dir || !n_ref || !plane) return RACS_EINVAL;
    if (!finite3(axis_point) || !finite3(axis_dir) || !finite3(n_ref) || !isfinite(scale) ||
        !isfinite(cmd_zero) || !isfinite(offset) || !isfinite(max_mech) || !isfinite(cmd))
        return RACS_ENONFINITE;
    double wl = sqrt(axis_dir[0] * axis_dir[0] + axis_dir[1] * axis_dir[1] +
                     axis_dir[2] * axis_dir[2]);
    if (!(wl > 0.0)) return RACS_EDEGENERATE;
    double w[3] = {axis_dir[0] / wl, axis_dir[1] / wl, axis_dir[2] / wl};
    double dn = n_ref[0] * w[0] + n_ref[1] * w[1] + n_ref[2] * w[2];
    double e1[3] = {n_ref[0] - dn * w[0], n_ref[1] - dn * w[1], n_ref[2] - dn * w[2]};
    double el = sqrt(e1[0] * e1[0] + e1[1] * e1[1] + e1[2] * e1[2]);
    double nl = sqrt(n_ref[0] * n_ref[0] + n_ref[1] * n_ref[1] + n_ref[2] * n_ref[2]);
    if (!(el > 1e-6 * nl)) return RACS_EDEGENERATE;
    double mech = scale * (cmd - cmd_zero) + offset;
    if (!(fabs(mech) <= max_mech)) return RACS_ERANGE;
    for (int k = 0; k < 3; k++) e1[k] /= el;
    double e2[3] = {w[1] * e1[2] - w[2] * e1[1], w[2] * e1[0] - w[0] * e1[2],
                    w[0] * e1[1] - w[1] * e1[0]};
    double c = cos(2.0 * mech), s = sin(2.0 * mech); /* optical = 2 x mechanical */
    for (int k = 0; k < 3; k++) plane[k] = c * e1[k] + s * e2[k];
    plane[3] = plane[0] * axis_point[0] + plane[1] * axis_point[1] + plane[2] * axis_point[2];
    return RACS_OK;
}

int racs_triangulate_motion_offset(const double dir[3], double speed, double t, double t0,
                                   double offset[3])
{
    if (!dir || !offset) return RACS_EINVAL;
    if (!finite3(dir) || !isfinite(speed) || !isfinite(t) || !isfinite(t0)) return RACS_ENONFINITE;
    double l = sqrt(dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]);
    if (!(l > 0.0)) return RACS_EDEGENERATE;
    double s = -speed * (t - t0) / l;
    for (int k = 0; k < 3; k++) offset[k] = s * dir[k];
    return RACS_OK;
}

/* ---------------- the camera-bound fast path ---------------- */

struct racs_rayplane {
    racs_camera cam;        /* private copy; cam.map points at our own copy */
    int refine;
    int lnu, lnv;           /* table nodes */
    double u_lo, v_lo, step, inv_step;
    double ifx, ify, cx, cy;  /* 1/f and the principal point: no division per point */
    double *lut;            /* 2 doubles per node: undistorted x, y (NaN where undefined) */
};

racs_rayplane_config racs_rayplane_config_default(void)
{
    racs_rayplane_config c;
    c.lut_step_px = 4;
    c.refine_iters = 1;
    return c;
}

int racs_rayplane_create(const racs_camera *cam, const racs_rayplane_config *cfg,
                         racs_rayplane **out)
{
    if (!cam || !cfg || !out) return RACS_EINVAL;
    if (cfg->lut_step_px < 0 || cfg->refine_iters < 0 || cfg->lut_step_px > 4096) return RACS_ERANGE;
    racs_rayplane *rp = calloc(1, sizeof *rp);
    if (!rp) return RACS_ENOMEM;
    rp->cam = *cam;
    rp->cam.map = NULL;
    if (cam->map) {
        size_t m = 2u * (size_t)cam->map_nu * (size_t)cam->map_nv;
        rp->cam.map = malloc(m * sizeof(double));
        if (!rp->cam.map) {
            free(rp);
            return RACS_ENOMEM;
        }
        for (size_t i = 0; i < m; i++) rp->cam.map[i] = cam->map[i];
    }
    rp->refine = cfg->refine_iters;
    rp->ifx = 1.0 / cam->cfg.fx;
    rp->ify = 1.0 / cam->cfg.fy;
    rp->cx = cam->cfg.cx;
    rp->cy = cam->cfg.cy;
    if (cfg->lut_step_px > 0) {
        double st = cfg->lut_step_px;
        rp->step = st;
        rp->inv_step = 1.0 / st;
        rp->u_lo = rp->v_lo = -1.0;
        rp->lnu = (int)ceil((cam->cfg.width + 1.0) / st) + 2;
        rp->lnv = (int)ceil((cam->cfg.height + 1.0) / st) + 2;
        rp->lut = malloc(sizeof(double) * 2u * (size_t)rp->lnu * (size_t)rp->lnv);
        if (!rp->lut) {
            free(rp->cam.map);
            free(rp);
            return RACS_ENOMEM;
        }
        for (int j = 0; j < rp->lnv; j++)
            for (int i = 0; i < rp->lnu; i++) {
                double xd, yd, x = NAN, y = NAN;
                racs_cam_pixel_to_distorted(&rp->cam, rp->u_lo + i * st, rp->v_lo + j * st, &xd, &yd);
                if (!racs_cam_newton(&rp->cam, xd, yd, xd, yd, 50, &x, &y)) x = y = NAN;
                double *q = rp->lut + 2 * ((size_t)j * rp->lnu + i);
                q[0] = x;
                q[1] = y;
            }
    }
    *out = rp;
    return RACS_OK;
}

int racs_rayplane_create_simple(const racs_camera *cam, int lut_step_px, int refine_iters,
                                racs_rayplane **out)
{
    racs_rayplane_config c;
    c.lut_step_px = lut_step_px;
    c.refine_iters = refine_iters;
    return racs_rayplane_create(cam, &c, out);
}

void racs_rayplane_destroy(racs_rayplane *rp)
{
    if (!rp) return;
    free(rp->cam.map);
    free(rp->lut);
    free(rp);
}

static int rp_args(const racs_rayplane *rp, const double *plane, const double *offset)
{
    if (!rp || !plane) return RACS_EINVAL;
    int rc = plane_check(plane);
    if (rc) return rc;
    if (offset && !finite3(offset)) return RACS_ENONFINITE;
    return RACS_OK;
}

/* The batch kernel. Points are handled in blocks: a scalar pass gathers the
 * pixels and the table start points (the only data-dependent loads), then a
 * branch-free pass over contiguous block arrays does the Newton step and the
 * intersection, which the compiler can vectorise; a last pass scatters to the
 * caller's strided output. Pixels outside the table take the exact path in
 * the first pass. */
enum { RP_BLOCK = 64 };

static long rp_kernel(const racs_rayplane *rp, const double *pl, const double *a, size_t sa,
                      const double *b, size_t sb, double bstart, double bstep, int swap,
                      size_t n, const double *off, double *xyz, size_t xyz_stride, uint8_t *valid)
{
    const racs_camera *c = &rp->cam;
    const double *k = c->cfg.dist;
    const double k1 = k[0], k2 = k[1], p1 = k[2], p2 = k[3], k3 = k[4];
    const double n0 = pl[0], n1 = pl[1], n2 = pl[2], dd = pl[3];
    const double nn2 = n0 * n0 + n1 * n1 + n2 * n2, r2max = c->r2_max;
    const int fast = rp->lut != NULL;
    long nv = 0;
    for (size_t base = 0; base < n; base += RP_BLOCK) {
        size_t m = n - base < RP_BLOCK ? n - base : RP_BLOCK;
        double X[RP_BLOCK], Y[RP_BLOCK], XD[RP_BLOCK], YD[RP_BLOCK];
        double OX[RP_BLOCK], OY[RP_BLOCK], OZ[RP_BLOCK];
        double EX[RP_BLOCK], EY[RP_BLOCK];
        unsigned char done[RP_BLOCK]; /* finished on the exact path */
        double OK[RP_BLOCK];
        for (size_t i = 0; i < m; i++) { /* gather */
            size_t j = base + i;
            double s0 = a[j * sa], s1 = b ? b[j * sb] : bstart + (double)j * bstep;
            double u = swap ? s1 : s0, v = swap ? s0 : s1;
            double fu = (u - rp->u_lo) * rp->inv_step, fv = (v - rp->v_lo) * rp->inv_step;
            done[i] = 0;
            if (fast && fu >= 0.0 && fv >= 0.0 && fu < rp->lnu - 1 && fv < rp->lnv - 1) {
                int ii = (int)fu, jj = (int)fv;
                double wa = fu - ii, wb = fv - jj;
                const double *q = rp->lut + 2 * ((size_t)jj * rp->lnu + ii);
                const double *q2 = q + 2 * rp->lnu;
                X[i] = (1 - wb) * ((1 - wa) * q[0] + wa * q[2]) + wb * ((1 - wa) * q2[0] + wa * q2[2]);
                Y[i] = (1 - wb) * ((1 - wa) * q[1] + wa * q[3]) + wb * ((1 - wa) * q2[1] + wa * q2[3]);
                if (c->has_map) {
                    racs_cam_pixel_to_distorted(c, u, v, &XD[i], &YD[i]);
                } else {
                    XD[i] = (u - rp->cx) * rp->ifx;
                    YD[i] = (v - rp->cy) * rp->ify;
                }
            } else { /* exact path */
                double x = 0.0, y = 0.0, xd, yd;
                int good = isfinite(u) && isfinite(v);
                if (good) {
                    racs_cam_pixel_to_distorted(c, u, v, &xd, &yd);
                    good = racs_cam_newton(c, xd, yd, xd, yd, c->cfg.undistort_max_iter, &x, &y);
                }
                EX[i] = good ? x : NAN; /* finished here; the passes below compute garbage */
                EY[i] = good ? y : NAN; /* for this slot, replaced in the scatter */
                X[i] = Y[i] = XD[i] = YD[i] = 0.0;
                done[i] = 1;
            }
        }
        for (size_t i = m; i < RP_BLOCK; i++) { /* pad: the passes below run a fixed length */
            X[i] = Y[i] = XD[i] = YD[i] = 0.0;
            done[i] = 1;
        }
        for (int it = 0; it < rp->refine; it++)
            for (int i = 0; i < RP_BLOCK; i++) { /* Newton steps, branch-free */
                double x = X[i], y = Y[i];
                double x2 = x * x, y2 = y * y, xy = x * y, r2 = x2 + y2;
                double rad = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
                double dr = k1 + r2 * (2.0 * k2 + 3.0 * k3 * r2);
                double fx = x * rad + 2.0 * p1 * xy + p2 * (r2 + 2.0 * x2);
                double fy = y * rad + p1 * (r2 + 2.0 * y2) + 2.0 * p2 * xy;
                double j00 = rad + 2.0 * x2 * dr + 2.0 * p1 * y + 6.0 * p2 * x;
                double j01 = 2.0 * xy * dr + 2.0 * p1 * x + 2.0 * p2 * y;
                double j11 = rad + 2.0 * y2 * dr + 6.0 * p1 * y + 2.0 * p2 * x;
                double rx = XD[i] - fx, ry = YD[i] - fy;
                double idet = 1.0 / (j00 * j11 - j01 * j01);
                double nx = x + (j11 * rx - j01 * ry) * idet, ny = y + (j00 * ry - j01 * rx) * idet;
                X[i] = nx;
                Y[i] = ny;
            }
        for (int i = 0; i < RP_BLOCK; i++) { /* intersection, branch-free */
            double x = X[i], y = Y[i];
            double den = n0 * x + n1 * y + n2, s = dd / den;
            OX[i] = s * x + off[0];
            OY[i] = s * y + off[1];
            OZ[i] = s + off[2];
            int g = (den * den > 1e-18 * nn2 * (x * x + y * y + 1.0)) & (s > 0.0) &
                    (x * x + y * y < r2max);
            OK[i] = g ? 1.0 : 0.0;
        }
        for (size_t i = 0; i < m; i++) { /* scatter */
            double *o = xyz + (base + i) * xyz_stride;
            if (done[i]) {
                int g = ray_plane(pl, nn2, EX[i], EY[i], off, o);
                if (valid) valid[base + i] = (uint8_t)g;
                nv += g;
                continue;
            }
            int g = OK[i] != 0.0 && isfinite(OX[i]) && isfinite(OY[i]) && isfinite(OZ[i]);
            o[0] = g ? OX[i] : NAN;
            o[1] = g ? OY[i] : NAN;
            o[2] = g ? OZ[i] : NAN;
            if (valid) valid[base + i] = (uint8_t)g;
            nv += g;
        }
    }
    return nv;
}

long racs_rayplane_points(const racs_rayplane *rp, const double plane[4], const double *uv,
                          size_t uv_stride, size_t n, const double offset[3], double *xyz,
                          size_t xyz_stride, uint8_t *valid)
{
    int rc = rp_args(rp, plane, offset);
    if (rc) return rc;
    if (n && (!uv || !xyz)) return RACS_EINVAL;
    if (uv_stride < 2 || xyz_stride < 3) return RACS_ESIZE;
    return rp_kernel(rp, plane, uv, uv_stride, uv + 1, uv_stride, 0.0, 0.0, 0, n,
                     offset ? offset : zero3, xyz, xyz_stride, valid);
}

long racs_rayplane_profile(const racs_rayplane *rp, const double plane[4], const double *pos,
                           size_t pos_stride, size_t n, int axis, double start, double step,
                           const double offset[3], double *xyz, size_t xyz_stride, uint8_t *valid)
{
    int rc = rp_args(rp, plane, offset);
    if (rc) return rc;
    if (n && (!pos || !xyz)) return RACS_EINVAL;
    if (axis != RACS_PROFILE_ROWS && axis != RACS_PROFILE_COLS) return RACS_EINVAL;
    if (pos_stride < 1 || xyz_stride < 3) return RACS_ESIZE;
    if (!isfinite(start) || !isfinite(step)) return RACS_ENONFINITE;
    return rp_kernel(rp, plane, pos, pos_stride, NULL, 0, start, step, axis == RACS_PROFILE_COLS,
                     n, offset ? offset : zero3, xyz, xyz_stride, valid);
}
