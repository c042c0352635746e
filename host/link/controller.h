// controller.h - the scanner controller (firmware/) seen from racsd: the
// libracs link codec (racs/link.h) over the termios transport (serial.h).
//
// Commands are sent with a sequence number and retried on timeout or NAK
// (the firmware acknowledges a repeat without running it twice). FRAME
// events (index, 0.5 us timestamp, latched galvo word) are collected and
// their 32-bit timestamps extended to seconds. The link restores what the
// controller forgets (soft limits, the laser, the scan in progress) whenever
// the port reopens after an unplug, and whenever it notices a controller
// reset: the frame index going backwards, a WATCHDOG fault, or a STATUS that
// says "not scanning" in the middle of a scan.
#pragma once
#include "link/serial.h"

#include <racs/link.h>

#include <cstdint>
#include <string>
#include <vector>

namespace racs {

struct ControllerFrame {
    uint32_t index;
    double t_s;          // controller clock, extended over 32-bit wraps
    uint16_t galvo;      // the word latched on galvo channel A for this exposure
    uint16_t drops;
    bool gate;           // the camera gate was high at this VSYNC: a frame of the scan program
    uint16_t galvo_b;    // the word latched on galvo channel B
    uint16_t word(int channel) const { return channel ? galvo_b : galvo; }
};

class ControllerLink {
public:
    struct Options {
        SerialPort::Options serial;
        uint16_t limit_lo = 0, limit_hi = 65535;
        int timeout_ms = 200;
        int retries = 3;
    };
    explicit ControllerLink(Options o);
    ControllerLink(const ControllerLink &) = delete;
    ControllerLink &operator=(const ControllerLink &) = delete;

    // HELLO and the state restore; false (with last_error) when no controller answers.
    bool connect();
    // Sends a command and waits for its reply (ACK, or the typed reply). Returns the
    // ACK status (RACS_OK or a negative code from the controller), or RACS_EIO when
    // no reply came after the retries. reply receives the reply payload.
    int command(int type, const uint8_t *payload, size_t len, std::vector<uint8_t> *reply = nullptr);
    // The galvo channel (0 A, 1 B) SET_POSITION and SCAN drive from now on.
    int select(int channel);
    int scan(uint16_t start, int16_t step, uint16_t count, uint16_t frames_per_step);
    int stop();
    int laser(bool on);
    // Reads events for up to timeout_ms; appends frames. Detects resets (see above).
    void poll(int timeout_ms, std::vector<ControllerFrame> &frames);
    // Asks STATUS; a controller that forgot a scan in progress has been reset.
    bool check_alive();
    int resets() const { return resets_; }
    int restores() const { return restores_; }
    int retries() const { return retries_; }          // commands sent again (NAK or no reply in time)
    int corrupt_frames() const { return corrupt_; }   // frames the decoder refused (CRC, format)
    int laser_faults() const { return laser_faults_; }   // faults that cut the laser and stopped a scan (interlock, host silence)
    const std::string &last_error() const { return err_; }
    SerialPort &port() { return port_; }

private:
    bool send(int type, uint8_t seq, const uint8_t *p, size_t len);
    bool read_frame(int timeout_ms, int *type, int *seq, std::vector<uint8_t> *payload);
    void on_event(int type, const std::vector<uint8_t> &p, std::vector<ControllerFrame> *frames);
    void restore();

    Options o_;
    SerialPort port_;
    racs_link_decoder dec_;
    uint8_t seq_ = 0;
    std::string err_;
    int resets_ = 0, restores_ = 0, retries_ = 0, corrupt_ = 0, laser_faults_ = 0;
    bool restoring_ = false, need_restore_ = false;
    // what the controller must be told again after a reset
    bool laser_on_ = false, scanning_ = false;
    uint16_t scan_start_ = 0, scan_count_ = 0, scan_fps_ = 1;
    int channel_ = 0, scan_channel_ = 0;
    int16_t scan_step_ = 0;
    uint32_t scan_frames_seen_ = 0;
    // timestamp extension
    bool have_last_ = false, reopened_ = false;
    uint32_t last_index_ = 0, last_ticks_ = 0;
    uint64_t tick_base_ = 0;
    std::vector<ControllerFrame> pending_;   // frames read while waiting for a reply
};

}  // namespace racs
