/* fuzz_input.h - splits a libFuzzer input into the parameters a target needs.
 * Parameters are taken from the front of the input, so a short input still
 * selects a valid case and the remaining bytes become the payload. */
#ifndef RACS_FUZZ_INPUT_H
#define RACS_FUZZ_INPUT_H
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

typedef struct fuzz_input {
    const uint8_t *p;
    size_t n;
} fuzz_input;

static inline unsigned fuzz_u8(fuzz_input *in)
{
    if (in->n == 0) return 0;
    in->n--;
    return *in->p++;
}

static inline unsigned fuzz_u16(fuzz_input *in)
{
    unsigned lo = fuzz_u8(in);
    return lo | (fuzz_u8(in) << 8);
}

/* A value in [lo, hi] from one or two bytes. */
static inline int fuzz_range(fuzz_input *in, int lo, int hi)
{
    unsigned span = (unsigned)(hi - lo) + 1u;
    unsigned v = span > 256 ? fuzz_u16(in) : fuzz_u8(in);
    return lo + (int)(v % span);
}

/* Writes data to a per-process scratch file and returns its path (readers
 * take paths). /dev/shm keeps it off the disk. */
static inline const char *fuzz_write_file(const char *suffix, const uint8_t *data, size_t n)
{
    static char path[128];
    snprintf(path, sizeof path, "/dev/shm/racs-fuzz-%d%s", (int)getpid(), suffix);
    FILE *f = fopen(path, "wb");
    if (!f) return NULL;
    if (n && fwrite(data, 1, n, f) != n) { fclose(f); return NULL; }
    fclose(f);
    return path;
}
#endif
