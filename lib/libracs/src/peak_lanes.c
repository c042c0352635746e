/*
 * peak_lanes.c - the FIR refinement of racs_peak_refine_ (detectors FIR and
 * AUTO) on 8 profiles at once in AVX2 float lanes, for the 8-bit fast paths.
 *
 * One profile at a time the refinement is a few hundred dependent scalar
 * steps (walks, a minimum, the FIR responses, a cubic's Newton steps):
 * ~120 ns, several times the DRAM read of its samples. Here the samples
 * around each profile's maximum are transposed so that the vector of
 * offset d holds every lane's sample at m + d, converted to floats only
 * at the offsets the refinement reaches; the walks run to the longest
 * lane with masks, the FIR taps of each lane's kernel are gathered (a
 * lane's taps past its own kernel half are 0 and add exactly nothing).
 * Every lane does the float operations of the scalar code in the same
 * order (no FMA), so its results are the same floats (tests/c/test_peak.c
 * compares them with the generic path).
 *
 * A lane is handed back to the scalar code (its bit clear in the returned
 * mask) wherever that code would leave the common path: a flat top (clipped
 * below the configured level), AUTO's fit (a weak peak among others, a
 * background slope), a zero crossing more than 3 samples from the maximum,
 * a non-finite result. The caller hands in only profiles whose maximum is
 * not clipped and lies a full detector radius inside the profile.
 */
#include "peak_detect.h"



#if defined(__SSE2__) && !defined(RACS_PEAK_NO_SIMD)
#include <emmintrin.h>

void racs_peak_transpose16_(const uint8_t *const rows[16], uint8_t *dst, size_t dlen)
{
    __m128i a[16], b[16], c[16];
    for (int k = 0; k < 16; k++) a[k] = _mm_loadu_si128((const __m128i *)(const void *)rows[k]);
    for (int k = 0; k < 8; k++) { /* rows 2k, 2k+1: 16-bit lanes = columns */
        b[2 * k] = _mm_unpacklo_epi8(a[2 * k], a[2 * k + 1]);
        b[2 * k + 1] = _mm_unpackhi_epi8(a[2 * k], a[2 * k + 1]);
    }
    for (int k = 0; k < 4; k++) { /* rows 4k..4k+3: 32-bit lanes = columns */
        c[4 * k] = _mm_unpacklo_epi16(b[4 * k], b[4 * k + 2]);
        c[4 * k + 1] = _mm_unpackhi_epi16(b[4 * k], b[4 * k + 2]);
        c[4 * k + 2] = _mm_unpacklo_epi16(b[4 * k + 1], b[4 * k + 3]);
        c[4 * k + 3] = _mm_unpackhi_epi16(b[4 * k + 1], b[4 * k + 3]);
    }
    for (int g = 0; g < 4; g++) { /* columns 4g..4g+3, rows 0-7 and 8-15, then whole */
        __m128i lo0 = _mm_unpacklo_epi32(c[g], c[4 + g]), hi0 = _mm_unpackhi_epi32(c[g], c[4 + g]);
        __m128i lo1 = _mm_unpacklo_epi32(c[8 + g], c[12 + g]), hi1 = _mm_unpackhi_epi32(c[8 + g], c[12 + g]);
        uint8_t *d = dst + (size_t)(4 * g) * dlen;
        _mm_storeu_si128((__m128i *)(void *)d, _mm_unpacklo_epi64(lo0, lo1));
        _mm_storeu_si128((__m128i *)(void *)(d + dlen), _mm_unpackhi_epi64(lo0, lo1));
        _mm_storeu_si128((__m128i *)(void *)(d + 2 * dlen), _mm_unpacklo_epi64(hi0, hi1));
        _mm_storeu_si128((__m128i *)(void *)(d + 3 * dlen), _mm_unpackhi_epi64(hi0, hi1));
    }
}

#endif

#ifdef RACS_PEAK_HAVE_LANES
#include <immintrin.h>
#include <math.h>

#define W0 RACS_PEAK_LANES_BEFORE
#define WN (RACS_PEAK_LANES_BEFORE + RACS_PEAK_LANES_AFTER)

typedef __m256 vf;
typedef __m256i vi;

#define TGT __attribute__((target("avx2")))

