/* The VTE packer: exact first contact, the rules, bad input, and the fast
 * search agreeing with brute force. */
#include "racs_test.h"
#include "racs/racs.h"
#include "pack_internal.h" /* the rendered orientations */

#include <math.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

static racs_pack *make2d(int W, double dh, double settle)
{
    racs_pack_config c = racs_pack_config_default();
    c.width = W; c.height = 1; c.cell_mm = 2.0; c.item_max = 24; c.dh_mm = dh; c.settle_deg = settle;
    racs_pack *pk = NULL;
    ck_assert_int_eq(racs_pack_create(&c, &pk), RACS_OK);
    return pk;
}

static void flat_item(int w, float thick, float *b, float *t)
{
    for (int i = 0; i < w; i++) { b[i] = 0.0f; t[i] = thick; }
}

START_TEST(test_config_and_create_errors)
{
    racs_pack_config c = racs_pack_config_default();
    racs_pack *pk = NULL;
    racs_pack_destroy(NULL);
    c.width = 0;
    ck_assert_int_eq(racs_pack_create(&c, &pk), RACS_EINVAL);
    c = racs_pack_config_default();
    c.dh_mm = NAN;
    ck_assert_int_eq(racs_pack_create(&c, &pk), RACS_ENONFINITE);
    c = racs_pack_config_default();
    c.cost = (racs_pack_cost)99;
    ck_assert_int_eq(racs_pack_create(&c, &pk), RACS_EINVAL);
    c = racs_pack_config_default();
    c.space = RACS_PACK_ANNULUS, c.annulus_mm = -1;   /* as racs_pack_set_space refuses it */
    ck_assert_int_eq(racs_pack_create(&c, &pk), RACS_ERANGE);
    ck_assert_ptr_null(pk);
    char buf[1024];
    ck_assert_uint_le(racs_pack_config_size(), sizeof buf);
    racs_pack_config_init(buf);
    double v = 0;
    ck_assert_int_eq(racs_pack_config_set(buf, "dh_mm", 12.5), RACS_OK);
    ck_assert_int_eq(racs_pack_config_get(buf, "dh_mm", &v), RACS_OK);
    ck_assert(v == 12.5);
    ck_assert_int_eq(racs_pack_config_set(buf, "cost", 4), RACS_OK);
    ck_assert_int_eq(racs_pack_config_get(buf, "cost", &v), RACS_OK);
    ck_assert(v == 4);
    ck_assert_int_eq(racs_pack_config_set(buf, "nonsense", 1), RACS_ENOTFOUND);
    ck_assert_int_eq(racs_pack_config_set(buf, "width", 2.5), RACS_ERANGE);
    ck_assert_int_eq(racs_pack_config_set(buf, "dh_mm", INFINITY), RACS_ENONFINITE);
    ck_assert_str_eq(racs_pack_cost_name(RACS_PACK_FIRST_DESCENT), "first_descent");
    ck_assert_ptr_null(racs_pack_cost_name(RACS_PACK_COST_COUNT_));
}
END_TEST

START_TEST(test_rotation_sets)
{
    racs_pack_config c = racs_pack_config_default();
    c.tilt_max_deg = 15; c.tilt_step_deg = 5;
    racs_pack *pk;
    ck_assert_int_eq(racs_pack_create(&c, &pk), RACS_OK);
    ck_assert_int_eq(racs_pack_orientation_count(pk), 7); /* 0, +-5, +-10, +-15 */
    double y, t, a, mx = 0;
    for (int i = 0; i < 7; i++) {
        ck_assert_int_eq(racs_pack_orientation(pk, i, &y, &t, &a), RACS_OK);
        if (fabs(t) > mx) mx = fabs(t);
    }
    ck_assert(mx == 15.0);
    ck_assert_int_eq(racs_pack_orientation(pk, 7, &y, &t, &a), RACS_ERANGE);
    racs_pack_destroy(pk);
    c.width = c.height = 50; c.yaw_steps = 4; c.tilt_max_deg = 30; c.tilt_step_deg = 15; c.tilt_azimuths = 6;
    ck_assert_int_eq(racs_pack_create(&c, &pk), RACS_OK);
    ck_assert_int_eq(racs_pack_orientation_count(pk), 4 * (1 + 2 * 6));
    for (int i = 0; i < racs_pack_orientation_count(pk); i++) {
        racs_pack_orientation(pk, i, &y, &t, &a);
        ck_assert(t <= 30.0); /* inside the wrist's 30 deg cone */
    }
    racs_pack_destroy(pk);
}
END_TEST

/* 2-D rotation samples the rotated item at the column centres, as the
 * identity raster does: a 20 x 10 mm rectangle tilted 15 deg has, in each
 * column, exactly the extent of the rotated rectangle on the column's
 * centre line (corners and edges intersected here independently); and over
 * random polygons the rendered area stays within 3 % of the polygons'
 * (splatting points kept each column's extremes across its width: +4-6 %). */
