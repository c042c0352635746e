/* ctl.c - controller logic (see ctl.h). */
#include "ctl.h"

#include <string.h>

#include "line.h"
#include "xy2.h"

static uint8_t fault_bit_ok(uint8_t code) { return code >= 1 && code <= 16; }

/* Send one frame; wait for TX space when `wait`, else drop it and return 0. */
static uint8_t send(ctl *c, uint8_t type, const uint8_t *p, uint8_t len, uint8_t wait)
{
    uint8_t buf[RACS_LINK_MAX_FRAME];
    size_t n;
    if (racs_link_encode(type, c->tx_seq, p, len, buf, sizeof buf, &n) != RACS_OK)
        return 0;
    while (hal_uart_tx_free() < n) {
        if (!wait)
            return 0;
        hal_watchdog_kick();
    }
    hal_uart_write(buf, (uint8_t)n);
    c->tx_seq++;
    return 1;
}

static void reply_seq(ctl *c, uint8_t seq, uint8_t type, const uint8_t *p, uint8_t len)
{
    /* Replies carry the command's sequence number so the host can match them. */
    uint8_t keep = c->tx_seq;
    c->tx_seq = seq;
    send(c, type, p, len, 1);
    c->tx_seq = keep;
}

static void ack(ctl *c, uint8_t seq, uint8_t type, int status)
{
    uint8_t p[2] = {type, (uint8_t)(int8_t)status};
    reply_seq(c, seq, RACS_LINK_ACK, p, 2);
}

static void fault(ctl *c, uint8_t code, uint16_t detail)
{
    if (fault_bit_ok(code))
        c->faults |= (uint16_t)(1u << (code - 1));
    hal_led_fault(1);
    uint8_t p[3] = {code, 0, 0};
    racs_link_put16(p + 1, detail);
    send(c, RACS_LINK_FAULT, p, 3, 1);
}

static void laser_off(ctl *c)
{
    hal_laser(0);
    c->laser = 0;
}

uint16_t ctl_clamp(const ctl *c, int32_t w)
{
    if (w < (int32_t)c->lo)
        return c->lo;
    if (w > (int32_t)c->hi)
        return c->hi;
    return (uint16_t)w;
}

/* Put a (clamped) word on channel ch's outputs at once; the other holds. */
static void output_now(ctl *c, uint8_t ch, uint16_t w)
{
    c->galvo[ch] = w;
    if (c->set.output_xy2) {
        if (ch == 0) {
            hal_xy2_send(xy2_frame(w));
            c->xy2_last = hal_now();
        }
    } else {
        hal_galvo_set_now(c->galvo[0], c->galvo[1]);
    }
}

/* Make `w` channel ch's word for the next VSYNC; the other holds. */
static void output_next(ctl *c, uint8_t ch, uint16_t w)
{
    c->next_word[ch] = w;
    c->next_word[1 - ch] = c->galvo[1 - ch];
    c->next_pending = 1;
    if (!c->set.output_xy2)
        hal_galvo_arm(c->next_word[0], c->next_word[1]);
}

static void scan_stop(ctl *c)
{
    c->scanning = 0;
    c->next_pending = 0;
    hal_scan_end();
}

static void apply_limits(ctl *c, uint16_t lo, uint16_t hi)
{
    c->lo = lo;
    c->hi = hi;
    uint8_t moved = 0;
    for (uint8_t ch = 0; ch < 2; ch++)      /* no mirror may ever rest outside them */
        if (c->galvo[ch] < lo || c->galvo[ch] > hi)
            c->galvo[ch] = ctl_clamp(c, c->galvo[ch]), moved = 1;
    if (moved)                              /* both clamped words in one strobe */
        output_now(c, 0, c->galvo[0]);
    if (c->next_pending)                  /* nor step outside them at the next VSYNC */
        output_next(c, c->scan_ch, ctl_clamp(c, c->next_word[c->scan_ch]));
}