TGT static inline vf at(const float *wf, int d) { return _mm256_loadu_ps(wf + (size_t)(d + W0) * 8); }
TGT static inline vf gather_at(const float *wf, vi d)
{
    const vi lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
    vi idx = _mm256_add_epi32(_mm256_slli_epi32(_mm256_add_epi32(d, _mm256_set1_epi32(W0)), 3), lane);
    return _mm256_i32gather_ps(wf, idx, 4);
}
TGT static inline vf sel(vf a, vf b, vf m) { return _mm256_blendv_ps(a, b, m); } /* m ? b : a */
TGT static inline vi seli(vi a, vi b, vf m) { return _mm256_castps_si256(_mm256_blendv_ps(_mm256_castsi256_ps(a), _mm256_castsi256_ps(b), m)); }
TGT static inline vf asf(vi x) { return _mm256_castsi256_ps(x); }
TGT static inline vi asi(vf x) { return _mm256_castps_si256(x); }
#define CMP(a, b, op) _mm256_cmp_ps((a), (b), (op))

/* The lanes' samples as floats, converted only at the offsets the
 * refinement reads (a walk, the baseline's region, the kernel's taps: ~25
 * of WN for a stripe a few pixels wide), straight from the rows of bytes
 * they come from: f[g][(d + W0) * 8 + i] is lane 8g + i's sample at offset
 * d from its maximum, for d in [lo, hi]. Row d + W0 of top (stride apart)
 * holds every lane's byte at offset d, except lanes whose maximum lies s
 * rows below the first one's (sel[s], s <= spread), which take row
 * d + W0 + s; btop (NULL: none) the same for the background. */
typedef struct lane_win {
    float f[2][WN * 8];
    int lo, hi;
    const uint8_t *top, *btop;
    size_t stride, bstride;
    int spread;
    unsigned any; /* bit s: some lane takes row + s */
    __m128i sel[16];
} lane_win;

/* The 16 lanes' bytes at offset d of rows r (a stride apart, blended). */
TGT static inline __m128i win_row(const lane_win *w, const uint8_t *r, size_t stride)
{
    __m128i v = _mm_loadu_si128((const __m128i *)(const void *)r);
    for (int s = 1; s <= w->spread; s++)
        if (w->any >> s & 1u)
            v = _mm_blendv_epi8(v, _mm_loadu_si128((const __m128i *)(const void *)(r + (size_t)s * stride)), w->sel[s]);
    return v;
}

/* Converts offsets a..b of both groups. */
TGT static void win_convert(lane_win *w, int a, int b)
{
    for (int d = a; d <= b; d++) {
        const __m128i v = win_row(w, w->top + (size_t)(d + W0) * w->stride, w->stride);
        __m128i bv = _mm_setzero_si128();
        if (w->btop) bv = win_row(w, w->btop + (size_t)(d + W0) * w->bstride, w->bstride);
        for (int g = 0; g < 2; g++) {
            vi x = _mm256_cvtepu8_epi32(g ? _mm_unpackhi_epi64(v, v) : v);
            if (w->btop) x = _mm256_sub_epi32(x, _mm256_cvtepu8_epi32(g ? _mm_unpackhi_epi64(bv, bv) : bv));
            _mm256_storeu_ps(w->f[g] + (size_t)(d + W0) * 8, _mm256_cvtepi32_ps(x));
        }
    }
}

/* Offsets a..b converted (cut to the window). */
TGT static inline void need(lane_win *w, int a, int b)
{
    if (a < -W0) a = -W0;
    if (b > WN - W0 - 1) b = WN - W0 - 1;
    if (w->lo > w->hi) {
        win_convert(w, a, b);
        w->lo = a;
        w->hi = b;
        return;
    }
    if (a < w->lo) { win_convert(w, a, w->lo - 1); w->lo = a; }
    if (b > w->hi) { win_convert(w, w->hi + 1, b); w->hi = b; }
}

/* The walk of racs_peak_refine_ from the maximum towards dir (-1, +1) while
 * the next sample is > level, at most hw steps: the offset where it stops,
 * and (vin, vout) the samples at the stop and one beyond it. */
