/*
 * peak_level.c - the baseline and noise a frame's threshold is set from
 * (racs/peak.h, noise_k > 0).
 *
 * The noise is measured on differences of horizontal neighbours (3 px
 * apart, past the colour blocks of subsampled cameras): a lit
 * scene, a background gradient or the stripe itself move few of them, so
 * their median absolute value is the pixel noise (x sqrt 2) wherever the
 * scene is smooth, with or without a laser-off frame. The baseline is the
 * median value: the stripe covers far fewer than half of the samples. On
 * integer data the medians are interpolated inside their tie (the noise of
 * an 8-bit camera is often below 1 DN, where the plain median of |d| is 0).
 */
#include "peak_view.h"

#include <math.h>

static void swapf(float *a, float *b)
{
    float t = *a;
    *a = *b;
    *b = t;
}

/* The k-th smallest of a[0..n) (Hoare's selection; reorders a). */
static float select_k(float *a, int n, int k)
{
    int lo = 0, hi = n - 1;
    while (lo < hi) {
        float x = a[lo + (hi - lo) / 2];
        int i = lo, j = hi;
        while (i <= j) {
            while (a[i] < x) i++;
            while (a[j] > x) j--;
            if (i <= j) {
                swapf(&a[i], &a[j]);
                i++;
                j--;
            }
        }
        if (k <= j) hi = j;
        else if (k >= i) lo = i;
        else break;
    }
    return a[k];
}

/* The median of a[0..n); on integer data interpolated within the run of
 * samples equal to it (the bin m +- 1/2; [0, 1/2) for absolute values,
 * `nonneg`), so that a median inside a tie is resolved below one unit. */
static float median(float *a, int n, int integral, int nonneg)
{
    float m = select_k(a, n, n / 2);
    if (!integral) return m;
    int below = 0, equal = 0;
    for (int i = 0; i < n; i++) {
        below += a[i] < m;
        equal += a[i] == m;
    }
    float lo = nonneg && m == 0.0f ? 0.0f : m - 0.5f;
    float width = nonneg && m == 0.0f ? 0.5f : 1.0f;
    return lo + width * ((0.5f * (float)n - (float)below) / (float)equal);
}

/* median() of integer values in [-RACS_PEAK_LEVEL_BINS / 4,
 * 3 RACS_PEAK_LEVEL_BINS / 4) (8-bit samples, their differences with a
 * laser-off frame and the absolute differences of those) by counting them
 * into hist: the same k-th smallest, below and equal counts, the same
 * floats; 0 when a value is outside (median() then). */
static int median_counted(const float *a, int n, int nonneg, uint16_t *hist, float *out)
{
    const int off = RACS_PEAK_LEVEL_BINS / 4;
    for (int i = 0; i < RACS_PEAK_LEVEL_BINS; i++) hist[i] = 0;
    for (int i = 0; i < n; i++) {
        if (!(a[i] >= (float)-off && a[i] < (float)(RACS_PEAK_LEVEL_BINS - off))) return 0;
        const int b = (int)a[i] + off;
        if ((float)(b - off) != a[i]) return 0;
        hist[b]++;
    }
    const int k = n / 2;
    int below = 0, b = 0;
    while (below + (int)hist[b] <= k) below += (int)hist[b++];
    const float m = (float)(b - off);
    const int equal = (int)hist[b];
    const float lo = nonneg && m == 0.0f ? 0.0f : m - 0.5f;
    const float width = nonneg && m == 0.0f ? 0.5f : 1.0f;
    *out = lo + width * ((0.5f * (float)n - (float)below) / (float)equal);
    return 1;
}

static float median_of(float *a, int n, int integral, int nonneg, uint16_t *hist)
{
    float m;
    if (integral && hist && median_counted(a, n, nonneg, hist, &m)) return m;
    return median(a, n, integral, nonneg);
}

static void finish(float *val, float *dif, int k, int integral, uint16_t *hist, float *baseline, float *noise)
{
    if (k == 0) {
        *baseline = 0.0f;
        *noise = 0.0f;
        return;
    }
    *baseline = median_of(val, k, integral, 0, hist);
    float md = median_of(dif, k, integral, 1, hist);
    *noise = md > 0.0f ? 1.4826f * md / 1.41421356f : 0.0f;
}

/* The samples of racs_peak_level_ on an 8-bit grey frame, the same
 * values: the pixel pairs of `rows` rows, x stepped by (w - gap) / pairs
 * exactly (quotient and remainder, no division per pixel), the rows
 * fetched ahead (from DRAM one row after another waited for each). */
