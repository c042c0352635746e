// engine_params.h - how the simulated world runs Bullet (one place, so that
// the validation pours and the charge use the same engine settings).
//
// Units inside the engine: centimetres, kilograms, seconds (gravity 981
// cm/s^2): nuggets are 1-8 units across, where Bullet's fixed tolerances
// (contact breaking 0.02, the shapes' margins) are small against the bodies.
// The defaults are the measured choice (docs/demo.md, "Validation"); the
// fields exist so that bench-physics can measure the alternatives.
#pragma once
#include <string>

class btDiscreteDynamicsWorld;
class btRigidBody;

namespace racs {
namespace sim {

constexpr double kEngineUnitsPerMm = 0.1;

struct EngineParams {
    // Fixed step 1/480 s: the solver's residual (gravity's velocity in one
    // step, g dt = 20 mm/s) and the penetration it leaves scale with dt; at
    // 1/240 s a frictional sphere pile kept creeping denser (docs/demo.md).
    double step_s = 1.0 / 480;
    int iterations = 20;                  // sequential-impulse sweeps per step
    // Penetration recovery: Bullet pushes shallow penetrations apart through
    // the velocity (Baumgarte, erp), which feeds energy into resting
    // contacts; split impulse corrects them in a separate pseudo-velocity
    // (erp2) that leaves no momentum behind. Bullet uses the split only for
    // penetrations deeper than its threshold (0.04 engine units by default).
    bool split_impulse = true;
    double split_threshold_mm = -0.4;     // split below this signed distance (negative: penetration)
    double erp = 0.2, erp2 = 0.8, cfm = 0;
    // Bullet's default friction is one direction per contact (along the
    // sliding velocity, or an arbitrary one at rest): a resting contact is
    // frictionless across it. Two directions give the full friction cone
    // (its square approximation).
    bool two_friction_dirs = true;
    // By default the first direction follows the sliding velocity, which
    // turns from step to step, while the warm start reapplies last step's
    // friction impulse along the new direction: energy into every resting
    // contact (a pile that boils). Fixed, cached directions keep the warm
    // start consistent.
    bool fixed_friction_dirs = true;
    bool warmstart = true;
    double margin_mm = 0.1;               // convex hulls' and the crucible's collision margin
    // Rolling resistance: Bullet's bodies roll without loss on a point
    // contact, so a rounded hull in the crucible's bowl (or a sphere on a
    // floor) would rock for ever and never sleep. Rolling and spinning
    // friction (torque per normal force, in units of the contact's lever) and
    // light damping stand for the losses of angular chunks (an assumption,
    // docs/demo.md).
    double rolling_friction = 0.05, spinning_friction = 0.05;
    double linear_damping = 0.05, angular_damping = 0.3;
    // The live window's depth: asleep bodies buried this far below the top
    // surface (or outside the window) become static until a window reaches them.
    double live_depth_mm = 100;
    // A placement's live window: the bodies within this distance of the placed
    // nugget's outline (the nugget is released a hair above its contact, so
    // only its neighbours can move).
    double place_window_mm = 20;
    // A pour's batch lands on the settled charge made static (only the batch
    // is simulated); false: on the bodies within 60 mm of the pour region.
    bool pour_on_static = true;
    // A pour whose batch lands on a live top layer (bulk_fill's live_mm > 0):
    // true ends the settle when the batch's own nuggets rest, and then puts the
    // layer under them to sleep as it is; false waits until every live body
    // rests. A top layer of ~1 000 bodies jostled by the impacts takes far
    // longer to fall below the sleep thresholds everywhere than the batch
    // takes to land (docs/demo.md). The default keeps the whole-world rest.
    bool settle_on_batch = false;
    // Bodies that lie this far below the top surface everywhere over them
    // leave the engine (their shape and pose stay for the surface, density
    // and renders): nothing that lands on the charge reaches them, and every
    // body in the world costs the engine a little at each step (its island
    // bookkeeping), which for a 36" charge of ~20 000 bodies outweighs the
    // batch being settled. 0 (the default): they stay; the 36" charge uses
    // 150 with update_all_aabbs off (docs/demo.md). Never less than
    // live_depth_mm + the largest nugget + 10 mm (186 mm with the defaults):
    // a thawed body must not rest on a retired one.
    double retire_depth_mm = 0;
    // Frozen bodies farther than this from every live body and from the
    // live window (in plan, mm) leave the engine while they are that far
    // (parked), and come back when a settle's bodies or a window get
    // nearer; the settle checks every 50 ms of simulated time, so no moving
    // body reaches a parked one. Bullet walks every body in the world at
    // every step (activation, islands, kinematic state, boxes), so in a
    // 36" charge a placement's settle of a few bodies paid for ~5 000 frozen
    // ones. 0 (the default): all stay (docs/demo.md: 100 made 36" pours 18 %
    // cheaper, but more placements' settles did not come to rest).
    double park_margin_mm = 0;
    // Bullet's default recomputes the bounding box of every body at every
    // step, also of static and sleeping ones, whose boxes do not change;
    // false updates only the moving ones (the world updates a body's box
    // itself when it puts it to sleep). The same physics, but the broadphase
    // then keeps the resting bodies in its tree of fixed ones, which orders
    // new contact pairs differently: the same seed gives another (equally
    // deterministic) charge. The default keeps Bullet's; the 36" charge,
    // where the boxes of ~20 000 bodies cost more than the settles, turns it
    // off (docs/demo.md).
    bool update_all_aabbs = true;
    // Sleep: below sleep_lin_mm_s and sleep_ang for sleep_time_s. A resting
    // body's velocity after a step is the solver's residual, up to g dt (20
    // mm/s) and a few rad/s for a 10 mm body; the thresholds sit above it, so
    // that a pile at rest sleeps instead of creeping.
    double sleep_lin_mm_s = 40, sleep_ang = 5.0, sleep_time_s = 0.3;
    // A settle's simulated time at most: then every live body is put to sleep
    // where it is. Most placements rest within 0.6 s; what still moves after
    // 2 s is mostly a body creeping in a gap by the wall (36" charge: 114 of
    // 1 474 placements ran to 4 s, a third of the settles' wall time;
    // docs/demo.md). The 36" charge uses 2.
    double settle_max_s = 4.0;
};

// The fields as "key=value ..." (bench output, docs).
std::string describe(const EngineParams &p);
// Sets one field from "key=value"; false when the key or value is not one.
bool set_param(EngineParams *p, const std::string &key_value);

// Gravity, solver settings and the deactivation time of a new world.
void configure_engine(btDiscreteDynamicsWorld &w, const EngineParams &p);
// Sleep thresholds, rolling resistance and damping of a new dynamic body.
void configure_body(btRigidBody &b, const EngineParams &p);

}  // namespace sim
}  // namespace racs
