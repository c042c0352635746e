// Grids, the run directory's atomic writes and the YAML configuration.
#include "cell/config.h"
#include "base/grid.h"
#include "cell/rundir.h"
#include "rigs/simulated/simrig.h"
#include "host_check.h"

#include <cmath>
#include <functional>
#include <fstream>
#include <sys/stat.h>
#include <unistd.h>

static void write_text(const std::string &p, const std::string &t) { std::ofstream(p) << t; }

int main()
{
    // Grid round trip through libracs' .npy + sidecar, NaN kept, malformed files refused.
    const std::string dir = temp_dir("store");
    racs::Grid g(3, 2, 1.5);
    g.x0_mm = -4;
    g.y0_mm = 7.25;
    g.at(0, 0) = 1.25f;
    g.at(2, 1) = -3.5f;
    const racs::GridFiles gf = racs::grid_to_npy(g);
    CHECK(gf.npy.compare(0, 6, "\x93NUMPY") == 0 && gf.sidecar.find("\"storage\": \"npy\"") != std::string::npos);
    write_text(dir + "/g.npy", gf.npy);
    write_text(dir + "/g.npy.json", gf.sidecar);
    racs::Grid h = racs::grid_read_npy(dir + "/g.npy");
    CHECK(h == g && std::isnan(h.at(1, 0)) && h.at(2, 1) == -3.5f && h.x0_mm == -4 && h.y0_mm == 7.25 && h.cell_mm == 1.5);
    write_text(dir + "/g.npy", gf.npy.substr(0, gf.npy.size() - 1));
    CHECK_THROWS(racs::grid_read_npy(dir + "/g.npy"));         // truncated
    write_text(dir + "/g.npy", gf.npy);
    write_text(dir + "/g.npy.json", "{\"format\": \"racs-grid\"}");
    CHECK_THROWS(racs::grid_read_npy(dir + "/g.npy"));         // a sidecar without the geometry
    unlink((dir + "/g.npy.json").c_str());
    CHECK_THROWS(racs::grid_read_npy(dir + "/g.npy"));         // no sidecar
    CHECK_THROWS(racs::grid_to_npy(racs::Grid()));
    CHECK(racs::array_to_npy({1, 2, NAN, 4, 5, 6}, 2, 3).compare(0, 6, "\x93NUMPY") == 0);
    CHECK_THROWS(racs::array_to_npy({1, 2, 3}, 2, 3));          // shape does not match
    const std::string b = gf.npy;

    // Atomic writes: the new content replaces the old, no temporary stays behind.
    racs::RunDir run(dir + "/run");
    struct stat st;
    CHECK(stat((dir + "/run/cycles").c_str(), &st) == 0);
    run.write_atomic("state.yml", "one");
    run.write_atomic("state.yml", "two");
    std::string got;
    CHECK(run.read("state.yml", &got) && got == "two");
    CHECK(!run.exists("state.yml.tmp"));
    run.write_atomic(racs::RunDir::cycle_file(7, "nga.npy"), b);
    CHECK(run.read("cycles/000007/nga.npy", &got) && got == b);
    CHECK(!run.read("missing.yml", &got));
    // A folder that cannot be written: a clear exception, the old file intact.
    if (geteuid() != 0) {
        chmod((dir + "/run").c_str(), 0555);
        CHECK_THROWS(run.write_atomic("state.yml", "three"));
        chmod((dir + "/run").c_str(), 0755);
        CHECK(run.read("state.yml", &got) && got == "two");
    }
    // Writing below a regular file fails cleanly.
    CHECK_THROWS(run.write_atomic("state.yml/x", "y"));
    // a crash in the middle of a write leaves NAME.tmp: never committed, removed on opening
    CHECK(run.stale_removed() == 0);
    write_text(dir + "/run/state.yml.tmp", "half");
    write_text(dir + "/run/cycles/000007/plan.yml.tmp", "half");
    write_text(dir + "/run/cycles/000007/keep.tmpx", "other");
    {
        racs::RunDir again(dir + "/run");
        CHECK(again.stale_removed() == 2);
        CHECK(!again.exists("state.yml.tmp") && !again.exists("cycles/000007/plan.yml.tmp"));
        CHECK(again.exists("cycles/000007/keep.tmpx") && again.read("state.yml", &got) && got == "two");
        CHECK(again.read("cycles/000007/nga.npy", &got) && got == b);
    }

    // Configuration: defaults, overrides, errors that name the key.
    racs::Config d;
    CHECK(d.bind == "127.0.0.1" && d.sga_global_every == 10 && d.nga_speed_mm_s == 30 && d.rig.empty());   // no default rig
    const std::string cfg = dir + "/racsd.yml";
    write_text(cfg, "%YAML:1.0\nport: 6000\ncrucible_in: 36.\nrun_dir: \"/tmp/x\"\nsga_to_robot: !!opencv-matrix\n"
                    "   rows: 4\n   cols: 4\n   dt: d\n   data: [1,0,0,100, 0,1,0,-50, 0,0,1,900, 0,0,0,1]\n");
    racs::Config c = racs::load_config(cfg);
    CHECK(c.port == 6000 && c.crucible_in == 36 && c.run_dir == "/tmp/x" && c.sga_to_robot.translation() == Eigen::Vector3d(100, -50, 900) &&
          c.sga_to_robot.linear() == Eigen::Matrix3d::Identity() && c.sga_global_every == 10);
    // The printed default file reads back to the same values.
    write_text(cfg, racs::config_to_yaml(c));
    racs::Config c2 = racs::load_config(cfg);
    CHECK(c2.port == 6000 && c2.sga_to_robot.matrix() == c.sga_to_robot.matrix() && c2.pack_dh_mm == c.pack_dh_mm &&
          c2.bind == c.bind);
    write_text(cfg, "%YAML:1.0\nprot: 6000\n");
    CHECK_THROWS(racs::load_config(cfg));       // misspelt key
    write_text(cfg, "%YAML:1.0\nport: \"six\"\n");
    CHECK_THROWS(racs::load_config(cfg));       // wrong type
    write_text(cfg, "%YAML:1.0\nport: 70000\n");
    CHECK_THROWS(racs::load_config(cfg));       // out of range
    write_text(cfg, "%YAML:1.0\nsga_to_robot: [1, 2]\n");
    CHECK_THROWS(racs::load_config(cfg));       // not a 4x4 matrix
    write_text(cfg, "%YAML:1.0\nsga_to_robot: !!opencv-matrix\n   rows: 4\n   cols: 4\n   dt: d\n"
                    "   data: [2,0,0,100, 0,1,0,-50, 0,0,1,900, 0,0,0,1]\n");
    CHECK_THROWS(racs::load_config(cfg));       // a 4x4 matrix that is not rigid (a scale)
    write_text(cfg, "%YAML:1.0\nsga_to_robot: !!opencv-matrix\n   rows: 4\n   cols: 4\n   dt: d\n"
                    "   data: [1,0,0,100, 0,1,0,-50, 0,0,-1,900, 0,0,0,1]\n");
    CHECK_THROWS(racs::load_config(cfg));       // a reflection
    write_text(cfg, "%YAML:1.0\nport: [unclosed\n");
    CHECK_THROWS(racs::load_config(cfg));       // not YAML
    CHECK_THROWS(racs::load_config(dir + "/none.yml"));

    // The simulated rig's settings: its own `sim:` section, read by the rig
    // (rigs/simulated/simrig.h); racsd's Config has none of them.
    auto error_of = [](const std::function<void()> &f) {
        try { f(); } catch (const std::exception &e) { return std::string(e.what()); }
        return std::string();
    };
    write_text(cfg, "%YAML:1.0\nrig: sim\nsim:\n  seed: 7\n  frame_ms: 10\nport: 6000\n");
    racs::ConfigSections sec;
    c = racs::load_config(cfg, racs::Config(), {"sim"}, &sec);
    CHECK(c.port == 6000 && c.rig == "sim" && sec.count("sim") && sec["sim"].keys.size() == 2);
    CHECK_MSG(sec["sim"].keys["seed"].where.find("line 4") != std::string::npos, "%s", sec["sim"].keys["seed"].where.c_str());
    racs::SimRigOptions so = racs::sim_rig_options(sec["sim"]);
    CHECK(so.seed == 7 && so.frame_ms == 10 && so.noise_mm == racs::SimRigOptions().noise_mm && so.camera_stall_every == 0);
    // a later file's value wins
    const std::string cfg2 = dir + "/sim2.yml";
    write_text(cfg2, "sim:\n  seed: 9\n  camera_stall_every: 3\n");
    racs::load_config(cfg2, c, {"sim"}, &sec);
    so = racs::sim_rig_options(sec["sim"]);
    CHECK(so.seed == 9 && so.frame_ms == 10 && so.camera_stall_every == 3);
    // a program that reads no `sim:` section refuses it like any unknown key
    std::string e = error_of([&] { racs::load_config(cfg); });
    CHECK_MSG(e.find("unknown key 'sim'") != std::string::npos, "%s", e.c_str());
    // an old file with the sim_ keys is refused, naming the new place
    write_text(cfg, "%YAML:1.0\nrig: sim\nsim_frame_ms: 10\n");
    e = error_of([&] { racs::load_config(cfg, racs::Config(), {"sim"}, &sec); });
    CHECK_MSG(e.find("line 3") != std::string::npos && e.find("'sim_frame_ms' is a setting of the simulated rig") != std::string::npos &&
              e.find("'sim:' with '  frame_ms: VALUE'") != std::string::npos, "%s", e.c_str());
    // the section's own errors name the key and its line
    for (const char *bad : {"sim:\n  frame_ms: -1\n", "sim:\n  seed: 1.5\n", "sim:\n  sead: 1\n", "sim:\n  noise_mm: abc\n"}) {
        racs::ConfigSections s2;
        write_text(cfg, bad);
        e = error_of([&] { racs::load_config(cfg, racs::Config(), {"sim"}, &s2); racs::sim_rig_options(s2["sim"]); });
        CHECK_MSG(e.find("line 2") != std::string::npos && e.find("sim: ") != std::string::npos, "%s -> %s", bad, e.c_str());
    }
    write_text(cfg, "sim: 3\n");
    e = error_of([&] { racs::load_config(cfg, racs::Config(), {"sim"}, &sec); });
    CHECK_MSG(e.find("must be a section") != std::string::npos, "%s", e.c_str());
    return check_exit("host.store");
}
