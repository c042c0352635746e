#include "vision/vision.h"

#include <racs/grid.h>
#include <racs/peak.h>
#include <racs/triangulate.h>

#include <chrono>
#include <cmath>
#include <algorithm>
#include <limits>
#include <stdexcept>
#include <string>

namespace racs {

static std::string status_text(int rc) { return std::string(racs_strerror(rc)) + " (" + racs_status_name(rc) + ")"; }

StripeTriangulator::StripeTriangulator(const StripeSetup &s) : s_(s)
{
    racs_peak_config pc = racs_peak_config_default();
    pc.detector = s.detector;
    pc.axis = s.peak_axis;
    pc.threshold = s.threshold;
    int rc = racs_peak_create(&pc, &pk_);
    if (rc < 0) throw std::runtime_error("stripe detector: " + status_text(rc));
    const cv::Mat &K = s.intrinsics.camera_matrix;
    const cv::Mat &D = s.intrinsics.dist_coeffs;
    if (K.rows != 3 || K.cols != 3 || s.intrinsics.image_size.area() == 0)
        throw std::runtime_error("stripe triangulation needs calibrated intrinsics with an image size");
    auto d = [&](int i) { return D.total() > size_t(i) ? D.at<double>(i) : 0.0; };
    racs_camera *cam = nullptr;
    rc = racs_camera_create_simple(s.intrinsics.image_size.width, s.intrinsics.image_size.height, K.at<double>(0, 0),
                                   K.at<double>(1, 1), K.at<double>(0, 2), K.at<double>(1, 2), d(0), d(1), d(2), d(3),
                                   d(4), 0, 0, &cam);
    if (rc < 0) throw std::runtime_error("camera model: " + status_text(rc));
    rc = racs_rayplane_create_simple(cam, 4, 1, &rp_);
    racs_camera_destroy(cam);
    if (rc < 0) throw std::runtime_error("ray-plane triangulator: " + status_text(rc));
}

StripeTriangulator::~StripeTriangulator()
{
    racs_rayplane_destroy(rp_);
    racs_peak_destroy(pk_);
}

long StripeTriangulator::add_points(const cv::Mat &gray, const double plane[4], const double offset[3],
                                    std::vector<double> &xyz, std::vector<float> *peaks)
{
    if (gray.type() != CV_8UC1) throw std::runtime_error("stripe frames must be 8-bit grey");
    const int n = s_.peak_axis == RACS_PEAK_ROWS ? gray.rows : gray.cols;
    std::vector<racs_peak_result> res(static_cast<size_t>(n));
    racs_peak_frame f = racs_peak_frame_make(gray.data, gray.cols, gray.rows, gray.step, 8);
    int got = racs_peak_find(pk_, &f, res.data(), n);
    if (got < 0) throw std::runtime_error("stripe detector: " + status_text(got));
    std::vector<double> pos(static_cast<size_t>(got)), pts(static_cast<size_t>(got) * 3);
    std::vector<uint8_t> valid(static_cast<size_t>(got));
    for (int i = 0; i < got; i++) {
        pos[size_t(i)] = double(res[size_t(i)].pos);   // NaN: no peak in this profile
        if (peaks) peaks->push_back(float(pos[size_t(i)]));
    }
    const int axis = s_.peak_axis == RACS_PEAK_ROWS ? RACS_PROFILE_ROWS : RACS_PROFILE_COLS;
    long k = racs_rayplane_profile(rp_, plane, pos.data(), 1, size_t(got), axis, 0.0, 1.0, nullptr, pts.data(), 3,
                                   valid.data());
    if (k < 0) throw std::runtime_error("triangulation: " + status_text(int(k)));
    const Eigen::Vector3d off = offset ? Eigen::Vector3d(offset[0], offset[1], offset[2]) : Eigen::Vector3d::Zero();
    long added = 0;
    for (int i = 0; i < got; i++) {
        if (!valid[size_t(i)]) continue;
        const Eigen::Vector3d q = s_.cam_to_rig * Eigen::Map<const Eigen::Vector3d>(&pts[size_t(i) * 3]) + off;
        xyz.insert(xyz.end(), q.data(), q.data() + 3);
        added++;
    }
    return added;
}

Grid points_to_grid(const std::vector<double> &xyz, double cell, int mode)
{
    const size_t n = xyz.size() / 3;
    if (n == 0) throw std::runtime_error("no points to grid");
    double lo[2] = {std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
    double hi[2] = {-lo[0], -lo[1]};
    for (size_t i = 0; i < n; i++)
        for (int a = 0; a < 2; a++) lo[a] = std::min(lo[a], xyz[3 * i + a]), hi[a] = std::max(hi[a], xyz[3 * i + a]);
    // Cell centres on multiples of the cell size, so grids of successive scans align.
    const double x0 = std::floor(lo[0] / cell) * cell, y0 = std::floor(lo[1] / cell) * cell;
    const int nx = int(std::floor((hi[0] - x0) / cell + 0.5)) + 1, ny = int(std::floor((hi[1] - y0) / cell + 0.5)) + 1;
    if (nx > 20000 || ny > 20000) throw std::runtime_error("points spread over an implausibly large area");
    return points_to_grid_at(xyz, nx, ny, x0, y0, cell, mode);
}

VisionNgaScanner::VisionNgaScanner(const StripeSetup &s, const NgaGeometry &g, SourceFactory open)
    : tri_(s), g_(g), open_(std::move(open))
{
}

NuggetScan VisionNgaScanner::scan_nugget(double speed, const AbortFlag &abort)
{
    std::unique_ptr<FrameSource> src = open_();
    double dir[3] = {g_.dir[0], g_.dir[1], g_.dir[2]};
    NuggetScan s;
    std::vector<double> xyz;
    Frame f;
    double t0 = 0;
    while (s.frames < g_.max_frames && src->grab(f)) {
        if (abort) throw std::runtime_error("aborted");
        if (s.frames == 0) t0 = f.t_s;
        // On-line timing (§3.3.3): this frame's own timestamp places it along the scan.
        double off[3];
        int rc = racs_triangulate_motion_offset(dir, speed, f.t_s, t0, off);
        if (rc < 0) throw std::runtime_error("NGA motion: " + status_text(rc));
        for (int a = 0; a < 3; a++) off[a] -= g_.tcp_index[a];   // TCP-relative coordinates
        const size_t before = s.peaks.size();
        tri_.add_points(f.gray, g_.laser_plane_cam, off, xyz, &s.peaks);
        s.peak_cols = int(s.peaks.size() - before);
        s.frames++;
    }
    if (s.frames < 2) throw std::runtime_error("the NGA camera delivered fewer than 2 frames");
    s.last_frame_s = std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
    Grid g = points_to_grid(xyz, g_.cell_mm, RACS_GRID_MIN);
    // Nugget selection (§3.4.1): keep what lies below z' (TCP-relative).
    const double plane[4] = {0, 0, 1, g_.z_ref_mm - g_.tcp_index[2]};
    long kept = racs_grid_select_plane(g.z.data(), g.cols, g.rows, g.x0_mm, g.y0_mm, g.cell_mm, plane, -1);
    if (kept < 0) throw std::runtime_error("nugget selection: " + status_text(int(kept)));
    if (kept == 0) throw std::runtime_error("no nugget below the reference plane z' in the NGA scan");
    int c0 = g.cols, c1 = -1, r0 = g.rows, r1 = -1;
    for (int r = 0; r < g.rows; r++)
        for (int c = 0; c < g.cols; c++)
            if (!std::isnan(g.at(c, r))) c0 = std::min(c0, c), c1 = std::max(c1, c), r0 = std::min(r0, r), r1 = std::max(r1, r);
    s.lower = Grid(c1 - c0 + 1, r1 - r0 + 1, g.cell_mm);
    s.lower.x0_mm = g.x_of(c0);
    s.lower.y0_mm = g.y_of(r0);
    for (int r = r0; r <= r1; r++)
        for (int c = c0; c <= c1; c++) s.lower.at(c - c0, r - r0) = g.at(c, r);
    s.nugget_id = ++scans_;
    return s;
}

Grid points_to_grid_at(const std::vector<double> &xyz, int nx, int ny, double x0, double y0, double cell, int mode)
{
    Grid g(nx, ny, cell);
    g.x0_mm = x0;
    g.y0_mm = y0;
    long used = racs_grid_from_points(xyz.data(), 3, xyz.size() / 3, nx, ny, x0, y0, cell, mode, g.z.data(), nullptr);
    if (used < 0) throw std::runtime_error("gridding: " + status_text(int(used)));
    return g;
}

VisionSgaScanner::VisionSgaScanner(const StripeSetup &s, const GalvoModel &g, const Config &c, Start start)
    : tri_(s), g_(g), c_(c), start_(std::move(start))
{
}

CrucibleScan VisionSgaScanner::scan_crucible(bool global, double x0, double x1, const AbortFlag &abort)
{
    std::unique_ptr<SgaFrameSource> src = start_(global, x0, x1);
    CrucibleScan s;
    s.global = global;
    std::vector<double> xyz;
    SgaFrame f;
    while (src->next(f)) {
        if (abort) throw std::runtime_error("aborted");
        double plane[4];
        int rc = racs_triangulate_galvo_plane(g_.axis_point, g_.axis_dir, g_.n_ref, g_.scale, g_.cmd_zero, g_.offset,
                                              g_.max_mech, double(f.galvo), plane);
        if (rc < 0) throw std::runtime_error("galvo word " + std::to_string(f.galvo) + ": " + status_text(rc));
        tri_.add_points(f.gray, plane, nullptr, xyz);
        s.frames++;
        s.last_frame_s = f.t_s;
    }
    if (s.frames == 0) throw std::runtime_error("the SGA camera delivered no frames");
    const double R = c_.crucible_in * 25.4 / 2;
    if (global) {
        const double cell = c_.sga_global_cell_mm;
        const int n = int(std::ceil(2 * R / cell)) + 1;
        s.band = points_to_grid_at(xyz, n, n, -R, -R, cell, RACS_GRID_MAX);
    } else {
        const double cell = c_.sga_cell_mm;
        const double lo = std::max(-R, x0), hi = std::min(R, x1);
        if (!(hi > lo)) throw std::runtime_error("the local band lies outside the crucible");
        // Columns on the crucible map's own cell centres, so the patch copies cells exactly.
        const double c0 = -R + std::ceil((lo + R) / cell) * cell;
        const int nx = int(std::floor((hi - c0) / cell)) + 1, ny = int(std::ceil(2 * R / cell)) + 1;
        s.band = points_to_grid_at(xyz, nx, ny, c0, -R, cell, RACS_GRID_MAX);
    }
    s.band_x0 = s.band.x0_mm;
    s.band_x1 = s.band.x_of(s.band.cols - 1);
    return s;
}

void fill_single_holes(Grid &g)
{
    const Grid o = g;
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
            if (k >= 4) g.at(c, r) = s / k;
        }
}

}  // namespace racs
