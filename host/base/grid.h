// grid.h - a height matrix on a regular xy grid (row-major, NaN = not seen),
// the currency between the scanners and the packer: the nugget's lower surface
// (NGA) and the crucible's current surface (SGA), both at cell_mm resolution.
//
// It is libracs' grid as its grid and file functions take it (racs/grid.h,
// racs/gridio.h: double z[ny][nx], NaN = unknown, x0/y0 the centre of cell
// (0, 0), cell size), so the host hands g.z.data(), g.cols, g.rows, g.x0_mm,
// g.y0_mm, g.cell_mm to them with no copy. The one other form at the host
// boundary is the packer's (racs/pack.h: float heights with a wall mask):
// plan/vte_planner.cpp makes it, and only there.
#pragma once
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

namespace racs {

struct Grid {
    int cols = 0, rows = 0;
    double cell_mm = 1.0;
    double x0_mm = 0, y0_mm = 0;   // centre of cell (0,0) in the grid's frame
    std::vector<double> z;         // rows*cols heights in mm, NaN where unknown

    Grid() = default;
    Grid(int c, int r, double cell, double fill = NAN) : cols(c), rows(r), cell_mm(cell), z(size_t(c) * r, fill) {}
    double &at(int col, int row) { return z[size_t(row) * cols + col]; }
    double at(int col, int row) const { return z[size_t(row) * cols + col]; }
    bool empty() const { return z.empty(); }
    double x_of(int col) const { return x0_mm + col * cell_mm; }
    double y_of(int row) const { return y0_mm + row * cell_mm; }
    bool operator==(const Grid &o) const;
};

// Grids and arrays as files other tools open: libracs' .npy (little-endian
// float64, C order, NaN = unknown; numpy.load reads it) and, for a grid, its
// JSON sidecar NAME.npy.json (nx, ny, x0_mm, y0_mm, cell_mm: racs/gridio.h).
// The bytes are made by libracs' own writer, and handed back so the run
// directory can write them atomically. Throws std::runtime_error.
struct GridFiles {
    std::string npy, sidecar;
};
GridFiles grid_to_npy(const Grid &g);
std::string array_to_npy(const std::vector<float> &a, int rows, int cols);
// Reads PATH (.npy) and PATH.json; throws naming the file when either is missing or malformed.
Grid grid_read_npy(const std::string &path);

}  // namespace racs
