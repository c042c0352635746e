/*
 * The firmware's logic (ctl.c, settings.c, xy2.c, line.c) compiled for the
 * host against fake_hal.c: commands, scan program, soft limits, safety,
 * settings, XY2-100 frames, line-sensor mode.
 */
#include "racs_test.h"
#include "fake_hal.h"

#include <string.h>

#include "ctl.h"
#include "line.h"
#include "racs/link.h"
#include "racs/peak_fixed.h"
#include "settings.h"
#include "xy2.h"

typedef struct msg { int type, seq, len; uint8_t p[RACS_LINK_MAX_PAYLOAD]; } msg;

static ctl C;
static msg M[2048];
static int NM;
static uint8_t SEQ;

static void boot(void)
{
    fake_reset();
    uint8_t ok = settings_load(&C.set);
    ctl_init(&C, ok, 0);
    fh.tx_len = 0;
    SEQ = 1;
}

static void host_raw(const uint8_t *b, size_t n)
{
    for (size_t i = 0; i < n; i++)
        fh.rx[fh.rx_head++ % 4096] = b[i];
}

static uint8_t host(int type, const uint8_t *p, int len)
{
    uint8_t b[RACS_LINK_MAX_FRAME];
    size_t n;
    ck_assert_int_eq(racs_link_encode(type, SEQ, p, (size_t)len, b, sizeof b, &n), RACS_OK);
    host_raw(b, n);
    return SEQ++;
}

/* Run the main loop until idle and decode everything it sent. */
static void run(void)
{
    for (int i = 0; i < 200; i++)
        ctl_poll(&C);
    racs_link_decoder d;
    racs_link_decoder_init(&d);
    NM = 0;
    for (int i = 0; i < fh.tx_len; i++)
        if (racs_link_decoder_push(&d, fh.tx[i]) == RACS_OK && NM < 2048) {
            msg *m = &M[NM++];
            m->type = racs_link_decoder_type(&d);
            m->seq = racs_link_decoder_seq(&d);
            m->len = racs_link_decoder_len(&d);
            memcpy(m->p, racs_link_decoder_payload(&d), (size_t)m->len);
        }
    fh.tx_len = 0;
}

static const msg *find(int type)
{
    for (int i = 0; i < NM; i++)
        if (M[i].type == type)
            return &M[i];
    return NULL;
}

static int ack_status(uint8_t seq)
{
    for (int i = 0; i < NM; i++)
        if (M[i].type == RACS_LINK_ACK && M[i].seq == seq)
            return (int8_t)M[i].p[1];
    ck_abort_msg("no ACK for seq %d", seq);
    return 0;
}

static uint8_t set_pos(uint16_t w)
{
    uint8_t p[2];
    racs_link_put16(p, w);
    return host(RACS_LINK_SET_POSITION, p, 2);
}

START_TEST(test_xy2_frame_bits)
{
    uint16_t words[] = {0, 1, 0x8000, 0xFFFF, 0x1234, 0xA5A5};
    for (size_t k = 0; k < sizeof words / sizeof *words; k++) {
        uint32_t f = xy2_frame(words[k]);
        ck_assert_uint_eq(f >> 20, 0);
        ck_assert_uint_eq((f >> 17) & 7u, 1);               /* control bits 0 0 1 */
        ck_assert_uint_eq((f >> 1) & 0xFFFFu, words[k]);    /* data MSB first */
        int ones = 0;
        for (int b = 1; b < 20; b++)
            ones += (int)((f >> b) & 1u);
        ck_assert_uint_eq(f & 1u, (unsigned)(ones & 1));    /* even parity over the 19 before */
    }
}
END_TEST

