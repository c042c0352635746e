/*
 * peak.c - racs/peak.h: the handle, input checks and the per-frame driver.
 *
 * Per frame the driver (0) estimates the baseline and noise on a few sampled
 * rows (peak_level.c) and sets the threshold from them; per profile it (1)
 * finds the peak sample and counts the runs above the threshold, then (2)
 * copies the samples around the peak into the handle's float line,
 * background subtracted and colour weighted, and lets peak_detect.c refine
 * it. Nothing is allocated after racs_peak_create.
 *
 * Two paths give the same results (tested):
 *  - fast: 8-bit grey frames, policy STRONGEST (or count_peaks 0); with a
 *    background frame the sweeps run on the saturated difference
 *    (frame - background)+, which has the same maximum and runs as the
 *    signed one while the threshold is >= 1, and the refinement reads the
 *    signed difference.
 *    Rows: a vector max and run count, memchr, then the detector's radius
 *    around the maximum copied with SIMD. Columns: one sweep over the frame
 *    keeps, per column, the running maximum, its first row and the run count
 *    (AVX2: blocks of 32 rows read row after row into the block's maxima,
 *    then merged; SSE2 and plain C: strips over L1-sized blocks of rows, the
 *    state in registers). FIR and AUTO with AVX2 refine 16 columns at a time
 *    in the lanes (peak_lanes.c) from the frame's rows once the sweep
 *    is done (refined during the sweep, with the rows still to sweep
 *    prefetched meanwhile, they took longer: the lanes waited for the miss
 *    buffers and the prefetches overflowed L2); else 16
 *    columns at a time the rows their spans reach are copied into a tile,
 *    and of each column only the span the detector reads (found with its own
 *    walks) is converted. SSE2 where the compiler targets it (every x86-64),
 *    AVX2 where the CPU has it (chosen at create), plain C otherwise (AVR,
 *    Cortex-M; RACS_PEAK_NO_SIMD forces it, see tests/c/test_peak_scalar.c).
 *  - generic: everything else (colour, 16-bit, windows on columns,
 *    FIRST/LAST). Each whole profile is copied (columns 16 at a time) and
 *    every run's maximum is examined.
 */
#include "racs/peak.h"
#include "peak_detect.h"
#include "peak_view.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#if defined(__SSE2__) && !defined(RACS_PEAK_NO_SIMD)
#include <emmintrin.h>
#define RACS_PEAK_SSE2 1
#endif
/* GCC and Clang compile AVX2 functions into an SSE2 build and say at run
 * time whether the CPU has it */
#if defined(RACS_PEAK_SSE2) && defined(__GNUC__) && (defined(__x86_64__) || defined(__i386__))
#include <immintrin.h>
#define RACS_PEAK_AVX2 1
#endif

struct racs_peak {
    racs_peak_config cfg;
    racs_peak_params par;
    racs_peak_fir_table fir;
    float *line;      /* one profile, background subtracted (max_length) */
    uint8_t *sat;     /* its clipped-sample marks (max_length) */
    uint8_t *colmax;  /* column sweep: running maximum per column (max_length) */
    uint16_t *colarg; /* column sweep: row of that maximum (max_length) */
    uint8_t *colsince; /* column sweep, counting: samples below threshold since the last one above (sat. 255) */
    uint8_t *colcnt;   /* column sweep, counting: runs above threshold so far (saturating at 255) */
    uint8_t *colrec;   /* AVX2 column sweep, counting: the last three rows' above-threshold masks (3 x max_length) */
    uint8_t *colblk;   /* AVX2 column sweep: the maximum of each column over a block of rows (max_length) */
    float *blk;       /* generic column path: RACS_PEAK_BLOCK whole columns, column-major */
    uint8_t *blksat;  /* and their clipped-sample marks */
    uint8_t *diff;    /* 8-bit background path: one row of (frame - background)+ */
    float *samp;      /* level estimate: sampled values and neighbour differences */
    uint16_t *hist;   /* level estimate: counts of 8-bit values (RACS_PEAK_LEVEL_BINS) */
    float noise;      /* the last frame's robust noise sigma */
    int have_level;   /* a frame has been processed */
    uint8_t *tile;    /* column refinement: RACS_PEAK_TILE columns of the rows their spans reach, column-major */
    uint8_t *tile_bg; /* and of the background frame */
    int avx2;         /* the CPU runs AVX2: the column sweep takes 32 columns at once */
};

/* Runs counted per profile saturate here (the SIMD sweep counts in bytes). */
#define RACS_PEAK_MAX_COUNT 255

/* Columns copied together by the generic column path: reading a frame
 * column by column touches one cache line per pixel; copying 16 columns at
 * once reads each row's 16 bytes in one go. */
#define RACS_PEAK_BLOCK 16

/* Columns refined from one tile of copied rows (cols_fast). */
#define RACS_PEAK_TILE 16

racs_peak_config racs_peak_config_default(void)
{
    racs_peak_config c;
    c.detector = RACS_PEAK_AUTO;
    c.axis = RACS_PEAK_ROWS;
    c.policy = RACS_PEAK_STRONGEST;
    c.threshold = 0.0f;
    c.saturation = 0.0f;
    c.half_window = 32;
    c.fir_sigma = 0.0f;
    c.min_gap = 3;
    c.count_peaks = 1;
    c.max_length = 8192;
    c.noise_k = 6.0f;
    for (int i = 0; i < RACS_PEAK_MAX_CHANNELS; i++) c.weights[i] = 0.0f;
    return c;
}

racs_peak_frame racs_peak_frame_make(const void *data, int width, int height, size_t stride, int bits)
{
    racs_peak_frame f;
    memset(&f, 0, sizeof f);
    f.data = data;
    f.width = width;
    f.height = height;
    f.stride = stride;
    f.bits = bits;
    f.channels = 1;
    return f;
}

const char *racs_peak_detector_name(int d)
{
    static const char *const names[RACS_PEAK_DETECTOR_COUNT] = {
        "cog", "gauss3", "parabola3", "br4", "br8", "fir", "saturation", "gaussfit", "auto"};
    return d >= 0 && d < RACS_PEAK_DETECTOR_COUNT ? names[d] : "unknown";
}

/* Taking long keeps 16-bit-int targets (AVR) from warning about constant comparisons. */
static uint16_t clamp_u16(long x) { return x > 65535L ? (uint16_t)65535u : (uint16_t)x; }

static int config_ok(const racs_peak_config *c)
{
    if (c->detector < 0 || c->detector >= RACS_PEAK_DETECTOR_COUNT) return 0;
    if (c->axis != RACS_PEAK_ROWS && c->axis != RACS_PEAK_COLS) return 0;
    if (c->policy < RACS_PEAK_STRONGEST || c->policy > RACS_PEAK_LAST) return 0;
    if (!isfinite(c->threshold) || !isfinite(c->saturation) || c->saturation < 0.0f) return 0;
    if (c->half_window < 2 || c->half_window > RACS_PEAK_MAX_HALF_WINDOW) return 0;
    if (!isfinite(c->fir_sigma) || (c->fir_sigma != 0.0f && (c->fir_sigma < 0.5f || c->fir_sigma > 6.0f)))
        return 0;
    if (c->min_gap < 0 || c->min_gap > 255 || c->count_peaks < 0 || c->count_peaks > 1) return 0;
    if (c->max_length < 1 || (long)clamp_u16(c->max_length) != (long)c->max_length) return 0;
    if (!(c->noise_k >= 0.0f && c->noise_k <= 1000.0f)) return 0;
    for (int i = 0; i < RACS_PEAK_MAX_CHANNELS; i++)
        if (!(c->weights[i] >= -1e6f && c->weights[i] <= 1e6f)) return 0;
    return 1;
}

int racs_peak_create(const racs_peak_config *cfg, racs_peak **out)
{
    if (!cfg || !out) return RACS_EINVAL;
    if (!config_ok(cfg)) return RACS_EINVAL;
    racs_peak *pk = (racs_peak *)calloc(1, sizeof *pk);
    if (!pk) return RACS_ENOMEM;
    size_t n = (size_t)cfg->max_length;
    pk->line = (float *)malloc(n * sizeof *pk->line);
    pk->sat = (uint8_t *)malloc(n);
    pk->colmax = (uint8_t *)malloc(n);
    pk->colarg = (uint16_t *)malloc(n * sizeof *pk->colarg);
    pk->colsince = (uint8_t *)malloc(n);
    pk->colcnt = (uint8_t *)malloc(n);
    pk->colrec = (uint8_t *)malloc(3 * n);
    pk->colblk = (uint8_t *)malloc(n + 63); /* used from a 64-byte boundary on */
    pk->blk = (float *)malloc(n * RACS_PEAK_BLOCK * sizeof *pk->blk);
    pk->blksat = (uint8_t *)malloc(n * RACS_PEAK_BLOCK);
    pk->diff = (uint8_t *)malloc(n);
    pk->samp = (float *)malloc(2 * RACS_PEAK_LEVEL_SAMPLES * sizeof *pk->samp);
    pk->hist = (uint16_t *)malloc(RACS_PEAK_LEVEL_BINS * sizeof *pk->hist);
    pk->tile = (uint8_t *)malloc(n * RACS_PEAK_TILE);
    pk->tile_bg = (uint8_t *)malloc(n * RACS_PEAK_TILE);
    if (!pk->line || !pk->sat || !pk->colmax || !pk->colarg || !pk->colsince || !pk->colcnt || !pk->colrec || !pk->colblk ||
        !pk->blk || !pk->blksat || !pk->diff || !pk->samp || !pk->hist || !pk->tile || !pk->tile_bg) {
        racs_peak_destroy(pk);
        return RACS_ENOMEM;
    }
    pk->cfg = *cfg;
#ifdef RACS_PEAK_AVX2
    __builtin_cpu_init();
    pk->avx2 = __builtin_cpu_supports("avx2") != 0;
#endif
    racs_peak_fir_init_(&pk->fir);
    pk->par.detector = cfg->detector;
    pk->par.threshold = cfg->threshold;
    pk->par.baseline = 0.0f;
    pk->par.half_window = cfg->half_window;
    pk->par.fir_sigma = cfg->fir_sigma;
    pk->par.fir = &pk->fir;
    *out = pk;
    return RACS_OK;
}

void racs_peak_destroy(racs_peak *pk)
{
    if (!pk) return;
    free(pk->line);
    free(pk->sat);
    free(pk->colmax);
    free(pk->colarg);
    free(pk->colsince);
    free(pk->colcnt);
    free(pk->colrec);
    free(pk->colblk);
    free(pk->blk);
    free(pk->blksat);
    free(pk->diff);
    free(pk->samp);
    free(pk->hist);
    free(pk->tile);
    free(pk->tile_bg);
    free(pk);
}

