// racs-simcell - racsd's cell (the §5.1 protocol, run directory, VTE packer,
// vision stages) on the rendered virtual rig, with the scanner-controller
// firmware running under simavr, plus a second port for the virtual robot's
// arm and the operator (grasp, put, bulk fill, dump the world). The robot
// client (scripts/robot_client.py) drives both as a real controller would.
//
// Sim port lines (one reply line each, "OK VERB k=v ..." or "ERR text=..."):
//   GRASP kind=wall|crown      take the next nugget of the supply into the gripper
//   PUT x= y= z= rz= [wait=0]  lower the held nugget along the vertical of a robot-frame pose until the
//                              contact force passes the threshold, release it; the engine settles it.
//                              wait=0: the reply comes at the release (id, contact_z, ...) and the
//                              settle goes on while the robot fetches the next nugget; REST waits for it
//   REST                       where the nugget of the last PUT wait=0 came to rest (x, y, z, tilt_deg, ...)
//   DISCARD                    drop the held nugget into the bulk centre (a rejection)
//   BULK region=bed|center|ring level=MM [max=N]   bulk fill up to a mean level, poured as §5.1 does:
//                              n x n overlapping regions, from 30 mm above the surface;
//                              [live=MM]: each batch can move the top MM of the charge under its
//                              region (0: lands on the charge made static; default: the engine's)
//   LEVEL [density=0]          true mean levels: ring (outer annulus), center, all; the density
//                              (density_pct) unless density=0
//   SECTOR                     where the packer's lowest sector lay in the last plan's map
//   TIMES                      the last NGA and SGA scan split into capture and extraction
//   CAMERA state=stop|run      fault injection: the camera stops (scans time out) / delivers again
//   CAMERA frames=N            a stall of exactly N frames (the next N VSYNCs bring no image)
//   CAMERA                     state=stop|run gated_frames=N (frames delivered inside scans, over the run)
//   LINK                       racsd's frame pairing and serial link (hw_rig.h PairingStats): frames paired,
//                              lost (no FRAME record), before_scan, held, pairing_errors (mismatches),
//                              unpaired_refusals (too many lost records), camera_timeouts,
//                              retries, corrupt, resets, restores
//   DUMP dir=PATH              the world for the report (height field, section, slabs, engine, protection;
//                              bodies.csv: every body's origin, rest, wall contact, sticker, spill)
//   SHAKE [seconds=S]          shakes the finished charge (0.5 g, 10 Hz; default 3 s) and settles it:
//                              the densest random packing of the same bodies in the same engine
//   REFERENCE                  waits for the reference of --reference-level-mm: the same population
//                              poured into a crucible of its own and shaken (shaken_pct, poured_pct, ...)
//   STOP                       shut the cell down
#include "cell/cell.h"
#include "tools/cli.h"
#include "cell/config.h"
#include "rigs/simulated/diag_planner.h"
#include "rigs/simulated/fw_pty_launch.h"
#include "base/log.h"
#include "rigs/simulated/rig.h"
#include "rigs/simulated/shaken_reference.h"
#include "cell/rundir.h"
#include "cell/server.h"
#include "plan/vte_planner.h"

#include <racs/racs.h>

#include <arpa/inet.h>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <future>
#include <map>
#include <netinet/in.h>
#include <sstream>
#include <string>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

using namespace racs;

namespace {

volatile sig_atomic_t g_stop = 0;
int g_wake = -1;
void on_signal(int)
{
    g_stop = 1;
    if (g_wake >= 0) { char b = 's'; (void)!write(g_wake, &b, 1); }
}

const char kDescription[] =
    "racsd's cell on the rendered virtual rig with the firmware under simavr, plus the\n"
    "virtual robot's sim port (GRASP, PUT, BULK, ...). Exit status: 0 ok, 1 runtime error, 2 usage.";

// A sim-port request under the robot protocol's grammar (cell/protocol.h):
// the fields by key; a malformed line throws with what is wrong.
std::map<std::string, std::string> kv(const std::string &line, std::string *verb)
{
    const Fields f = split_fields(line);
    if (!f.ok) throw std::runtime_error(f.error);
    *verb = f.verb;
    return std::map<std::string, std::string>(f.kv.begin(), f.kv.end());
}

std::string num(double v, int prec = 3)
{
    char b[64];
    snprintf(b, sizeof b, "%.*f", prec, v);
    return b;
}

// Vertical drop of a surface (cells of `lo`, TCP-relative, z up) posed at
// (x, y, yaw) onto a height function: the TCP height of the first contact.
template <class H>
double first_contact(const std::vector<double> &lx, const std::vector<double> &ly, const std::vector<double> &lz, double x,
                     double y, double yaw, H height)
{
    const double c = std::cos(yaw), s = std::sin(yaw);
    double z = -1e18;
    for (size_t k = 0; k < lx.size(); k++) {
        const double h = height(x + c * lx[k] - s * ly[k], y + s * lx[k] + c * ly[k]);
        if (!std::isnan(h)) z = std::max(z, h - lz[k]);
    }
    return z;
}

// A ring fill's drop points keep this far from the wall (the bed's nuggets are < 20 g, ~25 mm).
constexpr double kRingFillWallClearMm = 25;

struct SimPort {
    sim::RigidWorld &world;
    sim::Devices &dev;
    sim::SimulatedRig &rig;
    const Config &cfg;
    sim::DiagPlanner &diag;
    uint64_t seed;
    sim::ShakenReference *reference = nullptr;
    uint64_t next_id = 1, next_bulk = 1000000;
    int fd = -1, port = 0;

