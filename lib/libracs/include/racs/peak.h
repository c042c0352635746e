/*
 * racs/peak.h - sub-pixel laser-stripe extraction: the centre of the stripe
 * in every image row (stripe running top to bottom) or every column (stripe
 * running across), the first stage of both RACS vision systems (thesis
 * ch. 2-3: model II active triangulation with a line laser).
 *
 *   racs_peak_config cfg = racs_peak_config_default();
 *   cfg.detector = RACS_PEAK_GAUSS3;
 *   cfg.axis = RACS_PEAK_COLS;                 // stripe runs across: one peak per column
 *   racs_peak *pk;
 *   if (racs_peak_create(&cfg, &pk) < 0) ...
 *   racs_peak_frame f = racs_peak_frame_make(pixels, 2048, 1088, 2048, 8);
 *   racs_peak_result res[2048];
 *   int n = racs_peak_find(pk, &f, res, 2048);  // n profiles written, or a negative status
 *   ...
 *   racs_peak_destroy(pk);
 *
 * Detectors (docs/peak.md says which to choose when):
 *   AUTO       (the default) FIR on a clean beam; GAUSSFIT where the beam is
 *              clipped, sits on a background slope that would shift FIR, or
 *              is a weak peak (LOW_CONTRAST) among others (MULTI);
 *   GAUSSFIT   least-squares fit of a pixel-integrated Gaussian on a linear
 *              background (A, centre, sigma, b0, b1), a few Gauss-Newton steps
 *              from the CoG start; clipped samples are left out of the fit;
 *   COG        centre of gravity of (v - threshold)+ over an adaptive window:
 *              the half-maximum run around the maximum, widened by half its
 *              length on each side (about +-2.7 sigma), capped by half_window;
 *   GAUSS3     3-point Gaussian (log-parabola) through the maximum and its neighbours;
 *   PARABOLA3  3-point parabola;
 *   BR4, BR8   Blais-Rioux 4th/8th-order filtered derivative, linear zero crossing;
 *   FIR        zero crossing of a derivative-of-Gaussian FIR (Forest et al.,
 *              ICPR 2004) of width fir_sigma (0: matched to the measured width);
 *   SATURATION centre of a clipped plateau (midpoint of the half-level flank
 *              crossings); an unclipped peak falls back to COG.
 * Every detector also reports the peak value, the FWHM width and flags.
 *
 * Threshold: with noise_k > 0 (the default) every frame gets a robust noise
 * estimate (MAD of neighbour differences on a few sampled rows) and a
 * baseline (their median); the threshold is baseline + max(threshold,
 * noise_k * noise, one 8-bit step scaled to the bit depth). noise_k = 0: the
 * threshold is `threshold` itself, absolute. racs_peak_last_level() reports
 * what the last frame used.
 *
 * "No peak" is pos = NaN (as in racs/triangulate.h and racs/grid.h) with
 * RACS_PEAK_FLAG_NONE; a result without NONE always has a finite pos.
 *
 * Memory: racs_peak_create allocates all scratch (profiles up to
 * cfg.max_length samples); racs_peak_find never allocates and never copies
 * the image. The caller owns the image, background, window and result
 * arrays; the handle keeps no pointer to them after a call returns.
 * Threads: one handle per thread; different handles are independent.
 */
#ifndef RACS_PEAK_H
#define RACS_PEAK_H

#include "racs/common.h"
#include "racs/peak_fixed.h" /* RACS_PEAK_FLAG_* */

