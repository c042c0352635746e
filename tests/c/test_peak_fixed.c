/* Fixed-point stripe peak (racs/peak_fixed.h): positions, flags, bad input. */
#include "racs_test.h"
#include "racs/peak_fixed.h"

#include <math.h>
#include <string.h>

/* A sampled Gaussian line, rounded to integers. */
static void gauss_line(uint16_t *v, int n, double c, double sigma, double amp, double bg)
{
    for (int i = 0; i < n; i++) {
        double x = (i - c) / sigma;
        v[i] = (uint16_t)lround(bg + amp * exp(-0.5 * x * x));
    }
}

START_TEST(test_symmetric_line_is_exact)
{
    const uint16_t v[9] = {0, 0, 10, 60, 100, 60, 10, 0, 0};
    racs_peakfx_config c = racs_peakfx_config_default();
    c.threshold = 5;
    racs_peakfx_result r;
    ck_assert_int_eq(racs_peakfx_find(v, 9, &c, &r), RACS_OK);
    ck_assert_int_eq(r.pos_q6, 4 * 64);
    ck_assert_int_eq(r.peak, 100);
    ck_assert_int_eq(r.flags, 0);
    /* half level 50 crosses at 3 - (50-60)/.. : left 2 + 40/50 = 2.8, right 5.2 -> FWHM 2.4 px */
    ck_assert_int_eq(r.width, (uint16_t)lround(2.4 * 64));
    c.method = RACS_PEAKFX_BR4;
    ck_assert_int_eq(racs_peakfx_find(v, 9, &c, &r), RACS_OK);
    ck_assert_int_eq(r.pos_q6, 4 * 64);
}
END_TEST

START_TEST(test_offset_gaussians_are_located)
{
    uint16_t v[64];
    racs_peakfx_config c = racs_peakfx_config_default();
    c.threshold = 20;
    for (int k = 0; k <= 20; k++) {
        double centre = 30.0 + k * 0.05;
        gauss_line(v, 64, centre, 2.0, 3000.0, 10.0);
        for (int meth = 0; meth < 2; meth++) {
            c.method = (uint8_t)meth;
            racs_peakfx_result r;
            ck_assert_int_eq(racs_peakfx_find(v, 64, &c, &r), RACS_OK);
            ck_assert_uint_eq(r.flags, 0);
            /* CoG over +-FWHM and BR4 are both within 0.06 px on a clean sigma=2 beam */
            ck_assert_msg(fabs(r.pos_q6 / 64.0 - centre) < 0.06, "method %d centre %.3f got %.4f",
                          meth, centre, r.pos_q6 / 64.0);
            ck_assert_msg(fabs(r.width / 64.0 - 2.3548 * 2.0) < 0.15, "width %.3f", r.width / 64.0);
        }
    }
}
END_TEST

START_TEST(test_full_scale_wide_window_does_not_overflow)
{
    /* 16-bit full scale, sigma 12 px: CoG sums over ~60 samples near 65535 */
    static uint16_t v[300];
    racs_peakfx_config c = racs_peakfx_config_default();
    c.threshold = 1;
    c.half_window = RACS_PEAKFX_MAX_HALF_WINDOW;
    for (int k = 0; k < 8; k++) {
        double centre = 150.0 + k * 0.125;
        for (int i = 0; i < 300; i++) {
            double x = (i - centre) / 12.0;
            double val = 65535.0 * exp(-0.5 * x * x);
            v[i] = (uint16_t)(val > 65535.0 ? 65535.0 : val);
        }
        for (int meth = 0; meth < 2; meth++) {
            c.method = (uint8_t)meth;
            racs_peakfx_result r;
            ck_assert_int_eq(racs_peakfx_find(v, 300, &c, &r), RACS_OK);
            ck_assert_msg(fabs(r.pos_q6 / 64.0 - centre) < 0.05, "method %d %.4f vs %.4f", meth,
                          r.pos_q6 / 64.0, centre);
            ck_assert_int_ge(r.peak, 65000);
        }
    }
}
END_TEST

