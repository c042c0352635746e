/*
 * fw_pty - the real racs-fw.elf under simavr with its UART on a pseudo-terminal
 * (simavr's uart_pty part), so racsd's controller link can talk to it as to a
 * board on /dev/ttyUSB0. The simulation is throttled to wall-clock time (a lag
 * of more than MAX_LAG_S is dropped, not caught up), the
 * camera's VSYNC pulses at --fps, the interlock loop is closed.
 *
 *   usage: fw_pty racs-fw.elf [fps [camera-fd]]
 *   prints "PTY /dev/pts/N" once the UART is connected; SIGUSR1 resets the
 *   AVR (a controller reset), SIGTERM stops. It also stops when the process
 *   that started it dies (even by SIGKILL): no orphaned simulator.
 *
 * The board around the AVR: the four cascaded 74HC595 of the galvo latch
 * (SPI bytes into a 32-bit shift register, copied to the outputs on the RCLK
 * rising edge: channel A the near pair, channel B the far one) and the camera
 * gate pin. With camera-fd, every VSYNC is a camera frame: 100 us after the
 * falling edge (the exposure, after the latch strobe) one line
 *     V <edge> <t_s> <word_a> <word_b> <gate>
 * goes to that fd: the edge's number since start, its simulated time (s),
 * the words on the 595 outputs (where the two mirrors are) and the camera
 * gate's level at the edge. The fd is non-blocking: a reader that falls behind loses
 * frames (a camera dropping them), never the simulation's pace.
 *
 * The firmware sleeps between polls, and a sleeping simavr core jumps
 * straight to its next cycle timer. So every outside event is a cycle timer
 * too: the VSYNC edges (raised at their cycle, so the capture and the
 * strobe happen as on the board), and a tick every BYTE_TICK_CYCLES that
 * bounds each jump, so a byte racsd writes to the pty (queued by uart_pty's
 * thread) and a SIGUSR1 are seen within 10 us of simulated time. The wall-
 * clock throttle is fw_pty's alone (simavr's own sleep callback, which
 * usleeps, is replaced by one that counts the cycles slept); at exit
 * "fw_pty: the AVR slept F of N cycles" goes to stderr.
 *
 * Serial faults (docs/reliability.md), from the environment so
 * they pass through racs-simcell unchanged:
 *   RACS_FW_FAULT_BER=P    each byte, both directions, has one random bit
 *                          flipped with probability P (a byte error rate)
 *   RACS_FW_FAULT_DROP=Q   after each frame delimiter (0x00) the next whole
 *                          frame is lost with probability Q
 *   RACS_FW_FAULT_SEED=N   the fault RNG's seed (default 1): repeatable
 *   RACS_FW_FAULT_STATS=F  "pid= bytes= flipped= dropped=" written to F
 *                          (atomically) at start, as they change and at exit
 *                          (also without faults: the pid, for SIGUSR1)
 * With BER or DROP set, "PTY" names a second pty and a relay thread passes
 * the bytes between it and simavr's, injecting the faults on the way.
 *
 * Events at a point of a scan, in simulated time (so a test's reset lands
 * mid-scan however late the test itself runs):
 *   RACS_FW_CONTROL_FD=N   lines read from fd N (checked at every VSYNC):
 *     "reset K"    reset the AVR at the K-th camera-gated VSYNC from now
 *                  (the K-th frame of the next or running scan program)
 *     "unplug K"   exit at that VSYNC: the pty hangs up, as a pulled cable
 *   and "fw_pty: reset (unplug) at the gated VSYNC K" goes to stderr when it fires.
 */
#define _POSIX_C_SOURCE 200809L
#define _DEFAULT_SOURCE
#define _GNU_SOURCE
#include <fcntl.h>
#include <poll.h>
#include <pthread.h>
#include <signal.h>
#include <stdint.h>
#include <sys/prctl.h>
#include <termios.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "avr_ioport.h"
#include "avr_spi.h"
#include "avr_uart.h"
#include "parts/uart_pty.h"
#include "sim_avr.h"
#include "sim_elf.h"

static volatile sig_atomic_t g_reset, g_stop;
static void on_term(int s) { (void)s; g_stop = 1; }

