/* Resolution design calculator (thesis eqs. 2-9, 2-10, appendix E). */
#include "racs/resolution.h"

#include <math.h>

#define HALF_PI 1.57079632679489661923

int racs_resolution_fov_width(double distance, double half_angle, double *width)
{
    if (!width) return RACS_EINVAL;
    if (!isfinite(distance) || !isfinite(half_angle)) return RACS_ENONFINITE;
    if (!(distance > 0.0) || !(half_angle > 0.0 && half_angle < HALF_PI)) return RACS_ERANGE;
    *width = 2.0 * distance * tan(half_angle);
    return RACS_OK;
}

int racs_resolution_xy(double width, int pixels, double *dxy)
{
    if (!dxy) return RACS_EINVAL;
    if (!isfinite(width)) return RACS_ENONFINITE;
    if (!(width > 0.0) || pixels < 1) return RACS_ERANGE;
    *dxy = width / pixels;
    return RACS_OK;
}

int racs_resolution_z(double width, double alpha, int pixels, double *dz)
{
    if (!dz) return RACS_EINVAL;
    if (!isfinite(width) || !isfinite(alpha)) return RACS_ENONFINITE;
    if (!(width > 0.0) || pixels < 1 || !(alpha > 0.0 && alpha < HALF_PI)) return RACS_ERANGE;
    *dz = width * tan(alpha) / pixels;
    return RACS_OK;
}

int racs_resolution_max_alpha(double width, int pixels, double dz, double *alpha)
{
    if (!alpha) return RACS_EINVAL;
    if (!isfinite(width) || !isfinite(dz)) return RACS_ENONFINITE;
    if (!(width > 0.0) || pixels < 1 || !(dz > 0.0)) return RACS_ERANGE;
    *alpha = atan(dz * pixels / width);
    return RACS_OK;
}

int racs_resolution_z_perspective(double z, double f_px, double b, double *dz)
{
    if (!dz) return RACS_EINVAL;
    if (!isfinite(z) || !isfinite(f_px) || !isfinite(b)) return RACS_ENONFINITE;
    if (!(z > 0.0) || !(f_px > 0.0) || !(b > 0.0)) return RACS_ERANGE;
    *dz = z * z / (f_px * b);
    return RACS_OK;
}

int racs_resolution_blind_slope(double alpha, double *max_slope)
{
    if (!max_slope) return RACS_EINVAL;
    if (!isfinite(alpha)) return RACS_ENONFINITE;
    if (!(alpha > 0.0 && alpha < HALF_PI)) return RACS_ERANGE;
    *max_slope = tan(alpha);
    return RACS_OK;
}

int racs_resolution_sga(double H, double depth_b, double W, double b, double alpha1,
                        double alpha2, int pixels, double out[6])
{
    if (!out) return RACS_EINVAL;
    double v[6] = {H, depth_b, W, b, alpha1, alpha2};
    for (int i = 0; i < 6; i++)
        if (!isfinite(v[i])) return RACS_ENONFINITE;
    if (!(H > 0.0) || !(depth_b > H) || !(W > 0.0) || !(b > 0.5 * W) || pixels < 1 ||
        !(alpha1 > 0.0 && alpha1 < HALF_PI) || !(alpha2 > 0.0 && alpha2 < HALF_PI))
        return RACS_ERANGE;
    double wb = W * depth_b / H; /* the view cone widens with depth */
    out[0] = W / pixels;
    out[1] = wb / pixels;
    out[2] = W * tan(alpha1) / pixels;
    out[3] = wb * tan(alpha2) / pixels;
    /* laser at (-b, 0): the ray over the near top corner (-W/2, H) ... */
    out[4] = atan2(H, b - 0.5 * W);
    /* ... and the ray to the far top corner (+W/2, H) */
    out[5] = atan2(H, b + 0.5 * W);
    return RACS_OK;
}
