// racsd - the daemon that runs a packing cell: it owns the scanners, the
// crucible's run directory and the packer, and answers the robot controller
// over the line protocol of docs/robot-protocol.md.
#include "cell/cell.h"
#include "tools/cli.h"
#include "vision/intrinsics.h"
#include "cell/config.h"
#include "base/log.h"
#include "plan/vte_planner.h"
#include "cell/rundir.h"
#include "cell/server.h"
#include "rigs/simulated/simrig.h"
#include "link/controller.h"
#include "rigs/hardware/hw_rig.h"

#include <racs/racs.h>

#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>
#include <unistd.h>

namespace {

const char kDescription[] =
    "Runs one RACS packing cell: NGA and SGA scans, the packer, and the robot-controller\n"
    "port (line protocol, docs/robot-protocol.md). The configuration must name the rig:\n"
    "rig: hardware drives the scanner controller (serial_device) and the NGA and SGA cameras\n"
    "(v4l2:, file:, folder:, aravis:); rig: sim runs the built-in simulated rig (docs/racsd.md).";
const char kFooter[] =
    "SIGTERM or SIGINT: finish or abort the command in flight, close the port, exit 0.\n"
    "Exit status: 0 ok, 1 runtime error, 2 usage or configuration error.";

int g_wake_fd = -1;
volatile sig_atomic_t g_stop = 0;

void on_signal(int)
{
    g_stop = 1;
    if (g_wake_fd >= 0) {
        char b = 's';
        (void)!write(g_wake_fd, &b, 1);
    }
}

}  // namespace