START_TEST(test_2d_rotation_samples_column_centres)
{
    racs_pack_config c = racs_pack_config_default();
    c.width = 120; c.item_max = 40; c.tilt_max_deg = 15; c.tilt_step_deg = 5; c.dh_mm = 0;
    racs_pack *pk;
    ck_assert_int_eq(racs_pack_create(&c, &pk), RACS_OK);
    float g[120] = { 0 };
    ck_assert_int_eq(racs_pack_set_container(pk, g, 120, NULL, 0), RACS_OK);
    float b[40], t[40];
    uint8_t m[40];
    flat_item(10, 10.0f, b, t);
    racs_pack_result r;
    ck_assert_int_eq(racs_pack_place(pk, 10, 1, b, t, 10, NULL, 0, &r), RACS_OK);
    int checked = 0;
    for (int oi = 1; oi < pk->n_orient; oi++) {
        const pk_orient *o = &pk->orient[oi];
        const double a = o->tilt * 3.14159265358979323846 / 180.0, ca = cos(a), sa = sin(a);
        /* corners (u, zz) about the centre (zc = 5): x = ca u + sa zz, z = -sa u + ca zz */
        const double us[4] = { -10, 10, 10, -10 }, zs[4] = { -5, -5, 5, 5 };
        double px[4], pz[4], xmin = 1e9, xmax = -1e9;
        for (int k = 0; k < 4; k++) {
            px[k] = ca * us[k] + sa * zs[k];
            pz[k] = -sa * us[k] + ca * zs[k];
            if (px[k] < xmin) xmin = px[k];
            if (px[k] > xmax) xmax = px[k];
        }
        int expected = 0;
        const pk_cell *cl = pk->cells + o->cells;
        for (int i = 0; i < o->n; i++) {
            const double X = (cl[i].dx + 0.5 - o->ox) * 2.0;
            double lo = 1e9, hi = -1e9;
            for (int k = 0; k < 4; k++) {
                const int j = (k + 1) % 4;
                if ((px[k] - X) * (px[j] - X) > 0 || px[k] == px[j]) continue;
                const double z = pz[k] + (pz[j] - pz[k]) * (X - px[k]) / (px[j] - px[k]);
                if (z < lo) lo = z;
                if (z > hi) hi = z;
            }
            ck_assert(lo <= hi);
            ck_assert(fabs(cl[i].b - (lo + 5.0)) < 1e-4);
            ck_assert(fabs(cl[i].t - (hi + 5.0)) < 1e-4);
            checked++;
        }
        /* every column whose centre line crosses the rectangle is there */
        for (int k = -60; k < 60; k++) {
            const double X = (k + 0.5 - o->ox) * 2.0;
            if (X > xmin + 1e-9 && X < xmax - 1e-9) expected++;
        }
        ck_assert_int_eq(o->n, expected);
    }
    ck_assert_int_ge(checked, 6 * 10);
    /* random polygons: rendered area / polygon area at the largest tilts */
    uint64_t s = 99;
    double ratio = 0;
    const int n = 200;
    for (int k = 0; k < n; k++) {
        int w;
        double area;
        ck_assert_int_eq(racs_pack_sim_polygon(&s, 19, 76, 2.0, 40, b, t, m, &w, &area), RACS_OK);
        int rc = racs_pack_place(pk, w, 1, b, t, (size_t)w, m, (size_t)w, &r); /* renders every orientation */
        ck_assert(rc == RACS_OK || rc == RACS_ENOTFOUND);
        const pk_orient *o = &pk->orient[pk->n_orient - 1];
        ck_assert(fabs(o->tilt) == 15.0);
        const pk_cell *cl = pk->cells + o->cells;
        double ar = 0;
        for (int i = 0; i < o->n; i++) ar += 2.0 * ((double)cl[i].t - cl[i].b);
        ratio += ar / area / n;
    }
    ck_assert(ratio > 1.0 && ratio < 1.03);
    racs_pack_destroy(pk);
}
END_TEST

START_TEST(test_exact_first_contact_and_commit)
{
    racs_pack *pk = make2d(8, 0, 0);
    const float ground[8] = { 5, 5, 5, 0, 0, 0, 5, 5 };
    ck_assert_int_eq(racs_pack_set_container(pk, ground, 8, NULL, 0), RACS_OK);
    float b[3], t[3];
    flat_item(3, 2.0f, b, t);
    racs_pack_result r;
    ck_assert_int_eq(racs_pack_place(pk, 3, 1, b, t, 3, NULL, 0, &r), RACS_OK);
    ck_assert_int_eq(r.placed, 1);
    ck_assert_int_eq(r.cell_x, 3);           /* into the pit: lowest fit */
    ck_assert(fabs(r.bottom_mm) < 1e-6);
    ck_assert_int_eq(r.contacts, 3);
    ck_assert(fabs(r.excess) < 1e-9);
    ck_assert(fabs(r.x_mm - 9.0) < 1e-9);  /* item centre: cells 3..5 at 2 mm */
    float nb[3] = { 0, NAN, 0 };
    ck_assert_int_eq(racs_pack_place(pk, 3, 1, nb, t, 3, NULL, 0, NULL), RACS_ENONFINITE);
    ck_assert_int_eq(racs_pack_commit(pk), RACS_OK);  /* the bad call lost nothing */
    ck_assert_int_eq(racs_pack_commit(pk), RACS_ESTATE); /* once */
    float out[8];
    racs_pack_get_container(pk, out, 8);
    const float want[8] = { 5, 5, 5, 2, 2, 2, 5, 5 };
    for (int i = 0; i < 8; i++) ck_assert(out[i] == want[i]);
    racs_pack_destroy(pk);
}
END_TEST

START_TEST(test_first_contact_is_max_over_footprint)
{
    /* a V-shaped bottom on a sloped ground: z = max(ground - bottom), the excess is the gap */
    racs_pack *pk = make2d(3, 0, 0);
    const float ground[3] = { 10, 12, 14 };
    ck_assert_int_eq(racs_pack_set_container(pk, ground, 3, NULL, 0), RACS_OK);
    float b[3] = { 0, -3, 0 }, t[3] = { 4, 4, 4 };
    racs_pack_config c = racs_pack_config_default();
    (void)c;
    racs_pack_result r;
    racs_pack_destroy(pk);
    pk = make2d(3, 0, 0);
    racs_pack_set_container(pk, ground, 3, NULL, 0);
    /* require_stable off: this is about the approach only */
    char cfg[1024];
    racs_pack_config_init(cfg);
    racs_pack_config *pc = (racs_pack_config *)cfg;
    pc->width = 3; pc->height = 1; pc->item_max = 8; pc->require_stable = 0; pc->dh_mm = 0;
    racs_pack *p2;
    ck_assert_int_eq(racs_pack_create(pc, &p2), RACS_OK);
    racs_pack_set_container(p2, ground, 3, NULL, 0);
    ck_assert_int_eq(racs_pack_place(p2, 3, 1, b, t, 3, NULL, 0, &r), RACS_OK);
    /* ground - bottom = 10, 15, 14 -> z = 15; the item's lowest point rests at 12 */
    ck_assert(fabs(r.bottom_mm - 12.0) < 1e-5);
    /* gaps: 15+0-10 = 5, 15-3-12 = 0, 15+0-14 = 1 -> 6 mm x 2 mm cells */
    ck_assert(fabs(r.excess - 12.0) < 1e-4);
    racs_pack_destroy(p2);
    racs_pack_destroy(pk);
}
END_TEST

