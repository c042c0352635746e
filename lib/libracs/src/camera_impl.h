/* Private: the camera handle's layout, shared by camera.c and triangulate.c
 * (the ray-plane fast path inlines the distortion model). */
#ifndef RACS_CAMERA_IMPL_H
#define RACS_CAMERA_IMPL_H

#include "racs/camera.h"

struct racs_camera {
    racs_camera_config cfg;
    double r2_max;          /* distortion is monotonic for r^2 < r2_max */
    int has_map;
    int map_nu, map_nv;
    double map_u0, map_v0, map_du, map_dv;
    double *map;            /* 2 * nu * nv doubles: eu then ev */
};

/* Distortion and its Jacobian at (x, y). */
static inline void racs_cam_distort_jac(const double *k, double x, double y, double *xd,
                                        double *yd, double *j00, double *j01, double *j11)
{
    double k1 = k[0], k2 = k[1], p1 = k[2], p2 = k[3], k3 = k[4];
    double x2 = x * x, y2 = y * y, xy = x * y, r2 = x2 + y2;
    double rad = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
    double dr = k1 + r2 * (2.0 * k2 + 3.0 * k3 * r2);
    *xd = x * rad + 2.0 * p1 * xy + p2 * (r2 + 2.0 * x2);
    *yd = y * rad + p1 * (r2 + 2.0 * y2) + 2.0 * p2 * xy;
    *j00 = rad + 2.0 * x2 * dr + 2.0 * p1 * y + 6.0 * p2 * x;
    *j01 = 2.0 * xy * dr + 2.0 * p1 * x + 2.0 * p2 * y;
    *j11 = rad + 2.0 * y2 * dr + 6.0 * p1 * y + 2.0 * p2 * x;
}

/* Error-map correction of a measured pixel (adds E). */
void racs_cam_apply_map(const racs_camera *c, double u, double v, double *uc, double *vc);

/* Measured pixel -> normalised distorted coordinates (map applied); inline
 * because the ray-plane fast path calls it for every point. */
static inline void racs_cam_pixel_to_distorted(const racs_camera *c, double u, double v,
                                               double *xd, double *yd)
{
    if (c->has_map) racs_cam_apply_map(c, u, v, &u, &v);
    *xd = (u - c->cfg.cx) / c->cfg.fx;
    *yd = (v - c->cfg.cy) / c->cfg.fy;
}

/* One undistortion by Newton from a start point; 1 on success. */
int racs_cam_newton(const racs_camera *c, double xd, double yd, double x, double y, int iters,
                    double *xo, double *yo);

#endif
