/* Grid file readers (racs/gridio.h): a 16-bit PNG with its JSON sidecar, the
 * raw PNG reader, and .npy. The first byte picks the reader; for the PNG the
 * next two bytes give the sidecar's length, taken from the end of the input. */
#include "racs/gridio.h"

#include "fuzz_input.h"

#include <math.h>
#include <stdlib.h>

static void png_case(const uint8_t *p, size_t n)
{
    fuzz_input in = {p, n};
    size_t jl = fuzz_u16(&in) % 2048u;
    if (jl > in.n) jl = in.n;
    const uint8_t *png = in.p, *json = in.p + (in.n - jl);
    size_t png_n = in.n - jl;
    char png_path[160], json_path[168];
    const char *pp = fuzz_write_file(".png", png, png_n);
    if (!pp) return;
    snprintf(png_path, sizeof png_path, "%s", pp);
    snprintf(json_path, sizeof json_path, "%s.json", png_path);
    FILE *f = fopen(json_path, "wb");
    if (!f) return;
    if (jl) fwrite(json, 1, jl, f);
    fclose(f);

    int nx = 0, ny = 0;
    if (racs_gridio_png_size(png_path, &nx, &ny) == RACS_OK && nx > 0 && ny > 0 &&
        (long)nx * ny <= (1L << 20)) {
        double *z = malloc(sizeof(double) * (size_t)nx * (size_t)ny);
        uint16_t *raw = malloc(sizeof(uint16_t) * (size_t)nx * (size_t)ny);
        double meta[5];
        int rc = racs_gridio_read_png(png_path, z, nx, ny, meta);
        if (rc == RACS_OK)
            for (int i = 0; i < 5; i++)
                if (!isfinite(meta[i])) abort();
        racs_gridio_read_png_raw(png_path, raw, nx, ny);
        /* a wrong shape is refused */
        if (racs_gridio_read_png_raw(png_path, raw, nx, ny > 1 ? ny - 1 : 1) == RACS_OK && ny > 1) abort();
        free(z);
        free(raw);
    }
    int snx, sny;
    double meta[5];
    racs_gridio_read_sidecar(json_path, &snx, &sny, meta);
    unlink(json_path);
    unlink(png_path);
}

static void npy_case(const uint8_t *p, size_t n)
{
    const char *path = fuzz_write_file(".npy", p, n);
    if (!path) return;
    int rows = 0, cols = 0;
    if (racs_gridio_npy_shape(path, &rows, &cols) == RACS_OK) {
        if (rows < 0 || cols < 0) abort();
        if ((long)rows * cols <= (1L << 20)) {
            double *d = malloc(sizeof(double) * ((size_t)rows * (size_t)cols + 1));
            racs_gridio_read_npy(path, d, rows, cols);
            free(d);
        }
    }
    unlink(path);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size == 0) return 0;
    if (data[0] & 1) npy_case(data + 1, size - 1);
    else png_case(data + 1, size - 1);
    return 0;
}
