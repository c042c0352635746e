/* racs/peak.h and racs/peak_synth.h: accuracy on fixed seeds, every input
 * form (8/16 bit, stride, ROI, background, windows), flags, policies,
 * agreement with the fixed-point detector, and bad input. */
#include "racs_test.h"
#include "racs/racs.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static racs_peak *make_cfg(racs_peak_config c)
{
    racs_peak *pk = NULL;
    ck_assert_int_eq(racs_peak_create(&c, &pk), RACS_OK);
    return pk;
}

static racs_peak *make(int detector, int axis)
{
    racs_peak_config c = racs_peak_config_default();
    c.detector = detector;
    c.axis = axis;
    return make_cfg(c);
}

/* A column-stripe test frame: ACC_W profiles whose centres sweep one pixel. */
enum { AW = 101, AL = 64 };

static racs_peak_synth_config sweep_cfg(double sigma, double noise, uint64_t seed)
{
    racs_peak_synth_config s = racs_peak_synth_config_default();
    s.width = AW; s.height = AL; s.axis = RACS_PEAK_COLS;
    s.centre = 31.5; s.slope = 0.01; s.sigma = sigma;
    s.amplitude = 200; s.background = 10; s.noise = noise; s.seed = seed;
    return s;
}

/* rms and max |error| of a detector on the sweep (background frame subtracted). */
static void sweep_error(int detector, double sigma, double noise, int frames, double *rms, double *maxe)
{
    static uint8_t img[AW * AL], bg[AW * AL];
    double truth[AW];
    racs_peak_result res[AW];
    memset(bg, 10, sizeof bg);
    racs_peak *pk = make(detector, RACS_PEAK_COLS);
    double sq = 0;
    *maxe = 0;
    for (int f = 0; f < frames; f++) {
        racs_peak_synth_config s = sweep_cfg(sigma, noise, 77 + (uint64_t)f);
        ck_assert_int_eq(racs_peak_synth_frame(&s, img, AW, truth, AW), RACS_OK);
        racs_peak_frame fr = racs_peak_frame_make(img, AW, AL, AW, 8);
        fr.background = bg; fr.bg_width = AW; fr.bg_height = AL; fr.bg_stride = AW;
        ck_assert_int_eq(racs_peak_find(pk, &fr, res, AW), AW);
        for (int p = 0; p < AW; p++) {
            ck_assert_uint_eq(res[p].flags & RACS_PEAK_FLAG_NONE, 0);
            double e = res[p].pos - truth[p];
            sq += e * e;
            if (fabs(e) > *maxe) *maxe = fabs(e);
        }
    }
    *rms = sqrt(sq / (frames * AW));
    racs_peak_destroy(pk);
}

START_TEST(test_noise_free_accuracy_per_detector)
{
    /* max |error| over a one-pixel sweep, 8-bit, sigma 2: each bound is about
     * twice what the detector achieves (docs/peak.md), far below a wrong formula's */
    const double bound[RACS_PEAK_DETECTOR_COUNT] = {0.04, 0.03, 0.05, 0.035, 0.025, 0.025, 0.04, 0.01, 0.025};
    for (int d = 0; d < RACS_PEAK_DETECTOR_COUNT; d++) {
        double rms, maxe;
        sweep_error(d, 2.0, 0.0, 1, &rms, &maxe);
        ck_assert_msg(maxe < bound[d], "%s: max error %.4f px", racs_peak_detector_name(d), maxe);
    }
    /* narrow beams: Gaussian 3-point is the one that stays exact */
    double rms, maxe;
    sweep_error(RACS_PEAK_GAUSS3, 1.0, 0.0, 1, &rms, &maxe);
    ck_assert_msg(maxe < 0.01, "gauss3 sigma 1: %.4f", maxe);
}
END_TEST

START_TEST(test_noisy_accuracy_near_crlb)
{
    /* peak/noise 50 at sigma 3: CRLB 0.037 px. FIR and CoG use the whole
     * beam and stay within 1.3x / 1.5x of it; 3-point Gauss is noise-limited. */
    double crlb = (1.0 / 50.0) * sqrt(2.0 * 3.0 / sqrt(3.14159265358979));
    double rms, maxe;
    sweep_error(RACS_PEAK_FIR, 3.0, 4.0, 6, &rms, &maxe);
    ck_assert_msg(rms < 1.3 * crlb, "fir rms %.4f vs crlb %.4f", rms, crlb);
    sweep_error(RACS_PEAK_COG, 3.0, 4.0, 6, &rms, &maxe);
    ck_assert_msg(rms < 1.5 * crlb, "cog rms %.4f", rms);
    sweep_error(RACS_PEAK_GAUSS3, 3.0, 4.0, 6, &rms, &maxe);
    ck_assert_msg(rms > 2.0 * crlb, "gauss3 should be noise-limited at sigma 3, rms %.4f", rms);
}
END_TEST

START_TEST(test_fixed_point_agrees_with_float)
{
    /* the firmware's integer detector vs the float one: within 1/64 px */
    uint16_t line[96];
    float fl[96];
    for (int meth = 0; meth < 2; meth++) {
        racs_peak_config c = racs_peak_config_default();
        c.detector = meth ? RACS_PEAK_BR4 : RACS_PEAK_COG;
        c.count_peaks = 0;
        c.noise_k = 0; /* absolute, as the fixed-point detector's */
        c.threshold = 40;
        c.half_window = 10;
        racs_peak *pk = make_cfg(c);
        racs_peakfx_config fc = racs_peakfx_config_default();
        fc.method = meth ? RACS_PEAKFX_BR4 : RACS_PEAKFX_COG;
        fc.threshold = 40;
        fc.half_window = 10;
        int n = 0;
        for (int k = 0; k < 400; k++) {
            racs_peak_synth_config s = racs_peak_synth_config_default();
            s.width = 96; s.height = 1; s.bits = 12; s.axis = RACS_PEAK_COLS;
            s.width = 1; s.height = 96;
            s.centre = 40.0 + 0.0371 * k; s.sigma = 0.8 + 0.01 * k; s.amplitude = 3000;
            s.background = 20; s.noise = (k % 3) * 15.0; s.seed = (uint64_t)k;
            ck_assert_int_eq(racs_peak_synth_frame(&s, line, 2, NULL, 0), RACS_OK);
            for (int i = 0; i < 96; i++) fl[i] = line[i];
            racs_peak_result r;
            racs_peakfx_result q;
            ck_assert_int_eq(racs_peak_find_line(pk, fl, 96, &r), RACS_OK);
            ck_assert_int_eq(racs_peakfx_find(line, 96, &fc, &q), RACS_OK);
            ck_assert_msg(fabs(q.pos_q6 / 64.0 - r.pos) <= 1.0 / 64.0 + 1e-4,
                          "method %d case %d: fixed %.4f float %.4f", meth, k, q.pos_q6 / 64.0, r.pos);
            ck_assert_msg(fabs(q.width / 64.0 - r.width) <= 2.0 / 64.0 + 1e-4, "width");
            ck_assert_int_eq(q.peak, (int)r.peak);
            n++;
        }
        ck_assert_int_eq(n, 400);
        racs_peak_destroy(pk);
    }
}
END_TEST

