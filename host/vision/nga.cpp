#include "vision/nga.h"

#include <cmath>
#include <stdexcept>

namespace racs {

Grid nga_assemble(const std::vector<NgaProfile> &frames, const NgaAssembleParams &p)
{
    if (frames.size() < 2) throw std::runtime_error("NGA scan has fewer than 2 frames");
    const size_t ny = frames[0].z.size();
    if (ny == 0) throw std::runtime_error("NGA frames are empty");
    std::vector<double> x(frames.size());
    for (size_t i = 0; i < frames.size(); i++) {
        if (frames[i].z.size() != ny) throw std::runtime_error("NGA frames differ in width");
        if (i && !(frames[i].t_s > frames[i - 1].t_s)) throw std::runtime_error("NGA frame timestamps do not increase");
        // On-line timing: the TCP has moved speed * (t_i - t_0) since the index frame,
        // so a point under the fixed laser lies that far behind the TCP.
        x[i] = -(p.tcp_x0_mm + p.speed_mm_s * (frames[i].t_s - frames[0].t_s));
    }
    // x decreases with i; resample onto a regular grid from x_min to x_max.
    const double xmin = x.back(), xmax = x.front();
    const int cols = int(std::floor((xmax - xmin) / p.cell_mm)) + 1;
    const int rows = int(std::floor((ny - 1) * p.dy_mm / p.cell_mm)) + 1;
    Grid g(cols, rows, p.cell_mm);
    g.x0_mm = xmin;
    g.y0_mm = p.y0_mm;
    size_t seg = frames.size() - 1;   // frames[seg-1 .. seg] bracket the current x (x[seg] <= xc)
    for (int c = 0; c < cols; c++) {
        const double xc = xmin + c * p.cell_mm;
        while (seg > 1 && x[seg - 1] <= xc) seg--;
        const double xa = x[seg], xb = x[seg - 1];         // xa <= xc <= xb
        const double w = xb > xa ? (xc - xa) / (xb - xa) : 0.0;
        for (int r = 0; r < rows; r++) {
            const double yk = (r * p.cell_mm) / p.dy_mm;
            const size_t k = size_t(std::floor(yk));
            const size_t k1 = k + 1 < ny ? k + 1 : k;
            const double u = yk - double(k);
            // Nugget selection (§3.4.1) per sample, before interpolation, so the
            // manipulator at z' never blends into the nugget's edge.
            auto sel = [&](const std::vector<float> &zz, size_t i) {
                const float v = zz[i];
                return (v < p.z_ref_mm - p.z_ref_margin_mm) ? double(v) : double(NAN);
            };
            // Linear where both neighbours are known; the nearer one at an edge.
            auto lerp = [](double a, double b, double t) {
                if (!std::isnan(a) && !std::isnan(b)) return (1 - t) * a + t * b;
                return t < 0.5 ? a : b;
            };
            auto bil = [&](const std::vector<float> &zz) { return lerp(sel(zz, k), sel(zz, k1), u); };
            const double za = bil(frames[seg].z), zb = bil(frames[seg - 1].z);
            const double z = lerp(za, zb, w);
            g.at(c, r) = std::isnan(z) ? NAN : z - p.tcp_z_mm;
        }
    }
    // Crop to the finite cells.
    int c0 = cols, c1 = -1, r0 = rows, r1 = -1;
    for (int r = 0; r < rows; r++)
        for (int c = 0; c < cols; c++)
            if (!std::isnan(g.at(c, r))) {
                c0 = std::min(c0, c); c1 = std::max(c1, c);
                r0 = std::min(r0, r); r1 = std::max(r1, r);
            }
    if (c1 < 0) throw std::runtime_error("no nugget below the reference plane z' in the NGA scan");
    Grid out(c1 - c0 + 1, r1 - r0 + 1, p.cell_mm);
    out.x0_mm = g.x_of(c0);
    out.y0_mm = g.y_of(r0);
    for (int r = r0; r <= r1; r++)
        for (int c = c0; c <= c1; c++) out.at(c - c0, r - r0) = g.at(c, r);
    return out;
}

}  // namespace racs