    std::thread settler{};      // the settle of a PUT wait=0, until REST
    std::string rest_reply{};   // its REST reply, written by the settler

    ~SimPort()
    {
        if (settler.joinable()) settler.join();
    }

    // Lowers the held nugget n at the SGA-frame TCP (x, y, z, yaw) until the
    // contact force stops it and lets go (the world's mutex held): the
    // release's fields of the PUT reply.
    std::string release(const sim::Nugget &n, double x, double y, double z, double yaw)
    {
        const double R = world.radius();
        // Why plan and rest differ: the true nugget on racsd's map (the NGA's
        // share) and the scanned bottom on the true surface (the map's share).
        Grid C, L;
        diag.last(&C, &L);
        std::vector<double> tx, ty, tz, sx, sy, sz;
        const sim::Raster tr = sim::rasterize(n, 0, 1.0);
        for (int j = 0; j < tr.rows; j++)
            for (int i = 0; i < tr.cols; i++)
                if (!std::isnan(tr.lo[size_t(j) * tr.cols + i]))
                    tx.push_back(tr.x0 + i), ty.push_back(tr.y0 + j), tz.push_back(tr.lo[size_t(j) * tr.cols + i]);
        for (int j = 0; j < L.rows; j++)
            for (int i = 0; i < L.cols; i++)
                if (!std::isnan(L.at(i, j))) sx.push_back(L.x_of(i)), sy.push_back(L.y_of(j)), sz.push_back(std::min(0.0, L.at(i, j)));
        auto on_map = [&](double px, double py) -> double {
            if (C.empty()) return NAN;
            const int c = int(std::lround((px - C.x0_mm) / C.cell_mm)), r = int(std::lround((py - C.y0_mm) / C.cell_mm));
            return c < 0 || r < 0 || c >= C.cols || r >= C.rows ? NAN : double(C.at(c, r));
        };
        auto on_true = [&](double px, double py) -> double {   // the highest point of the 2 mm cell
            const double h = 0.5 * (L.cell_mm > 0 ? L.cell_mm : 2);
            double m = -1e18;
            for (double dy : {-h / 2, h / 2})
                for (double dx : {-h / 2, h / 2}) m = std::max(m, world.height(px + dx, py + dy));
            return px * px + py * py > R * R ? NAN : m;
        };
        const double map_z = first_contact(tx, ty, tz, x, y, yaw, on_map);
        const double scan_z = first_contact(sx, sy, sz, x, y, yaw, on_true);
        const sim::PlaceResult r = world.release(n, yaw, x, y, z);
        // the TCP z of the first contact in the robot frame, as the arm measures it
        const double contact_z_robot = (cfg.sga_to_robot * Eigen::Vector3d(x, y, r.contact_z)).z();
        return "id=" + std::to_string(n.id) + " contact_z=" + num(contact_z_robot) + " map_z=" + num(map_z) +
               " scan_z=" + num(scan_z) + " volume_mm3=" + num(n.volume_mm3, 0);
    }

    // Where a released nugget came to rest, and what the settle did: the rest's fields.
    static std::string rest_fields(const sim::PlaceResult &r)
    {
        return "x=" + num(r.x) + " y=" + num(r.y) + " z=" + num(r.z) + " fall_mm=" + num(r.fall_mm) +
               " slide_mm=" + num(r.slide_mm, 1) + " tilt_deg=" + num(r.tilt_deg, 2) + " bottom_z=" + num(r.bottom_z) +
               " contacts=" + std::to_string(r.contacts) + " supports=" + std::to_string(r.supports) +
               " steps=" + std::to_string(r.steps) + " stable=" + std::to_string(int(r.stable)) +
               " wall=" + std::to_string(int(r.wall)) + " sticker=" + std::to_string(int(r.sticker)) +
               " wall_impulse_ns=" + num(r.protection.wall_impulse_ns, 5);
    }