START_TEST(test_rows_cols_8_16_bit_and_stride_agree)
{
    /* the same stripe as rows of an 8-bit frame, columns of a transposed one,
     * and a 12-bit frame with a padded stride: the same centres */
    enum { W = 200, H = 40, PAD = 24 };
    static uint8_t a[H * W];
    static uint16_t b[(W + PAD) * H];
    double ta[H], tb[H];
    racs_peak_synth_config s = racs_peak_synth_config_default();
    s.width = W; s.height = H; s.centre = 80.3; s.slope = 0.37; s.sigma = 1.7; s.amplitude = 180;
    ck_assert_int_eq(racs_peak_synth_frame(&s, a, W, ta, H), RACS_OK);
    s.bits = 12; s.amplitude = 180 * 16; s.background = 160;
    ck_assert_int_eq(racs_peak_synth_frame(&s, b, (W + PAD) * 2, tb, H), RACS_OK);
    for (int d = 0; d < RACS_PEAK_DETECTOR_COUNT; d++) {
        racs_peak *pk = make(d, RACS_PEAK_ROWS);
        racs_peak_config c12 = racs_peak_config_default();
        c12.detector = d;
        c12.threshold = 20 * 16; /* same threshold in 12-bit units, above the 160 DN floor */
        racs_peak *pk12 = make_cfg(c12);
        racs_peak_result ra[H], rb[H];
        racs_peak_frame fa = racs_peak_frame_make(a, W, H, W, 8);
        racs_peak_frame fb = racs_peak_frame_make(b, W, H, (W + PAD) * 2, 12);
        ck_assert_int_eq(racs_peak_find(pk, &fa, ra, H), H);
        ck_assert_int_eq(racs_peak_find(pk12, &fb, rb, H), H);
        for (int y = 0; y < H; y++) {
            ck_assert_msg(fabs(ra[y].pos - ta[y]) < 0.08, "%s 8-bit row %d: %.3f vs %.3f",
                          racs_peak_detector_name(d), y, ra[y].pos, ta[y]);
            ck_assert_msg(fabs(rb[y].pos - tb[y]) < 0.06, "%s 12-bit row %d: %.3f vs %.3f",
                          racs_peak_detector_name(d), y, rb[y].pos, tb[y]);
            ck_assert_int_eq(ra[y].count, 1);
            ck_assert(fabs(ra[y].width - 2.3548 * 1.7) < 0.5);
        }
        racs_peak_destroy(pk);
        racs_peak_destroy(pk12);
    }
}
END_TEST

START_TEST(test_fast_path_equals_generic_path)
{
    /* 8-bit frames without background take the SIMD sweep (strongest peak,
     * runs counted on the fly); a zero background frame forces the generic
     * path: the same results, rows and columns, with a second weaker stripe
     * over part of the frame so counts and MULTI flags are compared too */
    enum { W = 333, H = 77 };
    static uint8_t img[W * H], two[W * H], zero[W * H];
    for (int axis = 0; axis < 2; axis++) {
        racs_peak_synth_config s = racs_peak_synth_config_default();
        s.width = W; s.height = H; s.axis = axis; s.centre = axis ? 30.2 : 150.7; s.slope = 0.05;
        s.sigma = 2.5; s.noise = 1.5; s.seed = 5;
        ck_assert_int_eq(racs_peak_synth_frame(&s, img, W, NULL, 0), RACS_OK);
        s.centre = axis ? 60.0 : 250.0; s.amplitude = 90; s.slope = 0; s.seed = 6;
        ck_assert_int_eq(racs_peak_synth_frame(&s, two, W, NULL, 0), RACS_OK);
        for (int y = 0; y < H; y++)
            for (int x = 0; x < W; x++) {
                int p = axis ? x : y;
                if (p % 3 == 0 && two[y * W + x] > img[y * W + x]) img[y * W + x] = two[y * W + x];
            }
        int multi = 0;
        for (int d = 0; d < RACS_PEAK_DETECTOR_COUNT; d++) {
            for (int cp = 0; cp <= 1; cp++) {
                racs_peak_config c = racs_peak_config_default();
                c.detector = d; c.axis = axis; c.count_peaks = cp;
                racs_peak *pk = make_cfg(c);
                racs_peak_result rf[W], rg[W];
                racs_peak_frame f = racs_peak_frame_make(img, W, H, W, 8);
                f.roi_x = 3; f.roi_y = 2; f.roi_w = W - 5; f.roi_h = H - 4;
                int n = racs_peak_find(pk, &f, rf, W);
                ck_assert_int_eq(n, axis ? W - 5 : H - 4);
                f.background = zero; f.bg_width = W; f.bg_height = H; f.bg_stride = W;
                ck_assert_int_eq(racs_peak_find(pk, &f, rg, W), n);
                for (int p = 0; p < n; p++) {
                    ck_assert_msg(fabsf(rf[p].pos - rg[p].pos) < 1e-4, "%s axis %d p %d: %.4f %.4f",
                                  racs_peak_detector_name(d), axis, p, rf[p].pos, rg[p].pos);
                    ck_assert_msg(fabsf(rf[p].width - rg[p].width) < 1e-3f, "%s axis %d p %d width %.4f %.4f",
                                  racs_peak_detector_name(d), axis, p, rf[p].width, rg[p].width);
                    if (cp) {
                        ck_assert_uint_eq(rf[p].flags, rg[p].flags);
                        ck_assert_uint_eq(rf[p].count, rg[p].count);
                        multi += (rf[p].flags & RACS_PEAK_FLAG_MULTI) != 0;
                    }
                }
                racs_peak_destroy(pk);
            }
        }
        ck_assert_int_gt(multi, 7 * 20); /* the second stripe is seen in every third profile */
    }
}
END_TEST

