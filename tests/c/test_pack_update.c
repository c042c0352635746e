/* racs_pack_update_container: a container patched rectangle by rectangle is
 * the container set whole (same surface, same placements, same sector), with
 * the mask changing inside a given cylinder; bad input changes nothing. */
#include "racs_test.h"

#include <racs/pack.h>

#include <math.h>
#include <string.h>

#define W 96
#define H 90

static uint64_t rng = 88172645463325252ull;
static double urand(void)
{
    rng ^= rng << 13, rng ^= rng >> 7, rng ^= rng << 17;
    return (double)(rng >> 11) / 9007199254740992.0;
}

static racs_pack *make(void)
{
    racs_pack_config c = racs_pack_config_default();
    c.width = W, c.height = H, c.cell_mm = 2, c.item_max = 16, c.dh_mm = 6;
    c.space = RACS_PACK_ANNULUS, c.annulus_mm = 40;
    c.cyl_cx_mm = W, c.cyl_cy_mm = H, c.cyl_radius_mm = 88;   /* the grid centre, 88 mm */
    c.yaw_steps = 4;
    racs_pack *pk = NULL;
    ck_assert_int_eq(racs_pack_create(&c, &pk), RACS_OK);
    return pk;
}

/* a bumpy surface; cells outside r = 88 mm (and a few unseen ones) not inside */
static void surface(float *g, uint8_t *m, double base, double amp)
{
    for (int y = 0; y < H; y++)
        for (int x = 0; x < W; x++) {
            const double dx = (x + 0.5) * 2 - W, dy = (y + 0.5) * 2 - H;
            g[y * W + x] = (float)(base + amp * urand() + 3 * sin(x * 0.3) * cos(y * 0.2));
            m[y * W + x] = dx * dx + dy * dy <= 88.0 * 88 && urand() > 0.02;
        }
}

static void item(float *b, float *t, int n)
{
    for (int i = 0; i < n * n; i++) b[i] = (float)(-4 - 3 * urand()), t[i] = 0;
}

static int placed;   /* placements compared (the check must not pass on rejections alone) */

static void same(racs_pack *a, racs_pack *b)
{
    static float ga[W * H], gb[W * H];
    ck_assert_int_eq(racs_pack_get_container(a, ga, W), RACS_OK);
    ck_assert_int_eq(racs_pack_get_container(b, gb, W), RACS_OK);
    ck_assert(memcmp(ga, gb, sizeof ga) == 0);
    ck_assert(racs_pack_sector_low(a) == racs_pack_sector_low(b));
    float bo[100], to[100];
    for (int k = 0; k < 3; k++) {
        item(bo, to, 10);
        racs_pack_result ra, rb;
        const int sa = racs_pack_place(a, 10, 10, bo, to, 10, NULL, 0, &ra);
        const int sb = racs_pack_place(b, 10, 10, bo, to, 10, NULL, 0, &rb);
        ck_assert_int_eq(sa, sb);
        if (sa == RACS_OK) {
            ck_assert_same_placement(ra, rb);
            placed++;
            ck_assert(ra.z_mm == rb.z_mm && ra.contacts == rb.contacts);
        } else {
            ck_assert_int_eq(ra.reason, rb.reason);
        }
    }
}

START_TEST(test_patched_equals_set_whole)
{
    static float g0[W * H], g1[W * H];
    static uint8_t m0[W * H], m1[W * H];
    surface(g0, m0, 10, 2);
    racs_pack *whole = make(), *patched = make();
    ck_assert_int_eq(racs_pack_set_container(patched, g0, W, m0, W), RACS_OK);
    for (int step = 0; step < 6; step++) {
        /* a new surface in a band (a local scan), the mask changing there too */
        memcpy(g1, g0, sizeof g1);
        memcpy(m1, m0, sizeof m1);
        const int bx = (int)(urand() * (W - 30)), bw = 10 + (int)(urand() * 20);
        surface(g0, m0, 10 + step * 3, 4);
        for (int y = 0; y < H; y++)
            for (int x = 0; x < W; x++)
                if (x < bx || x >= bx + bw) g0[y * W + x] = g1[y * W + x], m0[y * W + x] = m1[y * W + x];
        ck_assert_int_eq(racs_pack_set_container(whole, g0, W, m0, W), RACS_OK);
        ck_assert_int_eq(racs_pack_update_container(patched, bx, 0, bw, H, g0 + bx, W, m0 + bx, W), RACS_OK);
        same(whole, patched);
    }
    ck_assert_int_ge(placed, 6);
    racs_pack_destroy(whole);
    racs_pack_destroy(patched);
}
END_TEST

