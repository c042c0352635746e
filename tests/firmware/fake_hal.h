/* fake_hal.h - hal.h on the host with plain variables, for the Check suite. */
#ifndef RACS_FAKE_HAL_H
#define RACS_FAKE_HAL_H
#include <stdint.h>
#include "hal.h"

typedef struct fake_hal {
    uint32_t now;
    uint8_t rx[4096]; int rx_head, rx_tail;
    uint8_t tx[65536]; int tx_len; int tx_cap; /* tx_cap: free space reported (default 127) */
    hal_capture caps[64]; int cap_head, cap_tail; uint16_t cap_dropped; uint32_t vsync_index;
    uint8_t armed, gate; uint16_t armed_word, out_word, shift_word, armed_word_b, out_word_b;
    int strobes;
    uint32_t xy2[256]; int n_xy2; uint8_t xy2_mode;
    uint8_t laser, interlock_closed, tripped, watchdog_reset, fault_led;
    uint8_t eeprom[1024];
    /* line sensor model */
    uint16_t line[128]; int pixel; uint8_t si, clk; int clocks;
    int kicks;
} fake_hal;

extern fake_hal fh;
void fake_reset(void);
/* Emulate the capture ISR: strobe if armed, queue the capture. */
void fake_vsync(uint32_t ticks);

#endif
