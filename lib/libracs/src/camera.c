/* Pinhole + Brown-Conrady camera, error map (thesis 3.3.1). */
#include "camera_impl.h"

#include <math.h>
#include <stdlib.h>

racs_camera_config racs_camera_config_default(void)
{
    racs_camera_config c;
    c.width = 640;
    c.height = 480;
    c.fx = c.fy = 500.0;
    c.cx = 319.5;
    c.cy = 239.5;
    for (int i = 0; i < 5; i++) c.dist[i] = 0.0;
    c.errmap_nu = c.errmap_nv = 0;
    c.undistort_max_iter = 20;
    return c;
}

/* Smallest r^2 where d/dr [r * radial(r)] = 1 + 3 k1 s + 5 k2 s^2 + 7 k3 s^3 reaches 0. */
static double monotonic_limit(const double *k)
{
    double s_prev = 0.0, g_prev = 1.0;
    for (int i = 1; i <= 4000; i++) {
        double s = i * 0.01; /* up to r = 6.3, i.e. a 162 degree view cone */
        double g = 1.0 + s * (3.0 * k[0] + s * (5.0 * k[1] + s * 7.0 * k[4]));
        if (g <= 0.0) {
            double lo = s_prev, hi = s;
            for (int it = 0; it < 60; it++) {
                double m = 0.5 * (lo + hi);
                double gm = 1.0 + m * (3.0 * k[0] + m * (5.0 * k[1] + m * 7.0 * k[4]));
                if (gm > 0.0) lo = m; else hi = m;
            }
            return lo;
        }
        s_prev = s;
        g_prev = g;
    }
    (void)g_prev;
    return 40.0;
}

int racs_camera_create(const racs_camera_config *cfg, racs_camera **out)
{
    if (!cfg || !out) return RACS_EINVAL;
    double vals[9] = {cfg->fx, cfg->fy, cfg->cx, cfg->cy, cfg->dist[0], cfg->dist[1],
                      cfg->dist[2], cfg->dist[3], cfg->dist[4]};
    for (int i = 0; i < 9; i++)
        if (!isfinite(vals[i])) return RACS_ENONFINITE;
    if (cfg->width <= 0 || cfg->height <= 0 || !(cfg->fx > 0.0) || !(cfg->fy > 0.0) ||
        cfg->undistort_max_iter < 1)
        return RACS_ERANGE;
    int nu = cfg->errmap_nu, nv = cfg->errmap_nv;
    if (!((nu == 0 && nv == 0) || (nu >= 2 && nv >= 2))) return RACS_ERANGE;
    racs_camera *c = calloc(1, sizeof *c);
    if (!c) return RACS_ENOMEM;
    if (nu > 0) {
        c->map = malloc(sizeof(double) * 2u * (size_t)nu * (size_t)nv);
        if (!c->map) {
            free(c);
            return RACS_ENOMEM;
        }
    }
    c->cfg = *cfg;
    c->r2_max = monotonic_limit(cfg->dist);
    c->map_nu = nu;
    c->map_nv = nv;
    *out = c;
    return RACS_OK;
}

int racs_camera_create_simple(int width, int height, double fx, double fy, double cx, double cy,
                              double k1, double k2, double p1, double p2, double k3, int errmap_nu,
                              int errmap_nv, racs_camera **out)
{
    racs_camera_config c = racs_camera_config_default();
    c.width = width;
    c.height = height;
    c.fx = fx;
    c.fy = fy;
    c.cx = cx;
    c.cy = cy;
    c.dist[0] = k1;
    c.dist[1] = k2;
    c.dist[2] = p1;
    c.dist[3] = p2;
    c.dist[4] = k3;
    c.errmap_nu = errmap_nu;
    c.errmap_nv = errmap_nv;
    return racs_camera_create(&c, out);
}

void racs_camera_destroy(racs_camera *cam)
{
    if (!cam) return;
    free(cam->map);
    free(cam);
}