START_TEST(test_fast_paths_equal_the_generic_path)
{
    /* The 8-bit grey paths (rows: SIMD copies of the radius; columns: the
     * AVX2, SSE2 and plain-C strips of the sweep, then tiles of copied rows)
     * against the generic path on the same values: the frame as RGB with
     * weights {1, 0, 0}. W = 370: 352 columns in 32-lane strips, 16 in a
     * 16-lane one, 2 plain. With and without a laser-off frame (its values
     * above the frame's in places: negative differences), a clipped stripe
     * in a band of profiles, a second weaker stripe, speckles; min_gap 1-4. */
    enum { W = 370, H = 150 };
    static uint8_t img[W * H], two[W * H], bg[W * H], rgb[W * H * 3], bgrgb[W * H * 3];
    long compared = 0, clipped = 0;
    for (int axis = 0; axis < 2; axis++) {
        racs_peak_synth_config s = racs_peak_synth_config_default();
        s.width = W; s.height = H; s.axis = axis; s.centre = axis ? 75.3 : 160.2; s.slope = 0.03;
        s.sigma = 2.2; s.noise = 1.5; s.seed = 41; s.amplitude = 180;
        ck_assert_int_eq(racs_peak_synth_frame(&s, img, W, NULL, 0), RACS_OK);
        s.centre = axis ? 110.0 : 300.0; s.amplitude = 80; s.slope = 0; s.seed = 42;
        ck_assert_int_eq(racs_peak_synth_frame(&s, two, W, NULL, 0), RACS_OK);
        for (int y = 0; y < H; y++)
            for (int x = 0; x < W; x++) {
                int i = y * W + x, p = axis ? x : y;
                if (p % 4 == 1 && two[i] > img[i]) img[i] = two[i];
                if (p > 20 && p < 40 && img[i] > 120) img[i] = 255; /* clipped band */
                if ((i * 7919) % 97 == 0) img[i] = (uint8_t)(img[i] + 40 < 255 ? img[i] + 40 : 255);
                bg[i] = (uint8_t)(8 + (i * 31) % 9);
                for (int k = 0; k < 3; k++) {
                    rgb[3 * i + k] = k ? (uint8_t)(i % 251) : img[i];
                    bgrgb[3 * i + k] = k ? 0 : bg[i];
                }
            }
        for (int d = 0; d < RACS_PEAK_DETECTOR_COUNT; d++)
            for (int cp = 0; cp <= 1; cp++)
                for (int withbg = 0; withbg <= 1; withbg++) {
                    racs_peak_config c = racs_peak_config_default();
                    c.detector = d; c.axis = axis; c.count_peaks = cp;
                    /* gaps 1-3 take the column sweep's mask path, 4 its counter path */
                    c.min_gap = d == RACS_PEAK_AUTO ? 3 : d % 4 + 1;
                    c.weights[0] = 1.0f;
                    racs_peak *pk = make_cfg(c);
                    racs_peak_result rf[W], rg[W];
                    racs_peak_frame f = racs_peak_frame_make(img, W, H, W, 8);
                    racs_peak_frame g = racs_peak_frame_make(rgb, W, H, W * 3, 8);
                    g.channels = 3;
                    if (withbg) {
                        f.background = bg; f.bg_width = W; f.bg_height = H; f.bg_stride = W;
                        g.background = bgrgb; g.bg_width = W; g.bg_height = H; g.bg_stride = W * 3;
                    }
                    int n = racs_peak_find(pk, &f, rf, W);
                    ck_assert_int_eq(n, axis ? W : H);
                    ck_assert_int_eq(racs_peak_find(pk, &g, rg, W), n);
                    for (int p = 0; p < n; p++) {
                        ck_assert_msg(rf[p].flags == rg[p].flags && rf[p].count == rg[p].count,
                                      "%s axis %d cp %d bg %d p %d: flags %x/%x count %u/%u",
                                      racs_peak_detector_name(d), axis, cp, withbg, p, rf[p].flags, rg[p].flags,
                                      rf[p].count, rg[p].count);
                        if (rf[p].flags & RACS_PEAK_FLAG_NONE) continue;
                        ck_assert_msg(fabsf(rf[p].pos - rg[p].pos) < 1e-4f && fabsf(rf[p].width - rg[p].width) < 1e-4f,
                                      "%s axis %d cp %d bg %d p %d: %.5f/%.5f", racs_peak_detector_name(d), axis,
                                      cp, withbg, p, rf[p].pos, rg[p].pos);
                        compared++;
                        clipped += (rf[p].flags & RACS_PEAK_FLAG_SATURATED) != 0;
                    }
                    racs_peak_destroy(pk);
                }
    }
    ck_assert_int_gt(compared, 9 * 2 * 2 * (W + H) * 9 / 10);
    ck_assert_int_gt(clipped, 500);
}
END_TEST

/* Compares the 8-bit grey path on img (W x H, stride; bg: a laser-off
 * frame with bstride, or NULL) with the generic path on the same values as
 * RGB with weights {1, 0, 0}, for detector d, count_peaks cp and min_gap
 * gap; returns the profiles with a peak compared. */
