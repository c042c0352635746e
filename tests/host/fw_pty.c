/*
 * fw_pty - the real racs-fw.elf under simavr with its UART on a pseudo-terminal
 * (simavr's uart_pty part), so racsd's controller link can talk to it as to a
 * board on /dev/ttyUSB0. The simulation is throttled to wall-clock time, the
 * camera's VSYNC pulses at --fps, the interlock loop is closed.
 *
 *   usage: fw_pty racs-fw.elf [fps]
 *   prints "PTY /dev/pts/N" once the UART is connected; SIGUSR1 resets the
 *   AVR (a controller reset), SIGTERM stops.
 */
#define _POSIX_C_SOURCE 200809L
#define _DEFAULT_SOURCE
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "avr_ioport.h"
#include "avr_uart.h"
#include "parts/uart_pty.h"
#include "sim_avr.h"
#include "sim_elf.h"

static volatile sig_atomic_t g_reset, g_stop;
static void on_usr1(int s) { (void)s; g_reset = 1; }
static void on_term(int s) { (void)s; g_stop = 1; }

static double wall(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + t.tv_nsec * 1e-9;
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        fprintf(stderr, "usage: fw_pty racs-fw.elf [fps]\n");
        return 2;
    }
    const double fps = argc > 2 ? atof(argv[2]) : 100.0;
    static elf_firmware_t fw;
    if (elf_read_firmware(argv[1], &fw) != 0) {
        fprintf(stderr, "fw_pty: cannot read %s\n", argv[1]);
        return 1;
    }
    avr_t *avr = avr_make_mcu_by_name("atmega328p");
    if (!avr) return 1;
    avr_init(avr);
    avr->log = LOG_ERROR;
    avr_load_firmware(avr, &fw);
    avr->frequency = 16000000;
    uint32_t flags = 0;
    avr_ioctl(avr, AVR_IOCTL_UART_GET_FLAGS('0'), &flags);
    flags &= ~(uint32_t)AVR_UART_FLAG_STDIO;
    avr_ioctl(avr, AVR_IOCTL_UART_SET_FLAGS('0'), &flags);
    static uart_pty_t pty;
    uart_pty_init(avr, &pty);
    uart_pty_connect(&pty, '0');
    avr_irq_t *vsync = avr_io_getirq(avr, AVR_IOCTL_IOPORT_GETIRQ('B'), 0);
    avr_irq_t *ilk = avr_io_getirq(avr, AVR_IOCTL_IOPORT_GETIRQ('D'), 2);
    avr_raise_irq(vsync, 1);
    avr_raise_irq(ilk, 0);
    signal(SIGUSR1, on_usr1);
    signal(SIGTERM, on_term);
    printf("PTY %s\n", pty.pty.slavename);
    fflush(stdout);

    const uint64_t period = (uint64_t)(16000000.0 / fps);
    uint64_t next_edge = avr->cycle + period, sim = 0, last = avr->cycle;
    int low = 0;
    const double t0 = wall();
    while (!g_stop) {
        if (g_reset) {
            g_reset = 0;
            avr_reset(avr);
            last = avr->cycle;   /* the cycle counter may restart: simulated time goes on */
            avr_raise_irq(vsync, 1);
            avr_raise_irq(ilk, 0);
            low = 0;
            next_edge = avr->cycle + period;
            fprintf(stderr, "fw_pty: AVR reset\n");
        }
        int st = avr_run(avr);
        if (st == cpu_Done || st == cpu_Crashed) {
            fprintf(stderr, "fw_pty: the AVR stopped (state %d)\n", st);
            return 1;
        }
        if (avr->cycle >= next_edge) {
            /* VSYNC: a 100 us low pulse; the falling edge is the capture edge */
            avr_raise_irq(vsync, low ? 1 : 0);
            next_edge += low ? period - 1600 : 1600;
            low = !low;
        }
        if (avr->cycle >= last) sim += avr->cycle - last;
        last = avr->cycle;
        /* throttle to wall-clock time (2 ms granularity) */
        const double ahead = (double)sim / 16e6 - (wall() - t0);
        if (ahead > 0.002) usleep((useconds_t)(ahead * 1e6));
    }
    uart_pty_stop(&pty);
    return 0;
}