START_TEST(test_bad_input_changes_nothing)
{
    static float g[W * H], before[W * H], after[W * H];
    static uint8_t m[W * H];
    surface(g, m, 10, 2);
    racs_pack *pk = make();
    float one = 1;
    ck_assert_int_eq(racs_pack_update_container(pk, 0, 0, 1, 1, &one, 1, NULL, 0), RACS_ESTATE);   /* no container */
    ck_assert_int_eq(racs_pack_set_container(pk, g, W, m, W), RACS_OK);
    ck_assert_int_eq(racs_pack_get_container(pk, before, W), RACS_OK);
    ck_assert_int_eq(racs_pack_update_container(NULL, 0, 0, 1, 1, &one, 1, NULL, 0), RACS_EINVAL);
    ck_assert_int_eq(racs_pack_update_container(pk, 0, 0, 0, 1, &one, 1, NULL, 0), RACS_EINVAL);
    ck_assert_int_eq(racs_pack_update_container(pk, W - 2, 0, 3, 1, g, W, NULL, 0), RACS_ERANGE);
    ck_assert_int_eq(racs_pack_update_container(pk, -1, 0, 1, 1, g, W, NULL, 0), RACS_ERANGE);
    ck_assert_int_eq(racs_pack_update_container(pk, 0, 0, 4, 2, g, 3, NULL, 0), RACS_ESIZE);
    static float bad[W * H];
    memcpy(bad, g, sizeof bad);
    bad[5 * W + 48] = NAN;   /* inside the crucible */
    ck_assert_int_eq(racs_pack_update_container(pk, 40, 0, 20, H, bad + 40, W, m + 40, W), RACS_ENONFINITE);
    static uint8_t none[W * H];
    ck_assert_int_eq(racs_pack_update_container(pk, 0, 0, W, H, g, W, none, W), RACS_EDEGENERATE);
    ck_assert_int_eq(racs_pack_get_container(pk, after, W), RACS_OK);
    ck_assert(memcmp(before, after, sizeof before) == 0);
    racs_pack_destroy(pk);
    /* a cylinder derived from the mask cannot follow a changed mask */
    racs_pack_config c = racs_pack_config_default();
    c.width = W, c.height = H, c.cell_mm = 2, c.item_max = 16;
    racs_pack *free_cyl = NULL;
    ck_assert_int_eq(racs_pack_create(&c, &free_cyl), RACS_OK);
    ck_assert_int_eq(racs_pack_set_container(free_cyl, g, W, m, W), RACS_OK);
    ck_assert_int_eq(racs_pack_update_container(free_cyl, 0, 0, W, H, g, W, NULL, 0), RACS_ESTATE);
    ck_assert_int_eq(racs_pack_update_container(free_cyl, 0, 0, W, H, g, W, m, W), RACS_OK);   /* same mask: fine */
    racs_pack_destroy(free_cyl);
}
END_TEST

int main(void)
{
    Suite *s = suite_create("pack_update");
    TCase *tc = tcase_create("core");
    tcase_set_timeout(tc, 60);
    tcase_add_test(tc, test_patched_equals_set_whole);
    tcase_add_test(tc, test_bad_input_changes_nothing);
    suite_add_tcase(s, tc);
    return racs_test_run(s);
}
