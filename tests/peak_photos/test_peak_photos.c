/*
 * racs/peak.h on real laser photographs (../shared/data/laser-images, README
 * there). No per-pixel truth exists, so the tests check what holds physically:
 *  - chessboard (srv): a plane cut by a light plane is a straight line: the
 *    robust line-fit residual of the peaks is small for every detector, and
 *    the black/white squares do not bend the line;
 *  - bust (horus): with the laser-off frame subtracted the stripe is found
 *    where the bust is lit, continuous, and nothing is found above the bust;
 *  - step (mkoroknai): the stripe across the image is two flat levels.
 * Channels: the chessboard uses G with R subtracted as the "background"
 * (paper reflects red and green alike; the laser is green only); the bust
 * uses R with the laser-off R frame subtracted; the step uses G with its
 * column medians as the background (no laser-off frame was taken).
 * The per-detector residuals printed here are the figures in docs/peak.md.
 */
#include "racs_test.h"
#include "png_load.h"
#include "line_fit.h"
#include "racs/peak.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int load(const char *name, rgb_image *im)
{
    char rel[256], buf[1024];
    snprintf(rel, sizeof rel, "data/laser-images/%s", name);
    const char *path = racs_test_shared_path(rel, buf, sizeof buf);
    ck_assert_msg(path != NULL, "shared photo %s is missing", name);
    ck_assert_int_eq(png_load_rgb(path, im), 0);
    return 0;
}

static racs_peak *make(int detector, int axis, float threshold, int min_gap)
{
    racs_peak_config c = racs_peak_config_default();
    c.detector = detector;
    c.axis = axis;
    c.threshold = threshold;
    c.half_window = 16;
    c.min_gap = min_gap;
    racs_peak *pk = NULL;
    ck_assert_int_eq(racs_peak_create(&c, &pk), RACS_OK);
    return pk;
}

START_TEST(test_chessboard_stripe_is_straight)
{
    rgb_image im;
    load("srv_python_calib_images_Laser_Image10.png", &im);
    uint8_t *g = rgb_channel(&im, 1), *r = rgb_channel(&im, 0);
    const int W = im.width, H = im.height;
    racs_peak_frame f = racs_peak_frame_make(g, W, H, (size_t)W, 8);
    f.background = r; f.bg_width = W; f.bg_height = H; f.bg_stride = (size_t)W;
    f.roi_x = 950; f.roi_y = 0; f.roi_w = 300; f.roi_h = H;
    racs_peak_result *res = malloc(sizeof *res * (size_t)H);
    double *t = malloc(sizeof(double) * (size_t)H), *x = malloc(sizeof(double) * (size_t)H);
    double *rr = malloc(sizeof(double) * (size_t)H);
    printf("chessboard (srv, 1920x1080, G - R, rows 0..%d, ROI x 950..1249)\n", H - 1);
    printf("  %-10s %6s %8s %9s %8s %8s %9s %9s %6s\n", "detector", "found", "inliers", "line_rms",
           "q_rms", "q_mad", "bk|wh_px", "wh|bk_px", "sat");
    for (int d = 0; d < RACS_PEAK_DETECTOR_COUNT; d++) {
        racs_peak *pk = make(d, RACS_PEAK_ROWS, 20.0f, 3);
        ck_assert_int_eq(racs_peak_find(pk, &f, res, H), H);
        int n = 0, nsat = 0;
        for (int y = 0; y < H; y++) {
            if (res[y].flags & RACS_PEAK_FLAG_NONE) continue;
            if (res[y].flags & RACS_PEAK_FLAG_SATURATED) nsat++;
            t[n] = y; x[n] = res[y].pos; n++;
        }
        ck_assert_int_gt(n, H * 6 / 10); /* some rows over black squares show no laser */
        line_fit f1 = line_fit_robust(t, x, n, 1, rr);
        line_fit ft = line_fit_robust(t, x, n, 2, rr);
        /* The stripe runs along the squares' vertical edges: rows with white
         * paper left of it and black right (or the reverse) put an albedo
         * step across the beam. Red channel 6..14 px either side. */
        double sb = 0, sw = 0;
        int nb = 0, nw = 0;
        for (int i = 0; i < n; i++) {
            int y = (int)t[i], xc = (int)lround(x[i]);
            if (xc < 20 || xc >= W - 20 || fabs(rr[i]) > 3.0) continue;
            int sl = 0, sr = 0;
            for (int k = 6; k <= 14; k++) { sl += r[(size_t)y * W + xc - k]; sr += r[(size_t)y * W + xc + k]; }
            sl /= 9; sr /= 9;
            if (sl < 90 && sr > 150) { sb += rr[i]; nb++; }       /* black | white */
            else if (sl > 150 && sr < 90) { sw += rr[i]; nw++; }  /* white | black */
        }
        double mb = nb ? sb / nb : NAN, mw = nw ? sw / nw : NAN;
        printf("  %-10s %6d %8d %9.3f %8.3f %8.3f %9.3f %9.3f %6d\n", racs_peak_detector_name(d), n,
               ft.inliers, f1.rms, ft.rms, ft.mad, mb, mw, nsat);
        fflush(stdout);
        /* the rows cross both kinds of albedo step */
        ck_assert_int_gt(nb, 40);
        ck_assert_int_gt(nw, 40);
        /* the fit's wide window (+-6 sigma) takes in the albedo step, which
         * its linear background cannot follow: 674 of 765 rows on the line
         * (88 %) against 90-99 % for the others, at a lower residual */
        int fits = d == RACS_PEAK_GAUSSFIT || d == RACS_PEAK_AUTO;
        ck_assert_int_ge(ft.inliers, n * (fits ? 85 : 90) / 100);
        /* straight (up to lens distortion) within a pixel for the detectors
         * that use the whole beam; the 3-point ones suffer from this camera's
         * 2-px chroma blocks (docs/peak.md) but stay within 2 px */
        int wide = d == RACS_PEAK_COG || d == RACS_PEAK_BR8 || d == RACS_PEAK_FIR || d == RACS_PEAK_SATURATION;
        ck_assert_msg(ft.rms < (wide ? 0.85 : 2.0), "%s: residual %.3f px", racs_peak_detector_name(d), ft.rms);
        ck_assert_msg(fabs(mb - mw) < (wide ? 0.6 : 1.5), "%s: black/white offset %.3f px",
                      racs_peak_detector_name(d), mb - mw);
        ck_assert_int_gt(nsat, 20); /* the stripe clips on white squares */
        racs_peak_destroy(pk);
    }
    free(res); free(t); free(x); free(rr); free(g); free(r);
    rgb_free(&im);
}
END_TEST


