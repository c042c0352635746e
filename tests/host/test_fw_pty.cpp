// racsd's controller link against the real firmware (racs-fw.elf under
// simavr, UART on a pty, tests/host/fw_pty.c): HELLO and limits, a scan whose
// FRAME timestamps and galvo words come from the firmware, then a controller
// reset mid-scan (SIGUSR1 -> avr_reset): the link notices it, restores the
// limits and resumes the scan from the step it had reached. Then the pace of
// simulated time: a runner stopped for a second (a starved or paused
// simulation) goes on at the frame rate afterwards, without a burst of the
// VSYNCs it missed (each one a camera frame to render).
#include "link/controller.h"
#include "rigs/simulated/fw_pty_launch.h"
#include "host_check.h"

#include <chrono>
#include <csignal>
#include <cstdio>
#include <fcntl.h>
#include <poll.h>
#include <sys/wait.h>
#include <unistd.h>

static double now_s() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

// Camera lines ("V ...", one per VSYNC) read from fd for `seconds` while the
// link is polled (the firmware's FRAME record of every VSYNC must be read, or
// the runner's back-pressure stops simulated time).
static long count_vsyncs(int fd, racs::ControllerLink &cl, double seconds)
{
    long n = 0;
    char b[4096];
    std::vector<racs::ControllerFrame> fr;
    for (const double t0 = now_s(); now_s() - t0 < seconds;) {
        cl.poll(0, fr);
        fr.clear();
        pollfd p{fd, POLLIN, 0};
        if (poll(&p, 1, 5) <= 0) continue;
        const ssize_t k = read(fd, b, sizeof b);
        for (ssize_t i = 0; i < k; i++) n += b[i] == '\n';
    }
    return n;
}

// 500 VSYNCs a second; the runner is stopped (SIGSTOP) for 1 s; in the 0.4 s
// after it resumes it delivers 0.4 s of frames (200), not also the 500 it
// missed. Returns false when the runner does not start.
static bool check_no_catch_up()
{
    const char *elf = getenv("RACS_FW_ELF"), *runner = getenv("RACS_FW_PTY");
    FwPty fw;
    std::string err;
    if (!fw_pty_launch(runner, elf, "500", fw, &err, true)) {
        fprintf(stderr, "fw_pty did not start: %s\n", err.c_str());
        return false;
    }
    racs::ControllerLink::Options o;
    o.serial.device = fw.dev;
    o.serial.baud = 115200;
    o.timeout_ms = 300;
    racs::ControllerLink cl(o);
    bool up = false;
    for (int i = 0; i < 20 && !up; i++) up = cl.connect();
    CHECK_MSG(up, "connect: %s", cl.last_error().c_str());
    const long running = count_vsyncs(fw.camera_fd, cl, 0.5);
    CHECK_MSG(running > 0, "no VSYNC in 0.5 s");
    kill(fw.pid, SIGSTOP);
    usleep(1000000);
    kill(fw.pid, SIGCONT);
    const long after = count_vsyncs(fw.camera_fd, cl, 0.4);
    printf("fw_pty at 500 fps: %ld VSYNCs in 0.5 s running, %ld in the 0.4 s after a 1 s stop\n", running, after);
    // 200 at the frame rate (fewer on a starved machine); a catch-up adds the 500 missed
    CHECK_MSG(after < 200 + 150, "%ld VSYNCs in the 0.4 s after a 1 s stop: the runner caught up the stop", after);
    fw_pty_stop(fw);
    return true;
}

int main()
{
    FwPty fw;
    if (!fw_pty_start("100", fw)) return 1;
    pid_t pid = fw.pid;
    FILE *f = fw.out;
    const std::string dev = fw.dev;

    racs::ControllerLink::Options o;
    o.serial.device = dev;
    o.serial.baud = 115200;
    o.limit_lo = 1000;
    o.limit_hi = 64000;
    o.timeout_ms = 300;
    racs::ControllerLink cl(o);
    bool up = false;
    for (int i = 0; i < 20 && !up; i++) up = cl.connect();   // the AVR boots in simulated time
    CHECK_MSG(up, "connect: %s", cl.last_error().c_str());
    std::vector<uint8_t> st;
    CHECK(cl.command(RACS_LINK_STATUS, nullptr, 0, &st) == RACS_OK && st.size() == 17);
    if (st.size() == 17) CHECK(racs_link_get16(&st[13]) == 1000 && racs_link_get16(&st[15]) == 64000);

    // A 200-step scan, one frame per step at 100 frames/s.
    CHECK(cl.scan(2000, 100, 200, 1) == RACS_OK);
    std::vector<racs::ControllerFrame> fr;
    // Wait for 20 frames of which the last has left the start word, up to 10 s
    // (simavr runs slower than real time on a loaded machine; idle: ~0.2 s).
    for (int i = 0; i < 500 && (fr.size() < 20 || fr.back().galvo <= 2000); i++) cl.poll(20, fr);
    CHECK_MSG(fr.size() >= 20, "%zu frames", fr.size());
    for (size_t i = 1; i < fr.size(); i++) {
        CHECK(fr[i].index == fr[i - 1].index + 1);
        const double dt = fr[i].t_s - fr[i - 1].t_s;
        CHECK_MSG(std::abs(dt - 0.01) < 1e-4, "frame interval %.6f s", dt);   // 100 fps, firmware timestamps
    }
    uint16_t word_before = fr.empty() ? 0 : fr.back().galvo;
    CHECK(word_before > 2000);

    // Controller reset mid-scan.
    kill(pid, SIGUSR1);
    const size_t before = fr.size();
    for (int i = 0; i < 1500 && (cl.restores() < 2 || fr.size() < before + 20); i++) cl.poll(20, fr);   // up to 30 s under load
    CHECK_MSG(cl.resets() >= 1 && cl.restores() >= 2, "resets %d restores %d", cl.resets(), cl.restores());
    st.clear();
    CHECK(cl.command(RACS_LINK_STATUS, nullptr, 0, &st) == RACS_OK && st.size() == 17);
    if (st.size() == 17) {
        CHECK_MSG(st[0] & RACS_LINK_ST_SCANNING, "the scan was not resumed");
        CHECK(racs_link_get16(&st[13]) == 1000 && racs_link_get16(&st[15]) == 64000);   // limits restored
    }
    // The resumed scan continues from where it was, not from the start.
    uint16_t w = fr.back().galvo;
    CHECK_MSG(w >= word_before, "galvo word %u after the reset, %u before", w, word_before);
    for (size_t i = before + 1; i < fr.size(); i++) CHECK(fr[i].t_s > fr[i - 1].t_s);
    cl.stop();
    kill(pid, SIGTERM);
    int status = 0;
    waitpid(pid, &status, 0);
    fclose(f);
    if (!check_no_catch_up()) return 1;
    return check_exit("host.fw_pty");
}
