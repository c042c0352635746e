#include "rigs/simulated/simrig.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <chrono>
#include <stdexcept>
#include <thread>

namespace racs {

static const double kPi = 3.14159265358979323846;

// Simulated camera time: frames arrive frame_ms apart; an abort is seen between frames.
static void frame_wait(double ms, int frames, const AbortFlag &abort)
{
    for (int i = 0; i < frames && ms > 0; i++) {
        if (abort) throw std::runtime_error("aborted");
        std::this_thread::sleep_for(std::chrono::microseconds(long(ms * 1000)));
    }
    if (abort) throw std::runtime_error("aborted");
}

SimRigOptions sim_rig_options(const ConfigSection &section, const SimRigOptions &defaults)
{
    SimRigOptions o = defaults;
    for (const auto &kv : section.keys) {
        const std::string &k = kv.first, &v = kv.second.text;
        const std::string where = kv.second.where + ": sim: " + k;
        char *end = nullptr;
        errno = 0;
        const double x = strtod(v.c_str(), &end);
        const bool number = !v.empty() && *end == 0 && errno == 0 && std::isfinite(x);
        const bool integer = number && v.find_first_of(".eE") == std::string::npos && std::fabs(x) < 2e9;
        auto need = [&](bool ok, const char *what) {
            if (!ok) throw std::runtime_error(where + " must be " + what + ", not '" + v + "'");
        };
        if (k == "seed") {
            need(integer && x >= 0, "a non-negative integer");
            o.seed = unsigned(x);
        } else if (k == "noise_mm") {
            need(number && x >= 0 && x <= 10, "a number in [0, 10]");
            o.noise_mm = x;
        } else if (k == "frame_ms") {
            need(number && x >= 0 && x <= 1000, "a number in [0, 1000]");
            o.frame_ms = x;
        } else if (k == "camera_stall_every") {
            need(integer && x >= 0, "0 (never) or a positive integer");
            o.camera_stall_every = int(x);
        } else {
            throw std::runtime_error(kv.second.where + ": unknown key 'sim: " + k +
                                     "' (the simulated rig's keys: seed, noise_mm, frame_ms, camera_stall_every)");
        }
    }
    return o;
}

SimRig::SimRig(const Config &c, const SimRigOptions &o) : c_(c), o_(o)
{
    const double R = c.crucible_in * 25.4 / 2;
    const int n = int(std::ceil(2 * R / c.sga_cell_mm)) + 1;
    world_ = Grid(n, n, c.sga_cell_mm);
    world_.x0_mm = world_.y0_mm = -R;
    std::mt19937_64 rng(o.seed * 7919ULL + 17);
    std::uniform_real_distribution<double> ph(0, 2 * kPi);
    const double p1 = ph(rng), p2 = ph(rng);
    for (int r = 0; r < n; r++)
        for (int col = 0; col < n; col++) {
            const double x = world_.x_of(col), y = world_.y_of(r);
            const bool inside = x * x + y * y <= R * R;
            // Bed layer of small nuggets: a gently bumpy floor 20 mm up.
            const double bed = 20 + 1.2 * std::sin(x / 23.0 + p1) * std::cos(y / 31.0 + p2);
            world_.at(col, r) = float(inside ? bed : c.crucible_depth_mm);
        }
}

SimNugget SimRig::make_nugget(unsigned seed, uint64_t id, double cell)
{
    std::mt19937_64 rng(uint64_t(seed) * 1000003ULL ^ (id * 0x9E3779B97F4A7C15ULL));
    std::uniform_real_distribution<double> U(0, 1);
    // Characteristic size 19-76 mm (§4.3.3), most of the mass at 30-55 mm.
    const double a = 12 + 16 * U(rng), b = a * (0.6 + 0.35 * U(rng));
    const double hlow = 0.35 * b + 4 * U(rng), hup = 0.3 * b + 4 * U(rng);
    const double th = kPi * U(rng);
    double h[3], ph[3];
    for (int k = 0; k < 3; k++) h[k] = 0.12 * U(rng), ph[k] = 2 * kPi * U(rng);
    const int half = int(std::ceil(a / cell)) + 1;
    SimNugget s;
    s.bottom = Grid(2 * half + 1, 2 * half + 1, cell);
    s.bottom.x0_mm = s.bottom.y0_mm = -half * cell;
    s.top = s.bottom;
    const double total = hlow + hup;
    for (int r = 0; r < s.bottom.rows; r++)
        for (int col = 0; col < s.bottom.cols; col++) {
            const double x = s.bottom.x_of(col), y = s.bottom.y_of(r);
            const double u = (x * std::cos(th) + y * std::sin(th)) / a;
            const double v = (-x * std::sin(th) + y * std::cos(th)) / b;
            const double phi = std::atan2(v, u);
            // Non-convex outline: the radius wobbles with the angle.
            const double wob = 1 + h[0] * std::sin(2 * phi + ph[0]) + h[1] * std::sin(3 * phi + ph[1]) +
                               h[2] * std::sin(5 * phi + ph[2]);
            const double rho2 = (u * u + v * v) / (wob * wob);
            if (rho2 >= 1) continue;
            const double s1 = std::sqrt(1 - rho2);
            // The TCP holds the top centre: z = 0 at the top, the lowest point at -total.
            s.top.at(col, r) = float(-hup * (1 - s1));
            s.bottom.at(col, r) = float(-total + hlow * (1 - s1) * (1 + 0.15 * std::sin(3 * phi + ph[1])));
        }
    return s;
}

std::vector<NgaProfile> SimRig::render_nga(uint64_t id, double speed, std::mt19937_64 &rng) const
{
    const SimNugget n = make_nugget(o_.seed, id, c_.nga_cell_mm);
    std::normal_distribution<double> noise(0, o_.noise_mm), jitter(0, 0.002);
    const double zt = c_.nga_z_ref_mm;          // TCP at the reference plane z'
    const double flange_r = 45;                 // the manipulator's flange, seen beside small nuggets
    const double period = 1.0 / c_.nga_frame_rate;
    const double half_len = 60;                 // the scan covers TCP x from -60 to +60 mm
    const int ny = 121;
    std::vector<NgaProfile> frames;
    double t = 0;
    for (int i = 0;; i++) {
        // Timestamps jitter around the nominal period: on-line timing must follow them.
        t = i == 0 ? 0 : t + period * (1 + jitter(rng));
        const double tcp_x = -half_len + speed * t;   // the TCP crosses the laser at x = 0 (NGA frame)
        if (tcp_x > half_len) break;
        NgaProfile f;
        f.t_s = t;
        f.z.resize(ny);
        for (int k = 0; k < ny; k++) {
            const double y = -60 + k;                     // laser-line sample, NGA frame
            const double xr = -tcp_x, yr = y;             // the laser point relative to the TCP
            const double col = (xr - n.bottom.x0_mm) / n.bottom.cell_mm, row = (yr - n.bottom.y0_mm) / n.bottom.cell_mm;
            float z = NAN;
            const int ci = int(std::lround(col)), ri = int(std::lround(row));
            if (ci >= 0 && ri >= 0 && ci < n.bottom.cols && ri < n.bottom.rows && !std::isnan(n.bottom.at(ci, ri)))
                z = float(zt + n.bottom.at(ci, ri) + noise(rng));
            else if (xr * xr + yr * yr <= flange_r * flange_r)
                z = float(zt + 2 + noise(rng));            // flange, just above z'
            f.z[size_t(k)] = z;
        }
        frames.push_back(std::move(f));
    }
    return frames;
}

// Fault injection (docs/reliability.md): every camera_stall_every-th scan
// the simulated camera delivers half its frames and then nothing; the scan
// gives up after a frame timeout, as a real grabber would, and fails the job.
void SimRig::maybe_stall(int frames, const AbortFlag &abort)
{
    int n;
    {
        std::lock_guard<std::mutex> lk(mu_);
        n = ++scans_started_;
    }
    if (o_.camera_stall_every <= 0 || n % o_.camera_stall_every != 0) return;
    frame_wait(o_.frame_ms, frames / 2, abort);
    frame_wait(50.0, 1, abort);   // the frame timeout
    throw std::runtime_error("camera stopped delivering frames after " + std::to_string(frames / 2) +
                             " (simulated stall); nothing was kept");
}

NuggetScan SimRig::scan_nugget(double speed, const AbortFlag &abort)
{
    maybe_stall(120, abort);   // before the nugget id is taken: the retry scans the same nugget
    uint64_t id;
    {
        std::lock_guard<std::mutex> lk(mu_);
        id = next_id_++;
    }
    std::mt19937_64 rng(o_.seed * 31ULL + id);
    std::vector<NgaProfile> frames = render_nga(id, speed, rng);
    frame_wait(o_.frame_ms, int(frames.size()), abort);
    NgaAssembleParams p;
    p.speed_mm_s = speed;
    p.y0_mm = -60;
    p.dy_mm = 1;
    p.cell_mm = c_.nga_cell_mm;
    p.z_ref_mm = c_.nga_z_ref_mm;
    p.tcp_z_mm = c_.nga_z_ref_mm;
    p.tcp_x0_mm = -60;
    NuggetScan s;
    s.lower = nga_assemble(frames, p);
    s.frames = int(frames.size());
    s.peak_cols = int(frames[0].z.size());
    s.peaks.reserve(size_t(s.frames) * size_t(s.peak_cols));
    for (const auto &f : frames) s.peaks.insert(s.peaks.end(), f.z.begin(), f.z.end());
    s.nugget_id = id;
    return s;
}

CrucibleScan SimRig::scan_crucible(bool global, double x0, double x1, const AbortFlag &abort)
{
    maybe_stall(global ? 30 : 150, abort);
    frame_wait(o_.frame_ms, global ? 30 : 150, abort);
    std::lock_guard<std::mutex> lk(mu_);
    std::mt19937_64 rng(o_.seed * 131ULL + next_id_ * 7 + (global ? 1 : 0));
    std::normal_distribution<double> noise(0, o_.noise_mm);
    CrucibleScan s;
    s.global = global;
    if (global) {
        // Coarse scan (§3.2.1): one sample every global_cell_mm, reaching past both edges.
        const double cell = c_.sga_global_cell_mm;
        const double lo = world_.x0_mm, hi = world_.x_of(world_.cols - 1);
        const int n = int(std::ceil((hi - lo) / cell)) + 1;
        s.band = Grid(n, n, cell);
        s.band.x0_mm = s.band.y0_mm = lo;
        for (int r = 0; r < n; r++)
            for (int col = 0; col < n; col++) {
                const int wc = std::min(int(std::lround(col * cell / world_.cell_mm)), world_.cols - 1);
                const int wr = std::min(int(std::lround(r * cell / world_.cell_mm)), world_.rows - 1);
                s.band.at(col, r) = float(world_.at(wc, wr) + noise(rng));
            }
        s.frames = n;
    } else {
        const int c0 = std::max(0, int(std::floor((x0 - world_.x0_mm) / world_.cell_mm)));
        const int c1 = std::min(world_.cols - 1, int(std::ceil((x1 - world_.x0_mm) / world_.cell_mm)));
        if (c1 < c0) throw std::runtime_error("the local band lies outside the crucible");
        s.band = Grid(c1 - c0 + 1, world_.rows, world_.cell_mm);
        s.band.x0_mm = world_.x_of(c0);
        s.band.y0_mm = world_.y0_mm;
        for (int col = c0; col <= c1; col++) {
            if (abort) throw std::runtime_error("aborted");
            for (int r = 0; r < world_.rows; r++) s.band.at(col - c0, r) = float(world_.at(col, r) + noise(rng));
        }
        s.frames = c1 - c0 + 1;
    }
    s.band_x0 = s.band.x0_mm;
    s.band_x1 = s.band.x_of(s.band.cols - 1);
    return s;
}

void SimRig::drop(uint64_t id, double x, double y, double z)
{
    const SimNugget n = make_nugget(o_.seed, id, world_.cell_mm);
    const int dc = int(std::lround((x - world_.x0_mm) / world_.cell_mm));
    const int dr = int(std::lround((y - world_.y0_mm) / world_.cell_mm));
    const int oc = int(std::lround(n.bottom.x0_mm / world_.cell_mm)), orr = int(std::lround(n.bottom.y0_mm / world_.cell_mm));
    // Gravity: the nugget rests where its lowest gap closes (never above the commanded z).
    double rest = -1e9;
    for (int r = 0; r < n.bottom.rows; r++)
        for (int col = 0; col < n.bottom.cols; col++) {
            const float b = n.bottom.at(col, r);
            if (std::isnan(b)) continue;
            const int wc = dc + oc + col, wr = dr + orr + r;
            if (wc < 0 || wr < 0 || wc >= world_.cols || wr >= world_.rows) continue;
            rest = std::max(rest, double(world_.at(wc, wr)) - b);
        }
    if (rest < -1e8) return;
    (void)z;
    for (int r = 0; r < n.top.rows; r++)
        for (int col = 0; col < n.top.cols; col++) {
            const double t = n.top.at(col, r);
            if (std::isnan(t)) continue;
            const int wc = dc + oc + col, wr = dr + orr + r;
            if (wc < 0 || wr < 0 || wc >= world_.cols || wr >= world_.rows) continue;
            world_.at(wc, wr) = std::max(world_.at(wc, wr), rest + t);
        }
}

void SimRig::placed(int cycle, const NuggetScan &nugget, const Placement &p)
{
    std::lock_guard<std::mutex> lk(mu_);
    if (cycle <= last_cycle_applied_ || p.rejected) return;   // idempotent per cycle
    last_cycle_applied_ = cycle;
    drop(nugget.nugget_id, p.x_mm, p.y_mm, p.z_mm);
}

}  // namespace racs
