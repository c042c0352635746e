/* Stripe detectors (racs/peak.h) on random images, strides, bit depths,
 * channel counts and colour weights, backgrounds, ROIs, windows, absolute
 * and noise-relative thresholds: never a crash or an out-of-bounds read
 * (ASan sees the exact image buffer); a result marked found has a finite
 * position inside its profile, one marked NONE has pos NaN. The fixed-point detector (racs/peak_fixed.h) gets the same
 * profiles. */
#include "racs/peak.h"
#include "racs/peak_fixed.h"

#include "fuzz_input.h"

#include <math.h>
#include <stdlib.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fuzz_input in = {data, size};
    racs_peak_config cfg = racs_peak_config_default();
    cfg.detector = fuzz_range(&in, 0, RACS_PEAK_DETECTOR_COUNT - 1);
    cfg.axis = fuzz_range(&in, 0, 1);
    cfg.policy = fuzz_range(&in, 0, 2);
    cfg.threshold = (float)fuzz_range(&in, 0, 300);
    cfg.saturation = (float)fuzz_range(&in, 0, 4) * 64.0f;
    cfg.half_window = fuzz_range(&in, 1, 66);          /* 1 and 65, 66 are invalid */
    cfg.fir_sigma = (float)fuzz_range(&in, 0, 14) * 0.5f;
    cfg.min_gap = fuzz_range(&in, 0, 8);
    cfg.count_peaks = fuzz_range(&in, 0, 1);
    cfg.max_length = fuzz_range(&in, 1, 140);
    cfg.noise_k = (float)fuzz_range(&in, 0, 12) * 0.5f;
    for (int k = 0; k < RACS_PEAK_MAX_CHANNELS; k++) cfg.weights[k] = (float)fuzz_range(&in, -2, 2) * 0.5f;
    int bits = fuzz_range(&in, 7, 17);                 /* 7 and 17 are invalid */
    int channels = fuzz_range(&in, 0, 5);              /* 5 is invalid; 0 means 1 */
    int w = fuzz_range(&in, 0, 130), h = fuzz_range(&in, 0, 130); /* >= 2 x 26 + 1: the AVX2 lanes */
    size_t bpp = (size_t)(bits > 8 ? 2 : 1) * (size_t)(channels > 1 && channels <= 4 ? channels : 1);
    size_t stride = (size_t)w * bpp + (size_t)fuzz_range(&in, 0, 5) - 1; /* may be one short */
    int use_bg = fuzz_range(&in, 0, 3) == 0;
    int use_roi = fuzz_range(&in, 0, 2) == 0;
    int roi[4] = {fuzz_range(&in, -2, 70), fuzz_range(&in, -2, 70), fuzz_range(&in, 0, 72),
                  fuzz_range(&in, 0, 72)};
    int use_win = fuzz_range(&in, 0, 3) == 0;

    racs_peak *pk = NULL;
    int rc = racs_peak_create(&cfg, &pk);
    if (rc != RACS_OK) {
        if (pk != NULL) abort();
        return 0;
    }
    /* The image is an exactly sized heap copy so ASan catches any overread. */
    size_t img_n = (w > 0 && h > 0 && stride + 1 > 0) ? stride * (size_t)(h - 1) + (size_t)w * bpp : 0;
    if (stride < (size_t)w * bpp) img_n = (size_t)w * bpp * (size_t)(h > 0 ? h : 0);
    uint8_t *img = malloc(img_n ? img_n : 1);
    for (size_t i = 0; i < img_n; i++) img[i] = in.n ? (uint8_t)fuzz_u8(&in) : (uint8_t)(i * 37u);
    uint8_t *bg = NULL;
    if (use_bg) {
        bg = malloc(img_n ? img_n : 1);
        for (size_t i = 0; i < img_n; i++) bg[i] = (uint8_t)(img[i] >> 2);
    }
    racs_peak_frame fr = racs_peak_frame_make(img, w, h, stride, bits);
    fr.channels = channels;
    if (bg) {
        fr.background = bg;
        fr.bg_width = w;
        fr.bg_height = h;
        fr.bg_stride = stride;
    }
    if (use_roi) {
        fr.roi_x = roi[0]; fr.roi_y = roi[1]; fr.roi_w = roi[2]; fr.roi_h = roi[3];
    }
    int nprof = cfg.axis == RACS_PEAK_ROWS ? (use_roi && roi[3] ? roi[3] : h) : (use_roi && roi[2] ? roi[2] : w);
    int plen = cfg.axis == RACS_PEAK_ROWS ? (use_roi && roi[2] ? roi[2] : w) : (use_roi && roi[3] ? roi[3] : h);
    int32_t *wlo = NULL, *whi = NULL;
    if (use_win && nprof > 0) {
        wlo = malloc(sizeof(int32_t) * (size_t)nprof);
        whi = malloc(sizeof(int32_t) * (size_t)nprof);
        for (int i = 0; i < nprof; i++) {
            wlo[i] = (int32_t)fuzz_range(&in, -3, 75);
            whi[i] = (int32_t)fuzz_range(&in, -3, 75);
        }
        fr.window_lo = wlo;
        fr.window_hi = whi;
    }
    int cap = nprof > 0 ? nprof : 1;
    racs_peak_result *out = malloc(sizeof *out * (size_t)cap);
    rc = racs_peak_find(pk, &fr, out, cap);
    if (rc > cap) abort();
    for (int i = 0; i < rc; i++) {
        const racs_peak_result *r = &out[i];
        if (!isfinite(r->peak) || !isfinite(r->width)) abort();
        if ((r->flags & RACS_PEAK_FLAG_NONE) ? !isnan(r->pos) : !isfinite(r->pos)) abort();
        if (!(r->flags & RACS_PEAK_FLAG_NONE)) {
            /* pos is an image coordinate along the profile: within the image (+-1 px of extrapolation) */
            int full = cfg.axis == RACS_PEAK_ROWS ? w : h;
            if (r->pos < -1.0f || r->pos > (float)full) abort();
        }
    }
    (void)plen;

    /* One profile through the float and fixed-point line paths. */
    int n = w > 0 ? w : 1;
    float *line = malloc(sizeof(float) * (size_t)n);
    uint16_t *line16 = malloc(sizeof(uint16_t) * (size_t)n);
    for (int i = 0; i < n; i++) {
        line[i] = i < (int)img_n ? (float)img[i] : 0.0f;
        line16[i] = (uint16_t)(i < (int)img_n ? img[i] * (bits > 8 ? 16u : 1u) : 0u);
    }
    racs_peak_result r1;
