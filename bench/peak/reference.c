/* reference.c - the blur + argmax + centre-of-mass baseline (see reference.h).
 * Written plainly, as the Python/OpenCV originals would compile: a separable
 * 5x5 binomial blur (cv2.GaussianBlur(img, (5,5), 0) uses these weights) into a
 * float image, then a per-column scan. */
#include "reference.h"

#include <stdlib.h>

int ref_init(ref_extractor *r, int width, int height, float threshold, int window)
{
    r->width = width;
    r->height = height;
    r->threshold = threshold;
    r->window = window;
    r->tmp = malloc(sizeof(float) * (size_t)width * (size_t)height);
    r->blur = malloc(sizeof(float) * (size_t)width * (size_t)height);
    return r->tmp && r->blur ? 0 : -1;
}

void ref_free(ref_extractor *r)
{
    free(r->tmp);
    free(r->blur);
}

static int clampi(int i, int n) { return i < 0 ? 0 : (i >= n ? n - 1 : i); }

void ref_find_cols(ref_extractor *r, const uint8_t *img, size_t stride, float *pos)
{
    const int w = r->width, h = r->height;
    static const float k[5] = {1.0f / 16, 4.0f / 16, 6.0f / 16, 4.0f / 16, 1.0f / 16};
    for (int y = 0; y < h; y++) {
        const uint8_t *row = img + (size_t)y * stride;
        for (int x = 0; x < w; x++) {
            float s = 0.0f;
            for (int j = -2; j <= 2; j++) s += k[j + 2] * row[clampi(x + j, w)];
            r->tmp[(size_t)y * w + x] = s;
        }
    }
    for (int y = 0; y < h; y++) {
        for (int x = 0; x < w; x++) {
            float s = 0.0f;
            for (int j = -2; j <= 2; j++) s += k[j + 2] * r->tmp[(size_t)clampi(y + j, h) * w + x];
            r->blur[(size_t)y * w + x] = s;
        }
    }
    for (int x = 0; x < w; x++) {
        int m = 0;
        float best = -1.0f;
        for (int y = 0; y < h; y++) {
            float v = r->blur[(size_t)y * w + x];
            if (v > best) { best = v; m = y; }
        }
        if (best < r->threshold) { pos[x] = -1.0f; continue; }
        float s0 = 0.0f, s1 = 0.0f;
        for (int y = clampi(m - r->window, h); y <= clampi(m + r->window, h); y++) {
            float v = r->blur[(size_t)y * w + x];
            if (v >= r->threshold) { s0 += v; s1 += v * (float)y; }
        }
        pos[x] = s1 / s0;
    }
}