static long compare_with_generic(const uint8_t *img, int W, int H, size_t stride, const uint8_t *bg, size_t bstride,
                                 int axis, int d, int cp, int gap)
{
    uint8_t *rgb = malloc((size_t)W * H * 3), *bgrgb = malloc((size_t)W * H * 3);
    racs_peak_result *rf = malloc(sizeof *rf * (size_t)(W > H ? W : H)), *rg = malloc(sizeof *rg * (size_t)(W > H ? W : H));
    ck_assert(rgb && bgrgb && rf && rg);
    for (int y = 0; y < H; y++)
        for (int x = 0; x < W; x++) {
            size_t i = (size_t)y * W + (size_t)x;
            for (int k = 0; k < 3; k++) {
                rgb[3 * i + k] = k ? (uint8_t)(i % 251) : img[(size_t)y * stride + (size_t)x];
                bgrgb[3 * i + k] = k || !bg ? 0 : bg[(size_t)y * bstride + (size_t)x];
            }
        }
    racs_peak_config c = racs_peak_config_default();
    c.detector = d; c.axis = axis; c.count_peaks = cp; c.min_gap = gap;
    c.weights[0] = 1.0f;
    racs_peak *pk = make_cfg(c);
    racs_peak_frame f = racs_peak_frame_make(img, W, H, stride, 8);
    racs_peak_frame g = racs_peak_frame_make(rgb, W, H, (size_t)W * 3, 8);
    g.channels = 3;
    if (bg) {
        f.background = bg; f.bg_width = W; f.bg_height = H; f.bg_stride = bstride;
        g.background = bgrgb; g.bg_width = W; g.bg_height = H; g.bg_stride = (size_t)W * 3;
    }
    const int n = racs_peak_find(pk, &f, rf, W > H ? W : H);
    ck_assert_int_eq(n, axis ? W : H);
    ck_assert_int_eq(racs_peak_find(pk, &g, rg, W > H ? W : H), n);
    long compared = 0;
    for (int p = 0; p < n; p++) {
        ck_assert_msg(rf[p].flags == rg[p].flags && rf[p].count == rg[p].count,
                      "%dx%d %s axis %d cp %d gap %d bg %d p %d: flags %x/%x count %u/%u", W, H,
                      racs_peak_detector_name(d), axis, cp, gap, bg != NULL, p, rf[p].flags, rg[p].flags, rf[p].count,
                      rg[p].count);
        if (rf[p].flags & RACS_PEAK_FLAG_NONE) continue;
        ck_assert_msg(fabsf(rf[p].pos - rg[p].pos) < 1e-4f && fabsf(rf[p].width - rg[p].width) < 1e-4f,
                      "%dx%d %s axis %d cp %d gap %d bg %d p %d: %.5f/%.5f", W, H, racs_peak_detector_name(d), axis,
                      cp, gap, bg != NULL, p, rf[p].pos, rg[p].pos);
        compared++;
    }
    racs_peak_destroy(pk);
    free(rgb); free(bgrgb); free(rf); free(rg);
    return compared;
}

START_TEST(test_column_path_equals_the_generic_path_on_odd_frames)
{
    /* The column path (AVX2 block sweep, the columns refined in the lanes
     * from the frame's rows, blended into the lanes' windows, their
     * samples converted where the refinement reads them) against the
     * generic path, over:
     *  - widths 9 (no AVX2 strip, no 16-lane tile), 20 and 40 (a last tile
     *    that overlaps the one before), 100 (three 32-column strips and
     *    plain-C columns);
     *  - strides and laser-off strides larger than the width, odd;
     *  - 400 rows: a stripe near the top (row ~60), then lower down, in
     *    every third column a stronger peak (the maximum moves late in the
     *    sweep), in the next a weaker one (the count, MULTI, changes late),
     *    and in a band of columns a steep stripe (maxima up to 40 rows
     *    apart within a tile);
     *  - FIR and AUTO with min_gap 1-4, COG (no lanes), with and without
     *    run counting and a laser-off frame. */
    const int widths[] = {9, 20, 40, 100};
    enum { H = 400 };
    long compared = 0;
    for (size_t wi = 0; wi < sizeof widths / sizeof widths[0]; wi++) {
        const int W = widths[wi];
        const size_t stride = (size_t)W + 13, bstride = (size_t)W + 7;
        uint8_t *img = calloc(stride * H, 1), *bg = calloc(bstride * H, 1), *two = malloc((size_t)W * H);
        ck_assert(img && bg && two);
        racs_peak_synth_config s = racs_peak_synth_config_default();
        s.width = W; s.height = H; s.axis = 1; s.centre = 60.3; s.slope = 0.05;
        s.sigma = 2.0; s.noise = 1.5; s.seed = 7; s.amplitude = 150;
        uint8_t *one = malloc((size_t)W * H);
        ck_assert(one != NULL);
        ck_assert_int_eq(racs_peak_synth_frame(&s, one, W, NULL, 0), RACS_OK);
        for (int y = 0; y < H; y++)
            for (int x = 0; x < W; x++) img[(size_t)y * stride + (size_t)x] = one[(size_t)y * W + (size_t)x];
        for (int k = 0; k < 3; k++) { /* stronger later, weaker later, steep */
            s.centre = k == 2 ? 120.0 : 300.0 + 10.0 * k; s.slope = k == 2 ? 2.5 : 0.0;
            s.amplitude = k == 0 ? 220 : k == 1 ? 60 : 170; s.seed = 8 + k;
            ck_assert_int_eq(racs_peak_synth_frame(&s, two, W, NULL, 0), RACS_OK);
            for (int y = 0; y < H; y++)
                for (int x = 0; x < W; x++) {
                    const int pick = k == 2 ? x >= W / 2 && x < W / 2 + 16 : x % 3 == k;
                    uint8_t *px = &img[(size_t)y * stride + (size_t)x];
                    if (pick && two[(size_t)y * W + (size_t)x] > *px) *px = two[(size_t)y * W + (size_t)x];
                }
        }
        for (int y = 0; y < H; y++)
            for (int x = 0; x < W; x++) bg[(size_t)y * bstride + (size_t)x] = (uint8_t)(8 + (y * 31 + x * 7) % 9);
        const int dets[] = {RACS_PEAK_AUTO, RACS_PEAK_FIR, RACS_PEAK_COG};
        for (int di = 0; di < 3; di++)
            for (int cp = 0; cp <= 1; cp++)
                for (int withbg = 0; withbg <= 1; withbg++)
                    for (int gap = 1; gap <= (dets[di] == RACS_PEAK_COG || !cp ? 1 : 4); gap++)
                        compared += compare_with_generic(img, W, H, stride, withbg ? bg : NULL, bstride, 1, dets[di],
                                                         cp, gap);
        free(img); free(bg); free(two); free(one);
    }
    /* every column has the stripe: 169 columns x (10 for FIR and AUTO each: gaps 1-4 counting, 1 not, with
     * and without the laser-off frame; 4 for COG) */
    ck_assert_int_gt(compared, 169L * 24 * 9 / 10);
}
END_TEST

