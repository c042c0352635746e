// rig: hardware's geometry from the config (hw_rig.h): the galvo scan program
// sweeps the sheet over what was asked (global: the crucible, local: the
// band) at the requested step, and the NGA set-up goes camera -> NGA ->
// robot (nga_to_robot) -> SGA axes, TCP-relative.
#include "cell/config.h"
#include "rigs/hardware/hw_rig.h"
#include "vision/intrinsics.h"
#include "host_check.h"

#include <opencv2/core.hpp>
#include <stdexcept>

#include <racs/triangulate.h>

#include <cmath>

namespace {
const double kPi = 3.14159265358979323846;

// The lab SGA of appendix E: camera 1372 mm above the floor looking down, the
// galvo mirror 914 mm to the side at its height (as host/rigs/simulated/render.cpp).
racs::Config lab()
{
    racs::Config c;
    c.crucible_in = 12;
    c.sga_cell_mm = 2;
    c.sga_global_cell_mm = 6;
    const double H = 1371.6, b = 914.4;
    c.sga_cam_to_sga.linear() = Eigen::Vector3d(1, -1, -1).asDiagonal();   // looking down from (0, 0, H)
    c.sga_cam_to_sga.translation() = Eigen::Vector3d(0, 0, H);
    c.sga_galvo_axis_point = {b, 0, 0};
    c.sga_galvo_axis_dir = {0, 1, 0};
    c.sga_galvo_n_ref = {H, 0, b};
    c.sga_galvo_scale = 6.0 * kPi / 180 / 32768;
    c.sga_galvo_cmd_zero = 32768;
    c.sga_galvo_max_mech = 20 * kPi / 180;
    return c;
}

// Where the sheet of word w meets the height z (SGA frame, y = 0).
double sheet_x(const racs::Config &c, int w, double z)
{
    const racs::GalvoModel g = racs::galvo_from_config(c);
    double pl[4];
    racs_triangulate_galvo_plane(g.axis_point, g.axis_dir, g.n_ref, g.scale, g.cmd_zero, g.offset, g.max_mech, w, pl);
    const Eigen::Isometry3d &T = c.sga_cam_to_sga;
    const Eigen::Vector3d n = T.linear() * Eigen::Vector3d(pl[0], pl[1], pl[2]);
    const double d = pl[3] + n.dot(T.translation());
    return (d - n[2] * z) / n[0];
}
racs::Config lab_with(const std::string &dir)
{
    racs::Config c = lab();
    c.nga_intrinsics = c.sga_intrinsics = dir + "/cam.yml";
    return c;
}

size_t single_scanner_count(const racs::RigSetup &s) { return s.sga.size(); }

// validate_config refuses c with a message naming `what`.
bool refused(const racs::Config &c, const char *what)
{
    try {
        racs::validate_config(c);
    } catch (const std::exception &e) {
        return std::string(e.what()).find(what) != std::string::npos;
    }
    return false;
}
}  // namespace

