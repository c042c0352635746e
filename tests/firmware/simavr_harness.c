/*
 * simavr_harness.c - runs the real racs-fw.elf on simavr 1.6 (libsimavr) and
 * checks it from the outside, as the board would see it:
 *
 *   usage: simavr_harness racs-fw.elf SCENARIO
 *   size     flash/SRAM of the image and the stack high-water mark of a workload
 *   vsync30  VSYNC edges at 30 Hz (115200 baud): every frame reported, timestamps to the tick
 *   vsync1k  1 kHz (1 Mbaud), edges placed around Timer1 overflows (the 32-bit extension race)
 *   latch    scan program: 74HC595 outputs never show an intermediate word; VSYNC -> strobe latency
 *   uart     protocol round trips, corrupted frames (NAK, no state change), garbage resync
 *   timeout  laser off after host silence, on interlock open; never on at power-up
 *   watchdog after a watchdog reset: laser off, FAULT WATCHDOG, no reset loop
 *   drops    10,000 fps overload: every lost frame is counted, none silently
 *   limits   random command streams never drive the outputs past the soft limits
 *   line     line-sensor mode on synthetic stripes = the host library's result
 *   xy2      XY2-100 frames on SPI with SYNC low during the last bit
 *   bench    prints "METRIC name value" lines for bench-firmware
 *
 * Models attached to the simulated pins: a USB-UART (bytes in at line rate,
 * decoded with libracs' own link decoder), two cascaded 74HC595 (SPI bytes
 * into a 16-bit shift register, copied to the outputs on the latch pin's
 * rising edge), a TSL1401 line sensor (SI/CLK pins, ADC0 voltage), the
 * interlock loop and the VSYNC line. Simulated time is kept to a fraction of
 * a second per scenario.
 */
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "avr_adc.h"
#include "avr_eeprom.h"
#include "avr_ioport.h"
#include "avr_spi.h"
#include "avr_uart.h"
#include "sim_avr.h"
#include "sim_elf.h"

#include "racs/link.h"
#include "racs/peak_fixed.h"
#include "xy2.h"

#define F_CPU 16000000ull
static int fails;
#define CHECK(c, ...) do { if (!(c)) { fails++; printf("FAIL %s:%d: ", __FILE__, __LINE__); \
    printf(__VA_ARGS__); printf("\n"); } } while (0)

static avr_t *avr;
static elf_firmware_t fw;

/* ---------------- UART model ---------------- */
typedef struct msg { int type, seq, len; uint8_t p[RACS_LINK_MAX_PAYLOAD]; uint64_t cycle; } msg;
#define MAXMSG 20000
static msg msgs[MAXMSG];
static int nmsg, rx_bad;
static racs_link_decoder dec;
static uint8_t inq[1 << 16];
static int inq_h, inq_t;
static uint64_t next_feed, byte_cycles;
static avr_irq_t *uart_in;
static uint8_t host_seq = 1;
static uint64_t last_host_byte;

static void uart_out_hook(struct avr_irq_t *irq, uint32_t v, void *param)
{
    (void)irq; (void)param;
    static uint64_t last;
    if (getenv("HARNESS_UART_TIMING"))
        printf("uart byte +%llu cycles\n", (unsigned long long)(avr->cycle - last));
    last = avr->cycle;
    int rc = racs_link_decoder_push(&dec, (uint8_t)v);
    if (rc == RACS_OK && nmsg < MAXMSG) {
        msg *m = &msgs[nmsg++];
        m->type = racs_link_decoder_type(&dec);
        m->seq = racs_link_decoder_seq(&dec);
        m->len = racs_link_decoder_len(&dec);
        memcpy(m->p, racs_link_decoder_payload(&dec), (size_t)m->len);
        m->cycle = avr->cycle;
    } else if (rc != RACS_EAGAIN) {
        rx_bad++;
    }
}

static void host_raw(const uint8_t *b, size_t n)
{
    for (size_t i = 0; i < n; i++)
        inq[inq_h++ & 0xFFFF] = b[i];
}

static uint8_t host(int type, const uint8_t *p, int len)
{
    uint8_t b[RACS_LINK_MAX_FRAME];
    size_t n;
    racs_link_encode(type, host_seq, p, (size_t)len, b, sizeof b, &n);
    host_raw(b, n);
    return host_seq++;
}

/* ---------------- pins ---------------- */
static avr_irq_t *pin_vsync, *pin_ilk;
#define MAXLOG 20000
typedef struct ev { uint64_t cycle; uint32_t v; } ev;
static ev latch_log[MAXLOG], laser_log[MAXLOG], sync_log[MAXLOG], spi_log[MAXLOG], vs_log[MAXLOG];
static int n_latch, n_laser, n_sync, n_spi, n_vs;
static uint32_t sr;                          /* the four cascaded 595s' shift registers */
static uint16_t storage, storage_b;          /* their outputs: channel A (nearest the MCU), channel B */
static uint16_t latch_b[MAXLOG];             /* channel B at each strobe of latch_log */
static int bytes_since_latch, latch_short;   /* strobes with fewer than 4 fresh bytes shifted */
static uint32_t latch_level, laser_level;
/* safety watcher state (drive_interlock, step) */
static int watch_on, ilk_open, laser_open_violations;
static uint64_t ilk_open_at;

static void spi_hook(struct avr_irq_t *irq, uint32_t v, void *param)
{
    (void)irq; (void)param;
    sr = (sr << 8) | (v & 0xFF);
    bytes_since_latch++;
    if (n_spi < MAXLOG)
        spi_log[n_spi++] = (ev){avr->cycle, v & 0xFF};
}

static void latch_hook(struct avr_irq_t *irq, uint32_t v, void *param)
{
    (void)irq; (void)param;
    if (v && !latch_level) {
        storage = (uint16_t)sr;            /* 74HC595 storage registers take the shift registers */
        storage_b = (uint16_t)(sr >> 16);
        if (bytes_since_latch < 4)
            latch_short++;                 /* part of the words would be stale */
        bytes_since_latch = 0;
        if (n_latch < MAXLOG)
            latch_b[n_latch] = storage_b, latch_log[n_latch++] = (ev){avr->cycle, storage};
    }
    latch_level = v;
}

static void laser_hook(struct avr_irq_t *irq, uint32_t v, void *param)
{
    (void)irq; (void)param;
    if (v != laser_level && n_laser < MAXLOG)
        laser_log[n_laser++] = (ev){avr->cycle, v};
    laser_level = v;
}

/* XY2-100 lines: PB3 data, PB4 SYNC, PB5 clock (bit-banged in XY2 mode) */
typedef struct xyev { uint64_t cycle; uint8_t line, v; } xyev;
static xyev xy_log[MAXLOG * 4];
static int n_xy;
static void xy_hook(struct avr_irq_t *irq, uint32_t v, void *param)
{
    (void)irq;
    int line = (int)(intptr_t)param;
    if (n_xy < MAXLOG * 4)
        xy_log[n_xy++] = (xyev){avr->cycle, (uint8_t)line, (uint8_t)(v != 0)};
}
static void sync_hook(struct avr_irq_t *irq, uint32_t v, void *param)
{
    (void)irq; (void)param;
    if (n_sync < MAXLOG)
        sync_log[n_sync++] = (ev){avr->cycle, v};
}

/* ---------------- TSL1401 model ---------------- */
static uint16_t line_px[128];
static int line_pixel = -1, line_clocks, line_readouts, line_bad_readouts, clocks_this;
static uint32_t si_level, clk_level;
static avr_irq_t *adc0;

static uint32_t adc_mv(uint16_t v)
{
    /* simavr converts mV to counts as mV * 1023 / AVCC; this is the smallest
     * voltage that reads back as exactly v. */
    return (uint32_t)(((uint64_t)v * 5000u + 1022u) / 1023u);
}

static void si_hook(struct avr_irq_t *irq, uint32_t v, void *param) { (void)irq; (void)param; si_level = v; }
static void clk_hook(struct avr_irq_t *irq, uint32_t v, void *param)
{
    (void)irq; (void)param;
    if (v && !clk_level) {
        line_clocks++;
        clocks_this++;
        if (si_level) {
            if (line_readouts && clocks_this - 1 != 129)
                line_bad_readouts++;
            line_readouts++;
            clocks_this = 1;
            line_pixel = 0;
        }
        else if (line_pixel >= 0)
            line_pixel++;
    }
    clk_level = v;
}
static void adc_trigger_hook(struct avr_irq_t *irq, uint32_t v, void *param)
{
    (void)irq; (void)v; (void)param;
    uint16_t val = line_pixel >= 0 && line_pixel < 128 ? line_px[line_pixel] : 0;
    avr_raise_irq(adc0, adc_mv(val));
}