/* the galvo latch and the camera gate as the board wires them */
static uint32_t g_shift, g_latch_level, g_gate;
static uint16_t g_outputs = 32768, g_outputs_b = 32768;   /* channel A (the near pair), channel B */
static void spi_hook(struct avr_irq_t *irq, uint32_t v, void *param)
{
    (void)irq, (void)param;
    g_shift = (g_shift << 8) | (v & 0xFF);
}
static void latch_hook(struct avr_irq_t *irq, uint32_t v, void *param)
{
    (void)irq, (void)param;
    if (v && !g_latch_level) g_outputs = (uint16_t)g_shift, g_outputs_b = (uint16_t)(g_shift >> 16);
    g_latch_level = v;
}
static void gate_hook(struct avr_irq_t *irq, uint32_t v, void *param)
{
    (void)irq, (void)param;
    g_gate = v;
}
static void on_usr1(int s) { (void)s; g_reset = 1; }

/* ---- events at a gated VSYNC (RACS_FW_CONTROL_FD) ----------------------- */
typedef struct {
    int fd;                  /* -1: none */
    char buf[128];
    size_t len;
    long countdown;          /* gated edges until the action; 0: nothing armed */
    long k;
    int unplug;              /* the action: 0 reset, 1 exit */
} control_t;

static void control_read(control_t *c)
{
    if (c->fd < 0) return;
    ssize_t n = read(c->fd, c->buf + c->len, sizeof c->buf - 1 - c->len);
    if (n <= 0) return;
    c->len += (size_t)n;
    c->buf[c->len] = 0;
    char *nl;
    while ((nl = strchr(c->buf, '\n')) != NULL) {
        *nl = 0;
        char what[16];
        long k = 0;
        if (sscanf(c->buf, "%15s %ld", what, &k) == 2 && k > 0 && (!strcmp(what, "reset") || !strcmp(what, "unplug"))) {
            c->countdown = c->k = k;
            c->unplug = !strcmp(what, "unplug");
        } else {
            fprintf(stderr, "fw_pty: control line '%s' is not 'reset K' or 'unplug K' (K > 0)\n", c->buf);
        }
        const size_t used = (size_t)(nl + 1 - c->buf);
        memmove(c->buf, nl + 1, c->len - used + 1);
        c->len -= used;
    }
    if (c->len == sizeof c->buf - 1) c->len = 0;   /* an overlong line: dropped */
}

/* At a VSYNC falling edge with the camera gate at `gate`: fires the armed action. */
static void control_edge(control_t *c, uint32_t gate)
{
    if (!c->countdown || !gate || --c->countdown) return;
    fprintf(stderr, "fw_pty: %s at the gated VSYNC %ld\n", c->unplug ? "unplug" : "reset", c->k);
    if (c->unplug) g_stop = 1;
    else g_reset = 1;
}

/* ---- simulated time and the VSYNC pulses --------------------------------- */
typedef struct {
    avr_t *avr;
    avr_irq_t *vsync;
    uint64_t period;         /* cycles between falling edges */
    uint64_t sim, last;      /* simulated cycles since start (across resets); avr->cycle when sim was counted */
    uint64_t slept;          /* of them, cycles the AVR slept */
    uint64_t edges;          /* frames written to camera_fd */
    uint64_t edge_sim;       /* sim at the last falling edge */
    uint32_t edge_gate;
    int low;                 /* the pulse is on (VSYNC low) */
    int camera_fd;
    control_t *control;
} vsync_t;

static vsync_t g_vs;

static uint64_t sim_now(const vsync_t *v) { return v->sim + (v->avr->cycle >= v->last ? v->avr->cycle - v->last : 0); }

/* VSYNC: a 100 us low pulse every period; the falling edge is the capture edge. */
enum { VSYNC_PULSE_CYCLES = 1600 };
static avr_cycle_count_t vsync_timer(avr_t *avr, avr_cycle_count_t when, void *param)
{
    vsync_t *v = param;
    if (!v->low) {
        v->edge_gate = g_gate;   /* the cameras sample the gate at the frame start */
        v->edge_sim = sim_now(v);
        control_read(v->control);
        control_edge(v->control, v->edge_gate);
    } else if (v->camera_fd >= 0) {
        char line[96];
        int n = snprintf(line, sizeof line, "V %llu %.7f %u %u %u\n", (unsigned long long)v->edges,
                         (double)v->edge_sim / 16e6, (unsigned)g_outputs, (unsigned)g_outputs_b, (unsigned)v->edge_gate);
        if (write(v->camera_fd, line, (size_t)n) < 0) { /* full: this frame is lost */ }
        v->edges++;
    }
    avr_raise_irq(v->vsync, v->low ? 1 : 0);
    v->low = !v->low;
    (void)avr;
    return when + (v->low ? VSYNC_PULSE_CYCLES : v->period - VSYNC_PULSE_CYCLES);
}

