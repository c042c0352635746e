// system.rigid_world: the Bullet charge (rigs/simulated/rigid_world.h) on a
// few bodies, small enough for make test: the crucible's CZ shape and volume,
// a tilted cube lowered onto a flat floor tips onto its face (and stays on its
// edge when the settle's time limit is shorter than the tipping), a nugget
// commanded into the wall is held inside it, a pour over the lip spills onto
// the cell floor (not a sticker), the angular nugget shape is a
// closed convex solid of the dented one's mass, and the same placements give
// bit-identical rest poses (fixed step, fixed order, one thread).
#include "host_check.h"
#include "rigs/simulated/mesh.h"
#include "rigs/simulated/rigid_world.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

using namespace racs;

namespace {

sim::Nugget box_nugget(double a)
{
    const double h = a / 2;
    sim::Nugget c;
    c.v = {{-h, -h, -a}, {h, -h, -a}, {h, h, -a}, {-h, h, -a}, {-h, -h, 0}, {h, -h, 0}, {h, h, 0}, {-h, h, 0}};
    c.tri = {0, 2, 1, 0, 3, 2, 4, 5, 6, 4, 6, 7, 0, 1, 5, 0, 5, 4, 1, 2, 6, 1, 6, 5, 2, 3, 7, 2, 7, 6, 3, 0, 4, 3, 4, 7};
    c.volume_mm3 = a * a * a;
    c.mass_g = c.volume_mm3 * 2.33e-3;
    c.size_mm = a;
    return c;
}

// A 40 mm cube turned 20 degrees about x (resting on an edge when lowered onto a floor).
sim::Nugget tilted_cube()
{
    sim::Nugget cube = box_nugget(40);
    const double a = 20 * M_PI / 180;
    for (sim::Vec3 &q : cube.v) {
        const double y = q.y, z = q.z + 20;
        q = {q.x, std::cos(a) * y - std::sin(a) * z, std::sin(a) * y + std::cos(a) * z - 20};
    }
    return cube;
}

std::vector<double> charge(uint64_t seed)
{
    sim::RigidWorld w(12, 140, 1.0, 100);
    std::vector<double> out;
    for (int i = 0; i < 4; i++) {
        const sim::Nugget n = sim::make_nugget(seed, uint64_t(i + 1), sim::Supply::wall);
        const sim::PlaceResult r = w.place(n, 0.7 * i, 30.0 * (i % 2) - 15, 20.0 * (i / 2) - 10, 120);
        out.insert(out.end(), {r.x, r.y, r.z, r.tilt_deg, r.contact_z});
    }
    out.push_back(w.density_pct());
    return out;
}

// A 60 mm bed poured and six nuggets placed over it, with or without parking
// (park_margin_mm: far frozen bodies out of the engine): rest poses, each
// placement's settle drop, then the density.
std::vector<double> bed_and_placements(double park_mm)
{
    sim::EngineParams ep;
    ep.park_margin_mm = park_mm;
    sim::RigidWorld w(12, 140, 1.0, 100, sim::Bottom::cz_rounded, ep);
    uint64_t id = 1;
    w.bulk_fill(sim::Supply::bulk_all, 0, w.radius(), 60, 150, 5, &id);
    std::vector<double> out;
    for (int i = 0; i < 6; i++) {
        const double a = i * 1.047, r = i % 2 ? 90 : 30;
        const sim::Nugget n = sim::make_nugget(5, 1000 + uint64_t(i), sim::Supply::wall);
        const sim::PlaceResult p = w.place(n, 0.5 * i, r * std::cos(a), r * std::sin(a), 130);
        out.insert(out.end(), {p.x, p.y, p.z, p.contact_z - p.z});
    }
    out.push_back(w.density_pct());
    return out;
}

}  // namespace

