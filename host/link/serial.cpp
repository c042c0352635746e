#include "link/serial.h"

#include "base/log.h"

#include <cerrno>
#include <chrono>
#include <cstring>
#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

namespace racs {

static double mono_s()
{
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

SerialPort::SerialPort(Options o) : o_(std::move(o)) {}
SerialPort::~SerialPort() { close_port(); }

void SerialPort::close_port()
{
    if (fd_ >= 0) {
        ::close(fd_);
        fd_ = -1;
        next_try_s_ = mono_s() + o_.reconnect_ms / 1000.0;
        RLOG_WARN("serial %s closed: %s", o_.device.c_str(), err_.c_str());
    }
}

bool SerialPort::ensure_open()
{
    if (fd_ >= 0) return true;
    if (mono_s() < next_try_s_) return false;
    next_try_s_ = mono_s() + o_.reconnect_ms / 1000.0;
    unsigned sp;
    if (!baud_constant(o_.baud, &sp)) { err_ = "unsupported baud rate " + std::to_string(o_.baud); return false; }
    int fd = ::open(o_.device.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0) { err_ = std::string("open: ") + strerror(errno); return false; }
    termios tio;
    if (tcgetattr(fd, &tio) != 0) {
        err_ = std::string("not a terminal: ") + strerror(errno);
        ::close(fd);
        return false;
    }
    cfmakeraw(&tio);
    tio.c_cflag |= CLOCAL | CREAD;
    tio.c_cflag &= ~(CSTOPB | CRTSCTS);
    tio.c_cc[VMIN] = 0;
    tio.c_cc[VTIME] = 0;
    cfsetispeed(&tio, speed_t(sp));
    cfsetospeed(&tio, speed_t(sp));
    if (tcsetattr(fd, TCSANOW, &tio) != 0) {
        err_ = std::string("tcsetattr: ") + strerror(errno);
        ::close(fd);
        return false;
    }
    tcflush(fd, TCIOFLUSH);
    fd_ = fd;
    opens_++;
    err_.clear();
    RLOG_INFO("serial %s open at %d baud (open #%d)", o_.device.c_str(), o_.baud, opens_);
    if (on_open_) on_open_();
    return fd_ >= 0;
}

ssize_t SerialPort::read_some(uint8_t *buf, size_t n, int timeout_ms)
{
    if (!ensure_open()) return -1;
    pollfd p{fd_, POLLIN, 0};
    int rc = poll(&p, 1, timeout_ms);
    if (rc < 0) return errno == EINTR ? 0 : -1;
    if (rc == 0) return 0;
    if (p.revents & (POLLHUP | POLLERR | POLLNVAL)) {
        err_ = "device hung up";
        close_port();
        return -1;
    }
    ssize_t k = ::read(fd_, buf, n);
    if (k > 0) return k;
    if (k < 0 && (errno == EAGAIN || errno == EINTR)) return 0;
    err_ = k == 0 ? "end of file" : std::string("read: ") + strerror(errno);
    close_port();
    return -1;
}

bool SerialPort::write_all(const uint8_t *buf, size_t n, int timeout_ms)
{
    if (!ensure_open()) return false;
    const double deadline = mono_s() + timeout_ms / 1000.0;
    size_t done = 0;
    while (done < n) {
        ssize_t k = ::write(fd_, buf + done, n - done);
        if (k > 0) { done += size_t(k); continue; }
        if (k < 0 && (errno == EAGAIN || errno == EINTR)) {
            const int left = int((deadline - mono_s()) * 1000);
            if (left <= 0) { err_ = "write timed out"; return false; }
            pollfd p{fd_, POLLOUT, 0};
            poll(&p, 1, left);
            continue;
        }
        err_ = std::string("write: ") + strerror(errno);
        close_port();
        return false;
    }
    return true;
}

}  // namespace racs