START_TEST(test_settings_crc_and_defaults)
{
    fake_reset();
    settings s, d;
    settings_default(&d);
    ck_assert_uint_eq(settings_load(&s), 0);                 /* blank EEPROM -> defaults, written */
    ck_assert_uint_eq(s.baud, 115200);
    ck_assert_uint_eq(settings_load(&s), 1);                 /* now valid */
    ck_assert_int_eq(settings_set(&s, RACS_LINK_SET_LIMIT_LO, 1000), RACS_OK);
    ck_assert_int_eq(settings_set(&s, RACS_LINK_SET_BAUD, 1000000), RACS_OK);
    settings_save(&s);
    settings t;
    ck_assert_uint_eq(settings_load(&t), 1);
    ck_assert_uint_eq(t.limit_lo, 1000);
    ck_assert_uint_eq(t.baud, 1000000);
    fh.eeprom[7] ^= 0x10;                                    /* one flipped bit */
    ck_assert_uint_eq(settings_load(&t), 0);
    ck_assert_uint_eq(t.limit_lo, d.limit_lo);
    fh.eeprom[0] = SETTINGS_VERSION + 1;                     /* another version */
    ck_assert_uint_eq(settings_load(&t), 0);
    /* range checks leave the struct unchanged */
    ck_assert_int_eq(settings_set(&t, RACS_LINK_SET_BAUD, 2000000), RACS_ERANGE);
    ck_assert_int_eq(settings_set(&t, RACS_LINK_SET_LIMIT_HI, 10), RACS_OK);
    ck_assert_int_eq(settings_set(&t, RACS_LINK_SET_LIMIT_LO, 11), RACS_ERANGE);
    ck_assert_int_eq(settings_set(&t, 99, 0), RACS_EINVAL);
    ck_assert_uint_eq(t.baud, 115200);
}
END_TEST

START_TEST(test_boot_reports_bad_settings_and_watchdog)
{
    fake_reset();
    fh.watchdog_reset = 1;
    uint8_t ok = settings_load(&C.set);
    ctl_init(&C, ok, hal_reset_was_watchdog());
    run();
    ck_assert_uint_eq(fh.laser, 0);
    int wd = 0, st = 0;
    for (int i = 0; i < NM; i++)
        if (M[i].type == RACS_LINK_FAULT) {
            wd += M[i].p[0] == RACS_LINK_FAULT_WATCHDOG;
            st += M[i].p[0] == RACS_LINK_FAULT_SETTINGS;
        }
    ck_assert_int_eq(wd, 1);
    ck_assert_int_eq(st, 1);
    ck_assert_uint_eq(fh.out_word, 32768);
}
END_TEST

START_TEST(test_hello_status_and_position)
{
    boot();
    uint8_t s1 = host(RACS_LINK_HELLO, NULL, 0);
    uint8_t s2 = set_pos(12345);
    uint8_t s3 = host(RACS_LINK_STATUS, NULL, 0);
    run();
    const msg *h = find(RACS_LINK_HELLO_REPLY);
    ck_assert_ptr_nonnull(h);
    ck_assert_int_eq(h->seq, s1);
    ck_assert_int_eq(h->p[0], RACS_LINK_PROTOCOL_VERSION);
    ck_assert_int_eq(ack_status(s2), RACS_OK);
    ck_assert_uint_eq(fh.out_word, 12345);
    const msg *st = find(RACS_LINK_STATUS_REPLY);
    ck_assert_ptr_nonnull(st);
    ck_assert_int_eq(st->seq, s3);
    ck_assert_uint_eq(racs_link_get16(st->p + 1), 12345);
    ck_assert_uint_eq(st->p[0] & RACS_LINK_ST_INTERLOCK_OK, RACS_LINK_ST_INTERLOCK_OK);
}
END_TEST

START_TEST(test_corrupted_frame_nak_no_state_change)
{
    boot();
    set_pos(1000);
    run();
    uint8_t b[RACS_LINK_MAX_FRAME], p[2];
    size_t n;
    racs_link_put16(p, 50000);
    racs_link_encode(RACS_LINK_SET_POSITION, SEQ, p, 2, b, sizeof b, &n);
    b[3] ^= 0x40;                       /* corrupt a data byte */
    host_raw(b, n);
    run();
    ck_assert_uint_eq(fh.out_word, 1000);
    const msg *k = find(RACS_LINK_NAK);
    ck_assert_ptr_nonnull(k);
    ck_assert_int_eq((int8_t)k->p[0], RACS_ECRC);
    ck_assert_ptr_null(find(RACS_LINK_ACK));
    /* garbage then the clean retransmission with the same seq: executed once */
    const uint8_t junk[] = {0x12, 0x00, 0xFF, 0x33, 0x44};
    host_raw(junk, sizeof junk);
    host_raw((const uint8_t[]){0}, 1);
    b[3] ^= 0x40;
    host_raw(b, n);
    host_raw(b, n);                     /* a duplicate (lost ACK) is acknowledged, not re-run */
    run();
    ck_assert_uint_eq(fh.out_word, 50000);
    int acks = 0;
    for (int i = 0; i < NM; i++)
        acks += M[i].type == RACS_LINK_ACK;
    ck_assert_int_eq(acks, 2);
    /* wrong length and unknown type: NAK, nothing done */
    host(RACS_LINK_SET_POSITION, p, 1);
    host(0x3F, NULL, 0);
    run();
    int naks = 0;
    for (int i = 0; i < NM; i++)
        naks += M[i].type == RACS_LINK_NAK;
    ck_assert_int_eq(naks, 2);
    ck_assert_uint_eq(fh.out_word, 50000);
}
END_TEST

