// simrig.h - racsd's `rig: sim`, the built-in simulated rig for tests and
// benchmarks (the racsd protocol, fault and kill -9 tests, bench-racsd): no
// camera, no controller, no vision stage. It keeps a "true" crucible height field, draws nuggets (random
// non-convex lumps, 19-76 mm, deterministic per nugget id), produces NGA frames
// with jittered controller timestamps (the manipulator's flange visible at z'),
// answers SGA scans from the true field plus range noise, and, as the virtual
// robot, drops each commanded nugget into the field. The world is rebuilt on
// restart by replaying the placements recorded in the run directory, so the
// simulation survives kill -9 exactly as racsd's own state does.
//
// It produces heights, not images; the rendered rig where racsd's vision
// stages run on frames is racs-simcell's (rig.h). Its settings are its own,
// the `sim:` section of racsd's configuration (SimRigOptions), never the
// product's Config.
#pragma once
#include "cell/config.h"
#include "vision/nga.h"
#include "cell/pipeline.h"

#include <mutex>
#include <random>

namespace racs {

struct SimNugget {
    Grid bottom;        // TCP-relative lower surface (z < 0), NaN outside
    Grid top;           // TCP-relative upper surface (z <= 0), NaN outside
};

// The `sim:` section:
//   sim:
//     seed: 1                 nugget supply, crucible floor and noise
//     noise_mm: 0.3           range noise (1 sigma)
//     frame_ms: 0             simulated camera time per frame (0: as fast as possible)
//     camera_stall_every: 0   fault injection: every Nth scan the camera stops delivering frames (0: never)
struct SimRigOptions {
    unsigned seed = 1;
    double noise_mm = 0.3;
    double frame_ms = 0;
    int camera_stall_every = 0;
};
// Reads the section's keys over the defaults; throws std::runtime_error naming
// the key and where it was set (unknown key, not a number, out of range).
SimRigOptions sim_rig_options(const ConfigSection &section, const SimRigOptions &defaults = SimRigOptions());

class SimRig : public NuggetScanner, public CrucibleScanner, public PlacementSink {
public:
    SimRig(const Config &c, const SimRigOptions &o);
    NuggetScan scan_nugget(double speed_mm_s, const AbortFlag &abort) override;
    CrucibleScan scan_crucible(bool global, double x0, double x1, const AbortFlag &abort) override;
    void placed(int cycle, const NuggetScan &nugget, const Placement &p) override;

    // The nugget the robot will grasp next; advanced by every NGA scan.
    void resume_nuggets(uint64_t id) override { next_id_ = id; }
    uint64_t next_nugget() const { return next_id_; }
    static SimNugget make_nugget(unsigned seed, uint64_t id, double cell_mm);
    const Grid &world() const { return world_; }
    // Drops nugget `id` with its TCP at (x, y, z) (SGA frame): settles it along
    // gravity onto the true surface (it cannot hover where the plan believed).
    void drop(uint64_t id, double x, double y, double z);
    std::vector<NgaProfile> render_nga(uint64_t id, double speed_mm_s, std::mt19937_64 &rng) const;

private:
    Config c_;
    SimRigOptions o_;
    Grid world_;        // true surface, SGA frame, cell sga_cell_mm, walls at the rim height
    uint64_t next_id_ = 1;
    int scans_started_ = 0;                         // for camera_stall_every
    void maybe_stall(int frames, const AbortFlag &abort);
    int last_cycle_applied_ = 0;
    std::mutex mu_;
};

}  // namespace racs
