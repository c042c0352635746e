// fw_pty_launch.h - start the real firmware under simavr with its UART on a
// pty (tests/host/fw_pty.c, RACS_FW_PTY) for the host tests that talk to it.
#pragma once

#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <unistd.h>

struct FwPty {
    pid_t pid = -1;     // the runner; SIGUSR1 resets the simulated MCU, SIGTERM stops it
    FILE *out = nullptr; // its stdout (close after waiting for it)
    std::string dev;    // the pty the firmware's UART is on
};

// Runs RACS_FW_PTY on RACS_FW_ELF with VSYNC at `fps`. Returns false with a
// message on stderr when either is unset or the runner prints no "PTY ".
inline bool fw_pty_start(const char *fps, FwPty &fw)
{
    const char *elf = getenv("RACS_FW_ELF"), *runner = getenv("RACS_FW_PTY");
    if (!elf || !runner) {
        fprintf(stderr, "RACS_FW_ELF and RACS_FW_PTY must name the firmware image and the fw_pty runner\n");
        return false;
    }
    int out[2];
    if (pipe(out) != 0) return false;
    pid_t pid = fork();
    if (pid == 0) {
        dup2(out[1], 1);
        close(out[0]);
        execl(runner, runner, elf, fps, (char *)nullptr);
        _exit(127);
    }
    close(out[1]);
    FILE *f = fdopen(out[0], "r");
    char line[256] = "";
    bool got = false;   // simavr prints its own lines first
    while (!got && fgets(line, sizeof line, f)) got = strncmp(line, "PTY ", 4) == 0;
    if (!got) {
        fprintf(stderr, "fw_pty did not start: '%s'\n", line);
        kill(pid, SIGKILL);
        fclose(f);
        return false;
    }
    fw.pid = pid;
    fw.out = f;
    fw.dev = line + 4;
    while (!fw.dev.empty() && (fw.dev.back() == '\n' || fw.dev.back() == '\r')) fw.dev.pop_back();
    return true;
}
