/*
 * board.h - the one pin map of the RACS scanner controller (ATmega328P, 16 MHz),
 * in the manner of GRBL's cpu_map.h: every pin the firmware touches is named
 * here and nowhere else. hw/schematics/racs-controller.kicad_sch wires the
 * same pins; tests/python/test_board_pins.py checks that the two agree.
 *
 * Each signal is (PORT letter, bit). The BOARD_PIN lines below are parsed by
 * that test: keep the form  "#define BOARD_<SIGNAL>_PIN  <PORT>, <bit>".
 */
#ifndef RACS_BOARD_H
#define RACS_BOARD_H

#define BOARD_F_CPU 16000000UL

/* Camera VSYNC (LM1881 pin 3, or direct TTL via jumper) -> Timer1 input capture. */
#define BOARD_VSYNC_PIN        B, 0   /* ICP1 */
/* Laser enable, active high, in series with the key switch on the board. */
#define BOARD_LASER_EN_PIN     B, 1
/* 74HC595 storage-register clock (RCLK) of both chips: the common latch strobe. */
#define BOARD_GALVO_LATCH_PIN  B, 2   /* also /SS: an output, so SPI stays master */
#define BOARD_SPI_MOSI_PIN     B, 3   /* 595 SER, 26LS31 data (XY2-100 X channel) */
/* PB4 is MISO for the ISP header; in XY2-100 mode the SPI is off and it is
 * the SYNC output, on PORTB with clock and data so all three change in one write. */
#define BOARD_XY2_SYNC_PIN     B, 4   /* 26LS31 SYNC channel */
#define BOARD_SPI_SCK_PIN      B, 5   /* 595 SRCLK, 26LS31 clock */
/* TSL1401-type linear sensor */
#define BOARD_LINE_AO_PIN      C, 0   /* ADC0 */
#define BOARD_LINE_SI_PIN      C, 1
#define BOARD_LINE_CLK_PIN     C, 2
/* Host link via the USB-UART */
#define BOARD_UART_RXD_PIN     D, 0
#define BOARD_UART_TXD_PIN     D, 1
/* Interlock loop: closed pulls low; open (or cut) reads high via the pull-up. INT0. */
#define BOARD_INTERLOCK_PIN    D, 2
/* Camera gate, to the cameras' trigger-gate (or line-status) input: high from
 * the scan program's first VSYNC (its index frame) to its last, low otherwise. */
#define BOARD_CAMERA_GATE_PIN  D, 3
#define BOARD_XY2_EN_PIN       D, 4   /* 26LS31 enable (G), high = drivers on */
#define BOARD_GALVO_OE_N_PIN   D, 5   /* 595 /OE, pulled up on the board: outputs off until the firmware runs */
#define BOARD_LED_STATUS_PIN   D, 6
#define BOARD_LED_FAULT_PIN    D, 7

/* Pin operations: BOARD_SET(BOARD_LASER_EN_PIN) -> PORTB |= 1 << 1. The
 * two-level form lets the "B, 1" pair split into two macro arguments. */
#define BOARD_SET(pin) BOARD_SET_(pin)
#define BOARD_CLR(pin) BOARD_CLR_(pin)
#define BOARD_OUTPUT(pin) BOARD_OUTPUT_(pin)
#define BOARD_READ(pin) BOARD_READ_(pin)
#define BOARD_SET_(p, n) (PORT##p |= (uint8_t)(1u << (n)))
#define BOARD_CLR_(p, n) (PORT##p &= (uint8_t)~(1u << (n)))
#define BOARD_OUTPUT_(p, n) (DDR##p |= (uint8_t)(1u << (n)))
#define BOARD_READ_(p, n) ((PIN##p & (uint8_t)(1u << (n))) != 0)

/* Bit numbers alone, for masks in the bit-banged XY2-100 path. */
#define BOARD_BIT_(p, n) (n)
#define BOARD_BIT(pin) BOARD_BIT_(pin)
#define BOARD_SPI_SCK_PIN_BIT BOARD_BIT(BOARD_SPI_SCK_PIN)
#define BOARD_SPI_MOSI_PIN_BIT BOARD_BIT(BOARD_SPI_MOSI_PIN)
#define BOARD_XY2_SYNC_PIN_BIT BOARD_BIT(BOARD_XY2_SYNC_PIN)

#endif
