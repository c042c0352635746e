/*
 * racs/resolution.h - the design calculator of thesis 2.3.1.2 and
 * appendix E: how fine a Model II rig resolves X, Y and Z.
 *
 *   dX, dY = R / detector pixels              (eq. 2-9, R = imaged width)
 *   dZ     = W tan(alpha) / n                 (eq. 2-10)
 *
 * Eq. 2-10 is the orthographic (telecentric) approximation the thesis uses
 * for its tables; racs_resolution_z_perspective gives the exact Model II
 * figure for a camera looking along Z with the laser at baseline b,
 * dz/du = z^2 / (f b) per pixel (docs/geometry.md compares the two).
 * All lengths in one unit of the caller's choice, angles in radians. Every
 * function returns a status and writes its result through a pointer.
 */
#ifndef RACS_RESOLUTION_H
#define RACS_RESOLUTION_H

#include "racs/common.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Width seen at a distance by a camera of half view angle gamma: 2 d tan(gamma). */
RACS_API int racs_resolution_fov_width(double distance, double half_angle, double *width);

/* eq. 2-9: width / pixels. */
RACS_API int racs_resolution_xy(double width, int pixels, double *dxy);

/* eq. 2-10: width * tan(alpha) / pixels, 0 < alpha < pi/2. */
RACS_API int racs_resolution_z(double width, double alpha, int pixels, double *dz);

/* The largest incidence angle that still gives dz (eq. 2-10 solved for alpha):
 * atan(dz * pixels / width). Thesis 3.2.1: 47.5 deg for 18 in and 500 px. */
RACS_API int racs_resolution_max_alpha(double width, int pixels, double dz, double *alpha);

/* Exact Model II depth step per pixel at depth z: z^2 / (f_px * b). */
RACS_API int racs_resolution_z_perspective(double z, double f_px, double b, double *dz);

/* Blind zone: a surface steeper than the incidence angle alpha (from the
 * horizontal) is in the laser's shadow; the largest mappable slope as
 * rise/run is tan(alpha). */
RACS_API int racs_resolution_blind_slope(double alpha, double *max_slope);

/* The SGA of appendix E (figure E-1): camera at height H above the crucible
 * top (A) looking down, crucible bottom (B) at depth_b below the camera, the
 * field of view W at A, a laser at baseline b beside the camera, incidence
 * alpha1 at A and alpha2 at B, n pixels. out[0..5] = XY at A, XY at B, Z at A,
 * Z at B, the incidence angle of the ray that grazes the near top corner of a
 * crucible of width W and reaches the bottom centre (the blind-zone limit,
 * 63.4 deg in the lab), and the angle to the far top corner. */
RACS_API int racs_resolution_sga(double H, double depth_b, double W, double b, double alpha1,
                                 double alpha2, int pixels, double out[6]);

#ifdef __cplusplus
}
#endif
#endif /* RACS_RESOLUTION_H */
