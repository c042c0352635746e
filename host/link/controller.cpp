#include "link/controller.h"

#include "base/log.h"

#include <algorithm>
#include <chrono>
#include <thread>

namespace racs {

static double mono_ms()
{
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

ControllerLink::ControllerLink(Options o) : o_(o), port_(o.serial)
{
    racs_link_decoder_init(&dec_);
    port_.set_on_open([this]() {
        racs_link_decoder_init(&dec_);
        need_restore_ = true;   // a fresh port: the controller may have been reset or swapped
        reopened_ = have_last_; // its counters may restart: rebase, but it is not another reset
    });
}

bool ControllerLink::send(int type, uint8_t seq, const uint8_t *p, size_t len)
{
    uint8_t buf[RACS_LINK_MAX_FRAME];
    size_t n = 0;
    if (racs_link_encode(type, seq, p, len, buf, sizeof buf, &n) != RACS_OK) {
        err_ = "cannot encode command";
        return false;
    }
    if (!port_.write_all(buf, n, o_.timeout_ms)) {
        err_ = "serial write: " + port_.last_error();
        return false;
    }
    return true;
}

bool ControllerLink::read_frame(int timeout_ms, int *type, int *seq, std::vector<uint8_t> *payload)
{
    const double deadline = mono_ms() + timeout_ms;
    uint8_t b[64];
    for (;;) {
        const int left = int(deadline - mono_ms());
        if (left < 0) return false;
        ssize_t n = port_.read_some(b, 1, left);   // byte by byte: never read past a frame
        if (n < 0) {
            err_ = "serial: " + port_.last_error();
            // Unplugged: keep trying to reopen until the deadline (the port
            // rate-limits the attempts); a reopen ends the wait so the caller
            // can restore the controller's state.
            if (port_.is_open()) return false;
            std::this_thread::sleep_for(std::chrono::milliseconds(std::min(left, 5)));
            if (port_.ensure_open()) return false;
            continue;
        }
        if (n == 0) continue;
        int rc = racs_link_decoder_push(&dec_, b[0]);
        if (rc == RACS_OK) {
            *type = racs_link_decoder_type(&dec_);
            *seq = racs_link_decoder_seq(&dec_);
            const uint8_t *p = racs_link_decoder_payload(&dec_);
            payload->assign(p, p + racs_link_decoder_len(&dec_));
            return true;
        }
        if (rc == RACS_ECRC || rc == RACS_EFORMAT) corrupt_++;
        if (rc == RACS_ECRC || rc == RACS_EFORMAT) RLOG_DEBUG("controller link: dropped a corrupt frame (%s)", racs_status_name(rc));
    }
}

void ControllerLink::on_event(int type, const std::vector<uint8_t> &p, std::vector<ControllerFrame> *frames)
{
    if (type == RACS_LINK_FRAME && p.size() >= 15) {
        ControllerFrame f;
        f.index = racs_link_get32(&p[0]);
        const uint32_t ticks = racs_link_get32(&p[4]);
        f.galvo = racs_link_get16(&p[8]);
        f.drops = racs_link_get16(&p[10]);
        f.gate = (p[12] & RACS_LINK_FRAME_GATE) != 0;
        f.galvo_b = racs_link_get16(&p[13]);
        if (reopened_) {
            reopened_ = false;
            if (f.index < last_index_ || ticks < last_ticks_) tick_base_ += uint64_t(last_ticks_) + 1;
        } else if (have_last_ && f.index < last_index_) {
            // The frame counter went back: the controller was reset.
            resets_++;
            RLOG_WARN("controller reset detected (frame %u after %u)", f.index, last_index_);
            tick_base_ += uint64_t(last_ticks_) + 1;
            need_restore_ = true;
        } else if (have_last_ && ticks < last_ticks_) {
            tick_base_ += uint64_t(1) << 32;   // 32-bit timestamp wrap (every 2147 s)
        }
        have_last_ = true;
        last_index_ = f.index;
        last_ticks_ = ticks;
        f.t_s = double(tick_base_ + ticks) * 0.5e-6;
        // A scan frame counts toward the resume point only while the controller
        // still runs the program: frames after a detected reset, and those read
        // while restoring, come from a controller that forgot the scan, however
        // many a slow host reads before the program is resumed.
        if (scanning_ && !need_restore_ && !restoring_) scan_frames_seen_++;
        if (frames) frames->push_back(f);
        else pending_.push_back(f);
    } else if (type == RACS_LINK_FAULT && !p.empty()) {
        RLOG_WARN("controller fault %d (detail %u)", p[0], p.size() >= 3 ? racs_link_get16(&p[1]) : 0);
        if (p[0] == RACS_LINK_FAULT_WATCHDOG) { resets_++; need_restore_ = true; }
        if (p[0] == RACS_LINK_FAULT_INTERLOCK || p[0] == RACS_LINK_FAULT_HOST_TIMEOUT) laser_faults_++;
    } else if (type == RACS_LINK_SCAN_DONE) {
        scanning_ = false;
    }
}

int ControllerLink::command(int type, const uint8_t *payload, size_t len, std::vector<uint8_t> *reply)
{
    bool nak = false;
    if (need_restore_ && !restoring_ && port_.is_open()) restore();
    for (int attempt = 0; attempt <= o_.retries; attempt++) {
        const uint8_t seq = seq_;
        if (attempt > 0) {   // counted and logged: the fault tests and the operator see every retry
            retries_++;
            RLOG_WARN("controller link: retry %d of command %d (seq %u): %s", attempt, type, seq,
                      nak ? "NAK (corrupted on the way)" : "no reply in time");
        }
        nak = false;
        if (!send(type, seq, payload, len)) {
            // Unplugged: wait for the port to come back within this attempt's
            // time (the port rate-limits the reopens), as read_frame does; a
            // command sent just after a hang-up would otherwise spend all its
            // attempts before the first reopen is due.
            const double until = mono_ms() + o_.timeout_ms;
            while (!port_.is_open() && !port_.ensure_open() && mono_ms() < until)
                std::this_thread::sleep_for(std::chrono::milliseconds(5));
            if (!port_.is_open()) continue;
            if (need_restore_ && !restoring_) restore();
            continue;
        }
        const double deadline = mono_ms() + o_.timeout_ms;
        int t, s;
        std::vector<uint8_t> p;
        while (read_frame(int(deadline - mono_ms()), &t, &s, &p)) {
            if (t == RACS_LINK_FRAME || t == RACS_LINK_FAULT || t == RACS_LINK_SCAN_DONE || t == RACS_LINK_LINE) {
                on_event(t, p, nullptr);
                continue;
            }
            if (s != seq) continue;   // a late reply to an earlier attempt
            if (t == RACS_LINK_NAK) { nak = true; break; }   // corrupted on the way: send again
            seq_++;
            if (reply) *reply = p;
            if (t == RACS_LINK_ACK && p.size() >= 2) return int(int8_t(p[1]));
            return RACS_OK;
        }
    }
    seq_++;
    if (err_.empty()) err_ = "no reply from the controller";
    return RACS_EIO;
}

bool ControllerLink::connect()
{
    if (!port_.ensure_open()) {
        err_ = "serial: " + port_.last_error();
        return false;
    }
    restore();
    return need_restore_ == false;
}

void ControllerLink::restore()
{
    restoring_ = true;
    need_restore_ = false;
    std::vector<uint8_t> r;
    bool ok = command(RACS_LINK_HELLO, nullptr, 0, &r) == RACS_OK && r.size() >= 1 && r[0] == RACS_LINK_PROTOCOL_VERSION;
    if (ok) {
        uint8_t p[4];
        racs_link_put16(p, o_.limit_lo);
        racs_link_put16(p + 2, o_.limit_hi);
        ok = command(RACS_LINK_LIMITS, p, 4) == RACS_OK;
    }
    if (ok && laser_on_) {
        uint8_t on = 1;
        ok = command(RACS_LINK_LASER, &on, 1) == RACS_OK;
    }
    if (ok && scanning_) {
        // Resume the scan program where the lost controller left it, on its channel.
        const uint32_t done_steps = scan_frames_seen_ / scan_fps_;
        const uint8_t ch = uint8_t(scan_channel_);
        if (done_steps < scan_count_ && (ok = command(RACS_LINK_SELECT, &ch, 1) == RACS_OK)) {
            uint8_t p[8];
            racs_link_put16(p, uint16_t(scan_start_ + int32_t(scan_step_) * int32_t(done_steps)));
            racs_link_put16(p + 2, uint16_t(scan_step_));
            racs_link_put16(p + 4, uint16_t(scan_count_ - done_steps));
            racs_link_put16(p + 6, scan_fps_);
            ok = command(RACS_LINK_SCAN, p, 8) == RACS_OK;
            // The resumed program restarts at a whole step: frames of a step
            // cut short are seen again.
            if (ok) scan_frames_seen_ = done_steps * scan_fps_;
        }
    }
    if (!ok) {
        need_restore_ = true;
        if (err_.empty()) err_ = "the controller did not accept the restore";
    } else {
        restores_++;
        RLOG_INFO("controller state restored (restore #%d)", restores_);
    }
    restoring_ = false;
}

int ControllerLink::select(int channel)
{
    const uint8_t ch = uint8_t(channel);
    const int rc = command(RACS_LINK_SELECT, &ch, 1);
    if (rc == RACS_OK) channel_ = channel;
    return rc;
}

int ControllerLink::scan(uint16_t start, int16_t step, uint16_t count, uint16_t fps)
{
    uint8_t p[8];
    racs_link_put16(p, start);
    racs_link_put16(p + 2, uint16_t(step));
    racs_link_put16(p + 4, count);
    racs_link_put16(p + 6, fps);
    int rc = command(RACS_LINK_SCAN, p, 8);
    if (rc == RACS_OK) {
        scanning_ = true;
        scan_start_ = start, scan_step_ = step, scan_count_ = count, scan_fps_ = fps ? fps : 1;
        scan_channel_ = channel_;
        scan_frames_seen_ = 0;
    }
    return rc;
}

int ControllerLink::stop()
{
    int rc = command(RACS_LINK_STOP, nullptr, 0);
    if (rc == RACS_OK) scanning_ = false;
    return rc;
}

int ControllerLink::laser(bool on)
{
    uint8_t v = on ? 1 : 0;
    int rc = command(RACS_LINK_LASER, &v, 1);
    if (rc == RACS_OK) laser_on_ = on;
    return rc;
}

void ControllerLink::poll(int timeout_ms, std::vector<ControllerFrame> &frames)
{
    frames.insert(frames.end(), pending_.begin(), pending_.end());
    pending_.clear();
    if (need_restore_ && port_.is_open()) restore();
    const double deadline = mono_ms() + timeout_ms;
    int t, s;
    std::vector<uint8_t> p;
    while (read_frame(int(deadline - mono_ms()), &t, &s, &p)) on_event(t, p, &frames);
    if (!port_.is_open()) port_.ensure_open();
    if (need_restore_ && port_.is_open()) restore();
    frames.insert(frames.end(), pending_.begin(), pending_.end());
    pending_.clear();
}

bool ControllerLink::check_alive()
{
    std::vector<uint8_t> r;
    if (command(RACS_LINK_STATUS, nullptr, 0, &r) != RACS_OK || r.size() < 17) return false;
    if (scanning_ && !(r[0] & RACS_LINK_ST_SCANNING)) {
        const uint32_t done_steps = scan_frames_seen_ / scan_fps_;
        if (done_steps < scan_count_) {   // it forgot the scan: it was reset
            resets_++;
            RLOG_WARN("controller reset detected (scan forgotten after %u frames)", scan_frames_seen_);
            restore();
        }
    }
    return true;
}

}  // namespace racs
