// shaken_reference.h - the physical reference of a charge's density: the same
// nugget population (appendix H, all classes) poured into the same crucible
// up to a level, then shaken (0.5 g, 10 Hz) and settled, in a world of its
// own on a thread of its own, so that a long charge (the 36") can have its
// reference computed beside it on the second core instead of shaking the
// whole charge at the end (~20 000 bodies as one island: half an hour).
#pragma once
#include "rigs/simulated/engine_params.h"

#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>

namespace racs {
namespace sim {

struct ShakenReferenceResult {
    double poured_pct = 0, shaken_pct = 0;   // density as docs/pack.md defines it, before and after the shake
    double level_mm = 0;                     // the mean level after the shake
    int nuggets = 0;
    double cpu_s = 0;                        // the thread's CPU time
};

class ShakenReference {
public:
    // Starts the pour to level_mm in a crucible_in x depth_mm CZ crucible, then
    // the shake for shake_s seconds; the supply of `seed`, the engine of `ep`.
    ShakenReference(double crucible_in, double depth_mm, double level_mm, double shake_s, uint64_t seed, const EngineParams &ep);
    // Does not wait: a thread still pouring or shaking is left to end with the
    // process (its state is its own; nothing of the charge is shared).
    ~ShakenReference();
    ShakenReference(const ShakenReference &) = delete;
    ShakenReference &operator=(const ShakenReference &) = delete;
    // Waits until the reference is measured (or timeout_s passed: false).
    bool wait(double timeout_s, ShakenReferenceResult *out);
    double level_mm() const { return level_; }
    double shake_s() const { return shake_s_; }

private:
    struct State {
        std::mutex mu;
        std::condition_variable cv;
        bool done = false;
        ShakenReferenceResult r;
    };
    double level_, shake_s_;
    std::shared_ptr<State> s_;
};

}  // namespace sim
}  // namespace racs
