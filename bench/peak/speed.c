/*
 * speed.c - bench-peak's throughput rows.
 *
 * 2048x1088 8-bit frames, a stripe (sigma 2, A 200 on 10 DN, noise 2 DN)
 * across (axis cols: one peak per column) or top to bottom (axis rows).
 * The baseline is the physical limit of a single core: the fastest read of
 * every byte of the same frames, a psadbw sum with SSE2 and, where the CPU
 * has it, AVX2 (whichever is faster), measured in the same run the same way.
 *   cache cold: a ring of frames larger than the L3 (64 MB) is cycled, so
 *               every frame comes from DRAM, as from a camera's DMA buffer;
 *   cache hot:  the same frame again and again.
 * Each figure is the 10 % quantile of frames timed one by one (time_op). Metrics:
 * frames_per_s, profiles_per_s (frames/s x profiles per frame: rows or
 * columns of the ROI), ratio_to_simd_read (read time / detector time);
 * for the default also count_peaks_cost (time with run counting / without)
 * and background_speed (time without a laser-off frame / with one).
 */
#include "peak_bench.h"
#include "reference.h"
#include "racs/peak_synth.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif
#if defined(__GNUC__) && (defined(__x86_64__) || defined(__i386__))
#include <immintrin.h>
#define PB_AVX2 1
#endif

#define W 2048
#define H 1088
#define RING_BYTES (64u << 20)

static uint64_t read_sse2(const uint8_t *p, size_t n)
{
#if defined(__SSE2__)
    __m128i z = _mm_setzero_si128(), s0 = z, s1 = z, s2 = z, s3 = z;
    size_t i = 0;
    for (; i + 64 <= n; i += 64) {
        s0 = _mm_add_epi64(s0, _mm_sad_epu8(_mm_loadu_si128((const __m128i *)(const void *)(p + i)), z));
        s1 = _mm_add_epi64(s1, _mm_sad_epu8(_mm_loadu_si128((const __m128i *)(const void *)(p + i + 16)), z));
        s2 = _mm_add_epi64(s2, _mm_sad_epu8(_mm_loadu_si128((const __m128i *)(const void *)(p + i + 32)), z));
        s3 = _mm_add_epi64(s3, _mm_sad_epu8(_mm_loadu_si128((const __m128i *)(const void *)(p + i + 48)), z));
    }
    __m128i s = _mm_add_epi64(_mm_add_epi64(s0, s1), _mm_add_epi64(s2, s3));
    uint64_t out[2];
    _mm_storeu_si128((__m128i *)(void *)out, s);
    uint64_t t = out[0] + out[1];
    for (; i < n; i++) t += p[i];
    return t;
#else
    uint64_t t = 0;
    for (size_t i = 0; i < n; i++) t += p[i];
    return t;
#endif
}

#ifdef PB_AVX2
__attribute__((target("avx2"))) static uint64_t read_avx2(const uint8_t *p, size_t n)
{
    __m256i z = _mm256_setzero_si256(), s0 = z, s1 = z;
    size_t i = 0;
    for (; i + 64 <= n; i += 64) {
        s0 = _mm256_add_epi64(s0, _mm256_sad_epu8(_mm256_loadu_si256((const __m256i *)(const void *)(p + i)), z));
        s1 = _mm256_add_epi64(s1, _mm256_sad_epu8(_mm256_loadu_si256((const __m256i *)(const void *)(p + i + 32)), z));
    }
    uint64_t out[4];
    _mm256_storeu_si256((__m256i *)(void *)out, _mm256_add_epi64(s0, s1));
    uint64_t t = out[0] + out[1] + out[2] + out[3];
    for (; i < n; i++) t += p[i];
    return t;
}
#endif

typedef struct ring { uint8_t **f; int n; uint8_t *bg; } ring;

enum { OP_SSE2, OP_AVX2, OP_PEAK, OP_REF };
typedef struct op { int kind; racs_peak *pk; ref_extractor *ref; int roi_h; int background; } op;

static uint64_t sink;