/* (inlined: the first walk's stop samples are not used, and go) */
TGT __attribute__((always_inline)) static inline vi walk(lane_win *lw, int g, int dir, int hw, vf level, vf *vin,
                                                         vf *vout, unsigned *ok)
{
    const float *wf = lw->f[g];
    vf alive = asf(_mm256_set1_epi32(-1));
    vi pos = _mm256_setzero_si256();
    vf prev = at(wf, 0), vo = prev, vn = prev;
    /* the window holds hw + 1 samples on each side only up to W0 - 1 */
    const int cap = hw < W0 - 1 ? hw : W0 - 2;
    int have = dir < 0 ? -lw->lo : lw->hi; /* steps converted on this side */
    for (int s = 1; s <= cap; s++) {
        if (s > have) {
            need(lw, dir < 0 ? -s - 7 : s, dir < 0 ? -s : s + 7);
            have = dir < 0 ? -lw->lo : lw->hi;
        }
        vf x = at(wf, dir * s);
        vf go = _mm256_and_ps(alive, CMP(x, level, _CMP_GT_OQ));
        vf stop = _mm256_andnot_ps(go, alive);
        vn = sel(vn, prev, stop);
        vo = sel(vo, x, stop);
        pos = _mm256_add_epi32(pos, _mm256_and_si256(asi(go), _mm256_set1_epi32(dir)));
        alive = go;
        prev = x;
        if (!_mm256_movemask_ps(alive)) break;
    }
    if (cap < hw) { /* longer walks leave the window: the scalar code's */
        *ok &= ~(unsigned)_mm256_movemask_ps(alive);
        alive = _mm256_setzero_ps();
    }
    /* lanes that walked all hw steps stop at the radius */
    if (_mm256_movemask_ps(alive)) {
        need(lw, dir * (cap + 1), dir * (cap + 1));
        need(lw, dir * cap, dir * cap);
        vn = sel(vn, at(wf, dir * cap), alive);
        vo = sel(vo, at(wf, dir * (cap + 1)), alive);
    }
    *vin = vn;
    *vout = vo;
    return pos;
}

/* Refines lanes [0, n) of one group of 8 (window wf, 8 floats per offset);
 * returns the lanes done. */