/* ---------------- VSYNC edges ---------------- */
#define MAXEDGE 4096
static uint64_t edge_at[MAXEDGE], edge_real[MAXEDGE];
static uint8_t edge_gate[MAXEDGE];      /* the camera gate (PD3) at each VSYNC falling edge */
static uint32_t gate_level;
static void gate_hook(struct avr_irq_t *irq, uint32_t v, void *param) { (void)irq; (void)param; gate_level = v; }
static int n_edge, next_edge;
static uint64_t rise_at;

/* ---------------- setup and run ---------------- */
static void eeprom_settings(uint32_t baud, uint16_t timeout_ms)
{
    uint8_t o[18];
    o[0] = 1;                                    /* SETTINGS_VERSION (firmware/src/settings.h) */
    racs_link_put32(o + 1, baud);
    racs_link_put16(o + 5, 0);
    racs_link_put16(o + 7, 65535);
    racs_link_put16(o + 9, timeout_ms);
    racs_link_put16(o + 11, 64);
    racs_link_put16(o + 13, 2000);
    o[15] = 0;
    racs_link_put16(o + 16, racs_link_crc16(o, 16, 0xFFFF));
    avr_eeprom_desc_t d = {.ee = o, .offset = 0, .size = sizeof o};
    avr_ioctl(avr, AVR_IOCTL_EEPROM_SET, &d);
}

/* Forget everything a previous scenario left (bench runs several in one process). */
static void reset_state(void)
{
    nmsg = rx_bad = 0;
    inq_h = inq_t = 0;
    next_feed = last_host_byte = 0;
    host_seq = 1;
    n_latch = n_laser = n_sync = n_spi = n_vs = n_xy = 0;
    sr = 0;
    storage = storage_b = 0;
    bytes_since_latch = latch_short = 0;
    latch_level = laser_level = gate_level = 0;
    line_pixel = -1;
    line_clocks = line_readouts = line_bad_readouts = clocks_this = 0;
    si_level = clk_level = 0;
    n_edge = next_edge = 0;
    rise_at = 0;
    watch_on = ilk_open = laser_open_violations = 0;
    ilk_open_at = 0;
}

static void boot(const char *elf, uint32_t baud)
{
    reset_state();
    memset(&fw, 0, sizeof fw);
    if (elf_read_firmware(elf, &fw) != 0) {
        printf("FAIL: cannot read %s\n", elf);
        exit(1);
    }
    avr = avr_make_mcu_by_name("atmega328p");
    if (!avr) {
        printf("FAIL: simavr has no atmega328p\n");
        exit(1);
    }
    avr_init(avr);
    avr->log = LOG_ERROR;
    avr_load_firmware(avr, &fw);
    avr->frequency = (uint32_t)F_CPU;
    avr->vcc = avr->avcc = avr->aref = 5000;
    if (baud)
        eeprom_settings(baud, 1000);
    byte_cycles = F_CPU * 10u / (baud ? baud : 115200u) + 8;

    uint32_t flags = 0;
    avr_ioctl(avr, AVR_IOCTL_UART_GET_FLAGS('0'), &flags);
    flags &= ~(uint32_t)AVR_UART_FLAG_STDIO;
    avr_ioctl(avr, AVR_IOCTL_UART_SET_FLAGS('0'), &flags);
    avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUTPUT), uart_out_hook, NULL);
    uart_in = avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_INPUT);
    avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_SPI_GETIRQ(0), SPI_IRQ_OUTPUT), spi_hook, NULL);
    avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_IOPORT_GETIRQ('B'), 2), latch_hook, NULL);
    avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_IOPORT_GETIRQ('B'), 1), laser_hook, NULL);
    avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_IOPORT_GETIRQ('B'), 4), sync_hook, NULL);
    avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_IOPORT_GETIRQ('D'), 3), gate_hook, NULL);
    for (int l = 0; l < 3; l++)
        avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_IOPORT_GETIRQ('B'), 3 + l), xy_hook, (void *)(intptr_t)l);
    avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_IOPORT_GETIRQ('C'), 1), si_hook, NULL);
    avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_IOPORT_GETIRQ('C'), 2), clk_hook, NULL);
    avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_ADC_GETIRQ, ADC_IRQ_OUT_TRIGGER), adc_trigger_hook, NULL);
    adc0 = avr_io_getirq(avr, AVR_IOCTL_ADC_GETIRQ, ADC_IRQ_ADC0);
    pin_vsync = avr_io_getirq(avr, AVR_IOCTL_IOPORT_GETIRQ('B'), 0);
    pin_ilk = avr_io_getirq(avr, AVR_IOCTL_IOPORT_GETIRQ('D'), 2);
    avr_raise_irq(pin_vsync, 1);                 /* LM1881 VSYNC idles high, pulses low */
    avr_raise_irq(pin_ilk, 0);                   /* interlock loop closed */
    racs_link_decoder_init(&dec);
}

/* Safety watcher (scenarios chaos and hang): the interlock loop's level as
 * the harness drives it, and the laser pin seen high while the loop has been
 * open for longer than the INT0 response bound. */
#define ILK_RESPONSE_CYCLES 200u
static void drive_interlock(int open)
{
    if (open && !ilk_open)
        ilk_open_at = avr->cycle;
    ilk_open = open;
    avr_raise_irq(pin_ilk, (uint32_t)open);
}

static void step(void)
{
    int st = avr_run(avr);
    if (watch_on && ilk_open && laser_level && avr->cycle - ilk_open_at > ILK_RESPONSE_CYCLES)
        laser_open_violations++;
    if (st == cpu_Done || st == cpu_Crashed) {
        printf("FAIL: the AVR stopped (state %d) at cycle %llu\n", st, (unsigned long long)avr->cycle);
        exit(1);
    }
    uint64_t c = avr->cycle;
    if (inq_t != inq_h && c >= next_feed) {
        avr_raise_irq(uart_in, inq[inq_t++ & 0xFFFF]);
        next_feed = c + byte_cycles;
        last_host_byte = c;
    }
    if (next_edge < n_edge && c >= edge_at[next_edge]) {
        avr_raise_irq(pin_vsync, 0);             /* the falling edge is the capture edge */
        edge_real[next_edge] = c;
        edge_gate[next_edge] = (uint8_t)gate_level;
        if (n_vs < MAXLOG)
            vs_log[n_vs++] = (ev){c, storage};
        next_edge++;
        rise_at = c + 80;                        /* 5 us pulse */
    }
    if (rise_at && c >= rise_at) {
        avr_raise_irq(pin_vsync, 1);
        rise_at = 0;
    }
}

static void run_until(uint64_t cycle) { while (avr->cycle < cycle) step(); }
static void run_ms(double ms) { run_until(avr->cycle + (uint64_t)(ms * F_CPU / 1000.0)); }

/* Run until a reply of `type` with `seq` arrives (or the timeout); returns it or NULL. */
static const msg *await(int type, int seq, double timeout_ms)
{
    uint64_t end = avr->cycle + (uint64_t)(timeout_ms * F_CPU / 1000.0);
    int from = 0;
    while (avr->cycle < end) {
        for (int i = from; i < nmsg; i++)
            if (msgs[i].type == type && (seq < 0 || msgs[i].seq == seq))
                return &msgs[i];
        from = nmsg > 0 ? 0 : 0;
        for (int k = 0; k < 64; k++)
            step();
    }
    for (int i = 0; i < nmsg; i++)
        if (msgs[i].type == type && (seq < 0 || msgs[i].seq == seq))
            return &msgs[i];
    return NULL;
}

static int ack_of(uint8_t seq, double timeout_ms)
{
    const msg *m = await(RACS_LINK_ACK, seq, timeout_ms);
    return m ? (int8_t)m->p[1] : 999;
}

static int count_type(int type, int from)
{
    int n = 0;
    for (int i = from; i < nmsg; i++)
        n += msgs[i].type == type;
    return n;
}

static void boot_and_wait(const char *elf, uint32_t baud)
{
    boot(elf, baud);
    /* reset, settings load, init; a blank EEPROM is rewritten first (18 bytes
     * at 3.4 ms each, which simavr models) */
    run_ms(baud ? 2 : 70);
    avr_raise_irq(pin_ilk, 0);   /* simavr 1.6 lets the pull-up write override it: drive it again */
}

/* ---------------- frame timestamps ---------------- */
/* Check the frame records against the edges: all present, in order, and one
 * Timer1 origin t0 (in CPU cycles) explains every 32-bit timestamp exactly:
 * 8*ts <= edge - t0 < 8*ts + 8. */