int main()
{
    {
        // The CZ bottom: flat at the axis, rising to the wall tangent, and the
        // crucible's volume to the rim less than the cylinder's.
        sim::RigidWorld w(18, 356, 1.0, 100);
        const double R = w.radius();
        CHECK(std::abs(w.floor_z(0)) < 1e-9);
        CHECK_MSG(w.floor_z(R) > 90 && w.floor_z(R) < 100, "wall tangent at %.1f mm", w.floor_z(R));
        for (double r = 10; r <= R; r += 10) CHECK(w.floor_z(r) >= w.floor_z(r - 10));
        const double cyl = M_PI * R * R * 356, v = w.crucible_volume_to(356);
        CHECK_MSG(v < cyl && v > 0.85 * cyl, "crucible %.0f vs cylinder %.0f mm3", v, cyl);
        CHECK(std::abs(w.height(0, 0)) < 0.6 && std::abs(w.height(R + 5, 0) - 356) < 1e-9);
        CHECK(w.density_pct() == 0 && sim::RigidWorld::engine().rfind("Bullet ", 0) == 0);
    }
    {
        // A 40 mm cube turned 20 degrees about x, lowered onto a flat floor: the
        // descent stops at its lowest edge, then it tips onto its face.
        sim::RigidWorld w(12, 140, 1.0, 100, sim::Bottom::flat);
        const sim::PlaceResult r = w.place(tilted_cube(), 0, 0, 0, 100);
        CHECK_MSG(r.stable && !r.wall && !r.sticker, "stable %d wall %d sticker %d", r.stable, r.wall, r.sticker);
        CHECK_MSG(std::abs(r.tilt_deg - 20) < 3.0, "tilted back by %.2f deg", r.tilt_deg);
        CHECK_MSG(std::abs(r.bottom_z) < 0.6, "bottom %.2f", r.bottom_z);
        CHECK_MSG(r.contact_z > r.z, "the first contact (an edge) holds the TCP higher: %.2f vs %.2f", r.contact_z, r.z);
        CHECK_MSG(std::abs(w.height(r.x, r.y) - 40) < 0.8, "top %.2f", w.height(r.x, r.y));
        // the hull is kept in single precision (btVector3): 0.013 % off here
        CHECK_MSG(std::abs(w.nugget_volume() - 64000) < 64 && w.nuggets() == 1, "volume %.1f", w.nugget_volume());
        CHECK(r.protection.bottom_impulse_ns > 0 && r.protection.wall_impulse_ns == 0);
    }
    {
        // The ray tests: a 40 mm cube resting on a flat floor is hit on its
        // top face (40 mm over its hull's bottom, plus the engine's 0.1 mm
        // margin) from above, the
        // floor beside it; a segment ending above it misses; one starting
        // inside it is a hit at its start.
        sim::RigidWorld w(12, 140, 1.0, 100, sim::Bottom::flat);
        const sim::PlaceResult r = w.place(box_nugget(40), 0, 0, 0, 100);
        double f = -1;
        sim::Vec3 n{};
        const sim::Vec3 above{r.x + 5, r.y + 5, 100};
        const double top = r.bottom_z + 40 + 0.1;
        CHECK_MSG(w.ray_hit(above, {r.x + 5, r.y + 5, 0}, &f, &n) && std::abs(100 * (1 - f) - top) < 0.01 && n.z > 0.999,
                  "cube top at %.3f mm (want %.3f), normal z %.3f", 100 * (1 - f), top, n.z);
        CHECK(w.ray_hit_body(0, above, {r.x + 5, r.y + 5, 0}, &f, &n) && std::abs(100 * (1 - f) - top) < 0.01);
        CHECK(!w.ray_hit(above, {r.x + 5, r.y + 5, 60}, &f, &n));
        CHECK(w.ray_hit({r.x, r.y, 20}, {r.x, r.y, 100}, &f, &n) && f == 0);
        CHECK_MSG(w.ray_hit({r.x + 60, r.y, 100}, {r.x + 60, r.y, -10}, &f, &n) && std::abs(100 - 110 * f) < 0.5 && n.z > 0.99,
                  "floor at %.3f mm", 100 - 110 * f);
    }
    {
        // settle_max_s ends a settle: given 20 ms the same cube is put to sleep
        // on its edge (a timeout, counted), not tipped onto its face.
        sim::EngineParams ep;
        ep.settle_max_s = 0.02;
        sim::RigidWorld w(12, 140, 1.0, 100, sim::Bottom::flat, ep);
        const sim::PlaceResult r = w.place(tilted_cube(), 0, 0, 0, 100);
        CHECK_MSG(!r.stable && w.settle_timeouts() == 1 && r.steps <= 10, "stable %d timeouts %d steps %d", r.stable,
                  w.settle_timeouts(), r.steps);
        CHECK_MSG(r.tilt_deg < 5 && r.contact_z - r.z < 1, "tilted %.2f deg, %.2f mm under its contact", r.tilt_deg,
                  r.contact_z - r.z);
    }
    {
        // A nugget commanded half into the wall is held inside it.
        sim::RigidWorld w(12, 140, 1.0, 100);
        const sim::Nugget n = sim::make_nugget(7, 3, sim::Supply::wall);
        const double R = w.radius();
        const sim::PlaceResult r = w.place(n, 0, R - 5, 0, 100);
        CHECK_MSG(r.x < R - 5 && r.slide_mm > 0, "pushed in: x %.1f of R %.1f", r.x, R);
        CHECK(w.height(R + 5, 0) == w.depth());
    }
    {
        // The angular shape (a box cut by random planes): closed and outward,
        // convex (its own hull), the TCP on the top over the outline's centre,
        // the dented draw's mass unless the 76 mm cap cut it, the same twice.
        int open = 0, concave = 0, tcp = 0, mass = 0, capped = 0, faces_min = 1000;
        const sim::Supply kinds[4] = {sim::Supply::bulk_small, sim::Supply::bulk_all, sim::Supply::wall, sim::Supply::crown};
        for (uint64_t id = 1; id <= 200; id++) {
            const sim::Supply kind = kinds[id % 4];
            const sim::Nugget a = sim::make_nugget(3, id, kind, sim::NuggetShape::angular);
            const sim::Nugget d = sim::make_nugget(3, id, kind);
            std::vector<int> edges(a.v.size() * a.v.size(), 0);   // directed edge counts
            for (size_t t = 0; t < a.tri.size(); t += 3)
                for (int k = 0; k < 3; k++) edges[size_t(a.tri[t + k]) * a.v.size() + size_t(a.tri[t + (k + 1) % 3])]++;
            for (size_t i = 0; i < a.v.size(); i++)
                for (size_t j = 0; j < a.v.size(); j++) open += edges[i * a.v.size() + j] != edges[j * a.v.size() + i];
            std::vector<sim::Vec3> hv;
            std::vector<int> ht;
            sim::convex_hull(a.v, &hv, &ht);
            const double vol = sim::mesh_volume(a.v, a.tri);
            concave += !(vol > 0 && std::abs(vol - sim::mesh_volume(hv, ht)) < 1e-3 * vol);
            double x0 = 1e9, x1 = -1e9, y0 = 1e9, y1 = -1e9, z1 = -1e9;
            for (const sim::Vec3 &q : a.v) x0 = std::min(x0, q.x), x1 = std::max(x1, q.x), y0 = std::min(y0, q.y), y1 = std::max(y1, q.y), z1 = std::max(z1, q.z);
            tcp += std::abs(x0 + x1) > 1e-6 || std::abs(y0 + y1) > 1e-6 || std::abs(z1) > 1e-9 || a.size_mm > sim::kNuggetMaxSizeMm + 1e-6;
            const bool cap = a.size_mm > sim::kNuggetMaxSizeMm - 1e-6 || d.size_mm > sim::kNuggetMaxSizeMm - 1e-6;
            capped += cap;
            mass += !cap && std::abs(a.mass_g - d.mass_g) > 1e-9 * d.mass_g;
            faces_min = std::min(faces_min, int(a.tri.size() / 3));
            const sim::Nugget again = sim::make_nugget(3, id, kind, sim::NuggetShape::angular);
            CHECK(again.v.size() == a.v.size() && again.tri == a.tri && again.mass_g == a.mass_g);
        }
        CHECK_MSG(open == 0 && concave == 0 && tcp == 0 && mass == 0, "angular: %d open edges, %d not convex, %d off the TCP rule, %d off the mass",
                  open, concave, tcp, mass);
        CHECK_MSG(faces_min >= 12, "angular: fewest triangles %d", faces_min);
        printf("rigid_world: 200 angular nuggets closed, convex, TCP on top, the dented mass (%d capped), >= %d triangles\n", capped, faces_min);
    }
    {
        // A pour over the lip spills: what rolls over the rim comes to rest on
        // the cell floor (not falling for ever, which held every settle at its
        // time limit), is no part of the charge and no sticker, and every body
        // says where it came from.
        sim::RigidWorld w(12, 15, 1.0, 100, sim::Bottom::flat);
        uint64_t id = 1;
        const int n = w.bulk_fill(sim::Supply::bulk_all, 0, w.radius(), 45, 300, 9, &id, -1, sim::Origin::ring);
        const std::vector<sim::RigidWorld::BodyState> bs = w.body_states();
        const double R = w.radius();
        int spilled = 0, on_floor = 0, stickers = 0, wrong_origin = 0, outside_counted = 0;
        for (const auto &b : bs) {
            spilled += b.spilled;
            stickers += b.sticker;
            wrong_origin += b.origin != sim::Origin::ring;
            const double r = std::hypot(b.x, b.y);
            CHECK_MSG(b.spilled == (r > R), "body %llu at r %.1f: spilled %d", (unsigned long long)b.id, r, b.spilled);
            on_floor += r > R + 10 + sim::kNuggetMaxSizeMm && b.z < -100 + sim::kNuggetMaxSizeMm;
            outside_counted += b.spilled && (b.sticker || b.wall_face_mm2 > 0);
        }
        CHECK_MSG(int(bs.size()) == n && n == w.nuggets() && wrong_origin == 0, "%d bodies of %d poured, %d not tagged ring",
                  int(bs.size()), n, wrong_origin);
        CHECK_MSG(spilled > 0 && spilled == w.spilled() && stickers == w.stickers() && outside_counted == 0,
                  "spilled %d (world %d), stickers %d (world %d), %d outside counted", spilled, w.spilled(), stickers, w.stickers(),
                  outside_counted);
        // the far ones lie on the floor: nothing is left falling or asleep in mid-air
        int far = 0;
        for (const auto &b : bs) far += std::hypot(b.x, b.y) > R + 10 + sim::kNuggetMaxSizeMm;
        CHECK_MSG(far == on_floor, "%d bodies far outside, %d of them on the floor", far, on_floor);
        printf("rigid_world: %d poured over a 15 mm tray's lip (level %.1f mm), %d spilled (%d on the floor), %d stickers\n", n,
               w.mean_level(0, R), spilled, on_floor, stickers);
    }
    {
        // Determinism: the same seed gives the same charge, to the bit.
        const std::vector<double> a = charge(3), b = charge(3);
        CHECK(a == b);
        printf("rigid_world: 4 nuggets, rest z %.3f %.3f %.3f %.3f, identical twice: %d\n", a[2], a[7], a[12], a[17], int(a == b));
    }
    {
        // Parking: frozen bodies far from the settle leave the engine. The
        // parked run is deterministic by itself, and its charge is the same
        // physics: as dense within 2 points (the broadphase then orders the
        // contacts differently, so not to the bit; measured 46.63 % against
        // 46.28 %) and its placements settle as far on average within 25 mm
        // (the mean settle drop below the first contact: 52 against 48 mm; a
        // body falling through a missing neighbour would sink to the floor).
        const std::vector<double> off = bed_and_placements(0), on = bed_and_placements(25), again = bed_and_placements(25);
        CHECK(on == again);
        double d_on = 0, d_off = 0;
        for (int i = 0; i < 6; i++) d_on += on[4 * i + 3] / 6, d_off += off[4 * i + 3] / 6;
        CHECK_MSG(std::abs(d_on - d_off) < 25, "mean settle drop %.1f mm parked, %.1f mm not", d_on, d_off);
        CHECK_MSG(std::abs(on.back() - off.back()) < 2, "density %.2f %% parked, %.2f %% not", on.back(), off.back());
        printf("rigid_world: bed + 6 placements, density %.2f %% parked (margin 25 mm), %.2f %% not; mean settle drop %.1f / %.1f mm\n",
               on.back(), off.back(), d_on, d_off);
    }
    return check_exit("system.rigid_world");
}
