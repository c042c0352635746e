// The virtual rig's parts against their ground truth, without the firmware:
// - physics: a nugget dropped on the flat floor rests on it (lowest point at
//   z = 0), stable, its volume booked; a second one dropped on top rests on it;
// - SGA: frames rendered over the world, through racsd's VisionSgaScanner
//   (peaks -> galvo plane -> triangulation -> RACS_GRID_MAX), give the true
//   heights where they are seen, and both half-crucible scanners see;
// - NGA: frames of the grasped nugget through VisionNgaScanner (on-line
//   timing) give its true lower surface.
#include "host_check.h"
#include "render.h"
#include "world.h"

#include <racs/grid.h>

#include <algorithm>
#include <cmath>
#include <vector>

using namespace racs;

namespace {
struct Program : SgaFrameSource {
    sim::Renderer *ren;
    const sim::World *w;
    int side;
    std::vector<uint16_t> words;
    size_t i = 0;
    bool next(SgaFrame &f) override
    {
        if (i >= words.size()) return false;
        f.gray = ren->sga_frame(*w, side, words[i]);
        f.galvo = words[i];
        f.t_s = double(i) / 200;
        i++;
        return true;
    }
};

struct NgaFrames : FrameSource {
    sim::Renderer *ren;
    sim::Raster nug;
    double speed = 200, fps = 200, half = 55;
    int i = 0;
    bool grab(Frame &f) override
    {
        const double t = i / fps, x = -half + speed * t;
        if (x > half) return false;
        f.gray = ren->nga_frame(nug, x);
        f.t_s = t;
        f.index = i++;
        return true;
    }
    std::string describe() const override { return "test"; }
};

double median(std::vector<double> v)
{
    if (v.empty()) return NAN;
    std::nth_element(v.begin(), v.begin() + long(v.size() / 2), v.end());
    return v[v.size() / 2];
}
}  // namespace