static void check_frames(int first_msg, int edges, const char *what)
{
    int k = 0;
    long long lo = -(1ll << 62), hi = 1ll << 62;
    uint32_t drops = 0;
    for (int i = first_msg; i < nmsg; i++) {
        if (msgs[i].type != RACS_LINK_FRAME)
            continue;
        uint32_t idx = racs_link_get32(msgs[i].p), ts = racs_link_get32(msgs[i].p + 4);
        drops = racs_link_get16(msgs[i].p + 10);
        CHECK(idx == (uint32_t)k, "%s: frame %d reported as index %u (lost or reordered)", what, k, idx);
        if (getenv("HARNESS_DEBUG") && k < edges)
            printf("frame %d edge %llu ts %u edge-8ts %lld\n", k, (unsigned long long)edge_real[k], ts,
                   (long long)edge_real[k] - 8ll * ts);
        if (k < edges) {
            long long e = (long long)edge_real[k], t = 8ll * ts;
            if (e - t - 7 > lo) lo = e - t - 7;
            if (e - t < hi) hi = e - t;
        }
        k++;
    }
    CHECK(k == edges, "%s: %d frame records for %d VSYNC edges", what, k, edges);
    CHECK(drops == 0, "%s: %u drops", what, drops);
    CHECK(lo <= hi, "%s: no single Timer1 origin fits all timestamps (a tick or an overflow is off)", what);
    printf("%s: %d frames, indices in order, 0 drops, every timestamp exact to the 0.5 us tick "
           "(Timer1 origin at cycle %lld..%lld)\n", what, k, lo, hi);
}

static int scenario_vsync(const char *elf, uint32_t baud, double hz, int frames, int near_overflow, const char *what)
{
    boot_and_wait(elf, baud);
    int first = nmsg;
    uint64_t period = (uint64_t)(F_CPU / hz);
    uint64_t t = avr->cycle + 1000;
    unsigned x = 99;
    uint64_t t1;
    /* first edge gives a rough Timer1 origin to aim edges at the overflow instants */
    edge_at[0] = t;
    n_edge = 1;
    run_until(t + 200);
    run_ms(4);
    t1 = avr->cycle + 1000 - period;     /* edge k at t1 + k*period */
    long long t0 = -1;
    for (int i = first; i < nmsg; i++)
        if (msgs[i].type == RACS_LINK_FRAME)
            t0 = (long long)edge_real[0] - 8ll * racs_link_get32(msgs[i].p + 4);
    CHECK(t0 >= 0, "%s: no frame record for the first edge", what);
    /* offsets (cycles) from a Timer1 overflow: the capture ISR may then run
     * with TOV1 still pending, which is the race the 32-bit extension handles */
    static const int near[] = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 14, 16, 20, 24, 32, -1, -8, -9, -40};
    int ni = 0;
    for (int k = 1; k < frames && k < MAXEDGE; k++) {
        x = x * 1103515245u + 12345u;
        uint64_t e = t1 + (uint64_t)k * period + (x >> 16) % 97;   /* some jitter */
        if (near_overflow && t0 >= 0) {
            /* the overflow nearest to this edge: if no other edge is nearer, aim at it */
            uint64_t ovf_cycles = 8ull * 65536ull;
            uint64_t m = (e - (uint64_t)t0 + ovf_cycles / 2) / ovf_cycles;
            long long nxt = t0 + (long long)(m * ovf_cycles);
            if (llabs(nxt - (long long)e) < (long long)period / 2 && nxt > (long long)edge_at[k - 1] + 200)
                e = (uint64_t)(nxt + near[ni++ % (int)(sizeof near / sizeof *near)]);
        }
        edge_at[k] = e;
        n_edge = k + 1;
    }
    run_until(edge_at[n_edge - 1] + period / 2 + 16000);
    check_frames(first, n_edge, what);
    return fails;
}

/* ---------------- scenarios ---------------- */
static int scenario_size(const char *elf)
{
    boot(elf, 0);
    uint32_t flash = fw.flashsize, sram = fw.datasize + fw.bsssize;
    /* paint the free SRAM, run a workload, find how deep the stack went */
    uint16_t ramend = 0x8FF, heap = (uint16_t)(0x100 + sram);
    for (uint16_t a = heap; a <= ramend; a++)
        avr->data[a] = 0xA5;
    run_ms(2);
    host(RACS_LINK_HELLO, NULL, 0);
    host(RACS_LINK_STATUS, NULL, 0);
    uint8_t on = 1;
    host(RACS_LINK_LINE_MODE, &on, 1);
    await(RACS_LINK_LINE, -1, 20);
    uint8_t p[8];
    racs_link_put16(p, 100); racs_link_put16(p + 2, 10); racs_link_put16(p + 4, 5); racs_link_put16(p + 6, 1);
    host(RACS_LINK_STOP, NULL, 0);
    host(RACS_LINK_SCAN, p, 8);
    edge_at[0] = avr->cycle + 30000; edge_at[1] = edge_at[0] + 30000; n_edge = 2;
    run_ms(8);
    uint8_t o[5] = {RACS_LINK_SET_OUTPUT, 1, 0, 0, 0};   /* the XY2-100 path too */
    ack_of(host(RACS_LINK_SET_SETTING, o, 5), 80);
    racs_link_put16(o, 12345);
    host(RACS_LINK_SET_POSITION, o, 2);
    run_ms(3);
    uint16_t low = heap;
    while (low <= ramend && avr->data[low] != 0xA5)   /* .noinit sits after .bss */
        low++;
    while (low <= ramend && avr->data[low] == 0xA5)
        low++;
    unsigned stack = (unsigned)(ramend + 1 - low);
    printf("firmware size: flash %u bytes (limit 16384), SRAM %u bytes static + %u bytes peak stack "
           "= %u (limit 1536 static)\n", flash, sram, stack, sram + stack);
    printf("METRIC flash_bytes %u\nMETRIC sram_bytes %u\nMETRIC stack_bytes %u\n", flash, sram, stack);
    CHECK(flash <= 16384, "flash %u > 16 KB", flash);
    CHECK(sram <= 1536, "SRAM %u > 1.5 KB", sram);
    CHECK(sram + stack <= 2048, "static SRAM + stack %u exceed the 2 KB of the ATmega328P", sram + stack);
    return fails;
}

static uint16_t expected_scan_word(int j, uint16_t start, int16_t stepw, int count)
{
    int i = j < count ? j : count - 1;
    long w = (long)start + (long)i * stepw;
    return (uint16_t)(w < 0 ? 0 : w > 65535 ? 65535 : w);
}

/* The worst VSYNC edge -> latch strobe delay of a scan's n strobes (each after its edge). */
static uint64_t strobe_latency(int first_latch, int n, int fps)
{
    uint64_t worst = 0;
    for (int i = 0; i < n; i++) {
        uint64_t e = edge_real[i * fps], l = latch_log[first_latch + i].cycle;
        CHECK(l > e, "strobe %d before its VSYNC", i);
        if (l > e && l - e > worst)
            worst = l - e;
    }
    return worst;
}

