/* pack_orient.c - the rotation set and the rendering of the item in each
 * orientation.
 *
 * The item is the set of vertical columns [bottom, top] over its masked
 * cells. A rotated item is rendered by sending points of its bottom and top
 * surfaces (2 x 2 per cell when rotated) and of its side walls through the
 * rotation about the item centre, and keeping per rotated cell the lowest
 * point as the new bottom and the highest as the new top. The identity
 * orientation reproduces the input exactly. */
#include "pack_internal.h"

#include <math.h>

#define PK_PI 3.14159265358979323846

int pk_orient_build_set(racs_pack *pk)
{
    const racs_pack_config *c = &pk->cfg;
    int n = 0;
    int ntilt = 0;
    if (c->tilt_step_deg > 0 && c->tilt_max_deg > 0)
        ntilt = (int)floor(c->tilt_max_deg / c->tilt_step_deg + 1e-9);
    if (pk->is2d) {
        /* 0, -s, +s, -2s, +2s, ... about the y axis */
        if (pk->orient) {
            pk->orient[n].yaw = 0; pk->orient[n].tilt = 0; pk->orient[n].az = 0;
        }
        n++;
        for (int k = 1; k <= ntilt; k++) {
            for (int sgn = -1; sgn <= 1; sgn += 2) {
                if (pk->orient) {
                    pk->orient[n].yaw = 0;
                    pk->orient[n].tilt = sgn * k * c->tilt_step_deg;
                    pk->orient[n].az = 0;
                }
                n++;
            }
        }
        return n;
    }
    int yaws = c->yaw_steps < 1 ? 1 : c->yaw_steps;
    int azs = c->tilt_azimuths < 1 ? 1 : c->tilt_azimuths;
    for (int y = 0; y < yaws; y++) {
        double yaw = 360.0 * y / yaws;
        if (pk->orient) { pk->orient[n].yaw = yaw; pk->orient[n].tilt = 0; pk->orient[n].az = 0; }
        n++;
        for (int k = 1; k <= ntilt; k++) {
            for (int a = 0; a < azs; a++) {
                if (pk->orient) {
                    pk->orient[n].yaw = yaw;
                    pk->orient[n].tilt = k * c->tilt_step_deg;
                    /* stagger alternate rings so the cone is covered evenly */
                    pk->orient[n].az = 360.0 * (a + 0.5 * (k % 2 == 0)) / azs;
                }
                n++;
            }
        }
    }
    return n;
}

/* R = Rtilt(az, tilt) * Rz(yaw); Rtilt rotates about the horizontal axis
 * (-sin az, cos az, 0), tipping the item's z axis towards azimuth az. */
static void rotation(const pk_orient *o, double m[9])
{
    double yw = o->yaw * PK_PI / 180.0, tl = o->tilt * PK_PI / 180.0, az = o->az * PK_PI / 180.0;
    double cz = cos(yw), sz = sin(yw);
    double kx = -sin(az), ky = cos(az);
    double ca = cos(tl), sa = sin(tl), va = 1.0 - ca;
    double t[9] = {
        ca + kx * kx * va, kx * ky * va, ky * sa,
        kx * ky * va, ca + ky * ky * va, -kx * sa,
        -ky * sa, kx * sa, ca
    };
    double z[9] = { cz, -sz, 0, sz, cz, 0, 0, 0, 1 };
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            m[i * 3 + j] = t[i * 3 + 0] * z[0 * 3 + j] + t[i * 3 + 1] * z[1 * 3 + j] + t[i * 3 + 2] * z[2 * 3 + j];
}

/* floor() for values well inside the int range (no library call) */
static int floor_int(double v)
{
    int k = (int)v;
    return k - (k > v);
}

/* Monotone unsigned key of a float (-0 and +0 equal, as float comparison has them). */
static uint32_t float_key(float f)
{
    union { float f; uint32_t u; } v;
    v.f = f == 0.0f ? 0.0f : f;
    return (v.u & 0x80000000u) ? ~v.u : v.u | 0x80000000u;
}

/* Stable LSD radix sort by bottom, 8 bits a pass, through tmp (n cells; no
 * allocation). The cells arrive in raster order, so ties stay ordered by
 * offset: the order (bottom, offset) the search relies on. */