int main(int argc, char **argv)
{
    std::vector<std::string> configs;
    std::string bind, run_dir, level;
    int port = -1;
    bool print_config = false;
    CLI::App app(kDescription, "racsd");
    app.footer(kFooter);
    app.add_option("-c,--config", configs,
                   "YAML configuration; every key is optional; repeat to layer files (e.g. racs-calib output), later ones win")
        ->type_name("FILE");
    app.add_flag("--print-config", print_config, "print the full configuration (defaults + FILE) as YAML and exit");
    app.add_option("-p,--port", port, "robot port (overrides the config; 0 = any free port)")
        ->type_name("N")->check(CLI::Range(0, 65535));
    app.add_option("--bind", bind, "robot port address (default 127.0.0.1)")->type_name("ADDR");
    app.add_option("-r,--run-dir", run_dir, "run directory (scans, plans, placements; resumed when present)")->type_name("DIR");
    app.add_option("-l,--log-level", level, "debug | info | warn | error")
        ->type_name("L")->check(CLI::IsMember({"debug", "info", "warn", "error"}));
    racs::add_version_flags(app, racs::tool_version("racsd"));
    const int rc = racs::parse_command_line(app, argc, argv);
    if (rc >= 0) return rc;
    racs::Config cfg;
    racs::ConfigSections sections;   // `sim:`, the simulated rig's own settings
    racs::SimRigOptions sim_options;
    try {
        for (const std::string &f : configs) cfg = racs::load_config(f, cfg, {"sim"}, &sections);   // later files win
        if (port >= 0) cfg.port = port;
        if (!bind.empty()) cfg.bind = bind;
        if (!run_dir.empty()) cfg.run_dir = run_dir;
        if (!level.empty()) cfg.log_level = level;
        racs::validate_config(cfg);
        if (sections.count("sim")) {
            if (cfg.rig != "sim")
                throw std::runtime_error(sections["sim"].keys.begin()->second.where + ": the 'sim:' section configures the "
                                         "simulated rig, and this configuration has " +
                                         (cfg.rig.empty() ? std::string("no rig") : "rig: " + cfg.rig));
            sim_options = racs::sim_rig_options(sections["sim"]);
        }
    } catch (const std::exception &e) {
        fprintf(stderr, "racsd: %s\n", e.what());
        return 2;
    }
    if (print_config) { fputs(racs::config_to_yaml(cfg).c_str(), stdout); return 0; }
    if (cfg.rig.empty()) {
        fprintf(stderr, "racsd: no rig configured: set 'rig: hardware' (the scanner controller on serial_device and the "
                        "NGA and SGA cameras) or 'rig: sim' (the built-in simulated rig) in a -c file (docs/racsd.md)\n");
        return 2;
    }
    racs::LogLevel lv;
    if (!racs::log_parse_level(cfg.log_level, &lv)) {
        fprintf(stderr, "racsd: log level '%s' is not debug, info, warn or error\n", cfg.log_level.c_str());
        return 2;
    }
    racs::log_set_level(lv);

    signal(SIGPIPE, SIG_IGN);
    try {
        // Calibration files are read now so a bad file stops racsd before it takes a crucible.
        for (const std::string *f : {&cfg.nga_intrinsics, &cfg.sga_intrinsics}) {
            if (f->empty()) continue;
            racs::Intrinsics in = racs::read_intrinsics(*f);
            RLOG_INFO("%s camera intrinsics %s: fx %.2f fy %.2f cx %.2f cy %.2f px (RMS %.3f px)",
                      f == &cfg.nga_intrinsics ? "NGA" : "SGA", f->c_str(), in.camera_matrix.at<double>(0, 0),
                      in.camera_matrix.at<double>(1, 1), in.camera_matrix.at<double>(0, 2),
                      in.camera_matrix.at<double>(1, 2), in.rms_px);
        }
        racs::RunDir run(cfg.run_dir);
        // rig: hardware - the scanner controller on its serial port and the two
        // cameras (host/rigs/hardware/hw_rig.h); rig: sim - the built-in simulated cell.
        std::unique_ptr<racs::ControllerLink> link;
        std::unique_ptr<racs::HardwareRig> hw;
        std::unique_ptr<racs::SimRig> sim;
        racs::NuggetScanner *nga = nullptr;
        racs::CrucibleScanner *sga = nullptr;
        racs::PlacementSink *sink = nullptr;
        if (cfg.rig == "hardware") {
            racs::ControllerLink::Options o;
            o.serial.device = cfg.serial_device;
            o.serial.baud = cfg.serial_baud;
            o.serial.reconnect_ms = cfg.serial_reconnect_ms;
            o.timeout_ms = cfg.serial_timeout_ms;
            link = std::make_unique<racs::ControllerLink>(o);
            bool up = false;
            for (int i = 0; i < 20 && !up && !g_stop; i++) up = link->connect();   // a controller may still be booting
            if (!up) throw std::runtime_error("the scanner controller on " + cfg.serial_device + " does not answer: " + link->last_error());
            RLOG_INFO("scanner controller on %s connected", cfg.serial_device.c_str());
            hw = std::make_unique<racs::HardwareRig>(cfg, *link);
            nga = hw.get();
            sga = hw.get();
        } else {
            sim = std::make_unique<racs::SimRig>(cfg, sim_options);
            nga = sim.get();
            sga = sim.get();
            sink = sim.get();
        }
        racs::VtePlanner planner(cfg);
        racs::Server server(cfg);
        racs::Cell cell(cfg, run, *nga, *sga, planner, sink, [&server](const std::string &l) { server.post(-1, l); });
        if (!cell.resume()) RLOG_INFO("new run directory %s", run.path().c_str());
        server.set_cell(&cell);
        g_wake_fd = server.wake_fd();
        struct sigaction sa {};
        sa.sa_handler = on_signal;
        sigemptyset(&sa.sa_mask);
        sigaction(SIGTERM, &sa, nullptr);
        sigaction(SIGINT, &sa, nullptr);
        printf("racsd listening on %s:%d run_dir=%s rig=%s planner=%s\n", cfg.bind.c_str(), server.port(),
               run.path().c_str(), cfg.rig.c_str(), planner.name());
        fflush(stdout);
        // The handler sets g_stop and writes to the wake pipe; the loop sees both.
        server.set_stop_flag(&g_stop);
        server.run();
        RLOG_INFO("shutting down: %s", "waiting for the command in flight");
        cell.shutdown();
        g_wake_fd = -1;
        RLOG_INFO("racsd stopped cleanly");
    } catch (const std::exception &e) {
        RLOG_ERROR("%s", e.what());
        return 1;
    }
    return 0;
}