TGT static unsigned refine8(const racs_peak_params *p, lane_win *lw, int gi, unsigned want, int rad,
                            const uint16_t *flags_in, racs_peak_result *out)
{
    const float *wf = lw->f[gi];
    const int hw = p->half_window;
    const vf B = _mm256_set1_ps(p->baseline), T = _mm256_set1_ps(p->threshold), half_c = _mm256_set1_ps(0.5f);
    const vf pk = at(wf, 0);
    unsigned ok = want;
    vi flags = _mm256_setr_epi32(flags_in[0], flags_in[1], flags_in[2], flags_in[3], flags_in[4], flags_in[5],
                                 flags_in[6], flags_in[7]);
    vf low = CMP(_mm256_sub_ps(pk, B), _mm256_set1_ps(2.0f * (p->threshold - p->baseline)), _CMP_LT_OQ);
    flags = _mm256_or_si256(flags, _mm256_and_si256(asi(low), _mm256_set1_epi32(RACS_PEAK_FLAG_LOW_CONTRAST)));
    if (p->detector == RACS_PEAK_AUTO) { /* a weak peak among others: the fit */
        vi weak = _mm256_set1_epi32(RACS_PEAK_FLAG_LOW_CONTRAST | RACS_PEAK_FLAG_MULTI);
        ok &= ~(unsigned)_mm256_movemask_ps(asf(_mm256_cmpeq_epi32(_mm256_and_si256(flags, weak), weak)));
    }
    /* a flat top of 3 equal samples: clipped */
    vf em1 = CMP(at(wf, -1), pk, _CMP_EQ_OQ), em2 = CMP(at(wf, -2), pk, _CMP_EQ_OQ);
    vf ep1 = CMP(at(wf, 1), pk, _CMP_EQ_OQ), ep2 = CMP(at(wf, 2), pk, _CMP_EQ_OQ);
    vf flat = _mm256_or_ps(_mm256_or_ps(_mm256_and_ps(em1, em2), _mm256_and_ps(em1, ep1)), _mm256_and_ps(ep1, ep2));
    ok &= ~(unsigned)_mm256_movemask_ps(_mm256_and_ps(flat, CMP(pk, T, _CMP_GT_OQ)));
    if (!ok) return 0;

    /* the local baseline: least sample of the half-maximum run (from the
     * frame's baseline) widened by its length + 3, within +-hw */
    vf d0, d1;
    vf half0 = _mm256_add_ps(B, _mm256_mul_ps(half_c, _mm256_sub_ps(pk, B)));
    vi l0 = walk(lw, gi, -1, hw, half0, &d0, &d1, &ok), r0 = walk(lw, gi, 1, hw, half0, &d0, &d1, &ok);
    vi e = _mm256_add_epi32(_mm256_sub_epi32(r0, l0), _mm256_set1_epi32(3));
    vi bl = _mm256_max_epi32(_mm256_sub_epi32(l0, e), _mm256_set1_epi32(-hw));
    vi bh = _mm256_min_epi32(_mm256_add_epi32(r0, e), _mm256_set1_epi32(hw));
    /* the baseline's region inside the window, or the scalar code's */
    ok &= ~(unsigned)_mm256_movemask_ps(asf(_mm256_or_si256(_mm256_cmpgt_epi32(_mm256_set1_epi32(-W0), bl),
                                                            _mm256_cmpgt_epi32(bh, _mm256_set1_epi32(WN - W0 - 1)))));
    bl = _mm256_max_epi32(bl, _mm256_set1_epi32(-W0));
    bh = _mm256_min_epi32(bh, _mm256_set1_epi32(WN - W0 - 1));
    if (!ok) return 0;
    int blo = hw, bhi = -hw;
    {
        int t[8];
        _mm256_storeu_si256((vi *)(void *)t, bl);
        for (int i = 0; i < 8; i++) blo = t[i] < blo ? t[i] : blo;
        _mm256_storeu_si256((vi *)(void *)t, bh);
        for (int i = 0; i < 8; i++) bhi = t[i] > bhi ? t[i] : bhi;
    }
    need(lw, blo, bhi);
    /* the minimum of exact integers in any order: two chains of min only */
    const vf inf = _mm256_set1_ps(INFINITY);
    vf base = inf, base2 = inf;
    for (int d = blo; d <= bhi; d++) {
        vi dv = _mm256_set1_epi32(d);
        vf out = asf(_mm256_or_si256(_mm256_cmpgt_epi32(bl, dv), _mm256_cmpgt_epi32(dv, bh)));
        vf x = sel(at(wf, d), inf, out);
        if ((d - blo) & 1) base2 = _mm256_min_ps(base2, x);
        else base = _mm256_min_ps(base, x);
    }
    base = _mm256_min_ps(base, base2);
    const vf half = _mm256_add_ps(base, _mm256_mul_ps(half_c, _mm256_sub_ps(pk, base)));
    vf vl0, vl1, vr0, vr1;
    const vi l = walk(lw, gi, -1, hw, half, &vl0, &vl1, &ok), rr = walk(lw, gi, 1, hw, half, &vr0, &vr1, &ok);
    const vi radv = _mm256_set1_epi32(rad);
    /* the half-level crossings (line coordinates: the maximum at rad) */
    vf xl_in = _mm256_add_ps(_mm256_cvtepi32_ps(_mm256_add_epi32(radv, _mm256_sub_epi32(l, _mm256_set1_epi32(1)))),
                             _mm256_div_ps(_mm256_sub_ps(half, vl1), _mm256_sub_ps(vl0, vl1)));
    vf xl_out = _mm256_sub_ps(_mm256_cvtepi32_ps(_mm256_add_epi32(radv, l)), half_c);
    vf xl = sel(xl_out, xl_in, _mm256_and_ps(CMP(vl1, half, _CMP_LE_OQ), CMP(vl0, vl1, _CMP_GT_OQ)));
    vf xr_in = _mm256_add_ps(_mm256_cvtepi32_ps(_mm256_add_epi32(radv, rr)),
                             _mm256_div_ps(_mm256_sub_ps(vr0, half), _mm256_sub_ps(vr0, vr1)));
    vf xr_out = _mm256_add_ps(_mm256_cvtepi32_ps(_mm256_add_epi32(radv, rr)), half_c);
    vf xr = sel(xr_out, xr_in, _mm256_and_ps(CMP(vr1, half, _CMP_LE_OQ), CMP(vr0, vr1, _CMP_GT_OQ)));
    const vf width = _mm256_sub_ps(xr, xl);
    vi cut = _mm256_or_si256(_mm256_cmpeq_epi32(l, _mm256_set1_epi32(-hw)), _mm256_cmpeq_epi32(rr, _mm256_set1_epi32(hw)));
    flags = _mm256_or_si256(flags, _mm256_and_si256(cut, _mm256_set1_epi32(RACS_PEAK_FLAG_SUSPECT)));

    /* the kernel of each lane, as fir_index() picks it */
    vf s = p->fir_sigma > 0.0f ? _mm256_set1_ps(p->fir_sigma) : _mm256_div_ps(width, _mm256_set1_ps(2.3548f));
    vf x = _mm256_add_ps(_mm256_mul_ps(_mm256_sub_ps(s, half_c), _mm256_set1_ps(4.0f)), half_c);
    vi k = _mm256_cvttps_epi32(x);
    k = seli(k, _mm256_set1_epi32(RACS_PEAK_FIR_COUNT - 1), CMP(x, _mm256_set1_ps((float)RACS_PEAK_FIR_COUNT), _CMP_GE_OQ));
    k = seli(_mm256_setzero_si256(), k, CMP(x, _mm256_set1_ps(1.0f), _CMP_GE_OQ));
    /* one kernel for every lane wanted (a stripe of even width): its taps
     * broadcast instead of gathered, the same values */
    int ku = -1;
    {
        int t[8];
        _mm256_storeu_si256((vi *)(void *)t, k);
        for (int i = 0; i < 8; i++)
            if (want >> i & 1u) ku = ku == -1 || ku == t[i] ? t[i] : -2;
    }
    const vi h = ku >= 0 ? _mm256_set1_epi32(p->fir->half[ku]) : _mm256_i32gather_epi32(p->fir->half, k, 4);
    const vf sk = ku >= 0 ? _mm256_set1_ps(p->fir->sigma[ku]) : _mm256_i32gather_ps(p->fir->sigma, k, 4);
    int hmax = 0;
    if (ku >= 0) {
        hmax = p->fir->half[ku];
    } else {
        int t[8];
        _mm256_storeu_si256((vi *)(void *)t, h);
        for (int i = 0; i < 8; i++) hmax = want >> i & 1u && t[i] > hmax ? t[i] : hmax;
    }
    /* the responses at offsets -4 .. 5, j ascending as in fir_g */
    /* ten named accumulators: an array of them the compiler keeps in memory */
    vf g0_ = _mm256_setzero_ps(), g1_ = g0_, g2_ = g0_, g3_ = g0_, g4_ = g0_, g5_ = g0_, g6_ = g0_, g7_ = g0_,
       g8_ = g0_, g9_ = g0_;
    const vi kt = _mm256_mullo_epi32(k, _mm256_set1_epi32(RACS_PEAK_FIR_MAXHALF));
    /* the taps' samples, and AUTO's end slope's */
    need(lw, -4 - hmax, 5 + hmax);
    if (p->detector == RACS_PEAK_AUTO) need(lw, -hmax - 3, hmax + 3);
    for (int j = 1; j <= hmax; j++) {
        const vf w = ku >= 0 ? _mm256_set1_ps(p->fir->taps[ku][j - 1]) : _mm256_i32gather_ps(&p->fir->taps[0][j - 1], kt, 4);
        const float *lo = wf + (size_t)(W0 - 4 - j) * 8, *hi = wf + (size_t)(W0 - 4 + j) * 8;
#define RACS_ACC(q) g##q##_ = _mm256_add_ps(g##q##_, _mm256_mul_ps(w, _mm256_sub_ps(_mm256_loadu_ps(lo + 8 * (q)), _mm256_loadu_ps(hi + 8 * (q)))))
        RACS_ACC(0); RACS_ACC(1); RACS_ACC(2); RACS_ACC(3); RACS_ACC(4);
        RACS_ACC(5); RACS_ACC(6); RACS_ACC(7); RACS_ACC(8); RACS_ACC(9);
#undef RACS_ACC
    }
    const vf g[10] = {g0_, g1_, g2_, g3_, g4_, g5_, g6_, g7_, g8_, g9_};
#define G(o) g[(o) + 4]
    /* deriv_bracket: from the maximum the way the response points */
    const vf zero = _mm256_setzero_ps();
    vf g0 = G(0), found = zero;
    vi a = _mm256_setzero_si256();
    vf ga = zero, gb = zero, gm = zero, g2 = zero;
    const vf neg = CMP(g0, zero, _CMP_LT_OQ), posi = CMP(g0, zero, _CMP_GT_OQ);
    /* falling side: the first i = 0..3 with g(i+1) >= 0; rising side:
     * the first i = -1..-3 with g(i) < 0; the bracket is [i, i+1] */
    for (int c = 0; c < 7; c++) {
        const int i = c < 4 ? c : 3 - c;
        vf hit = c < 4 ? _mm256_and_ps(neg, CMP(G(i + 1), zero, _CMP_GE_OQ)) : _mm256_and_ps(posi, CMP(G(i), zero, _CMP_LT_OQ));
        hit = _mm256_andnot_ps(found, hit);
        a = seli(a, _mm256_set1_epi32(i), hit);
        ga = sel(ga, G(i), hit);
        gb = sel(gb, G(i + 1), hit);
        gm = sel(gm, G(i - 1), hit);
        g2 = sel(g2, G(i + 2), hit);
        found = _mm256_or_ps(found, hit);
    }
#undef G
    const vf flatg = _mm256_andnot_ps(_mm256_or_ps(neg, posi), asf(_mm256_set1_epi32(-1))); /* g(m) == 0 */
    found = _mm256_or_ps(found, flatg);
    ok &= (unsigned)_mm256_movemask_ps(found);
    /* cubic_cross */
    const vf third = _mm256_set1_ps(1.0f / 3.0f), sixth = _mm256_set1_ps(1.0f / 6.0f);
    vf xc = _mm256_div_ps(_mm256_xor_ps(ga, _mm256_set1_ps(-0.0f)), _mm256_sub_ps(gb, ga));
    const vf c0 = ga;
    const vf c1 = _mm256_sub_ps(_mm256_add_ps(_mm256_sub_ps(_mm256_mul_ps(_mm256_xor_ps(gm, _mm256_set1_ps(-0.0f)), third),
                                                            _mm256_mul_ps(ga, half_c)), gb), _mm256_mul_ps(g2, sixth));
    const vf c2 = _mm256_add_ps(_mm256_sub_ps(_mm256_mul_ps(gm, half_c), ga), _mm256_mul_ps(gb, half_c));
    const vf c3 = _mm256_add_ps(_mm256_mul_ps(_mm256_sub_ps(g2, gm), sixth), _mm256_mul_ps(_mm256_sub_ps(ga, gb), half_c));
    vf run = CMP(ga, gb, _CMP_NEQ_OQ);
    for (int it = 0; it < 3 && _mm256_movemask_ps(run); it++) {
        vf pv = _mm256_add_ps(_mm256_mul_ps(_mm256_add_ps(_mm256_mul_ps(_mm256_add_ps(_mm256_mul_ps(c3, xc), c2), xc), c1), xc), c0);
        vf dp = _mm256_add_ps(_mm256_mul_ps(_mm256_add_ps(_mm256_mul_ps(_mm256_mul_ps(_mm256_set1_ps(3.0f), c3), xc),
                                                          _mm256_mul_ps(_mm256_set1_ps(2.0f), c2)), xc), c1);
        vf dz = CMP(dp, zero, _CMP_EQ_OQ);
        vf dd = _mm256_div_ps(pv, dp), nx = _mm256_sub_ps(xc, dd);
        vf inb = _mm256_and_ps(CMP(nx, zero, _CMP_GE_OQ), CMP(nx, _mm256_set1_ps(1.0f), _CMP_LE_OQ));
        vf step = _mm256_andnot_ps(dz, _mm256_and_ps(run, inb));
        xc = sel(xc, nx, step);
        vf small = CMP(_mm256_andnot_ps(_mm256_set1_ps(-0.0f), dd), _mm256_set1_ps(1e-2f), _CMP_LT_OQ);
        run = _mm256_andnot_ps(small, step);
    }
    vf af = _mm256_cvtepi32_ps(_mm256_add_epi32(radv, a));
    vf pos = sel(_mm256_add_ps(af, xc), af, CMP(ga, gb, _CMP_EQ_OQ));
    if (p->detector == RACS_PEAK_AUTO) {
        /* end_slope over [m - h - 2, m + h + 2]: past 0.02 px the fit */
        /* (the lanes not wanted cut to hmax: they read converted samples only) */
        vi h2 = _mm256_add_epi32(_mm256_min_epi32(h, _mm256_set1_epi32(hmax)), _mm256_set1_epi32(2)),
           one = _mm256_set1_epi32(1);
        vi lo = _mm256_sub_epi32(_mm256_setzero_si256(), h2);
        vf lsum, rsum;
        if (ku >= 0) {
            const int e = hmax + 2;
            lsum = _mm256_add_ps(_mm256_add_ps(at(wf, -e - 1), at(wf, -e)), at(wf, -e + 1));
            rsum = _mm256_add_ps(_mm256_add_ps(at(wf, e - 1), at(wf, e)), at(wf, e + 1));
        } else {
            lsum = _mm256_add_ps(_mm256_add_ps(gather_at(wf, _mm256_sub_epi32(lo, one)), gather_at(wf, lo)),
                                 gather_at(wf, _mm256_add_epi32(lo, one)));
            rsum = _mm256_add_ps(_mm256_add_ps(gather_at(wf, _mm256_sub_epi32(h2, one)), gather_at(wf, h2)),
                                 gather_at(wf, _mm256_add_epi32(h2, one)));
        }
        vf span = _mm256_mul_ps(_mm256_set1_ps(3.0f), _mm256_cvtepi32_ps(_mm256_add_epi32(h2, h2)));
        vf gs = _mm256_div_ps(_mm256_sub_ps(rsum, lsum), span);
        vf amp = _mm256_sub_ps(pk, base);
        vf tilt = _mm256_mul_ps(_mm256_mul_ps(_mm256_mul_ps(_mm256_andnot_ps(_mm256_set1_ps(-0.0f), gs), sk), sk),
                                _mm256_set1_ps(2.83f));
        vf fit = _mm256_and_ps(CMP(amp, zero, _CMP_GT_OQ), CMP(tilt, _mm256_mul_ps(_mm256_set1_ps(0.02f), amp), _CMP_GT_OQ));
        ok &= ~(unsigned)_mm256_movemask_ps(fit);
    }
    /* finite results only (the scalar code flags the others) */
    vf fin = CMP(_mm256_andnot_ps(_mm256_set1_ps(-0.0f), pos), _mm256_set1_ps(INFINITY), _CMP_LT_OQ);
    ok &= (unsigned)_mm256_movemask_ps(fin);
    float tp[8], tk[8], tw[8];
    int tf[8];
    _mm256_storeu_ps(tp, pos);
    _mm256_storeu_ps(tk, pk);
    _mm256_storeu_ps(tw, width);
    _mm256_storeu_si256((vi *)(void *)tf, flags);
    for (int i = 0; i < 8; i++) {
        if (!(ok >> i & 1u)) continue;
        out[i].pos = tp[i];
        out[i].peak = tk[i];
        out[i].width = tw[i];
        out[i].flags = (uint16_t)tf[i];
    }
    return ok;
}

