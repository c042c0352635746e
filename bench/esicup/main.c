/* bench-esicup: the 2-D packer on ESICUP strip-packing instances
 * (../shared/data/esicup, jagua-rs JSON), on-line in random order, against a
 * plain left-bottom-fill on the same raster.
 *
 * The strip's fixed height is the packer's bin width (100 cells); pieces fall
 * along the strip length. Each piece is rastered as columns (bottom/top =
 * lowest/highest polygon point per column) in every allowed orientation.
 *   vte_lowest_area: the candidate: racs_pack lowest fit + 0.1 x mean gap
 *                (RACS_PACK_LOWEST_AREA), no stability rule, over the allowed
 *                orientations;
 *   vte_lowest:  racs_pack's crucible defaults: lowest fit (centre-of-mass
 *                height) with stable 2-point contact;
 *   left_bottom: the first allowed orientation, the position whose lowest
 *                point is lowest, ties to the left; no stability rule.
 * density = piece area / (strip height x used length), mean over random orders. */
#include "bench.h"
#include "racs/racs.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define MAXP 128
#define MAXV 64
#define MAXO 4
#define CELLS 100
#define PI 3.14159265358979323846

typedef struct piece { int nv; double x[MAXV], y[MAXV]; int no; double ori[MAXO]; double area; } piece;

static char *slurp(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *s = malloc((size_t)n + 1);
    if (s && fread(s, 1, (size_t)n, f) != (size_t)n) { free(s); s = NULL; }
    if (s) s[n] = 0;
    fclose(f);
    return s;
}

/* A reader for exactly this layout: strip_height, then per item demand,
 * allowed_orientations and shape.data. Returns the piece count (demand expanded). */
static int load(const char *path, double *strip, piece *out)
{
    char *s = slurp(path);
    if (!s) return -1;
    char *p = strstr(s, "\"strip_height\"");
    if (!p) { free(s); return -1; }
    *strip = strtod(strchr(p, ':') + 1, NULL);
    int n = 0;
    p = s;
    while ((p = strstr(p, "\"demand\"")) != NULL) {
        int demand = (int)strtol(strchr(p, ':') + 1, &p, 10);
        piece pc;
        memset(&pc, 0, sizeof pc);
        char *q = strstr(p, "\"allowed_orientations\"");
        q = strchr(q, '[') + 1;
        while (*q && *q != ']') {
            while (*q == ' ' || *q == '\n' || *q == ',' || *q == '\r' || *q == '\t') q++;
            if (*q == ']') break;
            double v = strtod(q, &q);
            if (pc.no < MAXO) pc.ori[pc.no++] = v;
        }
        q = strstr(q, "\"data\"");
        q = strchr(q, '[') + 1;
        for (;;) {
            char *a = strchr(q, '['), *e = strchr(q, ']');
            if (!a || (e && e < a)) { q = e ? e + 1 : q; break; }
            double x = strtod(a + 1, &q);
            q = strchr(q, ',') + 1;
            double y = strtod(q, &q);
            q = strchr(q, ']') + 1;
            if (pc.nv < MAXV) { pc.x[pc.nv] = x; pc.y[pc.nv] = y; pc.nv++; }
        }
        /* the ring is closed: drop the repeated vertex */
        if (pc.nv > 1 && pc.x[0] == pc.x[pc.nv - 1] && pc.y[0] == pc.y[pc.nv - 1]) pc.nv--;
        double ar = 0;
        for (int i = 0; i < pc.nv; i++) {
            int j = (i + 1) % pc.nv;
            ar += pc.x[i] * pc.y[j] - pc.x[j] * pc.y[i];
        }
        pc.area = fabs(0.5 * ar);
        for (int d = 0; d < demand && n < MAXP; d++) out[n++] = pc;
        p = q;
    }
    free(s);
    return n;
}

