/* racs/peak.h with its defaults on what real cameras give: a pedestal and
 * 12-bit noise (noise-relative threshold), a background slope (the fit), a
 * wide beam clipped at 3x full scale, a camera clipping below full scale,
 * interleaved RGB/BGR frames, and the level the last frame used. Every
 * figure is deterministic (fixed seeds); the bounds sit between what the
 * right code gives and what the wrong one did (stated per assertion). */
#include "racs_test.h"
#include "racs/racs.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

enum { W = 101, L = 112 };

/* rms and worst error of results not flagged SUSPECT/EDGE over `frames`
 * sweeps (one stripe per column, centres over one pixel), the fraction flagged. */
typedef struct sweep { double rms, worst, flagged; long missing; } sweep;

static sweep run(racs_peak_config c, racs_peak_synth_config s, int frames, double slope)
{
    static uint16_t img[W * L];
    static uint8_t img8[W * L];
    double truth[W];
    racs_peak_result res[W];
    const int wide = s.bits > 8;
    const size_t stride = wide ? W * 2 : W;
    c.axis = RACS_PEAK_COLS;
    racs_peak *pk = NULL;
    ck_assert_int_eq(racs_peak_create(&c, &pk), RACS_OK);
    const double F = (double)((1L << s.bits) - 1);
    sweep o = {0, 0, 0, 0};
    long n = 0, flagged = 0;
    for (int f = 0; f < frames; f++) {
        s.width = W; s.height = L; s.axis = RACS_PEAK_COLS; s.slope = 0.01;
        s.centre = L / 2 - 0.5 + 0.37 * f; s.seed = 500 + (uint64_t)f;
        void *buf = wide ? (void *)img : (void *)img8;
        ck_assert_int_eq(racs_peak_synth_frame(&s, buf, stride, truth, W), RACS_OK);
        for (int y = 0; y < L; y++)
            for (int x = 0; x < W; x++) {
                int i = y * W + x;
                double v = (wide ? img[i] : img8[i]) + floor(slope * (y - L / 2.0) + 0.5);
                v = v < 0 ? 0 : (v > F ? F : v);
                if (wide) img[i] = (uint16_t)v; else img8[i] = (uint8_t)v;
            }
        racs_peak_frame fr = racs_peak_frame_make(buf, W, L, stride, s.bits);
        ck_assert_int_eq(racs_peak_find(pk, &fr, res, W), W);
        for (int p = 0; p < W; p++) {
            if (res[p].flags & RACS_PEAK_FLAG_NONE) { o.missing++; ck_assert(isnan(res[p].pos)); continue; }
            ck_assert(isfinite(res[p].pos));
            if (res[p].flags & (RACS_PEAK_FLAG_SUSPECT | RACS_PEAK_FLAG_EDGE)) { flagged++; continue; }
            double e = res[p].pos - truth[p];
            o.rms += e * e;
            if (fabs(e) > o.worst) o.worst = fabs(e);
            n++;
        }
    }
    o.rms = n ? sqrt(o.rms / n) : NAN;
    o.flagged = (double)flagged / (double)(n + flagged);
    racs_peak_destroy(pk);
    return o;
}

static racs_peak_synth_config beam(int bits, double sigma, double amp_fs, double noise_fs, double pedestal_fs)
{
    racs_peak_synth_config s = racs_peak_synth_config_default();
    const double F = (double)((1L << bits) - 1);
    s.bits = bits; s.sigma = sigma; s.amplitude = amp_fs * F; s.noise = noise_fs * F;
    s.background = pedestal_fs * F;
    return s;
}

