#include "rigs/simulated/rig.h"

#include "base/log.h"

#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <poll.h>
#include <stdexcept>
#include <unistd.h>

namespace racs {
namespace sim {

static double now_s()
{
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// How long a camera waits for its next frame before it gives up (a real
// grabber's frame timeout): the job fails with a clear error instead of
// hanging, and the robot scans again (docs/reliability.md).
static const double kCameraTimeoutS = 4;   // fw_pty's VSYNC feed can stall for a second or two on a starved machine
// Lines a camera may fall behind the feed before it drops the oldest (a camera's frame buffers).
// (simavr catches up in bursts after the machine starved it: a burst of
// frames must not push the scan's out of the buffers.)
static const size_t kCameraBuffers = 100000;

CameraFeed::CameraFeed(int fd) : fd_(fd)
{
    if (fd_ >= 0) th_ = std::thread([this] { run(); });
}

CameraFeed::~CameraFeed()
{
    stop_ = true;
    if (th_.joinable()) th_.join();
    if (fd_ >= 0) close(fd_);
}

std::shared_ptr<CameraFeed::Queue> CameraFeed::subscribe()
{
    auto q = std::make_shared<Queue>();
    std::lock_guard<std::mutex> lk(mu_);
    subs_.push_back(q);
    return q;
}

void CameraFeed::unsubscribe(const std::shared_ptr<Queue> &q)
{
    std::lock_guard<std::mutex> lk(mu_);
    subs_.erase(std::remove(subs_.begin(), subs_.end(), q), subs_.end());
}

void CameraFeed::run()
{
    std::string buf;
    char b[4096];
    while (!stop_) {
        pollfd p{fd_, POLLIN, 0};
        if (poll(&p, 1, 50) <= 0) continue;
        const ssize_t n = read(fd_, b, sizeof b);
        if (n <= 0) break;   // fw_pty ended
        buf.append(b, size_t(n));
        size_t at;
        while ((at = buf.find('\n')) != std::string::npos) {
            VsyncLine v;
            unsigned long long edge = 0;
            unsigned word = 0, word_b = 0;
            if (sscanf(buf.c_str(), "V %llu %lf %u %u %d", &edge, &v.t_s, &word, &word_b, &v.gate) == 5) {
                v.edge = edge;
                v.word[0] = uint16_t(word);
                v.word[1] = uint16_t(word_b);
                std::lock_guard<std::mutex> lk(mu_);
                for (const auto &q : subs_) {
                    std::lock_guard<std::mutex> ql(q->mu);
                    if (q->q.size() >= kCameraBuffers) q->q.pop_front(), q->overruns++;
                    q->q.push_back(v);
                    q->cv.notify_one();
                }
            }
            buf.erase(0, at + 1);
        }
    }
}

// A rendered camera: every VSYNC of the feed from its opening on.
struct Devices::Camera : FrameSource {
    Devices &d;
    CameraTag tag;
    int side;                        // SGA scanner (0, 1); -1: the NGA camera
    std::shared_ptr<CameraFeed::Queue> q;
    Raster nug;
    cv::Mat dark;   // the frame outside a scan program
    uint64_t nug_id = 0;
    long n = 0;
    bool moving = false;
    double t_pass0 = 0, speed = 30;
    Camera(Devices &dev, CameraTag t, int s) : d(dev), tag(t), side(s)
    {
        if (side < 0) {
            std::lock_guard<std::mutex> lk(d.hand_mu_);
            if (!d.hand_) throw std::runtime_error("the robot holds no nugget (GRASP on the sim port first)");
            nug = rasterize(*d.hand_, 0, 0.5);
            nug_id = d.hand_->id;
            speed = d.speed_mm_s;
        } else {
            // A scan of the crucible starts on a settled world: a placement
            // still settling (the sim port's PUT wait=0) holds the world, and
            // frames queued behind it would overrun the camera's buffers.
            std::lock_guard<std::mutex> wl(d.world_mu_);
        }
        q = d.feed_.subscribe();
    }
    ~Camera() override { d.feed_.unsubscribe(q); }

    bool grab(Frame &f) override
    {
        VsyncLine v;
        {
            std::unique_lock<std::mutex> lk(q->mu);
            const double t0 = now_s();
            for (;;) {
                if (!d.camera_on_) q->q.clear();   // VSYNCs go on, but no image comes with them
                while (!q->q.empty() && d.drop_frames_ > 0) q->q.pop_front(), d.drop_frames_--;   // a counted stall
                if (!q->q.empty()) break;
                if (now_s() - t0 > kCameraTimeoutS) {
                    d.camera_timeouts_++;
                    throw std::runtime_error("camera stopped delivering frames: no frame for " +
                                             std::to_string(int(kCameraTimeoutS * 1000)) + " ms (" +
                                             (side < 0 ? "NGA" : "SGA") + " camera, after " + std::to_string(n) +
                                             " frames); nothing was kept");
                }
                q->cv.wait_for(lk, std::chrono::milliseconds(20));
            }
            v = q->q.front();
            q->q.pop_front();
        }

        if (!v.gate && !dark.empty()) {
            // Outside a scan program (the camera gate low) racsd's pairing
            // drops the frame by its gate without reading its pixels: it comes
            // dark, not rendered (a backlog of them cost a render each).
            f.gray = dark;
        } else if (side < 0) {
            // The robot waits at the start of the pass and moves from the scan's first frame on.
            if (v.gate && !moving) moving = true, t_pass0 = v.t_s;
            const double half = d.c_.nga_scan_length_mm / 2;
            const double tcp_x = -half + (moving ? speed * (v.t_s - t_pass0) : 0);
            // frames of the pass keyed by the nugget and their index from the first gated one
            const long k = moving ? long(std::lround((v.t_s - t_pass0) * d.c_.nga_frame_rate)) : -1;
            std::lock_guard<std::mutex> lk(d.ren_mu_);
            d.ren_.seed_frame((nug_id << 20) ^ uint64_t(k + 1));
            f.gray = d.ren_.nga_frame(nug, tcp_x);
            if (dark.empty()) dark = cv::Mat::zeros(f.gray.size(), f.gray.type());
        } else {
            std::lock_guard<std::mutex> wl(d.world_mu_);
            std::lock_guard<std::mutex> rl(d.ren_mu_);
            // keyed by the scanner, the word and the world's state (its settles so far)
            d.ren_.seed_frame((uint64_t(d.w_.settles()) << 24) ^ (uint64_t(side + 1) << 17) ^ v.word[side] ^ (1ull << 62));
            f.gray = d.ren_.sga_frame(d.w_, side, v.word[side]);   // the sheet where its mirror really is
            if (dark.empty()) dark = cv::Mat::zeros(f.gray.size(), f.gray.type());
        }
        if (const char *dir = getenv("RACS_SIM_FRAMES"))   // debugging aid: keep the rendered frames
            cv::imwrite(std::string(dir) + "/" + (side < 0 ? std::string("nga") : "sga" + std::to_string(side)) + "_" +
                            std::to_string(d.frames) + ".png",
                        f.gray);
        f.t_s = v.t_s;   // the camera's clock: the simulation's
        f.index = n++;
        f.tag = tag;
        f.gate = v.gate;
        d.last_frame_s = now_s();
        d.frames++;
        if (v.gate) d.gated_frames_++;
        return true;
    }
    std::string describe() const override { return side < 0 ? "rendered NGA camera" : "rendered SGA camera " + std::to_string(side); }
};

Devices::Devices(const Config &c, const RigGeometry &g, RigidWorld &world, int camera_fd, uint64_t seed)
    : c_(c), g_(g), w_(world), ren_(g, seed), feed_(camera_fd)
{
}

RigSetup Devices::rig_setup() const
{
    RigSetup s;
    s.nga_camera = "render:nga";
    s.nga_stripe = nga_setup(g_);
    s.nga = nga_geometry(g_, c_.nga_scan_length_mm / 2);
    s.nga.cell_mm = c_.nga_cell_mm;
    for (int side = 0; side < 2; side++) {
        SgaScannerSetup sc;
        sc.camera = "render:sga" + std::to_string(side);
        sc.stripe = sga_setup(g_);
        sc.galvo = sga_galvo(g_, side);
        if (side == 0) sc.x_max = 0;
        else sc.x_min = 0;
        sc.channel = side;   // each mirror on its own galvo channel of the controller
        s.sga.push_back(sc);
    }
    return s;
}

CameraOpener Devices::opener()
{
    return [this](const std::string &spec, CameraTag tag, double) -> std::unique_ptr<FrameSource> {
        if (spec == "render:nga") return std::make_unique<Camera>(*this, tag, -1);
        if (spec == "render:sga0") return std::make_unique<Camera>(*this, tag, 0);
        if (spec == "render:sga1") return std::make_unique<Camera>(*this, tag, 1);
        throw std::runtime_error("the simulated cell has no camera '" + spec + "'");
    };
}

void Devices::grasp(std::unique_ptr<Nugget> n)
{
    std::lock_guard<std::mutex> lk(hand_mu_);
    hand_ = std::move(n);
}

std::unique_ptr<Nugget> Devices::release()
{
    std::lock_guard<std::mutex> lk(hand_mu_);
    return std::move(hand_);
}

SimulatedRig::SimulatedRig(const Config &c, Devices &d, ControllerLink &link)
    : d_(d), hw_(c, d.rig_setup(), link, d.opener())
{
}

NuggetScan SimulatedRig::scan_nugget(double speed, const AbortFlag &abort)
{
    std::lock_guard<std::mutex> lk(mu_);
    d_.speed_mm_s = speed;
    d_.frames = 0;
    const double a = now_s();
    d_.last_frame_s = a;
    NuggetScan s = hw_.scan_nugget(speed, abort);
    // The vision stages run while frames arrive: the scan lasts until the last
    // frame; extraction is what racsd still takes after it (not hidden by the scan).
    t_.nga_scan = d_.last_frame_s - a;
    t_.nga_extract = now_s() - d_.last_frame_s;
    t_.nga_frames = d_.frames;
    std::lock_guard<std::mutex> hl(d_.hand_mutex());
    if (d_.hand()) s.nugget_id = d_.hand()->id;
    return s;
}

CrucibleScan SimulatedRig::scan_crucible(bool global, double x0, double x1, const AbortFlag &abort)
{
    std::lock_guard<std::mutex> lk(mu_);
    d_.frames = 0;
    const double a = now_s();
    d_.last_frame_s = a;
    CrucibleScan s = hw_.scan_crucible(global, x0, x1, abort);
    t_.sga_scan = d_.last_frame_s - a;
    t_.sga_extract = now_s() - d_.last_frame_s;
    t_.sga_frames = d_.frames;
    return s;
}

StageTimes SimulatedRig::times()
{
    std::lock_guard<std::mutex> lk(mu_);
    return t_;
}

}  // namespace sim
}  // namespace racs
