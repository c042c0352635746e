/* pack_ground.c - maps derived from the ground, kept up to date
 * incrementally after each commit so a placement never rescans them:
 *   mins[k]: min of the ground over a 2^k x 2^k window (bounds of the search),
 *   phase:   mins[PK_TOP] rearranged by x mod 16 (the top blocks' bounds),
 *   maxs[k]: max of the inside ground over the same window (the stability
 *            pre-check: where no cell can reach the item, nothing touches),
 *   rowmax/smax: max over the sector window (the lowest sector of sec. 4.3.3). */
#include "pack_internal.h"

static int clampi(int v, int lo, int hi) { return v < lo ? lo : v > hi ? hi : v; }

/* Sliding-window max over S cells along one axis, for nc adjacent lanes at
 * once: lane c of position x is dst[x*dstride + c] = max of src[(x+q)*sstride
 * + c], q < S, for x in [lo, hi]; PK_BIG where the window runs off the end
 * (n). Van Herk / Gil-Werman: block prefix and suffix maxima over blocks of S
 * starting at lo, so a window is two lookups whatever S is (the naive loop
 * cost S per cell: ~40 % of an SGA band update at 36"). The lanes let the
 * column pass read rows contiguously instead of striding down one column.
 * Exact: a max of the same values. work: 3 * n * nc floats. */
static void window_max(const float *src, long sstride, int nc, int n, int lo, int hi, int S,
                       float *dst, long dstride, float *work)
{
    const int end = hi + S - 1 < n - 1 ? hi + S - 1 : n - 1;
    const int len = end - lo + 1;
    float *line = work, *pre = work + (long)n * nc, *suf = work + 2L * n * nc;
    for (int j = 0; j < len; j++)
        for (int c = 0; c < nc; c++) line[j * nc + c] = src[(long)(lo + j) * sstride + c];
    for (int b = 0; b < len; b += S) {           /* blocks of S from lo: no division per cell */
        const int e = b + S < len ? b + S : len;
        for (int c = 0; c < nc; c++) pre[b * nc + c] = line[b * nc + c];
        for (int j = b + 1; j < e; j++)
            for (int c = 0; c < nc; c++) {
                const float v = line[j * nc + c], p = pre[(j - 1) * nc + c];
                pre[j * nc + c] = v > p ? v : p;
            }
        for (int c = 0; c < nc; c++) suf[(e - 1) * nc + c] = line[(e - 1) * nc + c];
        for (int j = e - 2; j >= b; j--)
            for (int c = 0; c < nc; c++) {
                const float v = line[j * nc + c], q = suf[(j + 1) * nc + c];
                suf[j * nc + c] = v > q ? v : q;
            }
    }
    for (int x = lo; x <= hi; x++) {
        const int j = x - lo;
        for (int c = 0; c < nc; c++) {
            float v;
            if (x + S > n) v = PK_BIG;
            else {
                v = suf[j * nc + c];
                if (pre[(j + S - 1) * nc + c] > v) v = pre[(j + S - 1) * nc + c];
                if (v < -PK_BIG) v = -PK_BIG;
            }
            dst[(long)x * dstride + c] = v;
        }
    }
}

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
        /* the interior (both neighbours on the grid) without branches, so it
         * vectorises; the last s columns and rows keep what is on the grid */
        const int xin = x1 < W - 1 - s ? x1 : W - 1 - s;
        for (int y = ay0; y <= y1; y++) {
            const long r = (long)y * W;
            const int down = !pk->is2d && y + s < H;
            const float *restrict a0 = a + r, *restrict am0 = am + r;
            const float *restrict a1 = a0 + (down ? (long)s * W : 0), *restrict am1 = am0 + (down ? (long)s * W : 0);
            float *restrict d0 = d + r, *restrict dm0 = dm + r;
            int x = ax0;
            for (; x <= xin; x++) {
                float v = a0[x], u = am0[x];
                v = a0[x + s] < v ? a0[x + s] : v;
                u = am0[x + s] > u ? am0[x + s] : u;
                v = a1[x] < v ? a1[x] : v;
                u = am1[x] > u ? am1[x] : u;
                v = a1[x + s] < v ? a1[x + s] : v;
                u = am1[x + s] > u ? am1[x + s] : u;
                d0[x] = v;
                dm0[x] = u;
            }
            for (; x <= x1; x++) {
                float v = a0[x], u = am0[x];
                v = a1[x] < v ? a1[x] : v;
                u = am1[x] > u ? am1[x] : u;
                d0[x] = v;
                dm0[x] = u;
            }
        }
        if (k == PK_TOP && pk->phase) {
            const int S = 1 << PK_TOP, L = pk->phase_len;
            for (int y = ay0; y <= y1; y++)
                for (int x = ax0; x <= x1; x++)
                    pk->phase[((long)y * S + (x & (S - 1))) * L + (x >> PK_TOP)] = d[(long)y * W + x];
        }
    }
    /* sector maxima: rows first, then columns, each a sliding-window max */
    const int S = pk->sector, Sy = pk->is2d ? 1 : pk->sector;
    int rx0 = clampi(x0 - S + 1, 0, W - 1);
    for (int y = y0; y <= y1; y++)
        window_max(pk->g + (long)y * W, 1, 1, W, rx0, x1, S, pk->tmp + (long)y * W, 1, pk->wline);
    int sy0 = clampi(y0 - Sy + 1, 0, H - 1);
    for (int x = rx0; x <= x1; x += PK_WLANES) {
        const int nc = x1 - x + 1 < PK_WLANES ? x1 - x + 1 : PK_WLANES;
        window_max(pk->tmp + x, W, nc, H, sy0, y1, Sy, pk->smax + x, W, pk->wline);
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
