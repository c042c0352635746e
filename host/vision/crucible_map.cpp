#include "vision/crucible_map.h"

#include <racs/grid.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace racs {

Grid crucible_map_empty(const Config &c)
{
    const double R = c.crucible_in * 25.4 / 2;
    const int n = int(std::ceil(2 * R / c.sga_cell_mm)) + 1;
    Grid g(n, n, c.sga_cell_mm);
    g.x0_mm = g.y0_mm = -R;
    return g;
}

bool crucible_scan_is_global(const Config &c, const Grid &s)
{
    const double R = c.crucible_in * 25.4 / 2;
    return s.x0_mm <= -R + 1e-6 && s.x_of(s.cols - 1) >= R - s.cell_mm && s.y0_mm <= -R + 1e-6 &&
           s.y_of(s.rows - 1) >= R - s.cell_mm;
}

void crucible_map_apply(const Config &c, Grid &map, const Grid &s, bool global)
{
    if (map.empty()) map = crucible_map_empty(c);
    long rc;
    if (global) {
        rc = racs_grid_resample(s.z.data(), s.cols, s.rows, s.x0_mm, s.y0_mm, s.cell_mm, map.z.data(), map.cols, map.rows,
                                map.x0_mm, map.y0_mm, map.cell_mm);
    } else {
        // Only the map columns under the band take part: a local scan costs its band, not the crucible.
        const int c0 = std::max(0, int(std::floor((s.x0_mm - map.x0_mm) / map.cell_mm)) - 1);
        const int c1 = std::min(map.cols - 1, int(std::ceil((s.x_of(s.cols - 1) - map.x0_mm) / map.cell_mm)) + 1);
        if (c1 < c0) return;
        // libracs patches a whole grid: the columns c0..c1 as a grid of their own, then back.
        Grid part(c1 - c0 + 1, map.rows, map.cell_mm);
        part.x0_mm = map.x_of(c0);
        part.y0_mm = map.y0_mm;
        for (int r = 0; r < map.rows; r++)
            std::copy_n(&map.z[size_t(r) * map.cols + c0], part.cols, &part.z[size_t(r) * part.cols]);
        rc = racs_grid_patch(part.z.data(), part.cols, part.rows, part.x0_mm, part.y0_mm, part.cell_mm, s.z.data(), s.cols,
                             s.rows, s.x0_mm, s.y0_mm, s.cell_mm);
        if (rc >= 0)
            for (int r = 0; r < map.rows; r++)
                std::copy_n(&part.z[size_t(r) * part.cols], part.cols, &map.z[size_t(r) * map.cols + c0]);
    }
    if (rc < 0) throw std::runtime_error(std::string("crucible map update: ") + racs_strerror(int(rc)));
}

}  // namespace racs