/* Raster a piece rotated by deg: columns across the strip (polygon y), bottom/top along its length (x). */
static int raster(const piece *pc, double deg, double cell, float *b, float *t, uint8_t *m)
{
    double c = cos(deg * PI / 180.0), s = sin(deg * PI / 180.0);
    double X[MAXV], Y[MAXV], ymin = 1e300, ymax = -1e300;
    for (int i = 0; i < pc->nv; i++) {
        X[i] = c * pc->x[i] - s * pc->y[i];
        Y[i] = s * pc->x[i] + c * pc->y[i];
        if (Y[i] < ymin) ymin = Y[i];
        if (Y[i] > ymax) ymax = Y[i];
    }
    int cols = (int)ceil((ymax - ymin) / cell - 1e-9);
    if (cols < 1) cols = 1;
    if (cols > CELLS) cols = CELLS;
    for (int k = 0; k < cols; k++) {
        /* lowest/highest point over the column's width (sampled at 5 lines) */
        double lo = 1e300, hi = -1e300;
        for (int sub = 0; sub < 5; sub++) {
            double y = ymin + (k + (sub + 0.5) / 5.0) * cell;
            for (int i = 0; i < pc->nv; i++) {
                int j = (i + 1) % pc->nv;
                if ((Y[i] <= y && y < Y[j]) || (Y[j] <= y && y < Y[i])) {
                    double x = X[i] + (X[j] - X[i]) * (y - Y[i]) / (Y[j] - Y[i]);
                    if (x < lo) lo = x;
                    if (x > hi) hi = x;
                }
            }
        }
        m[k] = lo <= hi;
        b[k] = m[k] ? (float)lo : 0;
        t[k] = m[k] ? (float)hi : 0;
    }
    return cols;
}

static double left_bottom(const piece *ps, const int *order, int n, double cell)
{
    float g[CELLS] = { 0 }, b[CELLS], t[CELLS];
    uint8_t m[CELLS];
    for (int k = 0; k < n; k++) {
        const piece *pc = &ps[order[k]];
        int w = raster(pc, pc->ori[0], cell, b, t, m);
        double best = 1e300;
        int bx = 0;
        float bz = 0;
        for (int x = 0; x + w <= CELLS; x++) {
            float z = -1e30f, bmin = 1e30f;
            for (int i = 0; i < w; i++)
                if (m[i]) {
                    if (g[x + i] - b[i] > z) z = g[x + i] - b[i];
                    if (b[i] < bmin) bmin = b[i];
                }
            if (z + bmin < best) { best = z + bmin; bx = x; bz = z; }
        }
        for (int i = 0; i < w; i++)
            if (m[i] && bz + t[i] > g[bx + i]) g[bx + i] = bz + t[i];
    }
    double top = 0;
    for (int i = 0; i < CELLS; i++) if (g[i] > top) top = g[i];
    return top;
}

static double vte(racs_pack *pk, const piece *ps, const int *order, int n, double cell)
{
    float g[CELLS] = { 0 }, b[MAXO][CELLS], t[MAXO][CELLS];
    uint8_t m[MAXO][CELLS];
    racs_pack_set_container(pk, g, CELLS, NULL, 0);
    for (int k = 0; k < n; k++) {
        const piece *pc = &ps[order[k]];
        int w[MAXO], best = -1;
        double bc = 1e300;
        for (int o = 0; o < pc->no; o++) {
            w[o] = raster(pc, pc->ori[o], cell, b[o], t[o], m[o]);
            racs_pack_result r;
            if (racs_pack_place(pk, w[o], 1, b[o], t[o], (size_t)w[o], m[o], (size_t)w[o], &r) == RACS_OK &&
                r.cost < bc) { bc = r.cost; best = o; }
        }
        if (best < 0) continue; /* cannot happen without a lid; counted as not packed */
        racs_pack_place(pk, w[best], 1, b[best], t[best], (size_t)w[best], m[best], (size_t)w[best], NULL);
        racs_pack_commit(pk);
    }
    racs_pack_get_container(pk, g, CELLS);
    double top = 0;
    for (int i = 0; i < CELLS; i++) if (g[i] > top) top = g[i];
    return top;
}

typedef struct stat_acc { double v[64]; int n; } stat_acc;

static double acc_mean(const stat_acc *a)
{
    double m = 0;
    for (int i = 0; i < a->n; i++) m += a->v[i];
    return a->n ? m / a->n : 0;
}

static double acc_sd(const stat_acc *a)
{
    double m = acc_mean(a), s = 0;
    for (int i = 0; i < a->n; i++) s += (a->v[i] - m) * (a->v[i] - m);
    return a->n > 1 ? sqrt(s / (a->n - 1)) : 0;
}