START_TEST(test_default_on_12_bit_with_pedestal)
{
    /* 12-bit, A = 0.45 F on a 0.1 F pedestal, noise A/50: the old absolute
     * 20 DN threshold sat inside this noise (MULTI on every profile, rms
     * 1.3-1.8x the bound). Now: no MULTI, every beam found, rms near the
     * pixel-integrated bound (0.031 px at sigma 2: 1.02x in bench-peak). */
    racs_peak_config c = racs_peak_config_default();
    racs_peak_synth_config s = beam(12, 2.0, 0.45, 0.45 / 50, 0.1);
    static uint16_t img[W * L];
    racs_peak_result res[W];
    s.width = W; s.height = L; s.axis = RACS_PEAK_COLS; s.centre = 50; s.seed = 3;
    ck_assert_int_eq(racs_peak_synth_frame(&s, img, W * 2, NULL, 0), RACS_OK);
    c.axis = RACS_PEAK_COLS;
    racs_peak *pk = NULL;
    ck_assert_int_eq(racs_peak_create(&c, &pk), RACS_OK);
    float base, noise, thr;
    ck_assert_int_eq(racs_peak_last_level(pk, &base, &noise, &thr), RACS_ESTATE);
    racs_peak_frame fr = racs_peak_frame_make(img, W, L, W * 2, 12);
    ck_assert_int_eq(racs_peak_find(pk, &fr, res, W), W);
    ck_assert_int_eq(racs_peak_last_level(pk, &base, &noise, &thr), RACS_OK);
    /* pedestal 409.5 DN, noise 36.9 DN (8 rows x 128 pairs: +-15 % bounds) */
    ck_assert_msg(fabsf(base - 409.5f) < 10.0f && noise > 31.0f && noise < 43.0f, "level %g %g", base, noise);
    ck_assert_msg(fabsf(thr - ceilf(base + 6.0f * noise)) < 1.0f, "threshold %g", thr);
    for (int p = 0; p < W; p++) ck_assert_uint_eq(res[p].flags & (RACS_PEAK_FLAG_MULTI | RACS_PEAK_FLAG_NONE), 0);
    racs_peak_destroy(pk);
    sweep o = run(c, s, 6, 0.0);
    ck_assert_int_eq(o.missing, 0);
    ck_assert_msg(o.rms < 0.036, "rms %.4f px (bound 0.031)", o.rms);
}
END_TEST

START_TEST(test_gradient_needs_the_fit)
{
    /* a background slope of 1 DN/px under an 8-bit sigma-4 beam of 115 DN:
     * FIR's symmetric window is shifted ~0.4 px (10x the bound in
     * bench-peak); the fit's slope term takes it out, and AUTO (the default)
     * switches to it */
    racs_peak_synth_config s = beam(8, 4.0, 0.45, 0.45 / 50, 0.3);
    racs_peak_config c = racs_peak_config_default();
    c.detector = RACS_PEAK_FIR;
    sweep fir = run(c, s, 4, 1.02);
    c.detector = RACS_PEAK_GAUSSFIT;
    sweep fit = run(c, s, 4, 1.02);
    c = racs_peak_config_default();
    sweep dflt = run(c, s, 4, 1.02);
    ck_assert_msg(fir.rms > 0.2, "fir %.4f: the slope should shift it", fir.rms);
    ck_assert_msg(fit.rms < 0.05 && dflt.rms < 0.05, "fit %.4f default %.4f (bound 0.043)", fit.rms, dflt.rms);
}
END_TEST

START_TEST(test_weak_narrow_beam_on_a_slope_is_not_silently_off)
{
    /* sigma 0.7, A = 0.45 F at peak/noise 10 on a 1 DN/px slope: the far end
     * of the slope rises to the threshold, and in a few profiles a noise
     * spike there beats the weak beam (40-50 px away). FIR alone takes it
     * unflagged; the default checks such a weak peak among others with the
     * fit, whose height says noise (SUSPECT) */
    const double F = 255.0, sn = 0.45 * F / 10.0;
    racs_peak_synth_config s = beam(8, 0.7, 0.45, sn / F, (0.04 * F + 4.0 * sn + 1.02 * L / 2.0) / F);
    racs_peak_config c = racs_peak_config_default();
    c.detector = RACS_PEAK_FIR;
    sweep fir = run(c, s, 24, 1.02);
    c = racs_peak_config_default();
    sweep dflt = run(c, s, 24, 1.02);
    ck_assert_msg(fir.worst > 10.0, "fir worst %.2f px: the noise spikes should win somewhere", fir.worst);
    ck_assert_msg(dflt.worst < 1.0, "default worst unflagged error %.2f px", dflt.worst);
    ck_assert_msg(dflt.flagged < 0.05, "default flagged %.3f: the beam itself must stay unflagged", dflt.flagged);
}
END_TEST