static void sort_cells(pk_cell *a, pk_cell *tmp, int n)
{
    pk_cell *src = a, *dst = tmp;
    for (int shift = 0; shift < 32; shift += 8) {
        int count[257] = { 0 };
        for (int i = 0; i < n; i++) count[((float_key(src[i].b) >> shift) & 0xFFu) + 1]++;
        if (count[((float_key(src[0].b) >> shift) & 0xFFu) + 1] == n) continue; /* one bucket: nothing moves */
        for (int k = 0; k < 256; k++) count[k + 1] += count[k];
        for (int i = 0; i < n; i++) dst[count[(float_key(src[i].b) >> shift) & 0xFFu]++] = src[i];
        pk_cell *t = src; src = dst; dst = t;
    }
    if (src != a)
        for (int i = 0; i < n; i++) a[i] = src[i];
}

static int is_edge(const racs_pack *pk, int i, int j)
{
    int w = pk->iw, h = pk->ih;
    if (i == 0 || i == w - 1 || !pk->im[j * w + i - 1] || !pk->im[j * w + i + 1]) return 1;
    if (h == 1) return 0;
    return j == 0 || j == h - 1 || !pk->im[(j - 1) * w + i] || !pk->im[(j + 1) * w + i];
}

/* Clears cells [x0,x1] x [y0,y1] of the render grid (nothing when empty). */
static void clear_box(racs_pack *pk, int x0, int y0, int x1, int y1)
{
    for (int iy = y0; iy <= y1; iy++)
        for (int ix = x0; ix <= x1; ix++) {
            long k = (long)iy * pk->R + ix;
            pk->rm[k] = 0; pk->rb[k] = PK_BIG; pk->rt[k] = -PK_BIG;
        }
}

void pk_orient_clear(racs_pack *pk)
{
    clear_box(pk, 0, 0, pk->R - 1, (pk->is2d ? 1 : pk->R) - 1);
}

/* 2-D: the rotated item sampled at the target column centres, as the
 * identity is (a column is there when the rotated shape covers its centre
 * line, from the lowest to the highest point on that line). The item is
 * the union of its columns, rectangles one cell wide; the vertical line x
 * = X meets a rotated rectangle in an interval found by rotating back
 * (u = m0 X + m6 z, zz = m2 X + m8 z must lie in the rectangle). Splatting
 * points instead keeps per column the lowest and highest point anywhere
 * across its width, which thickens every slanted edge by |slope| x half a
 * cell: +4-6 % area at +-5..15 deg for the 19-76 mm polygons at 2 mm,
 * against +0.5 % for the identity. Returns 1 on overflow of the grid. */
static int render_2d_rotated(racs_pack *pk, const double m[9], double zc, int Px, int *bx0, int *bx1)
{
    const int w = pk->iw, R = pk->R;
    const double cell = pk->cfg.cell_mm;
    double xmin = 1e30, xmax = -1e30;
    for (int i = 0; i < w; i++) {
        if (!pk->im[i]) continue;
        const double u0 = (i - 0.5 * w) * cell, u1 = u0 + cell;
        const double b = pk->ib[i] - zc, t = pk->it[i] - zc;
        const double xs[4] = { m[0] * u0 + m[2] * b, m[0] * u0 + m[2] * t, m[0] * u1 + m[2] * b, m[0] * u1 + m[2] * t };
        for (int k = 0; k < 4; k++) {
            if (xs[k] < xmin) xmin = xs[k];
            if (xs[k] > xmax) xmax = xs[k];
        }
    }
    const int ia = floor_int(xmin / cell + 0.5 * w) + Px, ib = floor_int(xmax / cell + 0.5 * w) + Px;
    if (ia < 0 || ib >= R) return 1;
    for (int ix = ia; ix <= ib; ix++) {
        const double X = (ix - Px + 0.5 - 0.5 * w) * cell;
        double lo = 1e30, hi = -1e30;
        for (int i = 0; i < w; i++) {
            if (!pk->im[i]) continue;
            const double u0 = (i - 0.5 * w) * cell, u1 = u0 + cell;
            const double b = pk->ib[i] - zc, t = pk->it[i] - zc;
            double za, zb;
            /* u = m0 X + m6 z in [u0, u1] */
            if (fabs(m[6]) > 1e-12) {
                za = (u0 - m[0] * X) / m[6];
                zb = (u1 - m[0] * X) / m[6];
                if (za > zb) { double q = za; za = zb; zb = q; }
            } else {
                const double u = m[0] * X;
                if (u < u0 || u > u1) continue;
                za = -1e30; zb = 1e30;
            }
            /* zz = m2 X + m8 z in [b, t] (m8 = cos(tilt) > 0) */
            const double zc0 = (b - m[2] * X) / m[8], zc1 = (t - m[2] * X) / m[8];
            if (zc0 > za) za = zc0;
            if (zc1 < zb) zb = zc1;
            if (za > zb) continue;
            if (za < lo) lo = za;
            if (zb > hi) hi = zb;
        }
        if (lo > hi) continue;
        pk->rm[ix] = 1;
        pk->rb[ix] = (float)(lo + zc);
        pk->rt[ix] = (float)(hi + zc);
        if (ix < *bx0) *bx0 = ix;
        if (ix > *bx1) *bx1 = ix;
    }
    return 0;
}