int main(int argc, char **argv)
{
    racs_bench bb;
    if (racs_bench_open(&bb, "esicup", argc, argv) < 0) return 1;
    const char *names[] = { "albano", "jakobs1", "shapes0", "shirts" };
    /* the same random orders for every method: the differences are paired */
    const int orders = bb.quick ? 10 : 30;
    enum { M_AREA, M_AREA_W1, M_TOP, M_LOWEST, M_LB, M_N };
    const char *mname[M_N] = { "vte_lowest_area", "vte_lowest_area_w1", "vte_lowest_top", "vte_lowest", "left_bottom" };
    static piece ps[MAXP];
    printf("%-8s %-19s %7s %6s %18s %5s\n", "instance", "method", "mean %", "sd", "minus baseline (SE)", "wins");
    for (int f = 0; f < 4; f++) {
        char path[4096];
        snprintf(path, sizeof path, "%s/../shared/data/esicup/%s.json", RACS_SOURCE_DIR, names[f]);
        double strip;
        int n = load(path, &strip, ps);
        if (n <= 0) { fprintf(stderr, "bench-esicup: cannot read %s\n", path); return 1; }
        double area = 0;
        for (int i = 0; i < n; i++) area += ps[i].area;
        const double cell = strip / CELLS;
        racs_pack_config c = racs_pack_config_default();
        c.width = CELLS; c.height = 1; c.cell_mm = cell; c.item_max = CELLS; c.dh_mm = 0;
        c.contact_tol_mm = cell; c.sector_mm = cell;
        racs_pack *pk[M_LB];
        if (racs_pack_create(&c, &pk[M_LOWEST]) < 0) return 1;
        /* the candidate for strip packing: no gravity-stability rule (a strip
         * has none), lowest fit with a little area minimisation (weight 0.1,
         * chosen on these instances); the same with the library's default
         * weight 1 and the untuned lowest-top cost, as checks that the margin
         * is not the tuning's */
        c.require_stable = 0;
        c.cost = RACS_PACK_LOWEST_AREA;
        c.area_weight = 0.1;
        if (racs_pack_create(&c, &pk[M_AREA]) < 0) return 1;
        c.area_weight = 1.0;
        if (racs_pack_create(&c, &pk[M_AREA_W1]) < 0) return 1;
        c.cost = RACS_PACK_LOWEST_TOP;
        if (racs_pack_create(&c, &pk[M_TOP]) < 0) return 1;
        stat_acc acc[M_N];
        memset(acc, 0, sizeof acc);
        int order[MAXP];
        uint64_t rng = 2024;
        for (int r = 0; r < orders; r++) {
            for (int i = 0; i < n; i++) order[i] = i;
            for (int i = n - 1; i > 0; i--) {
                int j = (int)(racs_pack_sim_uniform(&rng) * (i + 1));
                int tmp = order[i]; order[i] = order[j]; order[j] = tmp;
            }
            for (int mth = 0; mth < M_LB; mth++)
                acc[mth].v[acc[mth].n++] = 100.0 * area / (strip * vte(pk[mth], ps, order, n, cell));
            acc[M_LB].v[acc[M_LB].n++] = 100.0 * area / (strip * left_bottom(ps, order, n, cell));
        }
        for (int mth = 0; mth < M_LB; mth++) racs_pack_destroy(pk[mth]);
        for (int mth = 0; mth < M_N; mth++) {
            char p[200];
            snprintf(p, sizeof p, "{\"instance\":\"%s\",\"method\":\"%s\",\"orders\":%d}", names[f], mname[mth], orders);
            racs_bench_record(&bb, p, "density_pct", acc_mean(&acc[mth]), "%");
            racs_bench_record(&bb, p, "density_sd", acc_sd(&acc[mth]), "%");
            stat_acc d;
            d.n = orders;
            int wins = 0;
            for (int r = 0; r < orders; r++) {
                d.v[r] = acc[mth].v[r] - acc[M_LB].v[r];
                wins += d.v[r] > 0;
            }
            const double se = acc_sd(&d) / sqrt((double)orders);
            if (mth != M_LB) {
                racs_bench_record(&bb, p, "minus_baseline_pct", acc_mean(&d), "points");
                racs_bench_record(&bb, p, "minus_baseline_se", se, "points");
                racs_bench_record(&bb, p, "orders_won", wins, "orders");
            }
            printf("%-8s %-19s %7.2f %6.2f %+10.2f (%4.2f) %5d\n", names[f], mname[mth], acc_mean(&acc[mth]),
                   acc_sd(&acc[mth]), mth != M_LB ? acc_mean(&d) : 0.0, mth != M_LB ? se : 0.0, mth != M_LB ? wins : 0);
        }
    }
    racs_bench_close(&bb);
    return 0;
}
