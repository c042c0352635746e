/*
 * bench.h - the benchmark convention of docs/benchmarks.md in C.
 *
 *   racs_bench b;
 *   racs_bench_open(&b, "peak", argc, argv);        // parses --quick, opens results
 *   double t0 = racs_bench_now();  ...  double dt = racs_bench_now() - t0;
 *   racs_bench_record(&b, "{\"detector\":\"cog\"}", "mpx_per_s", 812.0, "Mpx/s");
 *   racs_bench_close(&b);
 *
 * Each record is one JSON line in bench/results/NAME.jsonl (the folder is
 * created; the file is rewritten each run) and one row of the table printed
 * on stdout. QUICK=1 in the environment or --quick selects the short version.
 */
#ifndef RACS_BENCH_H
#define RACS_BENCH_H

#include <stdio.h>

typedef struct racs_bench {
    char name[64];
    FILE *out;        /* the .jsonl file, or NULL when it could not be opened */
    int quick;        /* 1: short version (all quick benchmarks < 1 min together) */
    int rows;
} racs_bench;

/* Monotonic wall-clock time in seconds. */
double racs_bench_now(void);

/* Returns 0, or -1 with a message on stderr when the results file cannot be written. */
int racs_bench_open(racs_bench *b, const char *name, int argc, char **argv);

/* params_json: a JSON object literal, e.g. "{\"sigma_px\":2}" ("{}" when none). */
void racs_bench_record(racs_bench *b, const char *params_json, const char *metric,
                       double value, const char *unit);

void racs_bench_close(racs_bench *b);

/* Keeps the optimizer from deleting a computation whose result is unused. */
void racs_bench_consume(const void *p, size_t n);

#endif
