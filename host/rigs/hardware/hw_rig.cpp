#include "rigs/hardware/hw_rig.h"

#include "link/frame_pairing.h"
#include "base/log.h"

#include <racs/link.h>
#include <racs/peak.h>
#include <racs/triangulate.h>

#include <algorithm>
#include <functional>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace racs {

namespace {
double now_s() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

// Robot axes -> SGA axes: the inverse of sga_to_robot's rotation (no translation).
Eigen::Isometry3d robot_to_sga_axes(const Config &c)
{
    Eigen::Isometry3d A = Eigen::Isometry3d::Identity();
    A.linear() = c.sga_to_robot.linear().transpose();
    return A;
}

Eigen::Vector3d vec(const Vec3d &v) { return Eigen::Vector3d(v[0], v[1], v[2]); }

}  // namespace

// Waits for controller records until the pairer can answer for this camera
// frame; a reset or a reopened port during the scan voids it.
struct ScanLink {
    ControllerLink &link;
    const char *what;
    int resets0, opens0, faults0;
    double timeout_s;   // hw_frame_timeout_ms
    double last_ping = 0;
    long frames = 0, total = 0;
    ScanLink(ControllerLink &l, const char *w, int timeout_ms)
        : link(l), what(w), resets0(l.resets()), opens0(l.port().opens()), faults0(l.laser_faults()),
          timeout_s(timeout_ms / 1000.0) {}
    void check()
    {
        if (link.laser_faults() != faults0) {
            char m[200];
            snprintf(m, sizeof m, "the scanner controller cut the laser and stopped the %s scan after %ld of %ld frames "
                     "(interlock opened or host silence): the scan is void, send %s again", what, frames, total, what);
            throw StageError("controller_fault", m);
        }
        if (link.resets() != resets0 || link.port().opens() != opens0) {
            char m[200];
            snprintf(m, sizeof m, "the scanner controller was reset (or its port reopened) during the %s scan, after %ld of %ld frames: "
                     "the scan is void, send %s again", what, frames, total, what);
            throw StageError("controller_reset", m);
        }
    }
    // A program that could not be started because the controller went away
    // (port hung up, reset) is a lost controller, not a refusal.
    void start(const std::function<void()> &f)
    {
        try {
            f();
        } catch (const StageError &) {
            throw;
        } catch (const std::runtime_error &e) {
            if (!link.port().is_open() || link.resets() != resets0 || link.port().opens() != opens0)
                throw StageError("controller_reset", std::string("the scanner controller was lost while the ") + what +
                                                         " scan started (" + e.what() + "): send " + what + " again");
            throw;
        }
    }
    void ping()
    {
        if (now_s() - last_ping > 0.3) {   // the laser is on: feed the controller's host-silence timer
            link.command(RACS_LINK_PING, nullptr, 0);
            last_ping = now_s();
        }
    }
    FramePairer::Result pair(FramePairer &p, const Frame &cf, PairedFrame *out, const AbortFlag &abort)
    {
        const double t0 = now_s();
        for (;;) {
            check();
            FramePairer::Result r = p.pair(cf.t_s, out, cf.gate);
            if (r != FramePairer::need_more) return r;
            if (abort) throw std::runtime_error("aborted");
            if (now_s() - t0 > timeout_s)
                throw std::runtime_error("the scanner controller sent no FRAME for " + std::to_string(int(timeout_s * 1000)) +
                                         " ms during the " + what + " scan (hw_frame_timeout_ms)");
            std::vector<ControllerFrame> got;
            link.poll(20, got);
            check();
            for (const ControllerFrame &f : got) p.add(f);
            ping();
        }
    }
    // The next camera frame with its FRAME record, inside the program's count
    // frames; false when the camera or the program has ended. Frames before
    // the scan's index frame (the camera gate low) are not the scan's; a
    // camera frame whose FRAME record was lost cannot be placed: both are skipped.
    bool next_paired(FrameSource &cam, FramePairer &p, long count, const AbortFlag &abort, Frame *cf, PairedFrame *pf)
    {
        const double t0 = now_s();
        for (;;) {
            ping();
            if (abort) throw std::runtime_error("aborted");
            if (now_s() - t0 > timeout_s) {
                char m[240];
                snprintf(m, sizeof m, "no camera frame of the %s scan for %d ms (%ld paired, %ld before the index frame, %ld without a record; hw_frame_timeout_ms)",
                         what, int(timeout_s * 1000), p.paired_count(), p.before_scan_count(), p.missing_count());
                throw std::runtime_error(m);
            }
            if (!cam.grab(*cf)) return false;
            const FramePairer::Result r = pair(p, *cf, pf, abort);
            if (r == FramePairer::missing || r == FramePairer::before_scan) continue;
            if (r == FramePairer::after_scan) {
                if (frames < count) await_program_end(p, count, abort);
                return false;
            }
            return pf->seq < count;
        }
    }
    // The camera gate fell before the program's last frame reached the camera:
    // either the camera lost the last frames (the records show the whole
    // program) or the program was cut short (a controller reset, whose records
    // restart from 0 and which the link notices, or a program stopped early).
    // A cut program is never used as a complete scan.
    void await_program_end(FramePairer &p, long count, const AbortFlag &abort)
    {
        const double t0 = now_s();
        for (;;) {
            check();
            if (p.program_complete(count)) return;
            if (p.program_cut(count) || now_s() - t0 > timeout_s) {
                char m[240];
                snprintf(m, sizeof m, "the %s scan program ended after %ld of %ld frames (the camera gate fell early): "
                         "the scan is void, send %s again", what, frames, count, what);
                throw StageError("controller_reset", m);
            }
            if (abort) throw std::runtime_error("aborted");
            std::vector<ControllerFrame> got;
            link.poll(20, got);
            for (const ControllerFrame &f : got) p.add(f);
            ping();
        }
    }
    // At the end of the scan: more than max_pct of the camera frames without a record void it.
    void check_unpaired(const FramePairer &p, double max_pct) const
    {
        const long miss = p.missing_count(), all = miss + p.paired_count();
        if (all > 0 && miss * 100 > long(max_pct) * all)
            throw PairingError(std::string(what) + " scan: " + std::to_string(miss) + " of " + std::to_string(all) +
                               " camera frames have no FRAME record (limit hw_max_unpaired_pct)");
    }
};