START_TEST(test_bad_input_leaves_container)
{
    racs_pack *pk = make2d(10, 0, 0);
    float b[30], t[30];
    flat_item(30, 3.0f, b, t);
    racs_pack_result r;
    memset(&r, 0x5a, sizeof r);
    racs_pack_result r0 = r;
    ck_assert_int_eq(racs_pack_place(pk, 3, 1, b, t, 3, NULL, 0, &r), RACS_ESTATE); /* no container yet */
    float g[10] = { 1, 2, 3, 4, 5, 6, 7, 8, 9, 10 }, bad[10], out[10];
    ck_assert_int_eq(racs_pack_set_container(pk, g, 10, NULL, 0), RACS_OK);
    memcpy(bad, g, sizeof g);
    bad[4] = NAN;
    ck_assert_int_eq(racs_pack_set_container(pk, bad, 10, NULL, 0), RACS_ENONFINITE);
    uint8_t none[10] = { 0 };
    ck_assert_int_eq(racs_pack_set_container(pk, g, 10, none, 10), RACS_EDEGENERATE);
    ck_assert_int_eq(racs_pack_set_container(pk, g, 5, NULL, 0), RACS_ESIZE);
    racs_pack_get_container(pk, out, 10);
    ck_assert_int_eq(memcmp(out, g, sizeof g), 0);
    ck_assert_int_eq(racs_pack_place(pk, 25, 1, b, t, 30, NULL, 0, &r), RACS_ESIZE);  /* > item_max */
    ck_assert_int_eq(racs_pack_place(pk, 3, 1, b, t, 2, NULL, 0, &r), RACS_ESIZE);   /* stride */
    ck_assert_int_eq(racs_pack_place(pk, 0, 1, b, t, 3, NULL, 0, &r), RACS_EINVAL);
    b[1] = NAN;
    ck_assert_int_eq(racs_pack_place(pk, 3, 1, b, t, 3, NULL, 0, &r), RACS_ENONFINITE);
    b[1] = 5.0f; /* above its top */
    ck_assert_int_eq(racs_pack_place(pk, 3, 1, b, t, 3, NULL, 0, &r), RACS_EINVAL);
    b[1] = 0.0f;
    uint8_t m[3] = { 0, 0, 0 };
    ck_assert_int_eq(racs_pack_place(pk, 3, 1, b, t, 3, m, 3, &r), RACS_EDEGENERATE);
    ck_assert_int_eq(memcmp(&r, &r0, sizeof r), 0);   /* out untouched */
    ck_assert_int_eq(racs_pack_commit(pk), RACS_ESTATE);
    racs_pack_get_container(pk, out, 10);
    ck_assert_int_eq(memcmp(out, g, sizeof g), 0);
    racs_pack_destroy(pk);
    /* an item wider than the container */
    pk = make2d(4, 0, 0);
    ck_assert_int_eq(racs_pack_set_container(pk, g, 4, NULL, 0), RACS_OK);
    ck_assert_int_eq(racs_pack_place(pk, 6, 1, b, t, 6, NULL, 0, &r), RACS_ESIZE);
    racs_pack_destroy(pk);
}
END_TEST

START_TEST(test_unstable_single_contact_rejected)
{
    racs_pack *pk = make2d(3, 0, 0);
    const float g[3] = { 10, 0, 0 }; /* the item can only rest on the left spike */
    racs_pack_set_container(pk, g, 3, NULL, 0);
    float b[3], t[3];
    flat_item(3, 2, b, t);
    racs_pack_result r;
    ck_assert_int_eq(racs_pack_place(pk, 3, 1, b, t, 3, NULL, 0, &r), RACS_ENOTFOUND);
    ck_assert_int_eq(r.placed, 0);
    ck_assert_int_eq(r.reason, RACS_PACK_REJECT_UNSTABLE);
    ck_assert_int_eq(racs_pack_commit(pk), RACS_ESTATE);
    /* two spikes straddling the centre of mass: 2-point contact, stable */
    const float g2[3] = { 10, 0, 10 };
    racs_pack_set_container(pk, g2, 3, NULL, 0);
    ck_assert_int_eq(racs_pack_place(pk, 3, 1, b, t, 3, NULL, 0, &r), RACS_OK);
    ck_assert_int_eq(r.contacts, 2);
    racs_pack_destroy(pk);
}
END_TEST

START_TEST(test_dh_rejection_is_bulk_fill_signal)
{
    float g[40];
    for (int i = 0; i < 40; i++) g[i] = i < 12 ? 0.0f : 100.0f; /* a 24 mm pit, a high plateau */
    float b[20], t[20];
    flat_item(20, 5, b, t);
    racs_pack_result r;
    racs_pack *pk = make2d(40, 40.0, 0);
    racs_pack_set_container(pk, g, 40, NULL, 0);
    ck_assert(racs_pack_sector_low(pk) == 0.0);
    ck_assert_int_eq(racs_pack_place(pk, 20, 1, b, t, 20, NULL, 0, &r), RACS_ENOTFOUND);
    ck_assert_int_eq(r.reason, RACS_PACK_REJECT_DH);
    racs_pack_destroy(pk);
    pk = make2d(40, 0, 0); /* no dh: it goes on the plateau */
    racs_pack_set_container(pk, g, 40, NULL, 0);
    ck_assert_int_eq(racs_pack_place(pk, 20, 1, b, t, 20, NULL, 0, &r), RACS_OK);
    ck_assert(fabs(r.bottom_mm - 100.0) < 1e-6);
    racs_pack_destroy(pk);
}
END_TEST

START_TEST(test_crown_and_wall)
{
    racs_pack_config c = racs_pack_config_default();
    c.width = 20; c.height = 1; c.item_max = 20; c.dh_mm = 0; c.settle_deg = 0;
    c.crown_rim_mm = 50.0;
    racs_pack *pk;
    ck_assert_int_eq(racs_pack_create(&c, &pk), RACS_OK);
    float g[20] = { 0 }, b[20], t[20];
    racs_pack_set_container(pk, g, 20, NULL, 0);
    racs_pack_result r;
    flat_item(5, 60, b, t);
    ck_assert_int_eq(racs_pack_place(pk, 5, 1, b, t, 5, NULL, 0, &r), RACS_ENOTFOUND);
    ck_assert_int_eq(r.reason, RACS_PACK_REJECT_CROWN);
    flat_item(5, 40, b, t);
    ck_assert_int_eq(racs_pack_place(pk, 5, 1, b, t, 5, NULL, 0, &r), RACS_OK);
    ck_assert_int_eq(r.cell_x, 0); /* ties go to the first position */
    racs_pack_destroy(pk);
    /* planar wall contact forbidden: the same item now keeps off the wall */
    c.crown_rim_mm = 0; c.wall_contact_max = 5.0;
    ck_assert_int_eq(racs_pack_create(&c, &pk), RACS_OK);
    racs_pack_set_container(pk, g, 20, NULL, 0);
    ck_assert_int_eq(racs_pack_place(pk, 5, 1, b, t, 5, NULL, 0, &r), RACS_OK);
    ck_assert_int_eq(r.cell_x, 1);
    flat_item(20, 40, b, t);   /* wall to wall: no way to avoid it */
    ck_assert_int_eq(racs_pack_place(pk, 20, 1, b, t, 20, NULL, 0, &r), RACS_ENOTFOUND);
    ck_assert_int_eq(r.reason, RACS_PACK_REJECT_WALL);
    racs_pack_destroy(pk);
}
END_TEST

