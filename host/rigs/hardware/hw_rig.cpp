#include "rigs/hardware/hw_rig.h"

#include "link/frame_pairing.h"
#include "base/log.h"

#include <racs/link.h>
#include <racs/peak.h>
#include <racs/triangulate.h>

#include <algorithm>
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

// Waits for controller records until the pairer can answer for this camera
// frame; a reset or a reopened port during the scan voids it.
struct ScanLink {
    ControllerLink &link;
    const char *what;
    int resets0, opens0;
    double last_ping = 0;
    long frames = 0, total = 0;
    ScanLink(ControllerLink &l, const char *w) : link(l), what(w), resets0(l.resets()), opens0(l.port().opens()) {}
    void check()
    {
        if (link.resets() != resets0 || link.port().opens() != opens0) {
            char m[200];
            snprintf(m, sizeof m, "the scanner controller was reset (or its port reopened) during the %s scan, after %ld of %ld frames: "
                     "the scan is void, send %s again", what, frames, total, what);
            throw StageError("controller_reset", m);
        }
    }
    FramePairer::Result pair(FramePairer &p, double t_cam, PairedFrame *out, const AbortFlag &abort)
    {
        const double t0 = now_s();
        for (;;) {
            check();
            FramePairer::Result r = p.pair(t_cam, out);
            if (r != FramePairer::need_more) return r;
            if (abort) throw std::runtime_error("aborted");
            if (now_s() - t0 > 3) throw std::runtime_error(std::string("the scanner controller sent no FRAME for 3 s during the ") + what + " scan");
            std::vector<ControllerFrame> got;
            link.poll(20, got);
            check();
            for (const ControllerFrame &f : got) p.add(f);
            if (now_s() - last_ping > 0.3) {   // the laser is on: feed the controller's host-silence timer
                link.command(RACS_LINK_PING, nullptr, 0);
                last_ping = now_s();
            }
        }
    }
    // The next camera frame with its FRAME record, inside the program's count
    // frames; false when the camera or the program has ended. A camera frame
    // whose FRAME record was lost cannot be placed: it is skipped.
    bool next_paired(FrameSource &cam, FramePairer &p, long count, const AbortFlag &abort, Frame *cf, PairedFrame *pf)
    {
        while (cam.grab(*cf)) {
            if (pair(p, cf->t_s, pf, abort) == FramePairer::missing) continue;
            return pf->seq < count;
        }
        return false;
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

void start_program(ControllerLink &link, uint16_t pre, uint16_t start, int16_t step, uint16_t count)
{
    std::vector<ControllerFrame> stale;
    link.poll(0, stale);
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

GalvoModel galvo_from_config(const Config &c)
{
    GalvoModel g;
    for (int i = 0; i < 3; i++)
        g.axis_point[i] = c.sga_galvo_axis_point[size_t(i)], g.axis_dir[i] = c.sga_galvo_axis_dir[size_t(i)],
        g.n_ref[i] = c.sga_galvo_n_ref[size_t(i)];
    g.scale = c.sga_galvo_scale;
    g.cmd_zero = c.sga_galvo_cmd_zero;
    g.offset = c.sga_galvo_offset;
    g.max_mech = c.sga_galvo_max_mech;
    return g;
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

// The sheet of word w meets the height z at this SGA-frame x (on y = 0).
static bool sheet_x(const Config &c, const GalvoModel &g, int w, double z, double *x)
{
    double pl[4];
    if (racs_triangulate_galvo_plane(g.axis_point, g.axis_dir, g.n_ref, g.scale, g.cmd_zero, g.offset, g.max_mech,
                                     double(w), pl) < 0)
        return false;
    // camera-frame plane n.X = d -> SGA frame: n' = R n, d' = d + n'.t
    const Eigen::Isometry3d &T = c.sga_cam_to_sga;
    const Eigen::Vector3d n = T.linear() * Eigen::Vector3d(pl[0], pl[1], pl[2]);
    const double d = pl[3] + n.dot(T.translation());
    if (std::fabs(n[0]) < 1e-12) return false;
    *x = (d - n[2] * z) / n[0];
    return true;
}

SgaProgram sga_program(const Config &c, bool global, double x0, double x1, double level)
{
    const GalvoModel g = galvo_from_config(c);
    const double R = c.crucible_in * 25.4 / 2;
    const double cell = global ? c.sga_global_cell_mm : c.sga_cell_mm;
    if (global) x0 = -R - cell, x1 = R + cell;
    else x0 -= 2, x1 += 2;
    double xa, xb;
    if (!sheet_x(c, g, 0, level, &xa) || !sheet_x(c, g, 65535, level, &xb))
        throw std::runtime_error("the galvo model cannot reach the crucible (check sga_galvo_* and sga_cam_to_sga)");
    const bool up = xb > xa;
    auto word_for = [&](double x) {   // the word -> x map is monotonic: bisect it
        int lo = 0, hi = 65535;
        while (hi - lo > 1) {
            const int m = (lo + hi) / 2;
            double xm;
            if (!sheet_x(c, g, m, level, &xm)) throw std::runtime_error("galvo word outside the mechanical range");
            if ((xm < x) == up) lo = m;
            else hi = m;
        }
        return lo;
    };
    const int w0 = word_for(x0), w1 = word_for(x1);
    SgaProgram p;
    const int count = int(std::ceil(std::fabs(x1 - x0) / (global ? cell : cell / 2))) + 1;
    const int step = int(std::lround(double(w1 - w0) / (count - 1)));
    if (step == 0 || std::abs(step) > 32767 || count > 65535) throw std::runtime_error("SGA scan program out of the galvo range");
    p.start = uint16_t(w0);
    p.step = int16_t(step);
    p.count = uint16_t(count);
    // The word range must reach the ends: a bisection that ran into a range
    // limit gives a program that stops short of the crucible or the band.
    double xs, xe;
    if (!sheet_x(c, g, p.word(0), level, &xs) || !sheet_x(c, g, p.word(count - 1), level, &xe) ||
        std::fabs(xs - x0) > cell || std::fabs(xe - x1) > cell) {
        char m[200];
        snprintf(m, sizeof m, "the galvo cannot sweep the sheet over %.1f .. %.1f mm at %.1f mm (it reaches %.1f .. %.1f)", x0,
                 x1, level, xs, xe);
        throw std::runtime_error(m);
    }
    return p;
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
        : r(rig), abort(ab), pairer(rig.c_.nga_frame_rate), sl(rig.link_, "NGA"),
          count(nga_frame_count(rig.c_, rig.speed_))
    {
        sl.total = count;
        cam = open_camera(r.c_.nga_camera, CameraTag::nga, -1, r.c_.nga_frame_rate);
        // The NGA sheet is fixed: the galvo holds one word (step 0); only the timestamps matter.
        const uint16_t w = uint16_t(std::lround(r.c_.sga_galvo_cmd_zero));
        start_program(r.link_, w, w, 0, uint16_t(count));
    }
    ~NgaSource() override { end_program(r.link_); }
    bool grab(Frame &f) override
    {
        Frame cf;
        PairedFrame pf;
        if (!done && sl.next_paired(*cam, pairer, count, abort, &cf, &pf)) {
            f = cf;
            f.t_s = pf.rec.t_s;   // the controller's VSYNC time: on-line timing (§3.3.3)
            f.index = pf.seq;
            sl.frames = pf.seq + 1;
            return true;
        }
        done = true;
        RLOG_INFO("NGA scan: %ld camera frames paired, %ld without a FRAME record (controller drops so far: %u)",
                  pairer.paired_count(), pairer.missing_count(), unsigned(pairer.last_drops()));
        sl.check_unpaired(pairer, r.c_.hw_max_unpaired_pct);
        return false;
    }
    std::string describe() const override { return "hardware NGA " + cam->describe(); }
};

struct HardwareRig::SgaSource : SgaFrameSource {
    HardwareRig &r;
    const AbortFlag &abort;
    SgaProgram prog;
    std::unique_ptr<FrameSource> cam;
    FramePairer pairer;
    ScanLink sl;
    bool done = false;
    long last_step = -1, held = 0;   // program step of the last frame; frames whose position was held longer
    SgaSource(HardwareRig &rig, const AbortFlag &ab, const SgaProgram &p)
        : r(rig), abort(ab), prog(p), pairer(rig.c_.sga_frame_rate, p.start), sl(rig.link_, "SGA")
    {
        sl.total = p.count;
        cam = open_camera(r.c_.sga_camera, CameraTag::sga, -1, r.c_.sga_frame_rate);
        // Park the galvo off the start word first, so the first record carrying
        // the start word is the program's first frame and nothing older.
        const uint16_t pre = prog.word(-1) != prog.start ? prog.word(-1) : prog.word(1);
        start_program(r.link_, pre, prog.start, prog.step, prog.count);
    }
    ~SgaSource() override { end_program(r.link_); }
    bool next(SgaFrame &f) override
    {
        Frame cf;
        PairedFrame pf;
        if (!done && sl.next_paired(*cam, pairer, prog.count, abort, &cf, &pf)) {
            // The latched word is the truth about this exposure: a controller whose
            // main loop runs late holds a position a frame longer (and every later
            // one with it), and says so. The word must be a program step between
            // the last frame's and this frame's: anything else (a word the program
            // never had, a step back, a step ahead of the frames) is refused.
            long j = -1;
            for (long d = pf.seq; d >= std::max(0L, last_step) && j < 0; d--)
                if (prog.word(d) == pf.rec.galvo) j = d;
            if (j < 0) {
                char m[240];
                snprintf(m, sizeof m, "SGA camera frame %ld is paired with FRAME %u whose latched galvo word %u is no program step "
                         "from %ld to %ld: camera and controller are out of step", pf.seq, pf.rec.index, pf.rec.galvo,
                         std::max(0L, last_step), pf.seq);
                throw PairingError(m);
            }
            if (j < pf.seq) held++;
            last_step = j;
            f.gray = cf.gray;
            f.galvo = pf.rec.galvo;
            f.t_s = pf.rec.t_s;
            sl.frames = pf.seq + 1;
            return true;
        }
        done = true;
        RLOG_INFO("SGA scan: %ld camera frames paired, %ld without a FRAME record (controller drops so far: %u), "
                  "%ld at a position held longer (reached step %ld of %u)", pairer.paired_count(), pairer.missing_count(),
                  unsigned(pairer.last_drops()), held, last_step, unsigned(prog.count));
        sl.check_unpaired(pairer, r.c_.hw_max_unpaired_pct);
        return false;
    }
};

HardwareRig::HardwareRig(const Config &c, ControllerLink &link)
    : c_(c), link_(link),
      nga_(nga_stripe_from_config(c), nga_geometry_from_config(c),
           [this]() -> std::unique_ptr<FrameSource> { return std::make_unique<NgaSource>(*this, *nga_abort_); }),
      sga_(sga_stripe_from_config(c), galvo_from_config(c), c,
           [this](bool global, double x0, double x1) -> std::unique_ptr<SgaFrameSource> {
               return std::make_unique<SgaSource>(*this, *sga_abort_, sga_program(c_, global, x0, x1, level_));
           })
{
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

CrucibleScan HardwareRig::scan_crucible(bool global, double x0, double x1, const AbortFlag &abort)
{
    std::lock_guard<std::mutex> lk(mu_);
    sga_abort_ = &abort;
    CrucibleScan s = sga_.scan_crucible(global, x0, x1, abort);
    fill_single_holes(s.band);
    // The next program aims at the surface this scan saw.
    double sum = 0;
    long n = 0;
    for (double z : s.band.z)
        if (!std::isnan(z)) sum += z, n++;
    if (n > 0) level_ = sum / double(n);
    return s;
}

}  // namespace racs