static void run(const op *o, const ring *r, int i, racs_peak_result *res, float *rpos)
{
    const uint8_t *img = r->f[i];
    switch (o->kind) {
    case OP_SSE2: sink += read_sse2(img, (size_t)W * (size_t)o->roi_h); break;
#ifdef PB_AVX2
    case OP_AVX2: sink += read_avx2(img, (size_t)W * (size_t)o->roi_h); break;
#endif
    case OP_PEAK: {
        racs_peak_frame f = racs_peak_frame_make(img, W, H, W, 8);
        f.roi_w = W;
        f.roi_h = o->roi_h;
        if (o->background) { f.background = r->bg; f.bg_width = W; f.bg_height = H; f.bg_stride = W; }
        int n = racs_peak_find(o->pk, &f, res, W);
        if (n < 0) { fprintf(stderr, "bench-peak: racs_peak_find: %s\n", racs_strerror(n)); exit(1); }
        sink += (uint64_t)res[n / 2].flags;
        break;
    }
    default:
        ref_find_cols(o->ref, img, W, rpos);
        sink += (uint64_t)rpos[W / 2];
    }
}

/* Seconds per frame: the 10 % quantile of frames timed one by one, over
 * passes through the ring (cold) or one frame repeated as often (hot) for at
 * least `budget` s. One by one because the machine is shared: at load 10 on
 * 2 cores a pass of 30 frames is nearly always interrupted by another
 * process (and the caches it left refilled), a single frame (0.03-2 ms)
 * less often; the low quantile keeps the undisturbed frames without taking
 * the one luckiest. */
#define MAX_SAMPLES 8192
static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

static double time_op(const op *o, const ring *r, int cold, double budget, racs_peak_result *res, float *rpos)
{
    static double t[MAX_SAMPLES];
    int n = 0;
    const double t0 = racs_bench_now();
    do {
        for (int i = 0; i < r->n && n < MAX_SAMPLES; i++) {
            double t1 = racs_bench_now();
            run(o, r, cold ? i : 0, res, rpos);
            t[n++] = racs_bench_now() - t1;
        }
    } while ((racs_bench_now() - t0 < budget || n < 3 * r->n) && n < MAX_SAMPLES);
    qsort(t, (size_t)n, sizeof t[0], cmp_double);
    return t[n / 10];
}

static void record(racs_bench *b, const char *det, const char *axis, const char *frame, int cold,
                   const char *extra, double t, double t_read, int nprof)
{
    char params[256];
    snprintf(params, sizeof params, "{\"detector\":\"%s\",\"axis\":\"%s\",\"frame\":\"%s\",\"cache\":\"%s\"%s}",
             det, axis, frame, cold ? "cold" : "hot", extra);
    racs_bench_record(b, params, "frames_per_s", 1.0 / t, "1/s");
    racs_bench_record(b, params, "profiles_per_s", nprof / t, "1/s");
    racs_bench_record(b, params, "ratio_to_simd_read", t_read / t, "1");
}

