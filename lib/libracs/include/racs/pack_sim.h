/*
 * racs/pack_sim.h - the packing simulation harness of thesis sections 4.3.4
 * and 4.4: random items, an on-line fill of a bin or crucible with the
 * packer of racs/pack.h, and the measures of Table 4-4.
 *
 * Items (deterministic from the caller's 64-bit generator state):
 *   2-D random non-convex polygons and random rectangles, characteristic
 *   sizes 19-76 mm, as bottom/top profiles (1 row); 3-D random convex
 *   polyhedral nuggets as bottom/top matrices, masses drawn from the
 *   appendix H distribution (silicon 2.33 g/cm^3), at most 76 mm across.
 *
 * Measures (Table 4-4):
 *   density_pct  = item area (volume) / (container area x fill height) x 100,
 *                  the fill height being the mean final surface level
 *                  (density_max_pct uses the highest surface point instead);
 *   sigma_dh     = standard deviation of the surface heights about the mean
 *                  level, in dh units (= cell_mm), pooled over the surface
 *                  after every placement (the Figure 4-15 histograms);
 *   perf_index   = sigma_dh / (density_pct * packed / presented).
 *
 * Memory: racs_pack_sim_create allocates the packer and all buffers; steps
 * allocate nothing.
 */
#ifndef RACS_PACK_SIM_H
#define RACS_PACK_SIM_H

#include "racs/common.h"
#include "racs/pack.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum racs_pack_shape {
    RACS_PACK_SHAPE_POLYGON = 0,
    RACS_PACK_SHAPE_RECTANGLE = 1,
    RACS_PACK_SHAPE_NUGGET = 2
} racs_pack_shape;

#define RACS_PACK_SIM_SILICON_G_PER_CM3 2.33

/* A uniform double in [0, 1) from a splitmix64 state (advanced). */
RACS_API double racs_pack_sim_uniform(uint64_t *state);

/* 2-D polygon / rectangle: writes w columns (w <= cap) of bottom/top/mask;
 * area_mm2 = the true shape area. RACS_ESIZE when cap is too small. */
RACS_API int racs_pack_sim_polygon(uint64_t *state, double size_min_mm, double size_max_mm, double cell_mm,
                                   int cap, float *bottom, float *top, uint8_t *mask, int *w,
                                   double *area_mm2);
RACS_API int racs_pack_sim_rectangle(uint64_t *state, double size_min_mm, double size_max_mm, double cell_mm,
                                     int cap, float *bottom, float *top, uint8_t *mask, int *w,
                                     double *area_mm2);
/* 3-D nugget: a w x h matrix (stride = w, w, h <= cap). */
RACS_API int racs_pack_sim_nugget(uint64_t *state, double size_max_mm, double cell_mm, int cap, float *bottom,
                                  float *top, uint8_t *mask, int *w, int *h, double *volume_mm3,
                                  double *mass_g);

typedef struct racs_pack_sim racs_pack_sim;

/* A simulated fill. pack: the packer settings (cost, dh, rotations, ...);
 * width, height, item_max and the lid are set by the simulation: a 2-D bin
 * bin_width_mm wide (shapes POLYGON/RECTANGLE) or a flat-bottomed cylinder of
 * that diameter (NUGGET); no item top may rise above bin_height_mm unless
 * pack->crown_rim_mm is set. Presenting stops once the lowest sector is
 * within one largest item of the lid, after max_items, or after 25
 * rejections in a row. */
RACS_API int racs_pack_sim_create(const racs_pack_config *pack, int shapes, uint64_t seed, double bin_width_mm,
                                  double bin_height_mm, int max_items, racs_pack_sim **out);
#if !defined(RACS_BUILDING_LIBRARY)
#  define racs_pack_sim_create(pack, shapes, seed, w, h, n, out)                          \
    RACS_ABI_CALL_(RACS_ABI_PACK_CONFIG, racs_pack_config,                                \
                   (racs_pack_sim_create)((pack), (shapes), (seed), (w), (h), (n), (out)))
#endif
RACS_API void racs_pack_sim_destroy(racs_pack_sim *sim);

/* Draws the next item: RACS_OK, or RACS_ESTATE once the fill is done. */
RACS_API int racs_pack_sim_next(racs_pack_sim *sim);
/* Places (and commits) the drawn item: RACS_OK, RACS_ENOTFOUND (rejected:
 * the item then goes to bulk fill, a lowest-fit drop without dh that adds
 * to the container's material but not to "packed"), RACS_ESTATE when no
 * item is drawn. */
RACS_API int racs_pack_sim_place(racs_pack_sim *sim);
/* Rejected items: on = 1 (the default) sends them to bulk fill as above;
 * on = 0 leaves them out of the container (the other reading of "assumed
 * to be placed into the bulk centre of the fill": outside what is measured).
 * RACS_EINVAL for a NULL handle or on not 0/1. */
RACS_API int racs_pack_sim_set_bulk_fill(racs_pack_sim *sim, int on);
/* next + place; RACS_ESTATE when done. */
RACS_API int racs_pack_sim_step(racs_pack_sim *sim);
/* Steps until done; returns the number of items presented. */
RACS_API long racs_pack_sim_run(racs_pack_sim *sim);

/* Measures by name: presented, packed, density_pct, density_max_pct,
 * fill_height_mm, sigma_dh (surface heights about the mean level, pooled
 * after every placement), perf_index (sigma_dh / (density x packed /
 * presented)), sigma_item_dh and sigma_bottom_dh (each packed item's centre
 * of mass, or lowest point, about the mean level before it: the other
 * readings of the thesis' stability parameter), sigma_centre_dh,
 * sigma_inner_dh, sigma_final_dh (the surface reading restricted to the
 * bin's centre cell, to the cells at least one largest item from the wall,
 * or to the last surface alone), item_volume, rejected_dh, bulk_filled,
 * done. */
RACS_API int racs_pack_sim_stat(const racs_pack_sim *sim, const char *name, double *value);
/* Height-deviation histogram in dh units: counts[i] for deviation round(d) =
 * i - n/2 (ends hold the tails). */
RACS_API int racs_pack_sim_histogram(const racs_pack_sim *sim, int32_t *counts, int n);
/* The packer (borrowed; valid until destroy) and a copy of the drawn item
 * into cap x cap buffers (row stride cap). */
RACS_API racs_pack *racs_pack_sim_packer(racs_pack_sim *sim);
RACS_API int racs_pack_sim_item(const racs_pack_sim *sim, float *bottom, float *top, uint8_t *mask, int cap,
                                int *w, int *h);

#ifdef __cplusplus
}
#endif
#endif /* RACS_PACK_SIM_H */