START_TEST(test_soft_limits_random_commands)
{
    boot();
    uint8_t p[8];
    racs_link_put16(p, 20000);
    racs_link_put16(p + 2, 40000);
    ck_assert_int_eq((host(RACS_LINK_LIMITS, p, 4), run(), ack_status((uint8_t)(SEQ - 1))), RACS_OK);
    unsigned x = 777;
    uint16_t lo = 20000, hi = 40000;
    for (int k = 0; k < 3000; k++) {
        x = x * 1664525u + 1013904223u;
        int what = (int)((x >> 28) % 5);
        uint16_t a = (uint16_t)(x >> 8), b = (uint16_t)(x * 7u);
        if (what == 0) {
            set_pos(a);
        } else if (what == 1) {
            racs_link_put16(p, a);
            racs_link_put16(p + 2, (uint16_t)(b % 300));
            racs_link_put16(p + 4, (uint16_t)(1 + b % 50));
            racs_link_put16(p + 6, (uint16_t)(1 + a % 3));
            p[2] ^= (uint8_t)(x >> 3);      /* random sign and size of step */
            host(RACS_LINK_SCAN, p, 8);
        } else if (what == 2) {
            uint16_t l = a < b ? a : b, h = a < b ? b : a;
            racs_link_put16(p, l);
            racs_link_put16(p + 2, h);
            uint8_t s = host(RACS_LINK_LIMITS, p, 4);
            run();
            if (ack_status(s) == RACS_OK)
                lo = l, hi = h;
        } else if (what == 3) {
            fh.now += 2000;
            fake_vsync(fh.now);
        } else {
            host(RACS_LINK_STOP, NULL, 0);
        }
        run();
        ck_assert_msg(fh.out_word >= lo && fh.out_word <= hi, "word %u outside [%u, %u]",
                      fh.out_word, lo, hi);
        if (fh.armed)
            ck_assert(fh.armed_word >= lo && fh.armed_word <= hi);
    }
}
END_TEST

START_TEST(test_scan_program_steps_on_vsync)
{
    boot();
    uint8_t p[8];
    racs_link_put16(p, 1000);
    racs_link_put16(p + 2, (uint16_t)(int16_t)-100);
    racs_link_put16(p + 4, 4);
    racs_link_put16(p + 6, 2);
    ck_assert_uint_eq(fh.gate, 0);
    host(RACS_LINK_SCAN, p, 8);
    run();
    ck_assert_uint_eq(fh.out_word, 32768);   /* nothing moves before the first VSYNC */
    ck_assert_uint_eq(fh.gate, 1);           /* the cameras' gate is up for the scan's first VSYNC */
    uint16_t want[] = {1000, 1000, 900, 900, 800, 800, 700, 700, 700, 700};
    for (int k = 0; k < 10; k++) {
        fh.now = 1000u + (uint32_t)k * 66667u;
        ck_assert_uint_eq(fh.gate, k < 8);   /* gated: exactly the program's 4 x 2 frames */
        fake_vsync(fh.now);
        run();
        const msg *f = find(RACS_LINK_FRAME);
        ck_assert_ptr_nonnull(f);
        ck_assert_uint_eq(racs_link_get32(f->p), (uint32_t)k);
        ck_assert_uint_eq(racs_link_get32(f->p + 4), fh.now);
        ck_assert_uint_eq(racs_link_get16(f->p + 8), want[k]);
        const msg *done = find(RACS_LINK_SCAN_DONE);
        if (k == 7) {
            ck_assert_ptr_nonnull(done);
            ck_assert_uint_eq(racs_link_get32(done->p), 8);
        } else {
            ck_assert_ptr_null(done);
        }
    }
    ck_assert_int_eq(fh.strobes, 4 + 1);    /* the boot position + four steps */
}
END_TEST

