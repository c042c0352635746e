/* pack_orient.c - the rotation set and the rendering of the item in each
 * orientation.
 *
 * The item is the set of vertical columns [bottom, top] over its masked
 * cells. A rotated item is rendered as the identity samples it: per target
 * cell, the lowest and highest point of the rotated item on the vertical
 * line through the cell's centre (2-D: the column rectangles intersected
 * with the line; 3-D: the boxes' surface rasterised at the centres). The
 * identity orientation reproduces the input exactly. */
#include "pack_internal.h"

#include <math.h>

#define PK_PI 3.14159265358979323846
/* which triangles of the closed surface a render rasterises: on a vertical
 * line the lowest crossing enters the solid (a triangle facing down) and
 * the highest leaves it (facing up), so the bottoms need only the one and
 * the tops only the other */
#define PK_FACES_DOWN 1
#define PK_FACES_UP 2
#define PK_FACES_ALL 3
enum { PK_SURF_TOP, PK_SURF_BOTTOM, PK_SURF_WALL };

static int same_angle(double a, double b)
{
    double d = fmod(a - b, 360.0);
    if (d < 0) d += 360.0;
    return d < 1e-9 || d > 360.0 - 1e-9;
}

/* The earlier orientation whose render, turned half a turn about the
 * vertical, is orientation i's (-1: none): yaw + 180 with the tilt's
 * azimuth + 180 is Rz(180) R, since turning the tilt's axis by 180 deg
 * turns the tilt with it. */
static int half_turn_of(const pk_orient *set, int i)
{
    for (int j = 0; j < i; j++)
        if (set[j].tilt == set[i].tilt && same_angle(set[i].yaw, set[j].yaw + 180.0) &&
            (set[i].tilt == 0.0 || same_angle(set[i].az, set[j].az + 180.0)))
            return j;
    return -1;
}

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
        for (int i = 0; i < n && pk->orient; i++) pk->orient[i].mirror = -1;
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
    for (int i = 0; i < n && pk->orient; i++) pk->orient[i].mirror = half_turn_of(pk->orient, i);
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

/* Clears cells [x0,x1] x [y0,y1] of the render grid (nothing when empty). */
static void clear_box(racs_pack *pk, int x0, int y0, int x1, int y1)
{
    for (int iy = y0; iy <= y1; iy++)
        for (int ix = x0; ix <= x1; ix++) {
            long k = (long)iy * pk->R + ix;
            pk->rm[k] = 0; pk->rb[k] = PK_BIG; pk->rt[k] = -PK_BIG; pk->rl[k] = 0.0;
        }
}

