/*
 * hal_avr.c - hal.h on the ATmega328P. The ISRs only capture and flag:
 *   TIMER1_CAPT  VSYNC edge: strobe the pre-shifted galvo word if armed, then
 *                queue (index, 32-bit time, word) for the main loop;
 *   TIMER1_OVF   upper 16 bits of the time base;
 *   USART RX/UDRE  byte rings;
 *   INT0         interlock opened: laser pin low at once, flag it.
 */
#include <avr/eeprom.h>
#include <avr/interrupt.h>
#include <avr/io.h>
#include <avr/wdt.h>

#include "board.h"
#include "hal.h"

#define RX_SIZE 64u    /* powers of two: the masks below wrap the indices */
#define TX_SIZE 128u
#define CAP_SIZE 8u

static volatile uint8_t rx_buf[RX_SIZE], rx_head, rx_tail, rx_ovf;
static volatile uint8_t tx_buf[TX_SIZE], tx_head, tx_tail;
static volatile hal_capture caps[CAP_SIZE];
static volatile uint8_t cap_head, cap_tail;
static volatile uint16_t cap_dropped;
static volatile uint32_t vsync_index;
static volatile uint16_t t1_high;
static volatile uint8_t armed;
static volatile uint16_t armed_word, out_word, armed_word_b, out_word_b;
static volatile uint8_t interlock_trip;
static volatile uint8_t gate;          /* the camera gate pin's level */
static uint8_t spi_xy2;

/* MCUSR must be read and the watchdog stopped before anything else, or a
 * watchdog reset repeats forever; the laser pin is driven low at the same time. */
uint8_t hal_mcusr_copy __attribute__((section(".noinit")));
void hal_early_init(void) __attribute__((naked, used, section(".init3")));
void hal_early_init(void)
{
    hal_mcusr_copy = MCUSR;
    MCUSR = 0;
    wdt_disable();
    BOARD_CLR(BOARD_LASER_EN_PIN);
    BOARD_OUTPUT(BOARD_LASER_EN_PIN);
}

uint8_t hal_reset_was_watchdog(void) { return (hal_mcusr_copy & _BV(WDRF)) != 0; }
void hal_watchdog_kick(void) { wdt_reset(); }

ISR(TIMER1_CAPT_vect)
{
    uint8_t strobed = 0;
    if (armed) {                       /* first: this is the latency that counts */
        BOARD_SET(BOARD_GALVO_LATCH_PIN);
        BOARD_CLR(BOARD_GALVO_LATCH_PIN);
        out_word = armed_word;
        out_word_b = armed_word_b;
        armed = 0;
        strobed = 1;
    }
    uint16_t lo = ICR1, hi = t1_high;
    /* An overflow still pending while the captured count is small happened
     * before the capture: count it here (the OVF ISR runs after us). */
    if ((TIFR1 & _BV(TOV1)) && lo < 0x8000u)
        hi++;
    uint8_t next = (uint8_t)((cap_head + 1u) & (CAP_SIZE - 1u));
    if (next == cap_tail) {
        cap_dropped++;
    } else {
        volatile hal_capture *c = &caps[cap_head];
        c->index = vsync_index;
        c->ticks = ((uint32_t)hi << 16) | lo;
        c->word = out_word;
        c->word_b = out_word_b;
        c->strobed = strobed;
        c->gate = gate;
        cap_head = next;
    }
    vsync_index++;
}

ISR(TIMER1_OVF_vect) { t1_high++; }

ISR(USART_RX_vect)
{
    uint8_t b = UDR0, next = (uint8_t)((rx_head + 1u) & (RX_SIZE - 1u));
    if (next == rx_tail) {
        rx_ovf = 1;
    } else {
        rx_buf[rx_head] = b;
        rx_head = next;
    }
}

ISR(USART_UDRE_vect)
{
    if (tx_head == tx_tail) {
        UCSR0B &= (uint8_t)~_BV(UDRIE0);
    } else {
        UDR0 = tx_buf[tx_tail];
        tx_tail = (uint8_t)((tx_tail + 1u) & (TX_SIZE - 1u));
    }
}

