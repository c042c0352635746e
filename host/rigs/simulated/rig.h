// rig.h - the simulated cell's devices around racsd's hardware rig
// (rigs/hardware/hw_rig.h): the rendered cameras and the virtual robot's
// hand. Everything between them and the firmware is the production path
// once: the firmware image under simavr (fw_pty.c) is the controller on a
// pty, ControllerLink talks to it, HardwareRig pairs camera frames with its
// FRAME records (frame_pairing.h) and runs the vision stages.
//
// The rendered cameras are FrameSources on fw_pty's camera feed: one line per
// VSYNC (its simulated time, the words on the galvo latch's two channels, the
// camera gate). A camera delivers every VSYNC from its opening on, like a
// free-running camera on the board's VSYNC: an SGA frame is rendered with the
// sheet where the latch put the mirror for that exposure, an NGA frame with
// the nugget where the robot is at the frame's time along the pass (it starts
// moving at the scan's first gated frame). A frame with the gate low (outside
// a scan program, which the pairing drops by its gate) comes dark, not
// rendered. The world and the grasped nugget
// live here, because the virtual robot (sim port) moves them.
#pragma once
#include "rigs/hardware/hw_rig.h"
#include "rigs/simulated/render.h"
#include "rigs/simulated/rigid_world.h"

#include <atomic>
#include <condition_variable>
#include <deque>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

namespace racs {
namespace sim {

struct StageTimes {                  // seconds, last scan of each kind
    double nga_scan = 0, nga_extract = 0, sga_scan = 0, sga_extract = 0;
    int nga_frames = 0, sga_frames = 0;
};

// One camera frame's worth of the board at a VSYNC (fw_pty.c).
struct VsyncLine {
    uint64_t edge = 0;
    double t_s = 0;
    uint16_t word[2] = {0, 0};   // the galvo latch's outputs: channel A, channel B
    int gate = 0;
};

// Reads fw_pty's camera feed in a thread and hands every line to the cameras open at the time.
class CameraFeed {
public:
    explicit CameraFeed(int fd);   // takes the fd (fw_pty_launch's camera_fd); -1: no feed
    ~CameraFeed();
    struct Queue {
        std::mutex mu;
        std::condition_variable cv;
        std::deque<VsyncLine> q;
        size_t overruns = 0;
    };
    std::shared_ptr<Queue> subscribe();
    void unsubscribe(const std::shared_ptr<Queue> &q);

private:
    void run();
    int fd_;
    std::atomic<bool> stop_{false};
    std::mutex mu_;
    std::vector<std::shared_ptr<Queue>> subs_;
    std::thread th_;
};

class Devices {
public:
    Devices(const Config &c, const RigGeometry &g, RigidWorld &world, int camera_fd, uint64_t seed);
    // The rig racsd's hardware rig drives: the NGA camera "render:nga" and the
    // two half-crucible SGA scanners "render:sga0" (mirror at +b, x <= 0) and
    // "render:sga1" (mirror at -b, x >= 0), calibrated exactly.
    RigSetup rig_setup() const;
    CameraOpener opener();

    // The virtual robot's hand: the nugget it holds (nullptr: empty).
    void grasp(std::unique_ptr<Nugget> n);
    std::unique_ptr<Nugget> release();
    const Nugget *hand() const { return hand_.get(); }
    // The camera knob (fault injection): stopped, the cameras deliver no frame; scans time out.
    void set_camera(bool on) { camera_on_ = on; }
    // A stall of exactly n frames: the next n VSYNCs bring no image (then frames come again).
    void drop_frames(long n) { drop_frames_ = n; }
    bool camera_on() const { return camera_on_; }
    long camera_timeouts() const { return camera_timeouts_; }
    // Frames delivered with the camera gate high (inside a scan), counted over the run: a test
    // waits on it to act in the middle of a scan instead of sleeping.
    long gated_frames() const { return gated_frames_; }
    std::mutex &world_mutex() { return world_mu_; }
    // The SGA cameras' rays against the bodies (default) or the top surface (Renderer::set_exact_rays).
    void set_exact_rays(bool on)
    {
        std::lock_guard<std::mutex> lk(ren_mu_);
        ren_.set_exact_rays(on);
        exact_rays_ = on;
    }
    bool exact_rays() const { return exact_rays_; }
    std::mutex &hand_mutex() { return hand_mu_; }

    // Set by the scanners before each scan (the robot's pass speed), read by the cameras.
    std::atomic<double> speed_mm_s{30};
    std::atomic<double> last_frame_s{0};   // when a camera last delivered a frame (steady clock, s)
    std::atomic<int> frames{0};

    struct Camera;

private:
    friend struct Camera;
    Config c_;
    RigGeometry g_;
    RigidWorld &w_;
    Renderer ren_;
    std::mutex ren_mu_, world_mu_, hand_mu_;
    std::unique_ptr<Nugget> hand_;
    std::atomic<bool> camera_on_{true};
    bool exact_rays_ = true;
    std::atomic<long> camera_timeouts_{0};
    std::atomic<long> gated_frames_{0}, drop_frames_{0};
    CameraFeed feed_;
};

// racsd's hardware rig on the simulated devices, with the stage times the sim port reports.
class SimulatedRig : public NuggetScanner, public CrucibleScanner {
public:
    SimulatedRig(const Config &c, Devices &d, ControllerLink &link);
    NuggetScan scan_nugget(double speed_mm_s, const AbortFlag &abort) override;
    CrucibleScan scan_crucible(bool global, double x0, double x1, const AbortFlag &abort) override;
    StageTimes times();
    PairingStats pairing_stats() { return hw_.pairing_stats(); }
    Devices &devices() { return d_; }

private:
    Devices &d_;
    HardwareRig hw_;
    std::mutex mu_;
    StageTimes t_;
};

}  // namespace sim
}  // namespace racs