int racs_peak_create_scalar(int detector, int axis, int policy, double threshold, double saturation,
                            int half_window, double fir_sigma, int min_gap, int count_peaks,
                            int max_length, double noise_k, const float *weights, int n_weights,
                            racs_peak **out)
{
    if (n_weights < 0 || n_weights > RACS_PEAK_MAX_CHANNELS || (n_weights > 0 && !weights))
        return RACS_EINVAL;
    racs_peak_config c = racs_peak_config_default();
    c.detector = detector;
    c.axis = axis;
    c.policy = policy;
    c.threshold = (float)threshold;
    c.saturation = (float)saturation;
    c.half_window = half_window;
    c.fir_sigma = (float)fir_sigma;
    c.min_gap = min_gap;
    c.count_peaks = count_peaks;
    c.max_length = max_length;
    c.noise_k = (float)noise_k;
    for (int i = 0; i < n_weights; i++) c.weights[i] = weights[i];
    return racs_peak_create(&c, out);
}

/* ---- where results go: an array of structs or separate arrays ---- */
typedef struct out_desc {
    racs_peak_result *aos; /* an array of structs, or NULL: the fields below */
    char *pos, *peak, *width, *flags, *count;
    size_t step_f, step_u; /* bytes between consecutive floats / uint16s */
} out_desc;

/* put() from values: a result assembled field by field in memory and read
 * back by put() has its flags and count loaded as one word, which waits
 * for the two halfword stores (no store forwarding). */
static inline void put_fields(const out_desc *o, int i, float pos, float peak, float width, uint16_t flags,
                              uint16_t count)
{
    if (o->aos) {
        racs_peak_result *d = o->aos + i;
        d->pos = pos;
        d->peak = peak;
        d->width = width;
        d->flags = flags;
        d->count = count;
        return;
    }
    memcpy(o->pos + (size_t)i * o->step_f, &pos, sizeof(float));
    memcpy(o->peak + (size_t)i * o->step_f, &peak, sizeof(float));
    memcpy(o->width + (size_t)i * o->step_f, &width, sizeof(float));
    memcpy(o->flags + (size_t)i * o->step_u, &flags, sizeof(uint16_t));
    memcpy(o->count + (size_t)i * o->step_u, &count, sizeof(uint16_t));
}

static void put(const out_desc *o, int i, const racs_peak_result *r)
{
    if (o->aos) { /* field by field: a struct copy loads r whole just after its fields were stored one by one,
                   * which waits (no store forwarding) */
        racs_peak_result *d = o->aos + i;
        d->pos = r->pos;
        d->peak = r->peak;
        d->width = r->width;
        d->flags = r->flags;
        d->count = r->count;
        return;
    }
    memcpy(o->pos + (size_t)i * o->step_f, &r->pos, sizeof(float));
    memcpy(o->peak + (size_t)i * o->step_f, &r->peak, sizeof(float));
    memcpy(o->width + (size_t)i * o->step_f, &r->width, sizeof(float));
    memcpy(o->flags + (size_t)i * o->step_u, &r->flags, sizeof(uint16_t));
    memcpy(o->count + (size_t)i * o->step_u, &r->count, sizeof(uint16_t));
}

/* ---- the frame as the driver sees it ---- */
typedef racs_peak_view view;

static int check_frame(const racs_peak *pk, const racs_peak_frame *f, view *v)
{
    if (!f->data || f->width <= 0 || f->height <= 0) return RACS_EINVAL;
    if (f->bits < 8 || f->bits > 16) return RACS_ENOTSUP;
    if (f->channels < 0 || f->channels > RACS_PEAK_MAX_CHANNELS) return RACS_ENOTSUP;
    v->ch = f->channels ? f->channels : 1;
    v->bpp = f->bits > 8 ? 2 : 1;
    v->pxb = v->bpp * v->ch;
    v->integral = 1;
    if (v->ch > 1) {
        int any = 0;
        for (int k = 0; k < RACS_PEAK_MAX_CHANNELS; k++) {
            v->wt[k] = k < v->ch ? pk->cfg.weights[k] : 0.0f;
            any |= v->wt[k] != 0.0f;
            if (v->wt[k] != floorf(v->wt[k])) v->integral = 0; /* integer weights keep values integer */
        }
        if (!any) return RACS_EINVAL;
    }
    if (f->stride < (size_t)f->width * (size_t)v->pxb) return RACS_ESIZE;
    if (f->background) {
        if (f->bg_width != f->width || f->bg_height != f->height) return RACS_ESIZE;
        if (f->bg_stride < (size_t)f->width * (size_t)v->pxb) return RACS_ESIZE;
    }
    if (!f->window_lo != !f->window_hi) return RACS_EINVAL;
    if (f->roi_w == 0 && f->roi_h == 0 && f->roi_x == 0 && f->roi_y == 0) {
        v->x0 = 0; v->y0 = 0; v->w = f->width; v->h = f->height;
    } else {
        if (f->roi_w <= 0 || f->roi_h <= 0 || f->roi_x < 0 || f->roi_y < 0) return RACS_ERANGE;
        if ((long)f->roi_x + f->roi_w > f->width || (long)f->roi_y + f->roi_h > f->height) return RACS_ERANGE;
        v->x0 = f->roi_x; v->y0 = f->roi_y; v->w = f->roi_w; v->h = f->roi_h;
    }
    v->cols = pk->cfg.axis == RACS_PEAK_COLS;
    v->nprof = v->cols ? v->w : v->h;
    v->len = v->cols ? v->h : v->w;
    if (v->w > pk->cfg.max_length || v->h > pk->cfg.max_length) return RACS_ESIZE;
    v->satlevel = pk->cfg.saturation > 0.0f ? pk->cfg.saturation : (float)((1L << f->bits) - 1);
    v->f = f;
    return RACS_OK;
}

/* The frame's threshold: absolute (noise_k 0), or baseline + the larger of
 * `threshold`, noise_k robust sigmas and one 8-bit step at this bit depth;
 * rounded up on integer data so that the 8-bit sweeps test it exactly. */
static void set_level(racs_peak *pk, const view *v)
{
    if (pk->cfg.noise_k == 0.0f) {
        pk->par.threshold = pk->cfg.threshold;
        pk->par.baseline = 0.0f;
        pk->noise = 0.0f;
    } else {
        float base, noise;
        racs_peak_level_(v, pk->samp, pk->hist, &base, &noise);
        float margin = pk->cfg.noise_k * noise, step = (float)(1L << (v->f->bits - 8));
        if (margin < pk->cfg.threshold) margin = pk->cfg.threshold;
        if (margin < step) margin = step;
        float t = base + margin;
        pk->par.threshold = v->integral ? ceilf(t) : t;
        pk->par.baseline = base;
        pk->noise = noise;
    }
    pk->have_level = 1;
}

/* Copies samples a..b (ROI coordinates along profile p) into line/sat. */
static void gather(racs_peak *pk, const view *v, int p, int a, int b)
{
    const racs_peak_frame *f = v->f;
    int x, y;
    ptrdiff_t step, bstep;
    if (v->cols) { x = v->x0 + p; y = v->y0 + a; step = (ptrdiff_t)f->stride; bstep = (ptrdiff_t)f->bg_stride; }
    else { x = v->x0 + a; y = v->y0 + p; step = v->pxb; bstep = v->pxb; }
    const unsigned char *src = racs_peak_at_(v, x, y), *bg = racs_peak_bg_at_(v, x, y);
    float *out = pk->line;
    uint8_t *sat = pk->sat;
    const float sl = v->satlevel;
    int n = b - a + 1;
    if (v->ch == 1 && v->bpp == 1) {
        for (int i = 0; i < n; i++) {
            float r = (float)src[i * step];
            sat[i] = r >= sl;
            out[i] = bg ? r - (float)bg[i * bstep] : r;
        }
    } else {
        for (int i = 0; i < n; i++) out[i] = racs_peak_value_(v, src + i * step, bg ? bg + i * bstep : NULL, &sat[i]);
    }
}

/* Picks the peak of line[0..n) per policy; returns its index or -1, sets *count. */
static int choose_peak(const racs_peak *pk, const float *v, int n, int *count)
{
    const float t = pk->par.threshold;
    if (!pk->cfg.count_peaks) {
        int m = 0;
        for (int i = 1; i < n; i++) if (v[i] > v[m]) m = i;
        *count = v[m] >= t;
        return v[m] >= t ? m : -1;
    }
    /* a run ends when at least max(min_gap, 1) samples below threshold follow it */
    const int gap = pk->cfg.min_gap > 1 ? pk->cfg.min_gap : 1, policy = pk->cfg.policy;
    int c = 0, last = 0, rm = -1, best = -1;
    for (int i = 0; i < n; i++) {
        if (!(v[i] >= t)) continue;
        if (c == 0 || i - last - 1 >= gap) {
            if (c > 0 && (best < 0 || policy == RACS_PEAK_LAST ||
                          (policy == RACS_PEAK_STRONGEST && v[rm] > v[best])))
                best = rm;
            c++;
            rm = i;
        } else if (v[i] > v[rm]) {
            rm = i;
        }
        last = i;
    }
    if (c > 0 && (best < 0 || policy == RACS_PEAK_LAST || (policy == RACS_PEAK_STRONGEST && v[rm] > v[best])))
        best = rm;
    *count = c > RACS_PEAK_MAX_COUNT ? RACS_PEAK_MAX_COUNT : c;
    return best;
}

static void none_result(racs_peak_result *r, float maxval)
{
    r->pos = NAN;
    r->peak = maxval;
    r->width = 0.0f;
    r->flags = RACS_PEAK_FLAG_NONE;
    r->count = 0;
}

/* none_result() straight into the output (see put_fields) */
static void put_none(const out_desc *o, int i, float maxval)
{
    put_fields(o, i, NAN, maxval, 0.0f, RACS_PEAK_FLAG_NONE, 0);
}

/* The profile's search range [*a, *b] in ROI coordinates; 0 when empty. */
static int profile_range(const view *v, int p, int *a, int *b)
{
    int origin = v->cols ? v->y0 : v->x0;
    *a = 0;
    *b = v->len - 1;
    if (v->f->window_lo) {
        long lo = (long)v->f->window_lo[p] - origin, hi = (long)v->f->window_hi[p] - origin;
        if (lo > *a) *a = lo > *b ? *b + 1 : (int)lo;
        if (hi < *b) *b = hi < 0 ? -1 : (int)hi;
    }
    return *a <= *b;
}

