/* bench-pack: the packer on the thesis' simulations.
 *
 *  1. Table 4-4: every 2-D scheme on random polygons (without and with the
 *     +-15 deg / 5 deg wrist) and random rectangles, in an 18" (457.2 mm)
 *     wide bin at 2 mm (dh = 1 unit), mean over seeds; the Figure 4-15/4-16
 *     histograms go to bench/results/pack_fig4-15.jsonl.
 *  2. 3-D whole-crucible lowest fit with nuggets (appendix H masses), 18" and
 *     36" crucibles, with and without the 3-dof wrist (tilts in a 30 deg cone).
 *  3. Speed: per-placement median in a 36" crucible at 1 mm, whole crucible,
 *     wrist orientations, beside the brute-force search on the same states
 *     (which also checks both pick the same placement).
 * QUICK=1: one seed, fewer rows, shallower fills. */
#define _POSIX_C_SOURCE 200809L /* clock_gettime */
#include "bench.h"
#include "racs/racs.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

/* CPU time of this thread: the machine is shared, so per-placement times
 * are measured in CPU time (wall clock swings with the other jobs). */
static double cpu_now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static int cmp_d(const void *a, const void *b)
{
    double p = *(const double *)a, q = *(const double *)b;
    return (p > q) - (p < q);
}