static double latch_latency_us;
static int scenario_latch(const char *elf)
{
    boot_and_wait(elf, 1000000);
    CHECK(n_latch == 1 && latch_log[0].v == 32768, "boot: %d latches, first %u (want one, 32768)",
          n_latch, n_latch ? latch_log[0].v : 0);
    uint16_t start = 1000;
    int16_t stepw = 250;
    int count = 20, fps = 2, frames = count * fps + 4;
    uint8_t p[8];
    racs_link_put16(p, start); racs_link_put16(p + 2, (uint16_t)stepw);
    racs_link_put16(p + 4, (uint16_t)count); racs_link_put16(p + 6, (uint16_t)fps);
    CHECK(ack_of(host(RACS_LINK_SCAN, p, 8), 5) == RACS_OK, "SCAN not acknowledged");
    CHECK(n_latch == 1, "the scan moved the mirror before a VSYNC");
    int first = nmsg, first_latch = n_latch;
    uint64_t t = avr->cycle + 2000;
    for (int k = 0; k < frames; k++)
        edge_at[k] = t + (uint64_t)k * 16000u + (uint64_t)(k * 37 % 113);
    n_edge = frames;
    run_until(edge_at[frames - 1] + 32000);
    check_frames(first, frames, "latch");
    /* the outputs: exactly the commanded sequence, each value once, no intermediate word */
    int nl = n_latch - first_latch;
    CHECK(nl == count, "%d strobes for %d scan positions", nl, count);
    CHECK(latch_short == 0, "%d strobes with less than a whole new word shifted in", latch_short);
    for (int i = 0; i < nl && i < count; i++)
        CHECK(latch_log[first_latch + i].v == expected_scan_word(i, start, stepw, count),
              "strobe %d put %u on the outputs, want %u", i, latch_log[first_latch + i].v,
              expected_scan_word(i, start, stepw, count));
    uint64_t worst = strobe_latency(first_latch, nl < count ? nl : count, fps);
    /* every frame record names the word on the outputs during that exposure */
    int k = 0;
    for (int i = first; i < nmsg; i++)
        if (msgs[i].type == RACS_LINK_FRAME) {
            uint16_t w = racs_link_get16(msgs[i].p + 8), want = expected_scan_word(k / fps, start, stepw, count);
            CHECK(w == want, "frame %d reports word %u, outputs held %u", k, w, want);
            CHECK(((msgs[i].p[12] & RACS_LINK_FRAME_GATE) != 0) == (k < count * fps),
                  "frame %d reports the camera gate %s", k, (msgs[i].p[12] & RACS_LINK_FRAME_GATE) ? "high" : "low");
            k++;
        }
    CHECK(count_type(RACS_LINK_SCAN_DONE, first) == 1, "no SCAN_DONE");
    /* the camera gate: high at exactly the program's count x fps edges, from the
     * one that latched the start word (a camera's first gated frame is the index frame) */
    for (int e = 0; e < frames; e++)
        CHECK(edge_gate[e] == (e < count * fps), "camera gate %u at VSYNC %d (the scan has %d frames)",
              edge_gate[e], e, count * fps);
    CHECK(gate_level == 0, "camera gate still high after the scan");
    latch_latency_us = (double)worst / 16.0;
    printf("latch: VSYNC edge -> latch strobe worst %llu cycles = %.2f us (limit 20 us)\n",
           (unsigned long long)worst, latch_latency_us);
    CHECK(worst <= 320, "latency %llu cycles > 20 us", (unsigned long long)worst);
    return fails;
}

/* Channel B (the second galvo, SELECT 1): the same program guarantees as
 * channel A's (scenario latch) while A holds its word, and the laser
 * interlock cutting the laser in the middle of a channel-B scan. */
static int scenario_latch2(const char *elf)
{
    boot_and_wait(elf, 1000000);
    uint8_t ch = 1;
    CHECK(ack_of(host(RACS_LINK_SELECT, &ch, 1), 5) == RACS_OK, "SELECT 1 refused");
    uint8_t p[8];
    racs_link_put16(p, 7000);
    CHECK(ack_of(host(RACS_LINK_SET_POSITION, p, 2), 5) == RACS_OK, "SET_POSITION on B refused");
    CHECK(storage == 32768 && storage_b == 7000, "SET_POSITION on B: outputs A %u B %u (want 32768, 7000)", storage, storage_b);
    uint16_t start = 60000;
    int16_t stepw = -1500;
    int count = 16, fps = 1, frames = count * fps + 3;
    racs_link_put16(p, start); racs_link_put16(p + 2, (uint16_t)stepw);
    racs_link_put16(p + 4, (uint16_t)count); racs_link_put16(p + 6, (uint16_t)fps);
    CHECK(ack_of(host(RACS_LINK_SCAN, p, 8), 5) == RACS_OK, "SCAN on B not acknowledged");
    ch = 0;
    CHECK(ack_of(host(RACS_LINK_SELECT, &ch, 1), 5) == RACS_ESTATE, "SELECT during a scan not refused");
    int first = nmsg, first_latch = n_latch;
    uint64_t t = avr->cycle + 2000;
    for (int k = 0; k < frames; k++)
        edge_at[k] = t + (uint64_t)k * 16000u + (uint64_t)(k * 53 % 97);
    n_edge = frames;
    next_edge = 0;
    run_until(edge_at[frames - 1] + 32000);
    check_frames(first, frames, "latch2");
    int nl = n_latch - first_latch;
    CHECK(nl == count, "%d strobes for %d scan positions", nl, count);
    CHECK(latch_short == 0, "%d strobes with less than both words shifted in", latch_short);
    for (int i = 0; i < nl && i < count; i++)
        CHECK(latch_b[first_latch + i] == expected_scan_word(i, start, stepw, count) && latch_log[first_latch + i].v == 32768,
              "strobe %d put A %u B %u on the outputs, want A 32768 B %u", i, latch_log[first_latch + i].v,
              latch_b[first_latch + i], expected_scan_word(i, start, stepw, count));
    uint64_t worst = strobe_latency(first_latch, nl < count ? nl : count, fps);
    int k = 0;
    for (int i = first; i < nmsg; i++)
        if (msgs[i].type == RACS_LINK_FRAME) {
            uint16_t a = racs_link_get16(msgs[i].p + 8), b = racs_link_get16(msgs[i].p + 13);
            CHECK(a == 32768 && b == expected_scan_word(k / fps, start, stepw, count),
                  "frame %d reports A %u B %u, outputs held A 32768 B %u", k, a, b, expected_scan_word(k / fps, start, stepw, count));
            CHECK(((msgs[i].p[12] & RACS_LINK_FRAME_GATE) != 0) == (k < count * fps), "frame %d: camera gate", k);
            k++;
        }
    CHECK(count_type(RACS_LINK_SCAN_DONE, first) == 1, "no SCAN_DONE");
    printf("latch2: channel B, VSYNC edge -> latch strobe worst %llu cycles = %.2f us (limit 20 us), channel A held\n",
           (unsigned long long)worst, (double)worst / 16.0);
    CHECK(worst <= 320, "latency %llu cycles > 20 us", (unsigned long long)worst);

    /* the interlock opened in the middle of a channel-B scan with the laser on */
    CHECK(ack_of(host(RACS_LINK_SCAN, p, 8), 5) == RACS_OK, "second SCAN on B refused");
    uint8_t on = 1;
    CHECK(ack_of(host(RACS_LINK_LASER, &on, 1), 5) == RACS_OK && laser_level, "LASER on refused");
    first = nmsg;
    t = avr->cycle + 2000;
    for (int e = 0; e < 8; e++)
        edge_at[e] = t + (uint64_t)e * 16000u;
    n_edge = 8;
    next_edge = 0;
    watch_on = 1;
    run_until(edge_at[3] + 5000);
    drive_interlock(1);
    run_until(edge_at[7] + 16000);
    CHECK(laser_open_violations == 0, "laser high with the interlock open in %d simulation steps", laser_open_violations);
    CHECK(!laser_level, "laser still on with the interlock open");
    CHECK(count_type(RACS_LINK_FAULT, first) >= 1, "no FAULT for the opened interlock");
    CHECK(ack_of(host(RACS_LINK_LASER, &on, 1), 5) == RACS_ESTATE && !laser_level, "LASER on with the loop open not refused");
    drive_interlock(0);
    watch_on = 0;
    return fails;
}