START_TEST(test_cylinder_and_annulus)
{
    ck_assert(fabs(racs_pack_crucible_diameter_mm(18) - 457.2) < 1e-9);
    ck_assert(fabs(racs_pack_crucible_diameter_mm(36) - 914.4) < 1e-9);
    enum { N = 60 };
    static uint8_t mask[N * N];
    static float g[N * N];
    ck_assert_int_eq(racs_pack_mask_cylinder(100.0, 2.0, N, N, mask, N), RACS_OK);
    long in = 0;
    for (int i = 0; i < N * N; i++) in += mask[i];
    ck_assert(fabs(in - 3.14159265 * 25 * 25) < 60);  /* pi r^2 in cells */
    racs_pack_config c = racs_pack_config_default();
    c.width = c.height = N; c.item_max = 8; c.dh_mm = 0; c.contact_tol_mm = 2; c.settle_deg = 0;
    c.space = RACS_PACK_ANNULUS; c.annulus_mm = 12.0;
    /* a pit in the middle: the lowest place of the whole crucible, outside the annulus */
    for (int y = 0; y < N; y++)
        for (int x = 0; x < N; x++) {
            const double rx = x + 0.5 - N / 2.0, ry = y + 0.5 - N / 2.0;
            g[y * N + x] = rx * rx + ry * ry < 8 * 8 ? 0.f : 10.f;
        }
    racs_pack *pk;
    ck_assert_int_eq(racs_pack_create(&c, &pk), RACS_OK);
    ck_assert_int_eq(racs_pack_set_container(pk, g, N, mask, N), RACS_OK);
    float b[16], t[16];
    for (int i = 0; i < 16; i++) { b[i] = 0; t[i] = 4; }
    racs_pack_result r;
    ck_assert_int_eq(racs_pack_place(pk, 4, 4, b, t, 4, NULL, 0, &r), RACS_OK);
    double dx = r.x_mm - N, dy = r.y_mm - N; /* centre of the grid is at N cells * 2 mm / 2 */
    double d = sqrt(dx * dx + dy * dy);
    ck_assert(d >= 50.0 - 12.0 - 1e-9);
    ck_assert(d <= 50.0);
    ck_assert(fabs(r.bottom_mm - 10.0) < 1e-6);
    /* the crown phase: the same handle searches the whole crucible and finds the pit */
    ck_assert_int_eq(racs_pack_set_space(pk, RACS_PACK_WHOLE, 0), RACS_OK);
    ck_assert_int_eq(racs_pack_place(pk, 4, 4, b, t, 4, NULL, 0, &r), RACS_OK);
    dx = r.x_mm - N, dy = r.y_mm - N;
    ck_assert(sqrt(dx * dx + dy * dy) < 16.0);
    ck_assert(fabs(r.bottom_mm) < 1e-6);
    /* back to the annulus: on the ring again */
    ck_assert_int_eq(racs_pack_set_space(pk, RACS_PACK_ANNULUS, 12.0), RACS_OK);
    ck_assert_int_eq(racs_pack_place(pk, 4, 4, b, t, 4, NULL, 0, &r), RACS_OK);
    ck_assert(fabs(r.bottom_mm - 10.0) < 1e-6);
    /* bad arguments change nothing: the search stays in the 12 mm annulus */
    ck_assert_int_eq(racs_pack_set_space(pk, (racs_pack_space)7, 12.0), RACS_EINVAL);
    ck_assert_int_eq(racs_pack_set_space(pk, RACS_PACK_ANNULUS, NAN), RACS_ENONFINITE);
    ck_assert_int_eq(racs_pack_set_space(pk, RACS_PACK_ANNULUS, -1.0), RACS_ERANGE);
    ck_assert_int_eq(racs_pack_set_space(pk, RACS_PACK_ANNULUS, 1e9), RACS_OK);   /* wider than the crucible: whole */
    ck_assert_int_eq(racs_pack_set_space(pk, RACS_PACK_ANNULUS, 12.0), RACS_OK);
    ck_assert_int_eq(racs_pack_set_space(NULL, RACS_PACK_WHOLE, 0), RACS_EINVAL);
    ck_assert_int_eq(racs_pack_place(pk, 4, 4, b, t, 4, NULL, 0, &r), RACS_OK);
    ck_assert(fabs(r.bottom_mm - 10.0) < 1e-6);
    /* the width counts: a 40 mm annulus reaches the pit (r < 16 mm) */
    ck_assert_int_eq(racs_pack_set_space(pk, RACS_PACK_ANNULUS, 40.0), RACS_OK);
    ck_assert_int_eq(racs_pack_place(pk, 4, 4, b, t, 4, NULL, 0, &r), RACS_OK);
    ck_assert(fabs(r.bottom_mm) < 1e-6);
    /* and at 12 mm again: on the ring, the pending placement still commits */
    ck_assert_int_eq(racs_pack_set_space(pk, RACS_PACK_ANNULUS, 12.0), RACS_OK);
    ck_assert_int_eq(racs_pack_commit(pk), RACS_OK);
    ck_assert_int_eq(racs_pack_place(pk, 4, 4, b, t, 4, NULL, 0, &r), RACS_OK);
    dx = r.x_mm - N, dy = r.y_mm - N;
    d = sqrt(dx * dx + dy * dy);
    ck_assert(d >= 50.0 - 12.0 - 1e-9 && d <= 50.0);
    racs_pack_destroy(pk);
}
END_TEST

/* Random rough ground and random nuggets: fast and brute-force pick the same. */
/* Places 4 items with the fast search and brute force on the same states;
 * returns how many were placed (a comparison of rejections alone would not
 * exercise the cost). */