/* The lanes of `want` (bit i: lane i) refined from lw (nothing converted yet). */
TGT static unsigned refine_window(const racs_peak_params *p, lane_win *lw, unsigned want, const uint16_t flags_in[16],
                                  racs_peak_result out[16])
{
    const int rad = racs_peak_radius_(p);
    unsigned done = 0;
    lw->lo = 0;
    lw->hi = -1;
    need(lw, -2, 2); /* the maximum and the flat-top test */
    for (int g = 0; g < 2; g++) {
        const unsigned w8 = want >> (8 * g) & 0xffu;
        if (w8) done |= refine8(p, lw, g, w8, rad, flags_in + 8 * g, out + 8 * g) << (8 * g);
    }
    return done;
}

/* Whether the lanes can refine with p (and the caller's window fits the radius). */
static int lanes_apply(const racs_peak_params *p)
{
    if (p->detector != RACS_PEAK_FIR && p->detector != RACS_PEAK_AUTO) return 0;
    const int rad = racs_peak_radius_(p);
    /* the window inside the radius the caller has; 4 steps of the bracket */
    return rad >= W0 && rad >= WN - W0 && p->half_window >= 4;
}

TGT unsigned racs_peak_refine_lanes_(const racs_peak_params *p, const uint8_t *const src[16],
                                     const uint8_t *const bg[16], int n, const uint16_t flags_in[16],
                                     racs_peak_result out[16])
{
    if (!lanes_apply(p) || n <= 0) return 0;
    uint8_t win[WN][16], bwin[WN][16];
    const uint8_t *rows[16];
    for (int c = 0; c < WN; c += 16) {
        for (int i = 0; i < 16; i++) rows[i] = src[i < n ? i : 0] - W0 + c;
        racs_peak_transpose16_(rows, &win[c][0], 16);
        if (bg) {
            for (int i = 0; i < 16; i++) rows[i] = bg[i < n ? i : 0] - W0 + c;
            racs_peak_transpose16_(rows, &bwin[c][0], 16);
        }
    }
    lane_win lw;
    lw.top = &win[0][0];
    lw.btop = bg ? &bwin[0][0] : NULL;
    lw.stride = lw.bstride = 16;
    lw.spread = 0;
    lw.any = 0;
    return refine_window(p, &lw, n >= 16 ? 0xffffu : (1u << n) - 1u, flags_in, out);
}