void ctl_init(ctl *c, uint8_t settings_ok, uint8_t watchdog_reset)
{
    settings s = c->set;       /* main() loaded the settings into c->set */
    memset(c, 0, sizeof *c);
    c->set = s;
    racs_link_decoder_init(&c->dec);
    hal_laser(0);
    c->lo = s.limit_lo;
    c->hi = s.limit_hi;
    hal_output_select(s.output_xy2);
    c->galvo[1] = ctl_clamp(c, 32768);    /* mid-scale = 0 degrees, both mirrors */
    output_now(c, 0, ctl_clamp(c, 32768));
    c->last_rx_ticks = hal_now();
    if (watchdog_reset)
        fault(c, RACS_LINK_FAULT_WATCHDOG, 0);
    if (!settings_ok)
        fault(c, RACS_LINK_FAULT_SETTINGS, 0);
}

static void status_reply(ctl *c, uint8_t seq)
{
    uint8_t p[17];
    p[0] = (uint8_t)((c->laser ? RACS_LINK_ST_LASER : 0) |
                     (hal_interlock_closed() ? RACS_LINK_ST_INTERLOCK_OK : 0) |
                     (c->scanning ? RACS_LINK_ST_SCANNING : 0) |
                     (c->set.output_xy2 ? RACS_LINK_ST_XY2 : 0) |
                     (c->line_mode ? RACS_LINK_ST_LINE_MODE : 0));
    racs_link_put16(p + 1, c->galvo[0]);
    racs_link_put32(p + 3, c->frames);
    racs_link_put16(p + 7, (uint16_t)(c->drops + hal_vsync_dropped())); /* records not sent + edges not captured */
    racs_link_put16(p + 9, c->faults);
    racs_link_put16(p + 11, c->rx_errors);
    racs_link_put16(p + 13, c->lo);
    racs_link_put16(p + 15, c->hi);
    reply_seq(c, seq, RACS_LINK_STATUS_REPLY, p, 17);
}