/* Renders orientation o into the cell pool at pool_at; returns the cell
 * count, or a negative status when the rotated item does not fit the render
 * grid. */
int pk_orient_render(racs_pack *pk, int oi, long pool_at)
{
    pk_orient *o = &pk->orient[oi];
    const int w = pk->iw, h = pk->ih, R = pk->R;
    const int Ry = pk->is2d ? 1 : R;
    const double cell = pk->cfg.cell_mm;
    const int ident = (o->tilt == 0.0 && o->yaw == 0.0);
    const int sub = ident ? 1 : 2;
    const int suby = pk->is2d ? 1 : sub;
    double m[9];
    rotation(o, m);
    /* rotate about the centre of the item's z range */
    float zlo = PK_BIG, zhi = -PK_BIG;
    for (int j = 0; j < h; j++)
        for (int i = 0; i < w; i++)
            if (pk->im[j * w + i]) {
                if (pk->ib[j * w + i] < zlo) zlo = pk->ib[j * w + i];
                if (pk->it[j * w + i] > zhi) zhi = pk->it[j * w + i];
            }
    const double zc = 0.5 * ((double)zlo + (double)zhi);
    pk->zc = zc;
    const int Px = (R - w) / 2, Py = pk->is2d ? 0 : (R - h) / 2;
    /* the render grid is clear on entry (create clears it, every render
     * clears the box it wrote); x / cell is x * (1 / cell) exactly when the
     * cell is a power of two (1 and 2 mm), without the division */
    int e2;
    const int pow2 = frexp(cell, &e2) == 0.5;
    const double inv = 1.0 / cell;
    int x0 = R, y0 = Ry, x1 = -1, y1 = -1; /* box of the cells written */
    int overflow = 0;
    if (pk->is2d && !ident) {
        overflow = render_2d_rotated(pk, m, zc, Px, &x0, &x1);
        if (x1 >= 0) y0 = y1 = 0;
    }
    for (int j = 0; j < h && !(pk->is2d && !ident); j++) {
        for (int i = 0; i < w; i++) {
            if (!pk->im[j * w + i]) continue;
            const double b = pk->ib[j * w + i] - zc, t = pk->it[j * w + i] - zc;
            const int edge = is_edge(pk, i, j);
            const int nz = edge ? 2 + (int)((t - b) / (0.5 * cell)) : 2;
            for (int sy = 0; sy < suby; sy++) {
                for (int sx = 0; sx < sub; sx++) {
                    double u = (i + (sx + 0.5) / sub - 0.5 * w) * cell;
                    double v = pk->is2d ? 0.0 : (j + (sy + 0.5) / suby - 0.5 * h) * cell;
                    /* the (u, v) parts once per sub-sample (same evaluation order, same result) */
                    const double xuv = m[0] * u + m[1] * v, yuv = m[3] * u + m[4] * v, zuv = m[6] * u + m[7] * v;
                    for (int q = 0; q < nz; q++) {
                        double zz = q == 0 ? b : q == 1 ? t : b + (t - b) * (q - 1) / (nz - 1);
                        double x = xuv + m[2] * zz;
                        double y = yuv + m[5] * zz;
                        double z = zuv + m[8] * zz + zc;
                        int ix = floor_int((pow2 ? x * inv : x / cell) + 0.5 * w) + Px;
                        int iy = pk->is2d ? 0 : floor_int((pow2 ? y * inv : y / cell) + 0.5 * h) + Py;
                        if (ix < 0 || ix >= R || iy < 0 || iy >= Ry) { overflow = 1; continue; }
                        if (ix < x0) x0 = ix;
                        if (ix > x1) x1 = ix;
                        if (iy < y0) y0 = iy;
                        if (iy > y1) y1 = iy;
                        long k = (long)iy * R + ix;
                        const float zf = (float)z, lo = pk->rb[k], hi = pk->rt[k];
                        pk->rm[k] = 1;
                        pk->rb[k] = zf < lo ? zf : lo; /* branch-free min and max: the compare is a coin toss */
                        pk->rt[k] = zf > hi ? zf : hi;
                    }
                }
            }
        }
    }
    if (overflow) { clear_box(pk, x0, y0, x1, y1); return RACS_ESIZE; }
    /* the written box is the trimmed grid; list its cells */
    if (x1 < 0) return RACS_EDEGENERATE;
    o->w = x1 - x0 + 1;
    o->h = y1 - y0 + 1;
    o->ox = Px + 0.5 * w - x0;
    o->oy = pk->is2d ? 0.0 : Py + 0.5 * h - y0;
    if (o->w > pk->W || o->h > pk->H) { clear_box(pk, x0, y0, x1, y1); return RACS_ESIZE; }
    pk_cell *cl = pk->cells + pool_at;
    int n = 0;
    double sw = 0, sx = 0, sy = 0, sz = 0;
    float bmin = PK_BIG, tmax = -PK_BIG;
    for (int iy = y0; iy <= y1; iy++) {
        for (int ix = x0; ix <= x1; ix++) {
            long k = (long)iy * R + ix;
            if (!pk->rm[k]) continue;
            pk_cell *c = &cl[n++];
            c->dx = (int16_t)(ix - x0);
            c->dy = (int16_t)(iy - y0);
            c->off = (int32_t)((long)c->dy * pk->W + c->dx);
            c->b = pk->rb[k];
            c->t = pk->rt[k];
            if (c->b < bmin) bmin = c->b;
            if (c->t > tmax) tmax = c->t;
            double wt = (double)c->t - (double)c->b;
            if (wt < 1e-6) wt = 1e-6;
            sw += wt;
            sx += wt * (c->dx + 0.5);
            sy += wt * (c->dy + 0.5);
            sz += wt * 0.5 * ((double)c->b + (double)c->t);
        }
    }
    clear_box(pk, x0, y0, x1, y1);
    if (n > 0) sort_cells(cl, pk->sort_tmp, n);
    o->n = n;
    o->cells = pool_at;
    o->bmin = bmin;
    o->tmax = tmax;
    o->com_x = sx / sw;
    o->com_y = pk->is2d ? 0.5 : sy / sw;
    o->com_z = sz / sw;
    /* bound samples, spread over the bottom-sorted list (index 0 = lowest) */
    int32_t *smp = pk->samples + (long)oi * (PK_SAMPLE_COARSE + PK_SAMPLE_FINE);
    o->ns_coarse = n < PK_SAMPLE_COARSE ? n : PK_SAMPLE_COARSE;
    o->ns_fine = n < PK_SAMPLE_FINE ? n : PK_SAMPLE_FINE;
    /* the footprint's extreme cells first: they meet the wall first */
    int ext[8] = { 0, 0, 0, 0, 0, 0, 0, 0 };
    for (int i = 1; i < n; i++) {
        const pk_cell *c = &cl[i];
        const int key[8] = { -c->dx, c->dx, -c->dy, c->dy, -c->dx - c->dy, c->dx + c->dy, c->dx - c->dy, c->dy - c->dx };
        for (int k = 0; k < 8; k++) {
            const pk_cell *e = &cl[ext[k]];
            const int ek[8] = { -e->dx, e->dx, -e->dy, e->dy, -e->dx - e->dy, e->dx + e->dy, e->dx - e->dy, e->dy - e->dx };
            if (key[k] > ek[k]) ext[k] = i;
        }
    }
    for (int pass = 0; pass < 2; pass++) {
        int32_t *dst = smp + (pass ? PK_SAMPLE_COARSE : 0);
        int ns = pass ? o->ns_fine : o->ns_coarse;
        int k = 0;
        for (int e = 0; e < 8 && k < ns && ns >= 16; e++) dst[k++] = ext[e];
        int rest = ns - k;
        for (int s = 0; s < rest; s++) dst[k + s] = (int32_t)((long)s * n / rest);
    }
    return n;
}