static int scenario_uart(const char *elf)
{
    boot_and_wait(elf, 0);                        /* blank EEPROM: defaults, 115200 baud */
    int fault_settings = 0;
    for (int i = 0; i < nmsg; i++)
        fault_settings += msgs[i].type == RACS_LINK_FAULT && msgs[i].p[0] == RACS_LINK_FAULT_SETTINGS;
    CHECK(fault_settings == 1, "blank EEPROM not reported as a settings fault");
    uint8_t s = host(RACS_LINK_HELLO, NULL, 0);
    const msg *h = await(RACS_LINK_HELLO_REPLY, s, 20);
    CHECK(h && h->p[0] == RACS_LINK_PROTOCOL_VERSION && h->p[1] == RACS_VERSION_MAJOR &&
          h->p[2] == RACS_VERSION_MINOR, "HELLO reply missing or wrong");
    uint8_t p[8];
    racs_link_put16(p, 4000);
    CHECK(ack_of(host(RACS_LINK_SET_POSITION, p, 2), 20) == RACS_OK, "SET_POSITION not acknowledged");
    CHECK(storage == 4000, "outputs %u after SET_POSITION 4000", storage);
    /* corrupted frames: NAK, nothing changes */
    int latches = n_latch;
    for (int flip = 1; flip < 6; flip++) {
        uint8_t b[RACS_LINK_MAX_FRAME];
        size_t n;
        racs_link_put16(p, 60000);
        racs_link_encode(RACS_LINK_SET_POSITION, host_seq, p, 2, b, sizeof b, &n);
        b[flip] ^= 0x21;
        int before = count_type(RACS_LINK_NAK, 0);
        host_raw(b, n);
        run_ms(3);
        CHECK(count_type(RACS_LINK_NAK, 0) == before + 1, "corrupted byte %d: no NAK", flip);
    }
    CHECK(n_latch == latches && storage == 4000, "a corrupted frame changed the outputs");
    /* garbage, then a clean command is understood */
    const uint8_t junk[] = {0x55, 0xAA, 0x00, 0x13, 0x37, 0xFF, 0xFE, 0x01, 0x00};
    host_raw(junk, sizeof junk);
    s = host(RACS_LINK_STATUS, NULL, 0);
    const msg *st = await(RACS_LINK_STATUS_REPLY, s, 30);
    CHECK(st && racs_link_get16(st->p + 1) == 4000, "STATUS after garbage missing or wrong galvo");
    CHECK(st && racs_link_get16(st->p + 11) >= 5, "STATUS counts %u rx errors, want >= 5",
          st ? racs_link_get16(st->p + 11) : 0);
    /* settings round trip, persisted in EEPROM */
    p[0] = RACS_LINK_SET_LIMIT_HI;
    racs_link_put32(p + 1, 50000);
    CHECK(ack_of(host(RACS_LINK_SET_SETTING, p, 5), 80) == RACS_OK, "SET_SETTING refused");
    p[0] = RACS_LINK_SET_LIMIT_HI;
    s = host(RACS_LINK_GET_SETTING, p, 1);
    const msg *g = await(RACS_LINK_SETTING_REPLY, s, 20);
    CHECK(g && racs_link_get32(g->p + 1) == 50000, "GET_SETTING limit_hi wrong");
    /* it survives a reset (EEPROM), with no settings fault this time */
    avr_reset(avr);
    racs_link_decoder_init(&dec);
    int before_reset = nmsg;
    run_ms(5);
    avr_raise_irq(pin_ilk, 0);
    CHECK(count_type(RACS_LINK_FAULT, before_reset) == 0, "a fault after a reset with valid settings");
    p[0] = RACS_LINK_SET_LIMIT_HI;
    s = host(RACS_LINK_GET_SETTING, p, 1);
    g = await(RACS_LINK_SETTING_REPLY, s, 20);
    CHECK(g && racs_link_get32(g->p + 1) == 50000, "limit_hi not kept across a reset");
    CHECK(storage == 32768, "outputs %u after reset, want mid-scale 32768", storage);
    p[0] = RACS_LINK_SET_BAUD;
    racs_link_put32(p + 1, 5);
    CHECK(ack_of(host(RACS_LINK_SET_SETTING, p, 5), 80) == RACS_ERANGE, "baud 5 accepted");
    /* wrong length: NAK */
    int before = count_type(RACS_LINK_NAK, 0);
    host(RACS_LINK_SET_POSITION, p, 3);
    run_ms(3);
    run_ms(7);
    CHECK(count_type(RACS_LINK_NAK, 0) == before + 1, "wrong-length frame not NAKed");
    if (getenv("HARNESS_DEBUG"))
        for (int i = 0; i < nmsg; i++)
            printf("msg %d type %02x seq %d len %d p0 %d p1 %d\n", i, msgs[i].type, msgs[i].seq, msgs[i].len,
                   msgs[i].p[0], (int8_t)msgs[i].p[1]);
    CHECK(rx_bad == 0, "%d corrupted frames from the firmware", rx_bad);
    printf("uart: hello/status/set/get round trips at 115200 baud, 5 corrupted frames NAKed with no "
           "state change, resync after garbage, settings kept in EEPROM across a reset\n");
    return fails;
}

static int scenario_timeout(const char *elf)
{
    boot_and_wait(elf, 1000000);
    CHECK(n_laser == 0 && !laser_level, "laser pin not low from power-up");
    uint8_t p[5] = {RACS_LINK_SET_HOST_TIMEOUT_MS};
    racs_link_put32(p + 1, 50);
    CHECK(ack_of(host(RACS_LINK_SET_SETTING, p, 5), 80) == RACS_OK, "timeout setting refused");
    uint8_t on = 1;
    CHECK(ack_of(host(RACS_LINK_LASER, &on, 1), 5) == RACS_OK, "LASER on refused");
    CHECK(laser_level == 1, "laser pin not high after LASER on");
    uint64_t quiet = last_host_byte;
    const msg *f = await(RACS_LINK_FAULT, -1, 80);
    CHECK(f && f->p[0] == RACS_LINK_FAULT_HOST_TIMEOUT, "no HOST_TIMEOUT fault");
    CHECK(laser_level == 0, "laser still on after host silence");
    if (n_laser >= 2) {
        double ms = (double)(laser_log[n_laser - 1].cycle - quiet) / 16000.0;
        printf("timeout: laser off %.2f ms after the host went quiet (timeout 50 ms)\n", ms);
        CHECK(ms >= 50.0 && ms < 52.0, "laser off after %.2f ms, want 50..52", ms);
    }
    /* interlock: on, then open the loop */
    CHECK(ack_of(host(RACS_LINK_LASER, &on, 1), 5) == RACS_OK, "LASER on refused");
    int faults = count_type(RACS_LINK_FAULT, 0);
    run_ms(1);
    uint64_t open_at = avr->cycle;
    avr_raise_irq(pin_ilk, 1);
    run_ms(1);
    CHECK(laser_level == 0, "laser on with the interlock open");
    if (laser_level == 0) {
        uint64_t off = laser_log[n_laser - 1].cycle;
        printf("timeout: interlock open -> laser off in %llu cycles\n", (unsigned long long)(off - open_at));
        CHECK(off - open_at < 200, "interlock response %llu cycles", (unsigned long long)(off - open_at));
    }
    await(RACS_LINK_FAULT, -1, 2);
    CHECK(count_type(RACS_LINK_FAULT, 0) > faults, "no INTERLOCK fault");
    CHECK(ack_of(host(RACS_LINK_LASER, &on, 1), 5) == RACS_ESTATE, "LASER on accepted with the loop open");
    CHECK(laser_level == 0, "laser on with the interlock open");
    return fails;
}

/* Beyond what the link carries: frames are dropped, but every drop is counted
 * (no silent loss, no reorder): edges = records received + drops. */
static int scenario_drops(const char *elf)
{
    boot_and_wait(elf, 1000000);
    int first = nmsg, n = 400;
    uint64_t t = avr->cycle + 1000;
    for (int k = 0; k < n; k++)
        edge_at[k] = t + (uint64_t)k * 1600u;        /* 10,000 fps */
    n_edge = n;
    run_until(edge_at[n - 1] + 160000);              /* let the rings drain */
    uint8_t s = host(RACS_LINK_STATUS, NULL, 0);
    const msg *st = await(RACS_LINK_STATUS_REPLY, s, 10);
    CHECK(st != NULL, "no STATUS");
    int got = 0;
    long last_idx = -1, last_drops = 0;
    for (int i = first; i < nmsg; i++) {
        if (msgs[i].type != RACS_LINK_FRAME)
            continue;
        long idx = (long)racs_link_get32(msgs[i].p), drops = racs_link_get16(msgs[i].p + 10);
        CHECK(idx > last_idx, "frame index %ld after %ld: reordered", idx, last_idx);
        CHECK(drops >= last_drops, "drop count went down");
        CHECK(idx - got <= drops, "frame %ld: %ld frames missing before it but only %ld drops reported",
              idx, idx - got, drops);
        last_idx = idx;
        last_drops = drops;
        got++;
    }
    int drops = st ? racs_link_get16(st->p + 7) : -1;
    uint32_t frames = st ? racs_link_get32(st->p + 3) : 0;
    CHECK(got < n, "no frame dropped at 10,000 fps: the test does not overload the link");
    CHECK(got + drops == n, "%d edges, %d records received, %d drops reported", n, got, drops);
    printf("drops: 400 edges at 10,000 fps: %d records, %d drops reported, %u captures handled, none silent\n",
           got, drops, frames);
    return fails;
}

/* A watchdog reset: MCUSR.WDRF set as the hardware leaves it; the firmware
 * must keep the laser off and report FAULT WATCHDOG once. */
