/*
 * peak_detect.h - private: the sub-pixel estimators of racs/peak.h, run on
 * one background-free profile held in a float buffer.
 */
#ifndef RACS_PEAK_DETECT_H
#define RACS_PEAK_DETECT_H

#include "racs/peak.h"

#include <stddef.h>
#include <stdint.h>

/* FIR derivative-of-Gaussian kernels for sigma = 0.5, 0.75, ..., 6.0 px. */
#define RACS_PEAK_FIR_COUNT 23
#define RACS_PEAK_FIR_MAXHALF 18

typedef struct racs_peak_fir_table {
    float sigma[RACS_PEAK_FIR_COUNT];
    int half[RACS_PEAK_FIR_COUNT];
    /* taps[k][j-1] = j * exp(-j^2 / (2 sigma^2)), j = 1..half; antisymmetric filter */
    float taps[RACS_PEAK_FIR_COUNT][RACS_PEAK_FIR_MAXHALF];
} racs_peak_fir_table;

typedef struct racs_peak_params {
    int detector;
    float threshold;  /* the frame's effective threshold (absolute, after background) */
    float baseline;   /* the frame's baseline (0 when the threshold is absolute) */
    int half_window;
    float fir_sigma;
    const racs_peak_fir_table *fir;
} racs_peak_params;

void racs_peak_fir_init_(racs_peak_fir_table *t);

/* The radius of samples around the maximum a detector reads. */
int racs_peak_radius_(const racs_peak_params *p);

/* Where the local baseline of the peak at m is looked for: the run above
 * half way from the frame's baseline to v[m] (within lo..hi), widened by
 * its length + 3 on each side and cut to lo..hi. */
void racs_peak_base_region_(const float *v, int lo, int hi, int m, float baseline, int *bl, int *bh);

/* Refines the peak at index m of v[0..n) (v[m] its maximum, >= threshold);
 * sat[i] != 0 says the raw sample i was clipped (sat may be NULL: none).
 * Sets pos (index units, always finite), width, and ORs SATURATED /
 * LOW_CONTRAST / EDGE / SUSPECT into flags. Reading stops at the ends of v:
 * the EDGE flag says the window was cut. */
void racs_peak_refine_(const racs_peak_params *p, const float *v, const uint8_t *sat, int n, int m,
                       racs_peak_result *r);

/* The pixel-integrated Gaussian on a linear background fitted to v[a..b]
 * (samples with sat[i] != 0 or v[i] >= clip left out) from centre c0, sigma
 * s0: the centre in index units and in *height the fitted beam's value on
 * its centre pixel above the background, or NaN when the fit fails (too few
 * samples, no convergence, a centre outside [a, b]). peak_fit.c. */
float racs_peak_gauss_fit_(const float *v, const uint8_t *sat, float clip, int a, int b, int m,
                           float c0, float s0, float base, float *height);

/* The FIR refinement on 16 profiles at once (peak_lanes.c: x86 with GCC or
 * Clang, AVX2 at run time; the caller checks the CPU). src[i] points at
 * profile i's maximum, bg[i] (bg NULL: none) at its background sample, both
 * readable and inside the profile from RACS_PEAK_LANES_BEFORE samples before
 * to RACS_PEAK_LANES_AFTER - 1 after, and the maximum a whole
 * racs_peak_radius_() from either end of the profile and not clipped. Writes
 * out[i] as racs_peak_refine_ would on the copied radius (pos in its
 * coordinates: the maximum at index racs_peak_radius_; count untouched)
 * for the lanes of the returned mask; the others are the caller's. */
#if defined(__SSE2__) && !defined(RACS_PEAK_NO_SIMD)
/* dst[j * dlen + i] = rows[i][j], i, j < 16 (SSE2; peak_lanes.c). */
void racs_peak_transpose16_(const uint8_t *const rows[16], uint8_t *dst, size_t dlen);
#endif
#if defined(__SSE2__) && !defined(RACS_PEAK_NO_SIMD) && defined(__GNUC__) && (defined(__x86_64__) || defined(__i386__))
#define RACS_PEAK_HAVE_LANES 1
#define RACS_PEAK_LANES_BEFORE 24
#define RACS_PEAK_LANES_AFTER 24
unsigned racs_peak_refine_lanes_(const racs_peak_params *p, const uint8_t *const src[16],
                                 const uint8_t *const bg[16], int n, const uint16_t flags_in[16],
                                 racs_peak_result out[16]);
/* The same on 16 adjacent columns of an 8-bit frame: col points at row 0
 * of the first (bg, bstride: the background frame's, or NULL), m[i] the row
 * of column i's maximum, for the columns of the mask `want`, each as the
 * caller of racs_peak_refine_lanes_ guarantees; returns the columns done (a
 * subset of want). */
unsigned racs_peak_refine_cols_(const racs_peak_params *p, const uint8_t *col, size_t stride, const uint8_t *bg,
                                size_t bstride, const int m[16], unsigned want, const uint16_t flags_in[16],
                                racs_peak_result out[16]);
#endif

#endif
