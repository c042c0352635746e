/*
 * line.h - TSL1401-type 128-pixel linear sensor: clock out one line through
 * the HAL (SI, CLK, ADC0) and find the laser stripe on it with libracs'
 * fixed-point detector (racs/peak_fixed.h) - the same source the host runs.
 */
#ifndef RACS_FW_LINE_H
#define RACS_FW_LINE_H
#include <stdint.h>

#define LINE_PIXELS 128

typedef struct line_result {
    int32_t pos_q6;   /* 1/64 px, -1 when no stripe */
    uint16_t peak;
    int8_t status;    /* racs_status of the detector, or 1 when nothing was found */
} line_result;

/* Read one line: SI pulse with the first clock, then one conversion per
 * pixel on each following clock (129 clocks in all, as the datasheet asks). */
void line_read(uint16_t px[LINE_PIXELS]);
/* The one place the detector is called. */
void line_detect(const uint16_t px[LINE_PIXELS], uint16_t threshold, line_result *r);

#endif
