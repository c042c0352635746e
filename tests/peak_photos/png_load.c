#include "png_load.h"

#include <png.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int png_load_rgb(const char *path, rgb_image *out)
{
    png_image im;
    memset(&im, 0, sizeof im);
    im.version = PNG_IMAGE_VERSION;
    if (!png_image_begin_read_from_file(&im, path)) {
        fprintf(stderr, "png: %s: %s\n", path, im.message);
        return -1;
    }
    im.format = PNG_FORMAT_RGB;
    size_t n = PNG_IMAGE_SIZE(im);
    uint8_t *buf = malloc(n);
    if (!buf || !png_image_finish_read(&im, NULL, buf, 0, NULL)) {
        fprintf(stderr, "png: %s: %s\n", path, buf ? im.message : "out of memory");
        free(buf);
        png_image_free(&im);
        return -1;
    }
    out->width = (int)im.width;
    out->height = (int)im.height;
    out->rgb = buf;
    return 0;
}

void rgb_free(rgb_image *im)
{
    free(im->rgb);
    im->rgb = NULL;
}

uint8_t *rgb_channel(const rgb_image *im, int c)
{
    size_t n = (size_t)im->width * (size_t)im->height;
    uint8_t *p = malloc(n);
    if (!p) return NULL;
    for (size_t i = 0; i < n; i++) p[i] = im->rgb[3 * i + (size_t)c];
    return p;
}