ISR(INT0_vect)
{
    if (BOARD_READ(BOARD_INTERLOCK_PIN)) {   /* loop open */
        BOARD_CLR(BOARD_LASER_EN_PIN);
        interlock_trip = 1;
    }
}

static void spi_config(uint8_t xy2)
{
    spi_xy2 = xy2;
    if (xy2) {
        /* XY2-100 is bit-banged (hal_xy2_send): SPI off, SCK/MOSI/SYNC as GPIO */
        SPCR = 0;
        BOARD_CLR(BOARD_SPI_SCK_PIN);
        BOARD_CLR(BOARD_SPI_MOSI_PIN);
        BOARD_SET(BOARD_XY2_SYNC_PIN);
        BOARD_OUTPUT(BOARD_XY2_SYNC_PIN);
    } else {
        /* 74HC595: 8 MHz SPI, sampled on the rising SRCLK edge (the SPI makes PB4 an input) */
        SPCR = _BV(SPE) | _BV(MSTR);
        SPSR = _BV(SPI2X);
    }
}

void hal_init(uint32_t baud, uint8_t vsync_rising)
{
    cli();
    BOARD_CLR(BOARD_LASER_EN_PIN);
    BOARD_OUTPUT(BOARD_LASER_EN_PIN);
    BOARD_OUTPUT(BOARD_GALVO_LATCH_PIN);
    BOARD_OUTPUT(BOARD_SPI_MOSI_PIN);
    BOARD_OUTPUT(BOARD_SPI_SCK_PIN);
    BOARD_OUTPUT(BOARD_XY2_EN_PIN);
    BOARD_CLR(BOARD_GALVO_OE_N_PIN);
    BOARD_OUTPUT(BOARD_GALVO_OE_N_PIN);
    BOARD_OUTPUT(BOARD_LED_STATUS_PIN);
    BOARD_OUTPUT(BOARD_LED_FAULT_PIN);
    BOARD_CLR(BOARD_CAMERA_GATE_PIN);
    BOARD_OUTPUT(BOARD_CAMERA_GATE_PIN);
    BOARD_OUTPUT(BOARD_LINE_SI_PIN);
    BOARD_OUTPUT(BOARD_LINE_CLK_PIN);
    /* The interlock input has a 4.7 k pull-up on the board (R3): stronger than
     * the internal one on a long cable, and an open loop reads high. */
    BOARD_SET(BOARD_LED_STATUS_PIN);
    spi_config(0);

    /* UART: normal or double speed, whichever is nearer the asked rate
     * (normal on a tie: it samples each bit 16 times, not 8).
     * 115200 -> U2X, UBRR 16 (+2.1 %); 1 Mbaud -> normal, UBRR 0 (exact). */
    uint32_t d1 = (BOARD_F_CPU / 16u + baud / 2u) / baud, d2 = (BOARD_F_CPU / 8u + baud / 2u) / baud;
    if (d1 < 1u)
        d1 = 1u;
    if (d2 < 1u)
        d2 = 1u;
    int32_t e1 = (int32_t)(BOARD_F_CPU / 16u / d1) - (int32_t)baud;
    int32_t e2 = (int32_t)(BOARD_F_CPU / 8u / d2) - (int32_t)baud;
    if (e1 < 0)
        e1 = -e1;
    if (e2 < 0)
        e2 = -e2;
    if (e1 <= e2) {
        UBRR0 = (uint16_t)(d1 - 1u);
        UCSR0A = 0;
    } else {
        UBRR0 = (uint16_t)(d2 - 1u);
        UCSR0A = _BV(U2X0);
    }
    UCSR0C = _BV(UCSZ01) | _BV(UCSZ00);
    UCSR0B = _BV(RXCIE0) | _BV(RXEN0) | _BV(TXEN0);

    /* Timer1: free running at F_CPU/8 (0.5 us), input capture on the VSYNC edge */
    TCCR1A = 0;
    TCCR1B = (uint8_t)(_BV(CS11) | (vsync_rising ? _BV(ICES1) : 0));
    TIFR1 = _BV(ICF1) | _BV(TOV1);
    TIMSK1 = _BV(ICIE1) | _BV(TOIE1);

    EICRA = _BV(ISC00);                      /* INT0 on any change of the interlock */
    EIFR = _BV(INTF0);
    EIMSK = _BV(INT0);

    ADMUX = _BV(REFS0);                      /* AVCC reference, ADC0 */
    ADCSRA = _BV(ADEN) | _BV(ADPS2);         /* F_CPU/16 = 1 MHz: 13 us a conversion */

    wdt_enable(WDTO_250MS);
    sei();
}