/* The camera's interleaved RGB read in place with weights G - R gives what
 * the G plane with the R plane as "background" gives (the same values), and
 * the default configuration keeps the line as straight as the best tuned
 * whole-beam detector. */
START_TEST(test_chessboard_colour_frame_in_place)
{
    rgb_image im;
    load("srv_python_calib_images_Laser_Image10.png", &im);
    uint8_t *g = rgb_channel(&im, 1), *r = rgb_channel(&im, 0);
    const int W = im.width, H = im.height;
    racs_peak_result *a = malloc(sizeof *a * (size_t)H), *b = malloc(sizeof *b * (size_t)H);
    double *t = malloc(sizeof(double) * (size_t)H), *x = malloc(sizeof(double) * (size_t)H);
    double *rr = malloc(sizeof(double) * (size_t)H);
    for (int dflt = 0; dflt < 2; dflt++) {
        racs_peak_config c = racs_peak_config_default();
        if (!dflt) c.detector = RACS_PEAK_COG;
        c.weights[0] = -1.0f;
        c.weights[1] = 1.0f;
        racs_peak *pk = NULL;
        ck_assert_int_eq(racs_peak_create(&c, &pk), RACS_OK);
        racs_peak_frame fc = racs_peak_frame_make(im.rgb, W, H, (size_t)W * 3, 8);
        fc.channels = 3;
        fc.roi_x = 950; fc.roi_w = 300; fc.roi_h = H;
        ck_assert_int_eq(racs_peak_find(pk, &fc, a, H), H);
        int n = 0;
        for (int y = 0; y < H; y++) {
            if (a[y].flags & RACS_PEAK_FLAG_NONE) continue;
            t[n] = y; x[n] = a[y].pos; n++;
        }
        line_fit ft = line_fit_robust(t, x, n, 2, rr);
        /* The noise-relative threshold (0.6 DN of noise here) also finds the
         * stripe on black paper, and the colour fringes of the squares' edges
         * (this camera's chroma blocks). A fringe found instead of the
         * stripe comes with MULTI (the stripe is there too), LOW_CONTRAST
         * (less than twice the margin above the baseline: the fringes reach
         * 5-10 DN over a threshold of 5) or SUSPECT; unflagged and more than
         * 3 px off the line: 4 rows (default: one fringe 9 px off and three
         * rows 3.1-3.3 px off at the bottom, where the quadratic leaves the
         * lens distortion), 2 (cog) of 1047 found. */
        const uint16_t doubt = RACS_PEAK_FLAG_MULTI | RACS_PEAK_FLAG_LOW_CONTRAST | RACS_PEAK_FLAG_SUSPECT;
        int clean = 0, stray = 0;
        for (int i = 0, k = 0; i < H; i++) {
            if (a[i].flags & RACS_PEAK_FLAG_NONE) continue;
            if (!(a[i].flags & doubt)) { clean++; stray += fabs(rr[k]) > 3.0; }
            k++;
        }
        printf("chessboard as RGB with weights G-R, %s: found %d, inliers %d, q_rms %.3f px, "
               "off the line unflagged %d of %d unflagged\n", dflt ? "default config" : "cog", n, ft.inliers,
               ft.rms, stray, clean);
        ck_assert_int_gt(n, H * 6 / 10);
        ck_assert_int_le(stray, 5); /* 4 (default), 2 (cog): docs/peak.md */
        ck_assert_int_gt(clean, 250); /* the flags leave the stripe's rows usable */
        ck_assert_msg(ft.rms < 0.85, "residual %.3f px", ft.rms);
        if (!dflt) {
            racs_peak_frame fp = racs_peak_frame_make(g, W, H, (size_t)W, 8);
            fp.background = r; fp.bg_width = W; fp.bg_height = H; fp.bg_stride = (size_t)W;
            fp.roi_x = 950; fp.roi_w = 300; fp.roi_h = H;
            ck_assert_int_eq(racs_peak_find(pk, &fp, b, H), H);
            for (int y = 0; y < H; y++) {
                ck_assert_uint_eq(a[y].flags & RACS_PEAK_FLAG_NONE, b[y].flags & RACS_PEAK_FLAG_NONE);
                if (!(a[y].flags & RACS_PEAK_FLAG_NONE))
                    ck_assert_msg(fabsf(a[y].pos - b[y].pos) < 1e-3f, "row %d: %.4f vs %.4f", y, a[y].pos, b[y].pos);
            }
        }
        racs_peak_destroy(pk);
    }
    free(a); free(b); free(t); free(x); free(rr); free(g); free(r);
    rgb_free(&im);
}
END_TEST

