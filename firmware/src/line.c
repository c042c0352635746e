#include "line.h"
#include "hal.h"
#include "racs/peak_fixed.h"

void line_read(uint16_t px[LINE_PIXELS])
{
    /* SI high across the first rising CLK edge starts the readout (and the next integration). */
    hal_line_si(1);
    hal_line_clk(1);
    hal_line_si(0);
    for (uint8_t i = 0; i < LINE_PIXELS; i++) {
        px[i] = hal_line_adc();   /* pixel i is on AO after the rising edge */
        hal_line_clk(0);
        hal_line_clk(1);
    }
    hal_line_clk(0);              /* the 129th edge above ended the readout */
}

void line_detect(const uint16_t px[LINE_PIXELS], uint16_t threshold, line_result *r)
{
    racs_peakfx_config cfg = racs_peakfx_config_default();
    cfg.threshold = threshold;
    cfg.saturation = 1023;
    racs_peakfx_result pr;
    int rc = racs_peakfx_find(px, LINE_PIXELS, &cfg, &pr);
    if (rc != 0) {
        r->pos_q6 = -1;
        r->peak = 0;
        r->status = (int8_t)rc;
        return;
    }
    r->pos_q6 = pr.pos_q6;
    r->peak = pr.peak;
    r->status = (pr.flags & RACS_PEAK_FLAG_NONE) ? 1 : 0;
}