static int sample_u8(const racs_peak_view *v, int rows, int pairs, int gap, float *val, float *dif)
{
    const racs_peak_frame *f = v->f;
    const uint8_t *row[8], *brow[8];
    for (int r = 0; r < rows; r++) {
        const int y = v->y0 + (int)(((long)(2 * r + 1) * v->h) / (2L * rows));
        row[r] = (const uint8_t *)f->data + (size_t)y * f->stride + (size_t)v->x0;
        brow[r] = f->background ? (const uint8_t *)f->background + (size_t)y * f->bg_stride + (size_t)v->x0 : NULL;
#if defined(__GNUC__)
        for (int x = 0; x < v->w; x += 64) {
            __builtin_prefetch(row[r] + x);
            if (brow[r]) __builtin_prefetch(brow[r] + x);
        }
#endif
    }
    const int span = v->w - gap, q = span / pairs, rq = span % pairs;
    int k = 0;
    for (int r = 0; r < rows; r++) {
        const uint8_t *p = row[r], *bp = brow[r];
        int x = 0, rem = 0; /* x = floor(j * span / pairs) */
        for (int j = 0; j < pairs; j++) {
            float a = (float)p[x], b = (float)p[x + gap];
            if (bp) {
                a -= (float)bp[x];
                b -= (float)bp[x + gap];
            }
            val[k] = a;
            dif[k] = fabsf(b - a);
            k++;
            x += q;
            rem += rq;
            if (rem >= pairs) {
                rem -= pairs;
                x++;
            }
        }
    }
    return k;
}

void racs_peak_level_(const racs_peak_view *v, float *scratch, uint16_t *hist, float *baseline, float *noise)
{
    float *val = scratch, *dif = scratch + RACS_PEAK_LEVEL_SAMPLES;
    const int rows = v->h < 8 ? v->h : 8;
    const int per_row = RACS_PEAK_LEVEL_SAMPLES / rows;
    /* neighbours RACS_PEAK_LEVEL_GAP apart: cameras that share colour
     * between 2-pixel blocks (chroma subsampling, demosaicing) make adjacent
     * pixels' noise equal, which would hide it */
    const int gap = v->w > RACS_PEAK_LEVEL_GAP ? RACS_PEAK_LEVEL_GAP : 1;
    const int pairs = v->w - gap < per_row ? v->w - gap : per_row;
    int k = 0;
    uint8_t clip;
    if (v->bpp == 1 && v->ch == 1 && pairs > 0) {
        k = sample_u8(v, rows, pairs, gap, val, dif);
        finish(val, dif, k, v->integral, hist, baseline, noise);
        return;
    }
    for (int r = 0; r < rows && pairs > 0; r++) {
        int y = v->y0 + (int)(((long)(2 * r + 1) * v->h) / (2L * rows));
        for (int j = 0; j < pairs; j++) {
            int x = v->x0 + (int)(((long)j * (v->w - gap)) / pairs);
            float a = racs_peak_value_(v, racs_peak_at_(v, x, y), racs_peak_bg_at_(v, x, y), &clip);
            float b = racs_peak_value_(v, racs_peak_at_(v, x + gap, y), racs_peak_bg_at_(v, x + gap, y), &clip);
            val[k] = a;
            dif[k] = fabsf(b - a);
            k++;
        }
    }
    if (k == 0) { /* a one-pixel-wide ROI: its values, no noise figure */
        for (int y = 0; y < v->h && k < RACS_PEAK_LEVEL_SAMPLES; y++) {
            val[k] = racs_peak_value_(v, racs_peak_at_(v, v->x0, v->y0 + y),
                                      racs_peak_bg_at_(v, v->x0, v->y0 + y), &clip);
            dif[k++] = 0.0f;
        }
    }
    finish(val, dif, k, v->integral, hist, baseline, noise);
}

void racs_peak_level_line_(const float *line, int n, float *scratch, float *baseline, float *noise)
{
    float *val = scratch, *dif = scratch + n;
    int k = 0;
    const int gap = n > RACS_PEAK_LEVEL_GAP ? RACS_PEAK_LEVEL_GAP : 1;
    for (int i = 0; i + gap < n; i++) {
        val[k] = line[i];
        dif[k++] = fabsf(line[i + gap] - line[i]);
    }
    if (k == 0) {
        val[0] = line[0];
        dif[0] = 0.0f;
        k = 1;
    }
    int integral = 1;
    for (int i = 0; i < n && integral; i++) integral = line[i] == floorf(line[i]);
    finish(val, dif, k, integral, NULL, baseline, noise);
}
