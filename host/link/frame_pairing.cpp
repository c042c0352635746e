#include "link/frame_pairing.h"

#include <cmath>
#include <cstdio>

namespace racs {

FramePairer::FramePairer(double rate, int start_word, int channel) : rate_(rate), start_word_(start_word), channel_(channel)
{
    if (!(rate > 0)) throw std::invalid_argument("frame rate must be positive");
}

void FramePairer::add(const ControllerFrame &r)
{
    drops_ = r.drops;
    if (!have_first_) {
        if (!r.gate) {   // a VSYNC before the scan program (camera gate low)
            have_ungated_ = true;
            last_ungated_ = r.index;
            return;
        }
        if (have_ungated_ && r.index != last_ungated_ + 1) index_lost_ = true;
        if (start_word_ >= 0 && r.word(channel_) != start_word_) bad_start_ = true;
        have_first_ = true;
        first_ = r;
        max_index_ = last_gated_ = r.index;
        q_.push_back(r);
        return;
    }
    if (r.index <= max_index_) return;   // duplicate or older: not part of this scan
    max_index_ = r.index;
    if (r.gate && !ungated_after_) last_gated_ = r.index;
    if (!r.gate && !ungated_after_) ungated_after_ = true, first_ungated_after_ = r.index;
    q_.push_back(r);
}

FramePairer::Result FramePairer::pair(double t_cam, PairedFrame *out, int gate)
{
    if (gate == 0) {
        if (have_cam0_) return after_scan;
        before_++;
        have_before_ = true;
        before_t_ = t_cam;
        return before_scan;
    }
    if (!have_first_) return need_more;
    char msg[256];
    if (index_lost_) {
        snprintf(msg, sizeof msg, "the scan's index frame was lost on the link (the first gated FRAME is %u, the last before "
                 "the scan %u): no frame can be placed", first_.index, last_ungated_);
        throw IndexLostError(msg);
    }
    if (bad_start_) {
        snprintf(msg, sizeof msg, "the scan's index frame (FRAME %u) carries galvo word %u, not the program's start word %d",
                 first_.index, first_.word(channel_), start_word_);
        throw PairingError(msg);
    }
    if (!have_cam0_) {
        // A camera with the gate: its last gate-low frame is the one before the
        // index frame. More than a frame between them, and the frame lost could
        // be the index frame (its gate unknown): anchoring on this one could
        // shift every frame.
        if (gate == 1 && have_before_ && (t_cam - before_t_) * rate_ > 1.5) {
            snprintf(msg, sizeof msg, "the camera lost a frame at the scan's start (%.2f frames between its last frame before "
                     "the scan and its first gated one): the index frame cannot be told, no frame can be placed",
                     (t_cam - before_t_) * rate_);
            throw IndexLostError(msg);
        }
        have_cam0_ = true, cam_t0_ = t_cam;
    }
    const double k_real = (t_cam - cam_t0_) * rate_;
    const long k = std::lround(k_real);
    if (k < 0 || std::fabs(k_real - double(k)) > 0.35) {
        snprintf(msg, sizeof msg, "camera frame at %.4f s is off the %.2f Hz frame grid of the scan (%.2f frames after its first)",
                 t_cam, rate_, k_real);
        throw PairingError(msg);
    }
    const uint64_t want = uint64_t(first_.index) + uint64_t(k);
    if (want > max_index_) return need_more;
    while (!q_.empty() && q_.front().index < want) q_.pop_front();
    if (q_.empty() || q_.front().index != want) {
        missing_++;   // its FRAME record was lost: the frame cannot be placed
        return missing;
    }
    const ControllerFrame &r = q_.front();
    const double dt_ctrl = r.t_s - first_.t_s, dt_cam = t_cam - cam_t0_;
    if (std::fabs(dt_ctrl - dt_cam) > 0.5 / rate_) {
        snprintf(msg, sizeof msg,
                 "camera frame %ld (%.4f s after the scan's first) and controller FRAME %u (%.4f s after the index frame) "
                 "disagree: the camera is not on the controller's VSYNC at %.2f Hz",
                 k, dt_cam, r.index, dt_ctrl, rate_);
        throw PairingError(msg);
    }
    out->seq = k;
    out->rec = r;
    paired_++;
    return paired;
}

}  // namespace racs
