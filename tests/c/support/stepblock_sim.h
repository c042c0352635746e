/*
 * stepblock_sim.h - a simulated scan of the thesis' Delrin step block
 * (3.3.2, 3.5.1, appendix G) by the lab NGA of appendix E, shared by the
 * Check suite (tests/c/test_stepblock.c) and bench-triangulate.
 *
 * The rig: camera looking along +z, 500 x 500 px, half view angle 21 deg
 * (f = 651.3 px), Brown-Conrady distortion; a laser sheet (Model II) from
 * x = -b = -1.7 in at alpha = 70 deg; a base plate at h = 10 in; on it a block
 * of seven 1 mm steps (treads across the laser line) carried along +x at
 * 3 cm/s and imaged at 30 frames/s with jittered, exactly time-stamped
 * frames (on-line timing, 3.3.3).
 *
 * Each frame is rendered by ray casting every pixel (3 x 3 sub-samples)
 * against the exact block, with the laser sheet's Gaussian thickness,
 * Lambertian incidence, laser shadows, speckle, shot and read noise and
 * 8-bit quantisation; the stripe is found per row by racs/peak, triangulated
 * by racs_rayplane_profile with the motion offset, and compared with the
 * block. docs/geometry.md lists what the simulation leaves out.
 */
#ifndef RACS_STEPBLOCK_SIM_H
#define RACS_STEPBLOCK_SIM_H

#include <stdint.h>

typedef struct racs_sb_config {
    int width, height;
    double half_angle;          /* rad */
    double dist[5];             /* k1 k2 p1 p2 k3 */
    double h_mm, b_mm, alpha;   /* base plate distance, baseline, incidence */
    double speed_mm_s, fps, jitter_s;
    int frames;
    int steps;                  /* 7 */
    double step_mm, tread_mm, length_mm;
    double sheet_sigma_mm;      /* laser sheet 1-sigma half thickness */
    double amplitude_dn, background_dn, read_noise_dn, electrons_per_dn, speckle;
    int detector;               /* racs_peak_detector */
    /* Points this close to an edge are not scored. Along the motion (x) the
     * block ends carry the laser shadow (H cot alpha = 2.5 mm), the camera's
     * occlusion (~1.6 mm) and the sheet's own footprint (~2 mm) on a face that
     * the tilted sheet lights over its whole height: 4.5 mm. Across (y) the
     * risers are parallel to the sheet's tilt: 1 mm. */
    double edge_margin_x_mm, edge_margin_y_mm;
    double tri_b_mm;            /* baseline the triangulation assumes (0: the true b) */
    uint64_t seed;
} racs_sb_config;

typedef struct racs_sb_result {
    long points;                /* valid triangulated points */
    long scored;                /* points away from edges, scored */
    double rms_point_mm;        /* rms height error per scored point */
    double rms_step_mm;         /* rms over the seven treads of (mean height - base - k mm) */
    double max_step_err_mm;
    double step_height_mm[16];  /* measured tread heights over the measured base */
    double b_fit_mm, z0_fit_mm; /* racs_calib_nga_stepblock on the tread means */
    double seconds_render, seconds_pipeline;
} racs_sb_result;

/* The lab NGA of appendix E with moderate, realistic noise. */
racs_sb_config racs_sb_config_lab(void);

/* 0, or a negative racs status. */
int racs_sb_run(const racs_sb_config *cfg, racs_sb_result *res);

#endif
