/* Private: a small zlib (RFC 1950/1951) decoder and stored-block encoder for
 * the PNG reader and writer, so that libracs needs no zlib. */
#ifndef RACS_ZINFLATE_H
#define RACS_ZINFLATE_H

#include <stddef.h>
#include <stdint.h>

uint32_t racs_z_crc32(uint32_t crc, const uint8_t *p, size_t n);
uint32_t racs_z_adler32(uint32_t a, const uint8_t *p, size_t n);

/* Decode a zlib stream into out (capacity outcap). Returns the number of
 * bytes produced, or -1 for a malformed stream / bad checksum / overflow. */
long racs_z_inflate(const uint8_t *in, size_t inlen, uint8_t *out, size_t outcap);

#endif
