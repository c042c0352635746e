// The placement sent to the robot (§3.4.2): the VTE planner's TCP height (a
// box lowered onto a flat floor rests with its TCP one box height above it;
// not the packer's rotation centre, which is half a nugget lower), and
// to_robot through a rotated, shifted sga_to_robot with a wrist tilt.
#include "cell/cell.h"
#include "cell/config.h"
#include "vision/crucible_map.h"
#include "host_check.h"
#include "plan/vte_planner.h"

#include <cmath>

namespace {
const double kPi = 3.14159265358979323846;

void rot_apply(const double m[9], const double v[3], double o[3])
{
    for (int i = 0; i < 3; i++) o[i] = m[3 * i] * v[0] + m[3 * i + 1] * v[1] + m[3 * i + 2] * v[2];
}

// Rz(rz) Ry(ry) Rx(rx), degrees
void euler(double rx, double ry, double rz, double m[9])
{
    const double a = rx * kPi / 180, b = ry * kPi / 180, c = rz * kPi / 180;
    const double ca = std::cos(a), sa = std::sin(a), cb = std::cos(b), sb = std::sin(b), cc = std::cos(c), sc = std::sin(c);
    const double r[9] = {cc * cb, cc * sb * sa - sc * ca, cc * sb * ca + sc * sa, sc * cb, sc * sb * sa + cc * ca,
                         sc * sb * ca - cc * sa, -sb, cb * sa, cb * ca};
    for (int i = 0; i < 9; i++) m[i] = r[i];
}
}  // namespace