START_TEST(test_clipped_wide_beam_is_not_silently_off)
{
    /* A = 3x full scale, sigma 6: the plateau (18 px) and its flanks exceed
     * the old 12-sample window, which left CoG 2.9 px off with only
     * SATURATED set. Now the windows follow the measured width and the
     * default fits the flanks: within 0.05 px (0.01 px bias in bench-peak). */
    racs_peak_synth_config s = beam(8, 6.0, 3.0, 1.0 / 50, 0.04);
    sweep d = run(racs_peak_config_default(), s, 4, 0.0);
    ck_assert_int_eq(d.missing, 0);
    ck_assert_msg(d.worst < 0.25 && d.rms < 0.07, "default rms %.4f worst %.4f", d.rms, d.worst);
    racs_peak_config c = racs_peak_config_default();
    c.detector = RACS_PEAK_COG;
    sweep cog = run(c, s, 4, 0.0);
    ck_assert_msg(cog.rms < 0.1, "cog rms %.4f", cog.rms);
    /* the half window capped below the beam: SUSPECT, not silently off */
    c.half_window = 6;
    sweep cut = run(c, s, 1, 0.0);
    ck_assert_msg(cut.flagged > 0.99, "flagged %.3f", cut.flagged);
}
END_TEST

START_TEST(test_camera_clipping_below_full_scale_is_seen)
{
    /* an 8-bit camera that clips at 180: the flat top counts as clipped
     * without being told the level (SATURATED), and the default fits the
     * flanks: within 0.05 px */
    racs_peak_synth_config s = beam(8, 3.0, 1.5, 1.0 / 255, 0.04);
    s.saturation = 180;
    static uint8_t img[W * L];
    double truth[W];
    racs_peak_result res[W];
    s.width = W; s.height = L; s.axis = RACS_PEAK_COLS; s.centre = 50.2; s.slope = 0.01; s.seed = 9;
    ck_assert_int_eq(racs_peak_synth_frame(&s, img, W, truth, W), RACS_OK);
    racs_peak_config c = racs_peak_config_default();
    c.axis = RACS_PEAK_COLS;
    racs_peak *pk = NULL;
    ck_assert_int_eq(racs_peak_create(&c, &pk), RACS_OK);
    racs_peak_frame fr = racs_peak_frame_make(img, W, L, W, 8);
    ck_assert_int_eq(racs_peak_find(pk, &fr, res, W), W);
    for (int p = 0; p < W; p++) {
        ck_assert_uint_ne(res[p].flags & RACS_PEAK_FLAG_SATURATED, 0);
        ck_assert_msg(fabs(res[p].pos - truth[p]) < 0.05, "p %d: %.3f vs %.3f", p, res[p].pos, truth[p]);
    }
    racs_peak_destroy(pk);
}
END_TEST

