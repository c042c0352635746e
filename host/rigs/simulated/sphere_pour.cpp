#include "rigs/simulated/sphere_pour.h"
#include "rigs/simulated/engine_params.h"

#include <btBulletDynamicsCommon.h>

#include <algorithm>
#include <cstring>
#include <cmath>
#include <map>
#include <memory>
#include <random>
#include <tuple>
#include <vector>

namespace racs {
namespace sim {

SpherePourResult pour_spheres(const SpherePourConfig &c)
{
    const double k = kEngineUnitsPerMm, d = c.diameter_mm, R = c.cylinder_radius_mm, kPi = 3.14159265358979323846;
    btDefaultCollisionConfiguration config;
    btCollisionDispatcher dispatcher(&config);
    btDbvtBroadphase broadphase;
    btSequentialImpulseConstraintSolver solver;
    btDiscreteDynamicsWorld world(&dispatcher, &broadphase, &solver, &config);
    configure_engine(world, c.engine);
    const double dt = c.engine.step_s;
    // The cylinder: a floor plane and a wall of 96 static boxes whose inner
    // faces are tangent to the circle (flat faces: no triangle edges inside
    // the wall for a sphere to catch on; chord error < 0.06 % of R).
    btStaticPlaneShape floor_shape(btVector3(0, 0, 1), 0);
    const int sides = 96;
    const double H = 4 * c.spheres * d * d * d / (R * R) + 100, half_chord = R * std::tan(kPi / sides) * 1.02;
    btBoxShape wall_shape(btVector3(btScalar(5 * k), btScalar(half_chord * k), btScalar(H / 2 * k)));
    wall_shape.setMargin(btScalar(c.engine.margin_mm * k));
    const btScalar mu = btScalar(std::sqrt(c.friction)), e = btScalar(std::sqrt(c.restitution));
    btRigidBody::btRigidBodyConstructionInfo fci(0, nullptr, &floor_shape);
    fci.m_friction = mu;
    fci.m_restitution = e;
    btRigidBody floor_body(fci);
    world.addRigidBody(&floor_body);
    std::vector<std::unique_ptr<btRigidBody>> wall;
    for (int i = 0; i < sides; i++) {
        const double a = 2 * kPi * (i + 0.5) / sides;
        btRigidBody::btRigidBodyConstructionInfo wci(0, nullptr, &wall_shape);
        wci.m_friction = mu;
        wci.m_restitution = e;
        wci.m_startWorldTransform.setRotation(btQuaternion(btVector3(0, 0, 1), btScalar(a)));
        wci.m_startWorldTransform.setOrigin(btVector3(btScalar((R + 5) * k * std::cos(a)), btScalar((R + 5) * k * std::sin(a)), btScalar(H / 2 * k)));
        wall.emplace_back(new btRigidBody(wci));
        world.addRigidBody(wall.back().get());
    }

    btSphereShape sphere(btScalar(d / 2 * k));
    const btScalar m = btScalar(2.33e-6 * kPi / 6 * d * d * d);   // silicon, kg
    btVector3 inertia;
    sphere.calculateLocalInertia(m, inertia);
    std::vector<std::unique_ptr<btRigidBody>> balls;
    std::mt19937_64 g(c.seed);
    std::uniform_real_distribution<double> U(-0.5, 0.5);
    (void)U;
    auto top_of_pile = [&]() {
        double t = 0;
        for (auto &b : balls) t = std::max(t, double(b->getWorldTransform().getOrigin().z()) / k + d / 2);
        return t;
    };
    SpherePourResult res;
    // A rough floor: one layer of fixed spheres at random non-overlapping
    // points (random sequential adsorption), so that the pile does not
    // start as a crystal on a flat plane (DEM practice); the packing is
    // measured from 2 d above it.
    std::vector<std::unique_ptr<btRigidBody>> fixed;
    {
        std::uniform_real_distribution<double> Uf(0, 1);
        std::vector<std::pair<double, double>> xy;
        for (int tries = 0; tries < 4000; tries++) {
            const double rr = (R - d / 2) * std::sqrt(Uf(g)), a = 2 * kPi * Uf(g), x = rr * std::cos(a), y = rr * std::sin(a);
            bool clear = true;
            for (auto &q : xy) clear = clear && std::hypot(q.first - x, q.second - y) >= d;
            if (!clear) continue;
            xy.push_back({x, y});
            btRigidBody::btRigidBodyConstructionInfo ci(0, nullptr, &sphere);
            ci.m_friction = mu;
            ci.m_restitution = e;
            ci.m_startWorldTransform.setOrigin(btVector3(btScalar(x * k), btScalar(y * k), btScalar(d / 2 * k)));
            fixed.emplace_back(new btRigidBody(ci));
            world.addRigidBody(fixed.back().get());
        }
    }
    const double z_floor = d;
    // Rain: a batch at random, non-overlapping points of a slab 2 d thick at the
    // drop height above the pile every 0.2 s (random, so that no lattice seeds
    // a crystal), until all are in; then the settle: until every sphere sleeps
    // or moves slower than 5 mm/s, at most 5 s.
    std::uniform_real_distribution<double> Ur(0, 1);
    const int batch = std::max(1, int(1.5 * R * R / (d * d)));
    double t = 0;
    while (int(balls.size()) < c.spheres) {
        const double z0 = top_of_pile() + c.drop_height_mm + d / 2;
        std::vector<btVector3> pts;
        for (int tries = 0; tries < 50 * batch && int(pts.size()) < batch && int(balls.size() + pts.size()) < c.spheres; tries++) {
            const double rr = (R - 0.6 * d) * std::sqrt(Ur(g)), a = 2 * kPi * Ur(g);
            const btVector3 p(btScalar(rr * std::cos(a)), btScalar(rr * std::sin(a)), btScalar(z0 + 2 * d * Ur(g)));
            bool clear = true;
            for (const btVector3 &q : pts) clear = clear && (p - q).length() > 1.05 * d;
            if (clear) pts.push_back(p);
        }
        for (const btVector3 &p : pts) {
            btRigidBody::btRigidBodyConstructionInfo ci(m, nullptr, &sphere, inertia);
            ci.m_friction = mu;
            ci.m_restitution = e;
            ci.m_startWorldTransform.setOrigin(p * btScalar(k));
            balls.emplace_back(new btRigidBody(ci));
            configure_body(*balls.back(), c.engine);
            world.addRigidBody(balls.back().get());
        }
        for (int s = 0; s < int(0.2 / dt); s++, t += dt) world.stepSimulation(btScalar(dt), 0, btScalar(dt));
    }
    for (double ts = 0; ts < c.settle_s; ts += dt, t += dt) {
        world.stepSimulation(btScalar(dt), 0, btScalar(dt));
        if (int(ts / dt) % int(0.1 / dt)) continue;
        double vmax = 0;
        for (auto &b : balls)
            if (b->isActive()) vmax = std::max(vmax, double(b->getLinearVelocity().length()) / k);
        if (vmax < 5) break;
    }
    res.sim_s = t;
    for (auto &b : balls) res.asleep += !b->isActive();
    std::vector<double> speeds;
    for (auto &b : balls) speeds.push_back(double(b->getLinearVelocity().length()) / k);
    std::sort(speeds.begin(), speeds.end());
    res.digest = 1469598103934665603ULL;   // FNV-1a over the positions' bytes
    for (auto &b : balls) {
        const btVector3 &p = b->getWorldTransform().getOrigin();
        unsigned char bytes[3 * sizeof(btScalar)];
        for (int q = 0; q < 3; q++) std::memcpy(bytes + q * sizeof(btScalar), &p[q], sizeof(btScalar));
        for (unsigned char ch : bytes) res.digest = (res.digest ^ ch) * 1099511628211ULL;
    }
    res.speed_max_mm_s = speeds.empty() ? 0 : speeds.back();
    res.speed_median_mm_s = speeds.empty() ? 0 : speeds[speeds.size() / 2];
    // The top: the mean of the highest sphere tops over a 2d grid of the inner disc.
    std::map<std::pair<int, int>, double> tops;
    for (auto &b : balls) {
        const btVector3 p = b->getWorldTransform().getOrigin() / btScalar(k);
        if (std::hypot(p.x(), p.y()) > R - 2 * d) continue;
        const auto key = std::make_pair(int(std::floor(p.x() / (2 * d))), int(std::floor(p.y() / (2 * d))));
        tops[key] = std::max(tops.count(key) ? tops[key] : 0.0, double(p.z()) + d / 2);
    }
    double top = 0;
    for (auto &kv : tops) top += kv.second;
    res.top_mm = tops.empty() ? 0 : top / double(tops.size());
    // Packing fraction on a d/8 point lattice in r < R - 2d, 2d above the rough floor to 2d below the top.
    std::map<std::tuple<int, int, int>, std::vector<btVector3>> bins;
    for (auto &b : balls) {
        const btVector3 p = b->getWorldTransform().getOrigin() / btScalar(k);
        bins[std::make_tuple(int(std::floor(p.x() / d)), int(std::floor(p.y() / d)), int(std::floor(p.z() / d)))].push_back(p);
    }
    long in = 0, all = 0;
    const double h = d / 8, ri = R - 2 * d, r2 = d * d / 4;
    for (double z = z_floor + 2 * d; z <= res.top_mm - 2 * d; z += h)
        for (double y = -ri; y <= ri; y += h)
            for (double x = -ri; x <= ri; x += h) {
                if (x * x + y * y > ri * ri) continue;
                all++;
                const int bx = int(std::floor(x / d)), by = int(std::floor(y / d)), bz = int(std::floor(z / d));
                bool hit = false;
                for (int dz = -1; dz <= 1 && !hit; dz++)
                    for (int dy = -1; dy <= 1 && !hit; dy++)
                        for (int dx = -1; dx <= 1 && !hit; dx++) {
                            auto it = bins.find(std::make_tuple(bx + dx, by + dy, bz + dz));
                            if (it == bins.end()) continue;
                            for (const btVector3 &p : it->second)
                                if ((p.x() - x) * (p.x() - x) + (p.y() - y) * (p.y() - y) + (p.z() - z) * (p.z() - z) <= r2) { hit = true; break; }
                        }
                in += hit;
            }
    res.packing_fraction = all ? double(in) / double(all) : 0;
    double ov = 0;
    long pairs = 0;
    for (auto &kv : bins)
        for (int dz = -1; dz <= 1; dz++)
            for (int dy = -1; dy <= 1; dy++)
                for (int dx = -1; dx <= 1; dx++) {
                    auto it = bins.find(std::make_tuple(std::get<0>(kv.first) + dx, std::get<1>(kv.first) + dy, std::get<2>(kv.first) + dz));
                    if (it == bins.end()) continue;
                    for (const btVector3 &p : kv.second)
                        for (const btVector3 &q : it->second) {
                            const double dist = double((p - q).length());
                            if (dist > 1e-9 && dist < d) ov += d - dist, pairs++;
                        }
                }
    res.overlap_pct = pairs ? 100 * ov / double(pairs) / d : 0;
    for (auto &b : balls) world.removeRigidBody(b.get());
    for (auto &b : fixed) world.removeRigidBody(b.get());
    world.removeRigidBody(&floor_body);
    for (auto &b : wall) world.removeRigidBody(b.get());
    return res;
}

}  // namespace sim
}  // namespace racs