/* 8-bit fast paths: the samples of profile p that racs_peak_refine_ will
 * read around m, found with its own walks (same float arithmetic on the
 * same integer values) on the image, so that only those are copied: a few
 * dozen per profile instead of the whole search radius. */
static void local_span(const racs_peak *pk, const uint8_t *base, size_t step, const uint8_t *bg, size_t bstep,
                       int a, int b, int m, int *s, int *e)
{
#define PX(i) (bg ? (float)base[(size_t)(i) * step] - (float)bg[(size_t)(i) * bstep] : (float)base[(size_t)(i) * step])
    const int hw = pk->cfg.half_window;
    const float top = PX(m), B = pk->par.baseline;
    const int lo = m - hw < a ? a : m - hw, hi = m + hw > b ? b : m + hw;
    const float half0 = B + 0.5f * (top - B);
    int l = m, r = m;
    while (l > lo && PX(l - 1) > half0) l--;
    while (r < hi && PX(r + 1) > half0) r++;
    const int e0 = r - l + 3, bl = l - e0 < lo ? lo : l - e0, bh = r + e0 > hi ? hi : r + e0;
    float mn = PX(bl);
    for (int i = bl + 1; i <= bh; i++) mn = PX(i) < mn ? PX(i) : mn;
    const float half = mn + 0.5f * (top - mn);
    l = m;
    r = m;
    while (l > lo && PX(l - 1) > half) l--;
    while (r < hi && PX(r + 1) > half) r++;
#undef PX
    const int run = r - l + 1;
    int x, fir = (int)ceil(3.0 * (run + 1) / 2.3548) + 2;
    if (pk->cfg.fir_sigma > 0.0f) fir = (int)ceil(3.0 * pk->cfg.fir_sigma) + 2;
    if (fir > RACS_PEAK_FIR_MAXHALF + 2) fir = RACS_PEAK_FIR_MAXHALF + 2;
    switch (pk->cfg.detector) {
    case RACS_PEAK_GAUSS3: case RACS_PEAK_PARABOLA3: x = 0; break;
    case RACS_PEAK_BR4: x = 3; break;
    case RACS_PEAK_BR8: x = 5; break;
    case RACS_PEAK_FIR: x = fir; break;
    case RACS_PEAK_GAUSSFIT: x = 2 * run + 2; break;
    case RACS_PEAK_AUTO: x = fir + 3 > 2 * run + 2 ? fir + 3 : 2 * run + 2; break;
    default: x = (run + 1) / 2; break; /* COG window, saturation flanks */
    }
    const int rad = racs_peak_radius_(&pk->par);
    int s0 = l - 1 - x, e1 = r + 1 + x;
    if (s0 > bl) s0 = bl;
    if (e1 < bh) e1 = bh;
    if (s0 < m - rad) s0 = m - rad;
    if (e1 > m + rad) e1 = m + rad;
    *s = s0 < a ? a : s0;
    *e = e1 > b ? b : e1;
}

/* line[0..n) = the 8-bit samples src[i * step] as floats, less bg[i * bstep]
 * when bg is not NULL, and (sat not NULL) sat[i] the raw samples' clipped
 * marks. */
static void copy_u8(float *restrict line, uint8_t *restrict sat, const uint8_t *restrict src, size_t step,
                    const uint8_t *restrict bg, size_t bstep, int n, float satlevel)
{
    int i = 0;
#ifdef RACS_PEAK_SSE2
    if (step == 1 && (!bg || bstep == 1) && !sat) {
        const __m128i z = _mm_setzero_si128();
        for (; i + 16 <= n; i += 16) {
            __m128i x = _mm_loadu_si128((const __m128i *)(const void *)(src + i));
            __m128i lo = _mm_unpacklo_epi8(x, z), hi = _mm_unpackhi_epi8(x, z);
            if (bg) { /* signed 16-bit differences, then sign-extended to 32 bits */
                __m128i y = _mm_loadu_si128((const __m128i *)(const void *)(bg + i));
                lo = _mm_sub_epi16(lo, _mm_unpacklo_epi8(y, z));
                hi = _mm_sub_epi16(hi, _mm_unpackhi_epi8(y, z));
                _mm_storeu_ps(line + i, _mm_cvtepi32_ps(_mm_srai_epi32(_mm_unpacklo_epi16(lo, lo), 16)));
                _mm_storeu_ps(line + i + 4, _mm_cvtepi32_ps(_mm_srai_epi32(_mm_unpackhi_epi16(lo, lo), 16)));
                _mm_storeu_ps(line + i + 8, _mm_cvtepi32_ps(_mm_srai_epi32(_mm_unpacklo_epi16(hi, hi), 16)));
                _mm_storeu_ps(line + i + 12, _mm_cvtepi32_ps(_mm_srai_epi32(_mm_unpackhi_epi16(hi, hi), 16)));
                continue;
            }
            _mm_storeu_ps(line + i, _mm_cvtepi32_ps(_mm_unpacklo_epi16(lo, z)));
            _mm_storeu_ps(line + i + 4, _mm_cvtepi32_ps(_mm_unpackhi_epi16(lo, z)));
            _mm_storeu_ps(line + i + 8, _mm_cvtepi32_ps(_mm_unpacklo_epi16(hi, z)));
            _mm_storeu_ps(line + i + 12, _mm_cvtepi32_ps(_mm_unpackhi_epi16(hi, z)));
        }
    }
#endif
    /* one loop per case: -O2 does not unswitch loops */
    if (sat) {
        for (; i < n; i++) {
            float x = (float)src[(size_t)i * step];
            sat[i] = x >= satlevel;
            line[i] = bg ? x - (float)bg[(size_t)i * bstep] : x;
        }
    } else if (bg) {
        for (; i < n; i++) line[i] = (float)((int)src[(size_t)i * step] - (int)bg[(size_t)i * bstep]);
    } else {
        for (; i < n; i++) line[i] = (float)src[(size_t)i * step];
    }
}

static uint8_t max_u8(const uint8_t *p, int n);

/* Whether any of the n samples src[i * step] reaches level. */
static int any_reaching(const uint8_t *src, size_t step, int n, float level)
{
    if (level > 255.0f) return 0;
    uint8_t mx = 0;
    if (step == 1) mx = max_u8(src, n);
    else for (int i = 0; i < n; i++) mx = src[(size_t)i * step] > mx ? src[(size_t)i * step] : mx;
    return (float)mx >= level;
}

/* Refines the 8-bit peak at m (ROI coordinate along p) copying only its
 * span: from the image when there is no background, else the signed
 * difference over the detector's whole radius. */
/* Refines the 8-bit peak at m of the profile base[i * step] (less
 * bg[i * bstep] when bg is not NULL), i in a..b, copying only what the
 * refinement reads; `origin` is the image coordinate of i = 0. */
static void refine_span(racs_peak *pk, const view *v, const uint8_t *base, size_t step, const uint8_t *bg,
                        size_t bstep, int a, int b, int m, int origin, racs_peak_result *r)
{
    int s, e;
    if (step != 1) {
        local_span(pk, base, step, bg, bstep, a, b, m, &s, &e);
    } else { /* contiguous: copying the whole radius is cheaper than the walks */
        const int rad = racs_peak_radius_(&pk->par);
        s = m - rad < a ? a : m - rad;
        e = m + rad > b ? b : m + rad;
    }
    const int n = e - s + 1;
    const uint8_t *src = base + (size_t)s * step;
    /* clipped marks only where a raw sample of the span reaches the clip
     * level (without background the profile's maximum says it) */
    uint8_t *clipped = pk->sat;
    if (bg ? !any_reaching(src, step, n, v->satlevel) : (float)base[(size_t)m * step] < v->satlevel) clipped = NULL;
    copy_u8(pk->line, clipped, src, step, bg ? bg + (size_t)s * bstep : NULL, bstep, n, v->satlevel);
    racs_peak_refine_(&pk->par, pk->line, clipped, n, m - s, r);
    r->pos += (float)(origin + s);
}

/* refine_span on profile p of the frame itself (ROI coordinates a..b, m). */
static void refine_local(racs_peak *pk, const view *v, int p, int a, int b, int m, racs_peak_result *r)
{
    const racs_peak_frame *f = v->f;
    const size_t ox = (size_t)(v->x0 + (v->cols ? p : 0)), oy = (size_t)(v->y0 + (v->cols ? 0 : p));
    const uint8_t *base = (const uint8_t *)f->data + oy * f->stride + ox;
    const uint8_t *bg = f->background ? (const uint8_t *)f->background + oy * f->bg_stride + ox : NULL;
    refine_span(pk, v, base, v->cols ? f->stride : 1, bg, v->cols ? f->bg_stride : 1, a, b, m,
                v->cols ? v->y0 : v->x0, r);
}

/* Picks and refines the peak of one whole profile held in line/sat[0..len). */
static void profile_on(racs_peak *pk, const view *v, int p, const float *line, const uint8_t *sat,
                       racs_peak_result *r)
{
    int a, b;
    if (!profile_range(v, p, &a, &b)) { none_result(r, 0.0f); return; }
    const float *l = line + a;
    int n = b - a + 1, count;
    int m = choose_peak(pk, l, n, &count);
    if (m < 0) {
        float mx = l[0];
        for (int i = 1; i < n; i++) if (l[i] > mx) mx = l[i];
        none_result(r, mx);
        return;
    }
    r->flags = count > 1 ? RACS_PEAK_FLAG_MULTI : 0;
    r->count = clamp_u16(count);
    racs_peak_refine_(&pk->par, l, sat + a, n, m, r);
    r->pos += (float)((v->cols ? v->y0 : v->x0) + a);
}

/* Copies whole columns p0 .. p0+nb-1 of the ROI into blk/blksat, row by row. */
static void gather_block(racs_peak *pk, const view *v, int p0, int nb)
{
    const int len = v->len;
    for (int i = 0; i < len; i++) {
        const unsigned char *src = racs_peak_at_(v, v->x0 + p0, v->y0 + i);
        const unsigned char *bg = racs_peak_bg_at_(v, v->x0 + p0, v->y0 + i);
        for (int j = 0; j < nb; j++) {
            size_t o = (size_t)j * (size_t)v->pxb;
            pk->blk[(size_t)j * len + i] = racs_peak_value_(v, src + o, bg ? bg + o : NULL,
                                                            &pk->blksat[(size_t)j * len + i]);
        }
    }
}

