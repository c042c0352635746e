/*
 * peak_detect.h - private: the sub-pixel estimators of racs/peak.h, run on
 * one background-free profile held in a float buffer.
 */
#ifndef RACS_PEAK_DETECT_H
#define RACS_PEAK_DETECT_H

#include "racs/peak.h"

/* FIR derivative-of-Gaussian kernels for sigma = 0.5, 0.75, ..., 6.0 px. */
#define RACS_PEAK_FIR_COUNT 23
#define RACS_PEAK_FIR_MAXHALF 18

typedef struct racs_peak_fir_table {
    float sigma[RACS_PEAK_FIR_COUNT];
    int half[RACS_PEAK_FIR_COUNT];
    /* taps[k][j-1] = j * exp(-j^2 / (2 sigma^2)), j = 1..half; antisymmetric filter */
    float taps[RACS_PEAK_FIR_COUNT][RACS_PEAK_FIR_MAXHALF];
} racs_peak_fir_table;

typedef struct racs_peak_params {
    int detector;
    float threshold;
    int half_window;
    float fir_sigma;
    const racs_peak_fir_table *fir;
} racs_peak_params;

void racs_peak_fir_init_(racs_peak_fir_table *t);

/* The radius of samples around the maximum a detector reads. */
int racs_peak_radius_(const racs_peak_params *p);

/* Refines the peak at index m of v[0..n) (v[m] its maximum, >= threshold);
 * `saturated` says the raw sample at m was clipped. Sets pos
 * (index units), width, and ORs SATURATED / LOW_CONTRAST / EDGE into flags.
 * Reading stops at the ends of v: the EDGE flag says the window was cut. */
void racs_peak_refine_(const racs_peak_params *p, const float *v, int saturated, int n, int m,
                       racs_peak_result *r);

#endif