    std::string handle(const std::string &line)
    {
        std::string verb;
        auto a = kv(line, &verb);
        auto d = [&](const char *k) {
            auto it = a.find(k);
            if (it == a.end()) throw std::runtime_error(verb + " needs " + k + "=NUMBER");
            double v;
            if (!parse_decimal(it->second, &v))
                throw std::runtime_error(std::string(k) + " must be a plain decimal number, not '" + it->second + "'");
            return v;
        };
        const double R = world.radius();
        if (verb == "GRASP") {
            if (a.count("kind") && a["kind"] != "wall" && a["kind"] != "crown") return "ERR GRASP text=\"kind must be wall or crown\"";
            const sim::Supply kind = a["kind"] == "crown" ? sim::Supply::crown : sim::Supply::wall;
            auto n = std::make_unique<sim::Nugget>(sim::make_nugget(seed, next_id++, kind, world.nugget_shape()));
            std::string r = "OK GRASP id=" + std::to_string(n->id) + " mass_g=" + num(n->mass_g, 1) +
                            " size_mm=" + num(n->size_mm, 1) + " volume_mm3=" + num(n->volume_mm3, 0);
            dev.grasp(std::move(n));
            return r;
        }
        if (verb == "PUT") {
            // robot frame -> SGA frame: the inverse of the rigid sga_to_robot
            const Eigen::Vector3d q = cfg.sga_to_robot.inverse() * Eigen::Vector3d(d("x"), d("y"), d("z"));
            // rz is the tool's turn about the vertical (the frames share it), not an absolute yaw
            const double yaw = d("rz") * M_PI / 180;
            if (a.count("wait") && a["wait"] != "0" && a["wait"] != "1") return "ERR PUT text=\"wait must be 0 or 1\"";
            const bool wait = !a.count("wait") || a["wait"] == "1";
            if (settler.joinable()) return "ERR PUT text=\"the last placement is still settling: REST first\"";
            std::unique_ptr<sim::Nugget> n = dev.release();
            if (!n) return "ERR PUT text=\"the gripper is empty\"";
            if (wait) {
                std::lock_guard<std::mutex> lk(dev.world_mutex());
                const std::string released = release(*n, q.x(), q.y(), q.z(), yaw);
                return "OK PUT " + released + " " + rest_fields(world.settle_released());
            }
            // The robot goes on (GRASP, NGA) while the engine settles the nugget
            // on a thread of its own, which holds the world from the release to
            // the rest: a scan of the crucible, LEVEL, BULK, ... wait for it.
            std::promise<std::string> released;
            std::future<std::string> got = released.get_future();
            settler = std::thread([this, n = std::move(n), q, yaw, released = std::move(released)]() mutable {
                std::lock_guard<std::mutex> lk(dev.world_mutex());
                try {
                    released.set_value(release(*n, q.x(), q.y(), q.z(), yaw));
                } catch (...) {
                    released.set_exception(std::current_exception());
                    rest_reply = "ERR REST text=\"the placement was not released\"";
                    return;
                }
                try {
                    rest_reply = "OK REST " + rest_fields(world.settle_released());
                } catch (const std::exception &ex) {
                    rest_reply = std::string("ERR REST text=\"") + ex.what() + "\"";
                }
            });
            return "OK PUT " + got.get() + " settling=1";
        }
        if (verb == "REST") {   // the rest of the placement PUT wait=0 released
            if (!settler.joinable()) return "ERR REST text=\"no placement is settling (PUT wait=0 first)\"";
            settler.join();
            return rest_reply;
        }
        if (verb == "DISCARD") {
            std::unique_ptr<sim::Nugget> n = dev.release();
            if (!n) return "ERR DISCARD text=\"the gripper is empty\"";
            std::lock_guard<std::mutex> lk(dev.world_mutex());
            const double ang = double(n->id % 360) * M_PI / 180, rr = (R - cfg.pack_annulus_mm) * 0.5;
            world.pour(*n, 0, rr * std::cos(ang), rr * std::sin(ang), R - cfg.pack_annulus_mm);
            return "OK DISCARD id=" + std::to_string(n->id);
        }
        if (verb == "BULK") {
            const std::string region = a["region"];
            const double level = d("level");
            const double mx_d = a.count("max") ? d("max") : 20000;
            if (mx_d < 0 || mx_d > 1e6 || mx_d != std::floor(mx_d)) return "ERR BULK text=\"max must be a whole number in [0, 1000000]\"";
            const int mx = int(mx_d);
            const double live = a.count("live") ? d("live") : -1;
            if (a.count("live") && !(live >= 0 && live <= 1000)) return "ERR BULK text=\"live must be in [0, 1000] mm\"";
            std::lock_guard<std::mutex> lk(dev.world_mutex());
            int n;
            if (region == "bed") n = world.bulk_fill(sim::Supply::bulk_small, 0, R, level, mx, seed, &next_bulk, live, sim::Origin::bed);
            else if (region == "center")
                n = world.bulk_fill(sim::Supply::bulk_all, 0, R - cfg.pack_annulus_mm, level, mx, seed, &next_bulk, live,
                                    sim::Origin::center);
            else if (region == "ring")   // small nuggets into the gaps of the outer annulus
                // dropped no nearer the wall than a small nugget's size: a rain
                // right at the wall left some lying flat against it (stickers)
                n = world.bulk_fill(sim::Supply::bulk_small, R - cfg.pack_annulus_mm, R - kRingFillWallClearMm, level, mx, seed,
                                    &next_bulk, live, sim::Origin::ring);
            else return "ERR BULK text=\"region must be bed, center or ring\"";
            return "OK BULK dropped=" + std::to_string(n) + " level=" + num(world.mean_level(0, R), 1) +
                   " wall_impulse_ns=" + num(world.last_fill_protection().wall_impulse_ns, 5);
        }
        if (verb == "LEVEL") {
            const double density = a.count("density") ? d("density") : 1;
            if (density != 0 && density != 1) return "ERR LEVEL text=\"density must be 0 or 1\"";
            std::lock_guard<std::mutex> lk(dev.world_mutex());
            // the density walks every body (0.1 s at 36"): density=0 leaves it out
            return "OK LEVEL ring=" + num(world.mean_level(R - cfg.pack_annulus_mm, R), 1) +
                   " center=" + num(world.mean_level(0, R - cfg.pack_annulus_mm), 1) +
                   " all=" + num(world.mean_level(0, R), 1) + " rim=" + num(world.depth(), 1) +
                   (density ? " density_pct=" + num(world.density_pct(), 2) : std::string()) +
                   " nuggets=" + std::to_string(world.nuggets());
        }
        if (verb == "SECTOR") {   // the lowest sector of the map racsd last planned on
            const sim::SectorLow sl = diag.sector_low();
            // The same 19 mm window on the true surface: is the map's hole still there?
            double tz = -1e18;
            {
                std::lock_guard<std::mutex> lk(dev.world_mutex());
                for (double dy = -9; dy <= 9; dy += 1)
                    for (double dx = -9; dx <= 9; dx += 1) tz = std::max(tz, world.height(sl.x + dx, sl.y + dy));
            }
            return "OK SECTOR x=" + num(sl.x, 1) + " y=" + num(sl.y, 1) + " r=" + num(std::hypot(sl.x, sl.y), 1) +
                   " z=" + num(sl.z, 2) + " true_z=" + num(tz, 2);
        }
        if (verb == "TIMES") {
            const sim::StageTimes t = rig.times();
            return "OK TIMES nga_scan=" + num(t.nga_scan, 4) + " nga_extract=" + num(t.nga_extract, 4) +
                   " sga_scan=" + num(t.sga_scan, 4) + " sga_extract=" + num(t.sga_extract, 4) +
                   " nga_frames=" + std::to_string(t.nga_frames) + " sga_frames=" + std::to_string(t.sga_frames);
        }
        if (verb == "CAMERA") {
            if (a.empty())
                return std::string("OK CAMERA state=") + (dev.camera_on() ? "run" : "stop") +
                       " gated_frames=" + std::to_string(dev.gated_frames());
            if (a.count("frames")) {   // CAMERA frames=N: a stall of exactly N frames
                const double n = d("frames");
                if (a.size() != 1 || n < 0 || n > 100000 || n != std::floor(n))
                    return "ERR CAMERA text=\"frames must be a whole number in [0, 100000], alone\"";
                dev.drop_frames(long(n));
                return "OK CAMERA frames=" + std::to_string(long(n));
            }
            if (a["state"] != "stop" && a["state"] != "run") return "ERR CAMERA text=\"state must be stop or run\"";
            dev.set_camera(a["state"] == "run");
            return "OK CAMERA state=" + a["state"];
        }
        if (verb == "LINK") {
            const PairingStats l = rig.pairing_stats();
            return "OK LINK scans=" + std::to_string(l.scans) + " frames=" + std::to_string(l.paired) +
                   " lost=" + std::to_string(l.missing) + " before_scan=" + std::to_string(l.before_scan) +
                   " held=" + std::to_string(l.held) + " pairing_errors=" + std::to_string(l.pairing_errors) +
                   " unpaired_refusals=" + std::to_string(l.unpaired_refusals) +
                   " camera_timeouts=" + std::to_string(dev.camera_timeouts()) + " retries=" + std::to_string(l.retries) +
                   " corrupt=" + std::to_string(l.corrupt) + " resets=" + std::to_string(l.resets) +
                   " restores=" + std::to_string(l.restores);
        }
        if (verb == "DUMP") return dump(a["dir"]);
        if (verb == "SHAKE") {
            const double secs = a.count("seconds") ? d("seconds") : 3.0;
            if (!(secs > 0 && secs <= 60)) return "ERR SHAKE text=\"seconds must be in (0, 60]\"";
            std::lock_guard<std::mutex> lk(dev.world_mutex());
            world.shake(0.5, secs);
            return "OK SHAKE density_pct=" + num(world.density_pct(), 2) + " level=" + num(world.mean_level(0, R), 1);
        }
        if (verb == "REFERENCE") {   // the shaken reference computed beside the charge (--reference-level-mm)
            if (!reference) return "ERR REFERENCE text=\"no reference is computed (racs-simcell --reference-level-mm)\"";
            sim::ShakenReferenceResult r;
            if (!reference->wait(3600, &r)) return "ERR REFERENCE text=\"the reference did not finish within an hour\"";
            return "OK REFERENCE shaken_pct=" + num(r.shaken_pct, 2) + " poured_pct=" + num(r.poured_pct, 2) +
                   " level_mm=" + num(reference->level_mm(), 1) + " shaken_level_mm=" + num(r.level_mm, 1) +
                   " nuggets=" + std::to_string(r.nuggets) + " shake_s=" + num(reference->shake_s(), 1) + " cpu_s=" + num(r.cpu_s, 1);
        }
        if (verb == "STOP") {
            on_signal(0);
            return "OK STOP";
        }
        return "ERR text=\"unknown sim command\"";
    }

