// NGA assembly: on-line timing (§3.3.3) follows each frame's timestamp, the
// manipulator at z' is excluded (§3.4.1), and the simulated nugget comes back.
#include "cell/config.h"
#include "host_check.h"
#include "vision/nga.h"
#include "rigs/simulated/simrig.h"

#include <cmath>
#include <random>

int main()
{
    // A synthetic scan: a 20 mm-long bar (z = 40 in the NGA frame) under a TCP at
    // z' = 60; frames with irregular timestamps. The bar's x extent must come out
    // right even though the frame spacing is uneven.
    racs::NgaAssembleParams p;
    p.speed_mm_s = 30;
    p.y0_mm = -5;
    p.dy_mm = 1;
    p.cell_mm = 1;
    p.z_ref_mm = 60;
    p.tcp_z_mm = 60;
    p.tcp_x0_mm = -30;
    std::vector<racs::NgaProfile> fr;
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> jit(0.8, 1.6);
    double t = 0;
    while (true) {
        const double tcp_x = p.tcp_x0_mm + p.speed_mm_s * t;
        if (tcp_x > 30) break;
        racs::NgaProfile f;
        f.t_s = t;
        const double xr = -tcp_x;   // laser point relative to the TCP
        for (int k = 0; k < 11; k++) {
            float z = NAN;
            if (xr >= -10 && xr <= 10) z = 40.f;          // the bar
            else if (std::abs(xr) < 25) z = 61.f;         // manipulator flange above z'
            f.z.push_back(z);
        }
        fr.push_back(f);
        t += jit(rng) / 30.0;
    }
    racs::Grid g = racs::nga_assemble(fr, p);
    CHECK_MSG(std::abs(g.x0_mm + 10) <= 1.0, "x0 %.2f", g.x0_mm);
    CHECK_MSG(std::abs(g.x_of(g.cols - 1) - 10) <= 1.0, "x1 %.2f", g.x_of(g.cols - 1));
    CHECK(g.rows == 11 && std::abs(g.y0_mm + 5) < 1e-9);
    bool all = true;
    for (float z : g.z) all = all && std::abs(z + 20) < 1e-4;   // 40 - 60: TCP-relative
    CHECK_MSG(all, "bar heights are not all -20 mm relative to the TCP");

    // Off-line timing would be wrong: the same frames with nominal timestamps stretch the bar.
    auto nominal = fr;
    for (size_t i = 0; i < nominal.size(); i++) nominal[i].t_s = double(i) / 30.0;
    racs::Grid wrong = racs::nga_assemble(nominal, p);
    CHECK(std::abs((wrong.x_of(wrong.cols - 1) - wrong.x0_mm) - 20) > 1.0);

    // Errors: timestamps that do not increase, nothing below z'.
    auto bad = fr;
    bad[3].t_s = bad[2].t_s;
    CHECK_THROWS(racs::nga_assemble(bad, p));
    auto none = fr;
    for (auto &f : none)
        for (auto &z : f.z) z = 70.f;
    CHECK_THROWS(racs::nga_assemble(none, p));
    CHECK_THROWS(racs::nga_assemble({}, p));

    // The simulated rig's scan recovers its nugget's lower surface.
    racs::Config c;
    racs::SimRigOptions so;
    so.noise_mm = 0;
    racs::SimRig rig(c, so);
    racs::AbortFlag ab{false};
    rig.resume_nuggets(5);
    racs::NuggetScan s = rig.scan_nugget(30, ab);
    CHECK(s.nugget_id == 5 && rig.next_nugget() == 6);
    racs::SimNugget truth = racs::SimRig::make_nugget(so.seed, 5, 1.0);
    int compared = 0, far = 0, flange = 0;
    for (int r = 0; r < s.lower.rows; r++)
        for (int col = 0; col < s.lower.cols; col++) {
            const float z = s.lower.at(col, r);
            if (std::isnan(z)) continue;
            CHECK(z < 0);   // everything kept lies below the TCP: no flange cell survived
            if (z >= 0) flange++;
            const int tc = int(std::lround((s.lower.x_of(col) - truth.bottom.x0_mm))),
                      tr = int(std::lround((s.lower.y_of(r) - truth.bottom.y0_mm)));
            if (tc < 1 || tr < 1 || tc >= truth.bottom.cols - 1 || tr >= truth.bottom.rows - 1) continue;
            const float tz = truth.bottom.at(tc, tr);
            if (std::isnan(tz)) continue;
            compared++;
            if (std::abs(tz - z) > 1.5) far++;
        }
    CHECK_MSG(compared > 200, "compared %d cells", compared);
    CHECK_MSG(far < compared / 20, "%d of %d cells off by more than 1.5 mm", far, compared);
    CHECK(flange == 0);
    return check_exit("host.nga");
}