/* Bounds a sleeping core's jump to the next cycle timer (see the top). */
enum { BYTE_TICK_CYCLES = 160 };   /* 10 us: a byte at 1 Mbaud, 1/8 of one at 115200 */
static avr_cycle_count_t byte_tick(avr_t *avr, avr_cycle_count_t when, void *param)
{
    (void)avr, (void)param;
    return when + BYTE_TICK_CYCLES;
}

/* The interlock loop (PD2, INT0; closed = low). simavr 1.6 polls a pin
 * that goes low while INT0 is still in its reset mode (low level) every
 * cycle for as long as it stays low, even after the firmware has chosen
 * any-change: a cycle timer every cycle, so a sleeping core never jumped and
 * cost as much as a running one. The loop is therefore closed only once the
 * firmware has enabled INT0 (the board's loop is closed all along, but no
 * firmware can see the difference before then) and opened again while a
 * reset (ours or the watchdog's) has INT0 off. */
enum { EIMSK_DATA = 0x3D, EIMSK_INT0 = 0x01 };   /* ATmega328P: EIMSK is I/O 0x1D */
typedef struct {
    avr_irq_t *pin;
    int closed;
} interlock_t;
static void interlock_follow(interlock_t *l, const avr_t *avr)
{
    const int int0 = (avr->data[EIMSK_DATA] & EIMSK_INT0) != 0;
    if (int0 != l->closed) {
        avr_raise_irq(l->pin, int0 ? 0 : 1);
        l->closed = int0;
    }
}

static void sleep_counted(avr_t *avr, avr_cycle_count_t how_long)
{
    (void)avr;
    g_vs.slept += how_long + 1;   /* sim_avr adds 1 + how_long to the cycle count */
}

/* (Re)starts the pulse train with VSYNC high and the tick; a reset clears simavr's timers. */
static void vsync_start(vsync_t *v)
{
    avr_raise_irq(v->vsync, 1);
    v->low = 0;
    avr_cycle_timer_register(v->avr, v->period, vsync_timer, v);
    avr_cycle_timer_register(v->avr, BYTE_TICK_CYCLES, byte_tick, NULL);
}

/* Bytes the AVR sent that uart_pty's thread has not yet written to the pty
 * (uart_pty names FIFOs from the pty's side: the AVR's output goes "in"). */
enum { UART_OUT_PAUSE = uart_pty_fifo_fifo_size / 2 };
/* The most simulated time may fall behind the wall clock before the throttle lets it go (s). */
#define MAX_LAG_S 0.05
static unsigned uart_out_fill(const uart_pty_t *p)
{
    const unsigned w = p->pty.in.write, r = p->pty.in.read;
    return (w + uart_pty_fifo_fifo_size - r) & (uart_pty_fifo_fifo_size - 1);
}

static double wall(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + t.tv_nsec * 1e-9;
}

/* ---- the fault relay ---------------------------------------------------- */
typedef struct {
    int outer, inner;            /* outer: our pty master (racsd's side); inner: simavr's pty slave */
    double ber, drop;
    uint64_t rng;
    long bytes, flipped, dropped;
    const char *stats;
    int dropping[2];             /* per direction: swallowing a frame up to its delimiter */
} relay_t;

static relay_t g_relay;
static pthread_mutex_t g_relay_mu = PTHREAD_MUTEX_INITIALIZER;

