// shaken_reference.cpp - see shaken_reference.h.
#include "rigs/simulated/shaken_reference.h"
#include "rigs/simulated/rigid_world.h"

#include <chrono>
#include <ctime>
#include <thread>

namespace racs {
namespace sim {

namespace {
double thread_cpu_s()
{
    timespec t{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return double(t.tv_sec) + double(t.tv_nsec) * 1e-9;
}
}  // namespace

ShakenReference::ShakenReference(double crucible_in, double depth_mm, double level_mm, double shake_s, uint64_t seed,
                                 const EngineParams &ep)
    : level_(level_mm), shake_s_(shake_s), s_(std::make_shared<State>())
{
    std::shared_ptr<State> st = s_;
    std::thread([=] {
        const double c0 = thread_cpu_s();
        RigidWorld w(crucible_in, depth_mm, 1.0, 100, Bottom::cz_rounded, ep);
        uint64_t id = 1;   // its own nugget ids: the charge's supply is not touched
        ShakenReferenceResult r;
        r.nuggets = w.bulk_fill(Supply::bulk_all, 0, w.radius(), level_mm, 1000000, seed, &id);
        r.poured_pct = w.density_pct();
        w.shake(0.5, shake_s);
        r.shaken_pct = w.density_pct();
        r.level_mm = w.mean_level(0, w.radius());
        r.cpu_s = thread_cpu_s() - c0;
        std::lock_guard<std::mutex> lk(st->mu);
        st->r = r;
        st->done = true;
        st->cv.notify_all();
    }).detach();
}

ShakenReference::~ShakenReference() = default;

bool ShakenReference::wait(double timeout_s, ShakenReferenceResult *out)
{
    std::unique_lock<std::mutex> lk(s_->mu);
    if (!s_->cv.wait_for(lk, std::chrono::duration<double>(timeout_s), [this] { return s_->done; })) return false;
    *out = s_->r;
    return true;
}

}  // namespace sim
}  // namespace racs