void ctl_handle_frame(ctl *c, int type, int seq, const uint8_t *p, int len)
{
    c->last_rx_ticks = hal_now();          /* any valid frame proves the host is alive */
    int want = racs_link_payload_len(type);
    if (want < 0 || type >= 0x80 || len != want) {
        uint8_t n[2] = {(uint8_t)(int8_t)(want < 0 || type >= 0x80 ? RACS_ENOTSUP : RACS_ESIZE),
                        c->have_last ? c->last_rx_seq : 0};
        reply_seq(c, (uint8_t)seq, RACS_LINK_NAK, n, 2);
        return;
    }
    /* A repeat of the last command (its ACK was lost) is acknowledged, not run again. */
    if (c->have_last && seq == c->last_rx_seq && type == c->last_rx_type &&
        type != RACS_LINK_STATUS && type != RACS_LINK_HELLO && type != RACS_LINK_GET_SETTING) {
        ack(c, (uint8_t)seq, (uint8_t)type, RACS_OK);
        return;
    }
    c->last_rx_seq = (uint8_t)seq;
    c->last_rx_type = (uint8_t)type;
    c->have_last = 1;
    int st = RACS_OK;
    switch (type) {
    case RACS_LINK_HELLO: {
        uint8_t r[6] = {RACS_LINK_PROTOCOL_VERSION, RACS_VERSION_MAJOR, RACS_VERSION_MINOR,
                        RACS_VERSION_PATCH, SETTINGS_VERSION, RACS_LINK_MAX_PAYLOAD};
        reply_seq(c, (uint8_t)seq, RACS_LINK_HELLO_REPLY, r, 6);
        return;
    }
    case RACS_LINK_STATUS:
        status_reply(c, (uint8_t)seq);
        return;
    case RACS_LINK_GET_SETTING: {
        uint32_t v = 0;
        st = settings_get(&c->set, p[0], &v);
        if (st != RACS_OK)
            break;
        uint8_t r[5] = {p[0], 0, 0, 0, 0};
        racs_link_put32(r + 1, v);
        reply_seq(c, (uint8_t)seq, RACS_LINK_SETTING_REPLY, r, 5);
        return;
    }
    case RACS_LINK_SET_POSITION:
        if (c->scanning || c->line_mode)
            st = RACS_ESTATE;
        else
            output_now(c, c->channel, ctl_clamp(c, racs_link_get16(p)));
        break;
    case RACS_LINK_SELECT:
        if (p[0] > 1)
            st = RACS_EINVAL;
        else if (c->scanning || c->line_mode)
            st = RACS_ESTATE;
        else if (p[0] == 1 && c->set.output_xy2)
            st = RACS_ENOTSUP;             /* XY2-100 drives channel A only */
        else
            c->channel = p[0];
        break;
    case RACS_LINK_SCAN: {
        uint16_t count = racs_link_get16(p + 4), fps = racs_link_get16(p + 6);
        if (count == 0 || fps == 0) {
            st = RACS_EINVAL;
            break;
        }
        if (c->line_mode) {
            st = RACS_ESTATE;
            break;
        }
        scan_stop(c);
        c->scan_start = racs_link_get16(p);
        c->scan_step = (int16_t)racs_link_get16(p + 2);
        c->scan_count = count;
        c->scan_fps = fps;
        c->scan_i = 0;
        c->scan_f = 0;
        c->scan_frames = 0;
        c->scan_started = 0;
        c->scanning = 1;
        c->scan_ch = c->channel;
        /* latched by the next VSYNC, the first the cameras see gated */
        c->next_word[c->scan_ch] = ctl_clamp(c, c->scan_start);
        c->next_word[1 - c->scan_ch] = c->galvo[1 - c->scan_ch];
        c->next_pending = 1;
        hal_scan_begin(c->next_word[0], c->next_word[1], !c->set.output_xy2);
        break;
    }
    case RACS_LINK_STOP:
        scan_stop(c);
        c->line_mode = 0;
        break;
    case RACS_LINK_LASER:
        if (p[0] > 1)
            st = RACS_EINVAL;
        else if (p[0] && !hal_interlock_closed())
            st = RACS_ESTATE;
        else {
            hal_laser(p[0]);
            c->laser = p[0];
        }
        break;
    case RACS_LINK_LIMITS: {
        uint16_t lo = racs_link_get16(p), hi = racs_link_get16(p + 2);
        if (lo > hi)
            st = RACS_ERANGE;
        else
            apply_limits(c, lo, hi);
        break;
    }
    case RACS_LINK_SET_SETTING: {
        settings s = c->set;
        st = settings_set(&s, p[0], racs_link_get32(p + 1));
        if (st != RACS_OK)
            break;
        if (p[0] == RACS_LINK_SET_OUTPUT && s.output_xy2 != c->set.output_xy2 && c->scanning) {
            st = RACS_ESTATE;
            break;
        }
        c->set = s;
        settings_save(&s);
        if (p[0] == RACS_LINK_SET_LIMIT_LO || p[0] == RACS_LINK_SET_LIMIT_HI)
            apply_limits(c, s.limit_lo, s.limit_hi);
        if (p[0] == RACS_LINK_SET_OUTPUT) {
            hal_output_select(s.output_xy2);
            if (s.output_xy2)
                c->channel = 0;
            output_now(c, 0, c->galvo[0]);
        }
        break;
    }
    case RACS_LINK_LINE_MODE:
        if (p[0] > 1)
            st = RACS_EINVAL;
        else if (p[0] && c->scanning)
            st = RACS_ESTATE;
        else {
            c->line_mode = p[0];
            c->last_line_ticks = hal_now();
        }
        break;
    case RACS_LINK_PING:
        break;
    default:
        st = RACS_ENOTSUP;
        break;
    }
    ack(c, (uint8_t)seq, (uint8_t)type, st);
}

