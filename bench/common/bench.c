#define _POSIX_C_SOURCE 200809L
#include "bench.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

double racs_bench_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static const char *results_dir(void)
{
    const char *d = getenv("RACS_BENCH_RESULTS");
    return d ? d : RACS_SOURCE_DIR "/bench/results";
}

int racs_bench_open(racs_bench *b, const char *name, int argc, char **argv)
{
    memset(b, 0, sizeof *b);
    snprintf(b->name, sizeof b->name, "%s", name);
    const char *q = getenv("QUICK");
    b->quick = q && *q && strcmp(q, "0") != 0;
    for (int i = 1; i < argc; i++)
        if (strcmp(argv[i], "--quick") == 0) b->quick = 1;

    char path[4096];
    const char *dir = results_dir();
    if (mkdir(dir, 0777) != 0 && errno != EEXIST) {
        fprintf(stderr, "bench-%s: cannot create %s: %s\n", name, dir, strerror(errno));
        return -1;
    }
    snprintf(path, sizeof path, "%s/%s.jsonl", dir, name);
    b->out = fopen(path, "w");
    if (!b->out) {
        fprintf(stderr, "bench-%s: cannot write %s: %s\n", name, path, strerror(errno));
        return -1;
    }
    printf("bench-%s%s -> %s\n", name, b->quick ? " (quick)" : "", path);
    printf("%-48s %-26s %14s  %s\n", "params", "metric", "value", "unit");
    return 0;
}

void racs_bench_record(racs_bench *b, const char *params_json, const char *metric,
                       double value, const char *unit)
{
    if (!params_json) params_json = "{}";
    /* JSON has no NaN or infinity: write null so every line stays parseable. */
    char num[64];
    if (isfinite(value)) snprintf(num, sizeof num, "%.6g", value);
    else snprintf(num, sizeof num, "null");
    if (b->out) {
        fprintf(b->out, "{\"bench\": \"%s\", \"params\": %s, \"metric\": \"%s\", \"value\": %s, \"unit\": \"%s\"}\n",
                b->name, params_json, metric, num, unit);
        fflush(b->out);
    }
    printf("%-48s %-26s %14s  %s\n", params_json, metric, num, unit);
    fflush(stdout);
    b->rows++;
}

void racs_bench_close(racs_bench *b)
{
    if (b->out) fclose(b->out);
    b->out = NULL;
}

void racs_bench_consume(const void *p, size_t n)
{
    static volatile unsigned char sink;
    const unsigned char *c = p;
    for (size_t i = 0; i < n; i += 64) sink ^= c[i];
}