    std::string dump(const std::string &dir)
    {
        if (dir.empty()) return "ERR DUMP text=\"dir= is required\"";
        mkdir(dir.c_str(), 0755);
        std::lock_guard<std::mutex> lk(dev.world_mutex());
        std::ofstream(dir + "/top.f32", std::ios::binary)
            .write(reinterpret_cast<const char *>(world.field().data()), std::streamsize(world.field().size() * 4));
        std::ofstream(dir + "/section.u8", std::ios::binary)
            .write(reinterpret_cast<const char *>(world.section().data()), std::streamsize(world.section().size()));
        // Every body: where it came from and where it rests (the stickers and
        // spills can be traced to the placement or pour that left them).
        const std::vector<sim::RigidWorld::BodyState> bs = world.body_states();
        int stickers[sim::kOrigins] = {}, spilled[sim::kOrigins] = {}, in_crucible = 0;
        double mass_in = 0;
        {
            std::ofstream csv(dir + "/bodies.csv");
            csv << "id,origin,x_mm,y_mm,z_mm,volume_mm3,wall_face_mm2,sticker,spilled\n";
            for (const auto &b : bs) {
                csv << b.id << ',' << sim::origin_name(b.origin) << ',' << num(b.x, 2) << ',' << num(b.y, 2) << ',' << num(b.z, 2)
                    << ',' << num(b.volume_mm3, 0) << ',' << num(b.wall_face_mm2, 1) << ',' << int(b.sticker) << ','
                    << int(b.spilled) << '\n';
                stickers[int(b.origin)] += b.sticker;
                spilled[int(b.origin)] += b.spilled;
                if (!b.spilled) in_crucible++, mass_in += b.volume_mm3 * 2.33e-3;
            }
        }
        auto by_origin = [](const int *k) {
            std::string o = "{";
            for (int i = 0; i < sim::kOrigins; i++)
                o += std::string(i ? ", " : "") + "\"" + sim::origin_name(sim::Origin(i)) + "\": " + std::to_string(k[i]);
            return o + "}";
        };
        int st = 0, sp = 0;
        for (int i = 0; i < sim::kOrigins; i++) st += stickers[i], sp += spilled[i];
        std::ofstream js(dir + "/world.json");
        js << "{\"n\": " << world.cols() << ", \"cell_mm\": " << world.cell() << ", \"x0_mm\": " << world.x0()
           << ", \"radius_mm\": " << world.radius() << ", \"depth_mm\": " << world.depth()
           << ", \"section_rows\": " << world.section_rows() << ", \"section_cell_mm\": 2"
           << ", \"slab_mm\": " << world.slab_mm() << ", \"density_pct\": " << world.density_pct()
           << ", \"mean_level_mm\": " << world.mean_level(0, world.radius()) << ", \"nuggets\": " << world.nuggets()
           << ", \"volume_mm3\": " << world.nugget_volume() << ", \"mass_g\": " << world.nugget_mass()
           << ", \"physics_engine\": \"" << sim::RigidWorld::engine() << "\", \"sga_rays\": \""
           << (dev.exact_rays() ? "bodies" : "field") << "\", \"nugget_shape\": \"" << sim::shape_name(world.nugget_shape())
           << "\", \"stickers\": " << st << ", \"stickers_by_origin\": " << by_origin(stickers)
           << ", \"spilled\": " << sp << ", \"spilled_by_origin\": " << by_origin(spilled)
           << ", \"nuggets_in_crucible\": " << in_crucible << ", \"mass_in_crucible_g\": " << mass_in
           << ", \"wall_impulse_max_ns\": " << world.protection_max().wall_impulse_ns
           << ", \"bottom_impulse_max_ns\": " << world.protection_max().bottom_impulse_ns
           << ", \"simulated_s\": " << world.simulated_s() << ", \"settles\": " << world.settles()
           << ", \"settle_timeouts\": " << world.settle_timeouts()
           << ", \"slab_density\": [";
        const std::vector<double> s = world.slab_density();
        for (size_t i = 0; i < s.size(); i++) js << (i ? ", " : "") << s[i];
        js << "]}\n";
        return "OK DUMP dir=" + dir;
    }

