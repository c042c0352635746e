/*
 * bench-peak: accuracy and throughput of the racs/peak.h detectors (issue 3).
 *
 * Accuracy: 8-bit frames from racs_peak_synth, one stripe per column whose
 * centre sweeps a whole pixel ([-0.5, 0.5] in steps of 0.01 px), beam peak
 * A = 200 DN on a 10 DN background that is subtracted with a laser-off frame;
 * noise-free (peak_to_noise 0) and with Gaussian noise A/50. Metrics rms_px,
 * max_bias_px (largest |mean error| at one offset) and crlb_px, the
 * Cramer-Rao bound (sigma_n/A) sqrt(2 sigma / sqrt(pi)).
 *
 * Throughput: a 2048x1088 8-bit frame, one stripe across (one peak per
 * column), one core; the same-run baseline reads every byte (a sum), and a
 * reference written like Horus/FabScan (blur + argmax + centre of mass).
 * Each figure is the fastest repetition (the machine is shared).
 */
#include "bench.h"
#include "reference.h"
#include "racs/peak.h"
#include "racs/peak_synth.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define ACC_W 101   /* profiles: offsets -0.5 .. 0.5 */
#define ACC_L 80    /* samples per profile */
#define AMP 200.0
#define BG 10.0

static double crlb(double sigma, double pnr)
{
    return pnr > 0 ? (1.0 / pnr) * sqrt(2.0 * sigma / sqrt(3.14159265358979323846)) : NAN;
}

static racs_peak *make(int detector, int axis, int count_peaks, float threshold)
{
    racs_peak_config c = racs_peak_config_default();
    c.detector = detector;
    c.axis = axis;
    c.count_peaks = count_peaks;
    c.threshold = threshold;
    racs_peak *pk = NULL;
    if (racs_peak_create(&c, &pk) < 0) {
        fprintf(stderr, "bench-peak: racs_peak_create failed\n");
        exit(1);
    }
    return pk;
}

/* detector -1: the reference. */
static void accuracy(racs_bench *b, int detector, double sigma, double pnr, int frames)
{
    static uint8_t img[ACC_W * ACC_L], bgimg[ACC_W * ACC_L];
    double truth[ACC_W], sum_err[ACC_W];
    float refpos[ACC_W];
    racs_peak_result res[ACC_W];
    memset(sum_err, 0, sizeof sum_err);
    memset(bgimg, (int)BG, sizeof bgimg);
    racs_peak *pk = detector >= 0 ? make(detector, RACS_PEAK_COLS, 1, 20.0f) : NULL;
    ref_extractor ref;
    if (detector < 0 && ref_init(&ref, ACC_W, ACC_L, (float)(BG + 20.0), 12) != 0) exit(1);
    double sq = 0.0;
    long n = 0, missing = 0;
    for (int f = 0; f < frames; f++) {
        racs_peak_synth_config s = racs_peak_synth_config_default();
        s.width = ACC_W;
        s.height = ACC_L;
        s.axis = RACS_PEAK_COLS;
        s.centre = ACC_L / 2 - 0.5;
        s.slope = 0.01;
        s.sigma = sigma;
        s.amplitude = AMP;
        s.background = BG;
        s.noise = pnr > 0 ? AMP / pnr : 0.0;
        s.seed = 1000 + (uint64_t)f;
        racs_peak_synth_frame(&s, img, ACC_W, truth, ACC_W);
        if (pk) {
            racs_peak_frame fr = racs_peak_frame_make(img, ACC_W, ACC_L, ACC_W, 8);
            fr.background = bgimg;
            fr.bg_width = ACC_W;
            fr.bg_height = ACC_L;
            fr.bg_stride = ACC_W;
            racs_peak_find(pk, &fr, res, ACC_W);
        } else {
            ref_find_cols(&ref, img, ACC_W, refpos);
        }
        for (int p = 0; p < ACC_W; p++) {
            float pos = pk ? res[p].pos : refpos[p];
            if (pos < 0) { missing++; continue; }
            double e = pos - truth[p];
            sum_err[p] += e;
            sq += e * e;
            n++;
        }
    }
    double maxb = 0.0;
    for (int p = 0; p < ACC_W; p++) {
        double m = fabs(sum_err[p] / frames);
        if (m > maxb) maxb = m;
    }
    char params[160];
    snprintf(params, sizeof params, "{\"detector\":\"%s\",\"sigma_px\":%g,\"peak_to_noise\":%g}",
             detector >= 0 ? racs_peak_detector_name(detector) : "reference", sigma, pnr);
    racs_bench_record(b, params, "rms_px", n ? sqrt(sq / n) : NAN, "px");
    racs_bench_record(b, params, "max_bias_px", n && !missing ? maxb : NAN, "px");
    racs_bench_record(b, params, "crlb_px", crlb(sigma, pnr), "px");
    if (pk) racs_peak_destroy(pk);
    else ref_free(&ref);
}

static uint64_t read_sum(const uint8_t *p, int w, int h, size_t stride)
{
    uint64_t s = 0;
    for (int y = 0; y < h; y++) {
        const uint8_t *row = p + (size_t)y * stride;
        for (int x = 0; x < w; x++) s += row[x];
    }
    return s;
}

/* Seconds per call of one operation: the fastest of the repetitions made
 * within `budget` seconds (at least 3). The machine is shared by several
 * jobs, so the minimum is the figure that compares candidates fairly; the
 * candidate and its baseline are measured the same way in the same run. */