#ifdef __cplusplus
extern "C" {
#endif

typedef enum racs_peak_detector {
    RACS_PEAK_COG = 0,
    RACS_PEAK_GAUSS3 = 1,
    RACS_PEAK_PARABOLA3 = 2,
    RACS_PEAK_BR4 = 3,
    RACS_PEAK_BR8 = 4,
    RACS_PEAK_FIR = 5,
    RACS_PEAK_SATURATION = 6,
    RACS_PEAK_GAUSSFIT = 7,
    RACS_PEAK_AUTO = 8,
    RACS_PEAK_DETECTOR_COUNT = 9
} racs_peak_detector;

typedef enum racs_peak_axis {
    RACS_PEAK_ROWS = 0, /* one result per image row: the stripe runs top to bottom */
    RACS_PEAK_COLS = 1  /* one result per image column: the stripe runs across */
} racs_peak_axis;

/* Which peak to report when a profile holds several (secondary reflections). */
typedef enum racs_peak_policy {
    RACS_PEAK_STRONGEST = 0,
    RACS_PEAK_FIRST = 1, /* lowest coordinate along the profile */
    RACS_PEAK_LAST = 2
} racs_peak_policy;

#define RACS_PEAK_MAX_HALF_WINDOW 64

/* Interleaved channels a frame may have (RGB, BGR, RGBA, ...). */
#define RACS_PEAK_MAX_CHANNELS 4

typedef struct racs_peak_config {
    int detector;      /* racs_peak_detector; default RACS_PEAK_AUTO */
    int axis;          /* racs_peak_axis; default RACS_PEAK_ROWS */
    int policy;        /* racs_peak_policy; default RACS_PEAK_STRONGEST */
    float threshold;   /* noise_k > 0: the least margin above the frame's baseline (default 0);
                          noise_k == 0: laser if value (after background) >= threshold */
    float saturation;  /* raw value (any channel of weight != 0) counted as clipped, in every
                          entry point; 0 (default): full scale 2^bits - 1 for frames, none for
                          float lines. A flat top of 3 or more equal samples counts as clipped
                          too (a camera clipping below full scale). */
    int half_window;   /* largest radius the width, baseline and estimator windows reach from
                          the maximum, 2..64; default 32 (the windows follow the measured width) */
    float fir_sigma;   /* FIR kernel sigma in px, 0.5..6; 0 (default): matched to the measured width */
    int min_gap;       /* runs above threshold fewer than this many samples apart are one peak,
                          0..255; default 3 */
    int count_peaks;   /* 1 (default): find every peak, apply policy, set MULTI and count;
                          0: strongest only (faster on 8-bit frames without background) */
    int max_length;    /* longest profile the handle accepts (sizes scratch); default 8192 */
    float noise_k;     /* threshold in robust noise sigmas above the baseline, 0..1000; default 6;
                          0: `threshold` is absolute and no noise estimate is made */
    float weights[RACS_PEAK_MAX_CHANNELS]; /* colour frames: value = sum of weight * channel,
                          channels in memory order (RGB: {R, G, B}); a colour-difference
                          stripe takes a negative weight (green laser on grey: {-1, 1, 0}).
                          Default all 0: colour frames are refused (RACS_EINVAL). */
} racs_peak_config;

RACS_API racs_peak_config racs_peak_config_default(void);

/* One frame. Pixels are uint8 when bits == 8 and uint16 (low `bits` bits
 * significant, e.g. 12-bit camera data) when 9 <= bits <= 16; `channels`
 * interleaved samples per pixel (1 grey, 3 RGB/BGR, 4 RGBA), combined with
 * cfg.weights, read in place. Coordinates: pixel centres at integers, (0,0)
 * the first pixel of `data`. */
typedef struct racs_peak_frame {
    const void *data;
    int width, height;
    size_t stride;             /* bytes between rows, >= width * bytes per pixel */
    int bits;
    const void *background;    /* optional laser-off frame of the same size and bits, subtracted */
    int bg_width, bg_height;
    size_t bg_stride;
    int roi_x, roi_y, roi_w, roi_h; /* optional region; roi_w == roi_h == 0: the whole image */
    const int32_t *window_lo;  /* optional per-profile search window along the profile, image */
    const int32_t *window_hi;  /* coordinates, inclusive; one entry per profile of the ROI */
    int channels;              /* 1..4 interleaved samples per pixel; 0 is taken as 1 */
} racs_peak_frame;

/* A grey frame (channels 1) with no background, no ROI and no windows. */
RACS_API racs_peak_frame racs_peak_frame_make(const void *data, int width, int height,
                                              size_t stride, int bits);

typedef struct racs_peak_result {
    float pos;      /* sub-pixel position along the profile (image coordinates); NaN if none */
    float peak;     /* peak value after background subtraction */
    float width;    /* full width at half maximum above the local baseline, px (0 if none) */
    uint16_t flags; /* RACS_PEAK_FLAG_* (racs/peak_fixed.h) */
    uint16_t count; /* separate peaks in the profile, at most 255 (0 if none; 1 when count_peaks == 0) */
} racs_peak_result;

typedef struct racs_peak racs_peak;

/* RACS_EINVAL for a null pointer or a field out of its range; RACS_ENOMEM. */
RACS_API int racs_peak_create(const racs_peak_config *cfg, racs_peak **out);
RACS_ABI_DEFAULT_(RACS_ABI_PEAK_CONFIG, racs_peak_config)
#if !defined(RACS_BUILDING_LIBRARY)
#  define racs_peak_config_default() racs_peak_config_default_checked_()
#  define racs_peak_create(cfg, out) \
    RACS_ABI_CALL_(RACS_ABI_PEAK_CONFIG, racs_peak_config, (racs_peak_create)((cfg), (out)))
#endif
RACS_API void racs_peak_destroy(racs_peak *pk);

/* Finds one peak per profile of the ROI (rows or columns by cfg.axis) and
 * writes out[0..n). Returns n (>= 0), or: RACS_EINVAL (null pointer, size <= 0,
 * a colour frame with all weights 0), RACS_ENOTSUP (bits outside 8..16,
 * channels outside 0..4), RACS_ESIZE (stride below width * channels * bytes,
 * background of another size or stride, profile longer than max_length),
 * RACS_ERANGE (ROI outside the image), RACS_ENOSPACE (capacity < n). The
 * background has the frame's bits and channels. On error nothing is written. */
RACS_API int racs_peak_find(racs_peak *pk, const racs_peak_frame *frame,
                            racs_peak_result *out, int capacity);

/* One profile of floats already background-free: pos is an index into line;
 * a sample counts as clipped when cfg.saturation > 0 and it reaches it.
 * RACS_EINVAL, RACS_ESIZE (n > max_length), RACS_ENONFINITE (NaN/inf). */
RACS_API int racs_peak_find_line(racs_peak *pk, const float *line, int n, racs_peak_result *out);

/* The level the last racs_peak_find used: the baseline and robust noise
 * sigma of the frame (after background and weights; 0 and 0 when noise_k
 * is 0) and the threshold. RACS_EINVAL for a null handle; RACS_ESTATE before
 * the first frame. Any output pointer may be NULL. */
RACS_API int racs_peak_last_level(const racs_peak *pk, float *baseline, float *noise,
                                  float *threshold);

/* The detector's short name ("cog", "gauss3", ..., "gaussfit", "auto"), or "unknown". */
RACS_API const char *racs_peak_detector_name(int detector);

/* ---- scalar-argument forms for bindings (no struct layouts cross) ---- */
RACS_API int racs_peak_create_scalar(int detector, int axis, int policy, double threshold,
                                     double saturation, int half_window, double fir_sigma,
                                     int min_gap, int count_peaks, int max_length,
                                     double noise_k, const float *weights, int n_weights,
                                     racs_peak **out);
/* As racs_peak_find, results into separate arrays (each of `capacity`). */
RACS_API int racs_peak_find_arrays(racs_peak *pk, const void *data, int width, int height,
                                   size_t stride, int bits, int channels,
                                   const void *background,
                                   int bg_width, int bg_height, size_t bg_stride, int roi_x,
                                   int roi_y, int roi_w, int roi_h, const int32_t *window_lo,
                                   const int32_t *window_hi, float *pos, float *peak,
                                   float *width_px, uint16_t *flags, uint16_t *count,
                                   int capacity);

/* As racs_peak_find_line, results through scalar pointers. */
RACS_API int racs_peak_find_line_scalar(racs_peak *pk, const float *line, int n, float *pos,
                                        float *peak, float *width_px, uint16_t *flags,
                                        uint16_t *count);

#ifdef __cplusplus
}
#endif
#endif /* RACS_PEAK_H */
