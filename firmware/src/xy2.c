/* xy2.c - XY2-100 frame encoding; the wire timing is in hal_avr.c. */
#include "xy2.h"

uint32_t xy2_frame(uint16_t word)
{
    /* bits 19..17 = 0 0 1 (control), 16..1 = data MSB first, 0 = parity */
    uint32_t f = (1ul << 17) | ((uint32_t)word << 1);
    uint8_t ones = 1;                         /* the control bit '1' */
    for (uint16_t w = word; w; w &= (uint16_t)(w - 1))
        ones++;
    return f | (ones & 1u);                   /* even parity over all 20 bits */
}
