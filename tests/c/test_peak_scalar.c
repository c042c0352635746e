/* The plain-C sweep that AVR and Cortex-M builds use, tested on the host:
 * peak.c compiled here with RACS_PEAK_NO_SIMD must give exactly what the
 * library's SSE2 build gives (its racs_peak_* symbols replace the library's). */
#define RACS_PEAK_NO_SIMD 1
#include "peak.c"

#include "racs_test.h"
#include "racs/peak_synth.h"

START_TEST(test_scalar_sweep_matches_generic_path)
{
    enum { W = 203, H = 61 }; /* odd sizes: no 16-column blocks line up */
    static uint8_t img[W * H], zero[W * H];
    for (int axis = 0; axis < 2; axis++) {
        racs_peak_synth_config s = racs_peak_synth_config_default();
        s.width = W; s.height = H; s.axis = axis; s.centre = axis ? 20.4 : 80.6; s.slope = 0.07;
        s.sigma = 1.8; s.noise = 2.0; s.seed = 11;
        ck_assert_int_eq(racs_peak_synth_frame(&s, img, W, NULL, 0), RACS_OK);
        for (int i = 0; i < W * H; i += 5) if (img[i] < 40) img[i] = (uint8_t)(img[i] + 60); /* speckles: extra runs */
        for (int d = 0; d < RACS_PEAK_DETECTOR_COUNT; d++) {
            racs_peak_config c = racs_peak_config_default();
            c.detector = d; c.axis = axis;
            racs_peak *pk = NULL;
            ck_assert_int_eq(racs_peak_create(&c, &pk), RACS_OK);
            racs_peak_result a[W], b[W];
            racs_peak_frame f = racs_peak_frame_make(img, W, H, W, 8);
            int n = racs_peak_find(pk, &f, a, W);
            ck_assert_int_eq(n, axis ? W : H);
            f.background = zero; f.bg_width = W; f.bg_height = H; f.bg_stride = W;
            ck_assert_int_eq(racs_peak_find(pk, &f, b, W), n);
            int multi = 0;
            for (int p = 0; p < n; p++) {
                ck_assert_msg(fabsf(a[p].pos - b[p].pos) < 1e-4f, "%s axis %d p %d", racs_peak_detector_name(d), axis, p);
                ck_assert_uint_eq(a[p].count, b[p].count);
                ck_assert_uint_eq(a[p].flags, b[p].flags);
                multi += a[p].count > 1;
            }
            ck_assert_msg(multi > 0, "%s axis %d: count %d", racs_peak_detector_name(d), axis, a[0].count);
            racs_peak_destroy(pk);
        }
    }
}
END_TEST

int main(void)
{
    Suite *s = suite_create("peak_scalar");
    TCase *tc = tcase_create("core");
    tcase_add_test(tc, test_scalar_sweep_matches_generic_path);
    suite_add_tcase(s, tc);
    return racs_test_run(s);
}