static int compare_fast_brute(int dim, int cost, int wrist, uint64_t seed)
{
    const int N = dim == 3 ? 48 : 120;
    racs_pack_config c = racs_pack_config_default();
    c.width = N; c.height = dim == 3 ? N : 1; c.cell_mm = 2.0; c.item_max = 40; c.cost = (racs_pack_cost)cost;
    c.dh_mm = cost == RACS_PACK_LOWEST ? 0 : 40; c.contact_tol_mm = 2.0; c.settle_deg = 7.5;
    c.yaw_steps = wrist ? 2 : 1; c.tilt_max_deg = wrist ? (dim == 3 ? 30 : 15) : 0;
    c.tilt_step_deg = dim == 3 ? 15 : 5; c.tilt_azimuths = 3;
    /* on this ground (0-30 mm noise) the mean gap under an item is ~10 mm: first fit's limit must allow it */
    c.first_fit_gap_mm = 12.0;
    racs_pack *fast, *brute;
    ck_assert_int_eq(racs_pack_create(&c, &fast), RACS_OK);
    c.exhaustive = 2;
    ck_assert_int_eq(racs_pack_create(&c, &brute), RACS_OK);
    static float g[48 * 48 > 120 ? 48 * 48 : 120];
    static uint8_t mask[48 * 48];
    uint64_t s = seed;
    for (int i = 0; i < N * (dim == 3 ? N : 1); i++) g[i] = (float)(30.0 * racs_pack_sim_uniform(&s));
    const uint8_t *mp = NULL;
    if (dim == 3) { racs_pack_mask_cylinder(96.0, 2.0, N, N, mask, N); mp = mask; }
    ck_assert_int_eq(racs_pack_set_container(fast, g, N, mp, N), RACS_OK);
    ck_assert_int_eq(racs_pack_set_container(brute, g, N, mp, N), RACS_OK);
    static float b[40 * 40], t[40 * 40];
    static uint8_t m[40 * 40];
    int placed = 0;
    for (int k = 0; k < 4; k++) {
        int w, h = 1;
        double a;
        if (dim == 3) ck_assert_int_eq(racs_pack_sim_nugget(&s, 40.0, 2.0, 40, b, t, m, &w, &h, &a, NULL), RACS_OK);
        else ck_assert_int_eq(racs_pack_sim_polygon(&s, 19, 76, 2.0, 40, b, t, m, &w, &a), RACS_OK);
        racs_pack_result rf, rb;
        int cf = racs_pack_place(fast, w, h, b, t, (size_t)w, m, (size_t)w, &rf);
        int cb = racs_pack_place(brute, w, h, b, t, (size_t)w, m, (size_t)w, &rb);
        ck_assert_int_eq(cf, cb);
        if (cf == RACS_OK) {
            ck_assert_same_placement(rf, rb);
            ck_assert(rf.z_mm == rb.z_mm);
            ck_assert_int_le(rf.evaluations, rb.evaluations);
            ck_assert_int_eq(racs_pack_commit(fast), RACS_OK);
            ck_assert_int_eq(racs_pack_commit(brute), RACS_OK);
            placed++;
        } else {
            ck_assert_int_eq(rf.reason, rb.reason);
        }
    }
    float gf[48 * 48], gb[48 * 48];
    racs_pack_get_container(fast, gf, N);
    racs_pack_get_container(brute, gb, N);
    ck_assert_int_eq(memcmp(gf, gb, sizeof(float) * (size_t)N * (dim == 3 ? N : 1)), 0);
    racs_pack_destroy(fast);
    racs_pack_destroy(brute);
    return placed;
}