int main()
{
    // --- the VTE planner's TCP: a 24 x 24 mm box 16 mm below the TCP, flat floor at 20 mm
    racs::Config c;
    c.crucible_in = 12;
    c.sga_cell_mm = c.nga_cell_mm = 2;
    c.crucible_depth_mm = 150;
    c.rim_margin_mm = 50;
    racs::Grid C = racs::crucible_map_empty(c);
    for (int r = 0; r < C.rows; r++)
        for (int col = 0; col < C.cols; col++) C.at(col, r) = 20.f;
    racs::Grid L(12, 12, 2.0, -16.f);
    L.x0_mm = -7, L.y0_mm = -15;   // the TCP off the box centre: centre at (4, -4) TCP-relative
    racs::VtePlanner vte(c);
    racs::Placement p = vte.plan(C, L);
    CHECK_MSG(!p.rejected, "rejected: %s", p.reason.c_str());
    CHECK_MSG(std::fabs(p.z_mm - 36) < 0.01, "TCP z %.3f, the floor 20 + the box 16 = 36", p.z_mm);
    // The TCP's xy: the box (cells of 2 mm) must lie on whole map cells around it.
    const double bx = p.x_mm + L.x0_mm, by = p.y_mm + L.y0_mm;   // first cell centre of the box
    const double fx = (bx - C.x0_mm) / 2, fy = (by - C.y0_mm) / 2;
    CHECK_MSG(std::fabs(fx - std::round(fx)) < 1e-6 && std::fabs(fy - std::round(fy)) < 1e-6, "box off the cell grid: %.3f %.3f", fx, fy);
    CHECK(std::sqrt(p.x_mm * p.x_mm + p.y_mm * p.y_mm) > c.crucible_in * 25.4 / 2 - c.pack_annulus_mm - 20);

    // --- the search space (§1.2): a pit in the middle, 10 mm below the floor. The
    // rings' annulus search keeps to the wall; the crown's (PACK space=whole) finds the pit.
    {
        racs::Config k = c;
        k.pack_dh_mm = 25;
        racs::Grid P = C;
        for (int r = 0; r < P.rows; r++)
            for (int col = 0; col < P.cols; col++)
                if (std::hypot(P.x_of(col), P.y_of(r)) < 40) P.at(col, r) = 10.f;
        racs::VtePlanner v(k);
        const racs::Placement ring = v.plan(P, L);
        CHECK_MSG(!ring.rejected && std::fabs(ring.z_mm - 36) < 0.01, "ring: %s z %.2f", ring.reason.c_str(), ring.z_mm);
        CHECK(std::hypot(ring.x_mm, ring.y_mm) > k.crucible_in * 25.4 / 2 - k.pack_annulus_mm - 20);
        v.set_whole_space(true);
        CHECK(v.whole_space());
        const racs::Placement crown = v.plan(P, L);
        CHECK_MSG(!crown.rejected && std::fabs(crown.z_mm - 26) < 0.01, "crown: %s z %.2f (the pit 10 + 16)", crown.reason.c_str(), crown.z_mm);
        CHECK_MSG(std::hypot(crown.x_mm, crown.y_mm) < 40, "crown at %.1f %.1f", crown.x_mm, crown.y_mm);
        v.set_whole_space(false);
        CHECK(std::fabs(v.plan(P, L).z_mm - 36) < 0.01);
        // with dh under the pit's depth the annulus is out of reach: the bulk-fill signal
        k.pack_dh_mm = 5;
        racs::VtePlanner d(k);
        const racs::Placement rej = d.plan(P, L);
        CHECK_MSG(rej.rejected && rej.reason == "dh" && rej.bulk_fill, "expected dh, got %s", rej.reason.c_str());
        d.set_whole_space(true);
        CHECK(!d.plan(P, L).rejected);
    }

    // --- to_robot: sga_to_robot = Rz(90) + (1000, -200, 50); a placement yawed 30, tilted 10 towards +x
    const Eigen::Isometry3d T = racs::rigid_rz(90, {1000, -200, 50});
    racs::Placement q;
    q.x_mm = 10, q.y_mm = 20, q.z_mm = 30;
    q.rz_deg = 30, q.tilt_deg = 10, q.tilt_azimuth_deg = 0;
    const racs::RobotPlacement r = racs::to_robot(T, q);
    CHECK_MSG(std::fabs(r.x - 980) < 1e-9 && std::fabs(r.y + 190) < 1e-9 && std::fabs(r.z - 80) < 1e-9, "%g %g %g", r.x, r.y, r.z);
    double M[9], v[3];
    euler(r.rx_deg, r.ry_deg, r.rz_deg, M);
    // The tool's z axis tips 10 degrees towards the SGA's +x, which is the robot's +y.
    const double ez[3] = {0, 0, 1};
    rot_apply(M, ez, v);
    CHECK_MSG(std::fabs(v[0]) < 1e-9 && std::fabs(v[1] - std::sin(10 * kPi / 180)) < 1e-9 && std::fabs(v[2] - std::cos(10 * kPi / 180)) < 1e-9,
              "tool z -> %g %g %g", v[0], v[1], v[2]);
    // And the whole rotation equals A R A^T (A = Rz(90)) on every axis.
    const Eigen::Matrix3d R = racs::placement_rotation(q);
    Eigen::Matrix3d A;
    A << 0, -1, 0, 1, 0, 0, 0, 0, 1;   // Rz(90), written out: not derived from T
    const Eigen::Matrix3d want = A * R * A.transpose();
    for (int k = 0; k < 3; k++) {
        double e[3] = {0, 0, 0}, got[3];
        e[k] = 1;
        rot_apply(M, e, got);
        for (int i = 0; i < 3; i++) CHECK_MSG(std::fabs(got[i] - want(i, k)) < 1e-9, "axis %d comp %d: %g vs %g", k, i, got[i], want(i, k));
    }
    // Without tilt a pure yaw stays the yaw: the frames share the vertical.
    q.tilt_deg = 0;
    const racs::RobotPlacement y = racs::to_robot(T, q);
    CHECK(std::fabs(y.rz_deg - 30) < 1e-9 && y.rx_deg == 0 && y.ry_deg == 0);
    return check_exit("host.placement");
}
