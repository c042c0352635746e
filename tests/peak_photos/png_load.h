/* png_load.h - read a PNG into 8-bit RGB (test helper, libpng simplified API). */
#ifndef RACS_TEST_PNG_LOAD_H
#define RACS_TEST_PNG_LOAD_H

#include <stdint.h>

typedef struct rgb_image { int width, height; uint8_t *rgb; /* width*height*3, malloc'd */ } rgb_image;

/* 0 on success; -1 with a message on stderr. */
int png_load_rgb(const char *path, rgb_image *out);
void rgb_free(rgb_image *im);

/* One channel (0 R, 1 G, 2 B) as a width*height plane, malloc'd. */
uint8_t *rgb_channel(const rgb_image *im, int c);

#endif