/* Widens box a (x0, y0, x1, y1; empty when x1 < 0) to cover box b. */
static void box_union(int *a, const int *b)
{
    if (b[2] < 0) return;
    if (a[2] < 0) { for (int k = 0; k < 4; k++) a[k] = b[k]; return; }
    if (b[0] < a[0]) a[0] = b[0];
    if (b[1] < a[1]) a[1] = b[1];
    if (b[2] > a[2]) a[2] = b[2];
    if (b[3] > a[3]) a[3] = b[3];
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

/* One triangle of the item's surface (corners already rotated and shifted,
 * z about zc) rasterised at the target cell centres: where the vertical
 * line through a centre meets it, that height widens the cell's [bottom,
 * top]. A triangle seen edge-on covers no centre; its neighbours close the
 * surface. Edges inside the surface are included on both sides (a centre on
 * a shared edge is hit twice, never missed); an edge P1-P2 on the item's
 * outline (outer) takes a centre on it only when it is a top or left edge of
 * the projected triangle, so an outline that falls on a row of centres (a
 * quarter turn of an item with an odd and an even side) counts it once, not
 * on both sides. */
typedef struct pk_raster {
    racs_pack *pk;
    int faces;                /* PK_FACES_*: which facing triangles are rasterised */
    int len;                  /* also integrate the solid's depth over each cell (pk->rl) */
    const double *pt;         /* rotated points, 3 coordinates each */
    const int32_t *span;      /* per point: the target columns and rows it bounds (see bound_point) */
    double zc, x0, y0;        /* target centre ix at x0 + ix cell */
    int box[4], overflow;
    int lbox[4];              /* the cells whose depth integral (pk->rl) a triangle changed */
} pk_raster;

/* The first target centre at or right of (above) the point and the last at
 * or left of (below) it, per axis: a triangle's centres lie in the min of
 * its corners' first and the max of their last, so each point is bounded
 * once instead of once per triangle it belongs to. */
static void bound_point(const pk_raster *rs, double inv, long p)
{
    const double *P = rs->pt + 3 * p;
    int32_t *q = (int32_t *)rs->span + 4 * p;
    const double ox = rs->x0 * inv, oy = rs->y0 * inv;
    q[0] = -floor_int(ox - P[0] * inv);
    q[1] = floor_int(P[0] * inv - ox);
    q[2] = -floor_int(oy - P[1] * inv);
    q[3] = floor_int(P[1] * inv - oy);
}

static inline int min3(int a, int b, int c) { int m = a < b ? a : b; return m < c ? m : c; }
static inline int max3(int a, int b, int c) { int m = a > b ? a : b; return m > c ? m : c; }

static void raster_tri(pk_raster *rs, long i0, long i1, long i2, int outer, int kind)
{
    const int32_t *q0 = rs->span + 4 * i0, *q1 = rs->span + 4 * i1, *q2 = rs->span + 4 * i2;
    const int ia = min3(q0[0], q1[0], q2[0]), ib = max3(q0[1], q1[1], q2[1]);
    if (ia > ib) return; /* most triangles of a fan cover no centre */
    const int ja = min3(q0[2], q1[2], q2[2]), jb = max3(q0[3], q1[3], q2[3]);
    if (ja > jb) return;
    racs_pack *pk = rs->pk;
    const double cell = pk->cfg.cell_mm;
    const double *P0 = rs->pt + 3 * i0, *P1 = rs->pt + 3 * i1, *P2 = rs->pt + 3 * i2;
    const double e1x = P1[0] - P0[0], e1y = P1[1] - P0[1], e2x = P2[0] - P0[0], e2y = P2[1] - P0[1];
    const double det = e1x * e2y - e1y * e2x;
    if (fabs(det) < 1e-9 * cell * cell) return;
    const int R = pk->R;
    if (ia < 0 || ja < 0 || ib >= R || jb >= R) { rs->overflow = 1; return; }
    /* facing down (its outward normal points down): the item's bottom fans
     * are listed in the same corner order as its top fans, the walls
     * outward */
    const int down = kind == PK_SURF_BOTTOM ? det > 0 : det < 0;
    const int set_b = (rs->faces & PK_FACES_DOWN) && (down || rs->faces == PK_FACES_ALL);
    const int set_t = (rs->faces & PK_FACES_UP) && (!down || rs->faces == PK_FACES_ALL);
    if (!set_b && !set_t) return;
    const double id = 1.0 / det, tol = -1e-9;
    const double dz1 = P1[2] - P0[2], dz2 = P2[2] - P0[2];
    /* P1 -> P2 in the counter-clockwise order: top (horizontal, leftwards) or left (downwards) */
    double ex = P2[0] - P1[0], ey = P2[1] - P1[1];
    if (det < 0) { ex = -ex; ey = -ey; }
    const double tol0 = !outer || ey < -1e-12 * cell || (fabs(ey) <= 1e-12 * cell && ex < 0) ? tol : -tol;
    for (int iy = ja; iy <= jb; iy++) {
        const double dy = rs->y0 + iy * cell - P0[1];
        for (int ix = ia; ix <= ib; ix++) {
            const double dx = rs->x0 + ix * cell - P0[0];
            const double s = (dx * e2y - dy * e2x) * id, r = (e1x * dy - e1y * dx) * id;
            if (s < tol || r < tol || s + r > 1 - tol0) continue;
            const float z = (float)(P0[2] + s * dz1 + r * dz2 + rs->zc);
            const long k = (long)iy * R + ix;
            pk->rm[k] = 1;
            if (set_b && z < pk->rb[k]) pk->rb[k] = z;
            if (set_t && z > pk->rt[k]) pk->rt[k] = z;
            if (ix < rs->box[0]) rs->box[0] = ix;
            if (ix > rs->box[2]) rs->box[2] = ix;
            if (iy < rs->box[1]) rs->box[1] = iy;
            if (iy > rs->box[3]) rs->box[3] = iy;
        }
    }
}

/* The part of polygon p (n corners x, y, z; at most PK_CLIP_MAX - 1) on the
 * side of the line x[a] = c where sgn (x[a] - c) >= 0, into o; z is linear
 * along each edge. Returns the corner count. */
#define PK_CLIP_MAX 10
static int clip_axis(double (*p)[3], int n, int a, double c, double sgn, double (*o)[3])
{
    int m = 0;
    for (int i = 0, j = n - 1; i < n; j = i++) {
        const double *u = p[j], *v = p[i];
        const double du = sgn * (u[a] - c), dv = sgn * (v[a] - c);
        if (du >= 0) { o[m][0] = u[0]; o[m][1] = u[1]; o[m][2] = u[2]; m++; }
        if ((du >= 0) != (dv >= 0)) {
            const double t = du / (du - dv);
            for (int k = 0; k < 3; k++) o[m][k] = u[k] + t * (v[k] - u[k]);
            o[m][a] = c;
            m++;
        }
    }
    return m;
}

/* The integral of z over polygon p (signed: counter-clockwise positive),
 * z linear on it: a fan from the first corner, each triangle's signed area
 * times its mean z. */
static double z_integral(double (*p)[3], int n)
{
    double s = 0;
    for (int i = 1; i + 1 < n; i++) {
        const double cr = (p[i][0] - p[0][0]) * (p[i + 1][1] - p[0][1]) - (p[i][1] - p[0][1]) * (p[i + 1][0] - p[0][0]);
        s += cr * (p[0][2] + p[i][2] + p[i + 1][2]);
    }
    return s / 6.0;
}

static void add_depth(pk_raster *rs, int ix, int iy, double v)
{
    rs->pk->rl[(long)iy * rs->pk->R + ix] += v;
    if (ix < rs->lbox[0]) rs->lbox[0] = ix;
    if (ix > rs->lbox[2]) rs->lbox[2] = ix;
    if (iy < rs->lbox[1]) rs->lbox[1] = iy;
    if (iy > rs->lbox[3]) rs->lbox[3] = iy;
}

/* One triangle's share of the solid's depth over each target cell it
 * overlaps: the integral of its height over its projection clipped to the
 * cell's square (in cells, so a whole cell weighs 1), + where the solid's
 * surface faces up, - where down. Summed over the closed surface, that is
 * per cell the solid's volume over the cell's square / cell^2, the mean
 * length of the vertical lines through the square inside the solid; over
 * all cells, the solid's volume, at any orientation (up to rounding). */
static void depth_tri(pk_raster *rs, long i0, long i1, long i2, int kind)
{
    const racs_pack *pk = rs->pk;
    const double inv = 1.0 / pk->cfg.cell_mm;
    /* in cells, target cell ix spanning [ix, ix + 1) */
    double p[3][3];
    const long id[3] = { i0, i1, i2 };
    for (int c = 0; c < 3; c++) {
        const double *P = rs->pt + 3 * id[c];
        p[c][0] = (P[0] - rs->x0) * inv + 0.5;
        p[c][1] = (P[1] - rs->y0) * inv + 0.5;
        p[c][2] = kind == PK_SURF_BOTTOM ? -P[2] : P[2]; /* the bottoms are listed like the tops */
    }
    double ulo = p[0][0], uhi = ulo, vlo = p[0][1], vhi = vlo;
    for (int c = 1; c < 3; c++) {
        if (p[c][0] < ulo) ulo = p[c][0];
        if (p[c][0] > uhi) uhi = p[c][0];
        if (p[c][1] < vlo) vlo = p[c][1];
        if (p[c][1] > vhi) vhi = p[c][1];
    }
    if (uhi - ulo < 1e-12 && vhi - vlo < 1e-12) return;
    const int ia = floor_int(ulo), ib = floor_int(uhi), ja = floor_int(vlo), jb = floor_int(vhi);
    const int R = pk->R;
    if (ia < 0 || ja < 0 || ib >= R || jb >= R) { rs->overflow = 1; return; }
    if (ia == ib && ja == jb) { add_depth(rs, ia, ja, z_integral(p, 3)); return; }
    double s[PK_CLIP_MAX][3], t[PK_CLIP_MAX][3], r[PK_CLIP_MAX][3], q[PK_CLIP_MAX][3];
    for (int ix = ia; ix <= ib; ix++) {
        /* the column strip [ix, ix + 1) */
        int n = 3;
        double (*cur)[3] = p;
        if (ix > ia) { n = clip_axis(cur, n, 0, ix, 1.0, s); cur = s; }
        if (ix < ib && n) { n = clip_axis(cur, n, 0, ix + 1, -1.0, t); cur = t; }
        if (n < 3) continue;
        double lo = cur[0][1], hi = lo;
        for (int c = 1; c < n; c++) {
            if (cur[c][1] < lo) lo = cur[c][1];
            if (cur[c][1] > hi) hi = cur[c][1];
        }
        const int ya = floor_int(lo), yb = floor_int(hi);
        for (int iy = ya; iy <= yb; iy++) {
            int m = n;
            double (*cc)[3] = cur;
            if (iy > ya) { m = clip_axis(cc, m, 1, iy, 1.0, r); cc = r; }
            if (iy < yb && m) { m = clip_axis(cc, m, 1, iy + 1, -1.0, q); cc = q; }
            if (m >= 3) add_depth(rs, ix, iy, z_integral(cc, m));
        }
    }
}

/* A triangle of the surface: its centres' extremes, and its depth integral when asked */
static void surface_tri(pk_raster *rs, long i0, long i1, long i2, int outer, int kind)
{
    if (rs->len) depth_tri(rs, i0, i1, i2, kind);
    raster_tri(rs, i0, i1, i2, outer, kind);
}

/* Gives the depth integral over each cell outside the footprint (a sliver
 * of the solid that covers no centre) to the footprint cells next to it:
 * in equal parts to those sharing a side, else to those sharing a corner,
 * else to those in the next rings out (up to 3 cells away; equal parts, so
 * a half turn gives the same split). The footprint's lengths then sum to
 * the solid's volume. Cells of box b only. */
static void give_slivers(racs_pack *pk, const int *b)
{
    const int R = pk->R;
    for (int iy = b[1]; iy <= b[3]; iy++)
        for (int ix = b[0]; ix <= b[2]; ix++) {
            const long k = (long)iy * R + ix;
            if (pk->rm[k] || pk->rl[k] == 0.0) continue;
            for (int ring = 1; ring <= 3; ring++) {
                long to[24];
                int n = 0;
                for (int pass = 0; pass < (ring == 1 ? 2 : 1) && n == 0; pass++)
                    for (int dy = -ring; dy <= ring; dy++)
                        for (int dx = -ring; dx <= ring; dx++) {
                            if (dx != -ring && dx != ring && dy != -ring && dy != ring) continue;
                            if (ring == 1 && (pass == 0) != (dx == 0 || dy == 0)) continue;
                            const int x = ix + dx, y = iy + dy;
                            if (x < 0 || y < 0 || x >= R || y >= R || !pk->rm[(long)y * R + x]) continue;
                            to[n++] = (long)y * R + x;
                        }
                if (n == 0) continue;
                const double share = pk->rl[k] / n;
                for (int i = 0; i < n; i++) pk->rl[to[i]] += share;
                break;
            }
        }
}

/* Rotates item-frame point (u, v, z about zc) by m and shifts it by sh. */
static void rotate_point(const double m[9], const double sh[2], double u, double v, double z, double *out)
{
    out[0] = m[0] * u + m[1] * v + m[2] * z + sh[0];
    out[1] = m[3] * u + m[4] * v + m[5] * z + sh[1];
    out[2] = m[6] * u + m[7] * v + m[8] * z;
}

/* 3-D: the item as a smooth solid of the same volume. Its top (bottom)
 * surface is, over each cell, the fan of four triangles from the cell's own
 * height at its centre to its corners, a corner's height being the mean of
 * the item cells around it; the sides are walls along the mask's edge from
 * the bottom's corners to the top's. Over the cells the fans weigh each
 * cell's height 1/3 at its centre and 4 x 1/6 at its corners, so the solid's
 * volume is the columns' exactly. Rasterising that closed surface at the
 * target cell centres gives per centre the lowest and highest point of the
 * rotated solid on the vertical line through it, as the identity samples
 * the item. With the lengths (pk->want_len, the full render only) every
 * triangle's height is also integrated over its projection clipped to each
 * target cell's square (depth_tri): per cell the solid's volume over the
 * square / cell^2, its mean depth there (pk->rl), the slivers over cells
 * whose centre the solid misses given to their footprint neighbours
 * (give_slivers), so the lengths sum to the solid's volume at any
 * orientation, up to rounding (test_3d_rotation_keeps_volume). Sampled on
 * the centre lines instead, the lengths summed to the volume only to the
 * sampling of the footprint's outline (up to 1.7 % off for nuggets 17-25
 * cells across). The extents stay the centre line's [lowest, highest]: the
 * fit and the surface read those. The columns' own boxes would not do:
 * tilted, their steps leave notches that a vertical line leaves and
 * re-enters, filled in by [lowest, highest] (+1.5-3.5 % volume); splatting
 * 2 x 2 points per cell kept the extremes of whatever landed in a target
 * cell (+3.7 % yaw only, -3.3 % at 30 deg). The rotated item is shifted
 * horizontally by sh (mm) so that it turns about the cell corner nearest
 * its centre: a quarter turn of an item with an odd and an even side then
 * maps cell centres onto cell centres, instead of onto the cells' edges
 * (where the outline lies on a row of target centres: +2.8 % volume). Every
 * corner and centre is rotated once (pk->rpt), each triangle then only
 * rasterised. Returns 1 on overflow of the grid. */
static int render_3d_rotated(racs_pack *pk, const double m[9], const double sh[2], double zc, int Px, int Py,
                             int *box, int *lbox, int faces, double *zmax)
{
    const int w = pk->iw, h = pk->ih, cw = w + 1;
    const double cell = pk->cfg.cell_mm;
    const long nc = (long)cw * (h + 1), ncell = (long)w * h;
    /* rotated points: bottom corners, top corners, bottom centres, top centres */
    double *cbot = pk->rpt, *ctop = cbot + 3 * nc, *mbot = ctop + 3 * nc, *mtop = mbot + 3 * ncell;
    /* the same points by index: corners of the bottom, of the top, centres of the bottom, of the top */
    const long kbot = 0, ktop = nc, mb = 2 * nc, mt = 2 * nc + ncell;
    pk_raster rs;
    rs.pk = pk;
    rs.faces = faces;
    rs.pt = pk->rpt;
    rs.span = pk->rpi;
    rs.zc = zc;
    rs.x0 = (-Px - 0.5 * w + 0.5) * cell;
    rs.y0 = (-Py - 0.5 * h + 0.5) * cell;
    const double inv = 1.0 / cell;
    rs.len = pk->want_len && faces == PK_FACES_ALL;
    double zhi = -1e30; /* every rendered height is a mix of these points' */
    for (int cj = 0; cj <= h; cj++)
        for (int ci = 0; ci <= w; ci++) {
            double sb = 0, st = 0;
            int n = 0;
            for (int dj = -1; dj <= 0; dj++)
                for (int di = -1; di <= 0; di++) {
                    const int i = ci + di, j = cj + dj;
                    if (i < 0 || j < 0 || i >= w || j >= h || !pk->im[(long)j * w + i]) continue;
                    sb += pk->ib[(long)j * w + i];
                    st += pk->it[(long)j * w + i];
                    n++;
                }
            if (!n) continue; /* no item cell touches this corner: never read */
            const long q = (long)cj * cw + ci;
            const double u = (ci - 0.5 * w) * cell, v = (cj - 0.5 * h) * cell;
            rotate_point(m, sh, u, v, sb / n - zc, cbot + 3 * q);
            rotate_point(m, sh, u, v, st / n - zc, ctop + 3 * q);
            if (cbot[3 * q + 2] > zhi) zhi = cbot[3 * q + 2];
            if (ctop[3 * q + 2] > zhi) zhi = ctop[3 * q + 2];
            bound_point(&rs, inv, kbot + q);
            bound_point(&rs, inv, ktop + q);
        }
    for (int j = 0; j < h; j++)
        for (int i = 0; i < w; i++) {
            const long q = (long)j * w + i;
            if (!pk->im[q]) continue;
            const double u = (i + 0.5 - 0.5 * w) * cell, v = (j + 0.5 - 0.5 * h) * cell;
            rotate_point(m, sh, u, v, pk->ib[q] - zc, mbot + 3 * q);
            rotate_point(m, sh, u, v, pk->it[q] - zc, mtop + 3 * q);
            if (mbot[3 * q + 2] > zhi) zhi = mbot[3 * q + 2];
            if (mtop[3 * q + 2] > zhi) zhi = mtop[3 * q + 2];
            bound_point(&rs, inv, mb + q);
            bound_point(&rs, inv, mt + q);
        }
    for (int k = 0; k < 4; k++) rs.box[k] = box[k];
    rs.lbox[0] = rs.lbox[1] = pk->R; rs.lbox[2] = rs.lbox[3] = -1;
    rs.overflow = 0;
    /* corners of a cell in fan order, and the neighbour across each fan side (-y, +x, +y, -x) */
    static const int ki[5] = { 0, 1, 1, 0, 0 }, kj[5] = { 0, 0, 1, 1, 0 };
    static const int ni[4] = { 0, 1, 0, -1 }, nj[4] = { -1, 0, 1, 0 };
    for (int j = 0; j < h; j++)
        for (int i = 0; i < w; i++) {
            const long q = (long)j * w + i;
            if (!pk->im[q]) continue;
            for (int e = 0; e < 4; e++) {
                const long ca = (long)(j + kj[e]) * cw + i + ki[e], cb = (long)(j + kj[e + 1]) * cw + i + ki[e + 1];
                const int xi = i + ni[e], yj = j + nj[e];
                const int outer = !(xi >= 0 && yj >= 0 && xi < w && yj < h && pk->im[(long)yj * w + xi]);
                surface_tri(&rs, mt + q, ktop + ca, ktop + cb, outer, PK_SURF_TOP);
                surface_tri(&rs, mb + q, kbot + ca, kbot + cb, outer, PK_SURF_BOTTOM);
                if (!outer) continue;
                /* the mask's edge: a wall from the bottom's corners to the top's */
                surface_tri(&rs, kbot + ca, kbot + cb, ktop + cb, 0, PK_SURF_WALL);
                surface_tri(&rs, kbot + ca, ktop + cb, ktop + ca, 0, PK_SURF_WALL);
            }
        }
    if (rs.len && !rs.overflow) give_slivers(pk, rs.lbox);
    for (int k = 0; k < 4; k++) box[k] = rs.box[k];
    for (int k = 0; k < 4; k++) lbox[k] = rs.lbox[k];
    *zmax = zhi;
    return rs.overflow;
}

/* Writes orientation src's cells into the render grid turned half a turn
 * about the vertical: the render of its half-turn partner (see
 * half_turn_of). Turned about the cell corner (or centre) the renders turn
 * about, target centres land on target centres: column ix goes to cx - ix
 * (cx = w mod 2 + 2 Px + w - 1) and the heights and solid lengths stay.
 * tops: the cells' tops, else their bottoms. Returns the written box in
 * box. */
static void write_half_turn(racs_pack *pk, const pk_orient *src, int tops, int *box)
{
    const int R = pk->R, w = pk->iw, h = pk->ih;
    const int Px = (R - w) / 2, Py = (R - h) / 2;
    const int cx = w % 2 + 2 * Px + w - 1, cy = h % 2 + 2 * Py + h - 1;
    const pk_cell *cl = pk->cells + src->cells;
    const float *ln = pk->want_len ? pk->lens + src->cells : NULL;
    for (int i = 0; i < src->n; i++) {
        const int ix = cx - (src->gx + cl[i].dx), iy = cy - (src->gy + cl[i].dy);
        const long k = (long)iy * R + ix;
        pk->rm[k] = 1;
        pk->rb[k] = cl[i].b;
        pk->rt[k] = tops ? cl[i].t : cl[i].b;
        if (ln) pk->rl[k] = ln[i];
    }
    box[0] = cx - (src->gx + src->w - 1);
    box[1] = cy - (src->gy + src->h - 1);
    box[2] = cx - src->gx;
    box[3] = cy - src->gy;
}

/* The item's rotation centre height (the centre of its z range) and its
 * columns' centre of mass (item frame about the grid centre, mm). */
static double item_frame(const racs_pack *pk, double com[3])
{
    const int w = pk->iw, h = pk->ih;
    const double cell = pk->cfg.cell_mm;
    float zlo = PK_BIG, zhi = -PK_BIG;
    double sw = 0, su = 0, sv = 0, sz = 0;
    for (int j = 0; j < h; j++)
        for (int i = 0; i < w; i++) {
            const long q = (long)j * w + i;
            if (!pk->im[q]) continue;
            if (pk->ib[q] < zlo) zlo = pk->ib[q];
            if (pk->it[q] > zhi) zhi = pk->it[q];
            double wt = (double)pk->it[q] - (double)pk->ib[q];
            if (wt < 1e-6) wt = 1e-6;
            sw += wt;
            su += wt * (i + 0.5 - 0.5 * w) * cell;
            sv += wt * (j + 0.5 - 0.5 * h) * cell;
            sz += wt * 0.5 * ((double)pk->ib[q] + (double)pk->it[q]);
        }
    com[0] = su / sw; com[1] = sv / sw; com[2] = sz / sw;
    return 0.5 * ((double)zlo + (double)zhi);
}

/* 3-D: the horizontal shift (mm) that turns the item about the cell corner
 * nearest its centre (see render_3d_rotated). */
static void corner_shift(const racs_pack *pk, const double m[9], double sh[2])
{
    const double cell = pk->cfg.cell_mm;
    /* d: the centre's offset from its nearest corner (0 or half a cell); sh = d - R d */
    const double dx = (0.5 * pk->iw - pk->iw / 2) * cell, dy = (0.5 * pk->ih - pk->ih / 2) * cell;
    sh[0] = dx - (m[0] * dx + m[1] * dy);
    sh[1] = dy - (m[3] * dx + m[4] * dy);
}

/* Is orientation o's top rendered only on demand (pk_orient_top)? Rotated
 * 3-D orientations whose search needs only the bottoms: the tops are read
 * by the crown test (near the lid), the wall-contact limit, lowest-top's
 * cost and the commit. Never when the lengths are wanted (the wall-contact
 * limit reads them): a render with its tops on demand has no lengths. */
static int top_on_demand(const racs_pack *pk, const pk_orient *o)
{
    return !pk->is2d && !(o->tilt == 0.0 && o->yaw == 0.0) && pk->cfg.wall_contact_max < 0 &&
           pk->cfg.cost != RACS_PACK_LOWEST_TOP;
}

int pk_orient_top(racs_pack *pk, int oi)
{
    pk_orient *o = &pk->orient[oi];
    if (o->top_ready) return RACS_OK;
    const int R = pk->R;
    int box[4] = { R, R, -1, -1 }, lbox[4] = { R, R, -1, -1 };
    int overflow = 0;
    if (o->mirror >= 0 && pk->orient[o->mirror].n > 0) {
        /* the partner's tops turned, as its bottoms were */
        const int rc = pk_orient_top(pk, o->mirror);
        if (rc < 0) return rc;
        write_half_turn(pk, &pk->orient[o->mirror], 1, box);
    } else {
        double m[9], sh[2], zmax;
        rotation(o, m);
        corner_shift(pk, m, sh);
        const int Px = (R - pk->iw) / 2, Py = (R - pk->ih) / 2;
        overflow = render_3d_rotated(pk, m, sh, pk->zc, Px, Py, box, lbox, PK_FACES_UP, &zmax);
    }
    pk_cell *cl = pk->cells + o->cells;
    float tmax = -PK_BIG;
    for (int i = 0; i < o->n && !overflow; i++) {
        const long k = (long)(o->gy + cl[i].dy) * R + o->gx + cl[i].dx;
        /* a cell the bottoms reached is reached by the tops (the same closed surface) */
        const float t = pk->rt[k] > cl[i].b ? pk->rt[k] : cl[i].b;
        cl[i].t = t;
        if (t > tmax) tmax = t;
    }
    box_union(box, lbox);
    if (box[2] >= 0) clear_box(pk, box[0], box[1], box[2], box[3]);
    if (overflow) return RACS_ESIZE; /* cannot happen: the bottoms' render fitted the same triangles */
    o->tmax = tmax;
    o->top_ready = 1;
    return RACS_OK;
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
    const int lazy = top_on_demand(pk, o);
    double m[9], com[3];
    rotation(o, m);
    /* rotate about the centre of the item's z range */
    const double zc = item_frame(pk, com);
    pk->zc = zc;
    const int Px = (R - w) / 2, Py = pk->is2d ? 0 : (R - h) / 2;
    /* the render grid is clear on entry (create clears it, every render
     * clears the box it wrote) */
    int x0 = R, y0 = Ry, x1 = -1, y1 = -1; /* box of the cells written */
    int lbox[4] = { R, Ry, -1, -1 };       /* ... and of the solid lengths summed (pk->rl) */
    int summed = 0;                        /* pk->rl holds the solid lengths (else they are t - b) */
    int overflow = 0;
    double sh[2] = { 0.0, 0.0 }; /* horizontal shift of the rendered item (mm) */
    int have_top = 1;            /* the render has the tops (else pk_orient_top, on demand) */
    float tbound = 0.0f;         /* without them: an upper bound of the highest top */
    if (pk->is2d && !ident) {
        overflow = render_2d_rotated(pk, m, zc, Px, &x0, &x1);
        if (x1 >= 0) y0 = y1 = 0;
    } else if (!ident && o->mirror >= 0 && pk->orient[o->mirror].n > 0) {
        /* the partner's render turned: no rasterising */
        const pk_orient *p = &pk->orient[o->mirror];
        corner_shift(pk, m, sh);
        int box[4];
        write_half_turn(pk, p, p->top_ready, box);
        x0 = box[0]; y0 = box[1]; x1 = box[2]; y1 = box[3];
        summed = 1;
        have_top = p->top_ready;
        tbound = p->tmax; /* the same heights: the partner's bound (or its exact top) */
    } else if (!ident) {
        corner_shift(pk, m, sh);
        int box[4] = { R, Ry, -1, -1 };
        double zmax;
        overflow = render_3d_rotated(pk, m, sh, zc, Px, Py, box, lbox, lazy ? PK_FACES_DOWN : PK_FACES_ALL, &zmax);
        x0 = box[0]; y0 = box[1]; x1 = box[2]; y1 = box[3];
        summed = 1;
        have_top = !lazy;
        tbound = (float)(zmax + zc) + 1e-3f; /* above every rendered height (each mixes these points') */
    }
    /* the identity is the input, cell for cell */
    for (int j = 0; j < h && ident; j++)
        for (int i = 0; i < w; i++) {
            if (!pk->im[j * w + i]) continue;
            const int ix = i + Px, iy = pk->is2d ? 0 : j + Py;
            if (ix < x0) x0 = ix;
            if (ix > x1) x1 = ix;
            if (iy < y0) y0 = iy;
            if (iy > y1) y1 = iy;
            const long k = (long)iy * R + ix;
            pk->rm[k] = 1;
            pk->rb[k] = pk->ib[j * w + i];
            pk->rt[k] = pk->it[j * w + i];
        }
    /* everything written, to clear on the way out */
    int dirty[4] = { x0, y0, x1, y1 };
    box_union(dirty, lbox);
    if (overflow) { clear_box(pk, dirty[0], dirty[1], dirty[2], dirty[3]); return RACS_ESIZE; }
    /* the written box is the trimmed grid; list its cells */
    if (x1 < 0) {
        if (dirty[2] >= 0) clear_box(pk, dirty[0], dirty[1], dirty[2], dirty[3]);
        return RACS_EDEGENERATE;
    }
    o->w = x1 - x0 + 1;
    o->h = y1 - y0 + 1;
    o->ox = Px + 0.5 * w + sh[0] / cell - x0;
    o->oy = pk->is2d ? 0.0 : Py + 0.5 * h + sh[1] / cell - y0;
    if (o->w > pk->W || o->h > pk->H) { clear_box(pk, dirty[0], dirty[1], dirty[2], dirty[3]); return RACS_ESIZE; }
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
            c->t = have_top ? pk->rt[k] : c->b; /* else on demand: pk_orient_top */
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
    if (n > 0) sort_cells(cl, pk->sort_tmp, n);
    /* the lengths, in the sorted order, when a rule reads them (the tops are then never on demand) */
    float *ln = pk->want_len ? pk->lens + pool_at : NULL; /* lens is NULL without the rule */
    for (int i = 0; ln && i < n; i++)
        ln[i] = summed ? (float)pk->rl[(long)(y0 + cl[i].dy) * R + x0 + cl[i].dx] : cl[i].t - cl[i].b;
    clear_box(pk, dirty[0], dirty[1], dirty[2], dirty[3]);
    o->n = n;
    o->cells = pool_at;
    o->bmin = bmin;
    o->tmax = have_top ? tmax : tbound;
    o->top_ready = have_top;
    o->gx = x0;
    o->gy = y0;
    o->com_x = sx / sw;
    o->com_y = pk->is2d ? 0.5 : sy / sw;
    o->com_z = sz / sw;
    if (!pk->is2d && !ident) {
        /* the item's own centre of mass turned with it (the renders' tops
         * are not all there to weigh; the rotation keeps the centre) */
        double c[3];
        rotate_point(m, sh, com[0], com[1], com[2] - zc, c);
        o->com_x = c[0] / cell + Px + 0.5 * w - x0;
        o->com_y = c[1] / cell + Py + 0.5 * h - y0;
        o->com_z = c[2] + zc;
    }
    /* bound samples, spread over the bottom-sorted list (index 0 = lowest) */
    int32_t *smp = pk->samples + (long)oi * (PK_SAMPLE_COARSE + PK_SAMPLE_FINE);
    o->ns_coarse = n < PK_SAMPLE_COARSE ? n : PK_SAMPLE_COARSE;
    o->ns_fine = n < PK_SAMPLE_FINE ? n : PK_SAMPLE_FINE;
    /* the footprint's extreme cells first: they meet the wall first */
    int ext[8] = { 0, 0, 0, 0, 0, 0, 0, 0 };
    int best[8];
    for (int i = 0; i < n; i++) {
        const pk_cell *c = &cl[i];
        const int key[8] = { -c->dx, c->dx, -c->dy, c->dy, -c->dx - c->dy, c->dx + c->dy, c->dx - c->dy, c->dy - c->dx };
        for (int k = 0; k < 8; k++)
            if (i == 0 || key[k] > best[k]) { best[k] = key[k]; ext[k] = i; }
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
