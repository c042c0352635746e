// The controller link against a fake controller on a pseudo-terminal that
// speaks the firmware's link protocol (racs/link.h): HELLO and limits on
// connect, a scan with timestamped frames, a lost reply retried, a controller
// reset mid-scan (frame counter restarts) and an unplug/replug, after both of
// which the link restores the limits and resumes the scan where it stopped.
#include "link/controller.h"
#include "host_check.h"

#include <array>
#include <atomic>
#include <chrono>
#include <mutex>
#include <poll.h>
#include <pty.h>
#include <thread>
#include <unistd.h>

namespace {

struct Fake {
    int fd = -1;
    std::atomic<bool> run{true};
    std::mutex mu;
    // controller state (forgotten by a reset)
    uint32_t index = 0, ticks = 0;
    bool scanning = false;
    uint16_t start = 0, count = 0, fps = 1, word = 32768;
    int16_t step = 0;
    uint32_t scan_frames = 0;
    // what the host sent (kept across resets: the test's record)
    int hellos = 0, limits = 0, scans = 0, pings = 0;
    std::vector<std::array<uint16_t, 4>> scan_args;
    bool drop_next_ping_reply = false;
    // The fake resets itself when its scan reaches this frame (0: never), so the
    // reset lands mid-scan however late the test thread runs.
    std::atomic<uint32_t> reset_at_scan_frame{0};
    std::atomic<int> self_resets{0};
    // After its self-reset the fake runs no further scan (it sends no frames
    // while one is active), so the resumed scan is still in progress at the
    // unplug below however late the test thread runs.
    std::atomic<bool> hold_scans_after_reset{false};
    std::thread th;

    void sendf(int type, uint8_t seq, const uint8_t *p, size_t n)
    {
        uint8_t b[RACS_LINK_MAX_FRAME];
        size_t len;
        racs_link_encode(type, seq, p, n, b, sizeof b, &len);
        if (write(fd, b, len) != ssize_t(len)) {}
    }
    void ack(uint8_t seq, int type)
    {
        uint8_t p[2] = {uint8_t(type), 0};
        sendf(RACS_LINK_ACK, seq, p, 2);
    }
    void loop()
    {
        racs_link_decoder d;
        racs_link_decoder_init(&d);
        auto next_frame = std::chrono::steady_clock::now();
        while (run) {
            pollfd p{fd, POLLIN, 0};
            if (poll(&p, 1, 2) > 0) {
                uint8_t b[256];
                ssize_t n = read(fd, b, sizeof b);
                if (n <= 0) {   // EIO while no one has the slave open: wait for the host
                    std::this_thread::sleep_for(std::chrono::milliseconds(1));
                    continue;
                }
                for (ssize_t i = 0; i < n; i++) {
                    if (racs_link_decoder_push(&d, b[i]) != RACS_OK) continue;
                    std::lock_guard<std::mutex> lk(mu);
                    const int t = racs_link_decoder_type(&d);
                    const uint8_t seq = uint8_t(racs_link_decoder_seq(&d));
                    const uint8_t *q = racs_link_decoder_payload(&d);
                    if (t == RACS_LINK_HELLO) {
                        hellos++;
                        uint8_t r[6] = {RACS_LINK_PROTOCOL_VERSION, 0, 1, 0, 1, 32};
                        sendf(RACS_LINK_HELLO_REPLY, seq, r, 6);
                    } else if (t == RACS_LINK_LIMITS) {
                        limits++;
                        ack(seq, t);
                    } else if (t == RACS_LINK_SCAN) {
                        scans++;
                        start = racs_link_get16(q), step = int16_t(racs_link_get16(q + 2));
                        count = racs_link_get16(q + 4), fps = racs_link_get16(q + 6);
                        scan_args.push_back({start, uint16_t(step), count, fps});
                        scanning = true;
                        scan_frames = 0;
                        ack(seq, t);
                    } else if (t == RACS_LINK_PING) {
                        pings++;
                        if (drop_next_ping_reply) drop_next_ping_reply = false;   // the reply is "lost"
                        else ack(seq, t);
                    } else {
                        ack(seq, t);
                    }
                }
            }
            if (std::chrono::steady_clock::now() >= next_frame) {
                // A VSYNC every 4 ms: FRAME with the word latched for it.
                std::lock_guard<std::mutex> lk(mu);
                next_frame += std::chrono::milliseconds(4);
                if (scanning && reset_at_scan_frame && scan_frames == reset_at_scan_frame) {
                    reset_at_scan_frame = 0;
                    index = ticks = 0;
                    scanning = false;
                    word = 32768;
                    self_resets++;
                }
                if (scanning && hold_scans_after_reset && self_resets > 0) continue;
                if (scanning) {
                    word = uint16_t(start + step * int(scan_frames / fps));
                    if (++scan_frames > uint32_t(count) * fps) {
                        scanning = false;
                        uint8_t r[4];
                        racs_link_put32(r, scan_frames - 1);
                        sendf(RACS_LINK_SCAN_DONE, 0, r, 4);
                        continue;
                    }
                }
                uint8_t f[15];
                racs_link_put32(f, index++);
                racs_link_put32(f + 4, ticks);
                ticks += 8000;
                racs_link_put16(f + 8, word);
                racs_link_put16(f + 10, 0);
                f[12] = scanning ? RACS_LINK_FRAME_GATE : 0;
                racs_link_put16(f + 13, 32768);
                sendf(RACS_LINK_FRAME, 0, f, 15);
            }
        }
    }
    void start_on(int master)
    {
        fd = master;
        run = true;
        th = std::thread([this] { loop(); });
    }
    void stop()
    {
        run = false;
        if (th.joinable()) th.join();
        close(fd);
    }
};

bool make_pty(int *m, std::string *path)
{
    int s;
    char name[256];
    if (openpty(m, &s, name, nullptr, nullptr) != 0) return false;
    close(s);
    *path = name;
    return true;
}

// A fresh fake controller on a new pty, behind the device path `link` (a replug).
void plug(Fake &f, const std::string &link)
{
    int m;
    std::string slave;
    CHECK(make_pty(&m, &slave));
    CHECK(symlink(slave.c_str(), link.c_str()) == 0);
    f.start_on(m);
}

// Calls step until done() holds; a test failure after 30 s (a wait by condition,
// not by a fixed window, so a loaded machine only makes it slower).
template <class Done, class Step>
void wait_until(Done done, Step step)
{
    const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    while (!done() && std::chrono::steady_clock::now() < end) step();
}

}  // namespace

