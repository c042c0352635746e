// fw_pty_launch.h - start the real firmware under simavr with its UART on a
// pty (fw_pty.c beside this file) for racs-simcell and the host tests that talk to
// it: one launcher for all of them.
//
// The child asks the kernel for SIGTERM when its parent dies
// (prctl(PR_SET_PDEATHSIG)), so a racs-simcell or a test killed with SIGKILL
// does not leave a simulator running. The signal follows the *thread* that
// forked: call fw_pty_launch from a thread that lives as long as the runner
// should (racs-simcell and the tests call it from main()).
#pragma once

#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

struct FwPty {
    pid_t pid = -1;     // the runner; SIGUSR1 resets the simulated MCU, SIGTERM stops it
    FILE *out = nullptr; // its stdout (close after waiting for it)
    std::string dev;    // the pty the firmware's UART is on
    int camera_fd = -1; // with camera_feed: the read end of the runner's per-VSYNC camera lines (fw_pty.c)
};

// Runs `runner elf fps` (with camera_feed: `runner elf fps FD`, a pipe whose
// read end is fw.camera_fd). Returns false with a reason in *err (when given)
// if the runner cannot be started or prints no "PTY " line; the child is then
// killed and reaped.
inline bool fw_pty_launch(const char *runner, const char *elf, const char *fps, FwPty &fw, std::string *err = nullptr,
                          bool camera_feed = false)
{
    int out[2], cam[2] = {-1, -1};
    if (pipe(out) != 0 || (camera_feed && pipe(cam) != 0)) {
        if (err) *err = std::string("pipe: ") + strerror(errno);
        return false;
    }
    const pid_t parent = getpid();
    pid_t pid = fork();
    if (pid < 0) {
        if (err) *err = std::string("fork: ") + strerror(errno);
        close(out[0]);
        close(out[1]);
        return false;
    }
    if (pid == 0) {
        // Dies with its parent; if the parent is already gone, do not start at all.
        if (prctl(PR_SET_PDEATHSIG, SIGTERM) != 0 || getppid() != parent) _exit(126);
        dup2(out[1], 1);
        close(out[0]);
        close(out[1]);
        if (camera_feed) {
            close(cam[0]);
            const std::string fd = std::to_string(cam[1]);
            execl(runner, runner, elf, fps, fd.c_str(), (char *)nullptr);
        } else {
            execl(runner, runner, elf, fps, (char *)nullptr);
        }
        _exit(127);
    }
    close(out[1]);
    if (camera_feed) close(cam[1]);
    FILE *f = fdopen(out[0], "r");
    char line[256] = "";
    bool got = false;   // simavr prints its own lines first
    while (!got && fgets(line, sizeof line, f)) got = strncmp(line, "PTY ", 4) == 0;
    if (!got) {
        if (err) *err = std::string("the firmware runner ") + runner + " did not start: '" + line + "'";
        kill(pid, SIGKILL);
        waitpid(pid, nullptr, 0);
        fclose(f);
        if (camera_feed) close(cam[0]);
        return false;
    }
    fw.pid = pid;
    fw.camera_fd = camera_feed ? cam[0] : -1;
    fw.out = f;
    fw.dev = line + 4;
    while (!fw.dev.empty() && (fw.dev.back() == '\n' || fw.dev.back() == '\r')) fw.dev.pop_back();
    return true;
}

// Stops the runner (SIGTERM), reaps it and closes its stdout. No-op when not running.
inline void fw_pty_stop(FwPty &fw)
{
    if (fw.pid > 0) {
        kill(fw.pid, SIGTERM);
        waitpid(fw.pid, nullptr, 0);
        fw.pid = -1;
    }
    if (fw.out) {
        fclose(fw.out);
        fw.out = nullptr;
    }
    if (fw.camera_fd >= 0) {
        close(fw.camera_fd);
        fw.camera_fd = -1;
    }
}

// The tests' form: RACS_FW_PTY on RACS_FW_ELF with VSYNC at `fps`; false with a
// message on stderr when either is unset or the runner does not start.
inline bool fw_pty_start(const char *fps, FwPty &fw)
{
    const char *elf = getenv("RACS_FW_ELF"), *runner = getenv("RACS_FW_PTY");
    if (!elf || !runner) {
        fprintf(stderr, "RACS_FW_ELF and RACS_FW_PTY must name the firmware image and the fw_pty runner\n");
        return false;
    }
    std::string err;
    if (!fw_pty_launch(runner, elf, fps, fw, &err)) {
        fprintf(stderr, "fw_pty did not start: %s\n", err.c_str());
        return false;
    }
    return true;
}
