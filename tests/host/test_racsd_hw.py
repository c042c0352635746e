"""racsd with `rig: hardware`, without hardware: the real firmware under simavr
on a pty is the scanner controller (host/rigs/simulated/fw_pty.c), image folders
rendered by hw_scene (host/rigs/simulated/render.h) are the NGA and SGA cameras. The
real racsd binary is driven over TCP like a robot controller.

The scene (hw_scene.cpp): a 12" crucible whose floor is covered 40 mm high
except for one pocket at the wall; the nugget is a 30 x 20 x 20 mm box held
8 mm off its centre. nga_to_robot and sga_to_robot turn by -20 and +30 degrees
about the vertical and shift by hundreds of mm, so a placement is right only
if racsd goes through both transforms.

Ground truth: `hw_scene check` lowers the box, as it was held, at racsd's
placement (taken back to the SGA frame through the inverse of sga_to_robot)
onto the true surface. Tolerances:
  - the whole footprint lies on the pocket floor (true ground under it <= 1 mm,
    the slabs being 40 mm high): the pose is in the one place it fits;
  - the commanded TCP height is within 2 mm of where the box comes to rest on
    the true surface: 2 mm is the packer's stability parameter dh and contact
    tolerance, and the map's cell; the scan noise (SGA ~0.13 mm median,
    NGA ~0.3 mm, docs/demo.md) and the packer's max over ~150 footprint
    cells stay well inside it.

Flakiness (AMD EPYC, 2 cores shared, docs/reliability.md): 20/20 runs at load
11-17 (52-81 s a run); beside two `yes >/dev/null` loops a run takes 235 s
or more (1 of 2 within 300 s): see reliability.md.
What made it deterministic: the resets and the unplug fire in fw_pty at the
K-th camera-gated VSYNC (Firmware.at_scan_frame), fw_pty pauses simulated
time instead of overflowing simavr's UART FIFO, the controller's reply wait
is 5 s (hw_scene's serial_timeout_ms: simavr ran at 1/5 of real time at load
11) and the FRAME wait 20 s. A failed run keeps racsd.log and fw_pty.log in
the test's folder.
"""
import json
import math
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
from test_racsd import Client, Racsd, fields  # noqa: E402  (the shared robot-client helpers)
from racs import link  # noqa: E402  (test_racsd put bindings/python on the path)

HW_SCENE = os.environ.get("HW_SCENE", "build/tests/host/hw_scene")
FW_ELF = os.environ.get("RACS_FW_ELF")
FW_PTY = os.environ.get("RACS_FW_PTY")
FPS = 100
SPEED = 100   # mm/s: 1 mm per frame at 100 frames/s


def frames_ok(done, want):
    """Every camera frame paired, or a few dropped for FRAME records lost on the
    link (simavr's pty on this loaded machine loses some; hw_max_unpaired_pct 10)."""
    got = int(fields(done)["frames"])
    return 0.9 * want <= got <= want
# Share of the slab top each of two SGA scanners must see in its half: 0.99 and
# 0.99 measured (medians 30.06 and 30.06 mm); one scanner alone sees 0.46 of the
# far half, so 0.9 tells the second scanner's half from the first one's reach.
SEEN_MIN = 0.9
GRASP_YAW_SGA = -20 - 30   # the box's yaw in the SGA frame as held: nga_to_robot's, then back through sga_to_robot


def rz(deg, t):
    a = math.radians(deg)
    return [[math.cos(a), -math.sin(a), 0, t[0]], [math.sin(a), math.cos(a), 0, t[1]], [0, 0, 1, t[2]]]


SGA_TO_ROBOT = rz(30, (-800, 250, -120))


def robot_to_sga(p):
    T = SGA_TO_ROBOT
    d = [p[i] - T[i][3] for i in range(3)]
    return [sum(T[r][c] * d[r] for r in range(3)) for c in range(3)]


def render_scene(out, *args):
    info = json.loads(subprocess.run([HW_SCENE, "render", str(out), "--fps", str(FPS), "--speed", str(SPEED), *args],
                                     check=True, capture_output=True, text=True).stdout)
    info["dir"] = out
    return info


@pytest.fixture(scope="module")
def scene(tmp_path_factory):
    return render_scene(tmp_path_factory.mktemp("scene"))


@pytest.fixture(scope="module")
def scene2(tmp_path_factory):
    """The same scene seen by the factory's two SGA scanners, one per half (folders sga/ and sga2/)."""
    return render_scene(tmp_path_factory.mktemp("scene2"), "--sga-scanners", "2")