int main()
{
    const std::string dir = temp_dir("ctl");
    const std::string link = dir + "/controller";
    int m;
    std::string slave;
    if (!make_pty(&m, &slave)) { fprintf(stderr, "openpty failed\n"); return 1; }
    CHECK(symlink(slave.c_str(), link.c_str()) == 0);
    Fake fake;
    fake.start_on(m);

    racs::ControllerLink::Options o;
    o.serial.device = link;
    o.serial.reconnect_ms = 20;
    o.limit_lo = 1000;
    o.limit_hi = 60000;
    // The counts below are exact only if no reply takes longer than the link's
    // timeout; the fake answers at once, so 3 s is a margin of several hundred
    // over the replies seen (well under 10 ms, 100+ ms under ASan beside other
    // builds). The lost ping then costs one 3 s wait.
    o.timeout_ms = 3000;
    racs::ControllerLink cl(o);
    CHECK_MSG(cl.connect(), "connect: %s", cl.last_error().c_str());
    CHECK(fake.hellos == 1 && fake.limits == 1);

    // A lost reply: the command is sent again with the same sequence number.
    fake.drop_next_ping_reply = true;
    CHECK(cl.command(RACS_LINK_PING, nullptr, 0) == RACS_OK);
    CHECK_MSG(fake.pings == 2, "pings %d", fake.pings);

    // A scan: 40 steps of 100 counts, 2 frames per step; the fake resets itself
    // at its 30th scan frame (the controller forgets the scan and restarts its
    // counters), so the reset is mid-scan on any machine. The host reads
    // nothing until 300 ms after the reset: the reset controller's idle frames
    // then wait in the port, as they do behind a slow host, and must not count
    // toward the resume point.
    fake.reset_at_scan_frame = 30;
    fake.hold_scans_after_reset = true;
    CHECK(cl.scan(2000, 100, 40, 2) == RACS_OK);
    wait_until([&] { return fake.self_resets == 1; },
               [] { std::this_thread::sleep_for(std::chrono::milliseconds(5)); });
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    std::vector<racs::ControllerFrame> fr;
    wait_until([&] { return cl.restores() >= 2; }, [&] { cl.poll(20, fr); });
    CHECK(fr.size() >= 25);
    for (size_t i = 1; i < 25 && i < fr.size(); i++) {
        CHECK(fr[i].index == fr[i - 1].index + 1);
        CHECK(std::abs((fr[i].t_s - fr[i - 1].t_s) - 0.004) < 1e-9);   // 8000 ticks of 0.5 us
    }
    const size_t before = 25;
    CHECK_MSG(cl.resets() == 1 && cl.restores() == 2, "resets %d restores %d", cl.resets(), cl.restores());
    CHECK_MSG(fake.hellos == 2 && fake.limits == 2 && fake.scans == 2, "hellos %d limits %d scans %d",
              fake.hellos, fake.limits, fake.scans);
    // Resumed where it was: 30 scan frames are 15 whole steps, so the program
    // restarts at 2000 + 15 x 100 with the 25 steps left.
    const std::array<uint16_t, 4> resumed = {3500, 100, 25, 2};
    CHECK_MSG(fake.scan_args.size() == 2 && fake.scan_args[1] == resumed, "resumed scan start %u count %u",
              fake.scan_args.size() == 2 ? fake.scan_args[1][0] : 0, fake.scan_args.size() == 2 ? fake.scan_args[1][2] : 0);
    // Timestamps keep increasing across the reset (the controller clock restarted).
    for (size_t i = before + 1; i < fr.size(); i++) CHECK(fr[i].t_s > fr[i - 1].t_s);

    // Unplug and replug under the same path.
    fake.stop();
    unlink(link.c_str());
    for (int i = 0; i < 5; i++) cl.poll(10, fr);
    CHECK(!cl.port().is_open());
    Fake fake2;
    plug(fake2, link);
    const size_t n_before = fr.size();
    wait_until([&] { return fr.size() >= n_before + 5 && cl.restores() >= 3; }, [&] { cl.poll(20, fr); });
    CHECK_MSG(cl.restores() == 3 && fake2.hellos == 1 && fake2.limits == 1 && fake2.scans == 1,
              "restores %d hellos %d limits %d scans %d", cl.restores(), fake2.hellos, fake2.limits, fake2.scans);
    // The held scan sent no frame after it was resumed: the replacement gets the same program.
    CHECK(fake2.scan_args.size() == 1 && fake2.scan_args[0] == resumed);
    CHECK(fr.size() >= n_before + 5);
    for (size_t i = n_before + 1; i < fr.size(); i++) CHECK(fr[i].t_s > fr[i - 1].t_s);   // rebased, not reset
    CHECK(cl.stop() == RACS_OK);
    fake2.stop();
    unlink(link.c_str());
    for (int i = 0; i < 5 && cl.port().is_open(); i++) cl.poll(10, fr);
    CHECK(!cl.port().is_open());

    // A command sent at once after a hang-up, while the next reopen is not yet
    // due (reconnect 500 ms): it waits for the replacement within its attempts'
    // time (4 x 1 s) instead of spending them all before the first reopen.
    racs::ControllerLink::Options o2 = o;
    o2.serial.reconnect_ms = 500;
    o2.timeout_ms = 1000;
    Fake fake3;
    plug(fake3, link);
    racs::ControllerLink cl2(o2);
    CHECK_MSG(cl2.connect(), "connect: %s", cl2.last_error().c_str());
    fake3.stop();
    unlink(link.c_str());
    std::vector<racs::ControllerFrame> fr2;
    for (int i = 0; i < 50 && cl2.port().is_open(); i++) cl2.poll(10, fr2);
    CHECK(!cl2.port().is_open());   // closed now: the next reopen is due in 500 ms
    Fake fake4;
    plug(fake4, link);
    const int rc = cl2.command(RACS_LINK_PING, nullptr, 0);
    CHECK_MSG(rc == RACS_OK, "ping after the replug: %d (%s)", rc, cl2.last_error().c_str());
    CHECK_MSG(fake4.hellos == 1 && fake4.limits == 1 && fake4.pings == 1 && cl2.restores() == 2,
              "hellos %d limits %d pings %d restores %d", fake4.hellos, fake4.limits, fake4.pings, cl2.restores());
    fake4.stop();
    unlink(link.c_str());
    return check_exit("host.controller");
}
