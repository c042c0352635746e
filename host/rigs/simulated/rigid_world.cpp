// rigid_world.cpp - the crucible and its charge as rigid bodies in Bullet.
//
// The engine runs in centimetres (engine_params.h); everything outside this
// file is in millimetres.
#include "rigs/simulated/rigid_world.h"
#include "rigs/simulated/crucible_body.h"
#include "rigs/simulated/engine_params.h"
#include "rigs/simulated/mesh.h"

#include <btBulletDynamicsCommon.h>

#include <array>
#include <cmath>
#include <stdexcept>

namespace racs {
namespace sim {

namespace {

const double kPi = 3.14159265358979323846;
const double kU = kEngineUnitsPerMm;
const int kBatchMax = 40;                 // nuggets of a pour dropped together per region
const double kPourMarginMm = 60;          // a pour's live window reaches this far beyond its region
// Materials (docs/demo.md, "Physics"). Bullet combines two bodies' friction
// and restitution by their product, so each material carries the square root
// of its own pair value and the Si - fused silica pair comes out exact:
// mu(Si-Si) 0.5 and mu(Si-SiO2) 0.4 (Deng & Ko, J. Micromech. Microeng. 2
// (1992) 14: static friction of silicon and its oxide 0.2-0.7), restitution
// 0.3 for both (fracture-faceted chunks; an assumption, see docs/demo.md).
const double kMuSiSi = 0.5, kMuSiGlass = 0.4, kRestSi = 0.3, kRestGlass = 0.3;
const double kStickerAreaMm2 = 50;        // a face this large on the wall is a planar contact
const double kCellFloorZ = -100;          // the cell floor around the crucible (mm, the crucible's frame)

btVector3 to_bt(const Vec3 &p) { return btVector3(btScalar(p.x * kU), btScalar(p.y * kU), btScalar(p.z * kU)); }
Vec3 from_bt(const btVector3 &p) { return {p.x() / kU, p.y() / kU, p.z() / kU}; }

struct Body {
    std::unique_ptr<btConvexHullShape> shape;
    std::unique_ptr<btRigidBody> rb;
    std::vector<Vec3> v;      // hull vertices in the body frame (mm, origin at the centre of mass)
    std::vector<int> tri;
    double volume = 0;
    uint64_t id = 0;
    Origin origin = Origin::pour;
    bool frozen = false;
    bool retired = false;     // frozen and out of the engine (deep under the charge)
    bool parked = false;      // frozen and out of the engine (far from every moving body)
    double mass_kg = 0;       // while frozen (a static body has none)
    btVector3 inertia{0, 0, 0};
    mutable std::vector<std::array<double, 4>> planes;   // the hull's faces n . p <= d (body frame, mm), for rays
};

// The first point of the segment from -> to (body frame, mm) in the convex
// hull of b grown by `margin` (as the engine holds it): the segment clipped
// by the hull's face planes. *frac: along the segment, *n: the face's
// outward normal (body frame). A start inside the hull is a hit at 0.
bool clip_hull(const Body &b, double margin, const Vec3 &from, const Vec3 &to, double *frac, Vec3 *n)
{
    if (b.planes.empty())
        for (size_t t = 0; t + 2 < b.tri.size(); t += 3) {
            const Vec3 &p0 = b.v[size_t(b.tri[t])], &p1 = b.v[size_t(b.tri[t + 1])], &p2 = b.v[size_t(b.tri[t + 2])];
            const Vec3 u{p1.x - p0.x, p1.y - p0.y, p1.z - p0.z}, w{p2.x - p0.x, p2.y - p0.y, p2.z - p0.z};
            Vec3 c{u.y * w.z - u.z * w.y, u.z * w.x - u.x * w.z, u.x * w.y - u.y * w.x};
            const double l = std::sqrt(c.x * c.x + c.y * c.y + c.z * c.z);
            if (!(l > 1e-12)) continue;   // a degenerate triangle
            c = {c.x / l, c.y / l, c.z / l};
            double d = c.x * p0.x + c.y * p0.y + c.z * p0.z;
            if (d < 0) c = {-c.x, -c.y, -c.z}, d = -d;   // outward: the centre of mass (the origin) is inside
            b.planes.push_back({c.x, c.y, c.z, d});
        }
    const Vec3 dir{to.x - from.x, to.y - from.y, to.z - from.z};
    double t_in = 0, t_out = 1, worst = -1e18;
    const std::array<double, 4> *entry = nullptr, *nearest = nullptr;
    for (const std::array<double, 4> &pl : b.planes) {
        const double dist = pl[0] * from.x + pl[1] * from.y + pl[2] * from.z - (pl[3] + margin);   // > 0: outside
        const double den = pl[0] * dir.x + pl[1] * dir.y + pl[2] * dir.z;
        if (dist > worst) worst = dist, nearest = &pl;
        if (std::fabs(den) < 1e-15) {
            if (dist > 0) return false;   // parallel to the face, outside it
            continue;
        }
        const double t = -dist / den;
        if (den < 0) {
            if (t > t_in) t_in = t, entry = &pl;
        } else if (t < t_out) {
            t_out = t;
        }
        if (t_in > t_out) return false;
    }
    if (!nearest) return false;
    if (worst <= 0) entry = nearest, t_in = 0;   // the start is inside
    else if (!entry) return false;
    *frac = t_in;
    *n = {(*entry)[0], (*entry)[1], (*entry)[2]};
    return true;
}

// A segment's nearest hit over the nuggets (their hulls clipped by planes,
// cheaper than Bullet's GJK cast) and the crucible and the cell floor
// (Bullet's test): the bodies come from the broadphase, whose tree knows
// which boxes the segment crosses.
struct NearestRayHit : btBroadphaseRayCallback {
    const std::vector<Body> &bodies;
    double margin;
    btVector3 a, b;
    double best = 2;
    btVector3 normal;
    NearestRayHit(const std::vector<Body> &bs, double m, const btVector3 &from, const btVector3 &to)
        : bodies(bs), margin(m), a(from), b(to)
    {
        btVector3 d = (to - from).normalized();
        m_rayDirectionInverse = btVector3(d[0] == 0 ? btScalar(BT_LARGE_FLOAT) : 1 / d[0], d[1] == 0 ? btScalar(BT_LARGE_FLOAT) : 1 / d[1],
                                          d[2] == 0 ? btScalar(BT_LARGE_FLOAT) : 1 / d[2]);
        m_signs[0] = m_rayDirectionInverse[0] < 0, m_signs[1] = m_rayDirectionInverse[1] < 0, m_signs[2] = m_rayDirectionInverse[2] < 0;
        m_lambda_max = d.dot(to - from);
    }
    bool process(const btBroadphaseProxy *proxy) override
    {
        const btCollisionObject *o = static_cast<const btCollisionObject *>(proxy->m_clientObject);
        const int i = o->getUserIndex();
        if (i >= 0 && size_t(i) < bodies.size() && bodies[size_t(i)].rb.get() == o) {
            // into the body's frame (mm, about its centre of mass)
            const btTransform inv = o->getWorldTransform().inverse();
            const Vec3 fa = from_bt(inv * a), fb = from_bt(inv * b);
            double f;
            Vec3 n;
            if (clip_hull(bodies[size_t(i)], margin, fa, fb, &f, &n) && f < best) {
                best = f;
                normal = o->getWorldTransform().getBasis() * btVector3(btScalar(n.x), btScalar(n.y), btScalar(n.z));
            }
            return true;
        }
        btTransform A, B;
        A.setIdentity(), B.setIdentity();
        A.setOrigin(a), B.setOrigin(b);
        btCollisionWorld::ClosestRayResultCallback cb(a, b);
        btCollisionWorld::rayTestSingle(A, B, const_cast<btCollisionObject *>(o), o->getCollisionShape(), o->getWorldTransform(), cb);
        if (cb.hasHit() && cb.m_closestHitFraction < best) best = cb.m_closestHitFraction, normal = cb.m_hitNormalWorld;
        return true;
    }
};

}  // namespace

struct RigidWorld::Engine {
    explicit Engine(const EngineParams &params) : p(params) {}
    EngineParams p;
    btDefaultCollisionConfiguration config;
    btCollisionDispatcher dispatcher{&config};
    btDbvtBroadphase broadphase;
    btSequentialImpulseConstraintSolver solver;
    btDiscreteDynamicsWorld world{&dispatcher, &broadphase, &solver, &config};
    CrucibleBody crucible_body;
    std::unique_ptr<btRigidBody> crucible;
    // The cell floor around the crucible (kCellFloorZ): what spills over the
    // lip comes to rest there. A slab, not a plane: a plane's box is
    // infinite and would pair with every body of the charge in the broadphase.
    std::unique_ptr<btBoxShape> floor_shape;
    std::unique_ptr<btRigidBody> floor;
    std::vector<Body> bodies;
    ~Engine()
    {
        for (Body &b : bodies)
            if (!b.retired && !b.parked) world.removeRigidBody(b.rb.get());
        if (crucible) world.removeRigidBody(crucible.get());
        if (floor) world.removeRigidBody(floor.get());
    }
    // Calls fn(lo, hi) for each column (cell x cell, grid origin -half) of the
    // posed body whose centre lies inside radius R: the body's extent in it (mm).
    template <class Fn>
    void columns_inside(const Body &b, double half, double cell, double R, Fn fn) const
    {
        std::vector<Vec3> wv;
        Footprint f;
        posed(b, &wv);
        raster_on_grid(wv, b.tri, -half, cell, &f);
        for (int j = 0; j < f.rows; j++)
            for (int i = 0; i < f.cols; i++) {
                const size_t k = size_t(j) * f.cols + i;
                if (std::isnan(f.lo[k])) continue;
                const double px = -half + (f.c0 + i) * cell, py = -half + (f.r0 + j) * cell;
                if (px * px + py * py > R * R) continue;
                fn(double(f.lo[k]), double(f.hi[k]));
            }
    }
    // The body's vertices in the world (mm).
    void posed(const Body &b, std::vector<Vec3> *out) const
    {
        const btTransform &T = b.rb->getWorldTransform();
        out->resize(b.v.size());
        for (size_t i = 0; i < b.v.size(); i++) (*out)[i] = from_bt(T * to_bt(b.v[i]));
    }
};

std::string RigidWorld::engine()
{
    return "Bullet " + std::to_string(btGetVersion() / 100) + "." + std::to_string(btGetVersion() % 100);
}

// CZ crucible bottom: a floor of radius 1.5 D blending into the wall through a
// corner radius D / 6 (the thesis gives no drawing; these are the usual
// proportions of quartz crucibles, docs/demo.md). The corner circle is tangent
// to the wall at z = zc and to the floor sphere inside it.
double RigidWorld::floor_z(double r) const
{
    if (bottom_ == Bottom::flat) return 0;
    const double D = 2 * R_, Rf = 1.5 * D, rc = D / 6;
    const double zc = Rf - std::sqrt((Rf - rc) * (Rf - rc) - (R_ - rc) * (R_ - rc));
    const double rt = (R_ - rc) * Rf / (Rf - rc);
    r = std::min(std::fabs(r), R_);
    if (r <= rt) return Rf - std::sqrt(Rf * Rf - r * r);
    const double d = r - (R_ - rc);
    return zc - std::sqrt(std::max(0.0, rc * rc - d * d));
}

RigidWorld::RigidWorld(double diameter_in, double depth_mm, double cell_mm, double crown_mm, Bottom bottom, const EngineParams &params)
    : R_(diameter_in * 25.4 / 2), depth_(depth_mm), cell_(cell_mm), slab_(10), bottom_(bottom), e_(new Engine(params))
{
    n_ = int(std::ceil(2 * (R_ + 16) / cell_)) + 1;
    half_ = (n_ - 1) * cell_ / 2;
    base_.assign(size_t(n_) * n_, 0.f);
    for (int r = 0; r < n_; r++)
        for (int c = 0; c < n_; c++) {
            const double x = -half_ + c * cell_, y = -half_ + r * cell_;
            const double rr = std::sqrt(x * x + y * y);
            // The crucible wall (10 mm thick) up to the rim; outside it the cell floor far below.
            base_[size_t(r) * n_ + c] = float(rr <= R_ ? floor_z(rr) : rr <= R_ + 10 ? depth_ : kCellFloorZ);
        }
    ground_ = h_ = base_;
    base_id_.assign(base_.size(), -1);
    h_id_ = base_id_;
    zrows_ = int((depth_ + crown_mm + 50) / 2) + 1;
    if (floor_z(R_) >= depth_) throw std::invalid_argument("crucible: the rounded bottom reaches the rim (too shallow)");

    btDiscreteDynamicsWorld &w = e_->world;
    configure_engine(w, e_->p);
    w.setForceUpdateAllAabbs(e_->p.update_all_aabbs);
    // The crucible: convex pieces of the inside (crucible_body.h), 0.25 mm
    // from the true surface at most, 10 mm thick.
    build_crucible([this](double r) { return floor_z(r); }, R_, depth_, 10, 0.25, e_->p.margin_mm, &e_->crucible_body);
    btRigidBody::btRigidBodyConstructionInfo ci(0, nullptr, e_->crucible_body.shape.get());
    ci.m_friction = btScalar(kMuSiGlass / std::sqrt(kMuSiSi));
    ci.m_restitution = btScalar(kRestGlass / std::sqrt(kRestSi));
    e_->crucible.reset(new btRigidBody(ci));
    w.addRigidBody(e_->crucible.get());
    // Static and asleep: a pair of it and a sleeping nugget is not processed.
    e_->crucible->setActivationState(ISLAND_SLEEPING);
}

// The cell floor enters the engine when the first body leaves over the lip:
// a charge that spills nothing has exactly the bodies, and so the contact
// order and the rest poses, it had without it.
void RigidWorld::add_cell_floor()
{
    const double fh = 3 * R_;
    e_->floor_shape.reset(new btBoxShape(btVector3(btScalar(fh * kU), btScalar(fh * kU), btScalar(5 * kU))));
    btRigidBody::btRigidBodyConstructionInfo fi(0, nullptr, e_->floor_shape.get());
    fi.m_startWorldTransform.setOrigin(btVector3(0, 0, btScalar((kCellFloorZ - 5) * kU)));
    fi.m_friction = btScalar(kMuSiGlass / std::sqrt(kMuSiSi));
    fi.m_restitution = btScalar(kRestGlass / std::sqrt(kRestSi));
    e_->floor.reset(new btRigidBody(fi));
    e_->world.addRigidBody(e_->floor.get());
    e_->floor->setActivationState(ISLAND_SLEEPING);
}

RigidWorld::~RigidWorld() = default;

double RigidWorld::height(double x, double y) const
{
    const double fc = (x + half_) / cell_, fr = (y + half_) / cell_;
    const int c = int(std::floor(fc)), r = int(std::floor(fr));
    if (c < 0 || r < 0 || c + 1 >= n_ || r + 1 >= n_) return kCellFloorZ;   // the cell floor around the crucible
    const double a = fc - c, b = fr - r;
    auto at = [&](int cc, int rr) { return double(h_[size_t(rr) * n_ + cc]); };
    return (1 - b) * ((1 - a) * at(c, r) + a * at(c + 1, r)) + b * ((1 - a) * at(c, r + 1) + a * at(c + 1, r + 1));
}

// The top surface: the crucible (and the frozen bodies baked into it) under
// the highest point of every live body, cell by cell, inside the wall.
void RigidWorld::raise_to_top(const std::vector<Vec3> &wv, const std::vector<int> &tri, std::vector<float> *field,
                              std::vector<int32_t> *ids, int32_t id) const
{
    Footprint f;
    raster_on_grid(wv, tri, -half_, cell_, &f);
    for (int j = 0; j < f.rows; j++)
        for (int i = 0; i < f.cols; i++) {
            const float hi = f.hi[size_t(j) * f.cols + i];
            const int wc = f.c0 + i, wr = f.r0 + j;
            if (std::isnan(hi) || wc < 0 || wr < 0 || wc >= n_ || wr >= n_) continue;
            const double px = -half_ + wc * cell_, py = -half_ + wr * cell_;
            if (px * px + py * py > R_ * R_) continue;
            float &h = (*field)[size_t(wr) * n_ + wc];
            if (hi > h) h = hi, (*ids)[size_t(wr) * n_ + wc] = id;
        }
}

void RigidWorld::refresh_field()
{
    field_version_++;   // the bodies may have moved: the cached figures are stale
    h_ = base_;
    h_id_ = base_id_;
    std::vector<Vec3> wv;
    for (size_t i = 0; i < e_->bodies.size(); i++) {
        const Body &b = e_->bodies[i];
        if (b.frozen) continue;
        e_->posed(b, &wv);
        raise_to_top(wv, b.tri, &h_, &h_id_, int32_t(i));
    }
    top_ = 0;
    for (int r = 0; r < n_; r++)
        for (int c = 0; c < n_; c++) {
            const double x = -half_ + c * cell_, y = -half_ + r * cell_;
            if (x * x + y * y <= R_ * R_) top_ = std::max(top_, h_[size_t(r) * n_ + c]);
        }
}

// A body at rest becomes static (its mass kept for a thaw) and is baked into
// the surface under the charge; a thawed one is dynamic again, asleep until
// something touches it.
void RigidWorld::freeze(size_t i)
{
    Body &b = e_->bodies[i];
    btDiscreteDynamicsWorld &w = e_->world;
    b.mass_kg = 1 / double(b.rb->getInvMass());
    b.inertia = b.rb->getLocalInertia();
    w.removeRigidBody(b.rb.get());
    b.rb->setMassProps(0, btVector3(0, 0, 0));
    b.rb->setLinearVelocity(btVector3(0, 0, 0));
    b.rb->setAngularVelocity(btVector3(0, 0, 0));
    w.addRigidBody(b.rb.get());
    b.rb->setActivationState(ISLAND_SLEEPING);
    b.frozen = true;
    std::vector<Vec3> wv;
    e_->posed(b, &wv);
    raise_to_top(wv, b.tri, &base_, &base_id_, int32_t(i));
}

void RigidWorld::thaw(size_t i)
{
    Body &b = e_->bodies[i];
    btDiscreteDynamicsWorld &w = e_->world;
    if (!b.retired && !b.parked) w.removeRigidBody(b.rb.get());
    b.retired = b.parked = false;
    b.rb->setMassProps(btScalar(b.mass_kg), b.inertia);
    b.rb->updateInertiaTensor();
    w.addRigidBody(b.rb.get());
    b.rb->setActivationState(ISLAND_SLEEPING);
    b.frozen = false;
}

// A body is buried when its top lies more than depth_mm below the top
// surface over its centre (the bodies resting on it): what lands on the
// charge moves it too little to matter, so it can be static.
bool RigidWorld::buried(size_t i, double depth_mm) const
{
    btVector3 lo, hi;
    e_->bodies[i].rb->getAabb(lo, hi);
    return hi.z() / kU < height((lo.x() + hi.x()) / 2 / kU, (lo.y() + hi.y()) / 2 / kU) - depth_mm;
}

// Only the bodies near where the next nuggets land take part in the
// engine: the live window is the rectangle (x0, y0)-(x1, y1) widened by
// margin_mm, down to depth_mm below the top surface over each body.
// Asleep bodies outside it freeze; frozen ones inside it thaw (and the
// surface under the charge is rebuilt from the frozen ones left). A pile then
// wakes as one island only as far as the window reaches.
void RigidWorld::set_live_window(double x0, double y0, double x1, double y1, double m, double depth_mm)
{
    have_window_ = true;
    window_[0] = x0 - m, window_[1] = y0 - m, window_[2] = x1 + m, window_[3] = y1 + m;
    double tx0 = 1e18, ty0 = 1e18, tx1 = -1e18, ty1 = -1e18;   // what the thawed bodies covered (mm)
    for (size_t i = 0; i < e_->bodies.size(); i++) {
        const Body &b = e_->bodies[i];
        btVector3 lo, hi;
        b.rb->getAabb(lo, hi);
        const double cx = (lo.x() + hi.x()) / 2 / kU, cy = (lo.y() + hi.y()) / 2 / kU;
        const bool inside = cx >= x0 - m && cx <= x1 + m && cy >= y0 - m && cy <= y1 + m && !buried(i, depth_mm);
        if (b.frozen && inside) {
            thaw(i);
            tx0 = std::min(tx0, lo.x() / kU), ty0 = std::min(ty0, lo.y() / kU);
            tx1 = std::max(tx1, hi.x() / kU), ty1 = std::max(ty1, hi.y() / kU);
        } else if (!b.frozen && !inside && !b.rb->isActive())
            freeze(i);
    }
    update_parking();   // before anything sweeps through the window
    if (tx1 < tx0) return;
    rebuild_base(tx0, ty0, tx1, ty1);
    refresh_field();
}

// The surface under the charge over the rectangle (x0, y0)-(x1, y1) again
// from the crucible and the frozen bodies over it (after bodies there
// thawed): elsewhere it is unchanged, since the frozen bodies are all in it
// and raising a cell to a body it already holds changes nothing.
void RigidWorld::rebuild_base(double x0, double y0, double x1, double y1)
{
    const int c0 = std::max(0, int(std::floor((x0 + half_) / cell_))), c1 = std::min(n_ - 1, int(std::ceil((x1 + half_) / cell_)));
    const int r0 = std::max(0, int(std::floor((y0 + half_) / cell_))), r1 = std::min(n_ - 1, int(std::ceil((y1 + half_) / cell_)));
    for (int r = r0; r <= r1; r++)
        for (int c = c0; c <= c1; c++) base_[size_t(r) * n_ + c] = ground_[size_t(r) * n_ + c], base_id_[size_t(r) * n_ + c] = -1;
    const double bx0 = -half_ + (c0 - 1) * cell_, bx1 = -half_ + (c1 + 1) * cell_;
    const double by0 = -half_ + (r0 - 1) * cell_, by1 = -half_ + (r1 + 1) * cell_;
    std::vector<Vec3> wv;
    for (size_t i = 0; i < e_->bodies.size(); i++) {
        const Body &b = e_->bodies[i];
        if (!b.frozen) continue;
        btVector3 lo, hi;
        b.rb->getAabb(lo, hi);
        if (hi.x() / kU < bx0 || lo.x() / kU > bx1 || hi.y() / kU < by0 || lo.y() / kU > by1) continue;
        e_->posed(b, &wv);
        raise_to_top(wv, b.tri, &base_, &base_id_, int32_t(i));
    }
}

// Frozen bodies lying retire_depth_mm below the top surface all over their
// outline (sampled at its box's corners, edges' middles and centre, inside
// the wall) leave the engine; a live window that reaches them brings them back.
void RigidWorld::retire_buried()
{
    if (e_->p.retire_depth_mm <= 0) return;
    // Never shallower than a thawable body's bottom can reach: a live window
    // thaws bodies down to live_depth_mm, and the largest nugget resting
    // there reaches kNuggetMaxSizeMm lower. A retired body under it was a
    // hole (150 mm with the 100 mm live depth: placed nuggets fell into the
    // charge, tumbled and their settles ran into the time limit).
    const double d = std::max(e_->p.retire_depth_mm, e_->p.live_depth_mm + kNuggetMaxSizeMm + 10), rin = R_ - 1;
    for (Body &b : e_->bodies) {
        if (!b.frozen || b.retired) continue;
        btVector3 lo, hi;
        b.rb->getAabb(lo, hi);
        const double top = hi.z() / kU;
        bool deep = true;
        for (double x : {lo.x() / kU, (lo.x() + hi.x()) / 2 / kU, hi.x() / kU})
            for (double y : {lo.y() / kU, (lo.y() + hi.y()) / 2 / kU, hi.y() / kU}) {
                const double r = std::hypot(x, y), s = r > rin ? rin / r : 1;
                deep = deep && height(x * s, y * s) - top > d;
            }
        if (!deep) continue;
        if (!b.parked) e_->world.removeRigidBody(b.rb.get());
        b.retired = true;
        b.parked = false;
    }
}

// With park_margin_mm: frozen bodies whose box lies farther than the margin
// (in plan) from every live body's box and from the live window leave the
// engine; parked ones within it come back as the static bodies they are.
void RigidWorld::update_parking()
{
    const double m = e_->p.park_margin_mm;
    if (m <= 0) return;
    double x0 = 1e18, y0 = 1e18, x1 = -1e18, y1 = -1e18;
    if (have_window_) x0 = window_[0], y0 = window_[1], x1 = window_[2], y1 = window_[3];
    for (const Body &b : e_->bodies) {
        if (b.frozen) continue;
        btVector3 lo, hi;
        b.rb->getAabb(lo, hi);
        x0 = std::min(x0, lo.x() / kU), y0 = std::min(y0, lo.y() / kU);
        x1 = std::max(x1, hi.x() / kU), y1 = std::max(y1, hi.y() / kU);
    }
    x0 -= m, y0 -= m, x1 += m, y1 += m;
    btDiscreteDynamicsWorld &w = e_->world;
    for (Body &b : e_->bodies) {
        if (!b.frozen || b.retired) continue;
        btVector3 lo, hi;
        b.rb->getAabb(lo, hi);
        const bool near = hi.x() / kU >= x0 && lo.x() / kU <= x1 && hi.y() / kU >= y0 && lo.y() / kU <= y1;
        if (near && b.parked) {
            w.addRigidBody(b.rb.get());
            b.rb->setActivationState(ISLAND_SLEEPING);
            b.parked = false;
        } else if (!near && !b.parked) {
            w.removeRigidBody(b.rb.get());
            b.parked = true;
        }
    }
}

// Every body at rest becomes static: what comes next lands on a fixed charge.
void RigidWorld::freeze_resting()
{
    for (size_t i = 0; i < e_->bodies.size(); i++)
        if (!e_->bodies[i].frozen && !e_->bodies[i].rb->isActive()) freeze(i);
}

// Steps the engine until every live body from watch_from on is at rest (or
// the engine's settle_max_s), then puts every live body to sleep; keeps the largest contact
// impulse on the wall and on the bottom. Returns the time.
double RigidWorld::settle(Protection *p, int *steps, size_t watch_from)
{
    btDiscreteDynamicsWorld &w = e_->world;
    const double zc = floor_z(R_);
    double t = 0, quiet = 0;
    bool asleep = false;
    int k = 0;
    const EngineParams &ep = e_->p;
    const double dt = ep.step_s;
    const int every = std::max(1, int(0.05 / dt));
    update_parking();
    for (; t < ep.settle_max_s; t += dt, k++) {
        w.stepSimulation(btScalar(dt), 0, btScalar(dt));
        for (int m = 0; m < e_->dispatcher.getNumManifolds(); m++) {
            const btPersistentManifold *mf = e_->dispatcher.getManifoldByIndexInternal(m);
            const bool a_is = mf->getBody0() == e_->crucible.get(), b_is = mf->getBody1() == e_->crucible.get();
            if (!a_is && !b_is) continue;
            for (int q = 0; q < mf->getNumContacts(); q++) {
                const btManifoldPoint &pt = mf->getContactPoint(q);
                const Vec3 c = from_bt(a_is ? pt.getPositionWorldOnA() : pt.getPositionWorldOnB());
                const double imp = pt.getAppliedImpulse() * 1e-2;   // kg cm/s -> N s
                const bool wall = std::hypot(c.x, c.y) > R_ - 1.5 && c.z > zc - 1;
                double &slot = wall ? p->wall_impulse_ns : p->bottom_impulse_ns;
                slot = std::max(slot, imp);
            }
        }
        // At rest: every watched live body below the sleep thresholds for
        // their time (checked every 50 ms); then all are put to sleep together.
        if (k % every == every - 1) {
            update_parking();   // the moving bodies' neighbourhood, before any of them can leave it
            if (!e_->floor)
                for (size_t i = watch_from; i < e_->bodies.size(); i++)
                    if (const Body &b = e_->bodies[i]; !b.frozen && b.rb->isActive()) {
                        const Vec3 c = from_bt(b.rb->getWorldTransform().getOrigin());
                        if (std::hypot(c.x, c.y) > R_ + 10) {   // beyond the wall's top: falling outside
                            add_cell_floor();
                            break;
                        }
                    }
            bool slow = true;
            for (size_t i = watch_from; i < e_->bodies.size(); i++)
                if (const Body &b = e_->bodies[i]; !b.frozen && b.rb->getActivationState() != ISLAND_SLEEPING &&
                    (b.rb->getLinearVelocity().length() > btScalar(ep.sleep_lin_mm_s * kU) || b.rb->getAngularVelocity().length() > btScalar(ep.sleep_ang))) {
                    slow = false;
                    break;
                }
            quiet = slow ? quiet + every * dt : 0;
            if (quiet >= ep.sleep_time_s) {
                asleep = true;
                break;
            }
        }
    }
    // At rest, or at the time limit: every live body is put to sleep where it
    // is. A body still rolling or rocking after settle_max_s left awake would
    // be simulated in every later settle, which then
    // ran into the limit too, and the awake set grew (36" charge: from cycle
    // ~200 on every placement took 4 s of simulated time, cycles a minute).
    for (Body &b : e_->bodies)
        if (!b.frozen) {
            b.rb->setActivationState(ISLAND_SLEEPING);
            b.rb->setLinearVelocity(btVector3(0, 0, 0));
            b.rb->setAngularVelocity(btVector3(0, 0, 0));
            w.updateSingleAabb(b.rb.get());   // its last step moved it; asleep, the engine no longer does
        }
    last_asleep_ = asleep;
    sim_s_ += t;
    settles_++;
    timeouts_ += !asleep;
    prot_max_.wall_impulse_ns = std::max(prot_max_.wall_impulse_ns, p->wall_impulse_ns);
    prot_max_.bottom_impulse_ns = std::max(prot_max_.bottom_impulse_ns, p->bottom_impulse_ns);
    refresh_field();
    // Bodies buried below the live depth and asleep become static, so that an
    // island woken by the next nugget stays near the surface (freezing bakes
    // them into the surface under the charge; the top surface stays the same).
    for (size_t i = 0; i < e_->bodies.size(); i++) {
        const Body &b = e_->bodies[i];
        if (!b.frozen && !b.rb->isActive() && buried(i, e_->p.live_depth_mm)) freeze(i);
    }
    retire_buried();
    have_window_ = false;
    *steps = k;
    return t;
}

namespace {

// A nugget as the engine's body: hull vertices about the centre of mass, the
// mass of its silicon, Si friction / restitution, continuous collision for
// the small ones.
std::unique_ptr<btRigidBody> make_body(const std::vector<Vec3> &v, double mass_g, double size_mm, btConvexHullShape *shape,
                                       const EngineParams &ep)
{
    for (const Vec3 &q : v) shape->addPoint(to_bt(q), false);
    shape->recalcLocalAabb();
    shape->setMargin(btScalar(ep.margin_mm * kU));
    // (GJK contacts with the persistent manifold: polyhedral clipping made resting hulls rock)
    const btScalar m = btScalar(mass_g * 1e-3);
    btVector3 inertia;
    shape->calculateLocalInertia(m, inertia);
    btRigidBody::btRigidBodyConstructionInfo ci(m, nullptr, shape, inertia);
    ci.m_friction = btScalar(std::sqrt(kMuSiSi));
    ci.m_restitution = btScalar(std::sqrt(kRestSi));
    std::unique_ptr<btRigidBody> rb(new btRigidBody(ci));
    configure_body(*rb, ep);
    rb->setCcdMotionThreshold(btScalar(0.25 * size_mm * kU));
    rb->setCcdSweptSphereRadius(btScalar(0.2 * size_mm * kU));
    return rb;
}

// The area of a posed hull's faces lying on the wall's inside (all three
// corners within 0.7 mm of it, below the rim; the wall's facets lie up to
// 0.25 mm outside R): a planar contact, where a nugget sticks to the
// crucible in the melt (§1.1). A face that touches along an edge or a corner
// has no area here, nor does a body outside the wall.
double wall_face_area(const std::vector<Vec3> &wv, const std::vector<int> &tri, double R, double rim)
{
    double area = 0;
    for (size_t t = 0; t < tri.size(); t += 3) {
        const Vec3 &a = wv[size_t(tri[t])], &b = wv[size_t(tri[t + 1])], &c = wv[size_t(tri[t + 2])];
        bool on = true;
        for (const Vec3 *q : {&a, &b, &c}) {
            const double r = std::hypot(q->x, q->y);
            on = on && r > R - 0.7 && r < R + 1 && q->z < rim;
        }
        if (!on) continue;
        const Vec3 u{b.x - a.x, b.y - a.y, b.z - a.z}, v{c.x - a.x, c.y - a.y, c.z - a.z};
        area += 0.5 * std::sqrt(std::pow(u.y * v.z - u.z * v.y, 2) + std::pow(u.z * v.x - u.x * v.z, 2) +
                                std::pow(u.x * v.y - u.y * v.x, 2));
    }
    return area;
}

// The engine's body of a nugget turned by yaw about its TCP: the convex hull of
// its mesh (the shape Bullet collides without a decomposition; volume and mass
// are the hull's), its vertices about the centre of mass. tv gets the hull in
// the turned TCP frame, com its centre of mass there.
Body hull_body(const Nugget &n, double yaw, const EngineParams &ep, std::vector<Vec3> *tv, Vec3 *com)
{
    const double cs = std::cos(yaw), sn = std::sin(yaw);
    std::vector<Vec3> turned(n.v.size());
    for (size_t i = 0; i < n.v.size(); i++) turned[i] = {cs * n.v[i].x - sn * n.v[i].y, sn * n.v[i].x + cs * n.v[i].y, n.v[i].z};
    Body b;
    b.id = n.id;
    convex_hull(turned, tv, &b.tri);
    *com = mesh_centre_of_mass(*tv, b.tri);
    for (const Vec3 &q : *tv) b.v.push_back({q.x - com->x, q.y - com->y, q.z - com->z});
    b.volume = mesh_volume(*tv, b.tri);
    b.shape.reset(new btConvexHullShape());
    b.rb = make_body(b.v, b.volume * 2.33e-3, n.size_mm > 0 ? n.size_mm : std::cbrt(b.volume), b.shape.get(), ep);
    return b;
}

}  // namespace

PlaceResult RigidWorld::place(const Nugget &n, double yaw, double x, double y, double z)
{
    release(n, yaw, x, y, z);
    return settle_released();
}

PlaceResult RigidWorld::release(const Nugget &n, double yaw, double x, double y, double z)
{
    if (released_.pending) settle_released();
    PlaceResult res;
    std::vector<Vec3> tv;
    Vec3 com;
    Body b = hull_body(n, yaw, e_->p, &tv, &com);
    double rad = 0;   // the outline's radius about the TCP
    for (const Vec3 &q : tv) rad = std::max(rad, std::hypot(q.x, q.y));
    set_live_window(x - rad, y - rad, x + rad, y + rad, e_->p.place_window_mm, e_->p.live_depth_mm);
    double zmin = 1e18;
    for (const Vec3 &q : tv) zmin = std::min(zmin, q.z);
    // The gripper cannot push a nugget into the wall: inward until the outline clears it (below the rim).
    double tx = x, ty = y;
    for (int k = 0; k < 40; k++) {
        double over = 0;
        for (const Vec3 &q : tv)
            if (z + q.z < depth_) over = std::max(over, std::hypot(tx + q.x, ty + q.y) - (R_ - 0.5));
        const double r = std::hypot(tx + com.x, ty + com.y);
        if (over <= 0 || r < 1e-9) break;
        tx -= (over + 0.2) * (tx + com.x) / r, ty -= (over + 0.2) * (ty + com.y) / r;
    }
    // The descent: from above everything along the vertical through the TCP until
    // the first contact, where the contact force rises through the threshold
    // (rigid bodies, slow approach: within the contact's tolerance).
    const double z_from = std::max(z, std::max<double>(top_, depth_) - zmin + 5), z_to = -150 - zmin;
    btTransform from, to;
    from.setIdentity();
    to.setIdentity();
    from.setOrigin(to_bt({tx + com.x, ty + com.y, z_from + com.z}));
    to.setOrigin(to_bt({tx + com.x, ty + com.y, z_to + com.z}));
    btCollisionWorld::ClosestConvexResultCallback cb(from.getOrigin(), to.getOrigin());
    e_->world.convexSweepTest(b.shape.get(), from, to, cb, 0);
    const double f = cb.hasHit() ? cb.m_closestHitFraction : 1.0;
    res.contact_z = z_from + f * (z_to - z_from);
    // Release a hair above the contact; the engine settles it (and whatever it touches).
    btTransform start;
    start.setIdentity();
    start.setOrigin(to_bt({tx + com.x, ty + com.y, res.contact_z + 0.05 + com.z}));
    b.rb->setWorldTransform(start);
    e_->world.addRigidBody(b.rb.get());
    e_->bodies.push_back(std::move(b));
    e_->bodies.back().rb->setUserIndex(int(e_->bodies.size() - 1));   // the ray tests find the body by it
    released_.pending = true;
    released_.x = x, released_.y = y, released_.z = z, released_.com = com;
    released_.res = res;
    return res;
}

PlaceResult RigidWorld::settle_released()
{
    if (!released_.pending) throw std::logic_error("settle_released: no nugget was released");
    released_.pending = false;
    PlaceResult res = released_.res;
    const double x = released_.x, y = released_.y, z = released_.z;
    const Vec3 com = released_.com;
    Body &me = e_->bodies.back();
    settle(&res.protection, &res.steps);
    const btTransform &T = me.rb->getWorldTransform();
    const Vec3 tcp = from_bt(T * to_bt({-com.x, -com.y, -com.z}));
    res.x = tcp.x, res.y = tcp.y, res.z = tcp.z;
    res.slide_mm = std::hypot(tcp.x - x, tcp.y - y);
    res.fall_mm = z - tcp.z;
    res.tilt_deg = double(T.getRotation().getAngle()) * 180 / kPi;
    if (res.tilt_deg > 180) res.tilt_deg = 360 - res.tilt_deg;
    res.stable = last_asleep_;
    std::vector<Vec3> wv;
    e_->posed(me, &wv);
    res.bottom_z = 1e18;
    for (const Vec3 &q : wv) res.bottom_z = std::min(res.bottom_z, q.z);
    // Contacts at rest: the manifold points of this body (within 0.5 mm).
    for (int m = 0; m < e_->dispatcher.getNumManifolds(); m++) {
        const btPersistentManifold *mf = e_->dispatcher.getManifoldByIndexInternal(m);
        if (mf->getBody0() != me.rb.get() && mf->getBody1() != me.rb.get()) continue;
        int pts = 0;
        bool crucible = mf->getBody0() == e_->crucible.get() || mf->getBody1() == e_->crucible.get();
        for (int q = 0; q < mf->getNumContacts(); q++) {
            const btManifoldPoint &pt = mf->getContactPoint(q);
            if (pt.getDistance() > 0.05) continue;
            pts++;
            const Vec3 c = from_bt(pt.getPositionWorldOnA());
            if (crucible && std::hypot(c.x, c.y) > R_ - 1.5 && c.z > floor_z(R_) - 1) res.wall = true;
        }
        res.contacts += pts;
        res.supports += pts > 0;
    }
    me.origin = Origin::placed;
    res.sticker = state_of(e_->bodies.size() - 1).sticker;
    vol_ += me.volume;
    mass_ += me.volume * 2.33e-3;
    count_++;
    return res;
}

RigidWorld::BodyState RigidWorld::state_of(size_t i) const
{
    const Body &b = e_->bodies[i];
    std::vector<Vec3> wv;
    e_->posed(b, &wv);
    const Vec3 c = from_bt(b.rb->getWorldTransform().getOrigin());
    BodyState s{b.id, b.origin, c.x, c.y, c.z, b.volume, 0, false, false};
    // outside the wall's inside: over the lip or on the cell floor
    s.spilled = std::hypot(c.x, c.y) > R_;
    if (!s.spilled) s.wall_face_mm2 = wall_face_area(wv, b.tri, R_, depth_);
    s.sticker = s.wall_face_mm2 >= kStickerAreaMm2;
    return s;
}

std::vector<RigidWorld::BodyState> RigidWorld::body_states() const
{
    std::vector<BodyState> out;
    out.reserve(e_->bodies.size());
    for (size_t i = 0; i < e_->bodies.size(); i++) out.push_back(state_of(i));
    return out;
}

int RigidWorld::stickers() const
{
    int k = 0;
    for (size_t i = 0; i < e_->bodies.size(); i++) k += state_of(i).sticker;
    return k;
}

int RigidWorld::spilled() const
{
    int k = 0;
    for (size_t i = 0; i < e_->bodies.size(); i++) k += state_of(i).spilled;
    return k;
}

int RigidWorld::top_body(double x, double y) const
{
    // the highest of the four cells height() interpolates between
    const int c = int(std::floor((x + half_) / cell_)), r = int(std::floor((y + half_) / cell_));
    if (c < 0 || r < 0 || c + 1 >= n_ || r + 1 >= n_) return -1;
    size_t best = size_t(r) * n_ + c;
    for (const size_t k : {best + 1, best + size_t(n_), best + size_t(n_) + 1})
        if (h_[k] > h_[best]) best = k;
    return h_id_[best];
}

bool RigidWorld::ray_hit_body(int body, const Vec3 &from, const Vec3 &to, double *frac, Vec3 *normal) const
{
    if (body < 0 || size_t(body) >= e_->bodies.size()) return false;
    const Body &b = e_->bodies[size_t(body)];
    const btTransform inv = b.rb->getWorldTransform().inverse();
    Vec3 n;
    if (!clip_hull(b, e_->p.margin_mm, from_bt(inv * to_bt(from)), from_bt(inv * to_bt(to)), frac, &n)) return false;
    const btVector3 nw = b.rb->getWorldTransform().getBasis() * btVector3(btScalar(n.x), btScalar(n.y), btScalar(n.z));
    *normal = {nw.x(), nw.y(), nw.z()};
    return true;
}

bool RigidWorld::ray_hit(const Vec3 &from, const Vec3 &to, double *frac, Vec3 *normal) const
{
    const btVector3 a = to_bt(from), b = to_bt(to);
    NearestRayHit cb(e_->bodies, e_->p.margin_mm, a, b);
    e_->world.getBroadphase()->rayTest(a, b, cb);
    if (cb.best > 1) return false;
    *frac = cb.best;
    const btVector3 n = cb.normal.normalized();
    *normal = {n.x(), n.y(), n.z()};
    return true;
}

double RigidWorld::mean_level(double r_min, double r_max) const
{
    // The cell asks for the same few levels many times between two settles
    // (every LEVEL on the sim port walks the whole field, ~1 M cells at 36")
    for (const LevelCache &c : level_cache_)
        if (c.version == field_version_ && c.r_min == r_min && c.r_max == r_max) return c.level;
    double s = 0;
    long k = 0;
    for (int r = 0; r < n_; r++)
        for (int c = 0; c < n_; c++) {
            const double x = -half_ + c * cell_, y = -half_ + r * cell_, rr = std::sqrt(x * x + y * y);
            if (rr < r_min || rr > r_max || rr > R_) continue;
            s += h_[size_t(r) * n_ + c], k++;
        }
    const double level = k ? s / double(k) : 0;
    LevelCache &slot = level_cache_[level_cache_next_++ % level_cache_.size()];
    slot = {field_version_, r_min, r_max, level};
    return level;
}

// The TCP height that holds nugget n (turned by yaw, TCP over (x, y)) the
// drop height above the highest point of the surface under its outline.
double RigidWorld::drop_z(const Nugget &n, double yaw, double x, double y) const
{
    const Raster ra = rasterize(n, yaw, 2 * cell_);
    double z = -1e18;
    for (int j = 0; j < ra.rows; j++)
        for (int i = 0; i < ra.cols; i++) {
            const float lo = ra.lo[size_t(j) * ra.cols + i];
            if (!std::isnan(lo)) z = std::max(z, height(x + ra.x0 + i * ra.cell, y + ra.y0 + j * ra.cell) - lo);
        }
    return z + drop_height_mm();
}

PlaceResult RigidWorld::pour(const Nugget &n, double yaw, double x, double y, double r_max)
{
    (void)r_max;
    if (released_.pending) settle_released();   // the drop height is over the settled surface
    const PlaceResult r = place(n, yaw, x, y, drop_z(n, yaw, x, y));
    e_->bodies.back().origin = Origin::discarded;
    return r;
}

int RigidWorld::bulk_fill(Supply kind, double r_min, double r_max, double level, int max, uint64_t seed, uint64_t *next_id,
                          double live_mm, Origin origin)
{
    if (released_.pending) settle_released();
    const bool on_static = live_mm < 0 ? e_->p.pour_on_static : live_mm == 0;
    // the engine's live window (the region widened by kPourMarginMm, live_depth_mm
    // deep), or the top layer under the region alone
    const double margin = live_mm > 0 ? 0 : kPourMarginMm, depth = live_mm > 0 ? live_mm : e_->p.live_depth_mm;
    std::mt19937_64 g(seed * 31 + *next_id);
    auto U = [&](double a, double b) { return std::uniform_real_distribution<double>(a, b)(g); };
    r_max = std::min(r_max, R_ - 8);
    // n x n square regions over the disc's bounding square, each 1.5 x the pitch
    // (overlapping its neighbours by a quarter on each side), visited in rows.
    const int nreg = std::max(1, int(std::ceil(2 * r_max / 120)));
    const double pitch = 2 * r_max / nreg, side = 1.5 * pitch;
    prot_fill_ = Protection{};
    int dropped = 0;
    Nugget pending;                // drawn from the supply, not yet given a spot
    bool has_pending = false;
    while (dropped < max && mean_level(r_min, r_max) < level) {
        const int before = dropped;
        for (int ry = 0; ry < nreg && dropped < max; ry++)
            for (int rx = 0; rx < nreg && dropped < max; rx++) {
                const double cx = -r_max + (rx + 0.5) * pitch, cy = -r_max + (ry + 0.5) * pitch;
                if (on_static) freeze_resting();
                else set_live_window(cx - side / 2, cy - side / 2, cx + side / 2, cy + side / 2, margin, depth);
                // One batch per region: nuggets side by side from the drop height (a
                // rain from the bin), each outline clear of the others and of the
                // wall, then the engine settles them together.
                std::vector<std::pair<Nugget, Vec3>> batch;   // nugget, (x, y, outline radius)
                for (int tries = 0; tries < 200 && int(batch.size()) < kBatchMax && dropped + int(batch.size()) < max; tries++) {
                    if (!has_pending) pending = make_nugget(seed, (*next_id)++, kind, shape_), has_pending = true;
                    double rad = 0;
                    for (const Vec3 &q : pending.v) rad = std::max(rad, std::hypot(q.x, q.y));
                    const double px = cx + U(-side / 2, side / 2), py = cy + U(-side / 2, side / 2), rr = std::hypot(px, py);
                    if (rr < r_min || rr > r_max || rr + rad > R_ - 2) continue;
                    bool clear = true;
                    for (auto &s : batch) clear = clear && std::hypot(s.second.x - px, s.second.y - py) > s.second.z + rad + 3;
                    if (!clear) continue;
                    batch.push_back({pending, {px, py, rad}});
                    has_pending = false;
                }
                if (batch.empty()) continue;
                for (auto &s : batch) {
                    const Nugget &n = s.first;
                    const double yaw = U(0, 2 * kPi), sx = s.second.x, sy = s.second.y;
                    // Posed at the drop height over its own outline, added without a settle.
                    const double z = drop_z(n, yaw, sx, sy);
                    std::vector<Vec3> tv;
                    Vec3 com;
                    Body b = hull_body(n, yaw, e_->p, &tv, &com);
                    b.origin = origin;
                    btTransform T;
                    T.setIdentity();
                    T.setOrigin(to_bt({sx + com.x, sy + com.y, z + com.z}));
                    b.rb->setWorldTransform(T);
                    e_->world.addRigidBody(b.rb.get());
                    e_->bodies.push_back(std::move(b));
                    e_->bodies.back().rb->setUserIndex(int(e_->bodies.size() - 1));
                    vol_ += e_->bodies.back().volume;
                    mass_ += e_->bodies.back().volume * 2.33e-3;
                    count_++;
                    dropped++;
                }
                Protection p;
                int steps;
                settle(&p, &steps, !on_static && e_->p.settle_on_batch ? e_->bodies.size() - batch.size() : 0);
                prot_fill_.wall_impulse_ns = std::max(prot_fill_.wall_impulse_ns, p.wall_impulse_ns);
                prot_fill_.bottom_impulse_ns = std::max(prot_fill_.bottom_impulse_ns, p.bottom_impulse_ns);
            }
        if (dropped == before) break;
    }
    if (has_pending) (*next_id)--;   // drawn last and not poured: the next caller gets it
    return dropped;
}

void RigidWorld::shake(double accel_g, double seconds)
{
    if (released_.pending) settle_released();
    // Every live body gets the crucible's horizontal acceleration a sin(w t)
    // (the frame of a crucible shaken at 10 Hz), then the charge settles.
    set_live_window(-R_, -R_, R_, R_, 0, 1e9);   // the whole charge, down to the bottom
    btDiscreteDynamicsWorld &w = e_->world;
    const double f = 10, a = accel_g * 9810 * kU;
    const double dt = e_->p.step_s;
    for (double t = 0; t < seconds; t += dt) {
        const double ax = a * std::sin(2 * kPi * f * t), ay = a * std::cos(2 * kPi * f * t * 0.7);
        for (Body &b : e_->bodies)
            if (!b.frozen) {
                b.rb->activate(true);
                b.rb->applyCentralForce(btVector3(btScalar(ax), btScalar(ay), 0) / b.rb->getInvMass());
            }
        w.stepSimulation(btScalar(dt), 0, btScalar(dt));
    }
    Protection p;
    int steps;
    settle(&p, &steps);
}

const std::vector<uint8_t> &RigidWorld::section() const
{
    section_.assign(size_t(zrows_) * n_, 0);
    const int mid_row = (n_ - 1) / 2;
    std::vector<Vec3> wv;
    Footprint f;
    for (const Body &b : e_->bodies) {
        e_->posed(b, &wv);
        raster_on_grid(wv, b.tri, -half_, cell_, &f);
        const int j = mid_row - f.r0;
        if (j < 0 || j >= f.rows) continue;
        for (int i = 0; i < f.cols; i++) {
            const size_t k = size_t(j) * f.cols + i;
            const int wc = f.c0 + i;
            if (std::isnan(f.lo[k]) || wc < 0 || wc >= n_) continue;
            for (int zr = std::max(0, int(f.lo[k] / 2)); zr <= int(f.hi[k] / 2) && zr < zrows_; zr++) section_[size_t(zr) * n_ + wc] = 1;
        }
    }
    return section_;
}

double RigidWorld::crucible_volume_to(double level) const
{
    // Slices of 0.5 mm: the disc inside the profile at each height (cylinder above the rim).
    double v = 0;
    const double dz = 0.5;
    for (double z = dz / 2; z < level; z += dz) {
        double lo = 0, hi = R_;
        if (floor_z(R_) <= z) lo = hi;
        for (int it = 0; it < 40 && hi - lo > 1e-4; it++) {   // the radius where the floor reaches z
            const double m = (lo + hi) / 2;
            (floor_z(m) < z ? lo : hi) = m;
        }
        v += kPi * lo * lo * std::min(dz, level - (z - dz / 2));
    }
    return v;
}

std::vector<double> RigidWorld::slab_density() const
{
    std::vector<double> s(size_t(zrows_ / 5) + 1, 0.0);
    for (const Body &b : e_->bodies)
        e_->columns_inside(b, half_, cell_, R_, [&](double lo, double hi) {
            for (int q = std::max(0, int(lo / slab_)); q <= int(hi / slab_) && q < int(s.size()); q++) {
                const double a = std::max(lo, q * slab_), c = std::min(hi, (q + 1) * slab_);
                if (c > a) s[size_t(q)] += (c - a) * cell_ * cell_;
            }
        });
    for (size_t q = 0; q < s.size(); q++) {
        const double cv = crucible_volume_to((q + 1) * slab_) - crucible_volume_to(q * slab_);
        s[q] = cv > 0 ? s[q] / cv : 0;
    }
    return s;
}

double RigidWorld::density_pct() const
{
    if (density_version_ == field_version_) return density_cache_;
    density_version_ = field_version_;
    return density_cache_ = density_now();
}

double RigidWorld::density_now() const
{
    const double L = mean_level(0, R_);
    const double cv = crucible_volume_to(L);
    if (cv <= 0) return 0;
    double si = 0;
    for (const Body &b : e_->bodies) {
        btVector3 lo, hi;
        b.rb->getAabb(lo, hi);
        const double r_out = std::max({std::hypot(lo.x(), lo.y()), std::hypot(hi.x(), hi.y()), std::hypot(lo.x(), hi.y()),
                                       std::hypot(hi.x(), lo.y())}) / kU;
        if (hi.z() / kU <= L && r_out <= R_ - 1) { si += b.volume; continue; }
        if (lo.z() / kU >= L) continue;
        e_->columns_inside(b, half_, cell_, R_, [&](double zlo, double zhi) {
            si += std::max(0.0, std::min(zhi, L) - zlo) * cell_ * cell_;
        });
    }
    return 100 * si / cv;
}

}  // namespace sim
}  // namespace racs