START_TEST(test_scan_program_channel_b)
{
    boot();
    uint8_t ch = 2;
    uint8_t s = host(RACS_LINK_SELECT, &ch, 1);
    run();
    ck_assert_int_eq(ack_status(s), RACS_EINVAL);
    ch = 1;
    s = host(RACS_LINK_SELECT, &ch, 1);
    run();
    ck_assert_int_eq(ack_status(s), RACS_OK);
    uint8_t p[8];
    racs_link_put16(p, 2000);
    racs_link_put16(p + 2, 500);
    racs_link_put16(p + 4, 3);
    racs_link_put16(p + 6, 1);
    host(RACS_LINK_SCAN, p, 8);
    run();
    for (int k = 0; k < 4; k++) {
        fake_vsync(1000u + (uint32_t)k * 2000u);
        run();
        const msg *f = find(RACS_LINK_FRAME);
        ck_assert_uint_eq(racs_link_get16(f->p + 8), 32768);              /* channel A holds */
        ck_assert_uint_eq(racs_link_get16(f->p + 13), 2000 + 500 * (k < 3 ? k : 2));
        ck_assert_uint_eq((f->p[12] & RACS_LINK_FRAME_GATE) != 0, k < 3);
    }
    ck_assert_uint_eq(fh.out_word, 32768);
    ck_assert_uint_eq(fh.out_word_b, 3000);
    /* soft limits clamp both channels in one strobe */
    uint8_t l[4];
    racs_link_put16(l, 10000);
    racs_link_put16(l + 2, 20000);
    host(RACS_LINK_LIMITS, l, 4);
    run();
    ck_assert_uint_eq(fh.out_word, 20000);
    ck_assert_uint_eq(fh.out_word_b, 10000);
    /* XY2-100 drives channel A only */
    uint8_t o[5] = {RACS_LINK_SET_OUTPUT, 1, 0, 0, 0};
    host(RACS_LINK_SET_SETTING, o, 5);
    run();
    s = host(RACS_LINK_SELECT, &ch, 1);
    run();
    ck_assert_int_eq(ack_status(s), RACS_ENOTSUP);
}
END_TEST

START_TEST(test_scan_program_xy2)
{
    boot();
    uint8_t p[8] = {RACS_LINK_SET_OUTPUT, 1, 0, 0, 0};
    host(RACS_LINK_SET_SETTING, p, 5);
    run();
    ck_assert_uint_eq(fh.xy2_mode, 1);
    fh.n_xy2 = 0;
    racs_link_put16(p, 5000);
    racs_link_put16(p + 2, 10);
    racs_link_put16(p + 4, 3);
    racs_link_put16(p + 6, 1);
    /* an edge just before SCAN whose capture the main loop handles after it: not the scan's first */
    fake_vsync(100);
    ctl_handle_frame(&C, RACS_LINK_SCAN, 99, p, 8);
    run();
    ck_assert_uint_eq(racs_link_get16(find(RACS_LINK_FRAME)->p + 8), 32768);
    ck_assert_int_eq(fh.n_xy2, 0);
    for (int k = 0; k < 3; k++) {
        fake_vsync((uint32_t)k * 2000u);
        run();
        ck_assert_uint_eq(racs_link_get16(find(RACS_LINK_FRAME)->p + 8), 5000 + 10 * k);
    }
    ck_assert_int_eq(fh.n_xy2, 3);
    ck_assert_uint_eq(fh.xy2[2], xy2_frame(5020));
}
END_TEST