/* splitmix64, as a uniform double in [0, 1) */
static double uniform01(uint64_t *s)
{
    uint64_t z = (*s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return (double)((z ^ (z >> 31)) >> 11) / 9007199254740992.0;
}

/* 3-D rotations keep the item's volume: appendix-H nuggets at 1 mm, the
 * render's lengths (the rotated solid's volume over each footprint cell's
 * square / cell^2, slivers over cells outside the footprint included)
 * summed against the item's column volume, over three orientation sets:
 * the 3-dof wrist's 52 (40 nuggets), a denser 147 (7 yaws, tilts 7.5..30
 * deg, 5 azimuths; 40 nuggets) and 1000 random rotations (tilts up to 90
 * deg; 20 nuggets x 50). The identity's lengths are its columns; every
 * other render's sum is the volume up to rounding, so the bound is 1e-5
 * of it (measured: worst 2e-7; sampled on the centre lines instead, the
 * denser set's worst was 1.73 %, of nuggets 17-25 cells across). Each
 * length is >= 0. The extents [bottom, top] alone, which also hold the
 * notches a tilted line leaves and re-enters between two steps of the
 * outline, overshoot by 0.94-2.8 % (worst per part), asserted > 0.8 %. The sets are cut into parts, each
 * one check test of its own of 1-4 s CPU (up to 11 s under ASan), so that each
 * runs within the 120 s timeout on a loaded machine: parts of 5-10 s CPU
 * timed out at load 18-19 run at nice 10. */
static const struct { int set, from, to; } volume_part[] = {
    { 0, 0, 10 }, { 0, 10, 20 }, { 0, 20, 30 }, { 0, 30, 40 }, { 1, 0, 5 }, { 1, 5, 10 }, { 1, 10, 15 }, { 1, 15,
    20 }, { 1, 20, 25 }, { 1, 25, 30 }, { 1, 30, 35 }, { 1, 35, 40 }, { 2, 0, 5 }, { 2, 5, 10 }, { 2, 10, 15 }, {
    2, 15, 20 }
};

START_TEST(test_3d_rotation_keeps_volume)
{
    const int set = volume_part[_i].set; /* 0: the wrist's, 1: the denser, 2: random rotations */
    racs_pack_config c = racs_pack_config_default();
    c.width = c.height = 100; c.cell_mm = 1.0; c.item_max = 80; c.dh_mm = 0;
    c.wall_contact_max = 1e12; /* the lengths are rendered for the one rule that reads them */
    c.yaw_steps = set == 1 ? 7 : 4; c.tilt_max_deg = 30; c.tilt_step_deg = set == 1 ? 7.5 : 15;
    c.tilt_azimuths = set == 1 ? 5 : 6;
    racs_pack *pk;
    ck_assert_int_eq(racs_pack_create(&c, &pk), RACS_OK);
    ck_assert_int_eq(racs_pack_orientation_count(pk), set == 1 ? 7 * (1 + 4 * 5) : 4 * (1 + 2 * 6));
    static float g[100 * 100], b[80 * 80], t[80 * 80];
    static uint8_t m[80 * 80];
    ck_assert_int_eq(racs_pack_set_container(pk, g, 100, NULL, 0), RACS_OK);
    uint64_t s = 77 + (uint64_t)set, rot = 991;
    double worst = 0, worst_extent = 0;
    int count = 0;
    for (int k = 0; k < volume_part[_i].to; k++) {
        int w, h;
        double vol;
        ck_assert_int_eq(racs_pack_sim_nugget(&s, 76.0, 1.0, 80, b, t, m, &w, &h, &vol, NULL), RACS_OK);
        if (set == 2) /* random rotations: uniform yaw and azimuth, tilt up to 90 deg */
            for (int oi = 0; oi < 50; oi++) {
                pk_orient *o = &pk->orient[oi];
                o->yaw = 360.0 * uniform01(&rot);
                o->tilt = 90.0 * uniform01(&rot);
                o->az = 360.0 * uniform01(&rot);
                o->mirror = -1; /* each rasterised */
            }
        if (k < volume_part[_i].from) continue; /* another part's */
        racs_pack_result r;
        ck_assert_int_eq(racs_pack_place(pk, w, h, b, t, (size_t)w, m, (size_t)w, &r), RACS_OK);
        for (int oi = 0; oi < (set == 2 ? 50 : pk->n_orient); oi++) {
            const pk_orient *o = &pk->orient[oi];
            const pk_cell *cl = pk->cells + o->cells;
            const float *ln = pk->lens + o->cells;
            ck_assert(o->top_ready); /* never on demand when the lengths are wanted */
            double v = 0, ve = 0;
            for (int i = 0; i < o->n; i++) {
                ck_require_msg(ln[i] >= -1e-4f, "orientation %d cell (%d, %d): length %g", oi, cl[i].dx, cl[i].dy, ln[i]);
                v += ln[i];
                ve += (double)cl[i].t - cl[i].b;
            }
            const double dev = v / vol - 1.0;
            if (o->tilt == 0 && o->yaw == 0) ck_assert_msg(fabs(dev) < 1e-6, "identity off by %g", dev); /* the item */
            ck_assert_msg(fabs(dev) < 1e-5, "nugget %d (%.0f mm^3, %d x %d cells) orientation %d (yaw %g, tilt %g, az %g): volume off by %.5f %%",
                          k, vol, w, h, oi, o->yaw, o->tilt, o->az, 100 * dev);
            if (fabs(dev) > worst) worst = fabs(dev);
            if (fabs(ve / vol - 1.0) > worst_extent) worst_extent = fabs(ve / vol - 1.0);
            count++;
        }
    }
    ck_assert_int_eq(count, (volume_part[_i].to - volume_part[_i].from) * (set == 2 ? 50 : set == 1 ? 147 : 52));
    ck_assert_msg(worst_extent > 0.008, "the extents alone were expected to overshoot (%.3f %%)", 100 * worst_extent);
    fprintf(stderr, "volume: %d orientations, worst %.2g %%; extents alone worst %.3f %%; %.1f s CPU\n", count,
            100 * worst, 100 * worst_extent, (double)clock() / CLOCKS_PER_SEC);
    racs_pack_destroy(pk);
}
END_TEST

/* The lengths are local: a flat box turned by yaw alone has its full
 * thickness over every cell whose square lies inside the turned outline
 * (and whose neighbours are all in the footprint, so it takes no sliver),
 * and its volume summed. */
START_TEST(test_3d_depth_of_a_box)
{
    racs_pack_config c = racs_pack_config_default();
    c.width = c.height = 100; c.cell_mm = 1.0; c.item_max = 40; c.dh_mm = 0;
    c.wall_contact_max = 1e12;
    c.yaw_steps = 7; c.tilt_max_deg = 0;
    racs_pack *pk;
    ck_assert_int_eq(racs_pack_create(&c, &pk), RACS_OK);
    static float g[100 * 100], b[30 * 17], t[30 * 17];
    ck_assert_int_eq(racs_pack_set_container(pk, g, 100, NULL, 0), RACS_OK);
    const int w = 30, h = 17;
    for (int i = 0; i < w * h; i++) { b[i] = 2.0f; t[i] = 7.0f; }
    racs_pack_result r;
    ck_assert_int_eq(racs_pack_place(pk, w, h, b, t, (size_t)w, NULL, 0, &r), RACS_OK);
    int inner = 0;
    for (int oi = 1; oi < pk->n_orient; oi++) {
        const pk_orient *o = &pk->orient[oi];
        const pk_cell *cl = pk->cells + o->cells;
        const float *ln = pk->lens + o->cells;
        const double a = -o->yaw * 3.14159265358979323846 / 180.0, ca = cos(a), sa = sin(a);
        double v = 0;
        static uint8_t listed[100 * 100];
        memset(listed, 0, sizeof listed);
        for (int i = 0; i < o->n; i++) listed[cl[i].dy * 100 + cl[i].dx] = 1;
        for (int i = 0; i < o->n; i++) {
            /* the cell's corners in the item frame (mm from the item's centre, turned about it) */
            int in = 0;
            for (int q = 0; q < 4; q++) {
                const double x = cl[i].dx + (q & 1) - o->ox, y = cl[i].dy + (q >> 1) - o->oy;
                const double u = ca * x - sa * y, vv = sa * x + ca * y;
                in += fabs(u) < 0.5 * w - 1e-6 && fabs(vv) < 0.5 * h - 1e-6;
            }
            int nb = 0; /* listed neighbours: an inner cell next to one left out may take its sliver */
            for (int q = 0; q < 9; q++) {
                const int x = cl[i].dx + q % 3 - 1, y = cl[i].dy + q / 3 - 1;
                nb += x >= 0 && y >= 0 && x < o->w && y < o->h && listed[y * 100 + x];
            }
            if (in == 4 && nb == 9) {
                ck_assert_msg(fabs(ln[i] - 5.0f) < 1e-4f, "yaw %g cell (%d, %d) inside: length %g", o->yaw, cl[i].dx, cl[i].dy, ln[i]);
                inner++;
            }
            ck_assert_msg(ln[i] >= 0.0f && ln[i] < 5.0f * 4, "yaw %g cell (%d, %d): length %g", o->yaw, cl[i].dx, cl[i].dy, ln[i]);
            v += ln[i];
        }
        ck_assert_msg(fabs(v - 5.0 * w * h) < 1e-3, "yaw %g: volume %g of %d", o->yaw, v, 5 * w * h);
    }
    ck_assert_int_gt(inner, 6 * 300);
    racs_pack_destroy(pk);
}
END_TEST

/* The renders' two shortcuts give what rasterising everything gives: a
 * half-turn partner's render is its partner's turned (no rasterising), and
 * the bottoms alone (the triangles facing down), with the tops rendered on
 * demand, are the full render's. Compared cell by cell against the full
 * render of every orientation (wall_contact_max >= 0 renders the tops with
 * the bottoms, and the lengths; mirror -1 rasterises): the extents of the
 * default packer (bottoms alone, half turns), the lengths of one with the
 * lengths (half turns). */
START_TEST(test_3d_render_shortcuts)
{
    racs_pack_config c = racs_pack_config_default();
    c.width = c.height = 200; c.cell_mm = 1.0; c.item_max = 80; c.dh_mm = 0;
    c.yaw_steps = 4; c.tilt_max_deg = 30; c.tilt_step_deg = 15; c.tilt_azimuths = 6;
    racs_pack *fast, *full, *turned;
    ck_assert_int_eq(racs_pack_create(&c, &fast), RACS_OK);
    c.wall_contact_max = 1e9; /* needs the tops and the lengths: rendered with the bottoms */
    ck_assert_int_eq(racs_pack_create(&c, &full), RACS_OK);
    ck_assert_int_eq(racs_pack_create(&c, &turned), RACS_OK);
    int mirrored = 0;
    for (int oi = 0; oi < full->n_orient; oi++) {
        mirrored += full->orient[oi].mirror >= 0;
        full->orient[oi].mirror = -1;
    }
    ck_assert_int_eq(mirrored, 26); /* every orientation but yaw 0 and 90 has an earlier partner */
    static float g[200 * 200], b[80 * 80], t[80 * 80], tb[400 * 400], tt[400 * 400], tl[400 * 400];
    static uint8_t m[80 * 80];
    ck_assert_int_eq(racs_pack_set_container(fast, g, 200, NULL, 0), RACS_OK);
    ck_assert_int_eq(racs_pack_set_container(full, g, 200, NULL, 0), RACS_OK);
    ck_assert_int_eq(racs_pack_set_container(turned, g, 200, NULL, 0), RACS_OK);
    uint64_t s = 123;
    long compared = 0;
    for (int i = 0; i < 400 * 400; i++) tb[i] = tt[i] = tl[i] = NAN; /* each comparison puts its cells back */
    for (int k = 0; k < 6; k++) {
        int w, h;
        double vol;
        ck_assert_int_eq(racs_pack_sim_nugget(&s, 76.0, 1.0, 80, b, t, m, &w, &h, &vol, NULL), RACS_OK);
        racs_pack_result r1, r2, r3;
        ck_assert_int_eq(racs_pack_place(fast, w, h, b, t, (size_t)w, m, (size_t)w, &r1), RACS_OK);
        ck_assert_int_eq(racs_pack_place(full, w, h, b, t, (size_t)w, m, (size_t)w, &r2), RACS_OK);
        ck_assert_int_eq(racs_pack_place(turned, w, h, b, t, (size_t)w, m, (size_t)w, &r3), RACS_OK);
        ck_assert_int_eq(r1.orientation, r2.orientation); /* the same search on the same renders */
        ck_assert_int_eq(r1.cell_x, r2.cell_x);
        ck_assert_int_eq(r1.cell_y, r2.cell_y);
        ck_assert_int_eq(r3.orientation, r2.orientation);
        for (int oi = 0; oi < fast->n_orient; oi++)
            for (int with_len = 0; with_len <= 1; with_len++) {
                racs_pack *pa = with_len ? turned : fast;
                const pk_orient *a = &pa->orient[oi], *e = &full->orient[oi];
                ck_assert(e->top_ready);
                ck_assert_int_eq(pk_orient_top(pa, oi), RACS_OK);
                ck_assert_int_eq(a->n, e->n);
                ck_assert_int_eq(a->gx, e->gx); ck_assert_int_eq(a->gy, e->gy);
                ck_assert_int_eq(a->w, e->w); ck_assert_int_eq(a->h, e->h);
                ck_assert(fabs(a->ox - e->ox) < 1e-9 && fabs(a->oy - e->oy) < 1e-9);
                ck_assert(fabs(a->com_z - e->com_z) < 1e-9);
                ck_assert(a->tmax == e->tmax);
                const pk_cell *ca = pa->cells + a->cells, *ce = full->cells + e->cells;
                const float *le = full->lens + e->cells, *la = with_len ? pa->lens + a->cells : NULL;
                const int from_identity = with_len && a->mirror >= 0 && pa->orient[a->mirror].yaw == 0 && pa->orient[a->mirror].tilt == 0;
                for (int i = 0; i < e->n; i++) {
                    tb[ce[i].dy * 400 + ce[i].dx] = ce[i].b;
                    tt[ce[i].dy * 400 + ce[i].dx] = ce[i].t;
                    tl[ce[i].dy * 400 + ce[i].dx] = le[i];
                }
                for (int i = 0; i < a->n; i++) {
                    const int q = ca[i].dy * 400 + ca[i].dx;
                    const float l = la ? la[i] : tl[q];
                    /* the identity's half turn is its columns turned, lengths t - b (the rasterised
                     * turn has the smooth solid's depths: the same volume, spread a little otherwise) */
                    const float lx = from_identity ? ca[i].t - ca[i].b : tl[q];
                    ck_require_msg(fabsf(ca[i].b - tb[q]) < 1e-3f && fabsf(ca[i].t - tt[q]) < 1e-3f && fabsf(l - lx) < 1e-3f,
                                  "orientation %d cell (%d, %d): %g..%g length %g, full render %g..%g length %g", oi,
                                  ca[i].dx, ca[i].dy, ca[i].b, ca[i].t, l, tb[q], tt[q], lx);
                    compared++;
                }
                for (int i = 0; i < e->n; i++) tb[ce[i].dy * 400 + ce[i].dx] = tt[ce[i].dy * 400 + ce[i].dx] = tl[ce[i].dy * 400 + ce[i].dx] = NAN;
            }
        ck_assert_int_eq(racs_pack_commit(fast), RACS_OK);
        ck_assert_int_eq(racs_pack_commit(full), RACS_OK);
        ck_assert_int_eq(racs_pack_commit(turned), RACS_OK);
    }
    ck_assert_int_gt(compared, 200000);
    racs_pack_destroy(fast);
    racs_pack_destroy(full);
    racs_pack_destroy(turned);
}
END_TEST

START_TEST(test_fast_equals_brute_3d)
{
    ck_assert_int_ge(compare_fast_brute(3, RACS_PACK_LOWEST, 1, 11 + (uint64_t)_i), 3);
    ck_assert_int_ge(compare_fast_brute(3, RACS_PACK_LOWEST, 0, 21 + (uint64_t)_i), 3);
}
END_TEST

/* Every cost, with and without the wrist, on states where it places: the
 * counts are deterministic (fixed seeds), so they are asserted exactly. */
START_TEST(test_fast_equals_brute_2d_every_cost)
{
    /* placed of 4, [cost][wrist]: first fit (+ descent) rejects one item for its gap limit */
    static const int expect[RACS_PACK_COST_COUNT_][2] = { { 4, 4 }, { 4, 4 }, { 3, 4 }, { 3, 3 }, { 4, 4 },
                                                          { 4, 4 }, { 4, 4 }, { 4, 4 }, { 4, 4 } };
    for (int cost = 0; cost < RACS_PACK_COST_COUNT_; cost++)
        for (int wrist = 0; wrist <= 1; wrist++) {
            int placed = compare_fast_brute(2, cost, wrist, 5 + (uint64_t)cost);
            ck_assert_msg(placed == expect[cost][wrist], "cost %s (wrist %d) placed %d of 4, expected %d",
                          racs_pack_cost_name(cost), wrist, placed, expect[cost][wrist]);
        }
}
END_TEST

START_TEST(test_sim_harness)
{
    uint64_t s = 42, s2 = 42;
    float b[64], t[64], b2[64], t2[64];
    uint8_t m[64], m2[64];
    int w, w2;
    double area, area2;
    for (int k = 0; k < 50; k++) {
        ck_assert_int_eq(racs_pack_sim_polygon(&s, 19, 76, 2.0, 64, b, t, m, &w, &area), RACS_OK);
        ck_assert_int_eq(racs_pack_sim_polygon(&s2, 19, 76, 2.0, 64, b2, t2, m2, &w2, &area2), RACS_OK);
        ck_assert_int_eq(w, w2); /* deterministic */
        ck_assert(area == area2);
        ck_assert_int_le(w, 38 + 1);
        double env = 0;
        for (int i = 0; i < w; i++) if (m[i]) env += (t[i] - b[i]) * 2.0;
        ck_assert(area > 0);
        ck_assert(area < env + 4 * 76.0); /* the raster envelope holds the polygon */
    }
    ck_assert_int_eq(racs_pack_sim_polygon(&s, 19, 76, 2.0, 5, b, t, m, &w, &area), RACS_ESIZE);
    static float nb[40 * 40], nt[40 * 40];
    static uint8_t nm[40 * 40];
    for (int k = 0; k < 30; k++) {
        int h;
        double vol, mass;
        ck_assert_int_eq(racs_pack_sim_nugget(&s, 76.0, 2.0, 40, nb, nt, nm, &w, &h, &vol, &mass), RACS_OK);
        ck_assert(mass <= 548.0 * 1.05);
        ck_assert(mass > 0);
        ck_assert(fabs(vol * 2.33e-3 - mass) < 1e-9);
        ck_assert_int_le(w, 40);
    }
    /* a small 2-D fill: deterministic and Table 4-4's perf index formula */
    racs_pack_config c = racs_pack_config_default();
    c.dh_mm = 0;
    double d1, d2, sig, pres, pack, perf;
    for (int rep = 0; rep < 2; rep++) {
        racs_pack_sim *sim;
        ck_assert_int_eq(racs_pack_sim_create(&c, RACS_PACK_SHAPE_POLYGON, 9, 200.0, 150.0, 60, &sim), RACS_OK);
        racs_pack_sim_run(sim);
        racs_pack_sim_stat(sim, "density_pct", rep ? &d2 : &d1);
        racs_pack_sim_stat(sim, "sigma_dh", &sig);
        racs_pack_sim_stat(sim, "presented", &pres);
        racs_pack_sim_stat(sim, "packed", &pack);
        racs_pack_sim_stat(sim, "perf_index", &perf);
        int32_t hist[41];
        ck_assert_int_eq(racs_pack_sim_histogram(sim, hist, 41), RACS_OK);
        long tot = 0;
        for (int i = 0; i < 41; i++) tot += hist[i];
        ck_assert(tot > 0);
        double x;
        ck_assert_int_eq(racs_pack_sim_stat(sim, "nonsense", &x), RACS_ENOTFOUND);
        /* the last surface alone, recomputed from the packer's surface (200 mm bin: 100 cells) */
        float surf[100];
        ck_assert_int_eq(racs_pack_get_container(racs_pack_sim_packer(sim), surf, 100), RACS_OK);
        double mean = 0, s2 = 0;
        for (int i = 0; i < 100; i++) mean += surf[i] / 100.0;
        for (int i = 0; i < 100; i++) s2 += (surf[i] - mean) * (surf[i] - mean) / 100.0;
        ck_assert_int_eq(racs_pack_sim_stat(sim, "sigma_final_dh", &x), RACS_OK);
        ck_assert_msg(fabs(x - sqrt(s2) / c.cell_mm) < 1e-4, "final %g, recomputed %g", x, sqrt(s2) / c.cell_mm);
        /* the centre cell and the middle 48 mm (76 mm off both walls): parts of the pooled sample */
        double centre, inner;
        ck_assert_int_eq(racs_pack_sim_stat(sim, "sigma_centre_dh", &centre), RACS_OK);
        ck_assert_int_eq(racs_pack_sim_stat(sim, "sigma_inner_dh", &inner), RACS_OK);
        ck_assert(centre > 0 && inner > 0 && x > 0);
        racs_pack_sim_destroy(sim);
    }
    ck_assert(d1 == d2);
    ck_assert(d1 > 50.0 && d1 < 100.0);
    ck_assert(pack <= pres && pack > 10);
    ck_assert(fabs(perf - sig / (d1 * pack / pres)) < 1e-9);
}
END_TEST

int main(void)
{
    Suite *s = suite_create("pack");
    TCase *tc = tcase_create("core");
    tcase_set_timeout(tc, 120);
    tcase_add_test(tc, test_config_and_create_errors);
    tcase_add_test(tc, test_rotation_sets);
    tcase_add_test(tc, test_2d_rotation_samples_column_centres);
    tcase_add_loop_test(tc, test_3d_rotation_keeps_volume, 0, (int)(sizeof volume_part / sizeof volume_part[0]));
    tcase_add_test(tc, test_3d_depth_of_a_box);
    tcase_add_test(tc, test_3d_render_shortcuts);
    tcase_add_test(tc, test_exact_first_contact_and_commit);
    tcase_add_test(tc, test_first_contact_is_max_over_footprint);
    tcase_add_test(tc, test_bad_input_leaves_container);
    tcase_add_test(tc, test_unstable_single_contact_rejected);
    tcase_add_test(tc, test_dh_rejection_is_bulk_fill_signal);
    tcase_add_test(tc, test_crown_and_wall);
    tcase_add_test(tc, test_cylinder_and_annulus);
    tcase_add_loop_test(tc, test_fast_equals_brute_3d, 0, 3);
    tcase_add_test(tc, test_fast_equals_brute_2d_every_cost);
    tcase_add_test(tc, test_sim_harness);
    suite_add_tcase(s, tc);
    return racs_test_run(s);
}