namespace {
void start_program(ControllerLink &link, int channel, uint16_t pre, uint16_t start, int16_t step, uint16_t count)
{
    std::vector<ControllerFrame> stale;
    link.poll(0, stale);
    if (link.select(channel) != RACS_OK)
        throw std::runtime_error("the scanner controller refused galvo channel " + std::string(channel ? "B" : "A") + ": " +
                                 link.last_error());
    uint8_t p[2];
    racs_link_put16(p, pre);
    if (link.command(RACS_LINK_SET_POSITION, p, 2) != RACS_OK)
        throw std::runtime_error("the scanner controller refused SET_POSITION: " + link.last_error());
    if (link.laser(true) != RACS_OK) throw std::runtime_error("the scanner controller refused LASER on (interlock open?): " + link.last_error());
    if (link.scan(start, step, count, 1) != RACS_OK) throw std::runtime_error("the scanner controller refused SCAN: " + link.last_error());
}

void end_program(ControllerLink &link)
{
    link.stop();
    link.laser(false);
}
}  // namespace

uint16_t SgaProgram::word(long k) const
{
    const long w = long(start) + long(step) * k;
    return uint16_t(w < 0 ? 0 : w > 65535 ? 65535 : w);
}

static GalvoModel galvo_model(const Vec3d &point, const Vec3d &dir, const Vec3d &n_ref, double scale, double cmd_zero,
                              double offset, double max_mech)
{
    GalvoModel g;
    for (int i = 0; i < 3; i++) g.axis_point[i] = point[size_t(i)], g.axis_dir[i] = dir[size_t(i)], g.n_ref[i] = n_ref[size_t(i)];
    g.scale = scale;
    g.cmd_zero = cmd_zero;
    g.offset = offset;
    g.max_mech = max_mech;
    return g;
}

