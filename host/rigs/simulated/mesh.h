// mesh.h - triangle-mesh geometry the simulated world shares between the
// nugget supply, the engine's bodies and the measurements: volume, centre of
// mass, convex hull, and the column raster (per cell the lowest and highest
// surface point seen from above).
#pragma once
#include "rigs/simulated/nugget.h"

#include <vector>

namespace racs {
namespace sim {

double mesh_volume(const std::vector<Vec3> &v, const std::vector<int> &tri);           // closed, outward
Vec3 mesh_centre_of_mass(const std::vector<Vec3> &v, const std::vector<int> &tri);     // uniform density
// The convex hull of a point set as outward triangles (Bullet's btConvexHullComputer).
void convex_hull(const std::vector<Vec3> &pts, std::vector<Vec3> *v, std::vector<int> *tri);

// Column raster of triangles: cell (i, j) of a cols x rows window has its
// centre at (bx + (c0 + i) cell, by + (r0 + j) cell); lo and hi start NaN (no
// surface) and get the lowest / highest z of the triangles over the centre.
void raster_triangles(const std::vector<Vec3> &v, const std::vector<int> &tri, double bx, double by, int c0, int r0,
                      double cell, int cols, int rows, float *lo, float *hi);

// A posed mesh on a square world grid whose cell (c, r) has its centre at
// (gx0 + c cell, gx0 + r cell): the window it covers and its raster there.
struct Footprint {
    int c0 = 0, r0 = 0, cols = 0, rows = 0;
    std::vector<float> lo, hi;
};
void raster_on_grid(const std::vector<Vec3> &v, const std::vector<int> &tri, double gx0, double cell, Footprint *f);

}  // namespace sim
}  // namespace racs
