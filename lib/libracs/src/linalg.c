/* Small dense linear algebra (private; see linalg.h). */
#include <stddef.h>
#include <math.h>

#include "linalg.h"

void racs_la_symeig(const double *a_in, int n, double *evals, double *evecs)
{
    double a[16], v[16];
    for (int i = 0; i < n * n; i++) a[i] = a_in[i];
    for (int r = 0; r < n; r++)
        for (int c = 0; c < n; c++) v[r * n + c] = r == c ? 1.0 : 0.0;
    for (int sweep = 0; sweep < 60; sweep++) {
        double off = 0.0, tot = 0.0;
        for (int r = 0; r < n; r++)
            for (int c = 0; c < n; c++) {
                tot += a[r * n + c] * a[r * n + c];
                if (r != c) off += a[r * n + c] * a[r * n + c];
            }
        if (off <= 1e-30 * tot || off == 0.0) break;
        for (int p = 0; p < n - 1; p++)
            for (int q = p + 1; q < n; q++) {
                double apq = a[p * n + q];
                if (apq == 0.0) continue;
                double theta = (a[q * n + q] - a[p * n + p]) / (2.0 * apq);
                double t = (theta >= 0 ? 1.0 : -1.0) / (fabs(theta) + sqrt(theta * theta + 1.0));
                double c = 1.0 / sqrt(t * t + 1.0), s = t * c;
                for (int k = 0; k < n; k++) { /* A <- A J */
                    double akp = a[k * n + p], akq = a[k * n + q];
                    a[k * n + p] = c * akp - s * akq;
                    a[k * n + q] = s * akp + c * akq;
                }
                for (int k = 0; k < n; k++) { /* A <- J^T A */
                    double apk = a[p * n + k], aqk = a[q * n + k];
                    a[p * n + k] = c * apk - s * aqk;
                    a[q * n + k] = s * apk + c * aqk;
                }
                for (int k = 0; k < n; k++) {
                    double vkp = v[k * n + p], vkq = v[k * n + q];
                    v[k * n + p] = c * vkp - s * vkq;
                    v[k * n + q] = s * vkp + c * vkq;
                }
            }
    }
    int idx[4] = {0, 1, 2, 3};
    for (int i = 0; i < n; i++) /* sort ascending */
        for (int j = i + 1; j < n; j++)
            if (a[idx[j] * n + idx[j]] < a[idx[i] * n + idx[i]]) {
                int t = idx[i];
                idx[i] = idx[j];
                idx[j] = t;
            }
    for (int c = 0; c < n; c++) {
        evals[c] = a[idx[c] * n + idx[c]];
        for (int r = 0; r < n; r++) evecs[r * n + c] = v[r * n + idx[c]];
    }
}

int racs_la_solve3(const double *a, const double *b, double tol, double *x)
{
    double det = a[0] * (a[4] * a[8] - a[5] * a[7]) - a[1] * (a[3] * a[8] - a[5] * a[6]) +
                 a[2] * (a[3] * a[7] - a[4] * a[6]);
    double scale = 1.0;
    for (int r = 0; r < 3; r++)
        scale *= sqrt(a[3 * r] * a[3 * r] + a[3 * r + 1] * a[3 * r + 1] + a[3 * r + 2] * a[3 * r + 2]);
    if (!(fabs(det) > tol * scale)) return 0;
    for (int k = 0; k < 3; k++) {
        double m[9];
        for (int i = 0; i < 9; i++) m[i] = a[i];
        for (int r = 0; r < 3; r++) m[3 * r + k] = b[r];
        x[k] = (m[0] * (m[4] * m[8] - m[5] * m[7]) - m[1] * (m[3] * m[8] - m[5] * m[6]) +
                m[2] * (m[3] * m[7] - m[4] * m[6])) / det;
    }
    return 1;
}

double racs_la_abs_median(double (*res)(const void *ctx, size_t i), const void *ctx, size_t n,
                          const unsigned char *mask)
{
    double hi = 0.0;
    size_t m = 0;
    for (size_t i = 0; i < n; i++) {
        if (mask && !mask[i]) continue;
        double a = fabs(res(ctx, i));
        if (a > hi) hi = a;
        m++;
    }
    if (m == 0) return 0.0;
    double lo = 0.0;
    for (int it = 0; it < 60; it++) {
        double mid = 0.5 * (lo + hi);
        size_t below = 0;
        for (size_t i = 0; i < n; i++)
            if ((!mask || mask[i]) && fabs(res(ctx, i)) <= mid) below++;
        if (2 * below >= m) hi = mid; else lo = mid;
    }
    return hi;
}
