// crucible_body.h - the crucible as the engine's static body: a compound of
// convex pieces (slabs of the rounded bottom, boxes of the cylinder wall)
// instead of a triangle mesh. A nugget on the floor touches a few large
// convex pieces (convex-convex, its own manifold each) where it touched
// dozens of small triangles (convex-triangle per triangle), which is where
// the time of a charge went.
#pragma once
#include <functional>
#include <memory>
#include <vector>

class btCollisionShape;
class btCompoundShape;

namespace racs {
namespace sim {

struct CrucibleBody {
    std::vector<std::unique_ptr<btCollisionShape>> pieces;
    std::unique_ptr<btCompoundShape> shape;
    int bottom_pieces = 0, wall_pieces = 0;
    double max_gap_mm = 0;      // the largest deviation of a piece's face from the true surface
};

// The inside of a crucible of radius R (mm) whose bottom is floor_z(r) for
// 0 <= r <= R and whose wall rises from floor_z(R) to the rim: the bottom in
// rings whose chord stays within tol_mm of the profile, each ring in sectors
// whose chord stays within tol_mm of the circle, every piece a slab
// thickness_mm thick behind the surface; the wall in boxes whose inner faces
// are tangent to the cylinder. margin_mm is the engine's collision margin.
void build_crucible(const std::function<double(double)> &floor_z, double R, double rim, double thickness_mm,
                    double tol_mm, double margin_mm, CrucibleBody *out);

}  // namespace sim
}  // namespace racs
