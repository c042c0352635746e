// sphere_pour.h - the engine's validation: equal spheres poured into a
// cylinder settle to a packing fraction between random loose and random
// close packing (0.55-0.64 with friction, ~0.64 without), measured away from
// the wall and the free surface. Same engine settings as the charge.
#pragma once
#include "rigs/simulated/engine_params.h"

#include <cstdint>

namespace racs {
namespace sim {

struct SpherePourConfig {
    int spheres = 1200;
    double diameter_mm = 10;
    double cylinder_radius_mm = 60;
    double friction = 0.5;            // per pair (sphere-sphere and sphere-wall)
    double restitution = 0.0;
    double drop_height_mm = 20;       // above the current top, layer by layer
    double settle_s = 2;              // after the last batch: at most this long, until all are still
    uint64_t seed = 1;
    EngineParams engine;              // the charge's settings unless a study changes them
};

struct SpherePourResult {
    double packing_fraction = 0;      // inside r < R - 2d, 2d above the floor to 2d below the top of the pile
    double top_mm = 0;                // the pile's mean top (highest sphere tops over the inner disc)
    double sim_s = 0;                 // simulated seconds
    int asleep = 0;                   // spheres asleep at the end
    double speed_max_mm_s = 0, speed_median_mm_s = 0;   // of the spheres at the end
    double overlap_pct = 0;           // mean overlap of touching pairs, % of d (the solver's penetration)
    uint64_t digest = 0;              // of every sphere's final position, bit for bit (determinism)
};

SpherePourResult pour_spheres(const SpherePourConfig &c);

}  // namespace sim
}  // namespace racs
