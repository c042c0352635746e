/* Link decoder (the same src/link.c the ATmega328P runs): any byte stream is
 * decoded without a crash, every accepted frame is well formed, and a frame
 * the encoder built from the fuzzer's bytes always decodes back to itself,
 * even right after arbitrary garbage. */
#include "racs/link.h"

#include "fuzz_input.h"

#include <stdlib.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    racs_link_decoder d;
    racs_link_decoder_init(&d);
    size_t used = 0;
    while (used < size) {
        size_t c = 0;
        int rc = racs_link_decoder_feed(&d, data + used, size - used, &c);
        if (c == 0) abort();
        used += c;
        if (rc == RACS_OK) {
            int len = racs_link_decoder_len(&d);
            if (len < 0 || len > RACS_LINK_MAX_PAYLOAD) abort();
            int want = racs_link_payload_len(racs_link_decoder_type(&d));
            if (want >= 0 && want != len) {
                /* the codec does not check per-type lengths (the handler does): fine */
            }
        } else if (rc != RACS_EAGAIN && rc != RACS_ECRC && rc != RACS_EFORMAT) {
            abort();
        }
    }
    /* Round trip: the first bytes choose a frame; it must decode after a 0x00
     * (the garbage above may have left the decoder mid-frame). */
    fuzz_input in = {data, size};
    int type = (int)fuzz_u8(&in), seq = (int)fuzz_u8(&in);
    size_t len = in.n > RACS_LINK_MAX_PAYLOAD ? RACS_LINK_MAX_PAYLOAD : in.n;
    uint8_t frame[RACS_LINK_MAX_FRAME];
    size_t flen = 0;
    if (racs_link_encode(type, seq, in.p, len, frame, sizeof frame, &flen) != RACS_OK) abort();
    if (racs_link_decoder_push(&d, 0x00) == RACS_OK) { /* a stray frame may complete here */ }
    int rc = RACS_EAGAIN;
    for (size_t i = 0; i < flen; i++) {
        rc = racs_link_decoder_push(&d, frame[i]);
        if (i + 1 < flen && rc != RACS_EAGAIN) abort();
    }
    if (rc != RACS_OK || racs_link_decoder_type(&d) != type || racs_link_decoder_seq(&d) != seq ||
        racs_link_decoder_len(&d) != (int)len ||
        (len && memcmp(racs_link_decoder_payload(&d), in.p, len) != 0))
        abort();
    return 0;
}
