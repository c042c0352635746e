/* fake_hal.c - the host HAL: every call records what the hardware would see. */
#include "fake_hal.h"

#include <string.h>

fake_hal fh;

void fake_reset(void)
{
    memset(&fh, 0, sizeof fh);
    memset(fh.eeprom, 0xFF, sizeof fh.eeprom);   /* a blank EEPROM */
    fh.tx_cap = 127;
    fh.interlock_closed = 1;
    fh.pixel = -1;
}

void fake_vsync(uint32_t ticks)
{
    uint8_t strobed = 0;
    if (fh.armed) {
        fh.out_word = fh.armed_word;
        fh.out_word_b = fh.armed_word_b;
        fh.armed = 0;
        fh.strobes++;
        strobed = 1;
    }
    int next = (fh.cap_head + 1) % 64;
    if (next == fh.cap_tail) {
        fh.cap_dropped++;
    } else {
        fh.caps[fh.cap_head] = (hal_capture){fh.vsync_index, ticks, fh.out_word, fh.out_word_b, strobed, fh.gate};
        fh.cap_head = next;
    }
    fh.vsync_index++;
}

void hal_init(uint32_t baud, uint8_t vsync_rising) { (void)baud; (void)vsync_rising; }
uint32_t hal_now(void) { return fh.now; }

int hal_uart_getc(void)
{
    if (fh.rx_head == fh.rx_tail)
        return -1;
    return fh.rx[fh.rx_tail++ % 4096];
}

uint8_t hal_uart_tx_free(void) { return (uint8_t)fh.tx_cap; }

void hal_uart_write(const uint8_t *p, uint8_t n)
{
    for (int i = 0; i < n && fh.tx_len < (int)sizeof fh.tx; i++)
        fh.tx[fh.tx_len++] = p[i];
}

uint8_t hal_uart_rx_overflowed(void) { return 0; }

uint8_t hal_vsync_pop(hal_capture *c)
{
    if (fh.cap_head == fh.cap_tail)
        return 0;
    *c = fh.caps[fh.cap_tail];
    fh.cap_tail = (fh.cap_tail + 1) % 64;
    return 1;
}

uint16_t hal_vsync_dropped(void) { return fh.cap_dropped; }

void hal_galvo_arm(uint16_t w, uint16_t b) { fh.shift_word = w; fh.armed_word = w; fh.armed_word_b = b; fh.armed = 1; }
void hal_galvo_disarm(void) { fh.armed = 0; }
void hal_scan_begin(uint16_t w, uint16_t b, uint8_t arm)
{
    if (arm) fh.shift_word = w, fh.armed_word = w, fh.armed_word_b = b, fh.armed = 1;
    fh.gate = 1;
}
void hal_scan_end(void) { fh.armed = 0; fh.gate = 0; }
void hal_galvo_set_now(uint16_t w, uint16_t b) { fh.armed = 0; fh.shift_word = w; fh.out_word = w; fh.out_word_b = b; fh.strobes++; }
void hal_xy2_send(uint32_t f) { if (fh.n_xy2 < 256) fh.xy2[fh.n_xy2++] = f; }
void hal_output_select(uint8_t xy2) { fh.xy2_mode = xy2; }

void hal_laser(uint8_t on) { fh.laser = on && fh.interlock_closed; }
uint8_t hal_interlock_closed(void) { return fh.interlock_closed; }
uint8_t hal_interlock_tripped(void) { uint8_t t = fh.tripped; fh.tripped = 0; return t; }
uint8_t hal_reset_was_watchdog(void) { return fh.watchdog_reset; }
void hal_watchdog_kick(void) { fh.kicks++; }
void hal_led_fault(uint8_t on) { fh.fault_led = on; }

void hal_eeprom_read(uint16_t a, uint8_t *p, uint8_t n) { memcpy(p, fh.eeprom + a, n); }
void hal_eeprom_write(uint16_t a, const uint8_t *p, uint8_t n) { memcpy(fh.eeprom + a, p, n); }

/* TSL1401: SI high at a rising CLK restarts the readout at pixel 0; each
 * further rising edge moves to the next pixel. */
void hal_line_si(uint8_t v) { fh.si = v; }
void hal_line_clk(uint8_t v)
{
    if (v && !fh.clk) {
        fh.clocks++;
        if (fh.si)
            fh.pixel = 0;
        else if (fh.pixel >= 0)
            fh.pixel++;
    }
    fh.clk = v;
}
uint16_t hal_line_adc(void) { return fh.pixel >= 0 && fh.pixel < 128 ? fh.line[fh.pixel] : 0; }
