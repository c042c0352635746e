#include "rigs/simulated/rig.h"

#include "base/log.h"

#include <opencv2/imgcodecs.hpp>

#include <chrono>
#include <atomic>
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

// How long a scan waits for the camera's next frame before it gives up (a
// real grabber's frame timeout): the job fails with a clear error instead of
// hanging, and the robot scans again (docs/reliability.md).
static const double kCameraTimeoutS = 1.5;

// The frames of one firmware scan as the rig's camera delivers them: one per
// FRAME event (its VSYNC timestamp and latched galvo word), in index order.
//  - A lost FRAME event (CRC, a dropped frame: an index gap) is a camera frame
//    without its timestamp and word: it is dropped, never guessed.
//  - The mirror is where the scan program put it: the rig renders the SGA
//    sheet from the program's word for the frame's index and hands racsd the
//    word the link received; a difference is counted as a misread (wrong data
//    racsd would plan from; the tests require none). Timestamps are checked
//    against the VSYNC period the same way.
//  - A controller reset (the index restarts) re-anchors on the next frame
//    whose word fits the program (the link restarts the scan where it was).
//  - The trailing frames of a scan may be lost: after a quiet spell with the
//    scan (almost) complete it ends; otherwise no frame for 3 s is an error.
//  - While the camera is stopped (CAMERA state=stop on the sim port) no frame
//    is delivered; after kCameraTimeoutS the scan fails.
struct ScanFrames {
    ControllerLink &link;
    std::atomic<bool> &camera_on;
    LinkStats &st;
    std::mutex &st_mu;
    int count;
    uint16_t w0;
    int16_t step;
    bool sga;
    double period_s;
    std::vector<ControllerFrame> q;
    size_t i = 0;
    bool anchored = false, have_prev = false;
    int64_t i0 = 0;
    int last_k = -1;
    bool have_any = false;
    uint32_t prev_idx = 0, any_idx = 0;
    double prev_t = 0, last_delivered, last_accept;

    ScanFrames(ControllerLink &l, std::atomic<bool> &cam, LinkStats &s, std::mutex &m, int n, uint16_t start,
               int16_t st_, bool is_sga, double fps)
        : link(l), camera_on(cam), st(s), st_mu(m), count(n), w0(start), step(st_), sga(is_sga),
          period_s(double(uint64_t(16000000.0 / fps)) / 16e6), last_delivered(now_s()), last_accept(now_s())
    {
    }

    // The step of the program whose word is w (-1: none). The NGA program holds
    // one word (step 0): its frames are the ones after the scan started, in turn.
    int k_of_word(uint16_t w) const
    {
        const int d = int(w) - int(w0);
        if (step == 0) return d == 0 ? last_k + 1 : -1;
        if (d % step != 0) return -1;
        const int k = d / step;
        return k >= 0 && k < count ? k : -1;
    }

