#include "lowest_fit.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

namespace racs {

Placement LowestFitPlanner::plan(const Grid &C, const Grid &L)
{
    if (C.empty() || L.empty()) throw std::runtime_error("planner needs a crucible map and a nugget scan");
    if (std::fabs(C.cell_mm - L.cell_mm) > 1e-9)
        throw std::runtime_error("crucible and nugget grids differ in resolution");
    // The nugget's known cells as offsets from the TCP, in crucible cells.
    struct Cell { int dc, dr; float z; };
    std::vector<Cell> cells;
    float lmin = std::numeric_limits<float>::infinity();
    const int oc = int(std::lround(L.x0_mm / L.cell_mm)), orr = int(std::lround(L.y0_mm / L.cell_mm));
    for (int r = 0; r < L.rows; r++)
        for (int c = 0; c < L.cols; c++)
            if (!std::isnan(L.at(c, r))) {
                cells.push_back({oc + c, orr + r, float(L.at(c, r))});
                lmin = std::min(lmin, float(L.at(c, r)));
            }
    if (cells.empty()) throw std::runtime_error("the nugget scan holds no nugget");
    // Deepest cells first: they decide the TCP height most often, so the
    // early exit below triggers sooner.
    std::sort(cells.begin(), cells.end(), [](const Cell &a, const Cell &b) { return a.z < b.z; });

    const double R = c_.crucible_in * 25.4 / 2;
    const double rin = whole_ ? 0.0 : std::max(0.0, R - c_.pack_annulus_mm);
    const int step = std::max(1, int(std::lround(c_.pack_stride_mm / C.cell_mm)));
    double best = std::numeric_limits<double>::infinity(), lowest_sector = best;
    int bc = -1, br = -1;
    const int sector = std::max(1, int(std::lround(9.5 / C.cell_mm)));   // half the smallest packable nugget (19 mm)
    for (int r = 0; r < C.rows; r += step)
        for (int c = 0; c < C.cols; c += step) {
            const double x = C.x_of(c), y = C.y_of(r), rr = std::sqrt(x * x + y * y);
            if (rr < rin || rr > R) continue;
            // Lowest sector: the lowest ground patch a smallest nugget could sit on.
            if (r - sector >= 0 && c - sector >= 0 && r + sector < C.rows && c + sector < C.cols) {
                double m = -std::numeric_limits<double>::infinity();
                for (int q = -sector; q <= sector && m < lowest_sector; q += sector)
                    for (int p = -sector; p <= sector; p += sector) m = std::max(m, double(C.at(c + p, r + q)));
                if (!std::isnan(m)) lowest_sector = std::min(lowest_sector, m);
            }
            double z = -std::numeric_limits<double>::infinity();
            bool ok = true;
            for (const Cell &k : cells) {
                const int cc = c + k.dc, cr = r + k.dr;
                if (cc < 0 || cr < 0 || cc >= C.cols || cr >= C.rows) { ok = false; break; }
                const float g = C.at(cc, cr);
                if (std::isnan(g)) { ok = false; break; }   // never place over an unseen cell
                z = std::max(z, double(g) - k.z);
                if (z >= best) { ok = false; break; }
            }
            if (ok && z < best) best = z, bc = c, br = r;
        }
    Placement p;
    if (bc < 0) {
        p.rejected = true;
        p.bulk_fill = true;
        p.reason = "no_position";
        return p;
    }
    p.x_mm = C.x_of(bc);
    p.y_mm = C.y_of(br);
    p.z_mm = best;
    p.cost = best + lmin;   // height of the nugget's lowest point
    double ground = -std::numeric_limits<double>::infinity();   // highest ground under the nugget
    for (const Cell &k : cells) {
        const double g = C.at(bc + k.dc, br + k.dr);
        ground = std::max(ground, g);
        if (best + k.z - g < 1.0) p.contacts++;
    }
    if (best - (c_.crucible_depth_mm - c_.rim_margin_mm) > 0) {
        p.rejected = true;
        p.reason = "full";
        p.bulk_fill = false;
    } else if (std::isfinite(lowest_sector) && ground - lowest_sector > c_.pack_dh_mm) {
        p.rejected = true;
        p.reason = "dh";
        p.bulk_fill = true;
    }
    return p;
}

}  // namespace racs
