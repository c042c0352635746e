/*
 * peak_fit.c - the least-squares Gaussian of racs/peak.h (RACS_PEAK_GAUSSFIT):
 * a Gaussian beam of peak A, centre c and width s integrated over each
 * pixel, on a linear background b0 + b1 (i - m),
 *
 *   f_i = A s sqrt(pi/2) [erf(t+ / sqrt2) - erf(t- / sqrt2)] + b0 + b1 (i - m),
 *   t+- = (i +- 1/2 - c) / s,
 *
 * fitted by Gauss-Newton from the caller's start (CoG centre, width from
 * the measured run). It is the maximum-likelihood estimate under white
 * noise, so it reaches the Cramer-Rao bound of the pixel-integrated beam,
 * and the slope term takes out a background gradient that shifts every
 * symmetric-window estimator. Clipped samples carry no information about
 * the beam's height and are left out: the flanks fix the centre.
 *
 * Per iteration one exp per pixel edge: the erf comes from the same
 * exponential (Abramowitz & Stegun 7.1.26, |error| < 1.5e-7), so a 20-sample
 * window costs 21 exp calls and a 5x5 Cholesky solve.
 */
#include "peak_detect.h"

#include <math.h>

#define FIT_MAX 160 /* samples a fit window may hold (2 * RACS_PEAK_MAX_HALF_WINDOW + 1 + slack) */
#define FIT_NP 5
#define FIT_ITER 10

/* erf(t / sqrt2) given e = exp(-t^2 / 2). */
static double erf_from_exp(double t, double e)
{
    double x = fabs(t) * 0.70710678118654752;
    double k = 1.0 / (1.0 + 0.3275911 * x);
    double y = 1.0 - (((((1.061405429 * k - 1.453152027) * k) + 1.421413741) * k - 0.284496736) * k
                      + 0.254829592) * k * e;
    return t < 0 ? -y : y;
}

/* Solves the symmetric positive definite n x n system a x = b in place
 * (Cholesky); 0 when it is singular. */
static int chol_solve(double a[FIT_NP][FIT_NP], double *b, int n)
{
    for (int j = 0; j < n; j++) {
        double d = a[j][j];
        for (int k = 0; k < j; k++) d -= a[j][k] * a[j][k];
        if (!(d > 0.0)) return 0;
        d = sqrt(d);
        a[j][j] = d;
        for (int i = j + 1; i < n; i++) {
            double s = a[i][j];
            for (int k = 0; k < j; k++) s -= a[i][k] * a[j][k];
            a[i][j] = s / d;
        }
    }
    for (int i = 0; i < n; i++) {
        double s = b[i];
        for (int k = 0; k < i; k++) s -= a[i][k] * b[k];
        b[i] = s / a[i][i];
    }
    for (int i = n - 1; i >= 0; i--) {
        double s = b[i];
        for (int k = i + 1; k < n; k++) s -= a[k][i] * b[k];
        b[i] = s / a[i][i];
    }
    return 1;
}

/* Residuals' sum of squares at q, and (when jtj is not NULL) the normal
 * equations of the Gauss-Newton step. */
static double evaluate(const float *v, const uint8_t *sat, float clip, int a, int b, int m, const double *q,
                       double jtj[FIT_NP][FIT_NP], double *jtr)
{
    const double A = q[0], c = q[1], s = q[2], b0 = q[3], b1 = q[4];
    const double k = s * 1.2533141373155003; /* s sqrt(pi/2) */
    double tl = ((double)a - 0.5 - c) / s, el = exp(-0.5 * tl * tl), El = erf_from_exp(tl, el);
    double sse = 0.0;
    if (jtj)
        for (int i = 0; i < FIT_NP; i++) {
            jtr[i] = 0.0;
            for (int j = 0; j <= i; j++) jtj[i][j] = 0.0;
        }
    for (int i = a; i <= b; i++) {
        double tr = ((double)i + 0.5 - c) / s, er = exp(-0.5 * tr * tr), Er = erf_from_exp(tr, er);
        if (!((sat && sat[i]) || v[i] >= clip)) {
            double g = k * (Er - El);
            double x = (double)(i - m);
            double res = (double)v[i] - (A * g + b0 + b1 * x);
            sse += res * res;
            if (jtj) {
                double J[FIT_NP] = {g, A * (el - er), A * (g / s - (tr * er - tl * el)), 1.0, x};
                for (int p = 0; p < FIT_NP; p++) {
                    jtr[p] += J[p] * res;
                    for (int r = 0; r <= p; r++) jtj[p][r] += J[p] * J[r];
                }
            }
        }
        tl = tr;
        el = er;
        El = Er;
    }
    return sse;
}

