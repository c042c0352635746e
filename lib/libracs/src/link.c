/*
 * link.c - framing codec of the host <-> controller link (racs/link.h).
 * Portable core: also compiled by avr-gcc into the firmware, so it avoids
 * tables (flash) and keeps the decoder state to a few dozen bytes.
 */
#include "racs/link.h"

#include <stdlib.h>
#include <string.h>

int racs_link_payload_len(int type)
{
    switch (type) {
    case RACS_LINK_HELLO: case RACS_LINK_STOP: case RACS_LINK_STATUS: case RACS_LINK_PING: return 0;
    case RACS_LINK_SET_POSITION: return 2;
    case RACS_LINK_SCAN: return 8;
    case RACS_LINK_LASER: case RACS_LINK_GET_SETTING: case RACS_LINK_LINE_MODE: case RACS_LINK_SELECT: return 1;
    case RACS_LINK_LIMITS: return 4;
    case RACS_LINK_SET_SETTING: case RACS_LINK_SETTING_REPLY: return 5;
    case RACS_LINK_ACK: case RACS_LINK_NAK: return 2;
    case RACS_LINK_HELLO_REPLY: return 6;
    case RACS_LINK_STATUS_REPLY: return 17;
    case RACS_LINK_FRAME: return 15;
    case RACS_LINK_FAULT: return 3;
    case RACS_LINK_LINE: return 15;
    case RACS_LINK_SCAN_DONE: return 4;
    default: return -1;
    }
}

uint16_t racs_link_crc16(const uint8_t *data, size_t n, uint16_t crc)
{
    /* Byte-at-a-time form of the 0x1021 polynomial without a table (no
     * flash/SRAM for one on the AVR, ~4x faster than the bit loop there):
     * x = top byte ^ input, folded once, then the three shifted copies. */
    for (size_t i = 0; i < n; i++) {
        uint16_t x = (uint16_t)(((crc >> 8) ^ data[i]) & 0xFFu);
        x ^= (uint16_t)(x >> 4);
        crc = (uint16_t)((crc << 8) ^ (x << 12) ^ (x << 5) ^ x);
    }
    return crc;
}

int racs_link_encode(int type, int seq, const uint8_t *payload, size_t len,
                     uint8_t *out, size_t cap, size_t *out_len)
{
    if (!out || !out_len || (len && !payload) || len > RACS_LINK_MAX_PAYLOAD ||
        type < 0 || type > 255 || seq < 0 || seq > 255)
        return RACS_EINVAL;
    /* The body is at most 36 bytes, so one COBS block: one code byte + the delimiter. */
    size_t need = len + 4 + 2;
    if (cap < need)
        return RACS_ENOSPACE;
    uint8_t body[RACS_LINK_MAX_BODY];
    body[0] = (uint8_t)type;
    body[1] = (uint8_t)seq;
    if (len)
        memcpy(body + 2, payload, len);
    uint16_t crc = racs_link_crc16(body, len + 2, 0xFFFFu);
    body[len + 2] = (uint8_t)crc;
    body[len + 3] = (uint8_t)(crc >> 8);
    /* COBS: each zero is replaced by the distance to the next zero (or the end). */
    size_t blen = len + 4, code_at = 0, o = 1;
    uint8_t code = 1;
    for (size_t i = 0; i < blen; i++) {
        if (body[i] == 0) {
            out[code_at] = code;
            code_at = o++;
            code = 1;
        } else {
            out[o++] = body[i];
            code++;
        }
    }
    out[code_at] = code;
    out[o++] = 0;
    *out_len = o;
    return RACS_OK;
}

void racs_link_decoder_init(racs_link_decoder *d)
{
    if (d)
        memset(d, 0, sizeof *d);
}

int racs_link_decoder_create(racs_link_decoder **out)
{
    if (!out)
        return RACS_EINVAL;
    *out = (racs_link_decoder *)malloc(sizeof **out);
    if (!*out)
        return RACS_ENOMEM;
    racs_link_decoder_init(*out);
    return RACS_OK;
}

void racs_link_decoder_destroy(racs_link_decoder *d)
{
    free(d);
}

static void restart(racs_link_decoder *d, uint8_t state)
{
    d->n = 0;
    d->left = 0;
    d->zero = 0;
    d->state = state;
}

/* A byte that cannot belong to a valid frame: drop it all until the next 0x00. */
static int reject(racs_link_decoder *d)
{
    d->format_errors++;
    restart(d, 1);
    return RACS_EFORMAT;
}

int racs_link_decoder_push(racs_link_decoder *d, uint8_t byte)
{
    if (!d)
        return RACS_EINVAL;
    if (byte == 0) {                       /* end of frame */
        uint8_t was = d->state, n = d->n, left = d->left;
        restart(d, 0);
        if (was == 1 || n == 0)            /* the end of discarded garbage, or an empty frame */
            return RACS_EAGAIN;
        if (left != 0 || n < 4) {
            d->format_errors++;
            return RACS_EFORMAT;
        }
        uint16_t crc = racs_link_crc16(d->body, (size_t)n - 2, 0xFFFFu);
        if (crc != racs_link_get16(d->body + n - 2)) {
            d->crc_errors++;
            return RACS_ECRC;
        }
        d->ready_len = (uint8_t)(n - 4);
        d->ok++;
        return RACS_OK;
    }
    if (d->state == 1)
        return RACS_EAGAIN;
    if (d->left == 0) {                    /* a COBS code byte */
        if (d->zero) {                     /* the previous block ended in an implied zero */
            if (d->n >= RACS_LINK_MAX_BODY)
                return reject(d);
            d->body[d->n++] = 0;
        }
        d->left = (uint8_t)(byte - 1);
        d->zero = byte != 0xFF;
        return RACS_EAGAIN;
    }
    if (d->n >= RACS_LINK_MAX_BODY)
        return reject(d);
    d->body[d->n++] = byte;
    d->left--;
    return RACS_EAGAIN;
}

int racs_link_decoder_feed(racs_link_decoder *d, const uint8_t *data, size_t n, size_t *consumed)
{
    if (!d || !consumed || (n && !data))
        return RACS_EINVAL;
    for (size_t i = 0; i < n; i++) {
        int rc = racs_link_decoder_push(d, data[i]);
        if (rc != RACS_EAGAIN) {
            *consumed = i + 1;
            return rc;
        }
    }
    *consumed = n;
    return RACS_EAGAIN;
}

int racs_link_decoder_type(const racs_link_decoder *d) { return d ? d->body[0] : RACS_EINVAL; }
int racs_link_decoder_seq(const racs_link_decoder *d) { return d ? d->body[1] : RACS_EINVAL; }
int racs_link_decoder_len(const racs_link_decoder *d) { return d ? d->ready_len : RACS_EINVAL; }
const uint8_t *racs_link_decoder_payload(const racs_link_decoder *d) { return d ? d->body + 2 : NULL; }

long racs_link_decoder_count(const racs_link_decoder *d, int which)
{
    if (!d)
        return RACS_EINVAL;
    switch (which) {
    case 0: return d->ok;
    case 1: return d->crc_errors;
    case 2: return d->format_errors;
    default: return RACS_EINVAL;
    }
}
