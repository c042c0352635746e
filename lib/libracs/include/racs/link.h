/*
 * racs/link.h - the host <-> scanner-controller link codec (docs/firmware-protocol.md).
 *
 * One source (src/link.c) is compiled into the host library and into the
 * ATmega328P firmware, so the two ends cannot diverge.
 *
 * Wire format of one frame:
 *     COBS( type u8 | seq u8 | payload[0..32] | crc16 lo | crc16 hi ) 0x00
 * CRC-16/CCITT-FALSE (poly 0x1021, init 0xFFFF) over type, seq and payload.
 * COBS removes every 0x00 from the frame, so 0x00 only ever ends a frame and
 * the decoder resynchronises after garbage at the next 0x00. Multi-byte
 * payload fields are little-endian.
 *
 * Memory: the encoder writes into the caller's buffer. The decoder's state is
 * a caller-owned racs_link_decoder (static storage on the AVR: call
 * racs_link_decoder_init on it), or a heap handle from racs_link_decoder_create
 * for host code and bindings. Neither path allocates per byte or per frame.
 */
#ifndef RACS_LINK_H
#define RACS_LINK_H

#include "racs/common.h"

#ifdef __cplusplus
extern "C" {
#endif

#define RACS_LINK_PROTOCOL_VERSION 1
#define RACS_LINK_MAX_PAYLOAD 32
/* type + seq + payload + crc */
#define RACS_LINK_MAX_BODY (RACS_LINK_MAX_PAYLOAD + 4)
/* the longest encoded frame: COBS adds one code byte per 254, plus the 0x00 */
#define RACS_LINK_MAX_FRAME (RACS_LINK_MAX_BODY + 2)

/* ---- message types: host -> controller (commands) ---- */
enum {
    RACS_LINK_HELLO = 0x01,       /* -           -> HELLO_REPLY */
    RACS_LINK_SET_POSITION = 0x02,/* u16 word    -> ACK (word is clamped to the soft limits) */
    RACS_LINK_SCAN = 0x03,        /* u16 start, i16 step, u16 count, u16 frames_per_step -> ACK */
    RACS_LINK_STOP = 0x04,        /* -           -> ACK */
    RACS_LINK_LASER = 0x05,       /* u8 on       -> ACK (status ESTATE if the interlock is open) */
    RACS_LINK_LIMITS = 0x06,      /* u16 lo, u16 hi -> ACK (not saved; SET_SETTING saves) */
    RACS_LINK_GET_SETTING = 0x07, /* u8 id       -> SETTING_REPLY */
    RACS_LINK_SET_SETTING = 0x08, /* u8 id, u32 value -> ACK (applied and saved to EEPROM) */
    RACS_LINK_STATUS = 0x09,      /* -           -> STATUS_REPLY */
    RACS_LINK_LINE_MODE = 0x0A,   /* u8 on       -> ACK; LINE events follow */
    RACS_LINK_PING = 0x0B,        /* -           -> ACK (keeps the host-silence timer fed) */
    RACS_LINK_SELECT = 0x0C,      /* u8 channel (0 A, 1 B) -> ACK: the galvo channel SET_POSITION and SCAN drive */
    /* ---- controller -> host ---- */
    RACS_LINK_ACK = 0x80,         /* u8 command type, i8 status (racs_status) */
    RACS_LINK_NAK = 0x81,         /* i8 reason (racs_status), u8 last good seq */
    RACS_LINK_HELLO_REPLY = 0x82, /* u8 protocol, u8 major, u8 minor, u8 patch, u8 settings version, u8 max payload */
    RACS_LINK_STATUS_REPLY = 0x83,/* u8 flags, u16 galvo, u32 frames, u16 drops, u16 faults, u16 rx errors, u16 lo, u16 hi */
    RACS_LINK_SETTING_REPLY = 0x84,/* u8 id, u32 value */
    RACS_LINK_FRAME = 0x90,       /* u32 index, u32 timestamp (0.5 us ticks), u16 galvo word (channel A), u16 drops so far,
                                     u8 flags, u16 galvo word (channel B) */
    RACS_LINK_FAULT = 0x91,       /* u8 fault code, u16 detail */
    RACS_LINK_LINE = 0x92,        /* u32 index, u32 timestamp, i32 pos_q6 (1/64 px), u16 peak, i8 status */
    RACS_LINK_SCAN_DONE = 0x93    /* u32 frames seen during the scan */
};

/* FRAME flag bits: the camera gate (board CAMERA_GATE) was high at this edge */
enum { RACS_LINK_FRAME_GATE = 1 };

/* STATUS_REPLY flag bits */
enum {
    RACS_LINK_ST_LASER = 1, RACS_LINK_ST_INTERLOCK_OK = 2, RACS_LINK_ST_SCANNING = 4,
    RACS_LINK_ST_XY2 = 8, RACS_LINK_ST_LINE_MODE = 16
};

/* FAULT codes (also bits 1 << (code-1) of STATUS_REPLY's latched faults) */
enum {
    RACS_LINK_FAULT_INTERLOCK = 1, RACS_LINK_FAULT_HOST_TIMEOUT = 2, RACS_LINK_FAULT_WATCHDOG = 3,
    RACS_LINK_FAULT_SETTINGS = 4, RACS_LINK_FAULT_RX_OVERFLOW = 5, RACS_LINK_FAULT_FRAME_DROP = 6
};

/* Setting ids for GET_SETTING / SET_SETTING */
enum {
    RACS_LINK_SET_BAUD = 1,            /* 9600 .. 1000000 (applied after reset) */
    RACS_LINK_SET_OUTPUT = 2,          /* 0: two 74HC595, 1: XY2-100 */
    RACS_LINK_SET_LIMIT_LO = 3,        /* 0 .. 65535 */
    RACS_LINK_SET_LIMIT_HI = 4,        /* LIMIT_LO .. 65535 */
    RACS_LINK_SET_HOST_TIMEOUT_MS = 5, /* 20 .. 60000 */
    RACS_LINK_SET_VSYNC_RISING = 6,    /* 0: falling edge (LM1881), 1: rising */
    RACS_LINK_SET_LINE_THRESHOLD = 7,  /* detector threshold, ADC counts */
    RACS_LINK_SET_LINE_PERIOD_US = 8,  /* line-sensor integration period, 500 .. 60000 us */
    RACS_LINK_SET_COUNT_ = 9
};

/* The payload length a message type must have, or -1 for an unknown type. */
RACS_API int racs_link_payload_len(int type);

/* CRC-16/CCITT-FALSE of n bytes continuing from crc (start with 0xFFFF). */
RACS_API uint16_t racs_link_crc16(const uint8_t *data, size_t n, uint16_t crc);

/* Encode one frame into out[0..cap). On success *out_len is the number of
 * bytes written (delimiter included). RACS_EINVAL: null pointer or
 * len > RACS_LINK_MAX_PAYLOAD; RACS_ENOSPACE: cap too small (nothing written). */
RACS_API int racs_link_encode(int type, int seq, const uint8_t *payload, size_t len,
                              uint8_t *out, size_t cap, size_t *out_len);

/* ---- streaming decoder ----
 * The struct is public only so it can live in static storage; its fields are
 * private. Size: RACS_LINK_DECODER_SIZE bytes. */
typedef struct racs_link_decoder {
    uint8_t body[RACS_LINK_MAX_BODY];
    uint8_t n;         /* decoded bytes so far */
    uint8_t left;      /* bytes left in the current COBS block (0: next is a code) */
    uint8_t zero;      /* 1: the current block ends in an implied zero */
    uint8_t state;     /* 0: in frame, 1: discarding until the next 0x00 */
    uint8_t ready_len; /* payload length of the frame last returned */
    uint16_t ok, crc_errors, format_errors;
} racs_link_decoder;
#define RACS_LINK_DECODER_SIZE (sizeof(racs_link_decoder))

RACS_API void racs_link_decoder_init(racs_link_decoder *d);
RACS_API int racs_link_decoder_create(racs_link_decoder **out);
RACS_API void racs_link_decoder_destroy(racs_link_decoder *d);

/* Feed one byte. Returns RACS_OK when it completed a valid frame (read it
 * with the accessors below until the next push), RACS_EAGAIN when more bytes
 * are needed, RACS_ECRC for a frame whose CRC failed, RACS_EFORMAT for a
 * malformed one (too long, too short, broken COBS). After an error the
 * decoder is already hunting for the next frame; it never needs a reset. */
RACS_API int racs_link_decoder_push(racs_link_decoder *d, uint8_t byte);

/* Feed up to n bytes, stopping after the first byte that returns anything but
 * RACS_EAGAIN; *consumed says how many were used. Returns as push. */
RACS_API int racs_link_decoder_feed(racs_link_decoder *d, const uint8_t *data, size_t n, size_t *consumed);

/* The frame last completed (valid after push/feed returned RACS_OK). */
RACS_API int racs_link_decoder_type(const racs_link_decoder *d);
RACS_API int racs_link_decoder_seq(const racs_link_decoder *d);
RACS_API int racs_link_decoder_len(const racs_link_decoder *d);
RACS_API const uint8_t *racs_link_decoder_payload(const racs_link_decoder *d);
/* Counters: 0 frames accepted, 1 CRC errors, 2 format errors (wrap at 65536). */
RACS_API long racs_link_decoder_count(const racs_link_decoder *d, int which);

/* Little-endian field helpers (header-only, for both ends). */
static inline void racs_link_put16(uint8_t *p, uint16_t v) { p[0] = (uint8_t)v; p[1] = (uint8_t)(v >> 8); }
static inline void racs_link_put32(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)v; p[1] = (uint8_t)(v >> 8); p[2] = (uint8_t)(v >> 16); p[3] = (uint8_t)(v >> 24);
}
static inline uint16_t racs_link_get16(const uint8_t *p) { return (uint16_t)(p[0] | ((uint16_t)p[1] << 8)); }
static inline uint32_t racs_link_get32(const uint8_t *p)
{
    return (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) | ((uint32_t)p[3] << 24);
}

#ifdef __cplusplus
}
#endif
#endif /* RACS_LINK_H */