START_TEST(test_laser_interlock_and_host_timeout)
{
    boot();
    uint8_t on = 1;
    uint8_t s = host(RACS_LINK_LASER, &on, 1);
    run();
    ck_assert_int_eq(ack_status(s), RACS_OK);
    ck_assert_uint_eq(fh.laser, 1);
    /* pings keep it on */
    for (int i = 0; i < 5; i++) {
        fh.now += 500u * HAL_TICKS_PER_MS;
        host(RACS_LINK_PING, NULL, 0);
        run();
        ck_assert_uint_eq(fh.laser, 1);
    }
    fh.now += 1001u * HAL_TICKS_PER_MS;      /* silence beyond the 1000 ms default */
    run();
    ck_assert_uint_eq(fh.laser, 0);
    const msg *f = find(RACS_LINK_FAULT);
    ck_assert_ptr_nonnull(f);
    ck_assert_int_eq(f->p[0], RACS_LINK_FAULT_HOST_TIMEOUT);
    /* interlock open: refused, and an open while on switches off */
    s = host(RACS_LINK_LASER, &on, 1);
    run();
    ck_assert_uint_eq(fh.laser, 1);
    fh.interlock_closed = 0;
    fh.tripped = 1;
    run();
    ck_assert_uint_eq(fh.laser, 0);
    ck_assert_int_eq(find(RACS_LINK_FAULT)->p[0], RACS_LINK_FAULT_INTERLOCK);
    s = host(RACS_LINK_LASER, &on, 1);
    run();
    ck_assert_int_eq(ack_status(s), RACS_ESTATE);
    ck_assert_uint_eq(fh.laser, 0);
}
END_TEST

START_TEST(test_frame_drops_counted_when_tx_full)
{
    boot();
    fh.tx_cap = 10;                         /* host not reading: no room for a frame record */
    for (int k = 0; k < 5; k++) {
        fake_vsync((uint32_t)k);
        run();
    }
    ck_assert_int_eq(NM, 0);
    fh.tx_cap = 127;
    fake_vsync(99);
    run();
    const msg *f = find(RACS_LINK_FRAME);
    ck_assert_uint_eq(racs_link_get32(f->p), 5);
    ck_assert_uint_eq(racs_link_get16(f->p + 10), 5);
}
END_TEST

START_TEST(test_line_mode_matches_library)
{
    boot();
    for (int i = 0; i < 128; i++) {
        double d = (i - 70.3) / 2.5;
        fh.line[i] = (uint16_t)(20 + 800.0 / (1.0 + d * d));
    }
    uint8_t on = 1, s = host(RACS_LINK_LINE_MODE, &on, 1);
    run();
    ck_assert_int_eq(ack_status(s), RACS_OK);
    fh.now += 4000;                         /* one 2 ms period */
    run();
    const msg *l = find(RACS_LINK_LINE);
    ck_assert_ptr_nonnull(l);
    ck_assert_int_eq(fh.clocks, 129);
    racs_peakfx_config cfg = racs_peakfx_config_default();
    cfg.threshold = C.set.line_threshold;
    cfg.saturation = 1023;
    racs_peakfx_result r;
    ck_assert_int_eq(racs_peakfx_find(fh.line, 128, &cfg, &r), RACS_OK);
    ck_assert_int_eq((int32_t)racs_link_get32(l->p + 8), r.pos_q6);
    ck_assert_int_eq(l->p[14], 0);
    ck_assert(r.pos_q6 > 69 * 64 && r.pos_q6 < 72 * 64);
    /* a set position is refused in line mode */
    ck_assert_int_eq((set_pos(5), run(), ack_status((uint8_t)(SEQ - 1))), RACS_ESTATE);
}
END_TEST

int main(void)
{
    Suite *s = suite_create("firmware_logic");
    TCase *tc = tcase_create("core");
    tcase_add_test(tc, test_xy2_frame_bits);
    tcase_add_test(tc, test_settings_crc_and_defaults);
    tcase_add_test(tc, test_boot_reports_bad_settings_and_watchdog);
    tcase_add_test(tc, test_hello_status_and_position);
    tcase_add_test(tc, test_corrupted_frame_nak_no_state_change);
    tcase_add_test(tc, test_soft_limits_random_commands);
    tcase_add_test(tc, test_scan_program_steps_on_vsync);
    tcase_add_test(tc, test_scan_program_xy2);
    tcase_add_test(tc, test_scan_program_channel_b);
    tcase_add_test(tc, test_laser_interlock_and_host_timeout);
    tcase_add_test(tc, test_frame_drops_counted_when_tx_full);
    tcase_add_test(tc, test_line_mode_matches_library);
    suite_add_tcase(s, tc);
    return racs_test_run(s);
}