    void listen_on(int p)
    {
        fd = socket(AF_INET, SOCK_STREAM, 0);
        int one = 1;
        setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
        sockaddr_in sa{};
        sa.sin_family = AF_INET;
        sa.sin_port = htons(uint16_t(p));
        sa.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
        if (bind(fd, reinterpret_cast<sockaddr *>(&sa), sizeof sa) != 0 || listen(fd, 2) != 0)
            throw std::runtime_error("sim port: cannot listen on " + std::to_string(p));
        socklen_t l = sizeof sa;
        getsockname(fd, reinterpret_cast<sockaddr *>(&sa), &l);
        port = ntohs(sa.sin_port);
    }

    void serve()
    {
        while (!g_stop) {
            int c = accept(fd, nullptr, nullptr);
            if (c < 0) continue;
            LineReader reader(4096);   // the robot port's line reader: LF or CRLF, overlong lines refused
            char b[4096];
            ssize_t k;
            while (!g_stop && (k = read(c, b, sizeof b)) > 0) {
                for (const auto &it : reader.feed(b, size_t(k))) {
                    std::string r;
                    if (it.overflow) r = "ERR text=\"line longer than 4096 bytes; discarded\"";
                    else try { r = handle(it.line); } catch (const std::exception &ex) { r = std::string("ERR text=\"") + ex.what() + "\""; }
                    r += "\n";
                    (void)!write(c, r.data(), r.size());
                }
            }
            close(c);
        }
    }
};

}  // namespace