START_TEST(test_rgb_and_bgr_frames_in_place)
{
    /* the laser in one channel of an interleaved frame, a grey scene in all:
     * weights pick it (and a colour difference removes the scene); 16-bit
     * colour too. Results equal the grey frame of the same values. */
    enum { GW = 90, GH = 20 };
    static uint8_t grey[GW * GH], rgb[GW * GH * 3], bgr[GW * GH * 3];
    static uint16_t rgb16[GW * GH * 3], grey16[GW * GH];
    double truth[GH];
    racs_peak_synth_config s = racs_peak_synth_config_default();
    s.width = GW; s.height = GH; s.centre = 40.3; s.slope = 0.2; s.sigma = 1.8; s.noise = 1.5; s.background = 0;
    ck_assert_int_eq(racs_peak_synth_frame(&s, grey, GW, truth, GH), RACS_OK);
    for (int i = 0; i < GW * GH; i++) {
        uint8_t scene = (uint8_t)(20 + (i % GW) / 3);
        int r = grey[i] + scene;
        rgb[3 * i] = (uint8_t)(r > 255 ? 255 : r); rgb[3 * i + 1] = scene; rgb[3 * i + 2] = scene;
        bgr[3 * i] = scene; bgr[3 * i + 1] = scene; bgr[3 * i + 2] = rgb[3 * i];
        for (int k = 0; k < 3; k++) rgb16[3 * i + k] = (uint16_t)(rgb[3 * i + k] * 16);
        grey16[i] = (uint16_t)((rgb[3 * i] - scene) * 16);
    }
    racs_peak_config c = racs_peak_config_default();
    c.weights[0] = 1; c.weights[1] = -1; /* red laser minus the grey scene */
    racs_peak *pk = NULL;
    ck_assert_int_eq(racs_peak_create(&c, &pk), RACS_OK);
    racs_peak_result a[GH], b[GH], g[GH];
    racs_peak_frame f = racs_peak_frame_make(rgb, GW, GH, GW * 3, 8);
    f.channels = 3;
    ck_assert_int_eq(racs_peak_find(pk, &f, a, GH), GH);
    f.stride = GW * 3 - 1;
    ck_assert_int_eq(racs_peak_find(pk, &f, a, GH), RACS_ESIZE); /* stride for one channel too few */
    racs_peak_destroy(pk);
    c.weights[0] = 0; c.weights[1] = -1; c.weights[2] = 1; /* the same in BGR order */
    ck_assert_int_eq(racs_peak_create(&c, &pk), RACS_OK);
    racs_peak_frame fb = racs_peak_frame_make(bgr, GW, GH, GW * 3, 8);
    fb.channels = 3;
    ck_assert_int_eq(racs_peak_find(pk, &fb, b, GH), GH);
    racs_peak_destroy(pk);
    c.weights[0] = 1; c.weights[1] = -1; c.weights[2] = 0;
    ck_assert_int_eq(racs_peak_create(&c, &pk), RACS_OK);
    racs_peak_frame f16 = racs_peak_frame_make(rgb16, GW, GH, GW * 6, 12);
    f16.channels = 3;
    racs_peak_result c16[GH], g16[GH];
    ck_assert_int_eq(racs_peak_find(pk, &f16, c16, GH), GH);
    racs_peak_frame fg16 = racs_peak_frame_make(grey16, GW, GH, GW * 2, 12);
    ck_assert_int_eq(racs_peak_find(pk, &fg16, g16, GH), GH);
    racs_peak_frame fg = racs_peak_frame_make(grey, GW, GH, GW, 8);
    ck_assert_int_eq(racs_peak_find(pk, &fg, g, GH), GH);
    for (int y = 0; y < GH; y++) {
        ck_assert_msg(fabs(a[y].pos - truth[y]) < 0.06, "rgb row %d: %.3f vs %.3f", y, a[y].pos, truth[y]);
        ck_assert_msg(fabsf(a[y].pos - b[y].pos) < 1e-4f, "bgr row %d", y);
        ck_assert_msg(fabsf(c16[y].pos - g16[y].pos) < 1e-4f, "16-bit colour row %d: %.4f vs %.4f", y, c16[y].pos, g16[y].pos);
        ck_assert(fabs(g[y].pos - truth[y]) < 0.06);
    }
    /* a background of another size, or a colour frame without weights */
    f.stride = GW * 3;
    f.background = rgb; f.bg_width = GW; f.bg_height = GH - 1; f.bg_stride = GW * 3;
    ck_assert_int_eq(racs_peak_find(pk, &f, a, GH), RACS_ESIZE);
    f.bg_height = GH; f.bg_stride = GW; /* a grey background under a colour frame */
    ck_assert_int_eq(racs_peak_find(pk, &f, a, GH), RACS_ESIZE);
    racs_peak_destroy(pk);
    c = racs_peak_config_default();
    ck_assert_int_eq(racs_peak_create(&c, &pk), RACS_OK);
    f.background = NULL;
    ck_assert_int_eq(racs_peak_find(pk, &f, a, GH), RACS_EINVAL);
    racs_peak_destroy(pk);
}
END_TEST

int main(void)
{
    Suite *s = suite_create("peak_defaults");
    TCase *tc = tcase_create("core");
    tcase_set_timeout(tc, 60);
    tcase_add_test(tc, test_default_on_12_bit_with_pedestal);
    tcase_add_test(tc, test_gradient_needs_the_fit);
    tcase_add_test(tc, test_weak_narrow_beam_on_a_slope_is_not_silently_off);
    tcase_add_test(tc, test_clipped_wide_beam_is_not_silently_off);
    tcase_add_test(tc, test_camera_clipping_below_full_scale_is_seen);
    tcase_add_test(tc, test_rgb_and_bgr_frames_in_place);
    suite_add_tcase(s, tc);
    return racs_test_run(s);
}
