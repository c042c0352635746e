/*
 * reference.h - stripe extraction written the way popular open-source
 * scanners do it (Horus/Ciclop, FabScan): Gaussian-blur the frame, then per
 * profile take the argmax of the blurred image and the centre of mass of the
 * thresholded blurred values around it. The baseline bench-peak compares with.
 */
#ifndef BENCH_PEAK_REFERENCE_H
#define BENCH_PEAK_REFERENCE_H

#include <stddef.h>
#include <stdint.h>

typedef struct ref_extractor {
    int width, height;
    float *tmp, *blur; /* width*height each, allocated once */
    float threshold;
    int window;        /* CoM half window around the argmax */
} ref_extractor;

int ref_init(ref_extractor *r, int width, int height, float threshold, int window);
void ref_free(ref_extractor *r);
/* One peak per column of an 8-bit frame (stripe running across); pos[x] = -1 if none. */
void ref_find_cols(ref_extractor *r, const uint8_t *img, size_t stride, float *pos);

#endif
