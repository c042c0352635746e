/*
 * bench-firmware - figures of the scanner-controller firmware, measured on
 * the real racs-fw.elf under simavr (cycle-accurate CPU, 16 MHz):
 *   vsync_to_latch_us  worst VSYNC edge -> 74HC595 latch strobe over a 20-step scan
 *   flash_bytes, sram_bytes  the image's flash and static SRAM (.data + .bss)
 *   stack_bytes        stack high-water mark of a mixed workload
 *   max_lossless_fps   highest VSYNC rate (500 fps steps) at 1 Mbaud with every
 *                      frame reported in order and no drop
 * The baseline is the budget (20 us, 16 KB, 1.5 KB, 1000 fps; stack: the
 * 512 bytes the 2 KB part has beyond the 1.5 KB static budget), in the
 * same table. Everything comes from one harness run; QUICK changes nothing
 * (the run takes about a second).
 */
#define _POSIX_C_SOURCE 200809L   /* popen */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bench.h"

int main(int argc, char **argv)
{
    racs_bench b;
    if (racs_bench_open(&b, "firmware", argc, argv) != 0)
        return 1;
    char cmd[2048];
    snprintf(cmd, sizeof cmd, "'%s' '%s' bench 2>/dev/null", RACS_FW_HARNESS, RACS_FW_ELF);
    FILE *p = popen(cmd, "r");
    if (!p) {
        fprintf(stderr, "bench-firmware: cannot run %s\n", RACS_FW_HARNESS);
        return 1;
    }
    char line[512], name[64];
    double v;
    int got = 0;
    static const struct { const char *metric, *unit; double budget; } m[] = {
        {"vsync_to_latch_us", "us", 20.0}, {"flash_bytes", "bytes", 16384.0},
        {"sram_bytes", "bytes", 1536.0}, {"stack_bytes", "bytes", 512.0},
        {"max_lossless_fps", "fps", 1000.0}};
    while (fgets(line, sizeof line, p)) {
        if (sscanf(line, "METRIC %63s %lf", name, &v) != 2)
            continue;
        for (size_t i = 0; i < sizeof m / sizeof *m; i++)
            if (!strcmp(name, m[i].metric)) {
                racs_bench_record(&b, "{\"target\":\"atmega328p@16MHz\",\"sim\":\"simavr 1.6\",\"baud\":1000000}",
                                  m[i].metric, v, m[i].unit);
                racs_bench_record(&b, "{\"baseline\":\"issue budget\"}", m[i].metric, m[i].budget, m[i].unit);
                got++;
            }
    }
    int rc = pclose(p);
    racs_bench_close(&b);
    if (got < 5 || rc != 0) {
        fprintf(stderr, "bench-firmware: the harness failed (%d metrics, status %d)\n", got, rc);
        return 1;
    }
    return 0;
}
