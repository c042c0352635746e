// hw_scene - renders a known scene for racsd's `rig: hardware` test
// (test_racsd_hw.py): the frames a real NGA and SGA camera would deliver, as
// image folders, plus the calibration racs-calib would produce and a racsd
// config, and evaluates a placement against the true scene.
//
//   hw_scene render OUT [--fps F] [--speed S] [--sga-scanners 2]
//                                               OUT/{nga,sga}/frame_NNNNNN.png, OUT/racsd.yml, OUT/*_intrinsics.yml;
//                                               with two SGA scanners (one per half) also OUT/sga2/
//   hw_scene check OUT X Y Z YAW_DEG            where a box held as scanned, lowered with its TCP at
//                                               (X, Y, Z) of the SGA frame and turned by YAW, rests on the true surface
//
// The scene: a 12" crucible (150 mm deep) whose floor is covered 30 mm high
// by three convex slabs except for one pocket at the wall, 56 mm wide and
// 90 mm deep (x < -R + 90, |y| < 28; its inner 20 mm lie in the slab's laser
// shadow): the only place low enough for the
// nugget, a 30 x 20 x 20 mm box held by its top. The NGA and SGA frames are
// rendered by the virtual rig's renderer (host/rigs/simulated/render.h) with noise and
// speckle; both cameras run at --fps, the rate the firmware's VSYNC runs at.
// nga_to_robot and sga_to_robot are not the identity (rotations about the
// vertical and offsets), so the test sees that racsd goes through both.
#include "cell/config.h"
#include "rigs/hardware/hw_rig.h"
#include "vision/intrinsics.h"
#include "rigs/simulated/render.h"
#include "rigs/simulated/rigid_world.h"

#include <opencv2/imgcodecs.hpp>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <sys/stat.h>
#include <vector>

using namespace racs;