GalvoModel galvo_from_config(const Config &c)
{
    return galvo_model(c.sga_galvo_axis_point, c.sga_galvo_axis_dir, c.sga_galvo_n_ref, c.sga_galvo_scale,
                       c.sga_galvo_cmd_zero, c.sga_galvo_offset, c.sga_galvo_max_mech);
}

// Both scanners: a stripe across the rows, found by the 3-point Gaussian fit.
static StripeSetup stripe_setup(const std::string &intrinsics, double threshold, const Eigen::Isometry3d &cam_to_rig)
{
    StripeSetup s;
    s.intrinsics = read_intrinsics(intrinsics);
    s.peak_axis = RACS_PEAK_ROWS;
    s.detector = RACS_PEAK_GAUSS3;
    s.threshold = float(threshold);
    s.cam_to_rig = cam_to_rig;
    return s;
}

StripeSetup nga_stripe_from_config(const Config &c)
{
    // camera -> NGA -> robot (§3.4.2) -> the SGA frame's axes
    return stripe_setup(c.nga_intrinsics, c.nga_peak_threshold, robot_to_sga_axes(c) * c.nga_to_robot * c.nga_cam_to_nga);
}

NgaGeometry nga_geometry_from_config(const Config &c)
{
    NgaGeometry g;
    for (int i = 0; i < 4; i++) g.laser_plane_cam[i] = c.nga_laser_plane[size_t(i)];
    const Eigen::Isometry3d A = robot_to_sga_axes(c);
    const Eigen::Vector3d d = A.linear() * vec(c.nga_motion_dir), t = A.linear() * vec(c.nga_tcp_index_mm);
    for (int i = 0; i < 3; i++) g.dir[i] = d[i], g.tcp_index[i] = t[i];
    // z' is a robot-frame height; the frames share the vertical (§3.4.2), so it
    // stays the same height above the TCP.
    g.z_ref_mm = t[2] + (c.nga_z_ref_mm - c.nga_tcp_index_mm[2]);
    g.cell_mm = c.nga_cell_mm;
    g.max_frames = 60000;
    return g;
}

StripeSetup sga_stripe_from_config(const Config &c)
{
    return stripe_setup(c.sga_intrinsics, c.sga_peak_threshold, c.sga_cam_to_sga);
}

int nga_frame_count(const Config &c, double speed)
{
    const double n = std::ceil(c.nga_scan_length_mm / speed * c.nga_frame_rate) + 1;
    if (n > 60000) throw std::runtime_error("NGA pass too slow for the frame rate (more than 60000 frames)");
    return int(n);
}

RigSetup rig_setup_from_config(const Config &c)
{
    RigSetup s;
    s.nga_camera = c.nga_camera;
    s.nga_stripe = nga_stripe_from_config(c);
    s.nga = nga_geometry_from_config(c);
    SgaScannerSetup one;
    one.camera = c.sga_camera;
    one.stripe = sga_stripe_from_config(c);
    one.galvo = galvo_from_config(c);
    if (c.sga_scanners == 2) {
        one.x_max = c.sga_split_x_mm;
        SgaScannerSetup two;
        two.camera = c.sga2_camera;
        two.stripe = stripe_setup(c.sga2_intrinsics, c.sga2_peak_threshold, c.sga2_cam_to_sga);
        two.galvo = galvo_model(c.sga2_galvo_axis_point, c.sga2_galvo_axis_dir, c.sga2_galvo_n_ref, c.sga2_galvo_scale,
                                c.sga2_galvo_cmd_zero, c.sga2_galvo_offset, c.sga2_galvo_max_mech);
        two.x_min = c.sga_split_x_mm;
        two.channel = 1;
        s.sga.push_back(one);
        s.sga.push_back(two);
        return s;
    }
    s.sga.push_back(one);
    return s;
}

