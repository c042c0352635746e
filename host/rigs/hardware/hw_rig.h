// hw_rig.h - racsd's `rig: hardware`: the scanner controller over its serial
// port (ControllerLink) and the NGA and SGA cameras (open_camera: V4L2
// device, video file or image folder, or any FrameSource a CameraOpener
// gives), each camera frame paired with the controller's FRAME record of its
// VSYNC (frame_pairing.h).
//
// NGA: the robot carries the nugget across the fixed sheet; a frame's place
// along the pass is speed x (t_frame - t_index_frame) from the controller's
// timestamps (§3.3.3). The points go through nga_to_robot (§3.4.2), become
// TCP-relative (the TCP at nga_tcp_index_mm at the index frame, moving along
// nga_motion_dir) and are expressed in the SGA frame's axes, so the packer
// compares the nugget and the crucible in one frame.
// SGA: one or more galvo scanners (appendix E: two, each covering one half of
// the crucible), each a camera, its laser sheet's galvo model and the part of
// the crucible it covers; a scan runs a galvo program (coarse global or fine
// band) on each scanner whose part it touches, one after the other, and
// merges their grids. Each frame's sheet is the plane of the galvo word the
// controller latched for it (racs_triangulate_galvo_plane), checked against
// the program.
// A controller reset or a port reopen during a scan voids it (StageError
// reason=controller_reset): racsd never builds a map or a nugget from half a
// scan; the link restores the controller and the robot repeats the request.
#pragma once
#include "cell/config.h"
#include "link/controller.h"
#include "cell/pipeline.h"
#include "vision/vision.h"

#include <functional>
#include <memory>
#include <mutex>
#include <vector>

namespace racs {

class FramePairer;
struct ScanLink;

struct SgaProgram {
    uint16_t start = 0;
    int16_t step = 0;
    uint16_t count = 0;
    uint16_t word(long k) const;   // the program's word for frame k (one frame per step)
};

// One galvo scanner of the SGA.
struct SgaScannerSetup {
    std::string camera;             // open_camera spec (or the CameraOpener's)
    StripeSetup stripe;             // the camera's intrinsics, camera -> SGA frame
    GalvoModel galvo;
    // The part of the crucible it scans (SGA-frame x, mm); neighbours overlap
    // by a cell (global) or two (bands) beyond these bounds.
    double x_min = -1e9, x_max = 1e9;
    int channel = 0;                // the controller's galvo channel (0 A, 1 B) that steers its mirror
};

// What the hardware rig drives: the NGA camera and geometry, the SGA scanners.
struct RigSetup {
    std::string nga_camera;
    StripeSetup nga_stripe;
    NgaGeometry nga;
    std::vector<SgaScannerSetup> sga;
};

GalvoModel galvo_from_config(const Config &c);
StripeSetup nga_stripe_from_config(const Config &c);   // reads nga_intrinsics; NGA camera -> SGA axes, TCP-relative
NgaGeometry nga_geometry_from_config(const Config &c);
StripeSetup sga_stripe_from_config(const Config &c);   // reads sga_intrinsics
RigSetup rig_setup_from_config(const Config &c);       // reads the intrinsics files
// The galvo program that sweeps scanner s's sheet over [x0, x1] (SGA frame) at
// the surface height `level_mm`: global scans at sga_global_cell_mm over the
// scanner's part of the crucible, bands at half sga_cell_mm. A band beyond the
// mirror's reach at this level is cut to what it reaches; a program that
// reaches nothing of it throws.
SgaProgram sga_program(const Config &c, const SgaScannerSetup &s, bool global, double x0, double x1, double level_mm);
SgaProgram sga_program(const Config &c, bool global, double x0, double x1, double level_mm);   // the configured scanner
// Frames of one NGA pass: nga_scan_length_mm / speed x nga_frame_rate, plus the index frame.
int nga_frame_count(const Config &c, double speed_mm_s);

// Opens a camera by its spec; the default is open_camera.
using CameraOpener = std::function<std::unique_ptr<FrameSource>(const std::string &spec, CameraTag tag, double fps)>;

// What the pairing saw, over all scans (the demo's log and summary, LINK on the sim port).
struct PairingStats {
    long scans = 0;             // scans started (NGA passes + SGA programs)
    long paired = 0;            // camera frames paired with their FRAME record
    long missing = 0;           // camera frames whose FRAME record was lost on the link (dropped)
    long before_scan = 0;       // camera frames with the gate low before their scan's index frame
    long held = 0;              // SGA frames at a position the controller held a frame longer
    long pairing_errors = 0;    // scans refused: camera and controller out of step
    long unpaired_refusals = 0; // scans refused for lost records: too many (hw_max_unpaired_pct), or the index frame's
    int retries = 0, corrupt = 0, resets = 0, restores = 0;   // from ControllerLink
};

class HardwareRig : public NuggetScanner, public CrucibleScanner {
public:
    HardwareRig(const Config &c, ControllerLink &link);   // rig_setup_from_config, open_camera; throws std::runtime_error
    HardwareRig(const Config &c, const RigSetup &s, ControllerLink &link, CameraOpener open);
    NuggetScan scan_nugget(double speed_mm_s, const AbortFlag &abort) override;
    CrucibleScan scan_crucible(bool global, double x0, double x1, const AbortFlag &abort) override;
    PairingStats pairing_stats();

    struct NgaSource;
    struct SgaSource;

private:
    friend struct NgaSource;
    friend struct SgaSource;
    template <class F> bool guard(F f);   // runs f; a PairingError is counted and passed on
    void check_unpaired(const ScanLink &sl, const FramePairer &p);
    void count_scan(const FramePairer &p, long held);   // a finished scan's pairing into st_
    Config c_;
    RigSetup s_;
    ControllerLink &link_;
    CameraOpener open_;
    std::mutex mu_, stats_mu_;
    double speed_ = 30, level_ = 0;
    const AbortFlag *nga_abort_ = nullptr, *sga_abort_ = nullptr;   // the job's, while a scan runs
    uint64_t nuggets_ = 0;
    PairingStats st_;
    VisionNgaScanner nga_;
    std::vector<std::unique_ptr<VisionSgaScanner>> sga_;
};

}  // namespace racs