/* lw's rows for 16 adjacent columns from col (and bg), m[i] the row of
 * lane i's maximum, for the lanes of want (the others take any of these
 * rows): where the maxima share a row, the frame's rows are the lanes'
 * offsets already; up to 15 rows apart, each offset blends the rows the
 * lanes need (sel); further apart, win and bwin are filled byte by byte. */
TGT static void column_source(lane_win *lw, uint8_t win[WN][16], uint8_t bwin[WN][16], const uint8_t *col,
                              size_t stride, const uint8_t *bg, size_t bstride, const int m[16], unsigned want)
{
    int lo = 1 << 30, hi = -1;
    for (int i = 0; i < 16; i++)
        if (want >> i & 1u) {
            lo = m[i] < lo ? m[i] : lo;
            hi = m[i] > hi ? m[i] : hi;
        }
    lw->spread = 0;
    lw->any = 0;
    if (hi - lo > 15) { /* byte by byte */
        for (int i = 0; i < 16; i++) {
            const int r = want >> i & 1u ? m[i] : lo;
            const uint8_t *c = col + (size_t)(r - W0) * stride + i;
            for (int d = 0; d < WN; d++) win[d][i] = c[(size_t)d * stride];
            if (!bg) continue;
            c = bg + (size_t)(r - W0) * bstride + i;
            for (int d = 0; d < WN; d++) bwin[d][i] = c[(size_t)d * bstride];
        }
        lw->top = &win[0][0];
        lw->btop = bg ? &bwin[0][0] : NULL;
        lw->stride = lw->bstride = 16;
        return;
    }
    lw->top = col + (size_t)(lo - W0) * stride;
    lw->btop = bg ? bg + (size_t)(lo - W0) * bstride : NULL;
    lw->stride = stride;
    lw->bstride = bstride;
    uint8_t off[16];
    for (int i = 0; i < 16; i++) off[i] = (uint8_t)(want >> i & 1u ? m[i] - lo : 0);
    const __m128i ov = _mm_loadu_si128((const __m128i *)(const void *)off);
    lw->spread = hi - lo;
    for (int s = 1; s <= lw->spread; s++) {
        lw->sel[s] = _mm_cmpeq_epi8(ov, _mm_set1_epi8((char)s));
        lw->any |= (unsigned)(_mm_movemask_epi8(lw->sel[s]) != 0) << s;
    }
}

TGT unsigned racs_peak_refine_cols_(const racs_peak_params *p, const uint8_t *col, size_t stride, const uint8_t *bg,
                                    size_t bstride, const int m[16], unsigned want, const uint16_t flags_in[16],
                                    racs_peak_result out[16])
{
    if (!lanes_apply(p) || !want) return 0;
    uint8_t win[WN][16], bwin[WN][16];
    lane_win lw;
    column_source(&lw, win, bwin, col, stride, bg, bstride, m, want);
    return refine_window(p, &lw, want, flags_in, out);
}
#endif

typedef int racs_peak_lanes_iso_c_; /* ISO C: a translation unit declares something (plain C builds) */