namespace {

const double kPi = 3.14159265358979323846;
const double kDepth = 150, kSlab = 30, kPocketX = 90, kPocketHalfY = 28;
const double kBox[3] = {30, 20, 20};
const double kGraspOffset = 8;
const double kNgaHalf = 40;   // the NGA pass: TCP from -40 to +40 mm across the sheet

struct P2 { double x, y; };

std::vector<P2> clip(const std::vector<P2> &poly, double a, double b, double c)   // keep a x + b y <= c
{
    std::vector<P2> out;
    for (size_t i = 0; i < poly.size(); i++) {
        const P2 p = poly[i], q = poly[(i + 1) % poly.size()];
        const double fp = a * p.x + b * p.y - c, fq = a * q.x + b * q.y - c;
        if (fp <= 0) out.push_back(p);
        if ((fp < 0) != (fq < 0) && fp != fq) {
            const double t = fp / (fp - fq);
            out.push_back({p.x + t * (q.x - p.x), p.y + t * (q.y - p.y)});
        }
    }
    return out;
}

// A convex prism (polygon in the SGA frame, TCP at the origin on its top).
sim::Nugget prism(const std::vector<P2> &poly, double h, uint64_t id)
{
    sim::Nugget n;
    n.id = id;
    const int m = int(poly.size());
    for (const P2 &p : poly) n.v.push_back({p.x, p.y, 0});
    for (const P2 &p : poly) n.v.push_back({p.x, p.y, -h});
    for (int i = 1; i + 1 < m; i++) {
        n.tri.insert(n.tri.end(), {0, i, i + 1});
        n.tri.insert(n.tri.end(), {m, m + i + 1, m + i});
    }
    for (int i = 0; i < m; i++) {
        const int j = (i + 1) % m;
        n.tri.insert(n.tri.end(), {i, m + i, j});
        n.tri.insert(n.tri.end(), {j, m + i, m + j});
    }
    n.volume_mm3 = 1;
    n.mass_g = 1;
    n.size_mm = 1;
    return n;
}

// Grasped off its centre (the box centre 8 mm along +x of the TCP), so a wrong
// rotation between the frames moves its footprint, not only turns it.
sim::Nugget box_nugget()
{
    const double hx = kBox[0] / 2, hy = kBox[1] / 2, ox = kGraspOffset;
    return prism({{ox - hx, -hy}, {ox + hx, -hy}, {ox + hx, hy}, {ox - hx, hy}}, kBox[2], 1);
}

Config scene_config(double fps, double speed)
{
    Config c;
    c.crucible_in = 12;
    c.crucible_depth_mm = kDepth;
    c.rim_margin_mm = 50;
    c.sga_cell_mm = c.nga_cell_mm = c.sga_global_cell_mm = 2;
    c.nga_frame_rate = c.sga_frame_rate = fps;
    c.nga_speed_mm_s = speed;
    c.pack_annulus_mm = 100;
    return c;
}

void build_world(sim::RigidWorld &w)
{
    const double R = w.radius() - 3;
    std::vector<P2> circle;
    for (int i = 0; i < 96; i++) circle.push_back({R * std::cos(2 * kPi * i / 96), R * std::sin(2 * kPi * i / 96)});
    const double xc = -w.radius() + kPocketX;
    const std::vector<std::vector<P2>> slabs = {
        clip(circle, -1, 0, -(xc + 1)),                                  // x >= xc + 1
        clip(clip(circle, 1, 0, xc - 1), 0, -1, -(kPocketHalfY + 1)),    // x <= xc - 1, y >= 29
        clip(clip(circle, 1, 0, xc - 1), 0, 1, -(kPocketHalfY + 1)),     // x <= xc - 1, y <= -29
    };
    uint64_t id = 100;
    for (const auto &s : slabs) {
        const sim::Nugget n = prism(s, kSlab, id++);
        w.place(n, 0, 0, 0, kSlab + 30);
    }
}

// A galvo model into one scanner's configuration keys (sga_galvo_* or sga2_galvo_*);
// scalars: scale, cmd_zero, offset, max_mech.
void put_galvo(const GalvoModel &g, Vec3d &point, Vec3d &dir, Vec3d &n_ref, std::array<double *, 4> scalars)
{
    for (size_t i = 0; i < 3; i++) point[i] = g.axis_point[i], dir[i] = g.axis_dir[i], n_ref[i] = g.n_ref[i];
    *scalars[0] = g.scale;
    *scalars[1] = g.cmd_zero;
    *scalars[2] = g.offset;
    *scalars[3] = g.max_mech;
}

int render(const std::string &out, double fps, double speed, int scanners)
{
    mkdir(out.c_str(), 0755);
    mkdir((out + "/nga").c_str(), 0755);
    mkdir((out + "/sga").c_str(), 0755);
    if (scanners == 2) mkdir((out + "/sga2").c_str(), 0755);
    const sim::RigGeometry g = sim::rig_geometry("lab", 0.6, 0.5);
    Config c = scene_config(fps, speed);
    sim::RigidWorld w(c.crucible_in, c.crucible_depth_mm, 1.0, 50, sim::Bottom::flat);
    build_world(w);
    sim::Renderer ren(g, 7);

    // Calibration, as racs-calib would give it (exact here).
    const StripeSetup ns = sim::nga_setup(g), ss = sim::sga_setup(g);
    const NgaGeometry ng = sim::nga_geometry(g, kNgaHalf);
    const GalvoModel gm = sim::sga_galvo(g, 0);
    IntrinsicsOptions io;
    write_intrinsics(out + "/nga_intrinsics.yml", ns.intrinsics, io);
    write_intrinsics(out + "/sga_intrinsics.yml", ss.intrinsics, io);
    c.nga_intrinsics = out + "/nga_intrinsics.yml";
    c.sga_intrinsics = out + "/sga_intrinsics.yml";
    c.nga_camera = "folder:" + out + "/nga";
    c.sga_camera = "folder:" + out + "/sga";
    c.nga_cam_to_nga = ns.cam_to_rig;
    for (int i = 0; i < 4; i++) c.nga_laser_plane[size_t(i)] = ng.laser_plane_cam[i];
    c.nga_to_robot = rigid_rz(-20, {300, 120, 450});
    c.sga_to_robot = rigid_rz(30, {-800, 250, -120});
    const Eigen::Isometry3d &N = c.nga_to_robot;
    const Eigen::Vector3d dir = N.linear().col(0), ti = N * Eigen::Vector3d(ng.tcp_index[0], ng.tcp_index[1], ng.tcp_index[2]);
    c.nga_motion_dir = {dir.x(), dir.y(), dir.z()};
    c.nga_tcp_index_mm = {ti.x(), ti.y(), ti.z()};
    c.nga_z_ref_mm = ng.z_ref_mm + N.translation().z();
    c.nga_scan_length_mm = 2 * kNgaHalf;
    c.sga_cam_to_sga = ss.cam_to_rig;
    put_galvo(gm, c.sga_galvo_axis_point, c.sga_galvo_axis_dir, c.sga_galvo_n_ref,
              {&c.sga_galvo_scale, &c.sga_galvo_cmd_zero, &c.sga_galvo_offset, &c.sga_galvo_max_mech});
    c.nga_peak_threshold = ns.threshold;
    c.sga_peak_threshold = ss.threshold;
    if (scanners == 2) {
        // The factory's two half-crucible scanners: the first (mirror at +b,
        // channel A) for x <= 0, the second (mirror at -b, channel B) for x >= 0;
        // the same camera model and mounting, each with its own folder.
        const GalvoModel g2 = sim::sga_galvo(g, 1);
        c.sga_scanners = 2;
        c.sga_split_x_mm = 0;
        c.sga2_camera = "folder:" + out + "/sga2";
        c.sga2_intrinsics = c.sga_intrinsics;
        c.sga2_cam_to_sga = ss.cam_to_rig;
        put_galvo(g2, c.sga2_galvo_axis_point, c.sga2_galvo_axis_dir, c.sga2_galvo_n_ref,
                  {&c.sga2_galvo_scale, &c.sga2_galvo_cmd_zero, &c.sga2_galvo_offset, &c.sga2_galvo_max_mech});
        c.sga2_peak_threshold = ss.threshold;
    }
    // The controller is the firmware under simavr, which falls behind real
    // time on a starved machine: seconds can pass without a FRAME,
    // and a reply within 300 ms of wall time is a reply within 60 ms of simulated
    // time at the 1/5 of real time measured at load 11 (an NGA pass of 0.81 s
    // took 5 s; LASER on went unanswered through its four 300 ms attempts).
    c.hw_frame_timeout_ms = 20000;
    c.serial_timeout_ms = 5000;
    std::ofstream(out + "/racsd.yml") << config_to_yaml(c);

    // NGA: frame k at the controller's k-th VSYNC of the pass, the TCP speed x k / fps along it.
    const sim::Raster nug = sim::rasterize(box_nugget(), 0, 0.5);
    const int nf = nga_frame_count(c, speed);
    char name[64];
    for (int k = 0; k < nf; k++) {
        snprintf(name, sizeof name, "/nga/frame_%06d.png", k);
        cv::imwrite(out + name, ren.nga_frame(nug, -kNgaHalf + speed * k / fps));
    }
    // SGA: the global program racsd runs for the first scan (no map yet: level 0),
    // each scanner's own with two.
    const RigSetup rs = rig_setup_from_config(c);
    int sga_frames = 0;
    for (size_t i = 0; i < rs.sga.size(); i++) {
        const SgaProgram p = sga_program(c, rs.sga[i], true, 0, 0, 0);
        for (int k = 0; k < p.count; k++) {
            snprintf(name, sizeof name, "/%s/frame_%06d.png", i ? "sga2" : "sga", k);
            cv::imwrite(out + name, ren.sga_frame(w, int(i), p.word(k)));
        }
        sga_frames += p.count;
    }
    printf("{\"nga_frames\": %d, \"sga_frames\": %d, \"pocket_x1\": %.3f, \"pocket_half_y\": %.3f, \"slab_mm\": %.1f, "
           "\"box\": [%g, %g, %g], \"radius_mm\": %.3f, \"depth_mm\": %.1f}\n",
           nf, sga_frames, -w.radius() + kPocketX, kPocketHalfY, kSlab, kBox[0], kBox[1], kBox[2], w.radius(), kDepth);
    return 0;
}

int check(double x, double y, double z, double yaw_deg)
{
    Config c = scene_config(100, 100);
    sim::RigidWorld w(c.crucible_in, c.crucible_depth_mm, 1.0, 50, sim::Bottom::flat);
    build_world(w);
    const sim::Raster r = sim::rasterize(box_nugget(), yaw_deg * kPi / 180, 1.0);
    double rest = -1e9, gmin = 1e9, gmax = -1e9;
    for (int j = 0; j < r.rows; j++)
        for (int i = 0; i < r.cols; i++) {
            const float lo = r.lo[size_t(j) * r.cols + i];
            if (std::isnan(lo)) continue;
            const double gz = w.height(x + r.x0 + i * r.cell, y + r.y0 + j * r.cell);
            rest = std::max(rest, gz - lo);
            gmin = std::min(gmin, gz), gmax = std::max(gmax, gz);
        }
    // rest_z: where the TCP comes to rest when lowered at (x, y); ground_*: the true surface under the footprint.
    printf("{\"rest_z\": %.3f, \"commanded_z\": %.3f, \"ground_min\": %.3f, \"ground_max\": %.3f}\n", rest, z, gmin, gmax);
    return 0;
}

}  // namespace

int main(int argc, char **argv)
{
    try {
        const std::string mode = argc > 1 ? argv[1] : "";
        if (mode == "render" && argc >= 3) {
            double fps = 100, speed = 100;
            int scanners = 1;
            for (int i = 3; i + 1 < argc; i += 2) {
                const std::string a = argv[i];
                if (a == "--fps") fps = atof(argv[i + 1]);
                else if (a == "--speed") speed = atof(argv[i + 1]);
                else if (a == "--sga-scanners") scanners = atoi(argv[i + 1]);
                else throw std::runtime_error("unknown option " + a);
            }
            if (scanners != 1 && scanners != 2) throw std::runtime_error("--sga-scanners must be 1 or 2");
            return render(argv[2], fps, speed, scanners);
        }
        if (mode == "check" && argc == 7) return check(atof(argv[3]), atof(argv[4]), atof(argv[5]), atof(argv[6]));
    } catch (const std::exception &e) {
        fprintf(stderr, "hw_scene: %s\n", e.what());
        return 1;
    }
    fprintf(stderr, "usage: hw_scene render OUT [--fps F] [--speed S] [--sga-scanners 1|2] | hw_scene check OUT X Y Z YAW_DEG\n");
    return 2;
}
