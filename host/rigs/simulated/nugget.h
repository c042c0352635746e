// nugget.h - the simulated cell's nugget supply (random polyhedra drawn from
// the appendix H mass distribution, full 3-D) and what a
// placement or pour reports: the types the world, the renderer and the sim
// port share.
#pragma once
#include <cstdint>
#include <random>
#include <string>
#include <vector>

namespace racs {
namespace sim {

struct Vec3 { double x, y, z; };

// A polyhedron (NuggetShape) in the gripper frame: the TCP (suction cup on
// the top) is the origin, z up.
// The gripper's largest nugget (§4.3.3): no nugget of the supply is larger.
constexpr double kNuggetMaxSizeMm = 76;

struct Nugget {
    uint64_t id = 0;
    std::vector<Vec3> v;                     // vertices
    std::vector<int> tri;                    // triangles, 3 indices each, outward
    double volume_mm3 = 0, mass_g = 0, size_mm = 0;
};

// Column raster of a nugget at a yaw about the TCP: for each cell the lowest
// and highest surface point (TCP-relative z), NaN outside the outline.
struct Raster {
    int cols = 0, rows = 0;
    double cell = 1, x0 = 0, y0 = 0;         // centre of cell (0, 0), TCP-relative
    std::vector<float> lo, hi;
    double com_x = 0, com_y = 0;             // centre of mass of the columns
};

enum class Supply { bulk_small, bulk_all, wall, crown };

// Where a body of the charge came from: the crucible-protection figures say
// which placements or pours left the stickers and the spills.
enum class Origin : uint8_t { placed, discarded, bed, center, ring, pour };
constexpr int kOrigins = 6;
const char *origin_name(Origin o);   // "placed", "discarded", "bed", "center", "ring", "pour"

// The solid a nugget is drawn as. Both start from the same flattened
// ellipsoid (axes 1 : 0.6-1 : 0.4-0.8, the same draw for the same id).
//   dented:  a star-shaped, generally non-convex icosphere (42 vertices with
//            dents); the engine collides and weighs its convex hull, a
//            rounded solid ~12 % larger than the mesh that has the drawn mass.
//   angular: a fracture chunk, convex with flat faces: the box of those axes
//            cut by 4-8 random planes; the engine's body is the mesh itself
//            (docs/demo.md, "Nugget shape").
enum class NuggetShape { dented, angular };
const char *shape_name(NuggetShape s);                              // "dented", "angular"
bool parse_nugget_shape(const std::string &name, NuggetShape *out);   // false: not a shape's name

// Draws nugget `id` of a supply class (deterministic from seed, id, kind and
// shape; the mass is the same draw for both shapes).
Nugget make_nugget(uint64_t seed, uint64_t id, Supply kind, NuggetShape shape = NuggetShape::dented);
Raster rasterize(const Nugget &n, double yaw_rad, double cell_mm);

// Crucible protection over one placement or pour (§1.1): the largest contact
// impulse any nugget gave the wall / the bottom, and the wall nuggets resting
// with a planar face on the wall ("stickers").
struct Protection {
    double wall_impulse_ns = 0, bottom_impulse_ns = 0;
};

struct PlaceResult {
    double x = 0, y = 0, z = 0;              // where the TCP came to rest (SGA frame)
    double slide_mm = 0;                     // horizontal travel of the TCP while settling (incl. wall push)
    double fall_mm = 0;                      // commanded z minus resting z (< 0: the plan was below the surface)
    double contact_z = 0;                    // TCP z where the lowering met the contact force threshold (release)
    double tilt_deg = 0;                     // rotation while settling (angle of the rotation from the commanded pose)
    double bottom_z = 0;                     // lowest point of the nugget at rest
    int contacts = 0;                        // contact points at rest (within 0.5 mm, the crucible included)
    int supports = 0;                        // bodies it touches at rest (the crucible counts as one)
    int steps = 0;                           // engine steps of the settle
    bool stable = false;                     // the settle ended with everything at rest (asleep)
    bool wall = false;                       // one of its contacts is on the crucible wall (leaning / wedged)
    bool sticker = false;                    // it rests with a planar face on the wall
    Protection protection;                   // peak impulses while lowering and settling
};

}  // namespace sim
}  // namespace racs
