/*
 * ctl.h - the controller logic: command handling, scan program, frame
 * records, safety. Hardware-free (talks to hal.h only), so the host unit
 * tests run this exact code.
 *
 * main() calls ctl_init once and then ctl_poll forever; ctl_poll does all the
 * work the ISRs flagged: decode received bytes, report VSYNC captures, arm
 * the next galvo word, watch the interlock and the host-silence timer.
 */
#ifndef RACS_FW_CTL_H
#define RACS_FW_CTL_H
#include <stdint.h>

#include "racs/link.h"
#include "settings.h"
#include "hal.h"

typedef struct ctl {
    settings set;
    racs_link_decoder dec;
    uint16_t galvo[2];         /* the words on the outputs now: channel A, channel B */
    uint8_t channel;           /* the channel SET_POSITION and SCAN drive (SELECT) */
    uint16_t lo, hi;           /* soft limits in force */
    uint8_t tx_seq;
    uint8_t last_rx_seq, last_rx_type, have_last;
    uint8_t laser, line_mode;
    uint16_t faults;           /* latched fault bits, 1 << (code - 1) */
    uint16_t drops;            /* frame records not sent (TX full) + captures lost */
    uint16_t rx_errors;        /* CRC + format errors + RX overflows */
    uint32_t frames;           /* VSYNC captures handled */
    uint32_t last_rx_ticks;    /* time of the last valid host frame */
    uint32_t last_line_ticks, lines;
    /* scan program */
    uint8_t scanning, scan_started, scan_ch;
    uint16_t scan_start, scan_count, scan_fps, scan_i, scan_f;
    int16_t scan_step;
    uint32_t scan_frames;
    /* the words for the next VSYNC (armed in the 595s, or channel A sent by XY2-100 when it is handled) */
    uint8_t next_pending;
    uint16_t next_word[2];
    uint32_t xy2_last;         /* when the last XY2-100 frame went out */
} ctl;

/* XY2-100 receivers watch for a live link: the current frame is repeated this
 * often when nothing changes (1 ms; ~40 us of CPU each). */
#define CTL_XY2_REFRESH_TICKS (1u * HAL_TICKS_PER_MS)

void ctl_init(ctl *c, uint8_t settings_ok, uint8_t watchdog_reset);
void ctl_poll(ctl *c);

/* Pieces of ctl_poll, exposed for the unit tests. */
void ctl_handle_frame(ctl *c, int type, int seq, const uint8_t *p, int len);
void ctl_handle_capture(ctl *c, const struct hal_capture *cap);
uint16_t ctl_clamp(const ctl *c, int32_t word);

#endif
