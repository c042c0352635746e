// bench-racsd: plan_latency_ms, from the last frame of the cycle's scans to the
// placement sent (PACK job + its plan file + PLACE with its placement file and
// state commit, every write fsync'd), on the simulated rig, per crucible size.
// Baseline in the same run: the planner alone on the same maps and nuggets
// (no persistence, no threads): planner_prepare_ms (the container set whole,
// after a global scan), planner_prepare_band_ms (a local scan's 6" band
// patched in, racs_pack_update_container) and planner_search_ms (one nugget).
#include "cell/cell.h"
#include "cell/config.h"
#include "base/log.h"
#include "plan/vte_planner.h"
#include "cell/rundir.h"
#include "rigs/simulated/simrig.h"
#include "lowest_fit.h"

extern "C" {
#include "bench.h"
}

#include <algorithm>
#include <condition_variable>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <mutex>
#include <string>
#include <ctime>
#include <vector>

namespace {

struct Waiter {
    std::mutex mu;
    std::condition_variable cv;
    std::string line;
    bool have = false;
    racs::Cell::Emit emit()
    {
        return [this](const std::string &l) {
            std::lock_guard<std::mutex> lk(mu);
            line = l;
            have = true;
            cv.notify_all();
        };
    }
    std::string wait()
    {
        std::unique_lock<std::mutex> lk(mu);
        cv.wait(lk, [this] { return have; });
        have = false;
        return line;
    }
};

std::string job(racs::Cell &cell, const char *text, Waiter &w)
{
    racs::ParseResult pr = racs::parse_request(text);
    auto now = cell.handle(pr.req, w.emit());
    if (now.empty() || now[0].rfind("ACK", 0) != 0) {
        fprintf(stderr, "bench-racsd: %s -> %s\n", text, now.empty() ? "(nothing)" : now[0].c_str());
        exit(1);
    }
    return w.wait();
}

double cpu_s()   // this thread's CPU time: the planner's cost without the shared machine's waits
{
    timespec t;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return double(t.tv_sec) + t.tv_nsec * 1e-9;
}

double median(std::vector<double> v)
{
    std::sort(v.begin(), v.end());
    return v.empty() ? 0 : v[v.size() / 2];
}

}  // namespace