// The sheet of word w meets the height z at this SGA-frame x (on y = 0).
static bool sheet_x(const SgaScannerSetup &s, int w, double z, double *x)
{
    const GalvoModel &g = s.galvo;
    double pl[4];
    if (racs_triangulate_galvo_plane(g.axis_point, g.axis_dir, g.n_ref, g.scale, g.cmd_zero, g.offset, g.max_mech,
                                     double(w), pl) < 0)
        return false;
    // camera-frame plane n.X = d -> SGA frame: n' = R n, d' = d + n'.t
    const Eigen::Isometry3d &T = s.stripe.cam_to_rig;
    const Eigen::Vector3d n = T.linear() * Eigen::Vector3d(pl[0], pl[1], pl[2]);
    const double d = pl[3] + n.dot(T.translation());
    if (std::fabs(n[0]) < 1e-12) return false;
    *x = (d - n[2] * z) / n[0];
    return true;
}

SgaProgram sga_program(const Config &c, const SgaScannerSetup &s, bool global, double x0, double x1, double level)
{
    const double R = c.crucible_in * 25.4 / 2;
    const double cell = global ? c.sga_global_cell_mm : c.sga_cell_mm;
    // a global scan covers the scanner's part of the crucible and a cell beyond
    // (the neighbour's overlap, or past the wall); a band is cut by the caller
    if (global) x0 = std::max(-R - cell, s.x_min - cell), x1 = std::min(R + cell, s.x_max + cell);
    else x0 -= 2, x1 += 2;
    double xa, xb;
    if (x1 <= x0 || !sheet_x(s, 0, level, &xa) || !sheet_x(s, 65535, level, &xb))
        throw std::runtime_error("the galvo model cannot reach the crucible (check sga_galvo_* and sga_cam_to_sga)");
    const bool up = xb > xa;
    // What the mirror reaches at this level: a band beyond it (by a wall, high
    // up) is cut to the reachable part; the rest stays unseen.
    const double lo = std::min(xa, xb), hi = std::max(xa, xb);
    double cx0 = std::max(x0, lo), cx1 = std::min(x1, hi);
    if (hi - lo < cell || (global && cx1 - cx0 < cell)) {
        char m[200];
        snprintf(m, sizeof m, "the galvo cannot sweep the sheet over %.1f .. %.1f mm at %.1f mm (it reaches %.1f .. %.1f)", x0,
                 x1, level, lo, hi);
        throw std::runtime_error(m);
    }
    if (cx1 - cx0 < cell) {   // a band wholly beyond reach: the reachable cell nearest it (nothing of the band is seen)
        if (cx0 >= hi - cell) cx0 = hi - cell, cx1 = hi;
        else cx0 = lo, cx1 = lo + cell;
    }
    if (cx0 > x0 + cell || cx1 < x1 - cell)
        RLOG_INFO("SGA program: %.1f .. %.1f mm at %.1f mm is beyond the mirror's reach; scanning %.1f .. %.1f", x0, x1,
                  level, cx0, cx1);
    x0 = cx0, x1 = cx1;
    auto word_for = [&](double x) {   // the word -> x map is monotonic: bisect it
        int a = 0, b = 65535;
        while (b - a > 1) {
            const int m = (a + b) / 2;
            double xm;
            if (!sheet_x(s, m, level, &xm)) throw std::runtime_error("galvo word outside the mechanical range");
            if ((xm < x) == up) a = m;
            else b = m;
        }
        return a;
    };
    const int w0 = word_for(x0), w1 = word_for(x1);
    SgaProgram p;
    const int count = int(std::ceil(std::fabs(x1 - x0) / (global ? cell : cell / 2))) + 1;
    const int step = int(std::lround(double(w1 - w0) / (count - 1)));
    if (step == 0 || std::abs(step) > 32767 || count > 65535) throw std::runtime_error("SGA scan program out of the galvo range");
    p.start = uint16_t(w0);
    p.step = int16_t(step);
    p.count = uint16_t(count);
    return p;
}