START_TEST(test_lanes_on_exact_half_level_samples)
{
    /* Flank samples exactly at the half level (integer data: half of an
     * even peak-to-baseline step) end the width walks (v > half goes on);
     * the AVX2 lanes' width, kernel and crossing must agree with the scalar
     * code there. 32 profiles of 200 samples, both axes, FIR and AUTO,
     * against the generic path (the same values as RGB, weights {1, 0, 0}). */
    enum { N = 32, L = 200 };
    static uint8_t g[N * L], rgb[N * L * 3];
    for (int axis = 0; axis < 2; axis++) {
        for (int p = 0; p < N; p++)
            for (int i = 0; i < L; i++) {
                int c = 90 + p % 7, d = i - c, v = 10;
                if (d == 0) v = 110 + 2 * (p % 3);
                else if (d == -1 || d == 1 + p % 2) v = 60 + p % 3; /* the half level */
                else if (d == -2 || d == 2 + p % 2) v = 30 + p % 5;
                else if (d == 1) v = 90;
                int k = axis ? i * N + p : p * L + i;
                g[k] = (uint8_t)v;
                for (int ch = 0; ch < 3; ch++) rgb[3 * k + ch] = ch ? (uint8_t)(k % 200) : (uint8_t)v;
            }
        for (int det = RACS_PEAK_FIR; det <= RACS_PEAK_AUTO; det += RACS_PEAK_AUTO - RACS_PEAK_FIR) {
            racs_peak_config c = racs_peak_config_default();
            c.axis = axis;
            c.detector = det;
            c.weights[0] = 1.0f;
            racs_peak *pk = make_cfg(c);
            const int w = axis ? N : L, h = axis ? L : N;
            racs_peak_frame f = racs_peak_frame_make(g, w, h, (size_t)w, 8);
            racs_peak_frame f3 = racs_peak_frame_make(rgb, w, h, (size_t)w * 3, 8);
            f3.channels = 3;
            racs_peak_result a[N], b[N];
            ck_assert_int_eq(racs_peak_find(pk, &f, a, N), N);
            ck_assert_int_eq(racs_peak_find(pk, &f3, b, N), N);
            for (int p = 0; p < N; p++) {
                ck_assert_msg(a[p].flags == b[p].flags, "axis %d p %d: flags %x/%x", axis, p, a[p].flags, b[p].flags);
                ck_assert_msg(fabsf(a[p].pos - b[p].pos) < 1e-4f && fabsf(a[p].width - b[p].width) < 1e-4f,
                              "axis %d det %d p %d: pos %.5f/%.5f width %.5f/%.5f", axis, det, p, a[p].pos,
                              b[p].pos, a[p].width, b[p].width);
            }
            racs_peak_destroy(pk);
        }
    }
}
END_TEST

START_TEST(test_column_sweep_tall_frame_ties)
{
    /* the SIMD column sweep keeps the row of the maximum in bytes per block
     * of rows and merges blocks: on a frame much taller than 256 rows, with
     * equal maxima in different blocks (the first row must win), runs
     * spanning block borders and 3 tail columns, it must agree exactly with
     * the generic path */
    enum { W = 51, H = 700 };
    static uint8_t img[W * H], zero[W * H];
    memset(img, 0, sizeof img);
    for (int x = 0; x < W; x++) {
        int r1 = (x * 13 + 5) % (H - 10) + 4, r2 = (x * 29 + 300) % (H - 10) + 4;
        int v2 = x % 3 == 0 ? 200 : 150; /* every third column: a tie */
        for (int d = -3; d <= 3; d++) {
            int a = 200 - 40 * (d < 0 ? -d : d), b = v2 - 40 * (d < 0 ? -d : d);
            if (img[(r1 + d) * W + x] < a) img[(r1 + d) * W + x] = (uint8_t)a;
            if (img[(r2 + d) * W + x] < b) img[(r2 + d) * W + x] = (uint8_t)b;
        }
        for (int y = 15 + x; y < H; y += 61) if (!img[y * W + x]) img[y * W + x] = 25; /* single-row runs */
    }
    for (int cp = 0; cp <= 1; cp++) {
        racs_peak_config c = racs_peak_config_default();
        c.axis = RACS_PEAK_COLS; c.count_peaks = cp; c.threshold = 22;
        racs_peak *pk = make_cfg(c);
        racs_peak_result rf[W], rg[W];
        racs_peak_frame f = racs_peak_frame_make(img, W, H, W, 8);
        ck_assert_int_eq(racs_peak_find(pk, &f, rf, W), W);
        f.background = zero; f.bg_width = W; f.bg_height = H; f.bg_stride = W;
        ck_assert_int_eq(racs_peak_find(pk, &f, rg, W), W);
        int ties = 0;
        for (int x = 0; x < W; x++) {
            ck_assert_msg(fabsf(rf[x].pos - rg[x].pos) < 1e-3f, "x %d: %.4f %.4f", x, rf[x].pos, rg[x].pos);
            ck_assert_uint_eq(rf[x].count, rg[x].count);
            ck_assert_uint_eq(rf[x].flags, rg[x].flags);
            int r1 = (x * 13 + 5) % (H - 10) + 4, r2 = (x * 29 + 300) % (H - 10) + 4;
            if (x % 3 == 0) {
                /* a tie: the earlier row wins */
                ck_assert_msg(fabsf(rf[x].pos - (float)(r1 < r2 ? r1 : r2)) < 0.5f, "x %d", x);
                ties++;
            }
            if (cp) ck_assert_uint_ge(rf[x].count, 3);
        }
        ck_assert_int_eq(ties, 17);
        racs_peak_destroy(pk);
    }
}
END_TEST