int main()
{
    // --- physics
    sim::World w(12, 140, 1.0, 100);
    const sim::Nugget a = sim::make_nugget(7, 1, sim::Supply::wall), b = sim::make_nugget(7, 2, sim::Supply::wall);
    const sim::Raster ra = sim::rasterize(a, 0, 1.0);
    float lo_min = 0;
    for (float v : ra.lo)
        if (!std::isnan(v)) lo_min = std::min(lo_min, v);
    CHECK(a.volume_mm3 > 0 && a.size_mm <= 76.01 && a.mass_g >= 9.9);
    const sim::PlaceResult pa = w.place(a, 0, 0, 0, 200);
    CHECK_MSG(std::abs(pa.z + lo_min) < 0.01, "rest z %.3f, lowest point %.3f", pa.z, lo_min);
    // On a flat floor it does not travel: there is no lower position to slide to.
    CHECK_MSG(pa.contacts >= 1 && pa.slide_mm == 0, "contacts %d slide %.1f", pa.contacts, pa.slide_mm);
    CHECK(std::abs(w.nugget_volume() - a.volume_mm3) < 1e-6 && w.nuggets() == 1);
    const sim::PlaceResult pb = w.place(b, 0, 0, 0, 200);
    CHECK_MSG(pb.z > pa.z, "the second nugget rests on the first: %.2f vs %.2f", pb.z, pa.z);
    // Unlike the plan, physics never lets a nugget rest below the surface it meets.
    CHECK(pb.fall_mm < 200 - pb.z + 1e-9);

    // --- SGA: a box (a 60 mm cube on the floor) in an 18" crucible
    sim::World sw(18, 356, 1.0, 100);
    sim::Nugget cube;
    cube.v = {{-30, -30, -60}, {30, -30, -60}, {30, 30, -60}, {-30, 30, -60}, {-30, -30, 0}, {30, -30, 0}, {30, 30, 0}, {-30, 30, 0}};
    cube.tri = {0, 2, 1, 0, 3, 2, 4, 5, 6, 4, 6, 7, 0, 1, 5, 0, 5, 4, 1, 2, 6, 1, 6, 5, 2, 3, 7, 2, 7, 6, 3, 0, 4, 3, 4, 7};
    cube.volume_mm3 = 216000;
    sw.place(cube, 0, -80, 0, 300);
    const sim::RigGeometry g = sim::rig_geometry("lab", 1.0, 0.5);
    sim::Renderer ren(g, 3);
    Config c;
    c.crucible_in = 18;
    c.sga_cell_mm = 2;
    std::vector<Grid> halves;
    for (int side = 0; side < 2; side++) {
        VisionSgaScanner sga(sim::sga_setup(g), sim::sga_galvo(g, side), c,
                             [&](bool, double x0, double x1) -> std::unique_ptr<SgaFrameSource> {
                                 auto p = std::make_unique<Program>();
                                 p->ren = &ren, p->w = &sw, p->side = side;
                                 int last = -1;
                                 for (int wd = 0; wd < 65536; wd += 4) {
                                     const double x = ren.sga_sheet_x(side, uint16_t(wd), 0);
                                     if (!(x >= x0 && x <= x1)) continue;
                                     const int k = int(std::floor(x));   // one frame per mm of floor
                                     if (k == last) continue;
                                     last = k;
                                     p->words.push_back(uint16_t(wd));
                                 }
                                 return p;
                             });
        AbortFlag ab{false};
        halves.push_back(sga.scan_crucible(false, side == 0 ? -150 : 0, side == 0 ? 0 : 150, ab).band);
    }
    int box = 0, floor_n = 0, bad = 0;
    std::vector<double> err;
    for (const Grid &band : halves)
        for (int r = 0; r < band.rows; r++)
            for (int col = 0; col < band.cols; col++) {
                const float z = band.at(col, r);
                const double x = band.x_of(col), y = band.y_of(r);
                if (std::isnan(z) || x * x + y * y > 200.0 * 200.0) continue;
                const double truth = sw.height(x, y);
                const bool edge = std::abs(std::abs(x + 80) - 30) < 3 || std::abs(std::abs(y) - 30) < 3;
                if (edge) continue;   // a 2 mm cell astride the box edge holds both heights
                err.push_back(std::abs(z - truth));
                if (std::abs(z - truth) > 2) bad++;
                if (truth > 50) box++;
                else floor_n++;
            }
    const double med = median(err);
    printf("SGA: %zu cells seen, %d on the box, %d on the floor, median |error| %.2f mm, %d off by > 2 mm\n", err.size(),
           box, floor_n, med, bad);
    CHECK_MSG(med < 0.5, "median error %.2f mm", med);
    CHECK_MSG(bad < int(err.size() / 50), "%d of %zu cells off by > 2 mm", bad, err.size());
    CHECK_MSG(box > 500 && floor_n > 10000, "box %d floor %d", box, floor_n);

    // --- NGA: the grasped nugget's lower surface
    const sim::Nugget n = sim::make_nugget(7, 5, sim::Supply::wall);
    const sim::Raster truth = sim::rasterize(n, 0, 0.5);
    NgaGeometry ng = sim::nga_geometry(g, 55);
    ng.cell_mm = 2;
    VisionNgaScanner nga(sim::nga_setup(g), ng, [&]() -> std::unique_ptr<FrameSource> {
        auto f = std::make_unique<NgaFrames>();
        f->ren = &ren, f->nug = truth;
        return f;
    });
    AbortFlag ab{false};
    const NuggetScan s = nga.scan_nugget(200, ab);
    std::vector<double> e2;
    int cells = 0;
    for (int r = 0; r < s.lower.rows; r++)
        for (int col = 0; col < s.lower.cols; col++) {
            const float z = s.lower.at(col, r);
            if (std::isnan(z)) continue;
            cells++;
            // truth: the lowest point of the nugget inside this 2 mm cell
            const double x = s.lower.x_of(col), y = s.lower.y_of(r);
            double t = 1e9;
            for (int j = 0; j < truth.rows; j++)
                for (int i = 0; i < truth.cols; i++) {
                    const double tx = truth.x0 + i * truth.cell, ty = truth.y0 + j * truth.cell;
                    const float v = truth.lo[size_t(j) * truth.cols + i];
                    if (std::abs(tx - x) <= 1 && std::abs(ty - y) <= 1 && !std::isnan(v)) t = std::min(t, double(v));
                }
            if (t < 1e8) e2.push_back(std::abs(z - t));
        }
    const double med2 = median(e2);
    printf("NGA: nugget %.0f mm, %d cells, median |error| %.2f mm\n", n.size_mm, cells, med2);
    CHECK_MSG(cells > 50 && med2 < 1.0, "cells %d median %.2f", cells, med2);
    return check_exit("system.render");
}