SgaProgram sga_program(const Config &c, bool global, double x0, double x1, double level)
{
    SgaScannerSetup s;
    s.stripe.cam_to_rig = c.sga_cam_to_sga;
    s.galvo = galvo_from_config(c);
    return sga_program(c, s, global, x0, x1, level);
}

template <class F> bool HardwareRig::guard(F f)
{
    try {
        return f();
    } catch (const IndexLostError &) {
        std::lock_guard<std::mutex> lk(stats_mu_);
        st_.unpaired_refusals++;
        throw;
    } catch (const PairingError &) {
        std::lock_guard<std::mutex> lk(stats_mu_);
        st_.pairing_errors++;
        throw;
    }
}

void HardwareRig::check_unpaired(const ScanLink &sl, const FramePairer &p)
{
    try {
        sl.check_unpaired(p, c_.hw_max_unpaired_pct);
    } catch (const PairingError &) {
        std::lock_guard<std::mutex> lk(stats_mu_);
        st_.unpaired_refusals++;
        throw;
    }
}

void HardwareRig::count_scan(const FramePairer &p, long held)
{
    std::lock_guard<std::mutex> lk(stats_mu_);
    st_.paired += p.paired_count();
    st_.missing += p.missing_count();
    st_.before_scan += p.before_scan_count();
    st_.held += held;
}

struct HardwareRig::NgaSource : FrameSource {
    HardwareRig &r;
    const AbortFlag &abort;
    std::unique_ptr<FrameSource> cam;
    FramePairer pairer;
    ScanLink sl;
    int count;
    bool done = false;
    NgaSource(HardwareRig &rig, const AbortFlag &ab)
        : r(rig), abort(ab), pairer(rig.c_.nga_frame_rate), sl(rig.link_, "NGA", rig.c_.hw_frame_timeout_ms),
          count(nga_frame_count(rig.c_, rig.speed_))
    {
        sl.total = count;
        cam = r.open_(r.s_.nga_camera, CameraTag::nga, r.c_.nga_frame_rate);
        // The NGA sheet is fixed: the galvo holds one word (step 0); only the timestamps matter.
        const uint16_t w = uint16_t(std::lround(r.c_.sga_galvo_cmd_zero));
        sl.start([&] { start_program(r.link_, 0, w, w, 0, uint16_t(count)); });
        std::lock_guard<std::mutex> lk(r.stats_mu_);
        r.st_.scans++;
    }
    ~NgaSource() override
    {
        end_program(r.link_);
        r.count_scan(pairer, 0);
    }
    bool grab(Frame &f) override
    {
        Frame cf;
        PairedFrame pf;
        if (!done && r.guard([&] { return sl.next_paired(*cam, pairer, count, abort, &cf, &pf); })) {
            f = cf;
            f.t_s = pf.rec.t_s;   // the controller's VSYNC time: on-line timing (§3.3.3)
            f.index = pf.seq;
            sl.frames = pf.seq + 1;
            return true;
        }
        done = true;
        RLOG_INFO("NGA scan: %ld camera frames paired, %ld without a FRAME record, %ld before the index frame "
                  "(controller drops so far: %u)", pairer.paired_count(), pairer.missing_count(),
                  pairer.before_scan_count(), unsigned(pairer.last_drops()));
        r.check_unpaired(sl, pairer);
        return false;
    }
    std::string describe() const override { return "hardware NGA " + cam->describe(); }
};

