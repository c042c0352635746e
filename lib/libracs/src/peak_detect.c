/*
 * peak_detect.c - the sub-pixel estimators (racs/peak.h) on one float profile.
 *
 * The window rules of COG and BR4 are exactly those of the integer detector
 * in peak_fixed.c, so the two agree within its 1/64 px rounding.
 */
#include "peak_detect.h"

#include <math.h>
#if defined(__SSE2__) && !defined(RACS_PEAK_NO_SIMD)
#include <emmintrin.h>
#endif

void racs_peak_fir_init_(racs_peak_fir_table *t)
{
    for (int k = 0; k < RACS_PEAK_FIR_COUNT; k++) {
        float s = 0.5f + 0.25f * (float)k;
        int h = (int)ceil(3.0 * s);
        if (h > RACS_PEAK_FIR_MAXHALF) h = RACS_PEAK_FIR_MAXHALF;
        if (h < 2) h = 2;
        t->sigma[k] = s;
        t->half[k] = h;
        for (int j = 1; j <= RACS_PEAK_FIR_MAXHALF; j++) {
            t->taps[k][j - 1] = j <= h ? (float)(j * exp(-(double)(j * j) / (2.0 * s * s))) : 0.0f;
        }
    }
}

static int fir_index(const racs_peak_fir_table *t, float sigma)
{
    /* the nearest tabulated sigma; truncation is floor here (x >= 0), and
     * cheaper than floor() on targets without a rounding instruction */
    float x = (sigma - 0.5f) * 4.0f + 0.5f;
    (void)t;
    if (!(x >= 1.0f)) return 0;
    if (x >= (float)RACS_PEAK_FIR_COUNT) return RACS_PEAK_FIR_COUNT - 1;
    return (int)x;
}

int racs_peak_radius_(const racs_peak_params *p)
{
    int r = p->half_window;
    if (p->detector == RACS_PEAK_FIR || p->detector == RACS_PEAK_AUTO) r += RACS_PEAK_FIR_MAXHALF + 4;
    else r += 6; /* BR8 reads i +- 4 around m +- 1 */
    return r;
}

static int clampi(int i, int n) { return i < 0 ? 0 : (i >= n ? n - 1 : i); }

/* Linear zero crossing of g between a (g(a) <= 0 side) and a+1. */
static float zero_cross(int a, float ga, float gb)
{
    float d = gb - ga;
    return d != 0.0f ? (float)a + (-ga) / d : (float)a + 0.5f;
}

/* Blais-Rioux filtered derivative of order 4 or 8 (negative while rising). */
static float br_g(const float *v, int n, int i, int order)
{
    float s = 0.0f;
    for (int j = 1; j <= order / 2; j++) s += v[clampi(i - j, n)] - v[clampi(i + j, n)];
    return s;
}

/* Derivative-of-Gaussian response at i (same sign convention as br_g). */
static float fir_g(const racs_peak_fir_table *t, int k, const float *v, int n, int i)
{
    float s = 0.0f;
    const float *w = t->taps[k];
    const int h = t->half[k];
    if (i - h >= 0 && i + h < n) { /* inside the line: no clamping (the usual case) */
        const float *c = v + i;
        for (int j = 1; j <= h; j++) s += w[j - 1] * (c[-j] - c[j]);
        return s;
    }
    for (int j = 1; j <= h; j++) s += w[j - 1] * (v[clampi(i - j, n)] - v[clampi(i + j, n)]);
    return s;
}

/* The FIR kernel k and its response at c0 .. c0 + cn - 1, computed together
 * (fir_near) where the stripe's zero crossing is looked for. */
typedef struct fir_ctx {
    const racs_peak_fir_table *t;
    int k, c0, cn;
    float g[8];
} fir_ctx;

/* Fills fc with the responses at m - 3 .. m + 4 when the kernel stays inside
 * the line there: with SSE2 four positions per instruction, each lane the
 * same sum in the same order as fir_g (the same float). */
static void fir_near(fir_ctx *fc, const racs_peak_fir_table *t, int k, const float *v, int n, int m)
{
    fc->t = t;
    fc->k = k;
    fc->c0 = m - 3;
    fc->cn = 0;
#if defined(__SSE2__) && !defined(RACS_PEAK_NO_SIMD)
    const int h = t->half[k];
    if (fc->c0 - h < 0 || fc->c0 + 7 + h >= n) return;
    const float *c = v + fc->c0;
    __m128 s0 = _mm_setzero_ps(), s1 = _mm_setzero_ps();
    for (int j = 1; j <= h; j++) {
        const __m128 w = _mm_set1_ps(t->taps[k][j - 1]);
        s0 = _mm_add_ps(s0, _mm_mul_ps(w, _mm_sub_ps(_mm_loadu_ps(c - j), _mm_loadu_ps(c + j))));
        s1 = _mm_add_ps(s1, _mm_mul_ps(w, _mm_sub_ps(_mm_loadu_ps(c + 4 - j), _mm_loadu_ps(c + 4 + j))));
    }
    _mm_storeu_ps(fc->g, s0);
    _mm_storeu_ps(fc->g + 4, s1);
    fc->cn = 8;
#else
    (void)v;
    (void)n;
#endif
}

