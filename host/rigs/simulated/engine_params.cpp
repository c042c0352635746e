#include "rigs/simulated/engine_params.h"

#include <btBulletDynamicsCommon.h>

#include <cstdio>
#include <cstdlib>

namespace racs {
namespace sim {

namespace {

struct Field {
    const char *key;
    double EngineParams::*d;
    int EngineParams::*i;
    bool EngineParams::*b;
};

const Field kFields[] = {
    {"step_s", &EngineParams::step_s, nullptr, nullptr},
    {"iterations", nullptr, &EngineParams::iterations, nullptr},
    {"split_impulse", nullptr, nullptr, &EngineParams::split_impulse},
    {"split_threshold_mm", &EngineParams::split_threshold_mm, nullptr, nullptr},
    {"two_friction_dirs", nullptr, nullptr, &EngineParams::two_friction_dirs},
    {"fixed_friction_dirs", nullptr, nullptr, &EngineParams::fixed_friction_dirs},
    {"warmstart", nullptr, nullptr, &EngineParams::warmstart},
    {"erp", &EngineParams::erp, nullptr, nullptr},
    {"erp2", &EngineParams::erp2, nullptr, nullptr},
    {"cfm", &EngineParams::cfm, nullptr, nullptr},
    {"margin_mm", &EngineParams::margin_mm, nullptr, nullptr},
    {"rolling_friction", &EngineParams::rolling_friction, nullptr, nullptr},
    {"spinning_friction", &EngineParams::spinning_friction, nullptr, nullptr},
    {"linear_damping", &EngineParams::linear_damping, nullptr, nullptr},
    {"angular_damping", &EngineParams::angular_damping, nullptr, nullptr},
    {"live_depth_mm", &EngineParams::live_depth_mm, nullptr, nullptr},
    {"place_window_mm", &EngineParams::place_window_mm, nullptr, nullptr},
    {"pour_on_static", nullptr, nullptr, &EngineParams::pour_on_static},
    {"settle_on_batch", nullptr, nullptr, &EngineParams::settle_on_batch},
    {"retire_depth_mm", &EngineParams::retire_depth_mm, nullptr, nullptr},
    {"park_margin_mm", &EngineParams::park_margin_mm, nullptr, nullptr},
    {"update_all_aabbs", nullptr, nullptr, &EngineParams::update_all_aabbs},
    {"sleep_lin_mm_s", &EngineParams::sleep_lin_mm_s, nullptr, nullptr},
    {"sleep_ang", &EngineParams::sleep_ang, nullptr, nullptr},
    {"sleep_time_s", &EngineParams::sleep_time_s, nullptr, nullptr},
    {"settle_max_s", &EngineParams::settle_max_s, nullptr, nullptr},
};

}  // namespace

std::string describe(const EngineParams &p)
{
    std::string s;
    char buf[64];
    for (const Field &f : kFields) {
        if (f.d) snprintf(buf, sizeof buf, "%s=%g", f.key, p.*(f.d));
        else if (f.i) snprintf(buf, sizeof buf, "%s=%d", f.key, p.*(f.i));
        else snprintf(buf, sizeof buf, "%s=%d", f.key, int(p.*(f.b)));
        s += (s.empty() ? "" : " ") + std::string(buf);
    }
    return s;
}

bool set_param(EngineParams *p, const std::string &kv)
{
    const size_t eq = kv.find('=');
    if (eq == std::string::npos) return false;
    const std::string key = kv.substr(0, eq), val = kv.substr(eq + 1);
    char *end = nullptr;
    const double v = std::strtod(val.c_str(), &end);
    if (val.empty() || *end) return false;
    for (const Field &f : kFields) {
        if (key != f.key) continue;
        if (f.d) p->*(f.d) = v;
        else if (f.i) p->*(f.i) = int(v);
        else p->*(f.b) = v != 0;
        return true;
    }
    return false;
}

void configure_engine(btDiscreteDynamicsWorld &w, const EngineParams &p)
{
    const double k = kEngineUnitsPerMm;
    w.setGravity(btVector3(0, 0, btScalar(-9810 * k)));
    btContactSolverInfo &s = w.getSolverInfo();
    s.m_numIterations = p.iterations;
    s.m_splitImpulse = p.split_impulse;
    s.m_splitImpulsePenetrationThreshold = btScalar(p.split_threshold_mm * k);
    s.m_erp = btScalar(p.erp);
    s.m_erp2 = btScalar(p.erp2);
    s.m_globalCfm = btScalar(p.cfm);
    s.m_solverMode = SOLVER_SIMD | (p.warmstart ? SOLVER_USE_WARMSTARTING : 0) | (p.two_friction_dirs ? SOLVER_USE_2_FRICTION_DIRECTIONS : 0) |
                     (p.fixed_friction_dirs ? SOLVER_DISABLE_VELOCITY_DEPENDENT_FRICTION_DIRECTION | SOLVER_ENABLE_FRICTION_DIRECTION_CACHING : 0);
    // Bullet's thresholds are absolute numbers tuned for metres: restitution
    // only for impacts faster than 0.2 m/s (else gravity's velocity in one
    // step would bounce a resting body for ever).
    s.m_restitutionVelocityThreshold = btScalar(200 * k);
    gDeactivationTime = btScalar(p.sleep_time_s);
}

void configure_body(btRigidBody &b, const EngineParams &p)
{
    b.setSleepingThresholds(btScalar(p.sleep_lin_mm_s * kEngineUnitsPerMm), btScalar(p.sleep_ang));
    b.setRollingFriction(btScalar(p.rolling_friction));
    b.setSpinningFriction(btScalar(p.spinning_friction));
    b.setDamping(btScalar(p.linear_damping), btScalar(p.angular_damping));
}

}  // namespace sim
}  // namespace racs