struct HardwareRig::SgaSource : SgaFrameSource {
    HardwareRig &r;
    const AbortFlag &abort;
    SgaProgram prog;
    int ch;
    std::unique_ptr<FrameSource> cam;
    FramePairer pairer;
    ScanLink sl;
    bool done = false;
    long last_step = -1, held = 0;   // program step of the last frame; frames whose position was held longer
    SgaSource(HardwareRig &rig, const AbortFlag &ab, const SgaScannerSetup &s, const SgaProgram &p)
        : r(rig), abort(ab), prog(p), ch(s.channel), pairer(rig.c_.sga_frame_rate, p.start, s.channel), sl(rig.link_, "SGA", rig.c_.hw_frame_timeout_ms)
    {
        sl.total = p.count;
        cam = r.open_(s.camera, CameraTag::sga, r.c_.sga_frame_rate);
        // Park the galvo off the start word first, so the first record carrying
        // the start word is the program's first frame and nothing older.
        const uint16_t pre = prog.word(-1) != prog.start ? prog.word(-1) : prog.word(1);
        sl.start([&] { start_program(r.link_, ch, pre, prog.start, prog.step, prog.count); });
        std::lock_guard<std::mutex> lk(r.stats_mu_);
        r.st_.scans++;
    }
    ~SgaSource() override
    {
        end_program(r.link_);
        r.count_scan(pairer, held);
    }
    bool next(SgaFrame &f) override
    {
        Frame cf;
        PairedFrame pf;
        if (!done && r.guard([&] { return sl.next_paired(*cam, pairer, prog.count, abort, &cf, &pf); })) {
            // The latched word is the truth about this exposure: a controller whose
            // main loop runs late holds a position a frame longer (and every later
            // one with it), and says so. The word must be a program step between
            // the last frame's and this frame's: anything else (a word the program
            // never had, a step back, a step ahead of the frames) is refused.
            const uint16_t latched = pf.rec.word(ch);
            long j = -1;
            for (long d = pf.seq; d >= std::max(0L, last_step) && j < 0; d--)
                if (prog.word(d) == latched) j = d;
            if (j < 0) {
                char m[240];
                snprintf(m, sizeof m, "SGA camera frame %ld is paired with FRAME %u whose latched galvo word %u is no program step "
                         "from %ld to %ld: camera and controller are out of step", pf.seq, pf.rec.index, latched,
                         std::max(0L, last_step), pf.seq);
                r.guard([&]() -> bool { throw PairingError(m); });
            }
            if (j < pf.seq) held++;
            last_step = j;
            f.gray = cf.gray;
            f.galvo = latched;
            f.t_s = pf.rec.t_s;
            sl.frames = pf.seq + 1;
            return true;
        }
        done = true;
        RLOG_INFO("SGA scan: %ld camera frames paired, %ld without a FRAME record, %ld before the index frame "
                  "(controller drops so far: %u), %ld at a position held longer (reached step %ld of %u)",
                  pairer.paired_count(), pairer.missing_count(), pairer.before_scan_count(),
                  unsigned(pairer.last_drops()), held, last_step, unsigned(prog.count));
        r.check_unpaired(sl, pairer);
        return false;
    }
};

static CameraOpener default_opener()
{
    return [](const std::string &spec, CameraTag tag, double fps) { return open_camera(spec, tag, -1, fps); };
}

HardwareRig::HardwareRig(const Config &c, ControllerLink &link) : HardwareRig(c, rig_setup_from_config(c), link, default_opener())
{
}

HardwareRig::HardwareRig(const Config &c, const RigSetup &s, ControllerLink &link, CameraOpener open)
    : c_(c), s_(s), link_(link), open_(open ? std::move(open) : default_opener()),
      nga_(s.nga_stripe, s.nga,
           [this]() -> std::unique_ptr<FrameSource> { return std::make_unique<NgaSource>(*this, *nga_abort_); })
{
    if (s_.sga.empty()) throw std::runtime_error("the hardware rig needs at least one SGA scanner");
    for (size_t i = 0; i < s_.sga.size(); i++)
        sga_.push_back(std::make_unique<VisionSgaScanner>(
            s_.sga[i].stripe, s_.sga[i].galvo, c_, [this, i](bool global, double x0, double x1) -> std::unique_ptr<SgaFrameSource> {
                const SgaScannerSetup &sc = s_.sga[i];
                return std::make_unique<SgaSource>(*this, *sga_abort_, sc, sga_program(c_, sc, global, x0, x1, level_));
            }));
}

