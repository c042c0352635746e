/*
 * hal.h - the thin hardware layer under the controller logic.
 *
 * hal_avr.c implements it on the ATmega328P (registers, ISRs); the host unit
 * tests (tests/firmware/fake_hal.c) implement it with plain variables, so the
 * logic in ctl.c, settings.c, xy2.c and line.c is the same code in both.
 * ISRs only capture and flag; everything they hand over goes through the
 * capture ring (hal_vsync_pop) and the UART rings.
 */
#ifndef RACS_FW_HAL_H
#define RACS_FW_HAL_H

#include <stdint.h>

/* Timer1 runs at F_CPU/8: one tick is 0.5 us. */
#define HAL_TICKS_PER_MS 2000u

void hal_init(uint32_t baud, uint8_t vsync_rising);
uint32_t hal_now(void);                     /* 32-bit tick count, overflow-race free */

/* UART */
int hal_uart_getc(void);                    /* next received byte, or -1 */
uint8_t hal_uart_tx_free(void);             /* bytes of free space in the TX ring */
void hal_uart_write(const uint8_t *p, uint8_t n); /* caller checked tx_free >= n */
uint8_t hal_uart_rx_overflowed(void);       /* 1 once after bytes were lost; clears */

/* VSYNC captures: index (counts every edge, dropped ones too), 32-bit time,
 * the words on the 595 outputs after this edge (channel A, channel B),
 * whether the edge strobed, and the camera gate's level at the edge (what the
 * cameras saw). */
typedef struct hal_capture {
    uint32_t index, ticks;
    uint16_t word, word_b;
    uint8_t strobed, gate;
} hal_capture;
uint8_t hal_vsync_pop(hal_capture *c);      /* 1 when one was popped */
uint16_t hal_vsync_dropped(void);           /* edges lost because the ring was full */

/* Galvo, 74HC595 path: four cascaded 595s, two 16-bit channels (A nearest the
 * MCU, B after it) behind one latch strobe. Shift both channels' words into
 * the shift registers (outputs keep the old words) and arm the strobe for the
 * next VSYNC; or shift and strobe now. */
void hal_galvo_arm(uint16_t word_a, uint16_t word_b);
void hal_galvo_disarm(void);
void hal_galvo_set_now(uint16_t word_a, uint16_t word_b);
/* A scan program begins: in one step (no VSYNC between them) arm the strobe
 * of the words (595 path, when arm) and raise the camera gate, so that the next
 * VSYNC both latches the program's first words and is the cameras' first
 * gated frame. hal_scan_end lowers the gate and disarms. */
void hal_scan_begin(uint16_t word_a, uint16_t word_b, uint8_t arm);
void hal_scan_end(void);
/* Galvo, XY2-100 path: send one 20-bit frame (bits 19..0). */
void hal_xy2_send(uint32_t frame20);
void hal_output_select(uint8_t xy2);

/* Safety */
void hal_laser(uint8_t on);
uint8_t hal_interlock_closed(void);
uint8_t hal_interlock_tripped(void);        /* 1 once after the ISR saw it open; clears */
uint8_t hal_reset_was_watchdog(void);
void hal_watchdog_kick(void);
void hal_led_fault(uint8_t on);

/* EEPROM */
void hal_eeprom_read(uint16_t addr, uint8_t *p, uint8_t n);
void hal_eeprom_write(uint16_t addr, const uint8_t *p, uint8_t n);

/* Linear sensor */
void hal_line_si(uint8_t level);
void hal_line_clk(uint8_t level);
uint16_t hal_line_adc(void);                /* one 10-bit conversion of ADC0 */

#endif