START_TEST(test_background_roi_and_window)
{
    /* a bright static structure (in both frames) beside a weaker laser stripe:
     * found only once the laser-off frame is subtracted; the ROI shifts
     * coordinates; a per-row window picks the second stripe */
    enum { W = 120, H = 30 };
    static uint8_t on[W * H], off[W * H], two[W * H];
    racs_peak_synth_config s = racs_peak_synth_config_default();
    s.width = W; s.height = H; s.centre = 40.25; s.sigma = 1.5; s.amplitude = 90; s.background = 5;
    ck_assert_int_eq(racs_peak_synth_frame(&s, on, W, NULL, 0), RACS_OK);
    memset(off, 5, sizeof off);
    for (int y = 0; y < H; y++)
        for (int x = 80; x < 90; x++) { on[y * W + x] = 200; off[y * W + x] = 200; }
    racs_peak *pk = make(RACS_PEAK_COG, RACS_PEAK_ROWS);
    racs_peak_result r[H];
    racs_peak_frame f = racs_peak_frame_make(on, W, H, W, 8);
    ck_assert_int_eq(racs_peak_find(pk, &f, r, H), H);
    ck_assert(r[3].pos > 79.0f); /* the structure wins without background */
    f.background = off; f.bg_width = W; f.bg_height = H; f.bg_stride = W;
    ck_assert_int_eq(racs_peak_find(pk, &f, r, H), H);
    for (int y = 0; y < H; y++) ck_assert(fabsf(r[y].pos - 40.25f) < 0.05f);
    f.roi_x = 20; f.roi_y = 10; f.roi_w = 50; f.roi_h = 5;
    ck_assert_int_eq(racs_peak_find(pk, &f, r, H), 5);
    ck_assert(fabsf(r[0].pos - 40.25f) < 0.05f); /* image coordinates, not ROI ones */
    /* two stripes, windows around the second */
    s.centre = 20.5;
    ck_assert_int_eq(racs_peak_synth_frame(&s, two, W, NULL, 0), RACS_OK);
    s.centre = 70.75; s.amplitude = 60;
    static uint8_t b2[W * H];
    ck_assert_int_eq(racs_peak_synth_frame(&s, b2, W, NULL, 0), RACS_OK);
    for (int i = 0; i < W * H; i++) two[i] = (uint8_t)(two[i] > b2[i] ? two[i] : b2[i]);
    racs_peak_frame g = racs_peak_frame_make(two, W, H, W, 8);
    int32_t lo[H], hi[H];
    for (int y = 0; y < H; y++) { lo[y] = 60; hi[y] = 80; }
    g.window_lo = lo; g.window_hi = hi;
    ck_assert_int_eq(racs_peak_find(pk, &g, r, H), H);
    for (int y = 0; y < H; y++) {
        ck_assert(fabsf(r[y].pos - 70.75f) < 0.05f);
        ck_assert_int_eq(r[y].count, 1);
    }
    lo[4] = 100; hi[4] = 90;  /* empty window: nothing found */
    ck_assert_int_eq(racs_peak_find(pk, &g, r, H), H);
    ck_assert_uint_eq(r[4].flags, RACS_PEAK_FLAG_NONE);
    racs_peak_destroy(pk);
}
END_TEST

START_TEST(test_multi_peak_policy_and_flags)
{
    float line[100];
    float b[100];
    racs_peak_synth_profile(30.3, 1.5, 120, 0, line, 100);   /* weaker, first */
    racs_peak_synth_profile(70.6, 1.5, 200, 0, b, 100);      /* stronger, last */
    for (int i = 0; i < 100; i++) line[i] += b[i];
    const int pol[3] = {RACS_PEAK_STRONGEST, RACS_PEAK_FIRST, RACS_PEAK_LAST};
    const float want[3] = {70.6f, 30.3f, 70.6f};
    for (int k = 0; k < 3; k++) {
        racs_peak_config c = racs_peak_config_default();
        c.policy = pol[k];
        racs_peak *pk = make_cfg(c);
        racs_peak_result r;
        ck_assert_int_eq(racs_peak_find_line(pk, line, 100, &r), RACS_OK);
        ck_assert_int_eq(r.count, 2);
        ck_assert(r.flags & RACS_PEAK_FLAG_MULTI);
        ck_assert_msg(fabsf(r.pos - want[k]) < 0.05f, "policy %d: %.3f", k, r.pos);
        racs_peak_destroy(pk);
    }
    racs_peak_config ca = racs_peak_config_default();
    ca.detector = RACS_PEAK_COG;
    ca.noise_k = 0; /* absolute threshold 20 */
    ca.threshold = 20;
    racs_peak *pk = make_cfg(ca);
    racs_peak_result r;
    float flat[50];
    for (int i = 0; i < 50; i++) flat[i] = 5.0f;
    ck_assert_int_eq(racs_peak_find_line(pk, flat, 50, &r), RACS_OK);
    ck_assert_uint_eq(r.flags, RACS_PEAK_FLAG_NONE);
    ck_assert_int_eq(r.count, 0);
    ck_assert(isnan(r.pos)); /* the one "no peak" sentinel, as in triangulation and grids */
    flat[20] = 30.0f; /* above threshold 20, below 2x: low contrast */
    ck_assert_int_eq(racs_peak_find_line(pk, flat, 50, &r), RACS_OK);
    ck_assert_uint_eq(r.flags, RACS_PEAK_FLAG_LOW_CONTRAST);
    /* nearby runs closer than min_gap are one peak */
    float gap[40] = {0};
    gap[10] = 100; gap[11] = 100; gap[13] = 90; gap[14] = 80;
    ck_assert_int_eq(racs_peak_find_line(pk, gap, 40, &r), RACS_OK);
    ck_assert_int_eq(r.count, 1);
    racs_peak_config c0 = racs_peak_config_default();
    c0.min_gap = 0; /* no merging: one sample below threshold separates, adjacent ones do not */
    racs_peak *pk0 = make_cfg(c0);
    ck_assert_int_eq(racs_peak_find_line(pk0, gap, 40, &r), RACS_OK);
    ck_assert_int_eq(r.count, 2);
    racs_peak_destroy(pk0);
    c0.min_gap = 256;
    ck_assert_int_eq(racs_peak_create(&c0, &pk0), RACS_EINVAL);
    float nan_line[4] = {1, NAN, 2, 3};
    ck_assert_int_eq(racs_peak_find_line(pk, nan_line, 4, &r), RACS_ENONFINITE);
    racs_peak_destroy(pk);
}
END_TEST