static void frame_generic(racs_peak *pk, const view *v, const out_desc *o)
{
    racs_peak_result r;
    if (v->cols) {
        for (int p0 = 0; p0 < v->nprof; p0 += RACS_PEAK_BLOCK) {
            int nb = v->nprof - p0 < RACS_PEAK_BLOCK ? v->nprof - p0 : RACS_PEAK_BLOCK;
            gather_block(pk, v, p0, nb);
            for (int j = 0; j < nb; j++) {
                profile_on(pk, v, p0 + j, pk->blk + (size_t)j * v->len, pk->blksat + (size_t)j * v->len, &r);
                put(o, p0 + j, &r);
            }
        }
    } else {
        for (int p = 0; p < v->nprof; p++) {
            gather(pk, v, p, 0, v->len - 1);
            profile_on(pk, v, p, pk->line, pk->sat, &r);
            put(o, p, &r);
        }
    }
}

/* ---- 8-bit fast paths ---- */
#ifdef RACS_PEAK_SSE2
/* The largest of the 16 bytes of x. */
static uint8_t lanes_max_u8(__m128i x)
{
    x = _mm_max_epu8(x, _mm_srli_si128(x, 8));
    x = _mm_max_epu8(x, _mm_srli_si128(x, 4));
    x = _mm_max_epu8(x, _mm_srli_si128(x, 2));
    x = _mm_max_epu8(x, _mm_srli_si128(x, 1));
    return (uint8_t)(_mm_cvtsi128_si32(x) & 0xff);
}
#endif

static uint8_t max_u8(const uint8_t *p, int n)
{
    int i = 0;
    uint8_t m = 0;
#ifdef RACS_PEAK_SSE2
    if (n >= 32) {
        __m128i m0 = _mm_setzero_si128(), m1 = _mm_setzero_si128();
        for (; i + 32 <= n; i += 32) {
            m0 = _mm_max_epu8(m0, _mm_loadu_si128((const __m128i *)(const void *)(p + i)));
            m1 = _mm_max_epu8(m1, _mm_loadu_si128((const __m128i *)(const void *)(p + i + 16)));
        }
        m = lanes_max_u8(_mm_max_epu8(m0, m1));
    }
#endif
    for (; i < n; i++) if (p[i] > m) m = p[i];
    return m;
}

/* The 8-bit sample test equivalent to v >= threshold: v >= ceil(threshold),
 * 256 when no 8-bit value can reach it. */
static int threshold_u8(const racs_peak *pk)
{
    float t = pk->par.threshold;
    if (t <= 0.0f) return 0;
    if (t > 255.0f) return 256;
    return (int)ceil(t);
}

#ifdef RACS_PEAK_SSE2
static int lowest_bit(unsigned m)
{
#if defined(__GNUC__)
    return __builtin_ctz(m);
#else
    int i = 0;
    while (!(m & 1u)) { m >>= 1; i++; }
    return i;
#endif
}
#endif

#ifdef RACS_PEAK_SSE2
/* Counts into *c the runs started by the samples base + (set bits of mask),
 * samples >= the threshold in increasing order (the rule of choose_peak). */
static inline void runs_of_mask(unsigned mask, int base, int gap, int *c, int *last)
{
    while (mask) {
        int j = base + lowest_bit(mask);
        mask &= mask - 1u;
        if (*c == 0 || j - *last - 1 >= gap) (*c)++;
        *last = j;
    }
}
#endif

/* The plain-C rest of max_runs_u8 from sample i on, with the runs c (last
 * sample above at `last`) and maximum m so far. */
static uint8_t runs_tail(const uint8_t *p, int i, int n, int t8, int gap, int c, int last, uint8_t m, int *count)
{
    for (; i < n; i++) {
        if (p[i] > m) m = p[i];
        if (p[i] < t8) continue;
        if (c == 0 || i - last - 1 >= gap) c++;
        last = i;
    }
    *count = c > RACS_PEAK_MAX_COUNT ? RACS_PEAK_MAX_COUNT : c;
    return m;
}

/* The maximum of p[0..n) and the runs of samples >= t8, merged when fewer
 * than gap samples apart (the count choose_peak() gives), in one pass: with
 * SSE2 16 samples are compared at once and only those above the threshold
 * (a few per profile) are visited one by one. */
static uint8_t max_runs_u8(const uint8_t *p, int n, int t8, int gap, int *count)
{
    int c = 0, last = 0, i = 0;
    uint8_t m = 0;
    if (gap < 1) gap = 1;
#ifdef RACS_PEAK_SSE2
    if (t8 <= 255) {
        const __m128i tv = _mm_set1_epi8((char)t8);
        __m128i mx = _mm_setzero_si128();
        /* 64 samples per step: their maximum, and only where it reaches the
         * threshold (the stripe: a block or two per profile) each sample */
        for (; i + 64 <= n; i += 64) {
            __m128i x0 = _mm_loadu_si128((const __m128i *)(const void *)(p + i));
            __m128i x1 = _mm_loadu_si128((const __m128i *)(const void *)(p + i + 16));
            __m128i x2 = _mm_loadu_si128((const __m128i *)(const void *)(p + i + 32));
            __m128i x3 = _mm_loadu_si128((const __m128i *)(const void *)(p + i + 48));
            __m128i bm = _mm_max_epu8(_mm_max_epu8(x0, x1), _mm_max_epu8(x2, x3));
            mx = _mm_max_epu8(mx, bm);
            if (!_mm_movemask_epi8(_mm_cmpeq_epi8(_mm_max_epu8(bm, tv), bm))) continue;
            for (int k = 0; k < 64; k += 16) {
                __m128i x = _mm_loadu_si128((const __m128i *)(const void *)(p + i + k));
                runs_of_mask((unsigned)_mm_movemask_epi8(_mm_cmpeq_epi8(_mm_max_epu8(x, tv), x)), i + k, gap, &c,
                             &last);
            }
        }
        m = lanes_max_u8(mx);
    }
#endif
    return runs_tail(p, i, n, t8, gap, c, last, m, count);
}

#ifdef RACS_PEAK_AVX2
/* max_runs_u8 with AVX2, 128 samples a step; the same count and maximum. */
__attribute__((target("avx2"))) static uint8_t max_runs_u8_avx2(const uint8_t *p, int n, int t8, int gap,
                                                                int *count)
{
    int c = 0, last = 0, i = 0;
    if (gap < 1) gap = 1;
    const __m256i tv = _mm256_set1_epi8((char)t8);
    __m256i mx = _mm256_setzero_si256();
    for (; i + 128 <= n; i += 128) {
        __m256i x0 = _mm256_loadu_si256((const __m256i *)(const void *)(p + i));
        __m256i x1 = _mm256_loadu_si256((const __m256i *)(const void *)(p + i + 32));
        __m256i x2 = _mm256_loadu_si256((const __m256i *)(const void *)(p + i + 64));
        __m256i x3 = _mm256_loadu_si256((const __m256i *)(const void *)(p + i + 96));
        __m256i bm = _mm256_max_epu8(_mm256_max_epu8(x0, x1), _mm256_max_epu8(x2, x3));
        mx = _mm256_max_epu8(mx, bm);
        if (!_mm256_movemask_epi8(_mm256_cmpeq_epi8(_mm256_max_epu8(bm, tv), bm))) continue;
        for (int k = 0; k < 128; k += 32) {
            __m256i x = _mm256_loadu_si256((const __m256i *)(const void *)(p + i + k));
            runs_of_mask((unsigned)_mm256_movemask_epi8(_mm256_cmpeq_epi8(_mm256_max_epu8(x, tv), x)), i + k, gap,
                         &c, &last);
        }
    }
    __m128i m16 = _mm_max_epu8(_mm256_castsi256_si128(mx), _mm256_extracti128_si256(mx, 1));
    return runs_tail(p, i, n, t8, gap, c, last, lanes_max_u8(m16), count);
}
#endif

/* dst[0..n) = (a - b)+, byte by byte. */
static void sub_sat_u8(uint8_t *dst, const uint8_t *a, const uint8_t *b, int n)
{
    int i = 0;
#ifdef RACS_PEAK_SSE2
    for (; i + 16 <= n; i += 16)
        _mm_storeu_si128((__m128i *)(void *)(dst + i),
                         _mm_subs_epu8(_mm_loadu_si128((const __m128i *)(const void *)(a + i)),
                                       _mm_loadu_si128((const __m128i *)(const void *)(b + i))));
#endif
    for (; i < n; i++) dst[i] = a[i] > b[i] ? (uint8_t)(a[i] - b[i]) : 0;
}

#ifdef RACS_PEAK_HAVE_LANES
/* Rows waiting for the lane refinement: up to 16 maxima. */
typedef struct row_batch {
    int n, p[16], m[16], count[16];
    const uint8_t *src[16], *bg[16];
    uint16_t flags[16];
} row_batch;

/* Refines the batched rows in lanes, the lanes handed back one by one. */
static void flush_rows(racs_peak *pk, const view *v, const out_desc *o, row_batch *bt)
{
    racs_peak_result lr[16];
    const int rad = racs_peak_radius_(&pk->par);
    unsigned done = racs_peak_refine_lanes_(&pk->par, bt->src, v->f->background ? bt->bg : NULL, bt->n, bt->flags, lr);
    for (int i = 0; i < bt->n; i++) {
        racs_peak_result r;
        if (done >> i & 1u) {
            r = lr[i];
            r.pos += (float)(v->x0 + bt->m[i] - rad);
        } else {
            int a, b;
            profile_range(v, bt->p[i], &a, &b);
            r.flags = bt->flags[i];
            refine_local(pk, v, bt->p[i], a, b, bt->m[i], &r);
        }
        r.count = clamp_u16(bt->count[i]);
        put(o, bt->p[i], &r);
    }
    bt->n = 0;
}
#endif

