/*
 * bench-peak: the racs/peak.h detectors measured against physical limits.
 *
 *   accuracy.c  rms error over the pixel-integrated Cramer-Rao bound,
 *               white / shot / gradient / clipped conditions, 8 and 12 bit;
 *   speed.c     frames/s and profiles/s over the fastest SIMD read of the
 *               same frames (SSE2/AVX2 psadbw), cold and hot cache;
 *   photos.c    the real photographs of shared/data/laser-images.
 * Rows for the library's default configuration carry "detector":"default".
 */
#include "peak_bench.h"

#include <stdio.h>
#include <string.h>

racs_peak_config pb_config(int k)
{
    racs_peak_config c = racs_peak_config_default();
    if (k > 0) c.detector = k - 1;
    return c;
}

const char *pb_name(int k) { return k == 0 ? "default" : racs_peak_detector_name(k - 1); }

/* Which parts run: every one, or those named on the command line
 * (`bench-peak speed`, `bench-peak accuracy photos`; --quick as always). */
static int wanted(int argc, char **argv, const char *part)
{
    int named = 0;
    for (int i = 1; i < argc; i++) {
        if (argv[i][0] == '-') continue;
        named = 1;
        if (strcmp(argv[i], part) == 0) return 1;
    }
    return !named;
}

int main(int argc, char **argv)
{
    for (int i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--quick") == 0 || strcmp(argv[i], "accuracy") == 0 ||
            strcmp(argv[i], "speed") == 0 || strcmp(argv[i], "photos") == 0)
            continue;
        fprintf(stderr, "usage: bench-peak [--quick] [accuracy] [speed] [photos]\n");
        return 2;
    }
    racs_bench b;
    if (racs_bench_open(&b, "peak", argc, argv) != 0) return 1;
    if (wanted(argc, argv, "accuracy")) pb_accuracy(&b);
    if (wanted(argc, argv, "speed")) pb_speed(&b);
    if (wanted(argc, argv, "photos")) pb_photos(&b);
    racs_bench_close(&b);
    return 0;
}