typedef struct job { int kind; racs_peak *pk; ref_extractor *ref; const uint8_t *img;
                     int w, h, roi_h; racs_peak_result *res; float *pos; } job;

static double time_job(job *j, double budget)
{
    uint64_t sink = 0;
    long reps = 0;
    double best = 1e30, t0 = racs_bench_now();
    do {
        double t1 = racs_bench_now();
        if (j->kind == 0) {
            sink += read_sum(j->img, j->w, j->roi_h, (size_t)j->w);
        } else if (j->kind == 1) {
            racs_peak_frame f = racs_peak_frame_make(j->img, j->w, j->h, (size_t)j->w, 8);
            f.roi_w = j->w;
            f.roi_h = j->roi_h;
            racs_peak_find(j->pk, &f, j->res, j->w);
            sink += (uint64_t)j->res[j->w / 2].pos;
        } else {
            ref_find_cols(j->ref, j->img, (size_t)j->w, j->pos);
            sink += (uint64_t)j->pos[j->w / 2];
        }
        double dt = racs_bench_now() - t1;
        if (dt < best) best = dt;
        reps++;
    } while (racs_bench_now() - t0 < budget || reps < 3);
    racs_bench_consume(&sink, sizeof sink);
    return best;
}

int main(int argc, char **argv)
{
    racs_bench b;
    if (racs_bench_open(&b, "peak", argc, argv) != 0) return 1;
    const double sigmas[] = {0.5, 1, 2, 3, 4};
    const int frames = b.quick ? 4 : 40;

    /* ---- accuracy ---- */
    for (int d = -1; d < RACS_PEAK_DETECTOR_COUNT; d++)
        for (int si = 0; si < 5; si++) {
            accuracy(&b, d, sigmas[si], 0, 1);
            accuracy(&b, d, sigmas[si], 50, frames);
        }

    /* ---- throughput ---- */
    const int W = 2048, H = 1088, ROI_H = 128;
    uint8_t *img = malloc((size_t)W * H);
    racs_peak_result *res = malloc(sizeof *res * W);
    float *rpos = malloc(sizeof *rpos * W);
    racs_peak_synth_config s = racs_peak_synth_config_default();
    s.width = W; s.height = H; s.axis = RACS_PEAK_COLS;
    s.centre = 60.0; s.slope = 0.003; s.sigma = 2.0; s.amplitude = 200; s.background = 10; s.noise = 2;
    racs_peak_synth_frame(&s, img, (size_t)W, NULL, 0);
    const double budget = b.quick ? 0.08 : 0.5;
    ref_extractor ref;
    if (!img || !res || !rpos || ref_init(&ref, W, H, 30.0f, 12) != 0) return 1;

    job rj = {0, NULL, NULL, img, W, H, H, res, rpos};
    double t_read = time_job(&rj, budget);
    double read_mpx = (double)W * H / t_read / 1e6;
    racs_bench_record(&b, "{\"frame\":\"2048x1088\"}", "read_mpx_per_s", read_mpx, "Mpx/s");
    job refj = {2, NULL, &ref, img, W, H, H, res, rpos};
    double t_ref = time_job(&refj, budget);
    racs_bench_record(&b, "{\"detector\":\"reference\",\"frame\":\"2048x1088\"}", "mpx_per_s",
                      (double)W * H / t_ref / 1e6, "Mpx/s");
    racs_bench_record(&b, "{\"detector\":\"reference\",\"frame\":\"2048x1088\"}", "profiles_per_s",
                      1.0 / t_ref, "1/s");
    job rroi = {0, NULL, NULL, img, W, H, ROI_H, res, rpos};
    double t_read_roi = time_job(&rroi, budget);
    racs_bench_record(&b, "{\"frame\":\"2048x128\"}", "read_mpx_per_s",
                      (double)W * ROI_H / t_read_roi / 1e6, "Mpx/s");

    for (int d = 0; d < RACS_PEAK_DETECTOR_COUNT; d++) {
        for (int cp = 0; cp <= 1; cp++) {
            racs_peak *pk = make(d, RACS_PEAK_COLS, cp, 30.0f);
            job j = {1, pk, NULL, img, W, H, H, res, rpos};
            double t = time_job(&j, budget);
            char params[160];
            snprintf(params, sizeof params, "{\"detector\":\"%s\",\"frame\":\"2048x1088\",\"count_peaks\":%d}",
                     racs_peak_detector_name(d), cp);
            double mpx = (double)W * H / t / 1e6;
            racs_bench_record(&b, params, "mpx_per_s", mpx, "Mpx/s");
            racs_bench_record(&b, params, "profiles_per_s", 1.0 / t, "1/s");
            racs_bench_record(&b, params, "ratio_to_read", mpx / read_mpx, "1");
            racs_bench_record(&b, params, "ratio_to_reference", t_ref / t, "1");
            j.roi_h = ROI_H;
            t = time_job(&j, budget);
            snprintf(params, sizeof params, "{\"detector\":\"%s\",\"frame\":\"2048x128\",\"count_peaks\":%d}",
                     racs_peak_detector_name(d), cp);
            racs_bench_record(&b, params, "profiles_per_s", 1.0 / t, "1/s");
            racs_bench_record(&b, params, "ratio_to_read", t_read_roi / t, "1");
            racs_peak_destroy(pk);
        }
    }
    ref_free(&ref);
    free(img);
    free(res);
    free(rpos);
    racs_bench_close(&b);
    return 0;
}