static void rows_fast(racs_peak *pk, const view *v, const out_desc *o)
{
    const racs_peak_frame *f = v->f;
    const int t8 = threshold_u8(pk);
#ifdef RACS_PEAK_HAVE_LANES
    row_batch bt;
    bt.n = 0;
    const int rad = racs_peak_radius_(&pk->par);
#endif
    for (int p = 0; p < v->nprof; p++) {
        racs_peak_result r;
        int a, b;
        if (!profile_range(v, p, &a, &b)) { put_none(o, p, 0.0f); continue; }
        const uint8_t *row = (const uint8_t *)f->data + (size_t)(v->y0 + p) * f->stride + v->x0;
#ifdef RACS_PEAK_SSE2
        /* the row 4 rows on: the lanes refine 16 rows at a time without
         * reading the frame, and the hardware prefetcher stops meanwhile */
        if (p + 4 < v->nprof) {
            const uint8_t *nx = row + 4 * f->stride;
            for (int i = a; i <= b; i += 64) _mm_prefetch((const char *)(nx + i), _MM_HINT_T0);
            if (f->background) {
                const uint8_t *nb = (const uint8_t *)f->background + (size_t)(v->y0 + p + 4) * f->bg_stride + v->x0;
                for (int i = a; i <= b; i += 64) _mm_prefetch((const char *)(nb + i), _MM_HINT_T0);
            }
        }
#endif
        if (f->background) {
            const uint8_t *brow = (const uint8_t *)f->background + (size_t)(v->y0 + p) * f->bg_stride + v->x0;
            sub_sat_u8(pk->diff + a, row + a, brow + a, b - a + 1);
            row = pk->diff;
        }
        int count = 1;
        uint8_t mx;
        if (!pk->cfg.count_peaks) mx = max_u8(row + a, b - a + 1);
#ifdef RACS_PEAK_AVX2
        else if (pk->avx2 && t8 <= 255) mx = max_runs_u8_avx2(row + a, b - a + 1, t8, pk->cfg.min_gap, &count);
#endif
        else mx = max_runs_u8(row + a, b - a + 1, t8, pk->cfg.min_gap, &count);
        if ((float)mx < pk->par.threshold) { put_none(o, p, mx); continue; }
        const uint8_t *hit = (const uint8_t *)memchr(row + a, mx, (size_t)(b - a + 1));
        const int m = (int)(hit - row);
        r.flags = count > 1 ? RACS_PEAK_FLAG_MULTI : 0;
#ifdef RACS_PEAK_HAVE_LANES
        const uint8_t *raw = (const uint8_t *)f->data + (size_t)(v->y0 + p) * f->stride + v->x0;
        if (pk->avx2 && m - rad >= a && m + rad <= b && (float)raw[m] < v->satlevel) {
            bt.p[bt.n] = p;
            bt.m[bt.n] = m;
            bt.count[bt.n] = count;
            bt.flags[bt.n] = r.flags;
            bt.src[bt.n] = raw + m;
            bt.bg[bt.n] = f->background ? (const uint8_t *)f->background + (size_t)(v->y0 + p) * f->bg_stride + v->x0 + m : NULL;
            if (++bt.n == 16) flush_rows(pk, v, o, &bt);
            continue;
        }
#endif
        r.count = clamp_u16(count);
        refine_local(pk, v, p, a, b, m, &r);
        put(o, p, &r);
    }
#ifdef RACS_PEAK_HAVE_LANES
    if (bt.n) flush_rows(pk, v, o, &bt);
#endif
}

#ifdef RACS_PEAK_SSE2
/* The column sweep over 16 columns and n <= 256 rows starting at row y0,
 * state in registers: the running maximum, the first row that reached it
 * and (counting) the run count and the samples below threshold since the
 * last one above, exactly as the plain-C loop in cols_fast keeps them, read
 * from cm/ca/cs/cc at the start and written back at the end. Within the
 * block the row of the maximum is kept in a byte per column: since rows only
 * increase, "keep the old row or take this one" is a max (2 instructions
 * instead of a 16-bit blend per half); the block's maximum then replaces
 * the earlier rows' only where strictly greater, so the first row wins. */
#if defined(__GNUC__)
__attribute__((always_inline))
#endif
static inline void strip16_sse2(const uint8_t *src, size_t stride, const uint8_t *bg, size_t bstride, int y0,
                                int n, int counting, int t8, int g, uint8_t *cm, uint16_t *ca, uint8_t *cs,
                                uint8_t *cc)
{
    const __m128i zero = _mm_setzero_si128(), one = _mm_set1_epi8(1);
    const __m128i tv = _mm_set1_epi8((char)t8), gv = _mm_set1_epi8((char)g);
    __m128i mx = zero, a8 = zero, yv = zero;
    if (counting) {
        __m128i sp = _mm_loadu_si128((const __m128i *)(const void *)cs);
        __m128i cn = _mm_loadu_si128((const __m128i *)(const void *)cc);
        for (int i = 0; i < n; i++, src += stride) {
            __m128i px = _mm_loadu_si128((const __m128i *)(const void *)src);
            if (bg) px = _mm_subs_epu8(px, _mm_loadu_si128((const __m128i *)(const void *)(bg + (size_t)i * bstride)));
            __m128i mn = _mm_max_epu8(px, mx);
            a8 = _mm_max_epu8(a8, _mm_andnot_si128(_mm_cmpeq_epi8(mn, mx), yv));
            mx = mn;
            __m128i ab = _mm_cmpeq_epi8(_mm_max_epu8(px, tv), px); /* px >= t8 */
            __m128i nr = _mm_and_si128(ab, _mm_cmpeq_epi8(_mm_subs_epu8(gv, sp), zero)); /* since >= g */
            cn = _mm_adds_epu8(cn, _mm_and_si128(nr, one));
            sp = _mm_andnot_si128(ab, _mm_adds_epu8(sp, one));
            yv = _mm_add_epi8(yv, one);
        }
        _mm_storeu_si128((__m128i *)(void *)cs, sp);
        _mm_storeu_si128((__m128i *)(void *)cc, cn);
    } else {
        for (int i = 0; i < n; i++, src += stride) {
            __m128i px = _mm_loadu_si128((const __m128i *)(const void *)src);
            if (bg) px = _mm_subs_epu8(px, _mm_loadu_si128((const __m128i *)(const void *)(bg + (size_t)i * bstride)));
            __m128i mn = _mm_max_epu8(px, mx);
            a8 = _mm_max_epu8(a8, _mm_andnot_si128(_mm_cmpeq_epi8(mn, mx), yv));
            mx = mn;
            yv = _mm_add_epi8(yv, one);
        }
    }
    __m128i gmx = _mm_loadu_si128((const __m128i *)(const void *)cm);
    __m128i up = _mm_xor_si128(_mm_cmpeq_epi8(_mm_max_epu8(mx, gmx), gmx), _mm_set1_epi8((char)-1));
    _mm_storeu_si128((__m128i *)(void *)cm, _mm_max_epu8(mx, gmx));
    const __m128i base = _mm_set1_epi16((short)y0);
    __m128i w0 = _mm_add_epi16(_mm_unpacklo_epi8(a8, zero), base);
    __m128i w1 = _mm_add_epi16(_mm_unpackhi_epi8(a8, zero), base);
    __m128i u0 = _mm_unpacklo_epi8(up, up), u1 = _mm_unpackhi_epi8(up, up);
    __m128i g0 = _mm_loadu_si128((const __m128i *)(const void *)ca);
    __m128i g1 = _mm_loadu_si128((const __m128i *)(const void *)(ca + 8));
    _mm_storeu_si128((__m128i *)(void *)ca, _mm_or_si128(_mm_and_si128(u0, w0), _mm_andnot_si128(u0, g0)));
    _mm_storeu_si128((__m128i *)(void *)(ca + 8), _mm_or_si128(_mm_and_si128(u1, w1), _mm_andnot_si128(u1, g1)));
}

/* Rows swept together per 16-column strip: a block of rows small enough to
 * stay in L1 while all strips pass over it (16 rows of a 2048-px frame are
 * 32 KB), so each cache line is fetched once as in a plain row-order sweep. */
#define RACS_PEAK_SWEEP_ROWS 16
#endif

/* dst[j * dlen + i] = src[i * stride + j] for rows i < n and columns
 * j < nb (nb <= 16): 16 rows at a time by an SSE2 byte transpose when all
 * 16 columns are there, else byte by byte. */
static void transpose_tile(uint8_t *dst, size_t dlen, const uint8_t *src, size_t stride, int n, int nb)
{
    int i = 0;
#ifdef RACS_PEAK_SSE2
    if (nb == 16) {
        const uint8_t *rows[16];
        for (; i + 16 <= n; i += 16) {
            for (int k = 0; k < 16; k++) rows[k] = src + (size_t)(i + k) * stride;
            racs_peak_transpose16_(rows, dst + i, dlen);
        }
    }
#endif
    for (; i < n; i++)
        for (int j = 0; j < nb; j++) dst[(size_t)j * dlen + (size_t)i] = src[(size_t)i * stride + (size_t)j];
}

#ifdef RACS_PEAK_AVX2
/* strip16_sse2 over 32 columns, for CPUs with AVX2 (chosen at run time:
 * the library's baseline stays SSE2): the same state, the same updates,
 * twice the lanes and no register copies (three-operand instructions). */
