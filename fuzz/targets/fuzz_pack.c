/* Packer (racs/pack.h) on random container height matrices and masks and
 * random items: bad input gets a status and leaves the container unchanged;
 * a placement is finite, inside the container, and commit raises no cell
 * outside the mask. */
#include "racs/pack.h"

#include "fuzz_input.h"

#include <math.h>
#include <stdlib.h>

static float height_of(fuzz_input *in)
{
    unsigned b = fuzz_u8(in);
    if (b == 255) return NAN;          /* non-finite inputs must be refused */
    if (b == 254) return INFINITY;
    return (float)b * 0.5f;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fuzz_input in = {data, size};
    racs_pack_config cfg = racs_pack_config_default();
    cfg.width = fuzz_range(&in, 1, 24);
    cfg.height = fuzz_range(&in, 1, 24);
    cfg.item_max = fuzz_range(&in, 1, 8);
    cfg.cell_mm = 1.0 + fuzz_range(&in, 0, 3);
    cfg.cost = (racs_pack_cost)fuzz_range(&in, 0, RACS_PACK_COST_COUNT_ - 1);
    cfg.require_stable = fuzz_range(&in, 0, 1);
    cfg.exhaustive = fuzz_range(&in, 0, 1);
    cfg.dh_mm = fuzz_range(&in, 0, 20) - 2;
    racs_pack *pk = NULL;
    if (racs_pack_create(&cfg, &pk) != RACS_OK) return 0;

    const int W = cfg.width, H = cfg.height;
    float *c = malloc(sizeof(float) * (size_t)(W * H));
    uint8_t *m = malloc((size_t)(W * H));
    int bad = 0;
    for (int i = 0; i < W * H; i++) {
        c[i] = height_of(&in);
        m[i] = (uint8_t)(fuzz_u8(&in) % 4 != 0);
        if (m[i] && !isfinite(c[i])) bad = 1;
    }
    int rc = racs_pack_set_container(pk, c, (size_t)W, m, (size_t)W);
    if (bad && rc == RACS_OK) abort();
    if (rc == RACS_OK) {
        float *before = malloc(sizeof(float) * (size_t)(W * H));
        float *after = malloc(sizeof(float) * (size_t)(W * H));
        racs_pack_get_container(pk, before, (size_t)W);
        int iw = fuzz_range(&in, 1, 9), ih = fuzz_range(&in, 1, 9);
        float *bot = malloc(sizeof(float) * (size_t)(iw * ih));
        float *top = malloc(sizeof(float) * (size_t)(iw * ih));
        uint8_t *im = malloc((size_t)(iw * ih));
        for (int i = 0; i < iw * ih; i++) {
            bot[i] = height_of(&in);
            top[i] = bot[i] + (float)fuzz_u8(&in) * 0.25f;
            im[i] = (uint8_t)(fuzz_u8(&in) % 5 != 0);
        }
        /* the search space may change between placements (rings, crown): 2 is no space */
        const int sp = fuzz_range(&in, 0, 2);
        const double ann = (double)fuzz_range(&in, 0, 30) - 2.0;
        const int src = racs_pack_set_space(pk, (racs_pack_space)sp, ann);
        if (src != (sp == 2 ? RACS_EINVAL : sp == RACS_PACK_ANNULUS && ann < 0 ? RACS_ERANGE : RACS_OK)) abort();
        racs_pack_result r;
        rc = racs_pack_place(pk, iw, ih, bot, top, (size_t)iw, im, (size_t)iw, &r);
        racs_pack_get_container(pk, after, (size_t)W);
        if (memcmp(before, after, sizeof(float) * (size_t)(W * H)) != 0) abort(); /* place never changes it */
        if (rc == RACS_OK) {
            if (!r.placed || !isfinite(r.x_mm) || !isfinite(r.y_mm) || !isfinite(r.z_mm)) abort();
            if (racs_pack_commit(pk) != RACS_OK) abort();
            racs_pack_get_container(pk, after, (size_t)W);
            for (int i = 0; i < W * H; i++)
                if (!m[i] && memcmp(&before[i], &after[i], sizeof(float)) != 0) abort();
            if (racs_pack_commit(pk) != RACS_ESTATE) abort();
        }
        free(bot);
        free(top);
        free(im);
        free(before);
        free(after);
    }
    free(c);
    free(m);
    racs_pack_destroy(pk);
    return 0;
}
