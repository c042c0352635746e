/* The link codec: round trips, CRC and COBS errors, resync after garbage. */
#include "racs_test.h"
#include "racs/link.h"

#include <string.h>

/* Feed a whole buffer; return the status of the last frame-ending byte. */
static int feed_all(racs_link_decoder *d, const uint8_t *b, size_t n, int *frames)
{
    int last = RACS_EAGAIN;
    *frames = 0;
    for (size_t i = 0; i < n; i++) {
        int rc = racs_link_decoder_push(d, b[i]);
        if (rc == RACS_OK)
            (*frames)++;
        if (rc != RACS_EAGAIN)
            last = rc;
    }
    return last;
}

START_TEST(test_round_trip_all_lengths_and_zeros)
{
    racs_link_decoder d;
    racs_link_decoder_init(&d);
    uint8_t pl[RACS_LINK_MAX_PAYLOAD], out[RACS_LINK_MAX_FRAME];
    for (size_t len = 0; len <= RACS_LINK_MAX_PAYLOAD; len++) {
        for (size_t i = 0; i < len; i++)
            pl[i] = (uint8_t)((i * 37 + len) % 3 == 0 ? 0 : i * 11 + 1); /* plenty of zeros */
        size_t n = 0;
        ck_assert_int_eq(racs_link_encode(0x90, (int)len, pl, len, out, sizeof out, &n), RACS_OK);
        ck_assert_uint_eq(n, len + 6);
        for (size_t i = 0; i + 1 < n; i++)
            ck_assert_uint_ne(out[i], 0);           /* COBS: no zero inside the frame */
        ck_assert_uint_eq(out[n - 1], 0);
        int frames;
        ck_assert_int_eq(feed_all(&d, out, n, &frames), RACS_OK);
        ck_assert_int_eq(frames, 1);
        ck_assert_int_eq(racs_link_decoder_type(&d), 0x90);
        ck_assert_int_eq(racs_link_decoder_seq(&d), (int)len);
        ck_assert_int_eq(racs_link_decoder_len(&d), (int)len);
        ck_assert(len == 0 || memcmp(racs_link_decoder_payload(&d), pl, len) == 0);
    }
    ck_assert_int_eq(racs_link_decoder_count(&d, 0), RACS_LINK_MAX_PAYLOAD + 1);
}
END_TEST

START_TEST(test_crc_known_value)
{
    /* CRC-16/CCITT-FALSE check value of "123456789" */
    ck_assert_uint_eq(racs_link_crc16((const uint8_t *)"123456789", 9, 0xFFFF), 0x29B1);
}
END_TEST

START_TEST(test_every_single_bit_flip_is_caught)
{
    uint8_t pl[12] = {1, 2, 3, 0, 5, 6, 7, 8, 0, 0, 11, 12}, out[RACS_LINK_MAX_FRAME], bad[RACS_LINK_MAX_FRAME];
    size_t n;
    ck_assert_int_eq(racs_link_encode(0x90, 7, pl, sizeof pl, out, sizeof out, &n), RACS_OK);
    for (size_t i = 0; i + 1 < n; i++)
        for (int b = 0; b < 8; b++) {
            memcpy(bad, out, n);
            bad[i] ^= (uint8_t)(1 << b);
            racs_link_decoder d;
            racs_link_decoder_init(&d);
            int frames;
            int rc = feed_all(&d, bad, n, &frames);
            ck_assert_int_eq(frames, 0);
            ck_assert(rc == RACS_ECRC || rc == RACS_EFORMAT);
            /* and the decoder is in sync for the next good frame */
            ck_assert_int_eq(feed_all(&d, out, n, &frames), RACS_OK);
            ck_assert_int_eq(frames, 1);
        }
}
END_TEST

