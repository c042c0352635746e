/* The lowest sector (sec. 4.3.3: the lowest window of the smallest packable
 * nugget's size) against a brute-force scan of every window, on random
 * surfaces, for several sector sizes, after set_container, after commits
 * (the incremental update) and after a patch. The library computes the
 * window maxima with a sliding-window (van Herk) filter; this checks it. */
#include "racs_test.h"

#include <racs/pack.h>

#define W 61
#define H 47

static uint64_t rng = 0x9E3779B97F4A7C15ull;
static double urand(void)
{
    rng ^= rng << 13, rng ^= rng >> 7, rng ^= rng << 17;
    return (double)(rng >> 11) / 9007199254740992.0;
}

/* min over S x S windows wholly on the grid of the window's max */
static double brute_sector_low(const float *g, int S)
{
    double lo = 1e30;
    for (int y = 0; y + S <= H; y++)
        for (int x = 0; x + S <= W; x++) {
            double m = -1e30;
            for (int q = 0; q < S; q++)
                for (int p = 0; p < S; p++)
                    if (g[(y + q) * W + x + p] > m) m = g[(y + q) * W + x + p];
            if (m < lo) lo = m;
        }
    return lo;
}

START_TEST(test_sector_low_is_brute_force)
{
    static const int sizes[] = { 1, 2, 3, 5, 7, 16, 19 };
    static float g[W * H], back[W * H], bo[36], to[36];
    for (unsigned si = 0; si < sizeof sizes / sizeof sizes[0]; si++) {
        const int S = sizes[si];
        racs_pack_config c = racs_pack_config_default();
        c.width = W, c.height = H, c.cell_mm = 1, c.item_max = 6, c.dh_mm = 0;
        c.sector_mm = S, c.yaw_steps = 1, c.tilt_max_deg = 0;
        racs_pack *pk = NULL;
        ck_assert_int_eq(racs_pack_create(&c, &pk), RACS_OK);
        for (int i = 0; i < W * H; i++) g[i] = (float)(20 * urand());
        ck_assert_int_eq(racs_pack_set_container(pk, g, W, NULL, 0), RACS_OK);
        ck_assert_double_eq_tol(racs_pack_sector_low(pk), brute_sector_low(g, S), 1e-6);
        /* commits raise the ground locally: the incremental path */
        for (int k = 0; k < 6; k++) {
            for (int i = 0; i < 36; i++) bo[i] = (float)(-2 * urand()), to[i] = (float)(3 + 2 * urand());
            racs_pack_result r;
            if (racs_pack_place(pk, 6, 6, bo, to, 6, NULL, 0, &r) == RACS_OK)
                ck_assert_int_eq(racs_pack_commit(pk), RACS_OK);
            ck_assert_int_eq(racs_pack_get_container(pk, back, W), RACS_OK);
            ck_assert_double_eq_tol(racs_pack_sector_low(pk), brute_sector_low(back, S), 1e-6);
        }
        /* a patch may lower cells */
        static float patch[10 * 12];
        for (int i = 0; i < 10 * 12; i++) patch[i] = (float)(-5 * urand());
        ck_assert_int_eq(racs_pack_update_container(pk, 30, 20, 10, 12, patch, 10, NULL, 0), RACS_OK);
        ck_assert_int_eq(racs_pack_get_container(pk, back, W), RACS_OK);
        ck_assert_double_eq_tol(racs_pack_sector_low(pk), brute_sector_low(back, S), 1e-6);
        racs_pack_destroy(pk);
    }
}
END_TEST

int main(void)
{
    Suite *s = suite_create("pack_sector");
    TCase *tc = tcase_create("core");
    tcase_set_timeout(tc, 60);
    tcase_add_test(tc, test_sector_low_is_brute_force);
    suite_add_tcase(s, tc);
    return racs_test_run(s);
}
