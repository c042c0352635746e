/*
 * peak_synth.c - synthetic stripe frames with known centres (racs/peak_synth.h).
 *
 * The random numbers come from splitmix64 seeded by cfg->seed, so a frame is
 * a pure function of its config. erf is our own (avr-libc has none): the
 * Abramowitz-Stegun 7.1.26 form, |error| < 1.5e-7, odd by construction, so a
 * beam stays exactly symmetric about its centre.
 */
#include "racs/peak_synth.h"
#include "racs/peak.h"

#include <math.h>
#include <string.h>

static const double PI = 3.14159265358979323846;

racs_peak_synth_config racs_peak_synth_config_default(void)
{
    racs_peak_synth_config c;
    memset(&c, 0, sizeof c);
    c.width = 640;
    c.height = 480;
    c.bits = 8;
    c.axis = RACS_PEAK_ROWS;
    c.centre = 320.0;
    c.sigma = 2.0;
    c.amplitude = 200.0;
    c.background = 10.0;
    c.seed = 1;
    return c;
}

static double erf_as(double x)
{
    double s = x < 0.0 ? -1.0 : 1.0;
    x = fabs(x);
    double t = 1.0 / (1.0 + 0.3275911 * x);
    double y = 1.0 - (((((1.061405429 * t - 1.453152027) * t) + 1.421413741) * t - 0.284496736) * t
                      + 0.254829592) * t * exp(-x * x);
    return s * y;
}

static double beam(double i, double c, double sigma, double amp)
{
    double k = 1.0 / (sigma * sqrt(2.0));
    return amp * sigma * sqrt(PI / 2.0) * (erf_as((i + 0.5 - c) * k) - erf_as((i - 0.5 - c) * k));
}

typedef struct rng { uint64_t s; int have; double spare; } rng;

static uint64_t next_u64(rng *r)
{
    uint64_t z = (r->s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

/* Uniform in (0, 1). */
static double uniform(rng *r) { return ((double)(next_u64(r) >> 11) + 0.5) * (1.0 / 9007199254740992.0); }

/* Standard normal (Box-Muller, both values used). */
static double normal(rng *r)
{
    if (r->have) { r->have = 0; return r->spare; }
    double u = uniform(r), v = uniform(r);
    double rad = sqrt(-2.0 * log(u));
    r->spare = rad * sin(2.0 * PI * v);
    r->have = 1;
    return rad * cos(2.0 * PI * v);
}

/* Poisson(lambda): Knuth's product method for small lambda, normal beyond. */
static double poisson(rng *r, double lambda)
{
    if (lambda <= 0.0) return 0.0;
    if (lambda > 30.0) {
        double x = floor(lambda + sqrt(lambda) * normal(r) + 0.5);
        return x < 0.0 ? 0.0 : x;
    }
    double l = exp(-lambda), p = 1.0;
    int k = 0;
    do { k++; p *= uniform(r); } while (p > l);
    return (double)(k - 1);
}

static int finite_all(const racs_peak_synth_config *c)
{
    const double v[] = {c->centre, c->slope, c->wave_amp, c->wave_period, c->sigma, c->amplitude,
                        c->background, c->noise, c->electrons_per_dn, c->speckle, c->saturation};
    for (size_t i = 0; i < sizeof v / sizeof v[0]; i++) if (!isfinite(v[i])) return 0;
    return 1;
}

int racs_peak_synth_frame(const racs_peak_synth_config *c, void *dst, size_t stride, double *centres,
                          int n_centres)
{
    if (!c || !dst || c->width <= 0 || c->height <= 0 || c->bits < 8 || c->bits > 16) return RACS_EINVAL;
    if (c->axis != RACS_PEAK_ROWS && c->axis != RACS_PEAK_COLS) return RACS_EINVAL;
    if (!finite_all(c)) return RACS_ENONFINITE;
    if (c->sigma <= 0.0 || c->noise < 0.0 || c->electrons_per_dn < 0.0 || c->speckle < 0.0 ||
        c->saturation < 0.0)
        return RACS_EINVAL;
    int bpp = c->bits > 8 ? 2 : 1;
    if (stride < (size_t)c->width * (size_t)bpp) return RACS_ESIZE;
    int nprof = c->axis == RACS_PEAK_ROWS ? c->height : c->width;
    if (centres && n_centres < nprof) return RACS_ENOSPACE;
    double full = (double)((1L << c->bits) - 1);
    double clip = c->saturation > 0.0 && c->saturation < full ? c->saturation : full;
    rng r = {c->seed, 0, 0.0};
    for (int p = 0; p < nprof; p++) {
        double cp = c->centre + c->slope * p;
        if (c->wave_period > 0.0) cp += c->wave_amp * sin(2.0 * PI * p / c->wave_period);
        if (centres) centres[p] = cp;
    }
    for (int y = 0; y < c->height; y++) {
        unsigned char *row = (unsigned char *)dst + (size_t)y * stride;
        for (int x = 0; x < c->width; x++) {
            int p = c->axis == RACS_PEAK_ROWS ? y : x;
            double i = c->axis == RACS_PEAK_ROWS ? x : y;
            double cp = c->centre + c->slope * p;
            if (c->wave_period > 0.0) cp += c->wave_amp * sin(2.0 * PI * p / c->wave_period);
            double v = 0.0;
            if (fabs(i - cp) < 8.0 * c->sigma + 2.0) v = beam(i, cp, c->sigma, c->amplitude);
            if (c->speckle > 0.0) {
                double f = 1.0 + c->speckle * normal(&r);
                v *= f > 0.0 ? f : 0.0;
            }
            v += c->background;
            if (c->electrons_per_dn > 0.0) v = poisson(&r, v * c->electrons_per_dn) / c->electrons_per_dn;
            if (c->noise > 0.0) v += c->noise * normal(&r);
            v = floor(v + 0.5);
            if (v < 0.0) v = 0.0;
            if (v > clip) v = clip;
            if (bpp == 1) {
                row[x] = (unsigned char)v;
            } else {
                uint16_t u = (uint16_t)v;
                memcpy(row + 2 * (size_t)x, &u, 2);
            }
        }
    }
    return RACS_OK;
}

int racs_peak_synth_profile(double centre, double sigma, double amplitude, double background,
                            float *dst, int n)
{
    if (!dst || n <= 0) return RACS_EINVAL;
    if (!isfinite(centre) || !isfinite(sigma) || !isfinite(amplitude) || !isfinite(background))
        return RACS_ENONFINITE;
    if (sigma <= 0.0) return RACS_EINVAL;
    for (int i = 0; i < n; i++) dst[i] = (float)(background + beam(i, centre, sigma, amplitude));
    return RACS_OK;
}

int racs_peak_synth_frame_scalar(int width, int height, int bits, int axis, double centre, double slope,
                                 double wave_amp, double wave_period, double sigma, double amplitude,
                                 double background, double noise, double electrons_per_dn,
                                 double speckle, double saturation, uint64_t seed, void *dst,
                                 size_t stride, double *centres, int n_centres)
{
    racs_peak_synth_config c;
    c.width = width;
    c.height = height;
    c.bits = bits;
    c.axis = axis;
    c.centre = centre;
    c.slope = slope;
    c.wave_amp = wave_amp;
    c.wave_period = wave_period;
    c.sigma = sigma;
    c.amplitude = amplitude;
    c.background = background;
    c.noise = noise;
    c.electrons_per_dn = electrons_per_dn;
    c.speckle = speckle;
    c.saturation = saturation;
    c.seed = seed;
    return racs_peak_synth_frame(&c, dst, stride, centres, n_centres);
}