class LoggedRacsd(Racsd):
    """racsd whose log (stderr) goes on into LOG as it runs, so a failed run
    leaves it in the test's folder (pytest's basetemp) and a long run never
    fills the pipe."""

    def __init__(self, log, *args, **kw):
        super().__init__(*args, **kw)
        self.log = Path(log)
        self._drain = threading.Thread(target=self._copy, args=(self.proc.stderr, self.log.open("a")), daemon=True)
        self._drain.start()

    def client(self):
        """A robot client that waits up to 120 s for a reply: beside two busy
        loops simavr runs far below real time and a scan's reply took more than
        the 20 s default (the scans' results are what is asserted)."""
        return Client(self.port, timeout=120)

    @staticmethod
    def _copy(src, dst):
        with dst:
            for line in src:
                dst.write(line)
                dst.flush()

    def term(self):
        self.proc.send_signal(signal.SIGTERM)
        rc = self.proc.wait(10)
        self._drain.join(10)
        return rc, self.log.read_text()

    def close(self):
        if self.proc.poll() is None:
            self.proc.kill()
            self.proc.wait(10)
        self._drain.join(10)   # the log to its end before the pipe is closed
        super().close()


class Firmware:
    """racs-fw.elf under simavr, its UART on a pty; SIGUSR1 resets the MCU.
    fw_pty's own messages (resets) go to LOG."""

    def __init__(self, log=os.devnull, camera_fd=None):
        """camera_fd: a pipe's write end for fw_pty's line per VSYNC edge (a camera's exposures)."""
        assert FW_ELF and FW_PTY, "RACS_FW_ELF and RACS_FW_PTY must be set (CTest sets them)"
        ctl_r, self.ctl = os.pipe()   # fw_pty's control lines (at_scan_frame)
        env = dict(os.environ, RACS_FW_CONTROL_FD=str(ctl_r))
        args, fds = [FW_PTY, FW_ELF, str(FPS)], (ctl_r,)
        if camera_fd is not None:
            args, fds = args + [str(camera_fd)], fds + (camera_fd,)
        with open(log, "a") as err:
            self.proc = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=err, text=True, env=env, pass_fds=fds)
        os.close(ctl_r)
        self.dev = None
        for _ in range(50):
            line = self.proc.stdout.readline()
            if line.startswith("PTY "):
                self.dev = line[4:].strip()
                break
        assert self.dev, "fw_pty did not print its pty"
        self.set_host_timeout(10000)

    def set_host_timeout(self, ms):
        """The controller cuts the laser (and voids racsd's scan) after host_timeout_ms
        of host silence in simulated time. On a loaded machine simavr and racsd are
        starved in turns, and 1 s of simulated time can pass between two of racsd's
        PINGs (a real controller's clock does not stop): give the test's controller
        10 s. SET_SETTING is sent until acknowledged (the same sequence number: the
        firmware runs a repeat once)."""
        import select
        import tty
        fd = os.open(self.dev, os.O_RDWR | os.O_NOCTTY)
        try:
            tty.setraw(fd)
            d, msg, nxt = link.Decoder(), link.encode(link.SET_SETTING, 77, link.pack_set_setting(link.SET_HOST_TIMEOUT_MS, ms)), 0.0
            end = time.monotonic() + 20
            while time.monotonic() < end:
                if time.monotonic() >= nxt:
                    os.write(fd, msg)
                    nxt = time.monotonic() + 0.5
                if select.select([fd], [], [], 0.1)[0]:
                    if any(f.type == link.ACK and f.seq == 77 for f in d.feed(os.read(fd, 4096))):
                        return
            raise AssertionError("the simulated controller did not acknowledge its host timeout")
        finally:
            os.close(fd)

    def at_scan_frame(self, what, k):
        """Reset the MCU ("reset") or pull its cable ("unplug": fw_pty exits, the
        pty hangs up) at the k-th frame of the next scan program: the k-th VSYNC
        with the camera gate high, counted by the simulator in simulated time,
        so the event lands at that point of the scan however late this process
        or racsd runs on a loaded machine."""
        os.write(self.ctl, f"{what} {k}\n".encode())

    def close(self):
        if self.ctl >= 0:
            os.close(self.ctl)
            self.ctl = -1
        if self.proc.poll() is not None:
            if not self.proc.stdout.closed:
                self.proc.stdout.close()
            return
        self.proc.terminate()
        try:
            self.proc.wait(2)   # simavr's uart_pty thread may not stop once the peer is gone
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait(10)
        self.proc.stdout.close()


@pytest.fixture
def cell(scene, tmp_path):
    """A fresh firmware and a racsd on it (rig: hardware); extra config lines by cell.start(...)."""
    fw = Firmware(tmp_path / "fw_pty.log")
    started = []

    def start(extra="", config=None):
        dev = tmp_path / "hardware.yml"
        dev.write_text(f"%YAML:1.0\n---\nrig: hardware\nserial_device: \"{fw.dev}\"\n{extra}")
        r = LoggedRacsd(tmp_path / "racsd.log", tmp_path / "run", config or scene["dir"] / "racsd.yml", extra=["-c", str(dev)])
        started.append(r)
        return r

    start.fw = fw
    yield start
    for r in started:
        r.close()
    fw.close()


