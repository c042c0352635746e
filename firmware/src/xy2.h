/* xy2.h - XY2-100 frame encoding (20 bits: 0 0 1, 16 data bits MSB first, even parity). */
#ifndef RACS_FW_XY2_H
#define RACS_FW_XY2_H
#include <stdint.h>

/* The 20-bit frame for a 16-bit position, bit 19 first on the wire. The last
 * bit makes the number of ones in all 20 bits even. */
uint32_t xy2_frame(uint16_t word);

#endif