#ifdef FUZZ_DEBUG
    fprintf(stderr, "det %d hw %d fir_sigma %g thr %g sat %g gap %d count %d maxlen %d n %d\n", cfg.detector, cfg.half_window, cfg.fir_sigma, cfg.threshold, cfg.saturation, cfg.min_gap, cfg.count_peaks, cfg.max_length, n);
    for (int i = 0; i < n; i++) fprintf(stderr, "%g,", line[i]);
    fprintf(stderr, "\n");
#endif
    rc = racs_peak_find_line(pk, line, n, &r1);
    if (rc == RACS_OK && !(r1.flags & RACS_PEAK_FLAG_NONE) && !(r1.pos >= -1.0f && r1.pos <= (float)n)) abort();
    if (rc == RACS_OK && (r1.flags & RACS_PEAK_FLAG_NONE) && !isnan(r1.pos)) abort();
    float lb, ln, lt;
    if (racs_peak_last_level(pk, &lb, &ln, &lt) == RACS_OK && !(isfinite(lb) && isfinite(ln) && isfinite(lt))) abort();
    racs_peakfx_config fx = racs_peakfx_config_default();
    fx.method = (uint8_t)(cfg.detector & 1);
    fx.threshold = (uint16_t)cfg.threshold;
    fx.half_window = (uint8_t)(cfg.half_window);
    fx.saturation = (uint16_t)cfg.saturation;
    racs_peakfx_result rf;
    rc = racs_peakfx_find(line16, n, &fx, &rf);
    if (rc == RACS_OK && rf.pos_q6 != -1 && (rf.pos_q6 < -64 || rf.pos_q6 > 64 * n)) abort();

    free(line);
    free(line16);
    free(out);
    free(wlo);
    free(whi);
    free(bg);
    free(img);
    racs_peak_destroy(pk);
    return 0;
}