void ctl_handle_capture(ctl *c, const hal_capture *cap)
{
    uint16_t word = cap->word, word_b = cap->word_b;
    uint8_t strobed = cap->strobed;
    if (c->set.output_xy2) {
        word = c->galvo[0];
        word_b = c->galvo[1];
        strobed = 0;
        /* XY2: the step goes out now, right after the edge; a scan's first
         * word waits for the first gated edge (one queued from before SCAN is not its) */
        if (c->next_pending && (!c->scanning || c->scan_started || cap->gate)) {
            hal_xy2_send(xy2_frame(c->next_word[0]));
            c->xy2_last = hal_now();
            word = c->next_word[0];
            c->next_pending = 0;
            strobed = 1;
        }
    }
    if (strobed) {
        c->galvo[0] = word;
        c->galvo[1] = word_b;
        c->next_pending = 0;
    }
    uint16_t lost = hal_vsync_dropped();
    c->frames++;
    uint8_t r[15];
    racs_link_put32(r, cap->index);
    racs_link_put32(r + 4, cap->ticks);
    racs_link_put16(r + 8, word);
    racs_link_put16(r + 10, (uint16_t)(c->drops + lost));
    r[12] = cap->gate ? RACS_LINK_FRAME_GATE : 0;
    racs_link_put16(r + 13, word_b);
    if (!send(c, RACS_LINK_FRAME, r, 15, 0))
        c->drops++;
    if (!c->scanning)
        return;
    if (strobed && cap->gate)
        c->scan_started = 1, c->scan_f = 0;
    if (!c->scan_started)
        return;
    c->scan_frames++;
    if (++c->scan_f < c->scan_fps)
        return;
    /* The last frame at this position has begun: the next edge moves the mirror. */
    if (++c->scan_i < c->scan_count) {
        output_next(c, c->scan_ch, ctl_clamp(c, (int32_t)c->scan_start + (int32_t)c->scan_i * c->scan_step));
    } else {
        uint8_t d[4];
        racs_link_put32(d, c->scan_frames);
        scan_stop(c);
        send(c, RACS_LINK_SCAN_DONE, d, 4, 1);
    }
}

static void safety(ctl *c)
{
    if (hal_interlock_tripped() || (c->laser && !hal_interlock_closed())) {
        uint8_t was = c->laser;
        laser_off(c);                    /* the INT0 ISR already cut the pin; this keeps state */
        if (was || !(c->faults & (1u << (RACS_LINK_FAULT_INTERLOCK - 1))))
            fault(c, RACS_LINK_FAULT_INTERLOCK, 0);
    }
    if (c->laser && (uint32_t)(hal_now() - c->last_rx_ticks) >
                        (uint32_t)c->set.host_timeout_ms * HAL_TICKS_PER_MS) {
        laser_off(c);
        scan_stop(c);
        fault(c, RACS_LINK_FAULT_HOST_TIMEOUT, c->set.host_timeout_ms);
    }
}

static void line_step(ctl *c)
{
    static uint16_t px[LINE_PIXELS];     /* 256 bytes: static, not on the small stack */
    uint32_t now = hal_now();
    if ((uint32_t)(now - c->last_line_ticks) < (uint32_t)c->set.line_period_us * 2u)
        return;
    c->last_line_ticks = now;
    line_read(px);
    line_result lr;
    line_detect(px, c->set.line_threshold, &lr);
    uint8_t r[15];
    racs_link_put32(r, c->lines++);
    racs_link_put32(r + 4, now);
    racs_link_put32(r + 8, (uint32_t)lr.pos_q6);
    racs_link_put16(r + 12, lr.peak);
    r[14] = (uint8_t)lr.status;
    if (!send(c, RACS_LINK_LINE, r, 15, 0))
        c->drops++;
}

void ctl_poll(ctl *c)
{
    hal_watchdog_kick();
    /* Captures first: they carry the timing that matters. */
    hal_capture cap;
    uint8_t k = 0;
    while (k++ < 4 && hal_vsync_pop(&cap))
        ctl_handle_capture(c, &cap);
    for (uint8_t i = 0; i < 32; i++) {
        int b = hal_uart_getc();
        if (b < 0)
            break;
        int rc = racs_link_decoder_push(&c->dec, (uint8_t)b);
        if (rc == RACS_OK) {
            ctl_handle_frame(c, racs_link_decoder_type(&c->dec), racs_link_decoder_seq(&c->dec),
                             racs_link_decoder_payload(&c->dec), racs_link_decoder_len(&c->dec));
        } else if (rc != RACS_EAGAIN) {
            c->rx_errors++;
            uint8_t n[2] = {(uint8_t)(int8_t)rc, c->have_last ? c->last_rx_seq : 0};
            send(c, RACS_LINK_NAK, n, 2, 1);
        }
    }
    if (hal_uart_rx_overflowed()) {
        c->rx_errors++;
        fault(c, RACS_LINK_FAULT_RX_OVERFLOW, 0);
    }
    safety(c);
    if (c->line_mode)
        line_step(c);
    if (c->set.output_xy2 && (uint32_t)(hal_now() - c->xy2_last) >= CTL_XY2_REFRESH_TICKS) {
        hal_xy2_send(xy2_frame(c->galvo[0]));
        c->xy2_last = hal_now();
    }
}