START_TEST(test_bust_with_laser_off_frame)
{
    rgb_image on, off;
    load("horus3dss_laser.png", &on);
    load("horus3dss_laser_background.png", &off);
    ck_assert_int_eq(on.width, off.width);
    ck_assert_int_eq(on.height, off.height);
    const int W = on.width, H = on.height;
    uint8_t *r1 = rgb_channel(&on, 0), *r0 = rgb_channel(&off, 0);
    racs_peak_result *res = malloc(sizeof *res * (size_t)H);
    printf("bust (horus, 960x1280, R minus laser-off R)\n");
    printf("  %-10s %10s %10s %12s %10s\n", "detector", "bust_rows", "found", "continuous", "top_none");
    for (int d = 0; d < RACS_PEAK_DETECTOR_COUNT; d++) {
        racs_peak *pk = make(d, RACS_PEAK_ROWS, 30.0f, 3);
        racs_peak_frame f = racs_peak_frame_make(r1, W, H, (size_t)W, 8);
        /* without the laser-off frame the bright wall is "laser" above the bust */
        ck_assert_int_eq(racs_peak_find(pk, &f, res, H), H);
        int wall = 0;
        for (int y = 0; y < 40; y++) wall += !(res[y].flags & RACS_PEAK_FLAG_NONE);
        ck_assert_int_gt(wall, 30);
        f.background = r0; f.bg_width = W; f.bg_height = H; f.bg_stride = (size_t)W;
        ck_assert_int_eq(racs_peak_find(pk, &f, res, H), H);
        int top_none = 0, found = 0, pairs = 0, cont = 0;
        for (int y = 0; y < 40; y++) top_none += (res[y].flags & RACS_PEAK_FLAG_NONE) != 0;
        for (int y = 100; y < 1050; y++) {
            if (res[y].flags & RACS_PEAK_FLAG_NONE) continue;
            found++;
            ck_assert_msg(res[y].pos > 450 && res[y].pos < 650, "row %d at %.1f", y, res[y].pos);
            if (!(res[y - 1].flags & RACS_PEAK_FLAG_NONE)) {
                pairs++;
                cont += fabsf(res[y].pos - res[y - 1].pos) < 4.0f;
            }
        }
        printf("  %-10s %10d %10d %11.1f%% %10d\n", racs_peak_detector_name(d), 950, found,
               pairs ? 100.0 * cont / pairs : 0.0, top_none);
        fflush(stdout);
        ck_assert_int_eq(top_none, 40);          /* no laser above the bust: nothing found */
        ck_assert_int_gt(found, 950 * 95 / 100); /* the lit bust: found nearly everywhere */
        ck_assert_int_gt(cont, pairs * 95 / 100); /* and continuous from row to row */
        racs_peak_destroy(pk);
    }
    free(res); free(r1); free(r0);
    rgb_free(&on);
    rgb_free(&off);
}
END_TEST