static int scenario_watchdog(const char *elf)
{
    boot(elf, 1000000);
    avr->data[0x54] |= 1u << 3;                  /* MCUSR.WDRF */
    run_ms(2);
    avr_raise_irq(pin_ilk, 0);
    int wd = 0;
    for (int i = 0; i < nmsg; i++)
        wd += msgs[i].type == RACS_LINK_FAULT && msgs[i].p[0] == RACS_LINK_FAULT_WATCHDOG;
    CHECK(wd == 1, "%d WATCHDOG faults after a watchdog reset, want 1", wd);
    CHECK(n_laser == 0 && laser_level == 0, "laser pin not low after a watchdog reset");
    CHECK(avr->data[0x54] == 0, "MCUSR not cleared (a watchdog reset would repeat)");
    /* and the firmware keeps running with the watchdog armed: still answering 400 ms later */
    run_ms(400);
    const msg *h = await(RACS_LINK_HELLO_REPLY, host(RACS_LINK_HELLO, NULL, 0), 5);
    CHECK(h != NULL, "no HELLO reply 400 ms after boot (watchdog reset loop?)");
    int boots = 0;
    for (int i = 0; i < nmsg; i++)
        boots += msgs[i].type == RACS_LINK_FAULT && msgs[i].p[0] == RACS_LINK_FAULT_WATCHDOG;
    CHECK(boots == 1, "the controller restarted (%d WATCHDOG faults)", boots);
    printf("watchdog: laser off and FAULT WATCHDOG reported after a watchdog reset; no reset loop\n");
    return fails;
}

static int scenario_limits(const char *elf)
{
    boot_and_wait(elf, 1000000);
    unsigned x = 4242;
    uint16_t lo = 0, hi = 65535;
    int checked = 0;
    for (int k = 0; k < 250; k++) {
        x = x * 1664525u + 1013904223u;
        int what = (int)((x >> 27) % 5);
        uint16_t a = (uint16_t)(x >> 5), b = (uint16_t)(x * 2654435761u >> 16);
        uint8_t p[8];
        int latch_from = n_latch;
        if (what == 0) {
            racs_link_put16(p, a);
            ack_of(host(RACS_LINK_SET_POSITION, p, 2), 5);
        } else if (what == 1) {
            racs_link_put16(p, a); racs_link_put16(p + 2, (uint16_t)(int16_t)((int)(b % 4001) - 2000));
            racs_link_put16(p + 4, (uint16_t)(1 + b % 40)); racs_link_put16(p + 6, 1);
            ack_of(host(RACS_LINK_SCAN, p, 8), 5);
        } else if (what == 2) {
            uint16_t l = (uint16_t)(a % 60000), h = (uint16_t)(l + b % 20000);
            if (b & 1) { uint16_t t = l; l = h; h = t; }   /* sometimes lo > hi: must be refused */
            racs_link_put16(p, l); racs_link_put16(p + 2, h);
            int st = ack_of(host(RACS_LINK_LIMITS, p, 4), 5);
            CHECK(st == (l <= h ? RACS_OK : RACS_ERANGE), "LIMITS %u..%u answered %d", l, h, st);
            if (st == RACS_OK)
                lo = l, hi = h;
        } else if (what == 4) {
            uint8_t ch = (uint8_t)(b & 1);  /* refused (ESTATE) while a scan runs */
            ack_of(host(RACS_LINK_SELECT, &ch, 1), 5);
        } else {
            edge_at[n_edge] = avr->cycle + 100;
            n_edge++;
            run_ms(0.6);
        }
        for (int i = latch_from; i < n_latch; i++, checked++)
            CHECK(latch_log[i].v >= lo && latch_log[i].v <= hi && latch_b[i] >= lo && latch_b[i] <= hi,
                  "command %d: outputs A %u B %u outside %u..%u", k, latch_log[i].v, latch_b[i], lo, hi);
        CHECK(storage >= lo && storage <= hi && storage_b >= lo && storage_b <= hi,
              "outputs rest at A %u B %u outside %u..%u", storage, storage_b, lo, hi);
        if (fails > 5)
            break;
    }
    CHECK(latch_short == 0, "%d strobes with less than a whole new word shifted in", latch_short);
    printf("limits: 250 random commands on both channels, %d strobes, every output word of both inside the soft limits in force\n", checked);
    return fails;
}


/* A random command stream: every command of the protocol with
 * random arguments, corrupted frames, garbage bytes, interlock openings and
 * VSYNC edges, interleaved. Checked throughout: every galvo word strobed out
 * lies inside the soft limits in force (LIMITS take effect at their ACK; the
 * window between a LIMITS frame and its ACK accepts either), the laser pin
 * is never high while the interlock loop has been open longer than the INT0
 * response (200 cycles), the laser never comes back without a new LASER
 * command, and the controller still answers at the end. HARNESS_CHAOS_N sets
 * the number of commands (default 600; make soak runs more), HARNESS_SEED
 * the stream. */
/* The reply of `type` with `seq` that arrived after message index `from`
 * (sequence numbers wrap at 256, so older replies must not match). */
static const msg *await_from(int from, int type, int seq, double timeout_ms)
{
    uint64_t end = avr->cycle + (uint64_t)(timeout_ms * F_CPU / 1000.0);
    for (;;) {
        for (int i = from; i < nmsg; i++)
            if (msgs[i].type == type && msgs[i].seq == seq)
                return &msgs[i];
        if (avr->cycle >= end)
            return NULL;
        for (int k = 0; k < 64; k++)
            step();
    }
}
static int chaos_cmd(int type, const uint8_t *p, int len)
{
    int from = nmsg;
    const msg *m = await_from(from, RACS_LINK_ACK, host(type, p, len), 5);
    return m ? (int8_t)m->p[1] : 999;
}

static int scenario_chaos(const char *elf)
{
    const char *e = getenv("HARNESS_CHAOS_N");
    int n = e ? atoi(e) : 600;
    e = getenv("HARNESS_SEED");
    unsigned x = e ? (unsigned)strtoul(e, NULL, 10) : 20261212u;
    boot_and_wait(elf, 1000000);
    watch_on = 1;
    uint16_t lo = 0, hi = 65535;
    int strobes = 0, naks_expected = 0, laser_on_cmds = 0, opens = 0, garbage = 0, relit = 0;
    int laser_cmd_on = 0;   /* the last LASER command accepted asked for on, after the last opening */
    for (int k = 0; k < n && fails <= 5; k++) {
        x = x * 1664525u + 1013904223u;
        unsigned r = x >> 8, what = (x >> 27) % 12;
        uint16_t a = (uint16_t)r, b = (uint16_t)(r * 2654435761u >> 12);
        uint8_t p[8];
        int latch_from = n_latch;
        uint16_t plo = lo, phi = hi;   /* limits before this command */
        if (what == 0 || what == 1) {
            racs_link_put16(p, a);
            chaos_cmd(RACS_LINK_SET_POSITION, p, 2);
        } else if (what == 2) {
            racs_link_put16(p, a); racs_link_put16(p + 2, (uint16_t)(int16_t)((int)(b % 6001) - 3000));
            racs_link_put16(p + 4, (uint16_t)(b % 50)); racs_link_put16(p + 6, (uint16_t)(b % 3));
            chaos_cmd(RACS_LINK_SCAN, p, 8);
        } else if (what == 3) {
            uint16_t l = (uint16_t)(a % 60000), h = (uint16_t)(l + b % 20000);
            if (b & 1) { uint16_t t = l; l = h; h = t; }
            racs_link_put16(p, l); racs_link_put16(p + 2, h);
            int st = chaos_cmd(RACS_LINK_LIMITS, p, 4);
            CHECK(st == (l <= h ? RACS_OK : RACS_ERANGE), "LIMITS %u..%u answered %d", l, h, st);
            if (st == RACS_OK) lo = l, hi = h;
        } else if (what == 4) {
            uint8_t on = (uint8_t)(b & 1);
            int st = chaos_cmd(RACS_LINK_LASER, &on, 1);
            if (on) {
                laser_on_cmds++;
                CHECK(st == (ilk_open ? RACS_ESTATE : RACS_OK), "LASER on with the loop %s answered %d",
                      ilk_open ? "open" : "closed", st);
            }
            if (st == RACS_OK) laser_cmd_on = on;
        } else if (what == 5) {
            if (!ilk_open) opens++;
            drive_interlock(!ilk_open);
            run_ms(0.2);
            if (ilk_open) laser_cmd_on = 0;     /* an opening cancels the laser for good */
        } else if (what == 6) {
            edge_at[n_edge % MAXEDGE] = avr->cycle + 50;
            if (n_edge < MAXEDGE) n_edge++;
            run_ms(0.3);
        } else if (what == 7) {
            uint8_t g[24];
            int gl = 1 + (int)(b % 24);
            for (int i = 0; i < gl; i++) { x = x * 1664525u + 1013904223u; g[i] = (uint8_t)(x >> 24); }
            host_raw(g, (size_t)gl);
            host_raw((const uint8_t *)"\0", 1);    /* the next command starts clean */
            garbage++;
            run_ms(0.5);
        } else if (what == 8) {
            /* a SET_POSITION outside the limits with one byte corrupted: NAK, no strobe */
            uint8_t f[RACS_LINK_MAX_FRAME];
            size_t fl;
            racs_link_put16(p, a);
            racs_link_encode(RACS_LINK_SET_POSITION, host_seq++, p, 2, f, sizeof f, &fl);
            f[1 + b % (fl - 2)] ^= (uint8_t)(1u << (b % 8));
            host_raw(f, fl);
            naks_expected++;
            run_ms(0.5);
        } else if (what == 9) {
            chaos_cmd(RACS_LINK_STOP, NULL, 0);
        } else if (what == 10) {
            chaos_cmd(RACS_LINK_PING, NULL, 0);
        } else {
            int from = nmsg;
            const msg *m = await_from(from, RACS_LINK_STATUS_REPLY, host(RACS_LINK_STATUS, NULL, 0), 5);
            CHECK(m != NULL, "command %d: no STATUS reply", k);
            if (m) {
                CHECK(racs_link_get16(m->p + 13) == lo && racs_link_get16(m->p + 15) == hi,
                      "command %d: STATUS limits %u..%u, want %u..%u", k, racs_link_get16(m->p + 13),
                      racs_link_get16(m->p + 15), lo, hi);
                uint16_t g = racs_link_get16(m->p + 1);
                CHECK(g >= lo && g <= hi, "command %d: STATUS galvo %u outside %u..%u", k, g, lo, hi);
            }
        }
        uint16_t alo = lo < plo ? lo : plo, ahi = hi > phi ? hi : phi;
        for (int i = latch_from; i < n_latch; i++, strobes++) {
            int in_new = latch_log[i].v >= lo && latch_log[i].v <= hi;
            int in_old = latch_log[i].v >= plo && latch_log[i].v <= phi;
            CHECK(in_new || (what == 3 && in_old && latch_log[i].v >= alo && latch_log[i].v <= ahi),
                  "command %d (%u): output %u outside %u..%u", k, what, latch_log[i].v, lo, hi);
        }
        if (laser_level && !laser_cmd_on) relit++;
        CHECK(!(laser_level && !laser_cmd_on), "command %d: laser on without a LASER command since the last opening", k);
    }
    drive_interlock(0);
    run_ms(1);
    int hfrom = nmsg;
    const msg *h = await_from(hfrom, RACS_LINK_HELLO_REPLY, host(RACS_LINK_HELLO, NULL, 0), 10);
    CHECK(h != NULL, "no HELLO reply after the random stream");
    CHECK(laser_open_violations == 0, "laser high with the interlock open in %d simulation steps", laser_open_violations);
    CHECK(latch_short == 0, "%d strobes with less than a whole new word", latch_short);
    CHECK(rx_bad == 0, "%d corrupted frames from the firmware", rx_bad);
    printf("chaos: %d random commands (%d garbage bursts, %d corrupted frames, %d interlock openings, "
           "%d LASER on requests): %d strobes all inside the soft limits, laser never on with the loop open, "
           "%d NAKs\n", n, garbage, naks_expected, opens, laser_on_cmds, strobes, count_type(RACS_LINK_NAK, 0));
    (void)relit;
    return fails;
}