START_TEST(test_flags)
{
    uint16_t v[32];
    memset(v, 0, sizeof v);
    racs_peakfx_config c = racs_peakfx_config_default();
    racs_peakfx_result r;
    v[10] = 31; /* below the default threshold 32 */
    ck_assert_int_eq(racs_peakfx_find(v, 32, &c, &r), RACS_OK);
    ck_assert_uint_eq(r.flags, RACS_PEAK_FLAG_NONE);
    ck_assert_int_eq(r.pos_q6, -1);
    v[10] = 40; /* found, but < 2 x threshold */
    ck_assert_int_eq(racs_peakfx_find(v, 32, &c, &r), RACS_OK);
    ck_assert_uint_eq(r.flags, RACS_PEAK_FLAG_LOW_CONTRAST);
    ck_assert_int_eq(r.pos_q6, 640);
    v[10] = 1023; v[11] = 1023; v[9] = 500; v[12] = 500;
    c.saturation = 1023;
    ck_assert_int_eq(racs_peakfx_find(v, 32, &c, &r), RACS_OK);
    ck_assert(r.flags & RACS_PEAK_FLAG_SATURATED);
    ck_assert_int_eq(r.pos_q6, 672); /* symmetric plateau 10..11 -> 10.5 px */
    memset(v, 0, sizeof v);
    v[0] = 900; v[1] = 400;
    ck_assert_int_eq(racs_peakfx_find(v, 32, &c, &r), RACS_OK);
    ck_assert(r.flags & RACS_PEAK_FLAG_EDGE);
}
END_TEST

START_TEST(test_bad_input_writes_nothing)
{
    uint16_t v[8] = {0, 1, 2, 3, 4, 3, 2, 1};
    racs_peakfx_config c = racs_peakfx_config_default();
    racs_peakfx_result r, before;
    memset(&r, 0xA5, sizeof r);
    before = r;
    ck_assert_int_eq(racs_peakfx_find(NULL, 8, &c, &r), RACS_EINVAL);
    ck_assert_int_eq(racs_peakfx_find(v, 0, &c, &r), RACS_EINVAL);
    ck_assert_int_eq(racs_peakfx_find(v, -3, &c, &r), RACS_EINVAL);
    ck_assert_int_eq(racs_peakfx_find(v, 8, NULL, &r), RACS_EINVAL);
    ck_assert_int_eq(racs_peakfx_find(v, 8, &c, NULL), RACS_EINVAL);
    c.method = 7;
    ck_assert_int_eq(racs_peakfx_find(v, 8, &c, &r), RACS_EINVAL);
    c.method = RACS_PEAKFX_COG;
    c.half_window = 0;
    ck_assert_int_eq(racs_peakfx_find(v, 8, &c, &r), RACS_EINVAL);
    c.half_window = RACS_PEAKFX_MAX_HALF_WINDOW + 1;
    ck_assert_int_eq(racs_peakfx_find(v, 8, &c, &r), RACS_EINVAL);
    ck_assert_int_eq(memcmp(&r, &before, sizeof r), 0);
    int32_t pos; uint16_t pk, w; uint8_t fl;
    ck_assert_int_eq(racs_peakfx_find_scalar(v, 8, 0, 70000, 8, 0, &pos, &pk, &w, &fl), RACS_ERANGE);
    ck_assert_int_eq(racs_peakfx_find_scalar(v, 8, 0, 1, 8, 0, NULL, &pk, &w, &fl), RACS_EINVAL);
    ck_assert_int_eq(racs_peakfx_find_scalar(v, 8, 0, 1, 8, 0, &pos, &pk, &w, &fl), RACS_OK);
    ck_assert_int_eq(pk, 4);
}
END_TEST

int main(void)
{
    Suite *s = suite_create("peak_fixed");
    TCase *tc = tcase_create("core");
    tcase_add_test(tc, test_symmetric_line_is_exact);
    tcase_add_test(tc, test_offset_gaussians_are_located);
    tcase_add_test(tc, test_flags);
    tcase_add_test(tc, test_full_scale_wide_window_does_not_overflow);
    tcase_add_test(tc, test_bad_input_writes_nothing);
    suite_add_tcase(s, tc);
    return racs_test_run(s);
}