__attribute__((target("avx2"), always_inline)) static inline void
strip32_avx2(const uint8_t *src, size_t stride, const uint8_t *bg, size_t bstride, int y0, int n, int counting,
             int t8, int g, uint8_t *cm, uint16_t *ca, uint8_t *cs, uint8_t *cc)
{
    const __m256i zero = _mm256_setzero_si256(), one = _mm256_set1_epi8(1);
    const __m256i tv = _mm256_set1_epi8((char)t8), gv = _mm256_set1_epi8((char)g);
    __m256i mx = zero, a8 = zero, yv = zero;
    if (counting) {
        __m256i sp = _mm256_loadu_si256((const __m256i *)(const void *)cs);
        __m256i cn = _mm256_loadu_si256((const __m256i *)(const void *)cc);
        for (int i = 0; i < n; i++, src += stride) {
            __m256i px = _mm256_loadu_si256((const __m256i *)(const void *)src);
            if (bg) px = _mm256_subs_epu8(px, _mm256_loadu_si256((const __m256i *)(const void *)(bg + (size_t)i * bstride)));
            __m256i mn = _mm256_max_epu8(px, mx);
            a8 = _mm256_max_epu8(a8, _mm256_andnot_si256(_mm256_cmpeq_epi8(mn, mx), yv));
            mx = mn;
            __m256i ab = _mm256_cmpeq_epi8(_mm256_max_epu8(px, tv), px);
            __m256i nr = _mm256_and_si256(ab, _mm256_cmpeq_epi8(_mm256_subs_epu8(gv, sp), zero));
            cn = _mm256_adds_epu8(cn, _mm256_and_si256(nr, one));
            sp = _mm256_andnot_si256(ab, _mm256_adds_epu8(sp, one));
            yv = _mm256_add_epi8(yv, one);
        }
        _mm256_storeu_si256((__m256i *)(void *)cs, sp);
        _mm256_storeu_si256((__m256i *)(void *)cc, cn);
    } else {
        for (int i = 0; i < n; i++, src += stride) {
            __m256i px = _mm256_loadu_si256((const __m256i *)(const void *)src);
            if (bg) px = _mm256_subs_epu8(px, _mm256_loadu_si256((const __m256i *)(const void *)(bg + (size_t)i * bstride)));
            __m256i mn = _mm256_max_epu8(px, mx);
            a8 = _mm256_max_epu8(a8, _mm256_andnot_si256(_mm256_cmpeq_epi8(mn, mx), yv));
            mx = mn;
            yv = _mm256_add_epi8(yv, one);
        }
    }
    __m256i gmx = _mm256_loadu_si256((const __m256i *)(const void *)cm);
    __m256i keep = _mm256_cmpeq_epi8(_mm256_max_epu8(mx, gmx), gmx); /* not strictly greater */
    _mm256_storeu_si256((__m256i *)(void *)cm, _mm256_max_epu8(mx, gmx));
    const __m256i base = _mm256_set1_epi16((short)y0);
    __m256i w0 = _mm256_add_epi16(_mm256_cvtepu8_epi16(_mm256_castsi256_si128(a8)), base);
    __m256i w1 = _mm256_add_epi16(_mm256_cvtepu8_epi16(_mm256_extracti128_si256(a8, 1)), base);
    __m256i k0 = _mm256_cvtepi8_epi16(_mm256_castsi256_si128(keep));
    __m256i k1 = _mm256_cvtepi8_epi16(_mm256_extracti128_si256(keep, 1));
    __m256i g0 = _mm256_loadu_si256((const __m256i *)(const void *)ca);
    __m256i g1 = _mm256_loadu_si256((const __m256i *)(const void *)(ca + 16));
    _mm256_storeu_si256((__m256i *)(void *)ca, _mm256_blendv_epi8(w0, g0, k0));
    _mm256_storeu_si256((__m256i *)(void *)(ca + 16), _mm256_blendv_epi8(w1, g1, k1));
}

/* strip32_avx2 for a gap g of 1..3 (min_gap 3 is the default) or no
 * counting, in fewer instructions per row:
 *  - the block's maximum per column, bmax, comes from block_max_avx2; the
 *    rows are read again (from the caches) only where it reaches t8, for
 *    the runs and the first row of the maximum (a maximum below t8 is
 *    below the threshold: ca keeps the block's first row for it);
 *  - a run starts at a sample >= t8 none of the g samples before which is:
 *    the masks of the last three rows (rec[0..2], row -1, -2, -3) say it
 *    without a counter, and the block's starts are counted by subtracting
 *    the mask (at most 16, then added to cc saturating, as one by one). */
__attribute__((target("avx2"), always_inline)) static inline void
strip32_gap_avx2(const uint8_t *src, size_t stride, const uint8_t *bg, size_t bstride, int y0, int n, int counting,
                 int t8, int g, const uint8_t *bmax, uint8_t *cm, uint16_t *ca, uint8_t *rec, size_t rstep,
                 uint8_t *cc)
{
    const __m256i tv = _mm256_set1_epi8((char)t8), ff = _mm256_set1_epi8((char)-1);
    const __m256i mx = _mm256_loadu_si256((const __m256i *)(const void *)bmax);
    const __m256i reach = _mm256_cmpeq_epi8(_mm256_max_epu8(mx, tv), mx); /* the block's maximum >= t8 */
    __m256i fr = _mm256_setzero_si256(); /* the first row of the block's maximum (where it reaches t8) */
#define RACS_FIRST_ROW(px, i) \
    fr = _mm256_min_epu8(fr, _mm256_or_si256(_mm256_andnot_si256(_mm256_cmpeq_epi8((px), mx), ff), _mm256_set1_epi8((char)(i))))
    /* no sample of the block reaches t8: no run starts, the last three
     * rows are below, and these maxima are below the threshold (the
     * stripe crosses a few blocks of a column) */
    if (!_mm256_movemask_epi8(reach) && (!counting || n >= 3)) {
        if (counting) {
            const __m256i z = _mm256_setzero_si256();
            _mm256_storeu_si256((__m256i *)(void *)rec, z);
            _mm256_storeu_si256((__m256i *)(void *)(rec + rstep), z);
            _mm256_storeu_si256((__m256i *)(void *)(rec + 2 * rstep), z);
        }
    } else if (counting) {
        __m256i a1 = _mm256_loadu_si256((const __m256i *)(const void *)rec);
        __m256i a2 = _mm256_loadu_si256((const __m256i *)(const void *)(rec + rstep));
        __m256i a3 = _mm256_loadu_si256((const __m256i *)(const void *)(rec + 2 * rstep));
        __m256i cn = _mm256_setzero_si256();
        fr = ff;
        for (int i = 0; i < n; i++, src += stride) {
            __m256i px = _mm256_loadu_si256((const __m256i *)(const void *)src);
            if (bg) px = _mm256_subs_epu8(px, _mm256_loadu_si256((const __m256i *)(const void *)(bg + (size_t)i * bstride)));
            RACS_FIRST_ROW(px, i);
            __m256i ab = _mm256_cmpeq_epi8(_mm256_max_epu8(px, tv), px); /* px >= t8 */
            __m256i before = g == 1 ? a1 : g == 2 ? _mm256_or_si256(a1, a2) : _mm256_or_si256(_mm256_or_si256(a1, a2), a3);
            cn = _mm256_sub_epi8(cn, _mm256_andnot_si256(before, ab));
            a3 = a2;
            a2 = a1;
            a1 = ab;
        }
        _mm256_storeu_si256((__m256i *)(void *)rec, a1);
        _mm256_storeu_si256((__m256i *)(void *)(rec + rstep), a2);
        _mm256_storeu_si256((__m256i *)(void *)(rec + 2 * rstep), a3);
        __m256i c0 = _mm256_loadu_si256((const __m256i *)(const void *)cc);
        _mm256_storeu_si256((__m256i *)(void *)cc, _mm256_adds_epu8(c0, cn));
    } else {
        fr = ff;
        for (int i = 0; i < n; i++, src += stride) {
            __m256i px = _mm256_loadu_si256((const __m256i *)(const void *)src);
            if (bg) px = _mm256_subs_epu8(px, _mm256_loadu_si256((const __m256i *)(const void *)(bg + (size_t)i * bstride)));
            RACS_FIRST_ROW(px, i);
        }
    }
#undef RACS_FIRST_ROW
    __m256i gmx = _mm256_loadu_si256((const __m256i *)(const void *)cm);
    __m256i keep = _mm256_cmpeq_epi8(_mm256_max_epu8(mx, gmx), gmx); /* not strictly greater */
    _mm256_storeu_si256((__m256i *)(void *)cm, _mm256_max_epu8(mx, gmx));
    const __m256i base = _mm256_set1_epi16((short)y0);
    __m256i r0 = _mm256_add_epi16(_mm256_cvtepu8_epi16(_mm256_castsi256_si128(fr)), base);
    __m256i r1 = _mm256_add_epi16(_mm256_cvtepu8_epi16(_mm256_extracti128_si256(fr, 1)), base);
    __m256i k0 = _mm256_cvtepi8_epi16(_mm256_castsi256_si128(keep));
    __m256i k1 = _mm256_cvtepi8_epi16(_mm256_extracti128_si256(keep, 1));
    __m256i g0 = _mm256_loadu_si256((const __m256i *)(const void *)ca);
    __m256i g1 = _mm256_loadu_si256((const __m256i *)(const void *)(ca + 16));
    _mm256_storeu_si256((__m256i *)(void *)ca, _mm256_blendv_epi8(r0, g0, k0));
    _mm256_storeu_si256((__m256i *)(void *)(ca + 16), _mm256_blendv_epi8(r1, g1, k1));
}

/* bm[x] = the maximum of rows 0 .. n-1 of column x < xs (xs a multiple of
 * 32) of rb (less bb, saturated, when bb is not NULL), row after row in
 * address order: one sequential stream (two with bb), which the hardware
 * prefetchers follow at the read's speed, while bm stays in L1. (Strips
 * down 16 rows a stride apart, or several rows at once, start new streams
 * every few lines: from DRAM such sweeps ran at half the read's speed, even
 * with software prefetch.) */
__attribute__((target("avx2"), always_inline)) static inline void
block_max_avx2(const uint8_t *rb, size_t stride, const uint8_t *bb, size_t bs, int n, int xs, uint8_t *bm)
{
#define RACS_LD(p) _mm256_loadu_si256((const __m256i *)(const void *)(p))
#define RACS_PX(x) (bb ? _mm256_subs_epu8(RACS_LD(r + (x)), RACS_LD(b + (x))) : RACS_LD(r + (x)))
    const uint8_t *r = rb, *b = bb;
    for (int x = 0; x < xs; x += 32) _mm256_storeu_si256((__m256i *)(void *)(bm + x), RACS_PX(x));
    for (int i = 1; i < n; i++) {
        r += stride;
        if (bb) b += bs;
        for (int x = 0; x < xs; x += 32)
            _mm256_storeu_si256((__m256i *)(void *)(bm + x), _mm256_max_epu8(RACS_PX(x), RACS_LD(bm + x)));
    }
#undef RACS_PX
#undef RACS_LD
}

/* Rows per block of block_max_avx2: one merge of the block's maxima (and
 * the run counting where they reach the threshold, the rows from L2) per
 * 32 rows. At most 16 runs start in a block (gap >= 1): a byte counts them. */
#define RACS_PEAK_BLOCK_ROWS 32

/* One block of rows y0 .. y0+n-1 (n <= RACS_PEAK_BLOCK_ROWS) of the column
 * sweep over columns [0, xs) (xs a multiple of 32) with a gap g of 1..3 or
 * no counting; rec: 3 x rstep bytes of row masks for strip32_gap_avx2 (all
 * 0 before the first block); bm: xs bytes of scratch on a 64-byte boundary. */