def check_placement(scene, pl):
    """The placement against the true scene (see the module docstring)."""
    assert pl["frame"] == "robot"
    x, y, z = robot_to_sga([float(pl["x_mm"]), float(pl["y_mm"]), float(pl["z_mm"])])
    rot = [float(pl[k]) for k in ("rx_deg", "ry_deg", "rz_deg")]
    assert rot == [0.0, 0.0, 0.0], rot   # no wrist turn: a yaw-less, tilt-less packer config
    truth = json.loads(subprocess.run([HW_SCENE, "check", str(scene["dir"]), str(x), str(y), str(z), str(GRASP_YAW_SGA)],
                                      check=True, capture_output=True, text=True).stdout)
    assert truth["ground_max"] <= 1.0, (x, y, z, truth)             # on the pocket floor, not on a slab
    assert abs(z - truth["rest_z"]) <= 2.0, (x, y, z, truth)        # at the height it really rests at
    assert x <= scene["pocket_x1"] and abs(y) <= scene["pocket_half_y"], (x, y)
    return x, y, z, truth


def test_a_hardware_cycle_places_the_nugget_where_the_scene_has_room(scene, cell):
    r = cell()
    c = r.client()
    done = c.job(f"NGA speed={SPEED}")
    assert done.startswith("DONE NGA") and frames_ok(done, scene["nga_frames"]), done
    done = c.job("SGA")
    assert done.startswith("DONE SGA") and fields(done)["mode"] == "global", done
    assert frames_ok(done, scene["sga_frames"]), done
    done = c.job("PACK")
    assert fields(done).get("result") == "place", done
    pl = fields(c.cmd("PLACE"))
    x, y, z, truth = check_placement(scene, pl)
    # The placement file holds both frames: robot = sga_to_robot x SGA.
    import re
    text = (r.run_dir / "cycles" / "000001" / "placement.yml").read_text()
    v = {k: float(m) for k, m in re.findall(r"^(\w+): ([-0-9.e+]+)$", text, re.M)}
    assert abs(v["x_mm"] - x) < 1e-2 and abs(v["y_mm"] - y) < 1e-2 and abs(v["z_mm"] - z) < 1e-2
    c.close()
    rc, _ = r.term()
    assert rc == 0