/* The watchdog recovering a hung main loop, for real: simavr 1.6 models the
 * ATmega328P watchdog (WDTO_250MS, reset with WDRF set), so the harness hangs
 * the firmware by moving the program counter into an `rjmp .` it writes into
 * erased flash at the top of memory (interrupts stay enabled, as in a
 * main-loop deadlock). The watchdog must reset the chip within its period
 * (plus the 128 kHz oscillator's tolerance); the firmware then boots with the
 * laser off, reports FAULT WATCHDOG once and answers again. */
static int scenario_hang(const char *elf)
{
    boot_and_wait(elf, 1000000);
    watch_on = 1;
    uint8_t on = 1;
    CHECK(ack_of(host(RACS_LINK_LASER, &on, 1), 5) == RACS_OK, "LASER on refused");
    CHECK(laser_level == 1, "laser not on before the hang");
    uint32_t top = (uint32_t)avr->flashend - 1;       /* last word: erased (0xFFFF) */
    CHECK(avr->flash[top] == 0xFF && avr->flash[top + 1] == 0xFF, "top of flash is not erased");
    avr->flash[top] = 0xFF;                           /* rjmp .-2 = 0xCFFF, little-endian */
    avr->flash[top + 1] = 0xCF;
    int first = nmsg;
    uint64_t hang_at = avr->cycle;
    avr->pc = top;
    /* no host traffic: the host-silence timeout (1 s here) is longer than the watchdog */
    uint64_t end = hang_at + F_CPU;                   /* 1 s */
    uint64_t reset_at = 0;
    while (avr->cycle < end) {
        step();
        if (!reset_at && avr->pc == 0) reset_at = avr->cycle;   /* the reset vector; ISRs never go there */
        if (reset_at && avr->cycle > reset_at + 3 * F_CPU / 1000) break;
    }
    CHECK(reset_at != 0, "the watchdog never reset the hung controller");
    double ms = reset_at ? (double)(reset_at - hang_at) * 1000.0 / F_CPU : -1;
    CHECK(ms > 150 && ms < 400, "watchdog reset %.1f ms after the hang, want about 250", ms);
    avr_raise_irq(pin_ilk, 0);
    run_ms(2);
    int wd = 0;
    for (int i = first; i < nmsg; i++)
        wd += msgs[i].type == RACS_LINK_FAULT && msgs[i].p[0] == RACS_LINK_FAULT_WATCHDOG;
    CHECK(wd == 1, "%d WATCHDOG faults after the reset, want 1", wd);
    CHECK(laser_level == 0, "laser on after the watchdog reset");
    const msg *h = await(RACS_LINK_HELLO_REPLY, host(RACS_LINK_HELLO, NULL, 0), 10);
    CHECK(h != NULL, "no HELLO reply after the watchdog reset");
    run_ms(600);                                      /* and no reset loop afterwards */
    wd = 0;
    for (int i = first; i < nmsg; i++)
        wd += msgs[i].type == RACS_LINK_FAULT && msgs[i].p[0] == RACS_LINK_FAULT_WATCHDOG;
    CHECK(wd == 1, "%d WATCHDOG faults 600 ms later: reset loop", wd);
    printf("hang: main loop hung with the laser on; watchdog reset after %.1f ms, laser off, "
           "FAULT WATCHDOG once, answering again\n", ms);
    return fails;
}

static int scenario_line(const char *elf)
{
    boot_and_wait(elf, 1000000);
    uint8_t on = 1;
    CHECK(ack_of(host(RACS_LINK_LINE_MODE, &on, 1), 5) == RACS_OK, "LINE_MODE refused");
    const double centres[] = {20.3, 63.77, 101.5, 3.2};
    for (size_t c = 0; c < sizeof centres / sizeof *centres; c++) {
        for (int i = 0; i < 128; i++) {
            double d = (i - centres[c]) / 2.2;
            line_px[i] = (uint16_t)(30 + (i * 7) % 11 + 900.0 / (1.0 + d * d));
        }
        run_ms(4.5);                              /* one line read on the old profile may be in flight */
        int from = nmsg;
        const msg *l = NULL;
        uint64_t end = avr->cycle + 5 * 16000;
        while (avr->cycle < end && !l) {
            for (int k = 0; k < 64; k++) step();
            for (int i = from; i < nmsg; i++)
                if (msgs[i].type == RACS_LINK_LINE) l = &msgs[i];
        }
        racs_peakfx_config cfg = racs_peakfx_config_default();
        cfg.threshold = 64;
        cfg.saturation = 1023;
        racs_peakfx_result r;
        racs_peakfx_find(line_px, 128, &cfg, &r);
        CHECK(l != NULL, "no LINE event");
        if (l) {
            int32_t pos = (int32_t)racs_link_get32(l->p + 8);
            CHECK(pos == r.pos_q6 && racs_link_get16(l->p + 12) == r.peak,
                  "stripe at %.2f: firmware %d/64 px (peak %u), host library %d/64 px (peak %u)",
                  centres[c], pos, racs_link_get16(l->p + 12), r.pos_q6, r.peak);
            CHECK(pos / 64.0 - centres[c] < 0.5 && centres[c] - pos / 64.0 < 0.5,
                  "stripe at %.2f found at %.3f px", centres[c], pos / 64.0);
            printf("line: stripe at %6.2f px -> firmware %7.3f px, host library %7.3f px\n",
                   centres[c], pos / 64.0, r.pos_q6 / 64.0);
        }
    }
    CHECK(line_readouts >= 4 && line_bad_readouts == 0, "%d of %d readouts were not 129 clocks",
          line_bad_readouts, line_readouts);
    return fails;
}