__attribute__((target("avx2"))) static void sweep_block_avx2(const uint8_t *roi, size_t stride, const uint8_t *broi,
                                                            size_t bs, int y0, int n, int xs, int counting, int t8,
                                                            int g, uint8_t *cm, uint16_t *ca, uint8_t *cc,
                                                            uint8_t *rec, size_t rstep, uint8_t *bm)
{
    const uint8_t *rb = roi + (size_t)y0 * stride;
    const uint8_t *bb = broi ? broi + (size_t)y0 * bs : NULL;
    if (bb) block_max_avx2(rb, stride, bb, bs, n, xs, bm);
    else block_max_avx2(rb, stride, NULL, 0, n, xs, bm);
    for (int x = 0; x < xs; x += 32) {
#define RACS_GAP_STRIP(B, C, G) strip32_gap_avx2(rb + x, stride, B, bs, y0, n, C, t8, G, bm + x, cm + x, ca + x, rec + x, rstep, cc + x)
        if (!counting) bb ? RACS_GAP_STRIP(bb + x, 0, 1) : RACS_GAP_STRIP(NULL, 0, 1);
        else if (g == 1) bb ? RACS_GAP_STRIP(bb + x, 1, 1) : RACS_GAP_STRIP(NULL, 1, 1);
        else if (g == 2) bb ? RACS_GAP_STRIP(bb + x, 1, 2) : RACS_GAP_STRIP(NULL, 1, 2);
        else bb ? RACS_GAP_STRIP(bb + x, 1, 3) : RACS_GAP_STRIP(NULL, 1, 3);
#undef RACS_GAP_STRIP
    }
}

/* The column sweep of cols_fast over columns [0, xs) (xs a multiple of 32)
 * in 32-column strips of RACS_PEAK_SWEEP_ROWS rows, counting with a gap g
 * of 4 or more. */
__attribute__((target("avx2"))) static void sweep_strips_avx2(const uint8_t *roi, size_t stride, const uint8_t *broi,
                                                             size_t bs, int h, int xs, int counting, int t8, int g,
                                                             uint8_t *cm, uint16_t *ca, uint8_t *cs, uint8_t *cc)
{
    for (int y0 = 0; y0 < h; y0 += RACS_PEAK_SWEEP_ROWS) {
        const int n = h - y0 < RACS_PEAK_SWEEP_ROWS ? h - y0 : RACS_PEAK_SWEEP_ROWS;
        const uint8_t *rb = roi + (size_t)y0 * stride;
        const uint8_t *bb = broi ? broi + (size_t)y0 * bs : NULL;
        for (int x = 0; x < xs; x += 32) {
            if (counting && bb) strip32_avx2(rb + x, stride, bb + x, bs, y0, n, 1, t8, g, cm + x, ca + x, cs + x, cc + x);
            else if (counting) strip32_avx2(rb + x, stride, NULL, 0, y0, n, 1, t8, g, cm + x, ca + x, cs + x, cc + x);
            else if (bb) strip32_avx2(rb + x, stride, bb + x, bs, y0, n, 0, t8, g, cm + x, ca + x, cs + x, cc + x);
            else strip32_avx2(rb + x, stride, NULL, 0, y0, n, 0, t8, g, cm + x, ca + x, cs + x, cc + x);
        }
    }
}
#endif

#ifdef RACS_PEAK_HAVE_LANES
/* Whether the 8-bit fast paths refine in the lanes (AVX2, FIR or AUTO, a
 * radius that holds their window). */
static int lanes_on(const racs_peak *pk)
{
    const int rad = racs_peak_radius_(&pk->par);
    return pk->avx2 && (pk->cfg.detector == RACS_PEAK_FIR || pk->cfg.detector == RACS_PEAK_AUTO) &&
           rad >= RACS_PEAK_LANES_BEFORE && rad >= RACS_PEAK_LANES_AFTER && pk->cfg.half_window >= 4;
}

/* cols_lanes's inputs for the 16 columns from q: m (the rows of their
 * maxima), fl (MULTI where counting found more than one run) and the
 * columns the lanes may refine: a maximum of at least t8, below s8 (not
 * clipped; with a background the caller tests the raw sample), a radius
 * from either end of the profile. Unsigned 16-bit compares: rows reach
 * 65534. */
__attribute__((target("avx2"))) static unsigned lanes_inputs_avx2(const uint8_t *cm, const uint16_t *ca,
                                                                  const uint8_t *cc, int counting, int t8, int s8,
                                                                  int rad, int len, int m[16], uint16_t fl[16])
{
    const __m256i a = _mm256_loadu_si256((const __m256i *)(const void *)ca);
    const __m256i c = _mm256_cvtepu8_epi16(_mm_loadu_si128((const __m128i *)(const void *)cm));
    _mm256_storeu_si256((__m256i *)(void *)m, _mm256_cvtepu16_epi32(_mm256_castsi256_si128(a)));
    _mm256_storeu_si256((__m256i *)(void *)(m + 8), _mm256_cvtepu16_epi32(_mm256_extracti128_si256(a, 1)));
    __m256i f = _mm256_setzero_si256();
    if (counting) {
        const __m256i n = _mm256_cvtepu8_epi16(_mm_loadu_si128((const __m128i *)(const void *)cc));
        f = _mm256_and_si256(_mm256_cmpgt_epi16(n, _mm256_set1_epi16(1)), _mm256_set1_epi16(RACS_PEAK_FLAG_MULTI));
    }
    _mm256_storeu_si256((__m256i *)(void *)fl, f);
    if (len - 1 - rad < rad) return 0;
#define RACS_GE(x, k) _mm256_cmpeq_epi16(_mm256_max_epu16((x), _mm256_set1_epi16((short)(k))), (x))
#define RACS_LE(x, k) _mm256_cmpeq_epi16(_mm256_min_epu16((x), _mm256_set1_epi16((short)(k))), (x))
    __m256i ok = _mm256_and_si256(RACS_GE(c, t8 < 256 ? t8 : 0xffff), _mm256_and_si256(RACS_GE(a, rad), RACS_LE(a, len - 1 - rad)));
    if (s8 < 256) ok = _mm256_andnot_si256(RACS_GE(c, s8), ok);
#undef RACS_GE
#undef RACS_LE
    return (unsigned)_mm_movemask_epi8(_mm_packs_epi16(_mm256_castsi256_si128(ok), _mm256_extracti128_si256(ok, 1)));
}

/* cols_fast's refinement of the columns p0 .. p0 + nb - 1 in the lanes,
 * read from the frame's rows (a last tile narrower than 16 takes the 16
 * columns ending at the ROI's right edge, w >= 16); those handed back by
 * the lanes read the frame itself. */
static void cols_lanes(racs_peak *pk, const view *v, const out_desc *o, const uint8_t *roi, const uint8_t *broi,
                       int p0, int nb, int counting)
{
    const racs_peak_frame *f = v->f;
    const uint8_t *cm = pk->colmax, *cc = pk->colcnt;
    const uint16_t *ca = pk->colarg;
    const int rad = racs_peak_radius_(&pk->par), len = v->len;
    const int q0 = p0 + 16 <= v->w ? p0 : v->w - 16;
    int m[16];
    uint16_t fl[16];
    unsigned want = 0;
    /* on integers: an 8-bit v >= x is v >= ceil(x); without a background the
     * raw sample at a maximum is the maximum itself */
    const int t8 = threshold_u8(pk);
    const int s8 = broi || v->satlevel > 255.0f ? 256 : v->satlevel <= 0.0f ? 0 : (int)ceilf(v->satlevel);
    want = lanes_inputs_avx2(cm + q0, ca + q0, cc + q0, counting, t8, s8, rad, len, m, fl);
    want &= ~((1u << (p0 - q0)) - 1u); /* columns left of p0: the tile before's */
    if (broi)
        for (int i = 0; i < 16; i++)
            if (want >> i & 1u && (float)roi[(size_t)m[i] * f->stride + (size_t)(q0 + i)] >= v->satlevel)
                want &= ~(1u << i);
    racs_peak_result lr[16];
    const unsigned done = racs_peak_refine_cols_(&pk->par, roi + q0, f->stride, broi ? broi + q0 : NULL,
                                                 f->bg_stride, m, want, fl, lr);
    for (int p = p0; p < p0 + nb; p++) {
        const int i = p - q0;
        racs_peak_result r;
        if ((float)cm[p] < pk->par.threshold) {
            put_none(o, p, cm[p]);
            continue;
        } else if (done >> i & 1u) {
            put_fields(o, p, lr[i].pos + (float)(v->y0 + m[i] - rad), lr[i].peak, lr[i].width, lr[i].flags,
                       counting ? cc[p] : 1);
            continue;
        } else {
            r.count = counting ? cc[p] : 1;
            r.flags = r.count > 1 ? RACS_PEAK_FLAG_MULTI : 0;
            refine_local(pk, v, p, 0, len - 1, m[i], &r);
        }
        put(o, p, &r);
    }
}

#endif