static uint64_t rng_next(uint64_t *s)   /* splitmix64: small, seeded, repeatable */
{
    uint64_t z = (*s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}
static double rng_unit(uint64_t *s) { return (double)(rng_next(s) >> 11) * (1.0 / 9007199254740992.0); }

static void relay_write_stats(relay_t *r)
{
    if (!r->stats) return;
    char tmp[1024];
    snprintf(tmp, sizeof tmp, "%s.tmp", r->stats);
    FILE *f = fopen(tmp, "w");
    if (!f) return;
    pthread_mutex_lock(&g_relay_mu);
    fprintf(f, "pid=%ld bytes=%ld flipped=%ld dropped=%ld ber=%g drop=%g\n", (long)getpid(), r->bytes, r->flipped,
            r->dropped, r->ber, r->drop);
    pthread_mutex_unlock(&g_relay_mu);
    fclose(f);
    rename(tmp, r->stats);
}

static void relay_pump(relay_t *r, int from, int to, int dir)
{
    uint8_t in[256], out[256];
    ssize_t n = read(from, in, sizeof in);
    if (n <= 0) return;
    size_t m = 0;
    pthread_mutex_lock(&g_relay_mu);
    for (ssize_t i = 0; i < n; i++) {
        uint8_t c = in[i];
        r->bytes++;
        if (r->dropping[dir]) {   /* the lost frame ends at its (uncorrupted) delimiter */
            if (c == 0) r->dropping[dir] = 0;
            continue;
        }
        if (r->ber > 0 && rng_unit(&r->rng) < r->ber) {
            c ^= (uint8_t)(1u << (rng_next(&r->rng) & 7));
            r->flipped++;
        }
        out[m++] = c;
        if (in[i] == 0 && r->drop > 0 && rng_unit(&r->rng) < r->drop) {
            r->dropping[dir] = 1;
            r->dropped++;
        }
    }
    pthread_mutex_unlock(&g_relay_mu);
    size_t off = 0;
    while (off < m) {   /* the ptys are blocking for writes: a full buffer waits, bytes are never lost here */
        ssize_t w = write(to, out + off, m - off);
        if (w <= 0) break;
        off += (size_t)w;
    }
}

static void *relay_loop(void *arg)
{
    relay_t *r = arg;
    long last = -1;
    double next_stats = 0;
    while (!g_stop) {
        struct pollfd p[2] = {{r->outer, POLLIN, 0}, {r->inner, POLLIN, 0}};
        int k = poll(p, 2, 50);
        if (k > 0 && (p[0].revents & POLLIN)) relay_pump(r, r->outer, r->inner, 0);
        if (k > 0 && (p[1].revents & POLLIN)) relay_pump(r, r->inner, r->outer, 1);
        const long now = r->flipped + r->dropped * 1000003L;
        const double t = wall();
        if (now != last && t >= next_stats) {   /* at most every 100 ms */
            relay_write_stats(r);
            last = now;
            next_stats = t + 0.1;
        }
    }
    return NULL;
}

static void raw_mode(int fd)
{
    struct termios t;
    if (tcgetattr(fd, &t) != 0) return;
    cfmakeraw(&t);
    tcsetattr(fd, TCSANOW, &t);
}

/* Opens the outer pty and the relay; returns the outer slave's name or NULL. */
static const char *relay_start(const char *inner_name, pthread_t *th)
{
    relay_t *r = &g_relay;
    const char *ber = getenv("RACS_FW_FAULT_BER"), *drop = getenv("RACS_FW_FAULT_DROP");
    const char *seed = getenv("RACS_FW_FAULT_SEED");
    r->ber = ber ? atof(ber) : 0;
    r->drop = drop ? atof(drop) : 0;
    r->rng = seed ? strtoull(seed, NULL, 10) : 1;
    r->stats = getenv("RACS_FW_FAULT_STATS");
    if (!(r->ber > 0) && !(r->drop > 0)) {
        relay_write_stats(r);   /* no relay: the stats file still names our pid (SIGUSR1 resets) */
        return NULL;
    }
    r->inner = open(inner_name, O_RDWR | O_NOCTTY);
    r->outer = posix_openpt(O_RDWR | O_NOCTTY);
    if (r->inner < 0 || r->outer < 0 || grantpt(r->outer) != 0 || unlockpt(r->outer) != 0) return NULL;
    raw_mode(r->inner);
    static char name[128];
    if (ptsname_r(r->outer, name, sizeof name) != 0) return NULL;
    /* Keep one slave fd open (raw) so the master never reads a hang-up before racsd opens it. */
    int keep = open(name, O_RDWR | O_NOCTTY);
    if (keep < 0) return NULL;
    raw_mode(keep);
    relay_write_stats(r);
    if (pthread_create(th, NULL, relay_loop, r) != 0) return NULL;
    return name;
}


int main(int argc, char **argv)
{
    if (argc < 2) {
        fprintf(stderr, "usage: fw_pty racs-fw.elf [fps [camera-fd]]\n");
        return 2;
    }
    const double fps = argc > 2 ? atof(argv[2]) : 100.0;
    const int camera_fd = argc > 3 ? atoi(argv[3]) : -1;
    if (camera_fd >= 0) fcntl(camera_fd, F_SETFL, fcntl(camera_fd, F_GETFL) | O_NONBLOCK);
    control_t control = {.fd = -1};
    if (getenv("RACS_FW_CONTROL_FD")) {
        control.fd = atoi(getenv("RACS_FW_CONTROL_FD"));
        if (fcntl(control.fd, F_SETFL, fcntl(control.fd, F_GETFL) | O_NONBLOCK) != 0) {
            fprintf(stderr, "fw_pty: RACS_FW_CONTROL_FD %s is not an open fd\n", getenv("RACS_FW_CONTROL_FD"));
            return 2;
        }
    }
    /* Stop with the process that started us (racs-simcell, a test), however it dies. */
    const pid_t parent = getppid();
    prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (getppid() != parent) return 1;
    static elf_firmware_t fw;
    if (elf_read_firmware(argv[1], &fw) != 0) {
        fprintf(stderr, "fw_pty: cannot read %s\n", argv[1]);
        return 1;
    }
    avr_t *avr = avr_make_mcu_by_name("atmega328p");
    if (!avr) return 1;
    avr_init(avr);
    avr->sleep = sleep_counted;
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
    avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_SPI_GETIRQ(0), SPI_IRQ_OUTPUT), spi_hook, NULL);
    avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_IOPORT_GETIRQ('B'), 2), latch_hook, NULL);
    avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_IOPORT_GETIRQ('D'), 3), gate_hook, NULL);
    interlock_t loop = {ilk, 0};
    avr_raise_irq(ilk, 1);   /* open until the firmware enables INT0 (interlock_follow) */
    signal(SIGUSR1, on_usr1);
    signal(SIGTERM, on_term);
    pthread_t relay_th;
    const char *outer = relay_start(pty.pty.slavename, &relay_th);
    if (!outer && (getenv("RACS_FW_FAULT_BER") || getenv("RACS_FW_FAULT_DROP")) && (g_relay.ber > 0 || g_relay.drop > 0)) {
        fprintf(stderr, "fw_pty: cannot start the fault relay\n");
        return 1;
    }
    printf("PTY %s\n", outer ? outer : pty.pty.slavename);
    fflush(stdout);

    vsync_t *v = &g_vs;
    v->avr = avr;
    v->vsync = vsync;
    v->period = (uint64_t)(16000000.0 / fps);
    v->last = avr->cycle;
    v->camera_fd = camera_fd;
    v->control = &control;
    vsync_start(v);
    uint64_t next_clock = 0;    /* simulated cycles at which the throttle next reads the clock */
    double t0 = wall();   /* wall time at simulated time 0 (moves on when the simulation lags) */
    while (!g_stop) {
        if (g_reset) {
            g_reset = 0;
            v->sim = sim_now(v);
            avr_reset(avr);
            v->last = avr->cycle;   /* the cycle counter may restart: simulated time goes on */
            vsync_start(v);
            fprintf(stderr, "fw_pty: AVR reset\n");
        }
        /* Back-pressure: simavr's uart_pty passes the AVR's output through a
         * 512-byte FIFO that its own thread empties into the pty, and drops
         * bytes when it is full. A catch-up burst on a starved machine (the AVR
         * running flat out while that thread waits for a core) overflowed it:
         * dozens of FRAME records and ACKs lost at once. Simulated time stops
         * instead until the thread has caught up. */
        if (uart_out_fill(&pty) > UART_OUT_PAUSE) {
            usleep(200);
            continue;
        }
        int st = avr_run(avr);
        if (st == cpu_Done || st == cpu_Crashed) {
            fprintf(stderr, "fw_pty: the AVR stopped (state %d)\n", st);
            return 1;
        }
        v->sim = sim_now(v);
        v->last = avr->cycle;
        interlock_follow(&loop, avr);
        /* throttle to wall-clock time (2 ms granularity), looking at the clock
         * once per 0.25 ms of simulated time, not after every instruction:
         * reading it each time cost as much as the simulation itself, and a
         * starved fw_pty fell further behind real time */
        if (v->sim >= next_clock) {
            next_clock = v->sim + 4000;
            const double ahead = (double)v->sim / 16e6 - (wall() - t0);
            if (ahead > 0.002) usleep((useconds_t)(ahead * 1e6));
            /* Behind by more than MAX_LAG_S (paused by the back-pressure above
             * while racsd read nothing, or starved of a core): the lag is time
             * the board did not see. Catching it up would run the AVR flat out
             * for as long as the pause lasted, every VSYNC of it a camera frame
             * (at 4x the frame rate, a camera open then renders a backlog of
             * thousands); a board's clock runs at its own pace. */
            else if (ahead < -MAX_LAG_S) t0 += -ahead;
        }
    }
    fprintf(stderr, "fw_pty: the AVR slept %.3f of %llu cycles\n", v->sim ? (double)v->slept / (double)v->sim : 0.0,
            (unsigned long long)v->sim);
    /* Exit without joining anything: simavr's uart_pty_stop() interrupts its
     * thread with SIGINT and joins it, which waits forever when SIGINT is
     * ignored (inherited from a background shell, as under CI), and the relay
     * thread may sit in a blocking write to a pty nobody reads any more. The
     * kernel closes the ptys; the stats file is all that must be written. */
    (void)relay_th;
    if (outer) relay_write_stats(&g_relay);
    fflush(NULL);
    _exit(0);
}