int racs_camera_get(const racs_camera *cam, double out[11])
{
    if (!cam || !out) return RACS_EINVAL;
    const racs_camera_config *c = &cam->cfg;
    out[0] = c->width;
    out[1] = c->height;
    out[2] = c->fx;
    out[3] = c->fy;
    out[4] = c->cx;
    out[5] = c->cy;
    for (int i = 0; i < 5; i++) out[6 + i] = c->dist[i];
    return RACS_OK;
}

int racs_camera_set_error_map(racs_camera *cam, const double *eu, const double *ev, int nu, int nv,
                              double u0, double v0, double du, double dv)
{
    if (!cam || !eu || !ev) return RACS_EINVAL;
    if (nu != cam->map_nu || nv != cam->map_nv || nu < 2) return RACS_ESIZE;
    if (!isfinite(u0) || !isfinite(v0) || !isfinite(du) || !isfinite(dv)) return RACS_ENONFINITE;
    if (!(du > 0.0) || !(dv > 0.0)) return RACS_ERANGE;
    size_t m = (size_t)nu * (size_t)nv;
    for (size_t i = 0; i < m; i++)
        if (!isfinite(eu[i]) || !isfinite(ev[i])) return RACS_ENONFINITE;
    for (size_t i = 0; i < m; i++) {
        cam->map[i] = eu[i];
        cam->map[m + i] = ev[i];
    }
    cam->map_u0 = u0;
    cam->map_v0 = v0;
    cam->map_du = du;
    cam->map_dv = dv;
    cam->has_map = 1;
    return RACS_OK;
}

void racs_camera_clear_error_map(racs_camera *cam)
{
    if (cam) cam->has_map = 0;
}

static void map_lookup(const racs_camera *c, double u, double v, double *eu, double *ev)
{
    if (!c->has_map) {
        *eu = *ev = 0.0;
        return;
    }
    int nu = c->map_nu, nv = c->map_nv;
    double fu = (u - c->map_u0) / c->map_du, fv = (v - c->map_v0) / c->map_dv;
    if (fu < 0.0) fu = 0.0;
    if (fv < 0.0) fv = 0.0;
    if (fu > nu - 1) fu = nu - 1;
    if (fv > nv - 1) fv = nv - 1;
    int i = (int)fu, j = (int)fv;
    if (i > nu - 2) i = nu - 2;
    if (j > nv - 2) j = nv - 2;
    double a = fu - i, b = fv - j;
    const double *m = c->map;
    size_t k = (size_t)j * nu + i, off = (size_t)nu * nv;
    *eu = (1 - b) * ((1 - a) * m[k] + a * m[k + 1]) + b * ((1 - a) * m[k + nu] + a * m[k + nu + 1]);
    m += off;
    *ev = (1 - b) * ((1 - a) * m[k] + a * m[k + 1]) + b * ((1 - a) * m[k + nu] + a * m[k + nu + 1]);
}

int racs_camera_error_at(const racs_camera *cam, double u, double v, double *eu, double *ev)
{
    if (!cam || !eu || !ev) return RACS_EINVAL;
    if (!isfinite(u) || !isfinite(v)) return RACS_ENONFINITE;
    map_lookup(cam, u, v, eu, ev);
    return RACS_OK;
}

void racs_cam_apply_map(const racs_camera *c, double u, double v, double *uc, double *vc)
{
    double eu, ev;
    map_lookup(c, u, v, &eu, &ev);
    *uc = u + eu;
    *vc = v + ev;
}

void racs_camera_distort_normalized(const racs_camera *cam, double x, double y, double *xd,
                                    double *yd)
{
    double a, b, d;
    if (!cam || !xd || !yd) return;
    racs_cam_distort_jac(cam->cfg.dist, x, y, xd, yd, &a, &b, &d);
}