uint32_t hal_now(void)
{
    uint8_t sreg = SREG;
    cli();
    uint16_t lo = TCNT1, hi = t1_high;
    if ((TIFR1 & _BV(TOV1)) && lo < 0x8000u)
        hi++;
    SREG = sreg;
    return ((uint32_t)hi << 16) | lo;
}

int hal_uart_getc(void)
{
    if (rx_head == rx_tail)
        return -1;
    uint8_t b = rx_buf[rx_tail];
    rx_tail = (uint8_t)((rx_tail + 1u) & (RX_SIZE - 1u));
    return b;
}

uint8_t hal_uart_tx_free(void)
{
    return (uint8_t)(TX_SIZE - 1u - ((uint8_t)(tx_head - tx_tail) & (TX_SIZE - 1u)));
}

void hal_uart_write(const uint8_t *p, uint8_t n)
{
    uint8_t h = tx_head;
    for (uint8_t i = 0; i < n; i++) {
        tx_buf[h] = p[i];
        h = (uint8_t)((h + 1u) & (TX_SIZE - 1u));
    }
    tx_head = h;
    UCSR0B |= _BV(UDRIE0);
}

uint8_t hal_uart_rx_overflowed(void)
{
    uint8_t o = rx_ovf;
    rx_ovf = 0;
    return o;
}

uint8_t hal_vsync_pop(hal_capture *c)
{
    if (cap_head == cap_tail)
        return 0;
    volatile hal_capture *s = &caps[cap_tail];
    c->index = s->index;
    c->ticks = s->ticks;
    c->word = s->word;
    c->word_b = s->word_b;
    c->strobed = s->strobed;
    c->gate = s->gate;
    cap_tail = (uint8_t)((cap_tail + 1u) & (CAP_SIZE - 1u));
    return 1;
}

uint16_t hal_vsync_dropped(void)
{
    cli();
    uint16_t d = cap_dropped;
    sei();
    return d;
}

static void spi_byte(uint8_t b)
{
    SPDR = b;
    while (!(SPSR & _BV(SPIF)))
        ;
}

static void shift32(uint16_t a, uint16_t b)
{
    if (spi_xy2)       /* only the 595 path shifts; ctl never calls it in XY2 mode */
        return;
    spi_byte((uint8_t)(b >> 8));   /* the first byte ends up in the farthest 595 (channel B bits 15..8) */
    spi_byte((uint8_t)b);
    spi_byte((uint8_t)(a >> 8));
    spi_byte((uint8_t)a);          /* the nearest: channel A bits 7..0 */
}

void hal_galvo_arm(uint16_t a, uint16_t b)
{
    armed = 0;                     /* no strobe while the shift registers are half new */
    shift32(a, b);
    cli();
    armed_word = a;
    armed_word_b = b;
    armed = 1;
    sei();
}

void hal_galvo_disarm(void) { armed = 0; }

void hal_scan_begin(uint16_t a, uint16_t b, uint8_t arm)
{
    armed = 0;
    if (arm)
        shift32(a, b);
    cli();                         /* the capture ISR sees both or neither */
    if (arm) {
        armed_word = a;
        armed_word_b = b;
        armed = 1;
    }
    BOARD_SET(BOARD_CAMERA_GATE_PIN);
    gate = 1;
    sei();
}

void hal_scan_end(void)
{
    cli();
    armed = 0;
    BOARD_CLR(BOARD_CAMERA_GATE_PIN);
    gate = 0;
    sei();
}

void hal_galvo_set_now(uint16_t a, uint16_t b)
{
    armed = 0;
    shift32(a, b);
    cli();
    BOARD_SET(BOARD_GALVO_LATCH_PIN);
    BOARD_CLR(BOARD_GALVO_LATCH_PIN);
    out_word = a;
    out_word_b = b;
    sei();
}