int main(int argc, char **argv)
{
    std::string elf, runner, geometry, run_dir = "simcell-run", level = "warn", shape_arg = "dented", rays = "bodies";
    std::vector<std::string> configs, engine;
    double crucible = 18, depth = 0, sga_scale = 0, nga_scale = 0.5, fps = 200, ref_level = 0, ref_shake = 3;
    int port = 0, sim_port = 0;
    uint64_t seed = 1;
    CLI::App app(kDescription, "racs-simcell");
    app.add_option("--fw-elf", elf, "the firmware image (racs-fw.elf)")->type_name("FILE")->required();
    app.add_option("--fw-pty", runner, "the fw_pty runner (simavr on a pty)")->type_name("FILE")->required();
    app.add_option("--crucible", crucible, "crucible diameter in inches: 18 (default) or 36")
        ->type_name("IN")->check(CLI::Range(6.0, 48.0));
    app.add_option("--depth-mm", depth, "crucible depth (default: 356 for 18\", 597 for 36\", appendix E)")
        ->type_name("MM")->check(CLI::Range(50.0, 1000.0));
    app.add_option("--geometry", geometry, "lab | factory (default: lab for 18\", factory for 36\")")
        ->check(CLI::IsMember({"lab", "factory"}));
    app.add_option("--sga-px-scale", sga_scale, "SGA sensor pixel factor (default 1 lab: 500 x 500; 0.75 factory)")
        ->type_name("S")->check(CLI::Range(0.05, 4.0));
    app.add_option("--nga-px-scale", nga_scale, "NGA sensor pixel factor (default 0.5: 250 x 250 lab frames)")
        ->type_name("S")->check(CLI::Range(0.05, 4.0));
    app.add_option("--fps", fps, "camera VSYNC rate driving the firmware (default 200)")->type_name("F")->check(CLI::Range(1.0, 2000.0));
    app.add_option("--seed", seed, "nugget supply and noise seed (default 1)")->type_name("N");
    app.add_option("--nugget-shape", shape_arg,
                   "the nuggets' solid: dented (rounded dented icospheres, default) or angular (boxes cut by random planes: "
                   "flat faces), for the placed, poured and reference nuggets alike")
        ->check(CLI::IsMember({"dented", "angular"}));
    app.add_option("--sga-rays", rays,
                   "what the SGA's laser rays and lines of sight meet: bodies (each nugget's hull as the engine holds it, "
                   "overhangs included; default) or field (the bodies' top surface as a 1 mm height field)")
        ->check(CLI::IsMember({"bodies", "field"}));
    app.add_option("-p,--port", port, "robot-protocol port (0: any, default)")->type_name("N")->check(CLI::Range(0, 65535));
    app.add_option("--sim-port", sim_port, "virtual-robot port (0: any, default)")->type_name("N")->check(CLI::Range(0, 65535));
    app.add_option("-r,--run-dir", run_dir, "run directory (default simcell-run; must be new)")->type_name("DIR");
    app.add_option("-c,--config", configs, "extra racsd configuration (YAML)")->type_name("FILE");
    app.add_option("-l,--log-level", level, "debug | info | warn | error")->check(CLI::IsMember({"debug", "info", "warn", "error"}));
    app.add_option("--reference-level-mm", ref_level,
                   "also pour the same population into a second crucible of this size up to this level and shake it, "
                   "in a process of its own (the sim port's REFERENCE; 0: none, default)")
        ->type_name("MM")->check(CLI::Range(0.0, 1000.0));
    app.add_option("--reference-shake-s", ref_shake, "the reference's shake (default 3 s)")->type_name("S")->check(CLI::Range(0.1, 60.0));
    sim::EngineParams ep;
    app.add_option("--engine", engine, "an engine setting KEY=VALUE of engine_params.h (repeatable), e.g. pour_on_static=0")
        ->type_name("KEY=VALUE")
        ->check([&ep](const std::string &kv) {
            if (!sim::set_param(&ep, kv)) return "not an engine setting: " + kv;
            // a settle of no time would leave every released nugget in the air
            if (!(ep.settle_max_s > 0 && ep.settle_max_s <= 60)) return "settle_max_s must be in (0, 60] s: " + kv;
            return std::string();
        });
    add_version_flags(app, tool_version("racs-simcell"));
    const int rc = parse_command_line(app, argc, argv);
    if (rc >= 0) return rc;
    sim::NuggetShape shape = sim::NuggetShape::dented;
    sim::parse_nugget_shape(shape_arg, &shape);   // one of the names: checked by the parser
    Config cfg;
    cfg.crucible_in = crucible;
    cfg.crucible_depth_mm = depth > 0 ? depth : crucible >= 30 ? 23.5 * 25.4 : 14 * 25.4;   // appendix E h'
    if (geometry.empty()) geometry = crucible >= 30 ? "factory" : "lab";
    // The packer compares the nugget and crucible grids cell for cell: both at 2 mm
    // (the thesis' "future tests may reduce this resolution to 2 mm", §4.4).
    cfg.sga_cell_mm = cfg.nga_cell_mm = 2;
    cfg.nga_frame_rate = cfg.sga_frame_rate = fps;   // both cameras on the one VSYNC
    // simavr runs behind a starved machine: seconds of wall time can pass
    // without a FRAME record of the simulated controller,
    // and a reply can take longer than a real controller's 300 ms.
    cfg.hw_frame_timeout_ms = 20000;
    cfg.serial_timeout_ms = 2000;
    cfg.port = port;
    cfg.run_dir = run_dir;
    cfg.log_level = level;
    FwPty fw;
    try {
        for (const std::string &f : configs) cfg = load_config(f, cfg);
        validate_config(cfg);
        LogLevel lv;
        if (!log_parse_level(cfg.log_level, &lv)) throw std::runtime_error("bad log level");
        log_set_level(lv);
        signal(SIGPIPE, SIG_IGN);
        // forked before any thread of ours starts (fw_pty's launcher forks too)
        std::unique_ptr<sim::ShakenReference> reference;
        if (ref_level > 0) {
            // the reference settles as long as the bench's (bench-physics): a
            // shorter settle limit for the charge's placements is no part of it
            sim::EngineParams ref_ep = ep;
            ref_ep.settle_max_s = sim::EngineParams().settle_max_s;
            reference = std::make_unique<sim::ShakenReference>(cfg.crucible_in, cfg.crucible_depth_mm, ref_level, ref_shake, seed, ref_ep, shape);
        }
        std::string err;
        if (!fw_pty_launch(runner.c_str(), elf.c_str(), num(fps, 1).c_str(), fw, &err, true)) throw std::runtime_error(err);
        const std::string pty = fw.dev;
        ControllerLink::Options o;
        o.serial.device = pty;
        o.serial.baud = cfg.serial_baud;   // a pty has no speed; the firmware's BAUD setting below sets the wire's
        o.timeout_ms = cfg.serial_timeout_ms;
        ControllerLink link(o);
        bool up = false;
        for (int i = 0; i < 20 && !up; i++) up = link.connect();   // the AVR boots in simulated time
        if (!up) throw std::runtime_error("the simulated scanner controller does not answer: " + link.last_error());
        // The controller cuts the laser after host_timeout_ms of host silence, in
        // simulated time; simavr runs behind a starved machine, and a racsd
        // starved as well can leave 1 s between two host PINGs.
        {
            uint8_t p[5] = {RACS_LINK_SET_HOST_TIMEOUT_MS, 0, 0, 0, 0};
            racs_link_put32(p + 1, 10000);
            if (link.command(RACS_LINK_SET_SETTING, p, 5) != RACS_OK)
                throw std::runtime_error("the simulated scanner controller refused its host timeout: " + link.last_error());
        }
        // The controller boots at its BAUD setting (115200 from a blank EEPROM) and
        // applies a new one after a reset (docs/firmware-protocol.md): a cell
        // configured for another serial_baud sets it and resets the board once,
        // as a technician commissioning the controller would. simavr times the
        // UART's bytes by the rate, so it decides how many FRAME records per
        // second the link can carry (about 21 bytes each: ~500/s at 115200).
        if (cfg.serial_baud != 115200) {
            uint8_t p[5] = {RACS_LINK_SET_BAUD, 0, 0, 0, 0};
            racs_link_put32(p + 1, uint32_t(cfg.serial_baud));
            if (link.command(RACS_LINK_SET_SETTING, p, 5) != RACS_OK)
                throw std::runtime_error("the simulated scanner controller refused serial_baud " +
                                         std::to_string(cfg.serial_baud) + ": " + link.last_error());
            if (kill(fw.pid, SIGUSR1) != 0) throw std::runtime_error(std::string("resetting the simulated controller: ") + strerror(errno));
            usleep(100000);   // fw_pty resets within 10 us of simulated time; the boot then runs on
            up = false;
            for (int i = 0; i < 20 && !up; i++) up = link.connect();
            if (!up) throw std::runtime_error("the simulated scanner controller does not answer at " +
                                              std::to_string(cfg.serial_baud) + " baud: " + link.last_error());
        }

        const sim::RigGeometry g = sim::rig_geometry(geometry, sga_scale > 0 ? sga_scale : geometry == "factory" ? 0.75 : 1.0, nga_scale);
        sim::RigidWorld world(cfg.crucible_in, cfg.crucible_depth_mm, 1.0, 200, sim::Bottom::cz_rounded, ep);
        world.set_nugget_shape(shape);
        sim::Devices dev(cfg, g, world, fw.camera_fd, seed);
        dev.set_exact_rays(rays == "bodies");
        fw.camera_fd = -1;   // the feed owns it now
        sim::SimulatedRig rig(cfg, dev, link);
        RunDir run(cfg.run_dir);
        VtePlanner vte(cfg);
        sim::DiagPlanner planner(vte, cfg.crucible_in * 25.4 / 2);
        Server server(cfg);
        Cell cell(cfg, run, rig, rig, planner, nullptr, [&server](const std::string &l) { server.post(-1, l); });
        if (cell.resume()) throw std::runtime_error("run directory " + run_dir + " exists: the simulated world cannot be resumed; use a new one");
        server.set_cell(&cell);
        g_wake = server.wake_fd();
        SimPort sp{world, dev, rig, cfg, planner, seed};
        sp.reference = reference.get();
        sp.listen_on(sim_port);
        struct sigaction sa {};
        sa.sa_handler = on_signal;
        sigemptyset(&sa.sa_mask);
        sigaction(SIGTERM, &sa, nullptr);
        sigaction(SIGINT, &sa, nullptr);
        std::thread st([&] { sp.serve(); });
        st.detach();   // blocked in accept/read; ends with the process
        printf("racs-simcell listening port=%d sim_port=%d crucible_in=%g depth_mm=%g geometry=%s sga_px=%d nga_px=%d fps=%g run_dir=%s\n",
               server.port(), sp.port, cfg.crucible_in, cfg.crucible_depth_mm, geometry.c_str(), g.sga_px, g.nga_px,
               fps, run_dir.c_str());
        fflush(stdout);
        server.set_stop_flag(&g_stop);
        server.run();
        cell.shutdown();
        g_wake = -1;
    } catch (const std::exception &e) {
        fprintf(stderr, "racs-simcell: %s\n", e.what());
        fw_pty_stop(fw);
        return 1;
    }
    fw_pty_stop(fw);
    return 0;
}