long racs_camera_project(const racs_camera *cam, const double *xyz, size_t xyz_stride, size_t n,
                         double *uv, size_t uv_stride, uint8_t *valid)
{
    if (!cam || (n && (!xyz || !uv))) return RACS_EINVAL;
    if (xyz_stride < 3 || uv_stride < 2) return RACS_ESIZE;
    const racs_camera_config *c = &cam->cfg;
    long nvalid = 0;
    for (size_t i = 0; i < n; i++) {
        const double *p = xyz + i * xyz_stride;
        double *o = uv + i * uv_stride;
        int ok = isfinite(p[0]) && isfinite(p[1]) && isfinite(p[2]) && p[2] > 0.0;
        double u = NAN, v = NAN;
        if (ok) {
            double x = p[0] / p[2], y = p[1] / p[2];
            ok = x * x + y * y < cam->r2_max;
            if (ok) {
                double xd, yd, a, b, d;
                racs_cam_distort_jac(c->dist, x, y, &xd, &yd, &a, &b, &d);
                u = c->fx * xd + c->cx;
                v = c->fy * yd + c->cy;
                if (cam->has_map) { /* find the measured pixel m with m + E(m) = ideal */
                    double ui = u, vi = v, eu, ev;
                    for (int it = 0; it < 50; it++) {
                        map_lookup(cam, u, v, &eu, &ev);
                        double un = ui - eu, vn = vi - ev;
                        double ch = fabs(un - u) + fabs(vn - v);
                        u = un;
                        v = vn;
                        if (ch < 1e-13 * (1.0 + fabs(u) + fabs(v))) break;
                    }
                }
                ok = isfinite(u) && isfinite(v);
            }
        }
        if (!ok) u = v = NAN;
        o[0] = u;
        o[1] = v;
        if (valid) valid[i] = (uint8_t)ok;
        nvalid += ok;
    }
    return nvalid;
}

int racs_cam_newton(const racs_camera *c, double xd, double yd, double x, double y, int iters,
                    double *xo, double *yo)
{
    const double *k = c->cfg.dist;
    for (int it = 0; it < iters; it++) {
        double fx, fy, a, b, d;
        racs_cam_distort_jac(k, x, y, &fx, &fy, &a, &b, &d);
        double rx = xd - fx, ry = yd - fy;
        double det = a * d - b * b;
        if (!(fabs(det) > 1e-12)) return 0;
        double dx = (d * rx - b * ry) / det, dy = (a * ry - b * rx) / det;
        x += dx;
        y += dy;
        if (fabs(dx) + fabs(dy) < 1e-15 * (1.0 + fabs(x) + fabs(y))) break;
    }
    double fx, fy, a, b, d;
    racs_cam_distort_jac(k, x, y, &fx, &fy, &a, &b, &d);
    if (!(fabs(fx - xd) + fabs(fy - yd) < 1e-12 * (1.0 + fabs(xd) + fabs(yd)))) return 0;
    if (!(x * x + y * y < c->r2_max)) return 0;
    *xo = x;
    *yo = y;
    return 1;
}

long racs_camera_undistort(const racs_camera *cam, const double *uv, size_t uv_stride, size_t n,
                           double *xy, size_t xy_stride, uint8_t *valid)
{
    if (!cam || (n && (!xy || !uv))) return RACS_EINVAL;
    if (xy_stride < 2 || uv_stride < 2) return RACS_ESIZE;
    long nvalid = 0;
    for (size_t i = 0; i < n; i++) {
        const double *p = uv + i * uv_stride;
        double *o = xy + i * xy_stride;
        double x = NAN, y = NAN;
        int ok = isfinite(p[0]) && isfinite(p[1]);
        if (ok) {
            double xd, yd;
            racs_cam_pixel_to_distorted(cam, p[0], p[1], &xd, &yd);
            ok = racs_cam_newton(cam, xd, yd, xd, yd, cam->cfg.undistort_max_iter, &x, &y);
        }
        if (!ok) x = y = NAN;
        o[0] = x;
        o[1] = y;
        if (valid) valid[i] = (uint8_t)ok;
        nvalid += ok;
    }
    return nvalid;
}
