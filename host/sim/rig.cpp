#include "rig.h"

#include <opencv2/imgcodecs.hpp>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cmath>
#include <stdexcept>

namespace racs {
namespace sim {

static double now_s()
{
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// Waits for the firmware's next FRAME event (its VSYNC timestamp and latched galvo word).
static ControllerFrame next_frame(ControllerLink &link, std::vector<ControllerFrame> &q, size_t &i, const AbortFlag *ab)
{
    const double t0 = now_s();
    while (i >= q.size()) {
        if (ab && *ab) throw std::runtime_error("aborted");
        if (now_s() - t0 > 3) throw std::runtime_error("the scanner controller sent no FRAME for 3 s");
        link.poll(20, q);
    }
    return q[i++];
}

// Starts a firmware scan and returns once it is acknowledged; stale frames are dropped.
// The laser stays under the interlock alone: the firmware's LASER command would
// need a PING every second (HOST_TIMEOUT) and the rendered stripe does not depend on it.
static void start_scan(ControllerLink &link, uint16_t start, int16_t step, uint16_t count)
{
    std::vector<ControllerFrame> stale;
    link.poll(0, stale);
    if (link.scan(start, step, count, 1) != RACS_OK) throw std::runtime_error("the scanner controller refused SCAN: " + link.last_error());
}

static void end_scan(ControllerLink &link)
{
    link.stop();
}

struct RenderRig::Source : FrameSource {
    RenderRig &r;
    Raster nug;
    std::vector<ControllerFrame> q;
    size_t i = 0;
    int count = 0, got = 0;
    double t0 = 0;
    explicit Source(RenderRig &rig) : r(rig)
    {
        if (!r.hand_) throw std::runtime_error("the robot holds no nugget (GRASP on the sim port first)");
        nug = rasterize(*r.hand_, 0, 0.5);
        // One frame per VSYNC while the TCP crosses the sheet from -half to +half.
        count = int(std::ceil(2 * r.half_len_ * r.c_.nga_frame_rate / r.speed_)) + 1;
        if (count > 60000) throw std::runtime_error("NGA scan too slow for the frame rate");
        // The NGA sheet is fixed: the galvo word stays put (step 0); only the timestamps matter.
        start_scan(r.link_, 32768, 0, uint16_t(count));
    }
    ~Source() override { end_scan(r.link_); }
    bool grab(Frame &f) override
    {
        if (got >= count) return false;
        const double a = now_s();
        const ControllerFrame cf = next_frame(r.link_, q, i, nullptr);
        if (got == 0) t0 = cf.t_s;
        const double tcp_x = -r.half_len_ + r.speed_ * (cf.t_s - t0);   // where the robot is at this VSYNC
        f.gray = r.ren_.nga_frame(nug, tcp_x);
        if (const char *d = getenv("RACS_SIM_FRAMES"))
            cv::imwrite(std::string(d) + "/nga_" + std::to_string(r.frames_) + ".png", f.gray);
        f.t_s = cf.t_s;
        f.index = got++;
        r.grab_s_ += now_s() - a;
        r.frames_++;
        return true;
    }
    std::string describe() const override { return "rendered NGA camera"; }
};

struct RenderRig::SgaSource : SgaFrameSource {
    RenderRig &r;
    std::vector<ControllerFrame> q;
    size_t i = 0;
    int count = 0, got = 0;
    uint16_t first_word = 0;
    int side;
    SgaSource(RenderRig &rig, int side_, bool global, double x0, double x1) : r(rig), side(side_)
    {
        const double R = r.c_.crucible_in * 25.4 / 2;
        const double cell = global ? r.c_.sga_global_cell_mm : r.c_.sga_cell_mm;
        if (global) x0 = side == 0 ? -R - cell : -cell, x1 = side == 0 ? cell : R + cell;
        else x0 -= 2, x1 += 2;
        double level;
        {
            std::lock_guard<std::mutex> lk(r.world_mu_);
            level = r.w_.mean_level(0, R);   // the scan program aims at the current fill level
        }
        // Word for a sheet position: the word -> x map is monotonic, bisect it.
        auto word_for = [&](double x) {
            int lo = 0, hi = 65535;
            const bool up = r.ren_.sga_sheet_x(side, 65535, level) > r.ren_.sga_sheet_x(side, 0, level);
            while (hi - lo > 1) {
                const int m = (lo + hi) / 2;
                const double xm = r.ren_.sga_sheet_x(side, uint16_t(m), level);
                if ((xm < x) == up) lo = m; else hi = m;
            }
            return lo;
        };
        const int w0 = word_for(x0), w1 = word_for(x1);
        // Local bands at half the cell (the sheet's x on the surface wanders with the height).
        count = int(std::ceil(std::fabs(x1 - x0) / (global ? cell : cell / 2))) + 1;
        int step = int(std::lround(double(w1 - w0) / (count - 1)));
        // Near the rim a band by the wall can lie beyond the mirror's reach at
        // this level: both ends clamp to the same word. Scan what it reaches
        // (one word per frame) rather than fail the cycle; the rest stays unseen.
        if (step == 0) step = w0 > 32767 ? -1 : 1;   // away from the end of the word range
        if (std::abs(step) > 32767) throw std::runtime_error("SGA scan program out of the galvo range");
        first_word = uint16_t(w0);
        start_scan(r.link_, uint16_t(w0), int16_t(step), uint16_t(count));
    }
    ~SgaSource() override { end_scan(r.link_); }
    bool next(SgaFrame &f) override
    {
        if (got >= count) return false;
        const double a = now_s();
        ControllerFrame cf = next_frame(r.link_, q, i, nullptr);
        // FRAME events of VSYNCs before the scan's first latch carry the previous word.
        // (A lost FRAME event must not stall the scan: give up waiting after a few VSYNCs.)
        for (int k = 0; got == 0 && cf.galvo != first_word && k < 6; k++) cf = next_frame(r.link_, q, i, nullptr);
        {
            std::lock_guard<std::mutex> lk(r.world_mu_);
            f.gray = r.ren_.sga_frame(r.w_, side, cf.galvo);   // the sheet of the word the firmware latched
        }
        if (const char *d = getenv("RACS_SIM_FRAMES"))   // debugging aid: keep the rendered frames
            cv::imwrite(std::string(d) + "/sga" + std::to_string(side) + "_" + std::to_string(r.frames_) + ".png", f.gray);
        f.galvo = cf.galvo;
        f.t_s = cf.t_s;
        got++;
        r.grab_s_ += now_s() - a;
        r.frames_++;
        return true;
    }
};

RenderRig::RenderRig(const Config &c, const RigGeometry &g, World &world, ControllerLink &link, uint64_t seed)
    : c_(c), g_(g), w_(world), link_(link), ren_(g, seed),
      nga_(nga_setup(g), [&] { NgaGeometry n = nga_geometry(g, 55); n.cell_mm = c.nga_cell_mm; return n; }(),
           [this]() -> std::unique_ptr<FrameSource> { return std::make_unique<Source>(*this); }),
      sga_{VisionSgaScanner(sga_setup(g), sga_galvo(g, 0), c,
                            [this](bool global, double x0, double x1) -> std::unique_ptr<SgaFrameSource> {
                                return std::make_unique<SgaSource>(*this, 0, global, x0, x1);
                            }),
           VisionSgaScanner(sga_setup(g), sga_galvo(g, 1), c,
                            [this](bool global, double x0, double x1) -> std::unique_ptr<SgaFrameSource> {
                                return std::make_unique<SgaSource>(*this, 1, global, x0, x1);
                            })}
{
}

// Single missing cells between scan lines and sensor rows: the mean of their
// known 8-neighbours when at least 4 are known (the thesis interpolates its
// images to an even matrix too, §4.4). Blind zones, being larger, stay unknown.
static void fill_holes(Grid &g)
{
    Grid o = g;
    for (int r = 0; r < g.rows; r++)
        for (int c = 0; c < g.cols; c++) {
            if (!std::isnan(o.at(c, r))) continue;
            double s = 0;
            int k = 0;
            for (int dr = -1; dr <= 1; dr++)
                for (int dc = -1; dc <= 1; dc++) {
                    const int cc = c + dc, rr = r + dr;
                    if (cc < 0 || rr < 0 || cc >= g.cols || rr >= g.rows || std::isnan(o.at(cc, rr))) continue;
                    s += o.at(cc, rr), k++;
                }
            if (k >= 4) g.at(c, r) = float(s / k);
        }
}

NuggetScan RenderRig::scan_nugget(double speed, const AbortFlag &abort)
{
    std::lock_guard<std::mutex> lk(mu_);
    speed_ = speed;
    grab_s_ = 0;
    frames_ = 0;
    const double a = now_s();
    NuggetScan s = nga_.scan_nugget(speed, abort);
    const double total = now_s() - a;
    t_.nga_scan = grab_s_;
    t_.nga_extract = total - grab_s_;
    t_.nga_frames = frames_;
    if (hand_) s.nugget_id = hand_->id;
    return s;
}

CrucibleScan RenderRig::scan_crucible(bool global, double x0, double x1, const AbortFlag &abort)
{
    std::lock_guard<std::mutex> lk(mu_);
    grab_s_ = 0;
    frames_ = 0;
    const double a = now_s();
    // Each half of the crucible by its own scanner; the two grids share the map's cell centres.
    std::vector<CrucibleScan> parts;
    const double ov = 2 * c_.sga_cell_mm;
    if (global || x0 < ov) parts.push_back(sga_[0].scan_crucible(global, x0, global ? x1 : std::min(x1, ov), abort));
    if (global || x1 > -ov) parts.push_back(sga_[1].scan_crucible(global, global ? x0 : std::max(x0, -ov), x1, abort));
    CrucibleScan s = parts[0];
    if (parts.size() == 2) {
        const Grid &a = parts[0].band, &b = parts[1].band;
        const double gx0 = std::min(a.x0_mm, b.x0_mm), gx1 = std::max(a.x_of(a.cols - 1), b.x_of(b.cols - 1));
        Grid m(int(std::lround((gx1 - gx0) / a.cell_mm)) + 1, a.rows, a.cell_mm);
        m.x0_mm = gx0;
        m.y0_mm = a.y0_mm;
        for (const Grid *p : {&a, &b}) {
            const int off = int(std::lround((p->x0_mm - gx0) / a.cell_mm));
            for (int rr = 0; rr < p->rows; rr++)
                for (int cc = 0; cc < p->cols; cc++) {
                    const float v = p->at(cc, rr);
                    float &o = m.at(cc + off, rr);
                    if (!std::isnan(v) && (std::isnan(o) || v > o)) o = v;
                }
        }
        s.band = m;
        s.frames = parts[0].frames + parts[1].frames;
        s.band_x0 = m.x0_mm;
        s.band_x1 = m.x_of(m.cols - 1);
    }
    fill_holes(s.band);
    const double total = now_s() - a;
    t_.sga_scan = grab_s_;
    t_.sga_extract = total - grab_s_;
    t_.sga_frames = frames_;
    return s;
}

void RenderRig::grasp(std::unique_ptr<Nugget> n)
{
    std::lock_guard<std::mutex> lk(mu_);
    hand_ = std::move(n);
}

std::unique_ptr<Nugget> RenderRig::release()
{
    std::lock_guard<std::mutex> lk(mu_);
    return std::move(hand_);
}

StageTimes RenderRig::times()
{
    std::lock_guard<std::mutex> lk(mu_);
    return t_;
}

}  // namespace sim
}  // namespace racs
