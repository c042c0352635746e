/* Private small dense linear algebra for the calibration and grid solvers. */
#ifndef RACS_LINALG_H
#define RACS_LINALG_H

#include <stddef.h>

/* Eigen-decomposition of a symmetric n x n matrix (n <= 4, row-major, in a
 * copy) by cyclic Jacobi rotations. evals ascending; evecs columns
 * (evecs[r*n + c] = component r of eigenvector c). */
void racs_la_symeig(const double *a, int n, double *evals, double *evecs);

/* Solve the 3x3 system A x = b by Cramer's rule; 0 when |det| is below
 * tol times the product of the row norms. */
int racs_la_solve3(const double *a, const double *b, double tol, double *x);

/* Median of |res(ctx, i)| over i < n with mask[i] != 0 (mask may be NULL),
 * without a buffer: bisection on the value (60 passes over the data). */
double racs_la_abs_median(double (*res)(const void *ctx, size_t i), const void *ctx, size_t n,
                          const unsigned char *mask);

#endif