    // The next frame (true) or the end of the scan (false); *truth: the program's word.
    bool next(ControllerFrame &cf, uint16_t *truth)
    {
        for (;;) {
            if (last_k >= count - 1) return false;
            while (i >= q.size()) {
                // timed from the last frame of this scan: frames that are not the
                // scan's (a controller that forgot it) must not keep it waiting
                const double t0 = last_accept;
                const double t = now_s();
                if (!camera_on) {
                    q.clear(), i = 0;   // VSYNCs go on, but no image comes with them
                    if (t - last_delivered > kCameraTimeoutS) {
                        std::lock_guard<std::mutex> lk(st_mu);
                        st.camera_timeouts++;
                        throw std::runtime_error("camera stopped delivering frames: no frame for " +
                                                 std::to_string(int(kCameraTimeoutS * 1000)) + " ms (" +
                                                 (sga ? "SGA" : "NGA") + " scan, frame " + std::to_string(last_k + 1) +
                                                 " of " + std::to_string(count) + "); nothing was kept");
                    }
                } else if (last_k >= count - 4 && last_k >= 0 && t - t0 > 10 * period_s + 0.4) {
                    // (0.4 s: a simulator descheduled on a loaded machine is late, not lost)
                    std::lock_guard<std::mutex> lk(st_mu);
                    st.tail_lost += count - 1 - last_k;   // the scan's last FRAME events were lost
                    st.tail_ends++;
                    return false;
                } else if (t - t0 > 3) {
                    throw std::runtime_error("the scanner controller sent no FRAME of the scan for 3 s (frame " +
                                             std::to_string(last_k + 1) + " of " + std::to_string(count) + ")");
                }
                link.poll(20, q);
                if (!camera_on) q.clear(), i = 0;
            }
            cf = q[i++];
            last_delivered = now_s();
            // The frame index going back is a controller reset (as the link sees it,
            // frame by frame: one poll may hold frames from before and after it).
            const bool reset = have_any && cf.index < any_idx;
            have_any = true;
            any_idx = cf.index;
            if (reset) anchored = false, have_prev = false;
            if (!anchored) {
                // Before the first latch (or after a reset, before the restore) the FRAME
                // events carry a word outside this program: not this scan's frames.
                const int kw = k_of_word(cf.galvo);
                if (kw < 0 || kw <= last_k) continue;
                i0 = int64_t(cf.index) - kw;
                anchored = true;
            }
            const int64_t kk = int64_t(cf.index) - i0;
            if (kk <= last_k) continue;          // a step repeated by the restore
            if (kk >= count) return false;
            const int k = int(kk);
            *truth = uint16_t(int(w0) + k * step);
            std::lock_guard<std::mutex> lk(st_mu);
            st.frames++;
            if (k > last_k + 1) st.lost += k - last_k - 1;
            if (cf.galvo != *truth) {
                st.misread_words++;
                RLOG_WARN("rig: FRAME %u carries galvo word %u, the program's is %u (step %d of %d)", cf.index, cf.galvo,
                          *truth, k, count);
            }
            if (have_prev && !reset) {
                const double want = double(cf.index - prev_idx) * period_s;
                if (std::fabs((cf.t_s - prev_t) - want) > 1.5e-6) {
                    st.misread_times++;
                    RLOG_WARN("rig: FRAME %u at %.6f s, %.6f s after FRAME %u (want %.6f)", cf.index, cf.t_s,
                              cf.t_s - prev_t, prev_idx, want);
                }
            }
            have_prev = true;
            prev_idx = cf.index;
            prev_t = cf.t_s;
            last_k = k;
            last_accept = now_s();
            return true;
        }
    }
};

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
    std::unique_ptr<ScanFrames> sf;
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
        sf = std::make_unique<ScanFrames>(r.link_, r.camera_on_, r.stats_, r.mu_stats_, count, 32768, 0, false,
                                          r.c_.nga_frame_rate);
    }
    ~Source() override { end_scan(r.link_); }
    bool grab(Frame &f) override
    {
        const double a = now_s();
        ControllerFrame cf;
        uint16_t truth;
        if (!sf->next(cf, &truth)) return false;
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
    std::unique_ptr<ScanFrames> sf;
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
        sf = std::make_unique<ScanFrames>(r.link_, r.camera_on_, r.stats_, r.mu_stats_, count, uint16_t(w0),
                                          int16_t(step), true, r.c_.nga_frame_rate);
    }
    ~SgaSource() override { end_scan(r.link_); }
    bool next(SgaFrame &f) override
    {
        const double a = now_s();
        ControllerFrame cf;
        uint16_t truth;
        if (!sf->next(cf, &truth)) return false;
        {
            std::lock_guard<std::mutex> lk(r.world_mu_);
            f.gray = r.ren_.sga_frame(r.w_, side, truth);   // the sheet where the mirror really is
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
                    const double v = p->at(cc, rr);
                    double &o = m.at(cc + off, rr);
                    if (!std::isnan(v) && (std::isnan(o) || v > o)) o = v;
                }
        }
        s.band = m;
        s.frames = parts[0].frames + parts[1].frames;
        s.band_x0 = m.x0_mm;
        s.band_x1 = m.x_of(m.cols - 1);
    }
    fill_single_holes(s.band);   // the hardware rig's rule (vision.h)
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

LinkStats RenderRig::link_stats()
{
    std::lock_guard<std::mutex> lk(mu_stats_);
    LinkStats s = stats_;
    s.retries = link_.retries();
    s.corrupt = link_.corrupt_frames();
    s.resets = link_.resets();
    s.restores = link_.restores();
    return s;
}

StageTimes RenderRig::times()
{
    std::lock_guard<std::mutex> lk(mu_);
    return t_;
}

}  // namespace sim
}  // namespace racs
