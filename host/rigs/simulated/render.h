// render.h - the virtual rig's cameras: 8-bit frames of the laser stripe as a
// real rig would see them, at the lab or factory geometry of appendix E.
//
// SGA: an overhead camera H above the crucible floor looking down, a
// galvanometer-steered laser sheet from a mirror b to the side at the same
// height; each frame's sheet is the galvo plane of the word the firmware
// latched. NGA: a fixed vertical sheet (x = 0) from below, a camera at the
// triangulation angle gamma below the nugget. The SGA's rays are cast
// against the bodies (the engine's ray test; the top surface's height field
// skips the free space above them), or (set_exact_rays(false)) against that
// field alone: the first surface the laser meets is lit (the laser shadow;
// with the bodies, under an overhang the ray goes on), a point is
// seen only if the camera's line of sight is free and the surface faces the
// laser (§3.2.1 blind zones: surfaces steeper than the incidence are not
// lit); its image is a Gaussian beam profile with speckle, sensor noise,
// 8-bit quantisation and saturation at 255. The NGA's nugget is its own
// mesh's lower surface.
#pragma once
#include "vision/vision.h"
#include "rigs/simulated/rigid_world.h"

#include <opencv2/core.hpp>
#include <random>
#include <vector>

namespace racs {
namespace sim {

struct RigGeometry {
    // SGA (appendix E figure E-1): camera H above the floor, galvo b to the side.
    double sga_H_mm = 54 * 25.4, sga_b_mm = 36 * 25.4;
    int sga_px = 500;                 // square sensor
    double sga_fov_mm = 600;          // field of view at the floor
    double sga_galvo_half_deg = 6;    // the mirror's mechanical half range over the 16-bit word
    // NGA (figure E-2): camera h from the nugget, at gamma to the laser sheet.
    double nga_h_mm = 10 * 25.4, nga_gamma_deg = 21;
    int nga_px = 500;
    double nga_fov_mm = 195;          // 0.39 mm per pixel
    double z_ref_mm = 60;             // NGA reference plane z' (the TCP height)
    // stripe appearance
    double beam_sigma_px = 1.3, peak_dn = 215, background_dn = 6, noise_dn = 2.0, speckle = 0.25;
};

// "lab" (18", 500 px) or "factory" (36", 1000 px), with the pixel counts
// multiplied by the scales (a smaller sensor keeps the render cost low).
RigGeometry rig_geometry(const std::string &name, double sga_px_scale, double nga_px_scale);

// The calibration a real rig would get from racs-calib (here: exact).
StripeSetup sga_setup(const RigGeometry &g);
// The thesis' SGA (§3.2.1, appendix E) has two laser scanners, each covering
// one half of the crucible: a single mirror b to the side cannot reach the
// floor beside its own wall. side 0: mirror at +b (scans x <= 0); side 1: at -b.
GalvoModel sga_galvo(const RigGeometry &g, int side);
StripeSetup nga_setup(const RigGeometry &g);
NgaGeometry nga_geometry(const RigGeometry &g, double half_len_mm);

class Renderer {
public:
    Renderer(const RigGeometry &g, uint64_t seed);
    // The noise (speckle, jitter, sensor noise) of the next frame from the
    // renderer's seed and `key` alone, not from how many frames came before:
    // the cameras key a frame by what it shows (scanner, galvo word, world
    // state; nugget and frame index from the pass's first gated frame), so
    // that frames rendered before a scan, whose number depends on timing,
    // do not change the frames of the scan.
    void seed_frame(uint64_t key);
    // One SGA frame for galvo word `word` over the world.
    cv::Mat sga_frame(const RigidWorld &w, int side, uint16_t word);
    // The SGA's rays meet the bodies as the engine holds them (the default),
    // or only their top surface as a 1 mm height field (no overhangs: a ray
    // stops where it first dips below the top; docs/demo.md "Renderer").
    void set_exact_rays(bool on) { exact_rays_ = on; }
    // The SGA-frame x where the sheet of `word` meets height z (for scan programs).
    double sga_sheet_x(int side, uint16_t word, double z) const;
    // One NGA frame: the nugget (raster at 1 mm, TCP-relative) with its TCP at tcp_x (NGA frame, z = z').
    cv::Mat nga_frame(const Raster &nug, double tcp_x);

private:
    void splat(cv::Mat &acc, double u, double v, double amp);
    cv::Mat finish(const cv::Mat &acc);
    double speckle();
    RigGeometry g_;
    GalvoModel galvo_[2];
    StripeSetup sga_, nga_;
    uint64_t seed_;
    std::mt19937_64 rng_;
    std::vector<float> noise_;   // sensor noise, DN; finish() reads a window of it per row
    bool exact_rays_ = true;
};

}  // namespace sim
}  // namespace racs