float racs_peak_gauss_fit_(const float *v, const uint8_t *sat, float clip, int a, int b, int m, float c0,
                           float s0, float base, float *height)
{
    *height = 0.0f;
    if (b - a + 1 > FIT_MAX || b - a < 4) return NAN;
    int used = 0, left = 0, right = 0;
    float top = -INFINITY;
    for (int i = a; i <= b; i++) {
        if ((sat && sat[i]) || v[i] >= clip) continue;
        used++;
        if ((float)i < c0 - 0.5f) left++;
        if ((float)i > c0 + 0.5f) right++;
        if (v[i] > top) top = v[i];
    }
    /* five parameters; the centre needs a flank on each side */
    if (used < FIT_NP + 2 || left < 2 || right < 2) return NAN;
    int clipped = used < b - a + 1;
    double q[FIT_NP] = {(double)(top - base) * (clipped ? 1.5 : 1.0), (double)c0,
                        s0 > 0.3f ? (double)s0 : 0.3, (double)base, 0.0};
    if (!(q[0] > 0.0)) q[0] = 1.0;
    double jtj[FIT_NP][FIT_NP], jtr[FIT_NP];
    double sse = evaluate(v, sat, clip, a, b, m, q, jtj, jtr);
    const double smax = (double)(b - a + 1);
    for (int it = 0; it < FIT_ITER; it++) {
        /* a touch of Levenberg damping keeps a flat direction (A against s on
         * a clipped top) from sending the step to infinity */
        for (int i = 0; i < FIT_NP; i++) jtj[i][i] *= 1.0 + 1e-9;
        for (int i = 0; i < FIT_NP; i++)
            for (int j = i + 1; j < FIT_NP; j++) jtj[i][j] = jtj[j][i];
        double step[FIT_NP];
        for (int i = 0; i < FIT_NP; i++) step[i] = jtr[i];
        if (!chol_solve(jtj, step, FIT_NP)) return NAN;
        /* never move the centre by more than a sigma at once */
        double lim = q[2];
        if (fabs(step[1]) > lim) {
            double f = lim / fabs(step[1]);
            for (int i = 0; i < FIT_NP; i++) step[i] *= f;
        }
        /* each trial step's normal equations come with its residual (one
         * exp per pixel edge serves both): the first step is nearly always
         * taken, and is then not evaluated again */
        double nq[FIT_NP], nsse = 0.0, njtj[FIT_NP][FIT_NP], njtr[FIT_NP];
        int ok = 0;
        for (int h = 0; h < 6 && !ok; h++) {
            for (int i = 0; i < FIT_NP; i++) nq[i] = q[i] + step[i];
            if (nq[2] < 0.2) nq[2] = 0.2;
            if (nq[2] > smax) nq[2] = smax;
            if (nq[0] < 1e-6) nq[0] = 1e-6;
            nsse = evaluate(v, sat, clip, a, b, m, nq, njtj, njtr);
            if (nsse <= sse * (1.0 + 1e-12) || !(sse > 0.0)) ok = 1;
            else for (int i = 0; i < FIT_NP; i++) step[i] *= 0.5;
        }
        if (!ok) break; /* no step lowers the residual: a minimum up to rounding */
        double dc = fabs(nq[1] - q[1]), ds = fabs(nq[2] - q[2]);
        for (int i = 0; i < FIT_NP; i++) {
            q[i] = nq[i];
            jtr[i] = njtr[i];
            for (int j = 0; j <= i; j++) jtj[i][j] = njtj[i][j];
        }
        sse = nsse;
        if (dc < 1e-4 && ds < 1e-4 * q[2]) break;
        if (it == FIT_ITER - 1 && dc > 1e-2) return NAN;
    }
    if (!isfinite(q[1]) || q[1] < (double)a || q[1] > (double)b || !(q[0] > 0.0)) return NAN;
    /* the fitted beam's value on the pixel at its centre */
    const double th = 0.5 / q[2]; /* the pixel's half width in sigmas: erf from exp (AVR has no erf) */
    *height = (float)(q[0] * q[2] * 2.5066282746310002 * erf_from_exp(th, exp(-0.5 * th * th)));
    return (float)q[1];
}
