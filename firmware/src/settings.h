/*
 * settings.h - controller settings kept in EEPROM with a version byte and a
 * CRC-16; defaults are restored (and reported) when either does not match.
 */
#ifndef RACS_FW_SETTINGS_H
#define RACS_FW_SETTINGS_H
#include <stdint.h>

#define SETTINGS_VERSION 1
#define SETTINGS_EEPROM_ADDR 0
#define SETTINGS_BYTES 18   /* version + 15 bytes of fields + crc16 */

typedef struct settings {
    uint32_t baud;
    uint16_t limit_lo, limit_hi;
    uint16_t host_timeout_ms;
    uint16_t line_threshold;
    uint16_t line_period_us;
    uint8_t output_xy2;
    uint8_t vsync_rising;
} settings;

void settings_default(settings *s);
/* Load from EEPROM; returns 1 when valid, 0 when defaults were restored (and written). */
uint8_t settings_load(settings *s);
void settings_save(const settings *s);
/* Set one field by its protocol id (racs/link.h RACS_LINK_SET_*); returns a
 * racs_status: RACS_EINVAL unknown id, RACS_ERANGE bad value (s unchanged). */
int settings_set(settings *s, uint8_t id, uint32_t value);
int settings_get(const settings *s, uint8_t id, uint32_t *value);
/* Serialise / parse the EEPROM image (parse returns 0 on bad version or CRC). */
void settings_pack(const settings *s, uint8_t out[SETTINGS_BYTES]);
uint8_t settings_unpack(settings *s, const uint8_t in[SETTINGS_BYTES]);

#endif
