// frame_pairing.h - which controller FRAME record belongs to which camera
// frame (rig: hardware, docs/racsd.md "Pairing camera frames with FRAME records").
//
// Both cameras run on the scanner controller's VSYNC: the controller numbers
// every VSYNC edge (FRAME.index), timestamps it (0.5 us ticks) and reports
// the galvo word it latched for the exposure. The rule:
//   - the scan's first FRAME record is its index frame: the first with the
//     camera gate flag (the firmware raises the gate with SCAN, atomically with
//     arming the program's first word, so the gated edges are exactly the
//     program's frames); for the SGA it must carry the program's start word.
//     When the record before it (gate low) was seen and is not its predecessor,
//     the index frame was lost on the link and the scan is refused
//     (IndexLostError): anchoring on a later record would shift every frame;
//   - the scan's first camera frame is paired with it. A camera that reports
//     the controller's camera gate (Frame.gate, a line-status input wired to
//     the board's CAMERA_GATE, high from the index frame to the scan's last)
//     may run free before the scan: its frames with the gate low are not the
//     scan's (before_scan), its first frame with the gate high is the index
//     frame's, and a low gate after it ends the scan (after_scan); more than
//     a frame period between its last gate-low frame and that one, and the
//     camera may have lost the index frame itself (IndexLostError). A camera
//     without the gate (-1: files, folders, cameras started by the scan)
//     must deliver the index frame first; every later camera
//     frame gets the sequence number k = round((t_cam - t_cam0) x rate) from
//     its own clock (device timestamp, video position, image-file number) and
//     is paired with the record of index first + k;
//   - a camera frame whose record is missing (a FRAME lost on the link) is
//     dropped and counted; a camera frame that never came (a gap in k) leaves
//     its record unused;
//   - a mismatch is refused (PairingError): a camera timestamp off the frame
//     grid by more than 0.35 frame, or a paired record whose controller time
//     since the index frame differs from the camera's by more than half a
//     frame (the camera is not on this VSYNC, or runs at another rate).
// The SGA caller checks in addition that each record's latched word is the
// program's word for that frame.
#pragma once
#include "link/controller.h"
#include "cell/pipeline.h"

#include <deque>
#include <stdexcept>
#include <string>

namespace racs {

struct PairingError : StageError {
    explicit PairingError(const std::string &text) : StageError("pairing", text) {}
};
// The scan's index frame was lost on the link: no frame can be placed (a loss, not a mismatch).
struct IndexLostError : PairingError {
    explicit IndexLostError(const std::string &text) : PairingError(text) {}
};

struct PairedFrame {
    long seq = 0;           // camera frame number since the scan's first (= records since the index frame)
    ControllerFrame rec{};  // its FRAME record
};

class FramePairer {
public:
    // start_word >= 0: the index frame must carry that galvo word on `channel`.
    FramePairer(double frame_rate, int start_word = -1, int channel = 0);
    void add(const ControllerFrame &r);                 // records in arrival order
    enum Result { paired, missing, need_more, before_scan, after_scan };
    // gate: the camera gate at the frame (Frame.gate). Throws PairingError on a mismatch.
    Result pair(double t_cam, PairedFrame *out, int gate = -1);
    bool started() const { return have_first_; }
    // From the records alone: the program ran its count frames (its last frame's
    // record came gated, or the first gate-low record after it lies beyond it:
    // the last gated records were lost on the link), or the gate fell at a VSYNC
    // inside the program (cut short).
    bool program_complete(long count) const
    {
        const uint64_t last = uint64_t(first_.index) + uint64_t(count) - 1;
        return have_first_ && (last_gated_ >= last || (ungated_after_ && first_ungated_after_ > last));
    }
    bool program_cut(long count) const
    {
        return have_first_ && ungated_after_ && first_ungated_after_ <= uint64_t(first_.index) + uint64_t(count) - 1;
    }
    long missing_count() const { return missing_; }
    long paired_count() const { return paired_; }
    long before_scan_count() const { return before_; }   // camera frames with the gate low before the scan
    uint16_t last_drops() const { return drops_; }   // the controller's count of records it could not send

private:
    double rate_;
    int start_word_, channel_;
    bool have_first_ = false, have_cam0_ = false;
    bool have_ungated_ = false, index_lost_ = false, bad_start_ = false;
    uint32_t last_ungated_ = 0;
    ControllerFrame first_{};
    double cam_t0_ = 0;
    bool have_before_ = false;
    double before_t_ = 0;   // the camera's last gate-low frame before the scan
    uint32_t max_index_ = 0, last_gated_ = 0;
    bool ungated_after_ = false;
    uint32_t first_ungated_after_ = 0;
    std::deque<ControllerFrame> q_;   // records from the index frame on, not yet passed
    long missing_ = 0, paired_ = 0, before_ = 0;
    uint16_t drops_ = 0;
};

}  // namespace racs
