// The virtual rig's parts against their ground truth, without the firmware
// (the physics itself: system.rigid_world):
// - SGA: frames rendered over the world, through racsd's VisionSgaScanner
//   (peaks -> galvo plane -> triangulation -> RACS_GRID_MAX), give the true
//   heights where they are seen, and both half-crucible scanners see; the
//   rays meet the bodies (under a table's overhang the floor is lit and
//   seen, where a height field shows a curtain), and over a poured bed they
//   agree with the top surface;
// - NGA: frames of the grasped nugget through VisionNgaScanner (on-line
//   timing) give its true lower surface.
#include "host_check.h"
#include "rigs/simulated/render.h"
#include "rigs/simulated/rigid_world.h"

#include <racs/grid.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <vector>

using namespace racs;

namespace {
struct Program : SgaFrameSource {
    sim::Renderer *ren;
    const sim::RigidWorld *w;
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

// An axis-aligned cube of side a hanging from its top face's centre (the TCP).
sim::Nugget box_nugget(double a)
{
    const double h = a / 2;
    sim::Nugget c;
    c.v = {{-h, -h, -a}, {h, -h, -a}, {h, h, -a}, {-h, h, -a}, {-h, -h, 0}, {h, -h, 0}, {h, h, 0}, {-h, h, 0}};
    c.tri = {0, 2, 1, 0, 3, 2, 4, 5, 6, 4, 6, 7, 0, 1, 5, 0, 5, 4, 1, 2, 6, 1, 6, 5, 2, 3, 7, 2, 7, 6, 3, 0, 4, 3, 4, 7};
    c.volume_mm3 = a * a * a;
    return c;
}

double median(std::vector<double> v)
{
    if (v.empty()) return NAN;
    std::nth_element(v.begin(), v.begin() + long(v.size() / 2), v.end());
    return v[v.size() / 2];
}

// Both lab SGA scanners over |x| <= half, one frame per mm of floor (only
// the sheets that meet the floor in [wx0, wx1], if given): the two halves'
// bands. *frames / *render_s: the frames rendered and their time.
std::vector<Grid> lab_scan(sim::Renderer &ren, const sim::RigidWorld &w, const sim::RigGeometry &g, const Config &c, double half,
                           int *frames = nullptr, double *render_s = nullptr, double wx0 = -1e9, double wx1 = 1e9)
{
    std::vector<Grid> halves;
    for (int side = 0; side < 2; side++) {
        std::vector<uint16_t> words;
        int last = -1;
        for (int wd = 0; wd < 65536; wd += 4) {
            const double x = ren.sga_sheet_x(side, uint16_t(wd), 0);
            const int k = int(std::floor(x));
            if (std::isnan(x) || k == last || x < std::max(wx0, side == 0 ? -half : 0) || x > std::min(wx1, side == 0 ? 0 : half)) continue;
            last = k;
            words.push_back(uint16_t(wd));
        }
        if (words.empty()) continue;   // no sheet of this scanner meets the floor in [wx0, wx1]
        VisionSgaScanner sga(sim::sga_setup(g), sim::sga_galvo(g, side), c,
                             [&](bool, double x0, double x1) -> std::unique_ptr<SgaFrameSource> {
                                 auto p = std::make_unique<Program>();
                                 p->ren = &ren, p->w = &w, p->side = side;
                                 for (uint16_t wd : words) {
                                     const double x = ren.sga_sheet_x(side, wd, 0);
                                     if (x >= x0 && x <= x1) p->words.push_back(wd);
                                 }
                                 return p;
                             });
        AbortFlag ab{false};
        const auto t0 = std::chrono::steady_clock::now();
        halves.push_back(sga.scan_crucible(false, side == 0 ? -half : 0, side == 0 ? 0 : half, ab).band);
        if (render_s) *render_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        if (frames)
            for (uint16_t wd : words) {
                const double x = ren.sga_sheet_x(side, wd, 0);
                *frames += x >= (side == 0 ? -half : 0) && x <= (side == 0 ? 0 : half);
            }
    }
    return halves;
}

// A box nugget: ax x ay x az, hanging from its top face's centre (the TCP).
sim::Nugget slab_nugget(double ax, double ay, double az)
{
    sim::Nugget c = box_nugget(1);
    for (sim::Vec3 &q : c.v) q = {q.x * ax, q.y * ay, q.z * az};
    c.volume_mm3 = ax * ay * az;
    return c;
}
}  // namespace

int main()
{
    // --- SGA: a box (a 60 mm cube on the floor) in an 18" crucible
    sim::RigidWorld sw(18, 356, 1.0, 100, sim::Bottom::flat);
    sw.place(box_nugget(60), 0, -80, 0, 300);
    const sim::RigGeometry g = sim::rig_geometry("lab", 1.0, 0.5);
    sim::Renderer ren(g, 3);
    Config c;
    c.crucible_in = 18;
    c.sga_cell_mm = 2;
    const std::vector<Grid> halves = lab_scan(ren, sw, g, c, 150);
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

    // --- SGA above the rim: the factory rig (36", rim 23.5", the crown up to
    // 3" above it) must map a charge that stands above the lip, out to the
    // wall, in a global scan of both halves (the words chosen as racs-simcell
    // does: where the sheet meets the current level). Session 1's factory rig
    // saw the floor's 36" only at the floor (r < 292 mm at the rim) and its
    // mirror's +-6 degrees did not reach that high: the crown map stood still.
    // The same rig on a bed (60 mm) keeps mapping the low charge.
    for (const double base : {60.0, 23.5 * 25.4 + 30}) {
        const double depth = 23.5 * 25.4;
        sim::RigidWorld fw(36, depth, 1.0, 100, sim::Bottom::flat);
        auto surf = [&](double x, double y) { return base + 0.03 * x + 8 * std::sin(y / 60); };
        fw.raise_surface(surf);
        const sim::RigGeometry fg = sim::rig_geometry("factory", 0.5, 0.25);
        sim::Renderer fren(fg, 4);
        Config fc;
        fc.crucible_in = 36;
        fc.sga_cell_mm = 2;
        const double R = fw.radius(), level = base;
        std::vector<Grid> fh;
        for (int side = 0; side < 2; side++) {
            VisionSgaScanner sga(sim::sga_setup(fg), sim::sga_galvo(fg, side), fc,
                                 [&](bool, double x0, double x1) -> std::unique_ptr<SgaFrameSource> {
                                     auto p = std::make_unique<Program>();
                                     p->ren = &fren, p->w = &fw, p->side = side;
                                     int last = -1000000;
                                     for (int wd = 0; wd < 65536; wd += 2) {
                                         const double x = fren.sga_sheet_x(side, uint16_t(wd), level);
                                         if (!(x >= x0 && x <= x1)) continue;
                                         const int k = int(std::floor(x / 2));   // one frame per 2 mm cell (the holes between: filled)
                                         if (k == last) continue;
                                         last = k;
                                         p->words.push_back(uint16_t(wd));
                                     }
                                     return p;
                                 });
            AbortFlag ab{false};
            CrucibleScan s;
            try {
                s = sga.scan_crucible(false, side == 0 ? -R : 0, side == 0 ? 0 : R, ab);
            } catch (const std::exception &e) {
                CHECK_MSG(false, "factory SGA side %d above the rim: %s", side, e.what());
                continue;
            }
            fill_single_holes(s.band);   // as the cell does (the 2 mm cells between sensor rows)
            fh.push_back(s.band);
        }
        std::vector<double> ein, eout;
        int n_in = 0, n_out = 0;
        for (int r = -int(R); r <= int(R); r += 4)
            for (int q = -int(R); q <= int(R); q += 4) {
                const double x = q, y = r, rr = std::sqrt(x * x + y * y);
                if (rr > R - 12) continue;   // the wall's own 2 mm cells aside
                const bool outer = rr > R - 60;   // the packed annulus
                (outer ? n_out : n_in)++;
                for (const Grid &band : fh) {
                    const int col = int(std::lround((x - band.x0_mm) / band.cell_mm)),
                              row = int(std::lround((y - band.y0_mm) / band.cell_mm));
                    if (col < 0 || row < 0 || col >= band.cols || row >= band.rows) continue;
                    const float z = band.at(col, row);
                    if (std::isnan(z)) continue;
                    (outer ? eout : ein).push_back(std::abs(z - fw.height(band.x_of(col), band.y_of(row))));
                    break;
                }
            }
        const double mi = median(ein), mo = median(eout);
        printf("SGA factory, surface %.0f..%.0f mm (rim %.0f mm): centre %zu of %d seen (median |error| %.2f mm), "
               "annulus %zu of %d seen (median |error| %.2f mm)\n",
               base - 0.03 * R - 8, base + 0.03 * R + 8, depth, ein.size(), n_in, mi, eout.size(), n_out, mo);
        // On the bed the wall's lip shadows a strip about the axis from both
        // mirrors (b = 47" aims over the near lip: the floor is lit from
        // |x| > 40 mm on, and less far out at large |y|): 59 % of the centre
        // is seen there (the same with the session-1 rig); above the rim all.
        const double need_in = base > depth ? 0.9 : 0.5, need_out = base > depth ? 0.9 : 0.5;
        CHECK_MSG(ein.size() > need_in * n_in && mi < 1.5, "centre: %zu of %d seen, median %.2f", ein.size(), n_in, mi);
        CHECK_MSG(eout.size() > need_out * n_out && mo < 2.0, "annulus: %zu of %d seen, median %.2f", eout.size(), n_out, mo);
    }

    // --- SGA under an overhang: a 100 x 60 x 10 mm plate on a 120 mm tall
    // 40 x 40 mm post (a table, x -190 .. -90 over the post's -160 .. -120),
    // lit by the sheets of the far scanner (+x mirror) that meet the floor
    // at x -97 .. -93. Each passes under the plate's inner edge (at the
    // plate's 120 mm underside it is still at x > -10) onto the floor
    // beneath it, which the camera on the axis sees past the edge (its line
    // of sight crosses 120 mm at x > -87): the bodies give floor cells (0 mm)
    // under the plate. A top-surface height field stops each ray at the
    // plate's cliff instead (x -90, a few mm up) and sees no floor there.
    {
        sim::RigidWorld tw(18, 356, 1.0, 100, sim::Bottom::flat);
        tw.place(slab_nugget(40, 40, 120), 0, -140, 0, 300);
        tw.place(slab_nugget(100, 60, 10), 0, -140, 0, 300);
        int under[2] = {0, 0}, cliff[2] = {0, 0};
        for (int exact = 1; exact >= 0; exact--) {
            sim::Renderer tr(g, 5);
            tr.set_exact_rays(exact);
            for (const Grid &band : lab_scan(tr, tw, g, c, 228, nullptr, nullptr, -97, -93))
                for (int r = 0; r < band.rows; r++)
                    for (int col = 0; col < band.cols; col++) {
                        const float z = band.at(col, r);
                        const double x = band.x_of(col), y = band.y_of(r);
                        if (std::isnan(z) || std::abs(y) > 25) continue;
                        under[exact] += x > -98.5 && x < -91.5 && z < 2;   // the floor under the plate
                        cliff[exact] += z > 2 && z < 60;                  // the field's curtain below the edge
                    }
        }
        printf("SGA under a plate's overhang: %d floor cells beneath it, %d on the edge's curtain (bodies); %d / %d (top height field)\n",
               under[1], cliff[1], under[0], cliff[0]);
        CHECK_MSG(under[1] >= 10 && cliff[1] == 0, "bodies: %d floor cells under the overhang, %d on a curtain", under[1], cliff[1]);
        CHECK_MSG(under[0] == 0 && cliff[0] >= 10, "height field: %d floor cells under the overhang, %d on its curtain", under[0], cliff[0]);
    }

    // --- SGA over a poured bed: the bodies' rays against the height field's.
    // Both give the top surface where no overhang is (their maps agree in
    // most cells); the cost of the engine's ray tests is printed.
    {
        sim::RigidWorld bw(18, 356, 1.0, 100);
        uint64_t id = 1;
        bw.bulk_fill(sim::Supply::bulk_all, 0, bw.radius(), 70, 250, 3, &id);
        std::vector<Grid> maps[2];
        int frames[2] = {0, 0};
        double secs[2] = {0, 0};
        for (int exact = 0; exact < 2; exact++) {
            sim::Renderer br(g, 6);
            br.set_exact_rays(exact);
            maps[exact] = lab_scan(br, bw, g, c, 200, &frames[exact], &secs[exact]);
        }
        int both = 0, agree = 0, only_exact = 0, only_field = 0;
        std::vector<double> err;
        for (int h = 0; h < 2; h++) {
            const Grid &a = maps[1][size_t(h)], &b = maps[0][size_t(h)];
            for (int r = 0; r < a.rows; r++)
                for (int col = 0; col < a.cols; col++) {
                    const float za = a.at(col, r), zb = b.at(col, r);
                    if (std::isnan(za) != std::isnan(zb)) (std::isnan(za) ? only_field : only_exact)++;
                    if (std::isnan(za) || std::isnan(zb)) continue;
                    both++;
                    agree += std::abs(za - zb) < 1;
                    err.push_back(std::abs(za - zb));
                }
        }
        printf("SGA over %d poured nuggets: %d cells in both maps, %d within 1 mm of each other, %d seen only with the bodies, %d only "
               "with the field; median |bodies - field| %.2f mm; %.2f ms a frame with the bodies, %.2f with the field\n",
               bw.nuggets(), both, agree, only_exact, only_field, median(err), 1e3 * secs[1] / std::max(1, frames[1]),
               1e3 * secs[0] / std::max(1, frames[0]));
        CHECK_MSG(both > 10000 && agree > 0.9 * both, "%d of %d cells agree", agree, both);
        CHECK_MSG(median(err) < 0.5, "median |bodies - field| %.2f mm", median(err));
    }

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
