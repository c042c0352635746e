/*
 * Scanner-controller firmware entry point.
 *
 * Until the full firmware lands (see the firmware issue) this does the one
 * thing that must hold from the first power-up: the laser-enable output is
 * driven low (laser off) before anything else runs, and the watchdog is
 * cleared from a possible reset so the board does not reset-loop.
 */
#include <avr/io.h>
#include <avr/wdt.h>

#include "racs/common.h"

int main(void)
{
    MCUSR = 0;
    wdt_disable();
    DDRD |= (1 << DDD7);   /* laser enable, active high */
    PORTD &= (uint8_t)~(1 << PORTD7);
    for (;;) {
    }
}