def test_a_controller_reset_mid_scan_voids_the_scan_and_the_repeat_places(scene, cell):
    r = cell()
    c = r.client()
    # NGA: reset the MCU at the pass's 27th of 81 frames.
    cell.fw.at_scan_frame("reset", scene["nga_frames"] // 3)
    assert c.cmd(f"NGA speed={SPEED}").startswith("ACK NGA")
    done = c.line()
    assert done.startswith("FAIL NGA reason=controller_reset"), done
    assert "void" in done
    st = fields(c.cmd("STATUS"))
    assert st["nga"] == "0" and st["state"] == "idle", st
    # SGA: the same half way through the scan (frame 78 of 156).
    cell.fw.at_scan_frame("reset", scene["sga_frames"] // 2)
    assert c.cmd("SGA").startswith("ACK SGA")
    done = c.line()
    assert done.startswith("FAIL SGA reason=controller_reset"), done
    st = fields(c.cmd("STATUS"))
    assert st["sga"] == "0" and st["nga"] == "0", st
    assert c.cmd("PACK").startswith("ERR ORDER PACK"), "no plan from half scans"
    # The link restored the controller: the repeated scans are whole and the placement is right.
    done = c.job(f"NGA speed={SPEED}")
    assert done.startswith("DONE NGA") and frames_ok(done, scene["nga_frames"]), done
    finish_cycle(c, scene)
    c.close()


def finish_cycle(c, scene):
    """SGA, PACK and PLACE of a cycle whose NGA is in: whole scans, the right
    placement; returns the SGA's reply."""
    sga = c.job("SGA")
    assert sga.startswith("DONE SGA") and frames_ok(sga, scene["sga_frames"]), sga
    done = c.job("PACK")
    assert fields(done).get("result") == "place", done
    check_placement(scene, fields(c.cmd("PLACE")))
    return sga


def test_a_camera_off_the_controllers_vsync_is_refused(scene, cell):
    # The folder's frames timed at 50 Hz while the controller's VSYNC runs at 100.
    r = cell("nga_frame_rate: 50.\n")
    c = r.client()
    done = c.job(f"NGA speed={SPEED}")
    assert done.startswith("FAIL NGA reason=pairing") and "VSYNC" in done, done
    assert fields(c.cmd("STATUS"))["nga"] == "0"
    c.close()


def test_dropped_camera_frames_are_tolerated(scene, cell, tmp_path):
    # Every 10th SGA camera frame never arrived (gaps in the frame numbers).
    sga = tmp_path / "sga"
    sga.mkdir()
    files = sorted((scene["dir"] / "sga").iterdir())
    for i, f in enumerate(files):
        if i % 10 != 5:
            (sga / f.name).symlink_to(f)
    r = cell(f"sga_camera: \"folder:{sga}\"\n")
    c = r.client()
    assert c.job(f"NGA speed={SPEED}").startswith("DONE NGA")
    done = c.job("SGA")
    assert done.startswith("DONE SGA") and frames_ok(done, len(files) - len(files[5::10])), done
    done = c.job("PACK")
    assert fields(done).get("result") == "place", done
    check_placement(scene, fields(c.cmd("PLACE")))
    c.close()


def test_an_unplugged_controller_is_reconnected_and_restored(scene, tmp_path):
    """The controller disappears mid-scan (the simulator exits at the scan's 50th
    frame: the pty hangs up, as when the USB cable is pulled) and another appears on the same device path (a symlink, as udev gives a
    USB serial adapter): racsd voids the scan, reopens the port, restores the
    new controller (HELLO, soft limits) and the repeated scan places right."""
    link = tmp_path / "ttyRACS"
    fw = Firmware(tmp_path / "fw_pty.log")
    link.symlink_to(fw.dev)
    cfg = tmp_path / "hardware.yml"
    cfg.write_text(f"%YAML:1.0\n---\nrig: hardware\nserial_device: \"{link}\"\nserial_reconnect_ms: 100\n")
    r = LoggedRacsd(tmp_path / "racsd.log", tmp_path / "run", scene["dir"] / "racsd.yml", extra=["-c", str(cfg)])
    fw2 = None
    try:
        c = r.client()
        assert c.job(f"NGA speed={SPEED}").startswith("DONE NGA")
        fw2 = Firmware(tmp_path / "fw_pty2.log")   # the fresh controller
        fw.at_scan_frame("unplug", 50)      # the cable pulled at the SGA scan's 50th of 156 frames
        assert c.cmd("SGA").startswith("ACK SGA")
        fw.proc.wait(60)
        fw.close()
        tmp = tmp_path / "ttyRACS.new"      # and plugged in again
        tmp.symlink_to(fw2.dev)
        os.replace(tmp, link)
        done = c.line()
        assert done.startswith("FAIL SGA reason=controller_reset"), done
        assert fields(c.cmd("STATUS"))["sga"] == "0"
        finish_cycle(c, scene)
        c.close()
    finally:
        r.close()
        if fw2:
            fw2.close()
        fw.close()


def test_two_sga_scanners_scan_both_halves_and_merge(scene2, cell):
    """sga_scanners: 2 through racsd's configuration: the first scanner (channel A,
    folder sga/) scans x <= 0, the second (channel B, folder sga2/) x >= 0; each
    scanner's frames are paired with its own channel's latched words (a word of
    the other channel is refused), and the merged map is what the packer plans on."""
    import numpy as np
    from racs.rundir import RunDir
    r = cell(config=scene2["dir"] / "racsd.yml")
    c = r.client()
    assert c.job(f"NGA speed={SPEED}").startswith("DONE NGA")
    done = c.job("SGA")
    assert done.startswith("DONE SGA") and fields(done)["mode"] == "global", done
    assert frames_ok(done, scene2["sga_frames"]), done
    grid = RunDir(r.run_dir).cycle(1).crucible
    X, Y = np.meshgrid(grid.x_mm(), grid.y_mm())
    # The one slab that spans both halves (x > the pocket's end + 10 mm, away
    # from the wall): its flat top must be seen on both sides of the split, at
    # one height.
    top = (X > scene2["pocket_x1"] + 10) & (X ** 2 + Y ** 2 < (scene2["radius_mm"] - 15) ** 2)
    left, right = top & (X < -4), top & (X > 4)
    seen_left, seen_right = (~np.isnan(grid.z[left])).mean(), (~np.isnan(grid.z[right])).mean()
    assert seen_left >= SEEN_MIN and seen_right >= SEEN_MIN, (seen_left, seen_right)
    z_left, z_right = np.nanmedian(grid.z[left]), np.nanmedian(grid.z[right])
    assert abs(z_left - z_right) <= 1.0, (z_left, z_right)
    done = c.job("PACK")
    assert fields(done).get("result") == "place", done
    check_placement(scene2, fields(c.cmd("PLACE")))
    c.close()

