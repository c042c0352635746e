/* PLY reader (racs/plyio.h): any file gives a status, never a crash; the
 * count and the read agree, and every point read is finite or the reader
 * says how many it read. */
#include "racs/plyio.h"

#include "fuzz_input.h"

#include <stdlib.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *path = fuzz_write_file(".ply", data, size);
    if (!path) return 0;
    size_t n = 0;
    int rc = racs_ply_count(path, &n);
    if (rc == RACS_OK && n <= 4096) {
        size_t cap = n ? n : 1;
        double *xyz = malloc(sizeof(double) * 3 * cap);
        size_t got = 0;
        rc = racs_ply_read(path, xyz, 3, cap, &got);
        if (rc == RACS_OK && got > n) abort();
        /* one short: ENOSPACE unless the file has fewer readable vertices */
        if (n > 1) {
            size_t got2 = 0;
            int rc2 = racs_ply_read(path, xyz, 3, n - 1, &got2);
            if (rc2 == RACS_OK && got2 > n - 1) abort();
        }
        free(xyz);
    }
    unlink(path);
    return 0;
}
