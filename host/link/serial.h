// serial.h - the scanner controller's serial port (POSIX termios, raw 8N1),
// with reconnection: when the device disappears (USB unplug, controller reset
// that re-enumerates) reads and writes fail, the port closes, and every later
// call tries to reopen it at most once per reconnect_ms. After each successful
// (re)open the on_open callback runs so the link layer can restore the
// controller's state (galvo program, frame timing) it needs.
// Bytes only: framing is the libracs link codec's job (racs/link.h).
#pragma once
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <termios.h>
#include <sys/types.h>

namespace racs {

class SerialPort {
public:
    struct Options {
        std::string device;
        int baud = 115200;
        int reconnect_ms = 500;
    };
    explicit SerialPort(Options o);
    ~SerialPort();
    SerialPort(const SerialPort &) = delete;
    SerialPort &operator=(const SerialPort &) = delete;

    // Opens the port when closed and the reconnect pause has passed. True when open.
    bool ensure_open();
    bool is_open() const { return fd_ >= 0; }
    void close_port();
    // Up to n bytes within timeout_ms: >0 bytes read, 0 timeout, -1 the port is
    // (or just went) down. Never throws.
    ssize_t read_some(uint8_t *buf, size_t n, int timeout_ms);
    // All n bytes within timeout_ms, or false (the port is closed on errors).
    bool write_all(const uint8_t *buf, size_t n, int timeout_ms);
    // Runs after every successful open (the first included).
    void set_on_open(std::function<void()> f) { on_open_ = std::move(f); }
    int opens() const { return opens_; }
    const std::string &last_error() const { return err_; }
    // termios speed constant for a baud rate; false when unsupported (inline:
    // the configuration check uses it without the port).
    static bool baud_constant(int baud, unsigned *out)
    {
        static const struct { int b; speed_t s; } t[] = {
            {9600, B9600}, {19200, B19200}, {38400, B38400}, {57600, B57600}, {115200, B115200},
            {230400, B230400}, {460800, B460800}, {500000, B500000}, {1000000, B1000000}, {2000000, B2000000},
        };
        for (const auto &e : t)
            if (e.b == baud) { *out = unsigned(e.s); return true; }
        return false;
    }

private:
    Options o_;
    int fd_ = -1;
    int opens_ = 0;
    double next_try_s_ = 0;
    std::string err_;
    std::function<void()> on_open_;
};

}  // namespace racs