/* A stand-in for a laser-off frame where none was taken: every pixel is its
 * column's median (the stripe covers a few rows of each column only). */
static uint8_t *column_median_frame(const uint8_t *img, int w, int h)
{
    uint8_t *bg = malloc((size_t)w * (size_t)h);
    for (int x = 0; x < w; x++) {
        int hist[256] = {0}, acc = 0, med = 0;
        for (int y = 0; y < h; y++) hist[img[(size_t)y * w + x]]++;
        while (med < 255 && acc + hist[med] <= h / 2) acc += hist[med++];
        for (int y = 0; y < h; y++) bg[(size_t)y * w + x] = (uint8_t)med;
    }
    return bg;
}

START_TEST(test_step_object_profile)
{
    rgb_image im;
    load("mkoroknai_test_depth00.png", &im);
    const int W = im.width, H = im.height;
    uint8_t *g = rgb_channel(&im, 1), *r = column_median_frame(g, W, H);
    racs_peak_result *res = malloc(sizeof *res * (size_t)W);
    double *t = malloc(sizeof(double) * (size_t)W), *x = malloc(sizeof(double) * (size_t)W);
    double *rr = malloc(sizeof(double) * (size_t)W);
    printf("step (mkoroknai, 480x640, G minus its column median, one peak per column)\n");
    printf("  %-10s %10s %10s %10s %10s\n", "detector", "table_rms", "top_rms", "step_px", "multi");
    for (int d = 0; d < RACS_PEAK_DETECTOR_COUNT; d++) {
        racs_peak *pk = make(d, RACS_PEAK_COLS, 30.0f, 8);
        racs_peak_frame f = racs_peak_frame_make(g, W, H, (size_t)W, 8);
        f.background = r; f.bg_width = W; f.bg_height = H; f.bg_stride = (size_t)W;
        ck_assert_int_eq(racs_peak_find(pk, &f, res, W), W);
        double lvl[2], rms[2];
        int multi = 0;
        for (int seg = 0; seg < 2; seg++) { /* 0: the table either side, 1: the object's top */
            int n = 0;
            for (int c = 0; c < W; c++) {
                int table = c < 100 || c > 340, top = c > 135 && c < 300;
                if (!(seg ? top : table)) continue;
                ck_assert_msg(!(res[c].flags & RACS_PEAK_FLAG_NONE), "column %d: no stripe", c);
                multi += (res[c].flags & RACS_PEAK_FLAG_MULTI) != 0;
                t[n] = c; x[n] = res[c].pos; n++;
            }
            line_fit ft = line_fit_robust(t, x, n, 1, rr);
            ck_assert_int_ge(ft.inliers, n * 9 / 10);
            rms[seg] = ft.rms;
            lvl[seg] = line_fit_at(&ft, seg ? 218 : 220);
        }
        printf("  %-10s %10.3f %10.3f %10.2f %10d\n", racs_peak_detector_name(d), rms[0], rms[1],
               lvl[1] - lvl[0], multi);
        fflush(stdout);
        ck_assert_msg(lvl[1] - lvl[0] > 50 && lvl[1] - lvl[0] < 70, "step %.2f px", lvl[1] - lvl[0]);
        ck_assert_msg(rms[0] < 0.3 && rms[1] < 1.0, "residuals %.3f %.3f", rms[0], rms[1]);
        racs_peak_destroy(pk);
    }
    free(res); free(t); free(x); free(rr); free(g); free(r);
    rgb_free(&im);
}
END_TEST

int main(void)
{
    Suite *s = suite_create("peak_photos");
    TCase *tc = tcase_create("photos");
    tcase_set_timeout(tc, 120);
    tcase_add_test(tc, test_chessboard_stripe_is_straight);
    tcase_add_test(tc, test_chessboard_colour_frame_in_place);
    tcase_add_test(tc, test_bust_with_laser_off_frame);
    tcase_add_test(tc, test_step_object_profile);
    suite_add_tcase(s, tc);
    return racs_test_run(s);
}