static double median(double *v, int n)
{
    if (n <= 0) return 0;
    qsort(v, (size_t)n, sizeof *v, cmp_d);
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/* gap_mm: first fit's limit on the mean gap (0: the default, 1 dh = 2 mm);
 * weight: lowest + area's area_weight (0: the default, 1); rejects_out: the
 * rejected items are left out of the container instead of bulk-filled */
typedef struct row { const char *label; int cost; double dh; double gap_mm; double weight; int rejects_out; } row;

static FILE *hist_out;

static void run_2d(racs_bench *b, const char *shape_name, int shape, const row *r, int rotation, int seeds)
{
    double dens = 0, pres = 0, pack = 0, sig = 0, perf = 0, dmax = 0, sig_item = 0, perf_item = 0;
    /* the surface reading over the bin's centre cell, away from the wall, the last surface */
    static const char *const region[3] = { "centre", "inner", "final" };
    double sig_r[3] = { 0, 0, 0 }, perf_r[3] = { 0, 0, 0 };
    double ms[4096];
    int nms = 0;
    int32_t hist[121];
    long hsum[121] = { 0 };
    for (int s = 0; s < seeds; s++) {
        racs_pack_config c = racs_pack_config_default();
        c.cost = (racs_pack_cost)r->cost;
        c.dh_mm = r->dh * 2.0;
        if (r->gap_mm > 0) c.first_fit_gap_mm = r->gap_mm;
        if (r->weight > 0) c.area_weight = r->weight;
        c.tilt_max_deg = rotation ? 15.0 : 0.0;
        c.tilt_step_deg = 5.0;
        racs_pack_sim *sim;
        if (racs_pack_sim_create(&c, shape, 1000 + (uint64_t)s, 457.2, 700.0, 4000, &sim) < 0) {
            fprintf(stderr, "sim create failed\n");
            exit(1);
        }
        if (r->rejects_out) racs_pack_sim_set_bulk_fill(sim, 0);
        while (racs_pack_sim_next(sim) == RACS_OK) {
            double t0 = racs_bench_now();
            racs_pack_sim_place(sim);
            if (nms < 4096) ms[nms++] = 1e3 * (racs_bench_now() - t0);
        }
        double v;
        racs_pack_sim_stat(sim, "density_pct", &v); dens += v;
        racs_pack_sim_stat(sim, "density_max_pct", &v); dmax += v;
        racs_pack_sim_stat(sim, "presented", &v); pres += v;
        racs_pack_sim_stat(sim, "packed", &v); pack += v;
        racs_pack_sim_stat(sim, "sigma_dh", &v); sig += v;
        racs_pack_sim_stat(sim, "perf_index", &v); perf += v;
        /* the other reading of the stability parameter: each packed item's
         * centre of mass about the mean level (docs/pack.md) */
        double d, pr, pk, si;
        racs_pack_sim_stat(sim, "density_pct", &d);
        racs_pack_sim_stat(sim, "presented", &pr);
        racs_pack_sim_stat(sim, "packed", &pk);
        racs_pack_sim_stat(sim, "sigma_item_dh", &si);
        sig_item += si;
        perf_item += d > 0 && pk > 0 ? si / (d * pk / pr) : 0;
        for (int k = 0; k < 3; k++) {
            char name[32];
            snprintf(name, sizeof name, "sigma_%s_dh", region[k]);
            racs_pack_sim_stat(sim, name, &si);
            sig_r[k] += si;
            perf_r[k] += d > 0 && pk > 0 ? si / (d * pk / pr) : 0;
        }
        racs_pack_sim_histogram(sim, hist, 121);
        for (int i = 0; i < 121; i++) hsum[i] += hist[i];
        racs_pack_sim_destroy(sim);
    }
    char p[256];
    snprintf(p, sizeof p, "{\"dim\":2,\"scheme\":\"%s\",\"shapes\":\"%s\",\"rotation\":%s,\"dh\":%g,\"seeds\":%d}",
             r->label, shape_name, rotation ? "true" : "false", r->dh, seeds);
    racs_bench_record(b, p, "density_pct", dens / seeds, "%");
    racs_bench_record(b, p, "density_max_height_pct", dmax / seeds, "%");
    racs_bench_record(b, p, "presented", pres / seeds, "items");
    racs_bench_record(b, p, "packed", pack / seeds, "items");
    racs_bench_record(b, p, "sigma_dh", sig / seeds, "dh");
    racs_bench_record(b, p, "perf_index", perf / seeds, "1");
    racs_bench_record(b, p, "sigma_item_dh", sig_item / seeds, "dh");
    racs_bench_record(b, p, "perf_index_item", perf_item / seeds, "1");
    for (int k = 0; k < 3; k++) {
        char name[48];
        snprintf(name, sizeof name, "sigma_%s_dh", region[k]);
        racs_bench_record(b, p, name, sig_r[k] / seeds, "dh");
        snprintf(name, sizeof name, "perf_index_%s", region[k]);
        racs_bench_record(b, p, name, perf_r[k] / seeds, "1");
    }
    racs_bench_record(b, p, "ms_per_placement_median", median(ms, nms), "ms");
    if (hist_out) {
        fprintf(hist_out, "{\"params\": %s, \"dh_from\": -60, \"counts\": [", p);
        for (int i = 0; i < 121; i++) fprintf(hist_out, "%s%ld", i ? "," : "", hsum[i]);
        fprintf(hist_out, "]}\n");
    }
}

/* 3-D fill; with brute > 0, also times the brute-force search on up to
 * `brute` states spread over the fill (placement 10, then every
 * brute_every-th) and counts disagreements. Per-placement times are CPU
 * time; the speed case also reports the median per quarter of the fill. */
static void run_3d(racs_bench *b, int inches, double cell, int wrist, double depth, int max_items, int brute,
                   int brute_every)
{
    racs_pack_config c = racs_pack_config_default();
    c.cell_mm = cell;
    c.contact_tol_mm = cell;
    c.dh_mm = 0;             /* lowest fit needs no dh (sec. 4.3.4) */
    c.yaw_steps = wrist ? 4 : 1;
    c.tilt_max_deg = wrist ? 30.0 : 0.0;
    c.tilt_step_deg = 15.0;
    c.tilt_azimuths = 6;
    c.settle_deg = 2.5;
    double diam = racs_pack_crucible_diameter_mm(inches);
    racs_pack_sim *sim;
    if (racs_pack_sim_create(&c, RACS_PACK_SHAPE_NUGGET, 7 + (uint64_t)inches, diam, depth, max_items, &sim) < 0) {
        fprintf(stderr, "sim create failed\n");
        exit(1);
    }
    racs_pack *bp = NULL;
    int W = 0, cap = 0;
    float *hb = NULL, *ib = NULL, *it = NULL;
    uint8_t *im = NULL;
    if (brute > 0) {
        racs_pack_config bc = c;
        W = (int)ceil(diam / cell) + 2;
        cap = (int)(76.0 / cell) + 2;
        bc.width = bc.height = W;
        bc.item_max = cap;
        bc.crown_rim_mm = depth;
        bc.exhaustive = 1;
        racs_pack_create(&bc, &bp);
        hb = malloc(sizeof(float) * (size_t)W * W);
        ib = malloc(sizeof(float) * (size_t)cap * cap);
        it = malloc(sizeof(float) * (size_t)cap * cap);
        im = malloc((size_t)cap * cap);
    }
    static double ms[20000], wall[20000], bms[64];
    int nms = 0, nb = 0, disagree = 0;
    uint8_t *mask = NULL;
    if (bp) {
        mask = malloc((size_t)W * W);
        racs_pack_mask_cylinder(diam, cell, W, W, mask, (size_t)W);
    }
    while (racs_pack_sim_next(sim) == RACS_OK) {
        if (bp && nb < brute && nms % brute_every == 10) {
            int w, h;
            racs_pack_get_container(racs_pack_sim_packer(sim), hb, (size_t)W);
            racs_pack_set_container(bp, hb, (size_t)W, mask, (size_t)W);
            racs_pack_sim_item(sim, ib, it, im, cap, &w, &h);
            racs_pack_result rb, rf;
            double t0 = cpu_now();
            int rcb = racs_pack_place(bp, w, h, ib, it, (size_t)cap, im, (size_t)cap, &rb);
            bms[nb++] = 1e3 * (cpu_now() - t0);
            int rcf = racs_pack_place(racs_pack_sim_packer(sim), w, h, ib, it, (size_t)cap, im, (size_t)cap, &rf);
            if (rcb != rcf || (rcb == RACS_OK && (rb.cell_x != rf.cell_x || rb.cell_y != rf.cell_y ||
                                                   rb.orientation != rf.orientation)))
                disagree++;
        }
        double t0 = cpu_now(), w0 = racs_bench_now();
        racs_pack_sim_place(sim);
        if (nms < 20000) { wall[nms] = 1e3 * (racs_bench_now() - w0); ms[nms++] = 1e3 * (cpu_now() - t0); }
    }
    double v;
    char p[256];
    snprintf(p, sizeof p, "{\"dim\":3,\"scheme\":\"lowest\",\"shapes\":\"nuggets\",\"rotation\":%s,"
             "\"crucible_in\":%d,\"cell_mm\":%g,\"depth_mm\":%g}", wrist ? "true" : "false", inches, cell, depth);
    racs_pack_sim_stat(sim, "density_pct", &v); racs_bench_record(b, p, "density_pct", v, "%");
    racs_pack_sim_stat(sim, "density_max_pct", &v); racs_bench_record(b, p, "density_max_height_pct", v, "%");
    racs_pack_sim_stat(sim, "presented", &v); racs_bench_record(b, p, "presented", v, "items");
    racs_pack_sim_stat(sim, "packed", &v); racs_bench_record(b, p, "packed", v, "items");
    racs_pack_sim_stat(sim, "sigma_dh", &v); racs_bench_record(b, p, "sigma_dh", v, "dh");
    racs_pack_sim_stat(sim, "perf_index", &v); racs_bench_record(b, p, "perf_index", v, "1");
    if (brute > 0) {
        /* quarters of the fill in placement order (before sorting for the medians) */
        for (int q = 0; q < 4; q++) {
            char name[64];
            int lo = nms * q / 4, hi = nms * (q + 1) / 4;
            static double part[20000];
            memcpy(part, ms + lo, sizeof(double) * (size_t)(hi - lo));
            snprintf(name, sizeof name, "ms_per_placement_median_q%d", q + 1);
            racs_bench_record(b, p, name, median(part, hi - lo), "ms");
        }
        int over = 0;
        for (int i = 0; i < nms; i++) over += ms[i] > 50.0;
        racs_bench_record(b, p, "placements_over_50ms_pct", nms ? 100.0 * over / nms : 0.0, "%");
        racs_bench_record(b, p, "wall_ms_per_placement_median", median(wall, nms), "ms");
    }
    racs_bench_record(b, p, "ms_per_placement_median", median(ms, nms), "ms");
    if (nms > 0) racs_bench_record(b, p, "ms_per_placement_p90", ms[(int)(0.9 * (nms - 1))], "ms");
    if (nms > 0) racs_bench_record(b, p, "ms_per_placement_max", ms[nms - 1], "ms");
    if (bp) {
        racs_bench_record(b, p, "brute_ms_per_placement", median(bms, nb), "ms");
        racs_bench_record(b, p, "brute_disagreements", disagree, "placements");
        racs_bench_record(b, p, "brute_compared", nb, "placements");
    }
    racs_pack_destroy(bp);
    free(hb); free(ib); free(it); free(im); free(mask);
    racs_pack_sim_destroy(sim);
}

int main(int argc, char **argv)
{
    racs_bench b;
    if (racs_bench_open(&b, "pack", argc, argv) < 0) return 1;
    const char *dir = getenv("RACS_BENCH_RESULTS");
    char path[4096];
    snprintf(path, sizeof path, "%s/pack_fig4-15.jsonl", dir ? dir : RACS_SOURCE_DIR "/bench/results");
    hist_out = fopen(path, "w");
    const char *only = getenv("PACK_ONLY"); /* "2d", "3d" or "speed" for one part */
    const int seeds = b.quick ? 1 : 5;
    const row poly[] = {
        { "lowest", RACS_PACK_LOWEST, 0, 0, 0, 0 }, { "lowest_area", RACS_PACK_LOWEST_AREA, 0, 0, 0, 0 },
        { "first", RACS_PACK_FIRST, 20, 0, 0, 0 }, { "first_descent", RACS_PACK_FIRST_DESCENT, 20, 0, 0, 0 },
        { "area_dh20", RACS_PACK_AREA_DH, 20, 0, 0, 0 }, { "area_dh50", RACS_PACK_AREA_DH, 50, 0, 0, 0 },
        { "area_dh200", RACS_PACK_AREA_DH, 200, 0, 0, 0 }, { "area_scaled", RACS_PACK_AREA_SCALED, 20, 0, 0, 0 },
        /* the other readings (docs/pack.md): first fit with the limit that rejects
         * about what the thesis' rejected (22 / 28 %), lowest + area weight 0.1 */
        { "first_gap20mm", RACS_PACK_FIRST, 20, 20.0, 0, 0 }, { "first_descent_gap20mm", RACS_PACK_FIRST_DESCENT, 20, 20.0, 0, 0 },
        { "lowest_area_w0.1", RACS_PACK_LOWEST_AREA, 0, 0, 0.1, 0 },
        /* the other reading of the bulk fill: rejects left out (docs/pack.md) */
        { "first_gap40mm_rejects_out", RACS_PACK_FIRST, 20, 40.0, 0, 1 },
        { "first_descent_gap40mm_rejects_out", RACS_PACK_FIRST_DESCENT, 20, 40.0, 0, 1 },
        { "area_dh20_rejects_out", RACS_PACK_AREA_DH, 20, 0, 0, 1 }, { "area_dh50_rejects_out", RACS_PACK_AREA_DH, 50, 0, 0, 1 },
        { "area_dh200_rejects_out", RACS_PACK_AREA_DH, 200, 0, 0, 1 },
    };
    const row rect[] = {
        { "lowest", RACS_PACK_LOWEST, 0, 0, 0, 0 }, { "lowest_area", RACS_PACK_LOWEST_AREA, 0, 0, 0, 0 },
        { "first", RACS_PACK_FIRST, 20, 0, 0, 0 }, { "first_descent", RACS_PACK_FIRST_DESCENT, 20, 0, 0, 0 },
        { "area_dh50", RACS_PACK_AREA_DH, 50, 0, 0, 0 }, { "area_scaled", RACS_PACK_AREA_SCALED, 20, 0, 0, 0 },
        { "first_gap20mm", RACS_PACK_FIRST, 20, 20.0, 0, 0 }, { "first_descent_gap20mm", RACS_PACK_FIRST_DESCENT, 20, 20.0, 0, 0 },
        { "lowest_area_w0.1", RACS_PACK_LOWEST_AREA, 0, 0, 0.1, 0 },
        { "first_gap40mm_rejects_out", RACS_PACK_FIRST, 20, 40.0, 0, 1 },
        { "first_descent_gap40mm_rejects_out", RACS_PACK_FIRST_DESCENT, 20, 40.0, 0, 1 },
        { "area_dh50_rejects_out", RACS_PACK_AREA_DH, 50, 0, 0, 1 },
    };
    if (!only || strcmp(only, "2d") == 0) {
        const int np = b.quick ? 2 : (int)(sizeof poly / sizeof poly[0]);
        const int nr = b.quick ? 1 : (int)(sizeof rect / sizeof rect[0]);
        for (int i = 0; i < np; i++) run_2d(&b, "polygons", RACS_PACK_SHAPE_POLYGON, &poly[i], 0, seeds);
        for (int i = 0; i < np; i++) run_2d(&b, "polygons", RACS_PACK_SHAPE_POLYGON, &poly[i], 1, seeds);
        for (int i = 0; i < nr; i++) run_2d(&b, "rectangles", RACS_PACK_SHAPE_RECTANGLE, &rect[i], 0, seeds);
    }
    if (!only || strcmp(only, "3d") == 0) {
        /* density runs at 2 mm (1 mm only for the speed case: a full 36" fill
         * at 1 mm takes too long for a benchmark run) */
        if (b.quick) {
            run_3d(&b, 18, 2.0, 1, 100.0, 150, 0, 1);
        } else {
            for (int in = 18; in <= 36; in += 18)
                for (int wrist = 0; wrist <= 1; wrist++) run_3d(&b, in, 2.0, wrist, 200.0, 20000, 0, 1);
        }
    }
    if (!only || strcmp(only, "speed") == 0) {
        /* the speed case: 36" at 1 mm, whole crucible, wrist, a whole fill
         * (150 mm deep); brute force beside it on states spread over the fill */
        run_3d(&b, 36, 1.0, 1, b.quick ? 110.0 : 150.0, b.quick ? 30 : 20000, b.quick ? 1 : 8, b.quick ? 11 : 250);
    }
    if (hist_out) fclose(hist_out);
    racs_bench_close(&b);
    return 0;
}