NuggetScan HardwareRig::scan_nugget(double speed, const AbortFlag &abort)
{
    std::lock_guard<std::mutex> lk(mu_);
    speed_ = speed;
    nga_abort_ = &abort;
    NuggetScan s = nga_.scan_nugget(speed, abort);
    s.nugget_id = ++nuggets_;
    return s;
}

// The scanners' grids on the union of their extents (they share the cell
// centres: each is the map's own grid or a band of it); the highest point wins.
static Grid merge_max(const std::vector<CrucibleScan> &parts)
{
    const Grid &a = parts[0].band;
    double gx0 = a.x0_mm, gx1 = a.x_of(a.cols - 1);
    for (const CrucibleScan &p : parts) gx0 = std::min(gx0, p.band.x0_mm), gx1 = std::max(gx1, p.band.x_of(p.band.cols - 1));
    Grid m(int(std::lround((gx1 - gx0) / a.cell_mm)) + 1, a.rows, a.cell_mm);
    m.x0_mm = gx0;
    m.y0_mm = a.y0_mm;
    for (const CrucibleScan &part : parts) {
        const Grid &p = part.band;
        const int off = int(std::lround((p.x0_mm - gx0) / a.cell_mm));
        for (int rr = 0; rr < p.rows && rr < m.rows; rr++)
            for (int cc = 0; cc < p.cols; cc++) {
                const double v = p.at(cc, rr);
                double &o = m.at(cc + off, rr);
                if (!std::isnan(v) && (std::isnan(o) || v > o)) o = v;
            }
    }
    return m;
}

CrucibleScan HardwareRig::scan_crucible(bool global, double x0, double x1, const AbortFlag &abort)
{
    std::lock_guard<std::mutex> lk(mu_);
    sga_abort_ = &abort;
    // Each scanner scans its part of the request, one after the other.
    const double ov = 2 * c_.sga_cell_mm;
    std::vector<CrucibleScan> parts;
    for (size_t i = 0; i < sga_.size(); i++) {
        const SgaScannerSetup &sc = s_.sga[i];
        if (global) {
            parts.push_back(sga_[i]->scan_crucible(true, x0, x1, abort));
            continue;
        }
        const double a = std::max(x0, sc.x_min - ov), b = std::min(x1, sc.x_max + ov);
        if (a < b) parts.push_back(sga_[i]->scan_crucible(false, a, b, abort));
    }
    if (parts.empty()) throw std::runtime_error("no SGA scanner covers the band " + std::to_string(x0) + " .. " + std::to_string(x1));
    CrucibleScan s = parts[0];
    if (parts.size() > 1) {
        s.band = merge_max(parts);
        s.frames = 0;
        for (const CrucibleScan &p : parts) s.frames += p.frames, s.last_frame_s = std::max(s.last_frame_s, p.last_frame_s);
        if (!global) s.band_x0 = s.band.x0_mm, s.band_x1 = s.band.x_of(s.band.cols - 1);
    }
    fill_single_holes(s.band);
    // The next program aims at the surface this scan saw.
    double sum = 0;
    long n = 0;
    for (double z : s.band.z)
        if (!std::isnan(z)) sum += z, n++;
    if (n > 0) level_ = sum / double(n);
    return s;
}

PairingStats HardwareRig::pairing_stats()
{
    std::lock_guard<std::mutex> lk(stats_mu_);
    PairingStats s = st_;
    s.retries = link_.retries();
    s.corrupt = link_.corrupt_frames();
    s.resets = link_.resets();
    s.restores = link_.restores();
    return s;
}

}  // namespace racs