START_TEST(test_saturated_stripe)
{
    /* a beam clipped at 255 over several pixels: flagged, and the saturation
     * detector finds its centre from the flanks */
    enum { W = 101, H = 64 };
    static uint8_t img[W * H];
    double truth[W];
    racs_peak_synth_config s = sweep_cfg(2.0, 0.0, 1);
    s.amplitude = 600;
    ck_assert_int_eq(racs_peak_synth_frame(&s, img, W, truth, W), RACS_OK);
    racs_peak *sat = make(RACS_PEAK_SATURATION, RACS_PEAK_COLS);
    racs_peak *g3 = make(RACS_PEAK_GAUSS3, RACS_PEAK_COLS);
    racs_peak_result r[W], q[W];
    racs_peak_frame f = racs_peak_frame_make(img, W, H, W, 8);
    ck_assert_int_eq(racs_peak_find(sat, &f, r, W), W);
    ck_assert_int_eq(racs_peak_find(g3, &f, q, W), W);
    double worst_sat = 0, worst_g3 = 0;
    for (int p = 0; p < W; p++) {
        ck_assert(r[p].flags & RACS_PEAK_FLAG_SATURATED);
        worst_sat = fmax(worst_sat, fabs(r[p].pos - truth[p]));
        worst_g3 = fmax(worst_g3, fabs(q[p].pos - truth[p]));
    }
    ck_assert_msg(worst_sat < 0.05, "saturation detector %.4f", worst_sat);
    ck_assert_msg(worst_g3 > 0.2, "3-point on a plateau should be off, %.4f", worst_g3);
    racs_peak_destroy(sat);
    racs_peak_destroy(g3);
}
END_TEST

START_TEST(test_bad_input)
{
    racs_peak *pk = NULL;
    racs_peak_config c = racs_peak_config_default();
    ck_assert_int_eq(racs_peak_create(NULL, &pk), RACS_EINVAL);
    ck_assert_int_eq(racs_peak_create(&c, NULL), RACS_EINVAL);
    c.detector = 99;
    ck_assert_int_eq(racs_peak_create(&c, &pk), RACS_EINVAL);
    c = racs_peak_config_default(); c.half_window = 1;
    ck_assert_int_eq(racs_peak_create(&c, &pk), RACS_EINVAL);
    c = racs_peak_config_default(); c.threshold = NAN;
    ck_assert_int_eq(racs_peak_create(&c, &pk), RACS_EINVAL);
    c = racs_peak_config_default(); c.fir_sigma = 9;
    ck_assert_int_eq(racs_peak_create(&c, &pk), RACS_EINVAL);
    ck_assert_ptr_null(pk);
    racs_peak_destroy(NULL);

    pk = make(RACS_PEAK_COG, RACS_PEAK_ROWS);
    static uint8_t img[16 * 8], bg[16 * 9];
    racs_peak_result out[8], before[8];
    memset(out, 0x5A, sizeof out);
    memcpy(before, out, sizeof out);
    racs_peak_frame f = racs_peak_frame_make(img, 16, 8, 16, 8);
    ck_assert_int_eq(racs_peak_find(NULL, &f, out, 8), RACS_EINVAL);
    ck_assert_int_eq(racs_peak_find(pk, NULL, out, 8), RACS_EINVAL);
    ck_assert_int_eq(racs_peak_find(pk, &f, NULL, 8), RACS_EINVAL);
    ck_assert_int_eq(racs_peak_find(pk, &f, out, 7), RACS_ENOSPACE);
    racs_peak_frame b = f; b.data = NULL;
    ck_assert_int_eq(racs_peak_find(pk, &b, out, 8), RACS_EINVAL);
    b = f; b.width = 0;
    ck_assert_int_eq(racs_peak_find(pk, &b, out, 8), RACS_EINVAL);
    b = f; b.height = -3;
    ck_assert_int_eq(racs_peak_find(pk, &b, out, 8), RACS_EINVAL);
    b = f; b.bits = 7;
    ck_assert_int_eq(racs_peak_find(pk, &b, out, 8), RACS_ENOTSUP);
    b = f; b.bits = 17;
    ck_assert_int_eq(racs_peak_find(pk, &b, out, 8), RACS_ENOTSUP);
    b = f; b.channels = 5;
    ck_assert_int_eq(racs_peak_find(pk, &b, out, 8), RACS_ENOTSUP);
    b = f; b.channels = -1;
    ck_assert_int_eq(racs_peak_find(pk, &b, out, 8), RACS_ENOTSUP);
    b = f; b.channels = 3; b.stride = 48; /* colour with all weights 0: which channel is the laser? */
    ck_assert_int_eq(racs_peak_find(pk, &b, out, 8), RACS_EINVAL);
    b = f; b.stride = 15;
    ck_assert_int_eq(racs_peak_find(pk, &b, out, 8), RACS_ESIZE);
    b = f; b.bits = 16; /* 16 bytes/row is too small for 16 uint16 pixels */
    ck_assert_int_eq(racs_peak_find(pk, &b, out, 8), RACS_ESIZE);
    b = f; b.roi_x = 10; b.roi_w = 7; b.roi_h = 8;
    ck_assert_int_eq(racs_peak_find(pk, &b, out, 8), RACS_ERANGE);
    b = f; b.roi_y = -1; b.roi_w = 4; b.roi_h = 4;
    ck_assert_int_eq(racs_peak_find(pk, &b, out, 8), RACS_ERANGE);
    b = f; b.roi_w = 4; b.roi_h = 0; b.roi_x = 1;
    ck_assert_int_eq(racs_peak_find(pk, &b, out, 8), RACS_ERANGE);
    b = f; b.background = bg; b.bg_width = 16; b.bg_height = 9; b.bg_stride = 16;
    ck_assert_int_eq(racs_peak_find(pk, &b, out, 8), RACS_ESIZE);
    b.bg_height = 8; b.bg_stride = 8;
    ck_assert_int_eq(racs_peak_find(pk, &b, out, 8), RACS_ESIZE);
    int32_t lo[8] = {0};
    b = f; b.window_lo = lo;
    ck_assert_int_eq(racs_peak_find(pk, &b, out, 8), RACS_EINVAL);
    ck_assert_int_eq(memcmp(out, before, sizeof out), 0); /* nothing written */
    float line[4] = {0};
    racs_peak_result r;
    ck_assert_int_eq(racs_peak_find_line(pk, line, 0, &r), RACS_EINVAL);
    ck_assert_int_eq(racs_peak_find_line(pk, NULL, 4, &r), RACS_EINVAL);
    racs_peak_destroy(pk);
    c = racs_peak_config_default(); c.max_length = 8;
    pk = make_cfg(c);
    ck_assert_int_eq(racs_peak_find(pk, &f, out, 8), RACS_ESIZE); /* rows of 16 > 8 */
    racs_peak_destroy(pk);
    ck_assert_str_eq(racs_peak_detector_name(RACS_PEAK_FIR), "fir");
    ck_assert_str_eq(racs_peak_detector_name(-1), "unknown");
}
END_TEST

