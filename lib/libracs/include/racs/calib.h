/*
 * racs/calib.h - calibration solvers (thesis 3.3, 3.4.2).
 *
 *  - effective focal length from lens data (Table 3-3) and the mean of eq. 3-4
 *  - NGA: baseline b from a scan of the 1 mm step block (Model II, eq. 2-8)
 *  - SGA: eqs. 3-6 to 3-11 (b and the geometry from two scanner angles and a
 *    block of known height), then f from the image coordinate
 *  - laser plane from points: total least squares with outlier rejection
 *  - galvanometer axis, scale and offset from planes at several commands
 *  - rigid (optionally similarity) transform from >= 3 point pairs
 *    (Horn's quaternion form of Kabsch/Umeyama: always a proper rotation)
 *
 * Each solver reports a residual and refuses degenerate input (too few
 * points, collinear or coplanar where volume is needed, parallel planes,
 * no spread in the measurements) with RACS_EDEGENERATE; non-finite input gives
 * RACS_ENONFINITE. Outputs are written only on success. Nothing allocates.
 * Point arrays are doubles with a stride counted in doubles.
 */
#ifndef RACS_CALIB_H
#define RACS_CALIB_H

#include "racs/common.h"

#ifdef __cplusplus
extern "C" {
#endif

/* f = (image_diameter / 2) / tan(half_angle): 6.477 mm, 20.6 deg -> 8.616 mm. */
RACS_API int racs_calib_focal_from_lens(double image_diameter, double half_angle, double *f);

/* eq. 3-4: f = mean |u_i / tan(gamma_i)| over samples with |tan gamma| > 1e-6;
 * rms (may be NULL) = rms of f*tan(gamma) - |u| (the E_u of eq. 3-2). */
RACS_API int racs_calib_focal_mean(const double *u, const double *tan_gamma, size_t n, double *f,
                                   double *rms);

/* Eqs. 3-1 to 3-3: the intrinsic errors of n observations of targets at
 * known angles (gamma horizontal, beta vertical, from the principal axis):
 * eu[i] = f tan(gamma_i) - u_i, ev[i] = f tan(beta_i) - v_i, with u, v the
 * measured positions relative to the principal point. Binned onto a regular
 * pixel grid (e.g. racs_grid_from_points with (u, v, E) and RACS_GRID_MEAN,
 * every cell filled) they make the tables of racs_camera_set_error_map. */
RACS_API int racs_calib_error_samples(double f, const double *tan_gamma, const double *tan_beta,
                                      const double *u, const double *v, size_t n, double *eu,
                                      double *ev);

/* NGA, known distances: z_i = f b / (f cot alpha - u_i) fitted for b by least
 * squares (u in pixels from the principal point, undistorted; z absolute). */
RACS_API int racs_calib_nga_baseline(double f, double alpha, const double *u, const double *z,
                                     size_t n, double *b, double *rms);

/* NGA step block: z_i = z0 + dz_i with the step offsets dz_i known (e.g.
 * -1 mm per step towards the camera) and z0 unknown; fits b and z0. Needs at
 * least two distinct u. */
RACS_API int racs_calib_nga_stepblock(double f, double alpha, const double *u, const double *dz,
                                      size_t n, double *b, double *z0, double *rms);

/* SGA, eqs. 3-6 to 3-11: given g (front node to mounting centre, measured
 * normal to the nodal plane), the scanner angle alpha of the beam that meets
 * the ground spot P and beta of the beam that meets the top of a block of
 * height dh standing on P (radians from the baseline; the law of sines uses
 * |beta - alpha|), out[0..5] = l, x, r, z, b_axis (= z cot alpha, eq. 3-7)
 * and b (= b_axis - l cos alpha). ERANGE unless both angles lie in
 * (0, pi/2); EDEGENERATE when they coincide (eq. 3-13's single-angle case). */
RACS_API int racs_calib_sga(double g, double alpha, double beta, double dh, double out[6]);

/* SGA focal length from the image coordinate u of a point at depth z lit at
 * alpha by a laser at baseline b (eq. 2-8 solved for f): f = u z / (z cot a - b). */
RACS_API int racs_calib_sga_focal(double z, double b, double alpha, double u, double *f);

/* Laser plane n.X = d (|n| = 1, d >= 0) by total least squares, rejecting
 * points farther than k_sigma robust sigmas (1.4826 MAD, floor min_tol) and
 * refitting up to max_iter times. inliers (may be NULL) receives the final
 * mask; n_inliers and rms (of the inliers) may be NULL. */
RACS_API int racs_calib_fit_plane(const double *xyz, size_t stride, size_t n, double k_sigma,
                                  double min_tol, int max_iter, double plane[4], double *rms,
                                  size_t *n_inliers, uint8_t *inliers);

/* Galvanometer from n >= 3 planes (planes: n x 4, {nx, ny, nz, d}) measured at
 * commands cmd[i]: the axis (the direction all normals are perpendicular to,
 * and the point on it nearest the origin), e1 = n_nominal made perpendicular
 * to the axis (the normal at mechanical angle 0), and the line
 * mechanical = scale * (cmd - cmd_zero) + offset with optical = 2 x
 * mechanical. The axis sign is chosen so that scale > 0. rms_rad = rms of
 * the mechanical-angle residuals; rms_dist = rms of n_i.a - d_i. The outputs
 * plug into racs_triangulate_galvo_plane. */
RACS_API int racs_calib_fit_galvo(const double *planes, const double *cmd, size_t n,
                                  double cmd_zero, const double n_nominal[3],
                                  double axis_point[3], double axis_dir[3], double e1[3],
                                  double *scale, double *offset, double *rms_rad,
                                  double *rms_dist);

/* dst_i ~ s R src_i + t from n >= 3 non-collinear pairs; with_scale = 0 fixes
 * s = 1 (Kabsch), 1 fits it (Umeyama). R is row-major and always a proper
 * rotation (det +1): a mirrored point set gets the best rotation and a large
 * rms. scale and rms may be NULL. */
RACS_API int racs_calib_rigid(const double *src, size_t src_stride, const double *dst,
                              size_t dst_stride, size_t n, int with_scale, double R[9],
                              double t[3], double *scale, double *rms);

/* out_i = s R p_i + t (in place allowed when the strides agree). */
RACS_API int racs_calib_transform_apply(const double R[9], const double t[3], double s,
                                        const double *xyz, size_t stride, size_t n, double *out,
                                        size_t out_stride);

#ifdef __cplusplus
}
#endif
#endif /* RACS_CALIB_H */