void hal_output_select(uint8_t xy2)
{
    if (xy2)
        BOARD_SET(BOARD_XY2_EN_PIN);
    else
        BOARD_CLR(BOARD_XY2_EN_PIN);
    spi_config(xy2);
}

/* One toggle-register write per half bit, 4 cycles apart: 8 cycles = 0.5 us
 * a bit = 2 MHz, exactly, whatever the compiler does around it. */
#define XY2_HALF "out %[pin], r24\n\tld r24, X+\n\tnop\n\t"
#define XY2_HALF5 XY2_HALF XY2_HALF XY2_HALF XY2_HALF XY2_HALF
#define XY2_HALF40 XY2_HALF5 XY2_HALF5 XY2_HALF5 XY2_HALF5 XY2_HALF5 XY2_HALF5 XY2_HALF5 XY2_HALF5

void hal_xy2_send(uint32_t f)
{
    /* XY2-100: 20 bits, MSB first; the clock rises with each new data bit and
     * the receiver samples on the falling edge; SYNC is high for bits 1..19
     * and low for bit 20, then high again. Writing 1s to PINB toggles only
     * those PORTB bits, so an ISR changing another PORTB bit (INT0 cutting
     * the laser) can never be undone by this sequence. */
    const uint8_t sck = (uint8_t)(1u << BOARD_SPI_SCK_PIN_BIT), mosi = (uint8_t)(1u << BOARD_SPI_MOSI_PIN_BIT),
                  sync = (uint8_t)(1u << BOARD_XY2_SYNC_PIN_BIT);
    uint8_t tg[42];
    uint8_t s = PORTB & (uint8_t)(sck | mosi | sync);
    for (uint8_t k = 0; k < 40; k++) {
        uint8_t bit = (uint8_t)(k >> 1);
        uint8_t d = (uint8_t)(((f >> (19 - bit)) & 1u) ? mosi : 0);
        if (bit < 19)
            d |= sync;
        if (!(k & 1))
            d |= sck;
        tg[k] = s ^ d;
        s = d;
    }
    tg[40] = s ^ sync;   /* after bit 20: SYNC high, clock low, data low */
    tg[41] = 0;
    const uint8_t *p = tg;
    uint8_t sreg = SREG;
    cli();
    __asm__ __volatile__("ld r24, X+\n\t" XY2_HALF40 XY2_HALF
                         : "+x"(p)
                         : [pin] "I"(_SFR_IO_ADDR(PINB))
                         : "r24", "memory");
    SREG = sreg;
}

void hal_laser(uint8_t on)
{
    if (on && BOARD_READ(BOARD_INTERLOCK_PIN))
        on = 0;                    /* never on with the loop open */
    if (on)
        BOARD_SET(BOARD_LASER_EN_PIN);
    else
        BOARD_CLR(BOARD_LASER_EN_PIN);
}

uint8_t hal_interlock_closed(void) { return !BOARD_READ(BOARD_INTERLOCK_PIN); }

uint8_t hal_interlock_tripped(void)
{
    uint8_t t = interlock_trip;
    interlock_trip = 0;
    return t;
}

void hal_led_fault(uint8_t on)
{
    if (on)
        BOARD_SET(BOARD_LED_FAULT_PIN);
    else
        BOARD_CLR(BOARD_LED_FAULT_PIN);
}

void hal_eeprom_read(uint16_t addr, uint8_t *p, uint8_t n)
{
    eeprom_read_block(p, (const void *)(uintptr_t)addr, n);
}

void hal_eeprom_write(uint16_t addr, const uint8_t *p, uint8_t n)
{
    eeprom_update_block(p, (void *)(uintptr_t)addr, n);
}

void hal_line_si(uint8_t v)
{
    if (v)
        BOARD_SET(BOARD_LINE_SI_PIN);
    else
        BOARD_CLR(BOARD_LINE_SI_PIN);
}

void hal_line_clk(uint8_t v)
{
    if (v)
        BOARD_SET(BOARD_LINE_CLK_PIN);
    else
        BOARD_CLR(BOARD_LINE_CLK_PIN);
}

uint16_t hal_line_adc(void)
{
    ADCSRA |= _BV(ADSC);
    while (ADCSRA & _BV(ADSC))
        ;
    return ADC;
}