static void cols_fast(racs_peak *pk, const view *v, const out_desc *o)
{
    const racs_peak_frame *f = v->f;
    const int w = v->w;
    uint8_t *cm = pk->colmax;
    uint16_t *ca = pk->colarg;
    uint8_t *cs = pk->colsince, *cc = pk->colcnt;
    memset(cm, 0, (size_t)w);
    memset(ca, 0, (size_t)w * sizeof *ca);
    /* counting runs per column, as choose_peak() does: a sample >= t8 starts a
     * new run when at least g = max(min_gap, 1) samples below preceded it
     * since the last one above ("since" starts at 255: "never") */
    const int counting = pk->cfg.count_peaks && threshold_u8(pk) < 256;
    const int t8 = threshold_u8(pk) < 256 ? threshold_u8(pk) : 255;
    const int g = pk->cfg.min_gap > 1 ? pk->cfg.min_gap : 1;
    if (counting) {
        memset(cs, 255, (size_t)w);
        memset(cc, 0, (size_t)w);
    }
    const uint8_t *roi = (const uint8_t *)f->data + (size_t)v->y0 * f->stride + v->x0;
    const uint8_t *broi = f->background
        ? (const uint8_t *)f->background + (size_t)v->y0 * f->bg_stride + v->x0 : NULL;
    const size_t bs = f->bg_stride;
    int x0 = 0;
#ifdef RACS_PEAK_AVX2
    if (pk->avx2 && w >= 32) {
        x0 = w & ~31;
        memset(pk->colrec, 0, 3 * (size_t)w);
        if (counting && g > 3) {
            sweep_strips_avx2(roi, f->stride, broi, bs, v->h, x0, counting, t8, g, cm, ca, cs, cc);
        } else {
            /* the block maxima on whole cache lines: a store across two costs twice */
            uint8_t *bm = pk->colblk + ((64u - ((uintptr_t)pk->colblk & 63u)) & 63u);
            for (int y0 = 0; y0 < v->h; y0 += RACS_PEAK_BLOCK_ROWS) {
                const int n = v->h - y0 < RACS_PEAK_BLOCK_ROWS ? v->h - y0 : RACS_PEAK_BLOCK_ROWS;
                sweep_block_avx2(roi, f->stride, broi, bs, y0, n, x0, counting, t8, g, cm, ca, cc, pk->colrec,
                                 (size_t)w, bm);
            }
        }
    }
#endif
#ifdef RACS_PEAK_SSE2
    const int xs = w & ~15;
    for (int y0 = 0; y0 < v->h && xs > x0; y0 += RACS_PEAK_SWEEP_ROWS) {
        const int n = v->h - y0 < RACS_PEAK_SWEEP_ROWS ? v->h - y0 : RACS_PEAK_SWEEP_ROWS;
        const uint8_t *rb = roi + (size_t)y0 * f->stride;
        const uint8_t *bb = broi ? broi + (size_t)y0 * bs : NULL;
        for (int x = x0; x < xs; x += 16) {
            /* four specialised copies of the sweep (counting x background) */
            if (counting && bb) strip16_sse2(rb + x, f->stride, bb + x, bs, y0, n, 1, t8, g, cm + x, ca + x, cs + x, cc + x);
            else if (counting) strip16_sse2(rb + x, f->stride, NULL, 0, y0, n, 1, t8, g, cm + x, ca + x, cs + x, cc + x);
            else if (bb) strip16_sse2(rb + x, f->stride, bb + x, bs, y0, n, 0, t8, g, cm + x, ca + x, cs + x, cc + x);
            else strip16_sse2(rb + x, f->stride, NULL, 0, y0, n, 0, t8, g, cm + x, ca + x, cs + x, cc + x);
        }
    }
    x0 = xs;
#endif
    /* plain C: the columns right of the 16-lane strips (all of them without SSE2), row by row */
    if (x0 < w) {
        for (int y = 0; y < v->h; y++) {
            const uint8_t *row = roi + (size_t)y * f->stride;
            const uint8_t *brow = broi ? broi + (size_t)y * bs : NULL;
            for (int x = x0; x < w; x++) {
                const uint8_t px = brow ? (row[x] > brow[x] ? (uint8_t)(row[x] - brow[x]) : 0) : row[x];
                if (px > cm[x]) { cm[x] = px; ca[x] = (uint16_t)y; }
                if (!counting) continue;
                if (px >= t8) {
                    if (cs[x] >= g && cc[x] < 255) cc[x]++;
                    cs[x] = 0;
                } else if (cs[x] < 255) {
                    cs[x]++;
                }
            }
        }
    }
    /* Refinement, RACS_PEAK_TILE columns at a time: in the lanes (FIR,
     * AUTO), which read the frame's rows around the maxima; else the rows
     * the columns' spans can reach are copied into a tile first,
     * transposed (each column contiguous, refined as a row is). Walking a
     * column of the frame itself steps by the stride, often a power of
     * two, whose addresses share a few L1 sets: every sample a conflict
     * miss. */
    const int rad = racs_peak_radius_(&pk->par), len = v->len;
    for (int p0 = 0; p0 < w; p0 += RACS_PEAK_TILE) {
        const int nb = w - p0 < RACS_PEAK_TILE ? w - p0 : RACS_PEAK_TILE;
#ifdef RACS_PEAK_HAVE_LANES
        if (lanes_on(pk) && w >= 16) {
            cols_lanes(pk, v, o, roi, broi, p0, nb, counting);
            continue;
        }
#endif
        int lo = len, hi = -1;
        for (int j = 0; j < nb; j++) {
            if ((float)cm[p0 + j] < pk->par.threshold) continue;
            const int m = (int)ca[p0 + j];
            lo = m < lo ? m : lo;
            hi = m > hi ? m : hi;
        }
        const int r0 = lo - rad < 0 ? 0 : lo - rad, r1 = hi + rad > len - 1 ? len - 1 : hi + rad;
        const size_t tl = (size_t)(r1 - r0 + 1); /* the tile's column length */
        if (r1 >= r0) {
            transpose_tile(pk->tile, tl, roi + (size_t)r0 * f->stride + p0, f->stride, (int)tl, nb);
            if (broi) transpose_tile(pk->tile_bg, tl, broi + (size_t)r0 * bs + p0, bs, (int)tl, nb);
        }
        for (int j = 0; j < nb; j++) {
            const int p = p0 + j;
            racs_peak_result r;
            if ((float)cm[p] < pk->par.threshold) { put_none(o, p, cm[p]); continue; }
            r.count = counting ? cc[p] : 1;
            r.flags = r.count > 1 ? RACS_PEAK_FLAG_MULTI : 0;
            /* the tile's rows r0..r1: the windows reach beyond them only
             * where they end at the profile's own ends */
            refine_span(pk, v, pk->tile + (size_t)j * tl, 1, broi ? pk->tile_bg + (size_t)j * tl : NULL, 1, 0,
                        r1 - r0, ca[p] - r0, v->y0 + r0, &r);
            put(o, p, &r);
        }
    }
}

static int find(racs_peak *pk, const racs_peak_frame *f, const out_desc *o, int capacity)
{
    view v;
    int rc = check_frame(pk, f, &v);
    if (rc < 0) return rc;
    if (capacity < v.nprof) return RACS_ENOSPACE;
    set_level(pk, &v);
    /* the fast paths find the strongest peak and count the runs; FIRST/LAST
     * need every run's maximum and take the generic path; with a background
     * the saturated difference stands for the signed one only while the
     * threshold is >= 1 */
    int fast = f->bits == 8 && v.ch == 1 && (!f->background || pk->par.threshold >= 1.0f) &&
               (!pk->cfg.count_peaks || pk->cfg.policy == RACS_PEAK_STRONGEST);
    if (fast && !v.cols) {
        rows_fast(pk, &v, o);
    } else if (fast && !f->window_lo) {
        cols_fast(pk, &v, o);
    } else {
        frame_generic(pk, &v, o);
    }
    return v.nprof;
}

int racs_peak_find(racs_peak *pk, const racs_peak_frame *frame, racs_peak_result *out, int capacity)
{
    if (!pk || !frame || !out) return RACS_EINVAL;
    out_desc o;
    o.aos = out;
    o.pos = (char *)&out[0].pos;
    o.peak = (char *)&out[0].peak;
    o.width = (char *)&out[0].width;
    o.flags = (char *)&out[0].flags;
    o.count = (char *)&out[0].count;
    o.step_f = o.step_u = sizeof(racs_peak_result);
    return find(pk, frame, &o, capacity);
}

int racs_peak_find_arrays(racs_peak *pk, const void *data, int width, int height, size_t stride,
                          int bits, int channels, const void *background, int bg_width, int bg_height,
                          size_t bg_stride, int roi_x, int roi_y, int roi_w, int roi_h,
                          const int32_t *window_lo, const int32_t *window_hi, float *pos,
                          float *peak, float *width_px, uint16_t *flags, uint16_t *count,
                          int capacity)
{
    if (!pk || !pos || !peak || !width_px || !flags || !count) return RACS_EINVAL;
    racs_peak_frame f = racs_peak_frame_make(data, width, height, stride, bits);
    f.channels = channels;
    f.background = background;
    f.bg_width = bg_width;
    f.bg_height = bg_height;
    f.bg_stride = bg_stride;
    f.roi_x = roi_x;
    f.roi_y = roi_y;
    f.roi_w = roi_w;
    f.roi_h = roi_h;
    f.window_lo = window_lo;
    f.window_hi = window_hi;
    out_desc o;
    o.aos = NULL;
    o.pos = (char *)pos;
    o.peak = (char *)peak;
    o.width = (char *)width_px;
    o.flags = (char *)flags;
    o.count = (char *)count;
    o.step_f = sizeof(float);
    o.step_u = sizeof(uint16_t);
    return find(pk, &f, &o, capacity);
}

int racs_peak_find_line(racs_peak *pk, const float *line, int n, racs_peak_result *out)
{
    if (!pk || !line || !out || n <= 0) return RACS_EINVAL;
    if (n > pk->cfg.max_length) return RACS_ESIZE;
    for (int i = 0; i < n; i++) if (!isfinite(line[i])) return RACS_ENONFINITE;
    const float sl = pk->cfg.saturation;
    for (int i = 0; i < n; i++) {
        pk->line[i] = line[i];
        pk->sat[i] = sl > 0.0f && line[i] >= sl;
    }
    if (pk->cfg.noise_k == 0.0f) {
        pk->par.threshold = pk->cfg.threshold;
        pk->par.baseline = 0.0f;
        pk->noise = 0.0f;
    } else {
        /* the line's own level; the step floor of one unit keeps a noise-free
         * line from taking its baseline itself as the threshold */
        float base, noise;
        racs_peak_level_line_(line, n, pk->blk, &base, &noise);
        float margin = pk->cfg.noise_k * noise;
        if (margin < pk->cfg.threshold) margin = pk->cfg.threshold;
        if (margin < 1.0f) margin = 1.0f;
        pk->par.threshold = base + margin;
        pk->par.baseline = base;
        pk->noise = noise;
    }
    pk->have_level = 1;
    racs_peak_result r;
    int count;
    int m = choose_peak(pk, pk->line, n, &count);
    if (m < 0) {
        float mx = line[0];
        for (int i = 1; i < n; i++) if (line[i] > mx) mx = line[i];
        none_result(&r, mx);
    } else {
        r.flags = count > 1 ? RACS_PEAK_FLAG_MULTI : 0;
        r.count = clamp_u16(count);
        racs_peak_refine_(&pk->par, pk->line, pk->sat, n, m, &r);
    }
    *out = r;
    return RACS_OK;
}

int racs_peak_last_level(const racs_peak *pk, float *baseline, float *noise, float *threshold)
{
    if (!pk) return RACS_EINVAL;
    if (!pk->have_level) return RACS_ESTATE;
    if (baseline) *baseline = pk->par.baseline;
    if (noise) *noise = pk->noise;
    if (threshold) *threshold = pk->par.threshold;
    return RACS_OK;
}

int racs_peak_find_line_scalar(racs_peak *pk, const float *line, int n, float *pos, float *peak,
                               float *width_px, uint16_t *flags, uint16_t *count)
{
    if (!pos || !peak || !width_px || !flags || !count) return RACS_EINVAL;
    racs_peak_result r;
    int rc = racs_peak_find_line(pk, line, n, &r);
    if (rc < 0) return rc;
    *pos = r.pos;
    *peak = r.peak;
    *width_px = r.width;
    *flags = r.flags;
    *count = r.count;
    return RACS_OK;
}