static float deriv_at(const float *v, int n, int i, int order, const fir_ctx *fc)
{
    if (order) return br_g(v, n, i, order);
    if ((unsigned)(i - fc->c0) < (unsigned)fc->cn) return fc->g[i - fc->c0];
    return fir_g(fc->t, fc->k, v, n, i);
}

/* The sample i with g(i) < 0 <= g(i+1) nearest to m, walking from m in the
 * direction g points (at most `steps` samples), as in peak_fixed.c; -1 when
 * there is none (a flat or noisy top): the caller keeps m. */
static int deriv_bracket(const float *v, int n, int m, int steps, int order, const fir_ctx *fc, float *ga,
                         float *gb)
{
    float g0 = deriv_at(v, n, m, order, fc);
    if (g0 < 0.0f) {
        for (int i = m; i < n - 1 && i < m + steps; i++) {
            float g1 = deriv_at(v, n, i + 1, order, fc);
            if (g1 >= 0.0f) { *ga = g0; *gb = g1; return i; }
            g0 = g1;
        }
    } else if (g0 > 0.0f) {
        for (int i = m - 1; i >= 0 && i > m - 1 - steps; i--) {
            float g1 = deriv_at(v, n, i, order, fc);
            if (g1 < 0.0f) { *ga = g1; *gb = g0; return i; }
            g0 = g1;
        }
    } else {
        *ga = *gb = 0.0f;
        return m;
    }
    return -1;
}

/* Zero crossing of g between a and a+1, from the cubic through g(a-1..a+2)
 * (Lagrange, Newton from the linear estimate): removes most of the linear
 * interpolation's bias on narrow stripes. */
static float cubic_cross(const float *v, int n, int a, float ga, float gb, const fir_ctx *fc)
{
    float gm = deriv_at(v, n, a - 1, 0, fc), g2 = deriv_at(v, n, a + 2, 0, fc);
    float x = gb != ga ? -ga / (gb - ga) : 0.5f;
    /* p(x) and p'(x) of the cubic through (-1,gm), (0,ga), (1,gb), (2,g2) */
    const float c0 = ga;
    const float c1 = -gm * (1.0f / 3.0f) - ga * 0.5f + gb - g2 * (1.0f / 6.0f);
    const float c2 = gm * 0.5f - ga + gb * 0.5f;
    const float c3 = (g2 - gm) * (1.0f / 6.0f) + (ga - gb) * 0.5f;
    for (int it = 0; it < 3; it++) {
        float p = ((c3 * x + c2) * x + c1) * x + c0;
        float dp = (3.0f * c3 * x + 2.0f * c2) * x + c1;
        if (dp == 0.0f) break;
        float d = p / dp, nx = x - d;
        if (!(nx >= 0.0f && nx <= 1.0f)) break; /* keep the linear estimate's bracket */
        x = nx;
        /* Newton converges quadratically: after a step of d the error is
         * about d^2 (the cubic's curvature is of order 1 over [0, 1]), so a
         * step below 0.01 px leaves ~1e-4 px, 200x below the best rms */
        if (fabsf(d) < 1e-2f) break;
    }
    return (float)a + x;
}

void racs_peak_base_region_(const float *v, int lo, int hi, int m, float baseline, int *bl, int *bh)
{
    const float pk = v[m], half = baseline + 0.5f * (pk - baseline);
    int l = m, r = m;
    while (l > lo && v[l - 1] > half) l--;
    while (r < hi && v[r + 1] > half) r++;
    int e = r - l + 3;
    *bl = l - e < lo ? lo : l - e;
    *bh = r + e > hi ? hi : r + e;
}

/* The least of v[a..b] (a <= b); four running minima break the chain of
 * dependent compares (the same value: min is exact). */
static float min_of(const float *v, int a, int b)
{
    float m0 = v[a], m1 = m0, m2 = m0, m3 = m0;
    int i = a + 1;
    for (; i + 3 <= b; i += 4) {
        m0 = v[i] < m0 ? v[i] : m0;
        m1 = v[i + 1] < m1 ? v[i + 1] : m1;
        m2 = v[i + 2] < m2 ? v[i + 2] : m2;
        m3 = v[i + 3] < m3 ? v[i + 3] : m3;
    }
    for (; i <= b; i++) m0 = v[i] < m0 ? v[i] : m0;
    m0 = m1 < m0 ? m1 : m0;
    m2 = m3 < m2 ? m3 : m2;
    return m2 < m0 ? m2 : m0;
}

