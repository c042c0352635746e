#include "settings.h"
#include "hal.h"
#include "racs/link.h"

void settings_default(settings *s)
{
    s->baud = 115200;
    s->limit_lo = 0;
    s->limit_hi = 65535;
    s->host_timeout_ms = 1000;
    s->line_threshold = 64;
    s->line_period_us = 2000;
    s->output_xy2 = 0;
    s->vsync_rising = 0;
}

void settings_pack(const settings *s, uint8_t o[SETTINGS_BYTES])
{
    o[0] = SETTINGS_VERSION;
    racs_link_put32(o + 1, s->baud);
    racs_link_put16(o + 5, s->limit_lo);
    racs_link_put16(o + 7, s->limit_hi);
    racs_link_put16(o + 9, s->host_timeout_ms);
    racs_link_put16(o + 11, s->line_threshold);
    racs_link_put16(o + 13, s->line_period_us);
    o[15] = (uint8_t)(s->output_xy2 | (s->vsync_rising << 1));
    racs_link_put16(o + 16, racs_link_crc16(o, 16, 0xFFFF));
}

uint8_t settings_unpack(settings *s, const uint8_t in[SETTINGS_BYTES])
{
    if (in[0] != SETTINGS_VERSION || racs_link_crc16(in, 16, 0xFFFF) != racs_link_get16(in + 16))
        return 0;
    settings t;
    t.baud = racs_link_get32(in + 1);
    t.limit_lo = racs_link_get16(in + 5);
    t.limit_hi = racs_link_get16(in + 7);
    t.host_timeout_ms = racs_link_get16(in + 9);
    t.line_threshold = racs_link_get16(in + 11);
    t.line_period_us = racs_link_get16(in + 13);
    t.output_xy2 = in[15] & 1;
    t.vsync_rising = (in[15] >> 1) & 1;
    /* a valid CRC over out-of-range values (another firmware's layout) is still rejected */
    settings chk;
    settings_default(&chk);
    static const uint8_t ids[] = {RACS_LINK_SET_BAUD, RACS_LINK_SET_LIMIT_LO, RACS_LINK_SET_LIMIT_HI,
                                  RACS_LINK_SET_HOST_TIMEOUT_MS, RACS_LINK_SET_LINE_PERIOD_US};
    uint32_t v[] = {t.baud, t.limit_lo, t.limit_hi, t.host_timeout_ms, t.line_period_us};
    chk.limit_hi = 65535;
    for (uint8_t i = 0; i < sizeof ids; i++)
        if (settings_set(&chk, ids[i], v[i]) != RACS_OK)
            return 0;
    *s = t;
    return 1;
}

uint8_t settings_load(settings *s)
{
    uint8_t img[SETTINGS_BYTES];
    hal_eeprom_read(SETTINGS_EEPROM_ADDR, img, SETTINGS_BYTES);
    if (settings_unpack(s, img))
        return 1;
    settings_default(s);
    settings_save(s);
    return 0;
}

void settings_save(const settings *s)
{
    uint8_t img[SETTINGS_BYTES];
    settings_pack(s, img);
    hal_eeprom_write(SETTINGS_EEPROM_ADDR, img, SETTINGS_BYTES);
}

int settings_set(settings *s, uint8_t id, uint32_t v)
{
    switch (id) {
    case RACS_LINK_SET_BAUD:
        if (v < 9600 || v > 1000000) return RACS_ERANGE;
        s->baud = v; return RACS_OK;
    case RACS_LINK_SET_OUTPUT:
        if (v > 1) return RACS_ERANGE;
        s->output_xy2 = (uint8_t)v; return RACS_OK;
    case RACS_LINK_SET_LIMIT_LO:
        if (v > s->limit_hi) return RACS_ERANGE;
        s->limit_lo = (uint16_t)v; return RACS_OK;
    case RACS_LINK_SET_LIMIT_HI:
        if (v > 65535 || v < s->limit_lo) return RACS_ERANGE;
        s->limit_hi = (uint16_t)v; return RACS_OK;
    case RACS_LINK_SET_HOST_TIMEOUT_MS:
        if (v < 20 || v > 60000) return RACS_ERANGE;
        s->host_timeout_ms = (uint16_t)v; return RACS_OK;
    case RACS_LINK_SET_VSYNC_RISING:
        if (v > 1) return RACS_ERANGE;
        s->vsync_rising = (uint8_t)v; return RACS_OK;
    case RACS_LINK_SET_LINE_THRESHOLD:
        if (v > 1023) return RACS_ERANGE;
        s->line_threshold = (uint16_t)v; return RACS_OK;
    case RACS_LINK_SET_LINE_PERIOD_US:
        if (v < 500 || v > 60000) return RACS_ERANGE;
        s->line_period_us = (uint16_t)v; return RACS_OK;
    default:
        return RACS_EINVAL;
    }
}

int settings_get(const settings *s, uint8_t id, uint32_t *v)
{
    switch (id) {
    case RACS_LINK_SET_BAUD: *v = s->baud; return RACS_OK;
    case RACS_LINK_SET_OUTPUT: *v = s->output_xy2; return RACS_OK;
    case RACS_LINK_SET_LIMIT_LO: *v = s->limit_lo; return RACS_OK;
    case RACS_LINK_SET_LIMIT_HI: *v = s->limit_hi; return RACS_OK;
    case RACS_LINK_SET_HOST_TIMEOUT_MS: *v = s->host_timeout_ms; return RACS_OK;
    case RACS_LINK_SET_VSYNC_RISING: *v = s->vsync_rising; return RACS_OK;
    case RACS_LINK_SET_LINE_THRESHOLD: *v = s->line_threshold; return RACS_OK;
    case RACS_LINK_SET_LINE_PERIOD_US: *v = s->line_period_us; return RACS_OK;
    default: return RACS_EINVAL;
    }
}