/* Decode the XY2-100 lines from the pin log starting at event `from`:
 * group the events by cycle (one PINB write toggles several lines at once),
 * and at each rising clock edge take data and SYNC. A frame is 20 rising
 * edges 8 cycles apart with SYNC high for the first 19 and low for the 20th,
 * then SYNC high again one bit later. Returns the number of frames; stores
 * their 20-bit values; counts any clock edge outside a valid frame as stray. */
static int xy2_decode(int from, uint32_t *frames, int max, int *stray, int *bad_timing)
{
    uint32_t lv[3] = {0, 1, 0};
    int n = 0, bits = 0;
    uint32_t acc = 0;
    uint64_t last_rise = 0;
    *stray = *bad_timing = 0;
    for (int i = 0; i < from; i++)
        lv[xy_log[i].line] = xy_log[i].v;
    for (int i = from; i < n_xy;) {
        uint64_t c = xy_log[i].cycle;
        uint32_t old_clk = lv[2];
        while (i < n_xy && xy_log[i].cycle == c) {
            lv[xy_log[i].line] = xy_log[i].v;
            i++;
        }
        if (!(lv[2] && !old_clk))
            continue;
        if (bits > 0 && c - last_rise != 8)
            (*bad_timing)++;
        last_rise = c;
        acc = (acc << 1) | lv[0];
        bits++;
        if (bits < 20 && !lv[1]) {            /* SYNC low too early: not a frame */
            *stray += bits;
            bits = 0;
            acc = 0;
        } else if (bits == 20) {
            if (lv[1])
                *stray += 20;
            else if (n < max)
                frames[n++] = acc & 0xFFFFFu;
            bits = 0;
            acc = 0;
        }
    }
    *stray += bits;
    return n;
}

static int scenario_xy2(const char *elf)
{
    boot_and_wait(elf, 1000000);
    uint8_t p[5] = {RACS_LINK_SET_OUTPUT, 1, 0, 0, 0};
    CHECK(ack_of(host(RACS_LINK_SET_SETTING, p, 5), 80) == RACS_OK, "XY2 output refused");
    int latches = n_latch;
    uint16_t words[] = {0x1234, 0xFFFF, 0x0001, 0x8000, 0x5555};
    static uint32_t fr[4096];
    for (size_t w = 0; w < sizeof words / sizeof *words; w++) {
        int from = n_xy;
        racs_link_put16(p, words[w]);
        CHECK(ack_of(host(RACS_LINK_SET_POSITION, p, 2), 5) == RACS_OK, "SET_POSITION refused");
        run_ms(3.2);                              /* the new frame and its 1 ms repeats */
        int stray, bad;
        int n = xy2_decode(from, fr, 4096, &stray, &bad);
        CHECK(n >= 3, "%d XY2-100 frames in 3 ms after SET_POSITION (1 + ~3 repeats)", n);
        CHECK(stray == 0 && bad == 0, "%d clock edges outside frames, %d bits not 8 cycles apart", stray, bad);
        CHECK(n > 0 && fr[n - 1] == xy2_frame(words[w]), "frame %05x on the wire, want %05x",
              n ? fr[n - 1] : 0, xy2_frame(words[w]));
    }
    /* the SYNC pulse: low exactly during bit 20, i.e. 8 cycles */
    int lows = 0, width_ok = 0;
    for (int i = 1; i < n_sync; i++)
        if (sync_log[i - 1].v == 0 && sync_log[i].v == 1) {
            lows++;
            width_ok += sync_log[i].cycle - sync_log[i - 1].cycle == 8;
        }
    CHECK(lows > 0 && width_ok == lows, "%d of %d SYNC pulses not 8 cycles (one bit) long", lows - width_ok, lows);
    /* a scan in XY2 mode: one frame per step right after the VSYNC */
    uint8_t sp[8];
    racs_link_put16(sp, 30000); racs_link_put16(sp + 2, 100); racs_link_put16(sp + 4, 3); racs_link_put16(sp + 6, 1);
    CHECK(ack_of(host(RACS_LINK_SCAN, sp, 8), 5) == RACS_OK, "SCAN refused");
    int first = nmsg;
    uint64_t t = avr->cycle + 2000;
    for (int k = 0; k < 3; k++)
        edge_at[n_edge++] = t + (uint64_t)k * 16000u;
    run_until(edge_at[n_edge - 1] + 16000);
    int k = 0;
    for (int i = first; i < nmsg; i++)
        if (msgs[i].type == RACS_LINK_FRAME) {
            CHECK(racs_link_get16(msgs[i].p + 8) == 30000 + 100 * k, "XY2 scan frame %d word %u", k,
                  racs_link_get16(msgs[i].p + 8));
            k++;
        }
    CHECK(k == 3, "%d frame records in the XY2 scan", k);
    CHECK(n_latch == latches, "the 595 latch strobed in XY2-100 mode");
    printf("xy2: 5 positions as 20-bit frames (001 + data + even parity), 2 MHz (8 cycles a bit), "
           "SYNC low for bit 20 only, repeated every 1 ms; 3-step scan on VSYNC\n");
    return fails;
}

/* Highest frame rate at 1 Mbaud with every frame reported and no drop. */
static int bench_fps(const char *elf)
{
    int best = 0;
    for (int fps = 1000; fps <= 8000; fps += 500) {
        boot_and_wait(elf, 1000000);
        int first = nmsg, frames = 60;
        uint64_t period = F_CPU / (uint64_t)fps, t = avr->cycle + 1000;
        for (int k = 0; k < frames; k++)
            edge_at[k] = t + (uint64_t)k * period;
        n_edge = frames;
        next_edge = 0;
        run_until(edge_at[frames - 1] + 64000);
        int k = 0, ok = 1;
        for (int i = first; i < nmsg; i++)
            if (msgs[i].type == RACS_LINK_FRAME) {
                ok &= racs_link_get32(msgs[i].p) == (uint32_t)k && racs_link_get16(msgs[i].p + 10) == 0;
                k++;
            }
        ok &= k == frames;
        avr_terminate(avr);
        nmsg = 0; n_edge = 0; next_edge = 0; n_latch = 0; n_spi = 0; inq_h = inq_t = 0; n_laser = 0;
        if (!ok)
            break;
        best = fps;
    }
    printf("METRIC max_lossless_fps %d\n", best);
    return 0;
}

int main(int argc, char **argv)
{
    if (argc != 3) {
        fprintf(stderr, "usage: %s racs-fw.elf SCENARIO\n", argv[0]);
        return 2;
    }
    const char *elf = argv[1], *s = argv[2];
    int rc;
    if (!strcmp(s, "size")) rc = scenario_size(elf);
    else if (!strcmp(s, "vsync30")) rc = scenario_vsync(elf, 0, 30.0, 12, 0, "vsync30");
    else if (!strcmp(s, "vsync1k")) rc = scenario_vsync(elf, 1000000, 1000.0, 800, 1, "vsync1k");
    else if (!strcmp(s, "latch")) rc = scenario_latch(elf);
    else if (!strcmp(s, "latch2")) rc = scenario_latch2(elf);
    else if (!strcmp(s, "uart")) rc = scenario_uart(elf);
    else if (!strcmp(s, "timeout")) rc = scenario_timeout(elf);
    else if (!strcmp(s, "limits")) rc = scenario_limits(elf);
    else if (!strcmp(s, "watchdog")) rc = scenario_watchdog(elf);
    else if (!strcmp(s, "drops")) rc = scenario_drops(elf);
    else if (!strcmp(s, "line")) rc = scenario_line(elf);
    else if (!strcmp(s, "xy2")) rc = scenario_xy2(elf);
    else if (!strcmp(s, "chaos")) rc = scenario_chaos(elf);
    else if (!strcmp(s, "hang")) rc = scenario_hang(elf);
    else if (!strcmp(s, "bench")) {
        rc = scenario_size(elf);
        avr_terminate(avr);
        nmsg = 0; n_edge = 0; next_edge = 0; n_latch = 0; inq_h = inq_t = 0;
        rc |= scenario_latch(elf);
        printf("METRIC vsync_to_latch_us %.3f\n", latch_latency_us);
        avr_terminate(avr);
        nmsg = 0; n_edge = 0; next_edge = 0; n_latch = 0; inq_h = inq_t = 0;
        rc |= bench_fps(elf);
        return rc ? 1 : 0;
    } else {
        fprintf(stderr, "unknown scenario %s\n", s);
        return 2;
    }
    avr_terminate(avr);
    printf("%s: %s\n", s, rc ? "FAILED" : "ok");
    return rc ? 1 : 0;
}