/* The background slope across [a, b] from 3-sample means at its ends. */
static float end_slope(const float *v, int n, int a, int b)
{
    if (a < 1) a = 1;
    if (b > n - 2) b = n - 2;
    if (b - a < 4) return 0.0f;
    float l = v[a - 1] + v[a] + v[a + 1], r = v[b - 1] + v[b] + v[b + 1];
    return (r - l) / (3.0f * (float)(b - a));
}

void racs_peak_refine_(const racs_peak_params *p, const float *v, const uint8_t *sat, int n, int m,
                       racs_peak_result *r)
{
    const float pk = v[m];
    const int hw = p->half_window;
    r->peak = pk;
    if (pk - p->baseline < 2.0f * (p->threshold - p->baseline)) r->flags |= RACS_PEAK_FLAG_LOW_CONTRAST;
    int lo = m - hw < 0 ? 0 : m - hw, hi = m + hw > n - 1 ? n - 1 : m + hw;
    /* A flat top of 3 or more equal samples is a clip the camera did below
     * the configured level: those samples count as clipped too. */
    int fl = m, fr = m;
    while (fl > lo && v[fl - 1] == pk) fl--;
    while (fr < hi && v[fr + 1] == pk) fr++;
    const int plateau = fr - fl >= 2 && pk > p->threshold;
    const int clipped = (sat && sat[m]) || plateau;
    const float clip = plateau ? pk : INFINITY;
    if (clipped) r->flags |= RACS_PEAK_FLAG_SATURATED;

    /* The local baseline (least sample within the search radius) and the
     * run l..rr above half way from it to the peak: the width is measured
     * on the stripe itself, not over a lit scene that sits under it. */
    int bl, bh;
    racs_peak_base_region_(v, lo, hi, m, p->baseline, &bl, &bh);
    const float base = min_of(v, bl, bh);
    const float half = base + 0.5f * (pk - base);
    int l = m, rr = m;
    while (l > lo && v[l - 1] > half) l--;
    while (rr < hi && v[rr + 1] > half) rr++;
    /* A run cut by the line end or the radius gets its edge half a pixel out;
     * so does a flank that does not fall (a flat profile: the interpolation
     * would be 0/0, found by fuzz/targets/fuzz_peak.c). */
    float xl = l > 0 && v[l - 1] <= half && v[l] > v[l - 1]
                   ? (float)(l - 1) + (half - v[l - 1]) / (v[l] - v[l - 1])
                   : (float)l - 0.5f;
    float xr = rr < n - 1 && v[rr + 1] <= half && v[rr] > v[rr + 1]
                   ? (float)rr + (v[rr] - half) / (v[rr] - v[rr + 1])
                   : (float)rr + 0.5f;
    r->width = xr - xl;
    /* the beam reaches past the search radius: no window can hold it */
    if ((l == lo && lo > 0) || (rr == hi && hi < n - 1)) r->flags |= RACS_PEAK_FLAG_SUSPECT;

    int det = p->detector;
    if (det == RACS_PEAK_SATURATION && !clipped) det = RACS_PEAK_COG;
    if (det == RACS_PEAK_AUTO) det = clipped ? RACS_PEAK_GAUSSFIT : RACS_PEAK_FIR;
    /* the 3-point and Blais-Rioux estimators see only the flat top */
    if (clipped && (det == RACS_PEAK_GAUSS3 || det == RACS_PEAK_PARABOLA3 || det == RACS_PEAK_BR4 ||
                    det == RACS_PEAK_BR8))
        r->flags |= RACS_PEAK_FLAG_SUSPECT;
    float pos = (float)m;
    switch (det) {
    case RACS_PEAK_COG: {
        int e = (rr - l + 2) / 2;
        if (e > hw) e = hw;
        int a = l - e, b = rr + e;
        if (a < m - hw) a = m - hw;
        if (b > m + hw) b = m + hw;
        if (a < 0) { a = 0; r->flags |= RACS_PEAK_FLAG_EDGE; }
        if (b > n - 1) { b = n - 1; r->flags |= RACS_PEAK_FLAG_EDGE; }
        float s0 = 0.0f, s1 = 0.0f;
        for (int i = a; i <= b; i++) {
            float w = v[i] - p->threshold;
            w = w > 0.0f ? w : 0.0f; /* branch-free: a max instruction */
            s0 += w;
            s1 += (float)(i - m) * w;
        }
        if (s0 > 0.0f) pos = (float)m + s1 / s0;
        break;
    }
    case RACS_PEAK_GAUSS3:
    case RACS_PEAK_PARABOLA3: {
        if (m == 0 || m == n - 1) { r->flags |= RACS_PEAK_FLAG_EDGE; break; }
        float a = v[m - 1], b = v[m], c = v[m + 1];
        if (det == RACS_PEAK_GAUSS3) {
            /* the log needs positive samples; a floor of 1e-3 of the peak keeps
             * a zero neighbour from sending the estimate to infinity */
            float fl3 = 1e-3f * (b > 0.0f ? b : 1.0f);
            a = logf(a > fl3 ? a : fl3);
            c = logf(c > fl3 ? c : fl3);
            b = logf(b > fl3 ? b : fl3);
        }
        float den = a - 2.0f * b + c;
        if (den < 0.0f) {
            float d = 0.5f * (a - c) / den;
            if (d > 0.5f) d = 0.5f;
            if (d < -0.5f) d = -0.5f;
            pos = (float)m + d;
        }
        break;
    }
    case RACS_PEAK_BR4:
    case RACS_PEAK_BR8: {
        int h = det == RACS_PEAK_BR4 ? 2 : 4;
        if (m < h || m > n - 1 - h) r->flags |= RACS_PEAK_FLAG_EDGE;
        float ga, gb;
        int a = deriv_bracket(v, n, m, hw, 2 * h, NULL, &ga, &gb);
        if (a >= 0) pos = ga == gb ? (float)a : zero_cross(a, ga, gb);
        break;
    }
    case RACS_PEAK_FIR: {
        float s = p->fir_sigma > 0.0f ? p->fir_sigma : r->width / 2.3548f;
        int k = fir_index(p->fir, s);
        int h = p->fir->half[k];
        if (m < h + 1 || m > n - 2 - h) r->flags |= RACS_PEAK_FLAG_EDGE;
        float ga, gb;
        fir_ctx fc;
        fir_near(&fc, p->fir, k, v, n, m);
        int a = deriv_bracket(v, n, m, hw, 0, &fc, &ga, &gb);
        if (a >= 0) pos = ga == gb ? (float)a : cubic_cross(v, n, a, ga, gb, &fc);
        if (p->detector == RACS_PEAK_AUTO) {
            /* A background slope g shifts the derivative's zero crossing by
             * about 2 sqrt2 g s^2 / A px; past 0.02 px the fit takes over. */
            float sk = p->fir->sigma[k], amp = pk - base;
            float g = end_slope(v, n, m - h - 2, m + h + 2);
            if (amp > 0.0f && fabsf(g) * sk * sk * 2.83f > 0.02f * amp) det = RACS_PEAK_GAUSSFIT;
            /* a weak peak among others may be noise on a slope too shallow to
             * measure over the kernel: the fit's height tells (SUSPECT below) */
            const uint16_t weak = RACS_PEAK_FLAG_LOW_CONTRAST | RACS_PEAK_FLAG_MULTI;
            if ((r->flags & weak) == weak) det = RACS_PEAK_GAUSSFIT;
        }
        break;
    }
    case RACS_PEAK_SATURATION:
        /* clipped plateau: the flanks at half the plateau level are symmetric
         * about the beam centre, whatever height the clipping hid */
        pos = 0.5f * (xl + xr);
        if (l == 0 || rr == n - 1) r->flags |= RACS_PEAK_FLAG_EDGE;
        break;
    default:
        break;
    }
    if (det == RACS_PEAK_GAUSSFIT) { /* asked for, or AUTO on a clipped or sloped beam */
        /* the run and twice as much again on each side (about +-6 sigma):
         * background on both sides pins the slope, which otherwise trades
         * variance with the centre; a clipped top keeps the run and as much
         * again (its few flank samples would drown in background) */
        int e = clipped ? rr - l + 3 : 2 * (rr - l) + 3;
        int a = l - e, b = rr + e;
        if (a < m - hw) a = m - hw;
        if (b > m + hw) b = m + hw;
        if (a < 0) { a = 0; r->flags |= RACS_PEAK_FLAG_EDGE; }
        if (b > n - 1) { b = n - 1; r->flags |= RACS_PEAK_FLAG_EDGE; }
        float c0 = 0.5f * (xl + xr), s0 = r->width / 2.3548f;
        float height;
        float c = racs_peak_gauss_fit_(v, clipped ? sat : NULL, clip, a, b, m, c0, clipped ? 0.7f * s0 : s0,
                                       base, &height);
        if (c == c) {
            pos = c;
            /* a beam lower than the detection margin over its own background
             * is a noise peak on a slope, not the stripe */
            if (height < p->threshold - p->baseline) r->flags |= RACS_PEAK_FLAG_SUSPECT;
        } else {
            pos = c0;
            r->flags |= RACS_PEAK_FLAG_SUSPECT;
        }
    }
    if (!isfinite(pos)) {
        pos = (float)m;
        r->flags |= RACS_PEAK_FLAG_SUSPECT;
    }
    r->pos = pos;
}