START_TEST(test_synth_is_deterministic_and_checked)
{
    enum { W = 64, H = 48 };
    static uint8_t a[W * H], b[W * H];
    racs_peak_synth_config s = racs_peak_synth_config_default();
    s.width = W; s.height = H; s.centre = 30; s.noise = 3; s.electrons_per_dn = 4; s.speckle = 0.2;
    s.wave_amp = 2; s.wave_period = 16; s.seed = 42;
    double t[H];
    ck_assert_int_eq(racs_peak_synth_frame(&s, a, W, t, H), RACS_OK);
    ck_assert_int_eq(racs_peak_synth_frame(&s, b, W, NULL, 0), RACS_OK);
    ck_assert_int_eq(memcmp(a, b, sizeof a), 0);
    ck_assert(fabs(t[4] - (30 + 2 * sin(2 * 3.14159265358979 * 4 / 16))) < 1e-12);
    s.seed = 43;
    ck_assert_int_eq(racs_peak_synth_frame(&s, b, W, NULL, 0), RACS_OK);
    ck_assert_int_ne(memcmp(a, b, sizeof a), 0);
    /* saturation clips, 12-bit keeps the amplitude */
    s = racs_peak_synth_config_default();
    s.width = W; s.height = H; s.centre = 30; s.amplitude = 1000; s.saturation = 150;
    ck_assert_int_eq(racs_peak_synth_frame(&s, a, W, NULL, 0), RACS_OK);
    int mx = 0;
    for (int i = 0; i < W * H; i++) mx = a[i] > mx ? a[i] : mx;
    ck_assert_int_eq(mx, 150);
    static uint16_t w16[W * H];
    s.saturation = 0; s.bits = 12;
    ck_assert_int_eq(racs_peak_synth_frame(&s, w16, W * 2, NULL, 0), RACS_OK);
    mx = 0;
    for (int i = 0; i < W * H; i++) mx = w16[i] > mx ? w16[i] : mx;
    ck_assert(mx > 900 && mx <= 1010);
    /* bad input */
    ck_assert_int_eq(racs_peak_synth_frame(NULL, a, W, NULL, 0), RACS_EINVAL);
    ck_assert_int_eq(racs_peak_synth_frame(&s, NULL, W, NULL, 0), RACS_EINVAL);
    ck_assert_int_eq(racs_peak_synth_frame(&s, w16, W, NULL, 0), RACS_ESIZE);
    ck_assert_int_eq(racs_peak_synth_frame(&s, w16, W * 2, t, H - 1), RACS_ENOSPACE);
    s.sigma = 0;
    ck_assert_int_eq(racs_peak_synth_frame(&s, w16, W * 2, NULL, 0), RACS_EINVAL);
    s.sigma = NAN;
    ck_assert_int_eq(racs_peak_synth_frame(&s, w16, W * 2, NULL, 0), RACS_ENONFINITE);
    float p[8];
    ck_assert_int_eq(racs_peak_synth_profile(3, 1, 100, 0, p, 0), RACS_EINVAL);
    ck_assert_int_eq(racs_peak_synth_profile(3, 1, 100, 0, p, 8), RACS_OK);
    ck_assert(p[3] > p[2] && p[3] > p[4] && fabsf(p[2] - p[4]) < 1e-3f);
}
END_TEST

/* Found by fuzz/targets/fuzz_peak.c: a flat zero profile at threshold 0 is a
 * peak of height 0 whose half-maximum flank interpolation was 0/0, so the
 * width was NaN (and FIR's sigma, derived from it, an invalid cast). Every
 * detector must give finite results, on a line and on a whole frame. */
START_TEST(test_flat_zero_profile_at_threshold_zero)
{
    for (int det = 0; det < RACS_PEAK_DETECTOR_COUNT; det++) {
        racs_peak_config cfg = racs_peak_config_default();
        cfg.detector = det;
        cfg.noise_k = 0.0f;
        cfg.threshold = 0.0f;
        racs_peak *pk;
        ck_assert_int_eq(racs_peak_create(&cfg, &pk), RACS_OK);
        float line[10] = {0};
        racs_peak_result r;
        ck_assert_int_eq(racs_peak_find_line(pk, line, 10, &r), RACS_OK);
        ck_assert_msg(isfinite(r.pos) && isfinite(r.width) && isfinite(r.peak), "detector %d", det);
        ck_assert(r.width > 0.0f && r.pos >= 0.0f && r.pos <= 9.0f);
        uint8_t img[4 * 12] = {0};
        racs_peak_result out[4];
        racs_peak_frame fr = racs_peak_frame_make(img, 12, 4, 12, 8);
        ck_assert_int_eq(racs_peak_find(pk, &fr, out, 4), 4);
        for (int i = 0; i < 4; i++)
            ck_assert_msg(isfinite(out[i].pos) && isfinite(out[i].width), "detector %d row %d", det, i);
        racs_peak_destroy(pk);
    }
}
END_TEST

int main(void)
{
    Suite *s = suite_create("peak");
    TCase *tc = tcase_create("core");
    tcase_set_timeout(tc, 60);
    tcase_add_test(tc, test_noise_free_accuracy_per_detector);
    tcase_add_test(tc, test_noisy_accuracy_near_crlb);
    tcase_add_test(tc, test_fixed_point_agrees_with_float);
    tcase_add_test(tc, test_rows_cols_8_16_bit_and_stride_agree);
    tcase_add_test(tc, test_fast_path_equals_generic_path);
    tcase_add_test(tc, test_fast_paths_equal_the_generic_path);
    tcase_add_test(tc, test_column_path_equals_the_generic_path_on_odd_frames);
    tcase_add_test(tc, test_lanes_on_exact_half_level_samples);
    tcase_add_test(tc, test_column_sweep_tall_frame_ties);
    tcase_add_test(tc, test_background_roi_and_window);
    tcase_add_test(tc, test_multi_peak_policy_and_flags);
    tcase_add_test(tc, test_saturated_stripe);
    tcase_add_test(tc, test_bad_input);
    tcase_add_test(tc, test_synth_is_deterministic_and_checked);
    tcase_add_test(tc, test_flat_zero_profile_at_threshold_zero);
    suite_add_tcase(s, tc);
    return racs_test_run(s);
}