START_TEST(test_resync_after_garbage)
{
    uint8_t stream[400], out[RACS_LINK_MAX_FRAME];
    size_t pos = 0, n;
    unsigned x = 12345;
    for (int k = 0; k < 5; k++) {
        for (int g = 0; g < 50; g++) {           /* random garbage, zeros included */
            x = x * 1103515245u + 12345u;
            stream[pos++] = (uint8_t)(x >> 16);
        }
        stream[pos++] = 0;                       /* a sender flushes with one 0x00 */
        uint8_t pl[2] = {(uint8_t)k, 0};
        ck_assert_int_eq(racs_link_encode(RACS_LINK_SET_POSITION, k, pl, 2, out, sizeof out, &n), RACS_OK);
        memcpy(stream + pos, out, n);
        pos += n;
    }
    racs_link_decoder d;
    racs_link_decoder_init(&d);
    int seen = 0;
    for (size_t i = 0; i < pos; i++)
        if (racs_link_decoder_push(&d, stream[i]) == RACS_OK && racs_link_decoder_type(&d) == RACS_LINK_SET_POSITION) {
            ck_assert_int_eq(racs_link_decoder_seq(&d), seen);
            ck_assert_int_eq(racs_link_decoder_payload(&d)[0], seen);
            seen++;
        }
    ck_assert_int_eq(seen, 5);
}
END_TEST

START_TEST(test_too_long_is_discarded_until_delimiter)
{
    racs_link_decoder d;
    racs_link_decoder_init(&d);
    int rc = RACS_EAGAIN;
    for (int i = 0; i < 100 && rc == RACS_EAGAIN; i++)
        rc = racs_link_decoder_push(&d, 0x55);
    ck_assert_int_eq(rc, RACS_EFORMAT);
    for (int i = 0; i < 100; i++)
        ck_assert_int_eq(racs_link_decoder_push(&d, 0x55), RACS_EAGAIN);
    ck_assert_int_eq(racs_link_decoder_push(&d, 0), RACS_EAGAIN);
    uint8_t out[RACS_LINK_MAX_FRAME];
    size_t n, used;
    ck_assert_int_eq(racs_link_encode(RACS_LINK_PING, 3, NULL, 0, out, sizeof out, &n), RACS_OK);
    ck_assert_int_eq(racs_link_decoder_feed(&d, out, n, &used), RACS_OK);
    ck_assert_uint_eq(used, n);
    ck_assert_int_eq(racs_link_decoder_count(&d, 2), 1);
    /* too short: a code byte and one data byte */
    uint8_t shortf[3] = {2, 9, 0};
    ck_assert_int_eq(racs_link_decoder_feed(&d, shortf, 3, &used), RACS_EFORMAT);
}
END_TEST

START_TEST(test_bad_arguments)
{
    uint8_t out[RACS_LINK_MAX_FRAME], pl[40] = {0};
    size_t n = 99;
    ck_assert_int_eq(racs_link_encode(1, 0, pl, 33, out, sizeof out, &n), RACS_EINVAL);
    ck_assert_int_eq(racs_link_encode(256, 0, NULL, 0, out, sizeof out, &n), RACS_EINVAL);
    ck_assert_int_eq(racs_link_encode(1, 0, NULL, 0, NULL, 10, &n), RACS_EINVAL);
    ck_assert_int_eq(racs_link_encode(1, 0, pl, 4, out, 9, &n), RACS_ENOSPACE);
    ck_assert_uint_eq(n, 99);
    ck_assert_int_eq(racs_link_decoder_push(NULL, 1), RACS_EINVAL);
    racs_link_decoder *h = NULL;
    ck_assert_int_eq(racs_link_decoder_create(&h), RACS_OK);
    ck_assert_int_eq(racs_link_decoder_count(h, 3), RACS_EINVAL);
    racs_link_decoder_destroy(h);
    racs_link_decoder_destroy(NULL);
    ck_assert_int_eq(racs_link_payload_len(RACS_LINK_FRAME), 15);
    ck_assert_int_eq(racs_link_payload_len(0x55), -1);
}
END_TEST

int main(void)
{
    Suite *s = suite_create("link");
    TCase *tc = tcase_create("core");
    tcase_add_test(tc, test_round_trip_all_lengths_and_zeros);
    tcase_add_test(tc, test_crc_known_value);
    tcase_add_test(tc, test_every_single_bit_flip_is_caught);
    tcase_add_test(tc, test_resync_after_garbage);
    tcase_add_test(tc, test_too_long_is_discarded_until_delimiter);
    tcase_add_test(tc, test_bad_arguments);
    suite_add_tcase(s, tc);
    return racs_test_run(s);
}
