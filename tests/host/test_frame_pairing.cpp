// The pairing rule of rig: hardware (frame_pairing.h): camera frames by their
// own clock against the controller's FRAME records, a dropped camera frame and
// a lost record tolerated, a camera off the VSYNC refused.
#include "link/frame_pairing.h"
#include "host_check.h"

namespace {
racs::ControllerFrame rec(uint32_t index, double t, uint16_t galvo = 100, bool gate = true)
{
    racs::ControllerFrame f{};
    f.index = index;
    f.t_s = t;
    f.galvo = galvo;
    f.gate = gate;
    return f;
}
}  // namespace

int main()
{
    const double P = 0.01;   // 100 Hz
    {
        // Records 50.. with index 53 lost on the link; camera frames 0..9 with frame 6 dropped.
        racs::FramePairer p(100);
        racs::PairedFrame f;
        CHECK(p.pair(7.0, &f) == racs::FramePairer::need_more);   // no record yet
        for (uint32_t i = 50; i < 58; i++)
            if (i != 53) p.add(rec(i, 1000 + (i - 50) * P));
        int paired = 0, missing = 0, more = 0;
        for (int k = 0; k < 10; k++) {
            if (k == 6) continue;
            const double t_cam = 7.0 + k * P + 0.002;   // the camera's own clock, another origin, some jitter
            const racs::FramePairer::Result r = p.pair(t_cam, &f);
            if (r == racs::FramePairer::paired) {
                paired++;
                CHECK_MSG(f.rec.index == uint32_t(50 + k) && f.seq == k, "camera frame %d paired with record %u", k, f.rec.index);
            } else if (r == racs::FramePairer::missing) {
                missing++;
                CHECK(k == 3);
            } else {
                more++;
                CHECK(k >= 8);   // records 58.. have not come yet
            }
        }
        CHECK(paired == 6 && missing == 1 && more == 2 && p.missing_count() == 1);
    }
    {
        // The SGA's index frame is the first record with the program's start word.
        racs::FramePairer p(100, 500);
        p.add(rec(10, 1.00, 499, false));   // parked off the start word before the scan
        p.add(rec(11, 1.01, 500));
        p.add(rec(12, 1.02, 510));
        racs::PairedFrame f;
        CHECK(p.pair(0.0, &f) == racs::FramePairer::paired && f.rec.index == 11 && f.rec.galvo == 500);
        CHECK(p.pair(0.01, &f) == racs::FramePairer::paired && f.rec.index == 12);
    }
    {
        // A camera at 50 Hz against a 100 Hz VSYNC: at its second frame the clocks are
        // one 100 Hz frame apart (the limit, half a 50 Hz frame), at its third refused.
        racs::FramePairer p(50);
        for (uint32_t i = 0; i < 20; i++) p.add(rec(i, i * P));
        racs::PairedFrame f;
        CHECK(p.pair(0.0, &f) == racs::FramePairer::paired);
        CHECK_THROWS(p.pair(0.04, &f));
    }
    {
        // A camera timestamp between two frames of the grid is refused.
        racs::FramePairer p(100);
        for (uint32_t i = 0; i < 20; i++) p.add(rec(i, i * P));
        racs::PairedFrame f;
        CHECK(p.pair(0.0, &f) == racs::FramePairer::paired);
        CHECK_THROWS(p.pair(0.015, &f));
        bool threw_pairing = false;
        try { p.pair(0.045, &f); } catch (const racs::PairingError &e) { threw_pairing = e.reason == "pairing"; }
        CHECK(threw_pairing);
    }
    {
        // A free-running camera opened before the scan, on the controller's camera
        // gate: its frames with the gate low are not the scan's, the first with it
        // high is the index frame, a low gate after that ends the scan. The
        // controller's records before the index frame (gate low) are not used,
        // even those that arrive after SCAN was acknowledged.
        racs::FramePairer p(100);
        for (uint32_t i = 20; i < 25; i++) p.add(rec(i, 2.0 + (i - 20) * P, 100, false));
        racs::PairedFrame f;
        for (int k = 0; k < 5; k++) CHECK(p.pair(5.0 + k * P, &f, 0) == racs::FramePairer::before_scan);
        CHECK(p.before_scan_count() == 5 && !p.started());
        CHECK(p.pair(5.05, &f, 1) == racs::FramePairer::need_more);   // the index record has not come yet
        for (uint32_t i = 25; i < 29; i++) p.add(rec(i, 2.0 + (i - 20) * P, 100, true));
        p.add(rec(29, 2.09, 100, false));
        CHECK(p.pair(5.05, &f, 1) == racs::FramePairer::paired && f.seq == 0 && f.rec.index == 25);
        CHECK(p.pair(5.06, &f, 1) == racs::FramePairer::paired && f.seq == 1 && f.rec.index == 26);
        CHECK(p.pair(5.08, &f, 1) == racs::FramePairer::paired && f.seq == 3 && f.rec.index == 28);   // frame 2 dropped by the camera
        CHECK(p.pair(5.09, &f, 0) == racs::FramePairer::after_scan);
        CHECK(p.paired_count() == 3 && p.missing_count() == 0);
    }
    {
        // A camera with the gate that lost the frame at the scan's start: its last
        // gate-low frame and its first gated one are two periods apart, and the
        // lost one may have been the index frame (pairing the next one with the
        // index record would shift every frame by one): refused as a loss.
        racs::FramePairer p(100);
        p.add(rec(20, 2.00, 100, false));
        for (uint32_t i = 21; i < 25; i++) p.add(rec(i, 2.0 + (i - 20) * P));
        racs::PairedFrame f;
        CHECK(p.pair(5.00, &f, 0) == racs::FramePairer::before_scan);
        bool lost = false;
        try { p.pair(5.02, &f, 1); } catch (const racs::IndexLostError &e) { lost = std::string(e.what()).find("lost a frame") != std::string::npos; }
        CHECK(lost);
        // one period apart: nothing was lost, the gated frame is the index frame
        racs::FramePairer q(100);
        q.add(rec(20, 2.00, 100, false));
        for (uint32_t i = 21; i < 25; i++) q.add(rec(i, 2.0 + (i - 20) * P));
        CHECK(q.pair(5.00, &f, 0) == racs::FramePairer::before_scan);
        CHECK(q.pair(5.01, &f, 1) == racs::FramePairer::paired && f.seq == 0 && f.rec.index == 21);
    }
    {
        // Without the gate the first camera frame is the index frame: a camera
        // opened early would be paired off by the frames it delivered before it.
        racs::FramePairer p(100);
        p.add(rec(7, 0.07, 100, false));   // before the scan: not its index frame
        p.add(rec(8, 0.08));
        racs::PairedFrame f;
        CHECK(p.pair(1.0, &f) == racs::FramePairer::paired && f.rec.index == 8);
    }
    {
        // The index frame's record lost on the link: anchoring on the next one would
        // shift every frame, so the scan is refused, as a loss.
        racs::FramePairer p(100);
        p.add(rec(40, 0.40, 100, false));
        p.add(rec(42, 0.42));   // 41, the index frame, never came
        racs::PairedFrame f;
        bool lost = false;
        try { p.pair(3.0, &f, 1); } catch (const racs::IndexLostError &) { lost = true; }
        CHECK(lost);
        // an SGA whose first gated record has another word than the program's start is refused
        racs::FramePairer q(100, 500);
        q.add(rec(7, 0.07, 499, false));
        q.add(rec(8, 0.08, 480));
        CHECK_THROWS(q.pair(3.0, &f, 1));
    }
    {
        // A scanner on galvo channel B: its start word is checked on channel B's latch.
        racs::FramePairer p(100, 500, 1);
        racs::ControllerFrame before = rec(3, 0.03, 500, false), first = rec(4, 0.04, 500);
        before.galvo_b = 499;
        first.galvo_b = 500;
        first.galvo = 32768;   // channel A holds its word
        p.add(before);
        p.add(first);
        racs::PairedFrame f;
        CHECK(p.pair(1.0, &f, 1) == racs::FramePairer::paired && f.rec.index == 4 && f.rec.word(1) == 500);
        racs::FramePairer q(100, 500, 1);
        racs::ControllerFrame wrong = rec(4, 0.04, 500);   // the start word on channel A only
        wrong.galvo_b = 32768;
        q.add(before);
        q.add(wrong);
        CHECK_THROWS(q.pair(1.0, &f, 1));
    }
    {
        // A 10-frame program from record 10: the gate falls at 15 (cut short), or
        // after 19 (complete), or the last gated records are lost on the link and
        // the first gate-low one is 21 (complete: the gate fell after the program).
        racs::FramePairer cut(100), whole(100), lost(100);
        for (uint32_t i = 10; i < 15; i++) cut.add(rec(i, i * P)), whole.add(rec(i, i * P)), lost.add(rec(i, i * P));
        CHECK(!cut.program_complete(10) && !cut.program_cut(10));   // still running: neither yet
        cut.add(rec(15, 0.15, 100, false));
        CHECK(cut.program_cut(10) && !cut.program_complete(10));
        CHECK(cut.program_complete(5) && !cut.program_cut(5));      // a 5-frame program ended on time
        for (uint32_t i = 15; i < 20; i++) whole.add(rec(i, i * P));
        CHECK(whole.program_complete(10) && !whole.program_cut(10));
        lost.add(rec(21, 0.21, 100, false));
        CHECK(lost.program_complete(10) && !lost.program_cut(10));
        lost.add(rec(3, 0.03, 100, false));                          // a reset's records restart low: ignored
        CHECK(lost.program_complete(10) && !lost.program_cut(10));
    }
    CHECK_THROWS(racs::FramePairer(0));
    return check_exit("host.frame_pairing");
}
