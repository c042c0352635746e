/* pack_sim.c - random items and the simulated on-line fill (thesis 4.3.4, 4.4,
 * Table 4-4, appendix H). Deterministic from the seed. */
#include "racs/pack_sim.h"
#include "pack_internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define SIM_PI 3.14159265358979323846
#define SIM_HIST 201

double racs_pack_sim_uniform(uint64_t *s)
{
    uint64_t z = (*s += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    z ^= z >> 31;
    return (double)(z >> 11) * (1.0 / 9007199254740992.0);
}

static double uni(uint64_t *s, double a, double b) { return a + (b - a) * racs_pack_sim_uniform(s); }

static int check_args(const uint64_t *s, double lo, double hi, double cell, int cap, const void *b,
                      const void *t, const void *m, const void *w)
{
    if (!s || !b || !t || !m || !w || cap < 1) return RACS_EINVAL;
    if (!isfinite(lo) || !isfinite(hi) || !isfinite(cell)) return RACS_ENONFINITE;
    if (!(lo > 0) || hi < lo || !(cell > 0)) return RACS_ERANGE;
    return RACS_OK;
}

int racs_pack_sim_polygon(uint64_t *s, double lo, double hi, double cell, int cap, float *bottom, float *top,
                          uint8_t *mask, int *w, double *area)
{
    int rc = check_args(s, lo, hi, cell, cap, bottom, top, mask, w);
    if (rc < 0) return rc;
    /* star-shaped, non-convex: n vertices at jittered angles, radii 45-100% of size/2 */
    double size = uni(s, lo, hi);
    int n = 6 + (int)(racs_pack_sim_uniform(s) * 5);
    double px[12] = { 0 }, py[12] = { 0 };
    double rot = uni(s, 0, 2 * SIM_PI);
    for (int k = 0; k < n; k++) {
        double a = rot + 2 * SIM_PI * (k + uni(s, -0.35, 0.35)) / n;
        double r = 0.5 * size * uni(s, 0.45, 1.0);
        px[k] = r * cos(a);
        py[k] = r * sin(a);
    }
    double xmin = px[0], xmax = px[0], ar = 0;
    for (int k = 0; k < n; k++) {
        if (px[k] < xmin) xmin = px[k];
        if (px[k] > xmax) xmax = px[k];
        int j = (k + 1) % n;
        ar += px[k] * py[j] - px[j] * py[k];
    }
    int cols = (int)ceil((xmax - xmin) / cell);
    if (cols < 1) cols = 1;
    if (cols > cap) return RACS_ESIZE;
    int any = 0;
    for (int i = 0; i < cols; i++) {
        double x = xmin + (i + 0.5) * cell;
        double lo_y = 1e30, hi_y = -1e30;
        for (int k = 0; k < n; k++) {
            int j = (k + 1) % n;
            double x1 = px[k], x2 = px[j];
            if ((x1 <= x && x < x2) || (x2 <= x && x < x1)) {
                double y = py[k] + (py[j] - py[k]) * (x - x1) / (x2 - x1);
                if (y < lo_y) lo_y = y;
                if (y > hi_y) hi_y = y;
            }
        }
        mask[i] = lo_y <= hi_y;
        bottom[i] = mask[i] ? (float)lo_y : 0.0f;
        top[i] = mask[i] ? (float)hi_y : 0.0f;
        any |= mask[i];
    }
    if (!any) { mask[0] = 1; bottom[0] = 0; top[0] = (float)cell; }
    *w = cols;
    if (area) *area = fabs(0.5 * ar);
    return RACS_OK;
}

int racs_pack_sim_rectangle(uint64_t *s, double lo, double hi, double cell, int cap, float *bottom, float *top,
                            uint8_t *mask, int *w, double *area)
{
    int rc = check_args(s, lo, hi, cell, cap, bottom, top, mask, w);
    if (rc < 0) return rc;
    double a = uni(s, lo, hi), c = uni(s, lo, hi);
    int cols = (int)floor(a / cell + 0.5);
    if (cols < 1) cols = 1;
    if (cols > cap) return RACS_ESIZE;
    for (int i = 0; i < cols; i++) { mask[i] = 1; bottom[i] = 0.0f; top[i] = (float)c; }
    *w = cols;
    if (area) *area = cols * cell * c; /* the rectangle as rastered: whole columns */
    return RACS_OK;
}

/* ---- 3-D nuggets: convex polyhedra as intersections of half-spaces ---- */

#define NUG_PLANES 16

typedef struct nug { double n[NUG_PLANES][3], d[NUG_PLANES]; } nug;

/* z range of the vertical line through (x, y); 0 when it misses */
static int column(const nug *g, double x, double y, double *zlo, double *zhi)
{
    double lo = -1e30, hi = 1e30;
    for (int i = 0; i < NUG_PLANES; i++) {
        double r = g->d[i] - g->n[i][0] * x - g->n[i][1] * y, nz = g->n[i][2];
        if (nz > 1e-9) { double v = r / nz; if (v < hi) hi = v; }
        else if (nz < -1e-9) { double v = r / nz; if (v > lo) lo = v; }
        else if (r < 0) return 0;
    }
    if (hi <= lo) return 0;
    *zlo = lo; *zhi = hi;
    return 1;
}

/* Appendix H: packable classes (>= 10 g) by frequency; mass log-uniform in class. */
static double draw_mass(uint64_t *s)
{
    static const double lo[5] = { 10, 20, 50, 150, 312 }, hi[5] = { 20, 50, 150, 300, 548 };
    static const double f[5] = { 215, 390, 373, 38, 8 };
    double u = racs_pack_sim_uniform(s) * 1024.0, acc = 0;
    int c = 4;
    for (int i = 0; i < 5; i++) { acc += f[i]; if (u < acc) { c = i; break; } }
    return exp(uni(s, log(lo[c]), log(hi[c])));
}

int racs_pack_sim_nugget(uint64_t *s, double size_max, double cell, int cap, float *bottom, float *top,
                         uint8_t *mask, int *w, int *h, double *volume, double *mass)
{
    int rc = check_args(s, size_max, size_max, cell, cap, bottom, top, mask, w);
    if (rc < 0) return rc;
    if (!h) return RACS_EINVAL;
    double m_target = draw_mass(s);
    double ax[3] = { 1.0, uni(s, 0.6, 1.0), uni(s, 0.4, 0.8) };
    /* random rotation from a uniform unit quaternion */
    double u1 = racs_pack_sim_uniform(s), u2 = uni(s, 0, 2 * SIM_PI), u3 = uni(s, 0, 2 * SIM_PI);
    double qa = sqrt(1 - u1) * sin(u2), qb = sqrt(1 - u1) * cos(u2), qc = sqrt(u1) * sin(u3), qd = sqrt(u1) * cos(u3);
    double Rm[9] = { 1 - 2 * (qb * qb + qc * qc), 2 * (qa * qb - qc * qd), 2 * (qa * qc + qb * qd),
                     2 * (qa * qb + qc * qd), 1 - 2 * (qa * qa + qc * qc), 2 * (qb * qc - qa * qd),
                     2 * (qa * qc - qb * qd), 2 * (qb * qc + qa * qd), 1 - 2 * (qa * qa + qb * qb) };
    nug g;
    for (int i = 0; i < NUG_PLANES; i++) {
        double b[3];
        if (i < 6) { b[0] = b[1] = b[2] = 0; b[i / 2] = (i % 2) ? -1.0 : 1.0; }
        else {
            double zz = uni(s, -1, 1), ph = uni(s, 0, 2 * SIM_PI), rr = sqrt(1 - zz * zz);
            b[0] = rr * cos(ph); b[1] = rr * sin(ph); b[2] = zz;
        }
        double hs = sqrt(ax[0] * ax[0] * b[0] * b[0] + ax[1] * ax[1] * b[1] * b[1] + ax[2] * ax[2] * b[2] * b[2]);
        g.d[i] = hs * (i < 6 ? 1.0 : uni(s, 0.8, 1.0));
        for (int k = 0; k < 3; k++) g.n[i][k] = Rm[k * 3 + 0] * b[0] + Rm[k * 3 + 1] * b[1] + Rm[k * 3 + 2] * b[2];
    }
    /* unit-scale volume and extents on a fine grid */
    const int F = 48;
    double vol = 0, x0 = 1e9, x1 = -1e9, y0 = 1e9, y1 = -1e9, z0 = 1e9, z1 = -1e9, step = 2.0 / F;
    for (int j = 0; j < F; j++)
        for (int i = 0; i < F; i++) {
            double x = -1 + (i + 0.5) * step, y = -1 + (j + 0.5) * step, a, b;
            if (!column(&g, x, y, &a, &b)) continue;
            vol += (b - a) * step * step;
            if (x < x0) x0 = x;
            if (x > x1) x1 = x;
            if (y < y0) y0 = y;
            if (y > y1) y1 = y;
            if (a < z0) z0 = a;
            if (b > z1) z1 = b;
        }
    if (vol <= 0) return RACS_EDEGENERATE;
    double v_target = m_target / RACS_PACK_SIM_SILICON_G_PER_CM3 * 1000.0; /* mm^3 */
    double k = cbrt(v_target / vol);
    double ext = (x1 - x0 + step) > (y1 - y0 + step) ? (x1 - x0 + step) : (y1 - y0 + step);
    if (z1 - z0 > ext) ext = z1 - z0;
    if (k * ext > size_max) k = size_max / ext;
    /* raster at the cell size, columns through cell centres */
    double X0 = k * (x0 - 0.5 * step), Y0 = k * (y0 - 0.5 * step);
    int W = (int)ceil(k * (x1 - x0 + step) / cell), H = (int)ceil(k * (y1 - y0 + step) / cell);
    if (W < 1) W = 1;
    if (H < 1) H = 1;
    if (W > cap || H > cap) return RACS_ESIZE;
    double v = 0;
    int any = 0;
    for (int j = 0; j < H; j++)
        for (int i = 0; i < W; i++) {
            double x = (X0 + (i + 0.5) * cell) / k, y = (Y0 + (j + 0.5) * cell) / k, a, b;
            long q = (long)j * W + i;
            if (column(&g, x, y, &a, &b)) {
                mask[q] = 1; bottom[q] = (float)(k * a); top[q] = (float)(k * b);
                v += (double)(top[q] - bottom[q]) * cell * cell;
                any = 1;
            } else {
                mask[q] = 0; bottom[q] = top[q] = 0.0f;
            }
        }
    if (!any) { mask[0] = 1; bottom[0] = 0; top[0] = (float)cell; v = cell * cell * cell; }
    *w = W; *h = H;
    if (volume) *volume = v;
    if (mass) *mass = v * RACS_PACK_SIM_SILICON_G_PER_CM3 / 1000.0;
    return RACS_OK;
}

/* ---- the simulated fill ---- */

struct racs_pack_sim {
    racs_pack *pk;
    int shapes, cap, W, H;
    uint64_t rng;
    double lid, size_min, size_max, cell;
    int max_items;
    float *bot, *top;
    uint8_t *msk;
    int iw, ih, have_item, done;
    int no_bulk;        /* 1: rejected items are left out (racs_pack_sim_set_bulk_fill) */
    double item_amount;
    long presented, packed, rejected_dh, reject_run, bulk;
    double vol_packed;
    double hist[SIM_HIST];
    double dev_n, dev_sum2;
    double centre_n, centre_sum2; /* the bin's centre cell only */
    double inner_n, inner_sum2;   /* cells at least one largest item from the wall */
    double last_n, last_sum2;     /* the last surface sampled alone */
    double level;                 /* mean surface level after the last placement (mm) */
    double item_n, item_sum2;     /* placed items' centre of mass about that level (dh units) */
    double bot_sum2;              /* and their lowest point */
    float *surf;
    uint8_t *inside;
    uint8_t *inner;               /* inside and at least one largest item from the wall */
};

void racs_pack_sim_destroy(racs_pack_sim *sim)
{
    if (!sim) return;
    racs_pack_destroy(sim->pk);
    free(sim->bot); free(sim->top); free(sim->msk); free(sim->surf); free(sim->inside); free(sim->inner);
    free(sim);
}

int racs_pack_sim_create(const racs_pack_config *pack, int shapes, uint64_t seed, double bin_width_mm,
                         double bin_height_mm, int max_items, racs_pack_sim **out)
{
    if (!pack || !out) return RACS_EINVAL;
    if (shapes < 0 || shapes > RACS_PACK_SHAPE_NUGGET) return RACS_EINVAL;
    if (!isfinite(bin_width_mm) || !isfinite(bin_height_mm)) return RACS_ENONFINITE;
    if (!(pack->cell_mm > 0) || !(bin_width_mm > 4 * pack->cell_mm) || !(bin_height_mm > 0) || max_items < 1)
        return RACS_ERANGE;
    racs_pack_sim *sim = (racs_pack_sim *)calloc(1, sizeof *sim);
    if (!sim) return RACS_ENOMEM;
    sim->shapes = shapes;
    sim->rng = seed;
    sim->lid = bin_height_mm;
    sim->size_min = 19.0;
    sim->size_max = 76.0;
    sim->cell = pack->cell_mm;
    sim->max_items = max_items;
    racs_pack_config c = *pack;
    int is3d = shapes == RACS_PACK_SHAPE_NUGGET;
    sim->cap = (int)ceil(sim->size_max / sim->cell) + 2;
    c.item_max = sim->cap;
    if (is3d) {
        c.width = c.height = (int)ceil(bin_width_mm / sim->cell) + 2;
    } else {
        c.width = (int)floor(bin_width_mm / sim->cell + 0.5);
        c.height = 1;
    }
    if (c.crown_rim_mm <= 0) { c.crown_rim_mm = bin_height_mm; c.crown_height_mm = 0; }
    sim->W = c.width; sim->H = c.height;
    int rc = racs_pack_create(&c, &sim->pk);
    if (rc < 0) { free(sim); return rc; }
    size_t cc = (size_t)sim->cap * (size_t)(is3d ? sim->cap : 1), wh = (size_t)sim->W * sim->H;
    sim->bot = (float *)malloc(cc * sizeof(float));
    sim->top = (float *)malloc(cc * sizeof(float));
    sim->msk = (uint8_t *)malloc(cc);
    sim->surf = (float *)calloc(wh, sizeof(float));
    sim->inside = (uint8_t *)malloc(wh);
    sim->inner = (uint8_t *)malloc(wh);
    if (!sim->bot || !sim->top || !sim->msk || !sim->surf || !sim->inside || !sim->inner) { racs_pack_sim_destroy(sim); return RACS_ENOMEM; }
    if (is3d) racs_pack_mask_cylinder(bin_width_mm, sim->cell, sim->W, sim->H, sim->inside, (size_t)sim->W);
    else memset(sim->inside, 1, wh);
    /* the cells at least one largest item from the wall (the cylinder's or the bin's two) */
    const double r_in = 0.5 * bin_width_mm / sim->cell - sim->size_max / sim->cell;
    for (int y = 0; y < sim->H; y++)
        for (int x = 0; x < sim->W; x++) {
            const double fx = x + 0.5, fy = y + 0.5;
            const long i = (long)y * sim->W + x;
            if (is3d) {
                const double dx = fx - 0.5 * sim->W, dy = fy - 0.5 * sim->H;
                sim->inner[i] = (uint8_t)(sim->inside[i] && r_in > 0 && dx * dx + dy * dy <= r_in * r_in);
            } else {
                const double to_wall = (fx < sim->W - fx ? fx : sim->W - fx) * sim->cell;
                sim->inner[i] = (uint8_t)(to_wall >= sim->size_max);
            }
        }
    rc = racs_pack_set_container(sim->pk, sim->surf, (size_t)sim->W, sim->inside, (size_t)sim->W);
    if (rc < 0) { racs_pack_sim_destroy(sim); return rc; }
    *out = sim;
    return RACS_OK;
}

int racs_pack_sim_next(racs_pack_sim *sim)
{
    if (!sim) return RACS_EINVAL;
    if (sim->done || sim->presented >= sim->max_items || sim->reject_run >= 25 ||
        racs_pack_sector_low(sim->pk) > sim->lid - sim->size_max) {
        sim->done = 1;
        sim->have_item = 0;
        return RACS_ESTATE;
    }
    int rc;
    sim->ih = 1;
    if (sim->shapes == RACS_PACK_SHAPE_POLYGON)
        rc = racs_pack_sim_polygon(&sim->rng, sim->size_min, sim->size_max, sim->cell, sim->cap, sim->bot,
                                   sim->top, sim->msk, &sim->iw, &sim->item_amount);
    else if (sim->shapes == RACS_PACK_SHAPE_RECTANGLE)
        rc = racs_pack_sim_rectangle(&sim->rng, sim->size_min, sim->size_max, sim->cell, sim->cap, sim->bot,
                                     sim->top, sim->msk, &sim->iw, &sim->item_amount);
    else
        rc = racs_pack_sim_nugget(&sim->rng, sim->size_max, sim->cell, sim->cap, sim->bot, sim->top, sim->msk,
                                  &sim->iw, &sim->ih, &sim->item_amount, 0);
    if (rc < 0) return rc;
    sim->have_item = 1;
    return RACS_OK;
}

/* pool the surface deviations about the mean level (every 2nd cell in 3-D),
 * read in place from the packer's surface (no copy of the whole map) */
static void sample_surface(racs_pack_sim *sim)
{
    const float *surf = sim->pk->given;
    const int st = sim->H > 1 ? 2 : 1;
    double sum = 0, n = 0;
    for (int y = 0; y < sim->H; y += st)
        for (int x = 0; x < sim->W; x += st) {
            long i = (long)y * sim->W + x;
            if (sim->inside[i]) { sum += surf[i]; n++; }
        }
    if (n == 0) return;
    double mean = sum / n;
    sim->level = mean;
    sim->last_n = sim->last_sum2 = 0;
    for (int y = 0; y < sim->H; y += st)
        for (int x = 0; x < sim->W; x += st) {
            long i = (long)y * sim->W + x;
            if (!sim->inside[i]) continue;
            double d = (surf[i] - mean) / sim->cell;
            sim->dev_sum2 += d * d;
            sim->dev_n += 1;
            sim->last_sum2 += d * d;
            sim->last_n += 1;
            if (sim->inner[i]) { sim->inner_sum2 += d * d; sim->inner_n += 1; }
            long b = (long)floor(d + 0.5) + SIM_HIST / 2;
            if (b < 0) b = 0;
            if (b >= SIM_HIST) b = SIM_HIST - 1;
            sim->hist[b] += 1;
        }
    const double dc = (surf[(long)(sim->H / 2) * sim->W + sim->W / 2] - mean) / sim->cell;
    sim->centre_sum2 += dc * dc;
    sim->centre_n += 1;
}

int racs_pack_sim_place(racs_pack_sim *sim)
{
    if (!sim) return RACS_EINVAL;
    if (!sim->have_item) return RACS_ESTATE;
    sim->have_item = 0;
    sim->presented++;
    racs_pack_result r;
    int rc = racs_pack_place(sim->pk, sim->iw, sim->ih, sim->bot, sim->top, (size_t)sim->iw, sim->msk,
                             (size_t)sim->iw, &r);
    if (rc == RACS_OK) {
        racs_pack_commit(sim->pk);
        const double d = (r.com_z_mm - sim->level) / sim->cell;
        const double db = (r.bottom_mm - sim->level) / sim->cell;
        sim->item_sum2 += d * d;
        sim->bot_sum2 += db * db;
        sim->item_n += 1;
        sim->packed++;
        sim->vol_packed += sim->item_amount;
        sim->reject_run = 0;
        sample_surface(sim);
        return RACS_OK;
    }
    if (rc == RACS_ENOTFOUND) {
        sim->reject_run++;
        if (r.reason == RACS_PACK_REJECT_DH) sim->rejected_dh++;
        if (sim->no_bulk) return rc;
        /* bulk fill (sec. 4.3.2, 5.1): the rejected item goes to the centre
         * fill, simulated as a lowest-fit drop without dh; it is material in
         * the container but does not count as packed */
        racs_pack_config keep = sim->pk->cfg;
        sim->pk->cfg.cost = RACS_PACK_LOWEST;
        sim->pk->cfg.dh_mm = 0;
        int rb = racs_pack_place(sim->pk, sim->iw, sim->ih, sim->bot, sim->top, (size_t)sim->iw, sim->msk,
                                 (size_t)sim->iw, 0);
        sim->pk->cfg = keep;
        if (rb == RACS_OK) {
            racs_pack_commit(sim->pk);
            sim->vol_packed += sim->item_amount;
            sim->bulk++;
            sim->reject_run = 0;
            sample_surface(sim);
        }
    }
    return rc;
}

int racs_pack_sim_set_bulk_fill(racs_pack_sim *sim, int on)
{
    if (!sim || (on != 0 && on != 1)) return RACS_EINVAL;
    sim->no_bulk = !on;
    return RACS_OK;
}

int racs_pack_sim_step(racs_pack_sim *sim)
{
    int rc = racs_pack_sim_next(sim);
    if (rc < 0) return rc;
    return racs_pack_sim_place(sim);
}

long racs_pack_sim_run(racs_pack_sim *sim)
{
    if (!sim) return RACS_EINVAL;
    while (racs_pack_sim_step(sim) != RACS_ESTATE) {}
    return sim->presented;
}

int racs_pack_sim_stat(const racs_pack_sim *sim, const char *name, double *v)
{
    if (!sim || !name || !v) return RACS_EINVAL;
    racs_pack_get_container(sim->pk, sim->surf, (size_t)sim->W);
    double sum = 0, n = 0, mx = 0;
    for (long i = 0; i < (long)sim->W * sim->H; i++)
        if (sim->inside[i]) { sum += sim->surf[i]; n++; if (sim->surf[i] > mx) mx = sim->surf[i]; }
    double cellarea = sim->H > 1 ? sim->cell * sim->cell : sim->cell;
    double level = n > 0 ? sum / n : 0;
    double dens = level > 0 ? 100.0 * sim->vol_packed / (n * cellarea * level) : 0;
    double sigma = sim->dev_n > 0 ? sqrt(sim->dev_sum2 / sim->dev_n) : 0;
    double ratio = sim->presented > 0 ? (double)sim->packed / sim->presented : 0;
    if (strcmp(name, "presented") == 0) *v = (double)sim->presented;
    else if (strcmp(name, "packed") == 0) *v = (double)sim->packed;
    else if (strcmp(name, "density_pct") == 0) *v = dens;
    else if (strcmp(name, "density_max_pct") == 0) *v = mx > 0 ? 100.0 * sim->vol_packed / (n * cellarea * mx) : 0;
    else if (strcmp(name, "fill_height_mm") == 0) *v = level;
    else if (strcmp(name, "sigma_dh") == 0) *v = sigma;
    else if (strcmp(name, "perf_index") == 0) *v = dens > 0 && ratio > 0 ? sigma / (dens * ratio) : 0;
    else if (strcmp(name, "sigma_item_dh") == 0) *v = sim->item_n > 0 ? sqrt(sim->item_sum2 / sim->item_n) : 0;
    else if (strcmp(name, "sigma_bottom_dh") == 0) *v = sim->item_n > 0 ? sqrt(sim->bot_sum2 / sim->item_n) : 0;
    else if (strcmp(name, "sigma_centre_dh") == 0) *v = sim->centre_n > 0 ? sqrt(sim->centre_sum2 / sim->centre_n) : 0;
    else if (strcmp(name, "sigma_inner_dh") == 0) *v = sim->inner_n > 0 ? sqrt(sim->inner_sum2 / sim->inner_n) : 0;
    else if (strcmp(name, "sigma_final_dh") == 0) *v = sim->last_n > 0 ? sqrt(sim->last_sum2 / sim->last_n) : 0;
    else if (strcmp(name, "item_volume") == 0) *v = sim->vol_packed;
    else if (strcmp(name, "rejected_dh") == 0) *v = (double)sim->rejected_dh;
    else if (strcmp(name, "done") == 0) *v = sim->done;
    else if (strcmp(name, "bulk_filled") == 0) *v = (double)sim->bulk;
    else return RACS_ENOTFOUND;
    return RACS_OK;
}

int racs_pack_sim_histogram(const racs_pack_sim *sim, int32_t *counts, int n)
{
    if (!sim || !counts || n < 1) return RACS_EINVAL;
    for (int i = 0; i < n; i++) counts[i] = 0;
    for (int b = 0; b < SIM_HIST; b++) {
        long i = (long)(b - SIM_HIST / 2) + n / 2;
        if (i < 0) i = 0;
        if (i >= n) i = n - 1;
        double c = counts[i] + sim->hist[b];
        counts[i] = c > 2147483647.0 ? 2147483647 : (int32_t)c;
    }
    return RACS_OK;
}

racs_pack *racs_pack_sim_packer(racs_pack_sim *sim) { return sim ? sim->pk : 0; }

int racs_pack_sim_item(const racs_pack_sim *sim, float *bottom, float *top, uint8_t *mask, int cap, int *w, int *h)
{
    if (!sim || !bottom || !top || !mask || !w || !h) return RACS_EINVAL;
    if (!sim->have_item) return RACS_ESTATE;
    if (sim->iw > cap || sim->ih > cap) return RACS_ENOSPACE;
    for (int j = 0; j < sim->ih; j++)
        for (int i = 0; i < sim->iw; i++) {
            long a = (long)j * sim->iw + i, b = (long)j * cap + i;
            bottom[b] = sim->bot[a]; top[b] = sim->top[a]; mask[b] = sim->msk[a];
        }
    *w = sim->iw; *h = sim->ih;
    return RACS_OK;
}