int main()
{
    const racs::Config c = lab();
    const double R = 12 * 25.4 / 2;
    // Global: the whole crucible (a cell beyond each wall) at the global cell.
    const racs::SgaProgram g = racs::sga_program(c, true, 0, 0, 0);
    const double a = sheet_x(c, g.word(0), 0), b = sheet_x(c, g.word(g.count - 1), 0);
    CHECK_MSG(std::min(a, b) <= -R - 5 && std::max(a, b) >= R + 5, "global sweep %.1f .. %.1f", a, b);
    // one word step per frame: the pitch on the floor follows tan(angle), 6 mm on average
    double pmax = 0;
    for (int k = 1; k < g.count; k++) pmax = std::max(pmax, std::fabs(sheet_x(c, g.word(k), 0) - sheet_x(c, g.word(k - 1), 0)));
    const double mean = std::fabs(b - a) / (g.count - 1);
    CHECK_MSG(std::fabs(mean - 6) < 0.2 && pmax < 1.2 * 6, "global pitch: mean %.2f, max %.2f mm", mean, pmax);
    // Local: the band at half the fine cell, aimed at the surface height given.
    const racs::SgaProgram l = racs::sga_program(c, false, -60, 20, 40);
    const double la = sheet_x(c, l.word(0), 40), lb = sheet_x(c, l.word(l.count - 1), 40);
    CHECK_MSG(std::min(la, lb) <= -61 && std::max(la, lb) >= 21 && std::max(la, lb) - std::min(la, lb) < 90,
              "local sweep %.1f .. %.1f", la, lb);
    CHECK_MSG(std::fabs(std::fabs(sheet_x(c, l.word(1), 40) - la) - 1) < 0.2, "local pitch");
    CHECK(l.word(-1) != l.start && g.word(100000) <= 65535);
    // A galvo that cannot reach the crucible is refused.
    racs::Config far = c;
    far.sga_galvo_scale = 1e-9;
    CHECK_THROWS(racs::sga_program(far, true, 0, 0, 0));

    // NGA: nga_to_robot turns by 90 degrees and shifts; sga_to_robot turns by 90 too,
    // so the NGA frame's axes are the SGA frame's turned by 0: the index TCP and the
    // pass direction come back in SGA axes.
    racs::Config n = c;
    n.nga_to_robot = racs::rigid_rz(90, {100, 200, 300});
    n.sga_to_robot = racs::rigid_rz(90, {0, 0, 0});
    n.nga_motion_dir = {0, 1, 0};          // robot frame: along +y
    n.nga_tcp_index_mm = {150, 160, 360};
    n.nga_z_ref_mm = 360;
    const racs::NgaGeometry ng = racs::nga_geometry_from_config(n);
    CHECK_MSG(std::fabs(ng.dir[0] - 1) < 1e-12 && std::fabs(ng.dir[1]) < 1e-12, "dir %g %g", ng.dir[0], ng.dir[1]);
    CHECK_MSG(std::fabs(ng.tcp_index[0] - 160) < 1e-9 && std::fabs(ng.tcp_index[1] + 150) < 1e-9 && std::fabs(ng.tcp_index[2] - 360) < 1e-9,
              "tcp %g %g %g", ng.tcp_index[0], ng.tcp_index[1], ng.tcp_index[2]);
    CHECK(std::fabs(ng.z_ref_mm - 360) < 1e-9);
    CHECK(racs::nga_frame_count(n, 30) == int(std::ceil(110 / 30.0 * 30)) + 1);

    // Two SGA scanners (appendix E): sga_* on galvo channel A for x <= sga_split_x_mm,
    // sga2_* (the mirror on the other side) on channel B for x >= it.
    {
        const std::string dir = temp_dir("hw_rig");
        racs::Intrinsics in;
        in.image_size = cv::Size(500, 500);
        in.camera_matrix = (cv::Mat_<double>(3, 3) << 800, 0, 250, 0, 800, 250, 0, 0, 1);
        in.dist_coeffs = cv::Mat::zeros(1, 5, CV_64F);
        racs::IntrinsicsOptions io;
        racs::write_intrinsics(dir + "/cam.yml", in, io);
        racs::Config two = lab();
        two.nga_intrinsics = two.sga_intrinsics = two.sga2_intrinsics = dir + "/cam.yml";
        two.sga_camera = "folder:a";
        two.sga2_camera = "folder:b";
        two.sga_scanners = 2;
        two.sga_split_x_mm = 5;
        two.sga2_cam_to_sga = two.sga_cam_to_sga;
        const double H = 1371.6, b = 914.4;
        two.sga2_galvo_axis_point = {-b, 0, 0};
        two.sga2_galvo_n_ref = {H, 0, -b};
        two.sga2_galvo_scale = two.sga_galvo_scale;
        two.sga2_galvo_max_mech = two.sga_galvo_max_mech;
        const racs::RigSetup rs = racs::rig_setup_from_config(two);
        CHECK(rs.sga.size() == 2 && rs.sga[0].channel == 0 && rs.sga[1].channel == 1);
        CHECK(rs.sga[0].camera == "folder:a" && rs.sga[1].camera == "folder:b");
        CHECK(rs.sga[0].x_max == 5 && rs.sga[1].x_min == 5 && rs.sga[0].x_min < -1e8 && rs.sga[1].x_max > 1e8);
        CHECK(rs.sga[1].galvo.axis_point[0] == -b);
        // each global program covers its half and one global cell beyond the split
        const racs::SgaProgram p0 = racs::sga_program(two, rs.sga[0], true, 0, 0, 0);
        double a0 = 0, b0 = 0;
        {
            racs::Config one = two;   // the channel-A scanner is the config's first
            a0 = sheet_x(one, p0.word(0), 0), b0 = sheet_x(one, p0.word(p0.count - 1), 0);
        }
        CHECK_MSG(std::min(a0, b0) <= -R - 5 && std::fabs(std::max(a0, b0) - (5 + 6)) < 6, "scanner A sweep %.1f .. %.1f", a0, b0);
        CHECK(single_scanner_count(racs::rig_setup_from_config(lab_with(dir))) == 1);
        // the second scanner's fields with one scanner, or three scanners, are refused by name
        racs::Config bad = lab_with(dir);
        bad.sga2_camera = "folder:b";
        CHECK_MSG(refused(bad, "sga2_camera"), "sga2_camera with sga_scanners 1");
        bad = two;
        bad.sga_scanners = 3;
        CHECK_MSG(refused(bad, "sga_scanners"), "sga_scanners 3");
        bad = two;
        bad.rig = "hardware";
        bad.serial_device = "/dev/null";
        bad.nga_camera = "folder:n";
        bad.sga2_intrinsics.clear();
        CHECK_MSG(refused(bad, "sga2_intrinsics"), "sga_scanners 2 without sga2_intrinsics");
        // the link speed: a termios rate within the controller's BAUD range, nothing else
        for (int baud : {0, 1200, 115201, 2000000}) {
            bad = two;
            bad.serial_baud = baud;
            CHECK_MSG(refused(bad, "serial_baud"), "serial_baud %d accepted", baud);
        }
        bad = two;
        bad.serial_baud = 1000000;
        CHECK_MSG(!refused(bad, "serial_baud"), "serial_baud 1000000 refused");
    }
    return check_exit("host.hw_rig");
}
