/* pack_ground.c - maps derived from the ground, kept up to date
 * incrementally after each commit so a placement never rescans them:
 *   mins[k]: min of the ground over a 2^k x 2^k window (bounds of the search),
 *   phase:   mins[PK_TOP] rearranged by x mod 16 (the top blocks' bounds),
 *   maxs[k]: max of the inside ground over the same window (the stability
 *            pre-check: where no cell can reach the item, nothing touches),
 *   rowmax/smax: max over the sector window (the lowest sector of sec. 4.3.3). */
#include "pack_internal.h"

static int clampi(int v, int lo, int hi) { return v < lo ? lo : v > hi ? hi : v; }

void pk_ground_update(racs_pack *pk, int x0, int y0, int x1, int y1, int rising)
{
    const int W = pk->W, H = pk->H;
    x0 = clampi(x0, 0, W - 1); x1 = clampi(x1, 0, W - 1);
    y0 = clampi(y0, 0, H - 1); y1 = clampi(y1, 0, H - 1);
    /* maxs[0]: the ground inside, -PK_BIG outside */
    for (int y = y0; y <= y1; y++)
        for (int x = x0; x <= x1; x++) {
            long i = (long)y * W + x;
            pk->maxs[0][i] = pk->g[i] >= PK_BIG * 0.5f ? -PK_BIG : pk->g[i];
        }
    /* min and max pyramids */
    for (int k = 1; k <= PK_LEVELS; k++) {
        const int s = 1 << (k - 1);
        const float *a = pk->mins[k - 1], *am = pk->maxs[k - 1];
        float *d = pk->mins[k], *dm = pk->maxs[k];
        int ax0 = clampi(x0 - (1 << k) + 1, 0, W - 1);
        int ay0 = pk->is2d ? 0 : clampi(y0 - (1 << k) + 1, 0, H - 1);
        for (int y = ay0; y <= y1; y++) {
            for (int x = ax0; x <= x1; x++) {
                long i = (long)y * W + x;
                float v = a[i], u = am[i];
                if (x + s < W) {
                    if (a[i + s] < v) v = a[i + s];
                    if (am[i + s] > u) u = am[i + s];
                }
                if (!pk->is2d && y + s < H) {
                    const long j = i + (long)s * W;
                    if (a[j] < v) v = a[j];
                    if (am[j] > u) u = am[j];
                    if (x + s < W) {
                        if (a[j + s] < v) v = a[j + s];
                        if (am[j + s] > u) u = am[j + s];
                    }
                }
                d[i] = v;
                dm[i] = u;
            }
        }
        if (k == PK_TOP && pk->phase) {
            const int S = 1 << PK_TOP, L = pk->phase_len;
            for (int y = ay0; y <= y1; y++)
                for (int x = ax0; x <= x1; x++)
                    pk->phase[((long)y * S + (x & (S - 1))) * L + (x >> PK_TOP)] = d[(long)y * W + x];
        }
    }
    /* sector maxima: rows first, then columns */
    const int S = pk->sector, Sy = pk->is2d ? 1 : pk->sector;
    int rx0 = clampi(x0 - S + 1, 0, W - 1);
    for (int y = y0; y <= y1; y++) {
        for (int x = rx0; x <= x1; x++) {
            float v = -PK_BIG;
            if (x + S > W) v = PK_BIG;
            else
                for (int q = 0; q < S; q++) {
                    float g = pk->g[(long)y * W + x + q];
                    if (g > v) v = g;
                }
            pk->tmp[(long)y * W + x] = v;
        }
    }
    int sy0 = clampi(y0 - Sy + 1, 0, H - 1);
    for (int y = sy0; y <= y1; y++) {
        for (int x = rx0; x <= x1; x++) {
            float v = -PK_BIG;
            if (y + Sy > H) v = PK_BIG;
            else
                for (int q = 0; q < Sy; q++) {
                    float g = pk->tmp[(long)(y + q) * W + x];
                    if (g > v) v = g;
                }
            pk->smax[(long)y * W + x] = v;
        }
    }
    /* lowest sector: the lowest window wholly inside; without one, the lowest
     * cell. After a commit the ground only rose, and only in the region, so
     * the minima stand unless their cell is in it: then no rescan */
    const long a = pk->smax_arg, b = pk->g_arg;
    const int ax = (int)(a % W), ay = (int)(a / W), bx = (int)(b % W), by = (int)(b / W);
    if (!rising || (ax >= rx0 && ax <= x1 && ay >= sy0 && ay <= y1) || (bx >= x0 && bx <= x1 && by >= y0 && by <= y1)) {
        float lo = PK_BIG, lo_cell = PK_BIG;
        long la = 0, lb = 0;
        for (long i = 0; i < pk->WH; i++) {
            if (pk->smax[i] < lo) { lo = pk->smax[i]; la = i; }
            if (pk->g[i] < lo_cell) { lo_cell = pk->g[i]; lb = i; }
        }
        pk->smax_arg = la;
        pk->g_arg = lb;
    }
    const float lo = pk->smax[pk->smax_arg], lo_cell = pk->g[pk->g_arg];
    pk->sector_low = lo < PK_BIG * 0.5f ? lo : lo_cell;
}