void pb_speed(racs_bench *b)
{
    ring r;
    r.n = (int)(RING_BYTES / ((size_t)W * H)) + 1;
    r.f = malloc(sizeof *r.f * (size_t)r.n);
    r.bg = malloc((size_t)W * H);
    racs_peak_result *res = malloc(sizeof *res * W);
    float *rpos = malloc(sizeof *rpos * W);
    if (!r.f || !r.bg || !res || !rpos) exit(1);
    for (int i = 0; i < r.n; i++) if (!(r.f[i] = malloc((size_t)W * H))) exit(1);
    memset(r.bg, 10, (size_t)W * H);
    const double budget = b->quick ? 0.1 : 0.6;
    int have_avx2 = 0;
#ifdef PB_AVX2
    __builtin_cpu_init();
    have_avx2 = __builtin_cpu_supports("avx2");
#endif
    for (int axis = 0; axis < 2; axis++) {
        racs_peak_synth_config s = racs_peak_synth_config_default();
        s.width = W; s.height = H; s.axis = axis;
        s.centre = axis ? 60.0 : 900.0; s.slope = axis ? 0.003 : 0.1;
        s.sigma = 2.0; s.amplitude = 200; s.background = 10; s.noise = 2;
        racs_peak_synth_frame(&s, r.f[0], W, NULL, 0);
        for (int i = 1; i < r.n; i++) memcpy(r.f[i], r.f[0], (size_t)W * H);
        const char *an = axis ? "cols" : "rows";
        for (int roi = 0; roi < 2; roi++) {
            const int rh = roi ? 128 : H;
            const char *fn = roi ? "2048x128" : "2048x1088";
            if (roi && !axis) continue; /* a 128-row ROI of a vertical stripe: 128 profiles, not a use case */
            for (int cold = roi ? 0 : 1; cold >= 0; cold--) {
                op rd = {OP_SSE2, NULL, NULL, rh, 0};
                double t_read = time_op(&rd, &r, cold, budget, res, rpos);
                const char *rname = "sse2";
                if (have_avx2) {
                    op ra = {OP_AVX2, NULL, NULL, rh, 0};
                    double t2 = time_op(&ra, &r, cold, budget, res, rpos);
                    if (t2 < t_read) { t_read = t2; rname = "avx2"; }
                }
                char p[160];
                snprintf(p, sizeof p, "{\"axis\":\"%s\",\"frame\":\"%s\",\"cache\":\"%s\",\"read\":\"%s\"}", an, fn,
                         cold ? "cold" : "hot", rname);
                racs_bench_record(b, p, "simd_read_gb_per_s", (double)W * rh / t_read / 1e9, "GB/s");
                const int nprof = axis ? W : rh;
                for (int d = 0; d < PB_DETECTORS; d++) {
                    racs_peak_config c = pb_config(d);
                    c.axis = axis;
                    racs_peak *pk;
                    if (racs_peak_create(&c, &pk) < 0) exit(1);
                    op o = {OP_PEAK, pk, NULL, rh, 0};
                    double t = time_op(&o, &r, cold, budget, res, rpos);
                    record(b, pb_name(d), an, fn, cold, "", t, t_read, nprof);
                    if (d == 0 && !roi) {
                        /* the default without run counting, and with a laser-off frame */
                        c.count_peaks = 0;
                        racs_peak *p0;
                        if (racs_peak_create(&c, &p0) < 0) exit(1);
                        op o0 = {OP_PEAK, p0, NULL, rh, 0};
                        double t0 = time_op(&o0, &r, cold, budget, res, rpos);
                        record(b, "default", an, fn, cold, ",\"count_peaks\":0", t0, t_read, nprof);
                        char q[160];
                        snprintf(q, sizeof q, "{\"detector\":\"default\",\"axis\":\"%s\",\"cache\":\"%s\"}", an,
                                 cold ? "cold" : "hot");
                        racs_bench_record(b, q, "count_peaks_cost", t / t0, "1");
                        racs_peak_destroy(p0);
                        op ob = {OP_PEAK, pk, NULL, rh, 1};
                        double tb = time_op(&ob, &r, cold, budget, res, rpos);
                        record(b, "default", an, fn, cold, ",\"background\":1", tb, t_read, nprof);
                        racs_bench_record(b, q, "background_speed", t / tb, "1");
                    }
                    racs_peak_destroy(pk);
                }
                if (axis && !roi && cold) {
                    ref_extractor ref;
                    if (ref_init(&ref, W, H, 30.0f, 12) != 0) exit(1);
                    op o = {OP_REF, NULL, &ref, H, 0};
                    double t = time_op(&o, &r, cold, budget, res, rpos);
                    record(b, "reference", an, fn, cold, "", t, t_read, nprof);
                    ref_free(&ref);
                }
            }
        }
    }
    racs_bench_consume(&sink, sizeof sink);
    for (int i = 0; i < r.n; i++) free(r.f[i]);
    free(r.f);
    free(r.bg);
    free(res);
    free(rpos);
}
