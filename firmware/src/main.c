/*
 * Scanner-controller firmware (ATmega328P, 16 MHz).
 *
 * GRBL-like structure: board.h is the pin map, hal_avr.c the only file that
 * touches registers, ISRs capture and flag, and this loop does the work
 * through ctl_poll (ctl.c, unit-tested on the host). Between polls the core
 * sleeps until an interrupt or the next thing ctl_poll does on time
 * (ctl_idle_ticks, hal_idle): the VSYNC timestamps are input captures, taken
 * by the timer hardware whether the core sleeps or not. The laser-enable pin
 * is already low from .init3 (hal_avr.c) before main runs.
 */
#include "ctl.h"
#include "hal.h"
#include "settings.h"

#include <avr/io.h>


static ctl g_ctl;   /* static storage: sizes are known at link time (make size) */

int main(void)
{
    uint8_t wd = hal_reset_was_watchdog();
    uint8_t ok = settings_load(&g_ctl.set);
    hal_init(g_ctl.set.baud, g_ctl.set.vsync_rising);
    ctl_init(&g_ctl, ok, wd);
    for (;;) {
        ctl_poll(&g_ctl);
        uint32_t now = hal_now();
        hal_idle(now, ctl_idle_ticks(&g_ctl, now));
    }
}
