/*
 * peak_view.h - private: a checked racs_peak_frame as the peak driver reads
 * it (ROI, profile direction, sample size, colour weights), and the value
 * of one pixel: sum of weight * (channel - background channel), with its
 * clipped mark judged on the raw channels.
 */
#ifndef RACS_PEAK_VIEW_H
#define RACS_PEAK_VIEW_H

#include "racs/peak.h"

#include <string.h>

typedef struct racs_peak_view {
    const racs_peak_frame *f;
    int bpp;          /* bytes per sample */
    int ch;           /* interleaved channels */
    int pxb;          /* bytes per pixel (bpp * ch) */
    int x0, y0, w, h; /* ROI */
    int nprof, len;   /* profiles and samples per profile */
    int cols;         /* axis == COLS */
    int integral;     /* every value is an integer (grey frames) */
    float satlevel;   /* raw level counted as clipped */
    float wt[RACS_PEAK_MAX_CHANNELS];
} racs_peak_view;

static inline unsigned racs_peak_raw_(const unsigned char *p, int bpp)
{
    if (bpp == 1) return *p;
    uint16_t u;
    memcpy(&u, p, 2);
    return u;
}

/* The value of the pixel at p (background pixel at bg, or NULL); sets *clip
 * when a channel that counts reached the saturation level. */
static inline float racs_peak_value_(const racs_peak_view *v, const unsigned char *p,
                                     const unsigned char *bg, uint8_t *clip)
{
    if (v->ch == 1) {
        float r = (float)racs_peak_raw_(p, v->bpp);
        *clip = r >= v->satlevel;
        return bg ? r - (float)racs_peak_raw_(bg, v->bpp) : r;
    }
    float s = 0.0f;
    uint8_t c = 0;
    for (int k = 0; k < v->ch; k++) {
        if (v->wt[k] == 0.0f) continue;
        float r = (float)racs_peak_raw_(p + k * v->bpp, v->bpp);
        c |= r >= v->satlevel;
        if (bg) r -= (float)racs_peak_raw_(bg + k * v->bpp, v->bpp);
        s += v->wt[k] * r;
    }
    *clip = c;
    return s;
}

/* The pixel at image (x, y) of the frame and of its background (or NULL). */
static inline const unsigned char *racs_peak_at_(const racs_peak_view *v, int x, int y)
{
    return (const unsigned char *)v->f->data + (size_t)y * v->f->stride + (size_t)x * (size_t)v->pxb;
}

static inline const unsigned char *racs_peak_bg_at_(const racs_peak_view *v, int x, int y)
{
    if (!v->f->background) return NULL;
    return (const unsigned char *)v->f->background + (size_t)y * v->f->bg_stride
           + (size_t)x * (size_t)v->pxb;
}

/* Samples the frame's baseline (median value) and robust noise sigma
 * (1.4826 MAD of differences of pixels RACS_PEAK_LEVEL_GAP apart along a
 * row / sqrt 2) on up to
 * RACS_PEAK_LEVEL_SAMPLES pixel pairs spread over the ROI; scratch holds
 * 2 * RACS_PEAK_LEVEL_SAMPLES floats, hist RACS_PEAK_LEVEL_BINS counts
 * (the medians of 8-bit values by counting). peak_level.c. */
#define RACS_PEAK_LEVEL_SAMPLES 1024
#define RACS_PEAK_LEVEL_GAP 3
#define RACS_PEAK_LEVEL_BINS 1024
void racs_peak_level_(const racs_peak_view *v, float *scratch, uint16_t *hist, float *baseline, float *noise);

/* The same on one float line v[0..n) (scratch of 2 n floats). */
void racs_peak_level_line_(const float *line, int n, float *scratch, float *baseline, float *noise);

#endif
