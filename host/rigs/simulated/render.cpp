#include "rigs/simulated/render.h"

#include <racs/peak.h>
#include <racs/triangulate.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

namespace racs {
namespace sim {

static const double kPi = 3.14159265358979323846;
// The first stretch of a laser ray past its dip below the top surface that
// the engine's ray test covers before the rest (a nugget's overhang is
// shorter than the largest nugget).
static const double kExactStretchMm = 20;
// Where the top surface is steeper than this (its slope squared: 63 degrees)
// it is a nugget's side, under which the body may overhang.
static const double kCliffSlope2 = 4;

// The first hull the segment A -> B meets: first the bodies that are the
// top surface along it, looked up in cell steps from `from` (the length
// along A -> B where it first dipped under the top) on, only where it runs
// under the top if `under_only` (Bullet's test against one body each,
// cheap), then, if none of them is in the way, the whole world's ray test
// over A -> far (the segment runs under an overhang; skipped when no body
// was a candidate and `always` is false: the crucible's own field is
// exact). *hit: the point, *n: the outward normal.
static bool hull_hit(const RigidWorld &w, const Vec3 &A, const Vec3 &B, double from, bool under_only, const Vec3 &far, bool always,
                     Vec3 *hit, Vec3 *n)
{
    const Vec3 d{B.x - A.x, B.y - A.y, B.z - A.z};
    const double len = std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z);
    int ids[32], n_ids = 0;
    double best = 2;
    for (double s = from; s <= len && n_ids < 32; s += w.cell()) {
        const double f = s / len, x = A.x + f * d.x, y = A.y + f * d.y;
        if (under_only && A.z + f * d.z >= w.height(x, y)) continue;   // above the top: free
        const int id = w.top_body(x, y);
        if (id < 0 || std::find(ids, ids + n_ids, id) != ids + n_ids) continue;
        ids[n_ids++] = id;
        double fr;
        Vec3 nrm;
        if (w.ray_hit_body(id, A, B, &fr, &nrm) && fr < best) best = fr, *n = nrm;
    }
    if (best <= 1) {
        *hit = {A.x + best * d.x, A.y + best * d.y, A.z + best * d.z};
        return true;
    }
    double fr;
    if ((n_ids > 0 || always) && w.ray_hit(A, far, &fr, n)) {
        *hit = {A.x + fr * (far.x - A.x), A.y + fr * (far.y - A.y), A.z + fr * (far.z - A.z)};
        return true;
    }
    return false;
}

RigGeometry rig_geometry(const std::string &name, double s, double sn)
{
    RigGeometry g;
    if (name == "factory") {           // figure E-1/E-2, factory column
        g.sga_b_mm = 47 * 25.4;
        g.sga_px = 1000;
        // Figure E-1's W (36") is the view at the top of the charge, not at
        // the floor: the camera looks down from H on the axis, so its view
        // narrows with height. Sized at the floor (36" + 120 mm, session 1)
        // it saw only r < 292 mm at the rim and the crown's map stood still
        // (docs/demo.md). Here W plus the wall (2 x 10 mm) fits at h' + crown
        // (23.5" + 3"): 1 835 mm at the floor.
        const double top = (23.5 + 3) * 25.4;
        g.sga_fov_mm = (36 * 25.4 + 20) * g.sga_H_mm / (g.sga_H_mm - top);
        // The sheet must reach the far wall from the floor (50 deg from the
        // vertical at b = 47") up to h' + crown (67 deg) and the axis at the
        // floor (41 deg, the word's zero): +-14 deg mechanical (+-28 optical),
        // within the 6860's 20 deg. +-6 deg reached only 53 deg: above ~400 mm
        // the far half was out of reach and a global scan saw nothing.
        g.sga_galvo_half_deg = 14;
        g.nga_gamma_deg = 12;
        g.nga_px = 1000;
        g.nga_fov_mm = 110;            // 0.11 mm per pixel
    } else if (name != "lab") {
        throw std::runtime_error("geometry must be lab or factory");
    }
    if (!(s > 0.05 && s <= 1) || !(sn > 0.05 && sn <= 1)) throw std::runtime_error("pixel scales must lie in (0.05, 1]");
    g.sga_px = std::max(64, int(g.sga_px * s));
    g.nga_px = std::max(64, int(g.nga_px * sn));
    return g;
}

static Intrinsics square_camera(int px, double f)
{
    Intrinsics in;
    const double c = (px - 1) / 2.0;
    in.camera_matrix = (cv::Mat_<double>(3, 3) << f, 0, c, 0, f, c, 0, 0, 1);
    in.dist_coeffs = cv::Mat::zeros(1, 5, CV_64F);
    in.image_size = cv::Size(px, px);
    return in;
}

StripeSetup sga_setup(const RigGeometry &g)
{
    StripeSetup s;
    s.intrinsics = square_camera(g.sga_px, g.sga_px * g.sga_H_mm / g.sga_fov_mm);
    s.peak_axis = RACS_PEAK_ROWS;
    s.detector = RACS_PEAK_GAUSS3;
    s.threshold = 25;
    // camera (x right, y down, z forward = down) -> SGA frame (z up from the crucible floor)
    // camera looking down from (0, 0, H): x along x, y and z reversed
    s.cam_to_rig = Eigen::Isometry3d::Identity();
    s.cam_to_rig.linear() = Eigen::Vector3d(1, -1, -1).asDiagonal();
    s.cam_to_rig.translation() = Eigen::Vector3d(0, 0, g.sga_H_mm);
    return s;
}

GalvoModel sga_galvo(const RigGeometry &g, int side)
{
    GalvoModel m;
    const double b = side == 0 ? g.sga_b_mm : -g.sga_b_mm;
    // Mirror axis along y beside the camera; at cmd_zero the sheet aims at the floor centre.
    m.axis_point[0] = b;
    m.axis_point[1] = m.axis_point[2] = 0;
    m.axis_dir[0] = 0, m.axis_dir[1] = 1, m.axis_dir[2] = 0;
    m.n_ref[0] = g.sga_H_mm, m.n_ref[1] = 0, m.n_ref[2] = b;
    m.scale = g.sga_galvo_half_deg * kPi / 180 / 32768;   // mechanical, over the word range
    m.cmd_zero = 32768;
    m.offset = 0;
    m.max_mech = 20.0 * kPi / 180;       // the 6860 galvanometer's limit
    return m;
}

// NGA camera pose: below the nugget, its axis at gamma to the vertical laser sheet x = 0.
static void nga_pose(const RigGeometry &g, double xc[3], double yc[3], double zc[3], double C[3])
{
    const double ga = g.nga_gamma_deg * kPi / 180, tz = g.z_ref_mm - 30;
    zc[0] = std::sin(ga), zc[1] = 0, zc[2] = std::cos(ga);
    yc[0] = 0, yc[1] = 1, yc[2] = 0;
    xc[0] = std::cos(ga), xc[1] = 0, xc[2] = -std::sin(ga);
    C[0] = -g.nga_h_mm * zc[0], C[1] = 0, C[2] = tz - g.nga_h_mm * zc[2];
}

StripeSetup nga_setup(const RigGeometry &g)
{
    double xc[3], yc[3], zc[3], C[3];
    nga_pose(g, xc, yc, zc, C);
    StripeSetup s;
    s.intrinsics = square_camera(g.nga_px, g.nga_px * g.nga_h_mm / g.nga_fov_mm);
    s.peak_axis = RACS_PEAK_ROWS;
    s.detector = RACS_PEAK_GAUSS3;
    s.threshold = 25;
    s.cam_to_rig = Eigen::Isometry3d::Identity();   // columns: the camera's axes; translation: its centre
    s.cam_to_rig.linear().col(0) = Eigen::Map<const Eigen::Vector3d>(xc);
    s.cam_to_rig.linear().col(1) = Eigen::Map<const Eigen::Vector3d>(yc);
    s.cam_to_rig.linear().col(2) = Eigen::Map<const Eigen::Vector3d>(zc);
    s.cam_to_rig.translation() = Eigen::Map<const Eigen::Vector3d>(C);
    return s;
}

NgaGeometry nga_geometry(const RigGeometry &g, double half_len)
{
    double xc[3], yc[3], zc[3], C[3];
    nga_pose(g, xc, yc, zc, C);
    NgaGeometry n;
    n.laser_plane_cam[0] = xc[0], n.laser_plane_cam[1] = yc[0], n.laser_plane_cam[2] = zc[0];
    n.laser_plane_cam[3] = -C[0];
    n.dir[0] = 1, n.dir[1] = 0, n.dir[2] = 0;
    n.tcp_index[0] = -half_len, n.tcp_index[1] = 0, n.tcp_index[2] = g.z_ref_mm;
    n.z_ref_mm = g.z_ref_mm;
    n.cell_mm = 1;
    return n;
}

Renderer::Renderer(const RigGeometry &g, uint64_t seed)
    : g_(g), galvo_{sga_galvo(g, 0), sga_galvo(g, 1)}, sga_(sga_setup(g)), nga_(nga_setup(g)), seed_(seed), rng_(seed)
{
    // near-Gaussian sensor noise (a sum of four uniforms) of noise_dn standard deviation
    noise_.resize(size_t(1) << 18);
    uint64_t x = (seed * 0x9E3779B97F4A7C15ull) | 1;
    const double k = g_.noise_dn / 0.57735;
    for (float &v : noise_) {
        x ^= x << 13, x ^= x >> 7, x ^= x << 17;
        v = float(k * ((double(x & 0xffff) + double((x >> 16) & 0xffff) + double((x >> 32) & 0xffff) +
                        double((x >> 48) & 0xffff)) / 65536.0 - 2.0));
    }
}

void Renderer::seed_frame(uint64_t key)
{
    // splitmix64 of the seed and the key: neighbouring keys give unrelated streams
    uint64_t z = seed_ * 0x9E3779B97F4A7C15ull + key + 0x9E3779B97F4A7C15ull;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    rng_.seed(z ^ (z >> 31));
}

double Renderer::speckle()
{
    std::normal_distribution<double> n(1.0, g_.speckle);
    return std::clamp(n(rng_), 0.2, 2.2);
}

void Renderer::splat(cv::Mat &acc, double u, double v, double amp)
{
    const int r = int(std::lround(v));
    if (r < 0 || r >= acc.rows) return;
    const double s = g_.beam_sigma_px;
    float *row = acc.ptr<float>(r);
    const int c0 = std::max(0, int(std::floor(u - 4 * s))), c1 = std::min(acc.cols - 1, int(std::ceil(u + 4 * s)));
    for (int c = c0; c <= c1; c++) {
        const double d = (c - u) / s;
        row[c] = std::max(row[c], float(amp * std::exp(-0.5 * d * d)));
    }
}

cv::Mat Renderer::finish(const cv::Mat &acc)
{
    cv::Mat out(acc.rows, acc.cols, CV_8UC1);
    // Sensor noise per pixel from the table (a random window of it per row,
    // drawn from the frame's stream), then 8 bits with saturation. A window
    // instead of a draw per pixel: the same distribution at a tenth of the
    // cost, which at 500 frames/s and 250 000 pixels was most of the render.
    const float bg = float(g_.background_dn);
    for (int r = 0; r < acc.rows; r++) {
        const float *a = acc.ptr<float>(r);
        const float *t = noise_.data() + (rng_() % (noise_.size() - size_t(acc.cols)));
        uint8_t *o = out.ptr<uint8_t>(r);
        for (int c = 0; c < acc.cols; c++) {
            const float v = std::min(std::max(bg + a[c] + t[c], 0.0f), 255.0f);
            o[c] = uint8_t(v + 0.5f);
        }
    }
    return out;
}

static bool sga_plane_rig(const GalvoModel &m, double H, uint16_t word, double n[3], double *d)
{
    double p[4];
    if (racs_triangulate_galvo_plane(m.axis_point, m.axis_dir, m.n_ref, m.scale, m.cmd_zero, m.offset, m.max_mech,
                                     double(word), p) != 0)
        return false;
    // camera -> rig: x = xc, y = -yc, z = H - zc
    n[0] = p[0], n[1] = -p[1], n[2] = -p[2];
    *d = p[3] - p[2] * H;
    return std::fabs(n[0]) > 1e-9;
}

double Renderer::sga_sheet_x(int side, uint16_t word, double z) const
{
    double n[3], d;
    if (!sga_plane_rig(galvo_[side], g_.sga_H_mm, word, n, &d)) return NAN;
    return (d - n[2] * z) / n[0];
}

cv::Mat Renderer::sga_frame(const RigidWorld &w, int side, uint16_t word)
{
    const double H = g_.sga_H_mm, f = sga_.intrinsics.camera_matrix.at<double>(0, 0),
                 cc = sga_.intrinsics.camera_matrix.at<double>(0, 2);
    cv::Mat acc(g_.sga_px, g_.sga_px, CV_32F, cv::Scalar(0));
    double n[3], d;
    if (!sga_plane_rig(galvo_[side], H, word, n, &d)) return finish(acc);
    // Sheet rays: perpendicular to the mirror axis (y), going down.
    double dir[3] = {n[2], 0, -n[0]};
    if (dir[2] > 0) dir[0] = -dir[0], dir[2] = -dir[2];
    const double dl = std::sqrt(dir[0] * dir[0] + dir[2] * dir[2]);
    dir[0] /= dl, dir[2] /= dl;
    // The charge's highest point (the walls aside): rays march finely only below it.
    const double R = w.radius();
    const float cmax = float(w.top_inside());   // kept by the world (a scan of the 36" field per frame cost more than the frame)
    const double rim = w.depth(), top = std::max<double>(cmax, 0) + 1;
    const double half = -w.x0();
    const double dy = 0.7 * (H - std::max(top, rim * 0.5)) / f;
    const double step = w.cell();
    for (double y = -half; y <= half; y += dy) {
        // The mirror line: the sheet contains the axis, so the ray starts on it at this y.
        const double S[3] = {galvo_[side].axis_point[0], y, H};
        // Down to the rim: only the thin wall (R .. R + 10 mm, up to the rim) can stop it.
        const double t_rim = (H - rim) / -dir[2];
        double t0 = (H - std::max(top, rim)) / -dir[2];
        bool blocked = false;
        const double t_top = (H - top) / -dir[2];
        for (double t = t_rim; t <= t_top; t += 3) {
            const double px = S[0] + t * dir[0], rr = std::sqrt(px * px + y * y);
            if (rr > R && rr <= R + 10) { blocked = true; break; }
        }
        if (blocked) continue;
        if (top < rim) t0 = t_top;
        double tp = t0, t = t0;
        bool hit = false;
        for (; S[2] + t * dir[2] > -5; t += step) {
            const double px = S[0] + t * dir[0], pz = S[2] + t * dir[2];
            if (pz <= w.height(px, y)) { hit = true; break; }
            tp = t;
        }
        if (!hit) continue;
        for (int k = 0; k < 8; k++) {   // refine the laser's first contact on the field
            const double tm = (tp + t) / 2;
            if (S[2] + tm * dir[2] <= w.height(S[0] + tm * dir[0], y)) t = tm;
            else tp = tm;
        }
        double P[3] = {S[0] + t * dir[0], y, S[2] + t * dir[2]};
        const double e = 1.5;
        const double gx = (w.height(P[0] + e, y) - w.height(P[0] - e, y)) / (2 * e),
                     gy = (w.height(P[0], y + e) - w.height(P[0], y - e)) / (2 * e);
        // Incidence (§3.2.1): a surface turned away from the beam is not lit.
        double cos_i = (gx * dir[0] - dir[2]) / std::sqrt(gx * gx + gy * gy + 1);   // n . (-dir), n = (-gx, -gy, 1)/|.|
        // Above the top surface the ray is in free space (no body reaches
        // higher), and where the top is no steeper than 63 degrees it is the
        // body's own top within the field's millimetre. Where it is steeper
        // (a nugget's side: a cliff in the field, under which the body may
        // overhang) the bodies themselves say where the ray stops: on the
        // hull it meets over the next stretch, or further on under the
        // overhang. Where no body is the top along the stretch (the
        // crucible's floor and wall), the field is exact.
        if (exact_rays_ && !w.has_raised_surface() && gx * gx + gy * gy > kCliffSlope2) {
            const double t_end = (S[2] + 5) / -dir[2], ta = std::max(t0, tp - 2), tb = std::min(t_end, t + kExactStretchMm);
            const Vec3 A{S[0] + ta * dir[0], y, S[2] + ta * dir[2]}, B{S[0] + tb * dir[0], y, S[2] + tb * dir[2]},
                       far{S[0] + t_end * dir[0], y, S[2] + t_end * dir[2]};
            Vec3 q, nrm;
            if (hull_hit(w, A, B, tp - ta, false, far, false, &q, &nrm)) {
                P[0] = q.x, P[2] = q.z;
                cos_i = -(nrm.x * dir[0] + nrm.z * dir[2]);   // n . (-dir)
            }
        }
        if (cos_i < 0.08) continue;
        // The camera's line of sight must be free (walls and nuggets hide what
        // lies behind them): free where it runs above the top surface; where it
        // dips below, the engine's ray test says whether a body is in the way
        // or the line passes under an overhang.
        const double V[3] = {-P[0], -P[1], H - P[2]};
        const double vl = std::sqrt(V[0] * V[0] + V[1] * V[1] + V[2] * V[2]);
        bool seen = true;
        for (double s = 2; ; s += 1.5) {
            const double q[3] = {P[0] + s * V[0] / vl, P[1] + s * V[1] / vl, P[2] + s * V[2] / vl};
            // Above the charge only the wall could hide it (and the camera looks down from the axis).
            if (q[2] > top) {
                if (P[0] * P[0] + P[1] * P[1] > R * R) seen = q[2] > rim || P[2] >= rim - 1;
                break;
            }
            if (q[2] < w.height(q[0], q[1]) - 0.3) {
                if (exact_rays_ && !w.has_raised_surface()) {
                    const double s_top = (top - P[2]) / (V[2] / vl);
                    const Vec3 A{P[0] + 0.5 * V[0] / vl, P[1] + 0.5 * V[1] / vl, P[2] + 0.5 * V[2] / vl},
                               B{P[0] + s_top * V[0] / vl, P[1] + s_top * V[1] / vl, top};
                    Vec3 at, nrm;
                    seen = !hull_hit(w, A, B, s - 0.5, true, B, true, &at, &nrm);
                    if (seen && P[0] * P[0] + P[1] * P[1] > R * R) seen = P[2] >= rim - 1;
                } else {
                    seen = false;
                }
                break;
            }
        }
        if (!seen) continue;
        const double zc = H - P[2];
        const double u = f * P[0] / zc + cc, v = f * -P[1] / zc + cc;
        std::normal_distribution<double> jit(0, 0.08);
        splat(acc, u + jit(rng_), v, g_.peak_dn * (0.35 + 0.65 * cos_i) * speckle());
    }
    return finish(acc);
}

cv::Mat Renderer::nga_frame(const Raster &nug, double tcp_x)
{
    double xc[3], yc[3], zc[3], C[3];
    nga_pose(g_, xc, yc, zc, C);
    const double f = nga_.intrinsics.camera_matrix.at<double>(0, 0), cc = nga_.intrinsics.camera_matrix.at<double>(0, 2);
    cv::Mat acc(g_.nga_px, g_.nga_px, CV_32F, cv::Scalar(0));
    const double zr = g_.z_ref_mm, flange_r = 45;
    // The nugget's lower surface at TCP-relative (x, y): bilinear where the 4 cells are known.
    auto lo_at = [&](double x, double y, double *z) {
        const double fc = (x - nug.x0) / nug.cell, fr = (y - nug.y0) / nug.cell;
        const int c = int(std::floor(fc)), r = int(std::floor(fr));
        if (c < 0 || r < 0 || c + 1 >= nug.cols || r + 1 >= nug.rows) return false;
        const float a = nug.lo[size_t(r) * nug.cols + c], b = nug.lo[size_t(r) * nug.cols + c + 1],
                    e = nug.lo[size_t(r + 1) * nug.cols + c], g = nug.lo[size_t(r + 1) * nug.cols + c + 1];
        if (std::isnan(a) || std::isnan(b) || std::isnan(e) || std::isnan(g)) return false;
        const double u = fc - c, v = fr - r;
        *z = (1 - v) * ((1 - u) * a + u * b) + v * ((1 - u) * e + u * g);
        return true;
    };
    const double dy = 0.6 * g_.nga_fov_mm / g_.nga_px;
    for (double y = -g_.nga_fov_mm / 2; y <= g_.nga_fov_mm / 2; y += dy) {
        const double xr = -tcp_x;   // the sheet x = 0 in TCP-relative coordinates
        double lo, P[3] = {0, y, 0}, cos_i = 1;
        if (lo_at(xr, y, &lo)) {
            P[2] = zr + lo;
            double l1, l2, l3, l4;
            if (lo_at(xr + 1, y, &l1) && lo_at(xr - 1, y, &l2) && lo_at(xr, y + 1, &l3) && lo_at(xr, y - 1, &l4)) {
                const double gx = (l1 - l2) / 2, gy = (l3 - l4) / 2;
                cos_i = 1 / std::sqrt(1 + gx * gx + gy * gy);   // the beam goes straight up
            } else {
                cos_i = 0.05;   // the outline's flank
            }
            if (cos_i < 0.1) continue;
            bool seen = true;
            const double V[3] = {C[0] - P[0], C[1] - P[1], C[2] - P[2]};
            const double vl = std::sqrt(V[0] * V[0] + V[1] * V[1] + V[2] * V[2]);
            for (double s = 1.5; s < 90; s += 1) {
                const double q[3] = {P[0] + s * V[0] / vl, P[1] + s * V[1] / vl, P[2] + s * V[2] / vl};
                double lq;
                if (lo_at(q[0] - tcp_x, q[1], &lq) && q[2] > zr + lq + 0.3 && q[2] < zr) { seen = false; break; }
            }
            if (!seen) continue;
        } else if (xr * xr + y * y <= flange_r * flange_r) {
            P[2] = zr + 2;   // the manipulator's flange, just above z'
        } else {
            continue;
        }
        const double D[3] = {P[0] - C[0], P[1] - C[1], P[2] - C[2]};
        const double X = xc[0] * D[0] + xc[1] * D[1] + xc[2] * D[2], Y = yc[0] * D[0] + yc[1] * D[1] + yc[2] * D[2],
                     Z = zc[0] * D[0] + zc[1] * D[1] + zc[2] * D[2];
        if (Z <= 1) continue;
        std::normal_distribution<double> jit(0, 0.08);
        splat(acc, f * X / Z + cc + jit(rng_), f * Y / Z + cc, g_.peak_dn * (0.35 + 0.65 * cos_i) * speckle());
    }
    return finish(acc);
}

}  // namespace sim
}  // namespace racs