int main(int argc, char **argv)
{
    racs_bench b;
    if (racs_bench_open(&b, "racsd", argc, argv) != 0) return 1;
    const int cycles = b.quick ? 6 : 25;
    const char *only = getenv("RACS_BENCH_PLANNER");
    // vte_whole: the VTE planner resetting its whole container for every new map,
    // the baseline of the incremental band update in the same run.
    for (const char *label : {"vte", "vte_whole", "lowest_fit"})
    for (double inches : {18.0, 36.0}) {
        if (only && strcmp(only, label) != 0) continue;
        const bool whole = strcmp(label, "vte_whole") == 0;
        const char *which = whole ? "vte" : label;
        char tmpl[] = "/tmp/bench-racsd-XXXXXX";
        const char *dir = mkdtemp(tmpl);
        if (!dir) { perror("mkdtemp"); return 1; }
        racs::Config c;
        c.crucible_in = inches;
        c.log_level = "warn";
        if (getenv("RACS_BENCH_DEBUG")) racs::log_set_level(racs::LogLevel::debug);
        racs::RunDir run(std::string(dir) + "/run");
        racs::SimRig rig(c, racs::SimRigOptions());
        c.planner = which;
        std::unique_ptr<racs::Planner> planner_own, baseline_own;
        if (c.planner == "vte") {
            planner_own = std::make_unique<racs::VtePlanner>(c);
            baseline_own = std::make_unique<racs::VtePlanner>(c);
            static_cast<racs::VtePlanner &>(*planner_own).set_incremental(!whole);
        } else {
            planner_own = std::make_unique<racs::LowestFitPlanner>(c);
            baseline_own = std::make_unique<racs::LowestFitPlanner>(c);
        }
        racs::Planner &planner = *planner_own, &baseline = *baseline_own;
        racs::Cell cell(c, run, rig, rig, planner, &rig, nullptr);
        Waiter w;
        std::vector<double> lat, plan_only;
        int placed = 0;
        for (int i = 0; i < cycles; i++) {
            job(cell, "NGA speed=30", w);
            job(cell, "SGA", w);
            const double t_last = cell.last_frame_s();
            std::string done = job(cell, "PACK", w);
            if (done.find("result=place") != std::string::npos) {
                racs::ParseResult pr = racs::parse_request("PLACE");
                auto r = cell.handle(pr.req, w.emit());
                lat.push_back((racs_bench_now() - t_last) * 1000.0);
                placed++;
            } else {
                racs::ParseResult pr = racs::parse_request("BULK_DONE");
                cell.handle(pr.req, w.emit());
            }
        }
        // Baseline: the planner alone on the final map with fresh nuggets:
        // container preparation (once per map) and the search (per nugget).
        racs::Grid map = cell.crucible();
        racs::AbortFlag ab{false};
        std::vector<double> prep_ms, band_ms, prep_cpu, band_cpu;   // wall and this thread's CPU time
        const int band = int(c.sga_local_band_mm / c.sga_cell_mm);
        for (int i = 0; i < cycles; i++) {
            racs::NuggetScan n = rig.scan_nugget(30, ab);
            // A new map everywhere, as after a global SGA: the container set whole
            // (the worst case: every column changed) ...
            for (double &z : map.z) z += 1e-3;
            double t0 = racs_bench_now(), c0 = cpu_s();
            baseline.prepare(map);
            prep_ms.push_back((racs_bench_now() - t0) * 1000.0);
            prep_cpu.push_back((cpu_s() - c0) * 1000.0);
            // ... and a map changed in one 6" band, as after a local SGA: only the band.
            const int b0 = (i * 37) % std::max(1, map.cols - band);
            for (int r = 0; r < map.rows; r++)
                for (int col = b0; col < std::min(map.cols, b0 + band); col++) map.at(col, r) += 1e-3f;
            t0 = racs_bench_now(), c0 = cpu_s();
            baseline.prepare(map);
            band_ms.push_back((racs_bench_now() - t0) * 1000.0);
            band_cpu.push_back((cpu_s() - c0) * 1000.0);
            t0 = racs_bench_now();
            racs::Placement p = baseline.plan(map, n.lower);
            plan_only.push_back((racs_bench_now() - t0) * 1000.0);
            racs_bench_consume(&p, sizeof p.x_mm);
        }
        cell.shutdown();
        char params[96];
        snprintf(params, sizeof params, "{\"crucible_in\":%g,\"planner\":\"%s\",\"cycles\":%d}", inches,
                 whole ? "vte_whole" : planner.name(), placed);
        racs_bench_record(&b, params, "plan_latency_ms", lat.empty() ? 0 : median(lat), "ms");
        racs_bench_record(&b, params, "plan_latency_ms_max", lat.empty() ? 0 : *std::max_element(lat.begin(), lat.end()), "ms");
        racs_bench_record(&b, params, "planner_prepare_ms", median(prep_ms), "ms");
        racs_bench_record(&b, params, "planner_prepare_band_ms", median(band_ms), "ms");
        racs_bench_record(&b, params, "planner_prepare_cpu_ms", median(prep_cpu), "ms");
        racs_bench_record(&b, params, "planner_prepare_band_cpu_ms", median(band_cpu), "ms");
        racs_bench_record(&b, params, "planner_search_ms", median(plan_only), "ms");
        std::string cmd = std::string("rm -rf ") + dir;
        if (system(cmd.c_str()) != 0) fprintf(stderr, "bench-racsd: could not remove %s\n", dir);
    }
    racs_bench_close(&b);
    return 0;
}
