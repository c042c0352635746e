"""racsd with `rig: hardware` scanning through `aravis:` GenICam cameras:
the real firmware under simavr is the scanner controller (fw_pty), and two
GigE Vision cameras on the loopback (gev_vsync_camera: Aravis' simulated
camera answering GVCP, its own GVSP stream), at 127.0.0.2 and 127.0.0.1, are
the NGA and SGA cameras. racsd opens them through its production
camera_aravis ("aravis:ADDRESS?gate=Line2") and pairs their frames with the
controller's FRAME records in the production FramePairer.

How the two meet (docs/racsd.md "GenICam cameras in the simulated cell"):
fw_pty pulses VSYNC at 100 Hz in simulated time and writes a line per edge
(its number, simulated time, latched words, camera gate); the camera that is
acquiring turns each line into an exposure stamped in its own clock (the edge's time + 1000
s) with the gate's level in its chunk data (ChunkLineStatusAll, bit 2), dark
while the gate is low, hw_scene's rendering of the program's k-th frame at the
k-th gated edge (hw_scene's NGA and SGA folders, as test_racsd_hw.py uses
them directly). A camera runs from the moment racsd opens it, before SCAN,
and racsd's open waits for its first frame, so every scan starts with frames
the pairer must skip (gate low): asserted from racsd's log. The placement is
checked against the true scene as in test_racsd_hw.py.

GigE Vision's control port (UDP 3956) is fixed: CTest runs this in a network
namespace of its own (unshare -n) with 127.0.0.2 added to its loopback, one
camera per address.

Flakiness (AMD EPYC, 2 cores shared; docs/reliability.md): 20/20 at load 9-13
(11-29 s a run, every NGA and SGA frame paired); beside two `yes` loops at
load 17-20, 458 s and 674 s a run (simavr at about 1/100 of real time), both
passed, hence the robot client's 300 s wait and CTest's 1200 s. Lost frames
(a GVSP packet lost on the loopback drops its frame: 153-156 of 156 SGA frames
at load 17-23) are tolerated as in test_racsd_hw.py (90 %).
"""
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
from test_racsd import Client  # noqa: E402
from test_racsd_hw import (Firmware, LoggedRacsd, SPEED, fields, finish_cycle,  # noqa: E402
                           frames_ok, render_scene)

GEV = os.environ.get("GEV_VSYNC_CAMERA", "build/tests/host/gev_vsync_camera")
SGA_ADDRESS, NGA_ADDRESS = "127.0.0.1", "127.0.0.2"


@pytest.fixture(scope="module")
def scene(tmp_path_factory):
    return render_scene(tmp_path_factory.mktemp("scene"))


class GevCameras:
    """gev_vsync_camera on feed_fd (fw_pty's VSYNC lines): a camera per {address: frames folder}; its log to LOG."""

    def __init__(self, feed_fd, cameras, log, clock_rate=1.0):
        args = [GEV, str(feed_fd), "--clock-rate", str(clock_rate)] + [f"{a}={d}" for a, d in cameras.items()]
        with open(log, "a") as err:
            self.proc = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=err, text=True, pass_fds=(feed_fd,))
        self.ids = {}
        for _ in cameras:
            line = self.proc.stdout.readline()
            assert line.startswith("CAMERA "), f"gev_vsync_camera did not start: {line!r} (see {log})"
            self.ids[line.split()[1]] = line.split()[2]

    def close(self):
        if self.proc.poll() is None:
            self.proc.terminate()
            self.proc.wait(10)
        self.proc.stdout.close()


@pytest.fixture
def aravis_cell(scene, tmp_path):
    """fw_pty, the GigE cameras on its VSYNC and racsd with `aravis:` NGA and SGA cameras;
    cell(clock_rate=...) starts them, everything is stopped at the end, also on failure."""
    parts = []

    def start(clock_rate=1.0):
        feed_r, feed_w = os.pipe()
        try:
            fw = Firmware(tmp_path / "fw_pty.log", camera_fd=feed_w)
            parts.append(fw)
        finally:
            os.close(feed_w)
        try:
            cams = GevCameras(feed_r, {SGA_ADDRESS: scene["dir"] / "sga", NGA_ADDRESS: scene["dir"] / "nga"},
                              tmp_path / "camera.log", clock_rate)
            parts.append(cams)
        finally:
            os.close(feed_r)
        dev = tmp_path / "hardware.yml"
        dev.write_text(f"%YAML:1.0\n---\nrig: hardware\nserial_device: \"{fw.dev}\"\n"
                       f"nga_camera: \"aravis:{NGA_ADDRESS}?gate=Line2&timeout_ms=20000\"\n"
                       f"sga_camera: \"aravis:{SGA_ADDRESS}?gate=Line2&timeout_ms=20000\"\n")
        r = LoggedRacsd(tmp_path / "racsd.log", tmp_path / "run", scene["dir"] / "racsd.yml", extra=["-c", str(dev)])
        parts.append(r)
        return r

    yield start
    for p in reversed(parts):
        p.close()


SCAN_LOG = re.compile(r"(NGA|SGA) scan: (\d+) camera frames paired, (\d+) without a FRAME record, (\d+) before the index frame")


def slow_client(r):
    """A robot client that waits up to 300 s for a reply: beside two busy loops
    simavr ran at about 1/100 of real time (an 81-frame NGA pass, 0.81 s
    simulated, took 84 s; the SGA 128 s, past the 120 s of LoggedRacsd's
    client). The scans' results are what is asserted."""
    return Client(r.port, timeout=300)


def test_scans_through_aravis_cameras_are_paired_on_their_gate_and_place(scene, aravis_cell):
    r = aravis_cell()
    c = slow_client(r)
    nga = c.job(f"NGA speed={SPEED}")
    assert nga.startswith("DONE NGA") and frames_ok(nga, scene["nga_frames"]), nga
    sga = finish_cycle(c, scene)   # SGA, PACK, and the placement against the true scene
    c.close()
    rc, log = r.term()
    assert rc == 0
    # Each camera ran before SCAN: its gate-low frames were skipped, the pairing
    # started at its first gated frame (a frame off would have shifted the NGA
    # pass by a millimetre, the SGA's sheets by a program step, and the
    # placement with them).
    scans = {m[0]: tuple(map(int, m[1:])) for m in SCAN_LOG.findall(log)}
    assert set(scans) == {"NGA", "SGA"} and len(SCAN_LOG.findall(log)) == 2, log[-3000:]
    for what, done, want in (("NGA", nga, scene["nga_frames"]), ("SGA", sga, scene["sga_frames"])):
        paired, missing, before = scans[what]
        assert paired == int(fields(done)["frames"]), (what, scans, done)
        assert before >= 1, (what, scans)
        assert paired + missing <= want, (what, scans)


def test_an_aravis_camera_off_the_controllers_clock_is_refused(scene, aravis_cell):
    # The camera's clock runs 1.25 times as fast as the controller's: its frames
    # 12.5 ms apart in its own time, 10 ms in the controller's (from 1.5 on, the
    # gap at the scan's start already reads as a lost frame).
    r = aravis_cell(clock_rate=1.25)
    c = slow_client(r)
    done = c.job("SGA")
    assert done.startswith("FAIL SGA reason=pairing") and "off the 100.00 Hz frame grid" in done, done
    assert fields(c.cmd("STATUS"))["sga"] == "0"
    c.close()
