"""Fault injection end to end on the simulated cell (issue 10,
docs/reliability.md): racs-simcell (racsd's cell, the rendered rig, the real
firmware under simavr behind fw_pty) driven over TCP by a robot client
(racs.robot), with the faults a factory cell sees:

- serial bytes corrupted (1e-3 per byte) and whole frames dropped (1e-2) on
  the racsd <-> firmware link (fw_pty's fault relay): never a wrong
  placement, retries counted and logged;
- the scanner controller reset in the middle of NGA and SGA scans;
- the camera stops delivering frames: a clear FAIL, not a hang, and the next
  scan works once frames return;
- the robot client disconnects mid-command and reconnects (a lost PLACEMENT
  is fetched again with GET_PLACEMENT);
- racs-simcell SIGKILLed at random points of a cycle: every acknowledged
  placement and the crucible survive (racsd resumes the run directory), and
  the firmware simulator does not outlive it;
- the disk fills during the run: a clear error, no corrupt state, and the
  cell carries on once there is room.

Quick versions here (make test); make soak scales them with RACS_SIMCELL_*:
FAULT_CYCLES (cycles under serial faults, default 6), KILLS (default 3),
BER / DROP (default 1e-3 / 1e-2). Figures go to stdout (pytest -s) and to
RACS_SIMCELL_FIGURES (a JSON-lines file) when set."""
import json
import os
import random
import re
import shutil
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

SRC = Path(os.environ.get("RACS_SOURCE_DIR", Path(__file__).resolve().parents[2]))
sys.path.insert(0, str(SRC / "bindings" / "python"))
from racs.robot import Client, ProtocolError, SimArm, fields  # noqa: E402

SIMCELL = os.environ.get("RACS_SIMCELL", "build/bin/racs-simcell")
RACSD = os.environ.get("RACSD", "build/bin/racsd")
FW_PTY = os.environ.get("RACS_FW_PTY", "build/bin/fw_pty")
FW_ELF = os.environ.get("RACS_FW_ELF", "build/firmware/racs-fw.elf")
FAULT_CYCLES = int(os.environ.get("RACS_SIMCELL_FAULT_CYCLES", "6"))
KILLS = int(os.environ.get("RACS_SIMCELL_KILLS", "3"))
BER = float(os.environ.get("RACS_SIMCELL_BER", "1e-3"))
DROP = float(os.environ.get("RACS_SIMCELL_DROP", "1e-2"))
# a small crucible so that cycles are short: 12", 140 mm deep, 2 mm cells (racs-simcell's)
CELL_ARGS = ["--crucible", "12", "--depth-mm", "140", "--fps", "200"]
RACSD_YAML = ("%YAML:1.0\n---\nrig: \"sim\"\ncrucible_in: 12\ncrucible_depth_mm: 140\nsga_cell_mm: 2\nnga_cell_mm: 2\n"
              "rim_margin_mm: -76.0\npack_dh_mm: 25.0\n")


def figure(name, **kv):
    """A measured figure: printed, and appended to RACS_SIMCELL_FIGURES."""
    line = json.dumps({"figure": name, **kv})
    print(line)
    out = os.environ.get("RACS_SIMCELL_FIGURES")
    if out:
        with open(out, "a") as f:
            f.write(line + "\n")


def pid_alive(pid):
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    try:   # a zombie is dead for our purpose
        return Path(f"/proc/{pid}/stat").read_text().split(")")[-1].split()[0] != "Z"
    except OSError:
        return False


class SimCell:
    """racs-simcell on a fresh run directory, its stderr in log, fw_pty's stats in stats."""

    def __init__(self, tmp, name, seed=2, env=None, run_dir=None):
        self.dir = Path(tmp) / name
        self.dir.mkdir(parents=True, exist_ok=True)
        self.run = Path(run_dir) if run_dir else self.dir / "run"
        cfg = self.dir / "simcell.yml"
        cfg.write_text("%YAML:1.0\n---\nrim_margin_mm: -76.0\npack_dh_mm: 25.0\n")
        self.stats = self.dir / "fw_stats"
        e = dict(os.environ, RACS_FW_FAULT_STATS=str(self.stats))
        for k in ("RACS_FW_FAULT_BER", "RACS_FW_FAULT_DROP", "RACS_FW_FAULT_SEED"):
            e.pop(k, None)
        e.update(env or {})
        # fw_pty's control lines ("reset K": a controller reset at the K-th frame of the next
        # scan, in simulated time); the pipe reaches fw_pty through racs-simcell's fork.
        ctl_r, self.ctl = os.pipe()
        e["RACS_FW_CONTROL_FD"] = str(ctl_r)
        self.log = self.dir / "simcell.log"
        self.proc = subprocess.Popen([SIMCELL, "--fw-elf", FW_ELF, "--fw-pty", FW_PTY, *CELL_ARGS, "--seed", str(seed),
                                      "-r", str(self.run), "-c", str(cfg), "-l", "warn"],
                                     stdout=subprocess.PIPE, stderr=open(self.log, "w"), text=True, env=e,
                                     pass_fds=(ctl_r,))
        os.close(ctl_r)
        first = self.proc.stdout.readline()
        if "listening" not in first:
            self.close()
            raise AssertionError("racs-simcell did not start: %r %s" % (first, self.log.read_text()))
        info = fields(first)
        self.port, self.sim_port = int(info["port"]), int(info["sim_port"])
        self.arm = SimArm(self.sim_port, timeout=60)
        self.fw_pid = self.fw_stats()["pid"]

    def fw_stats(self):
        for _ in range(100):
            if self.stats.exists():
                return {k: float(v) if "." in v or "e" in v else int(v) for k, v in fields(self.stats.read_text()).items()}
            time.sleep(0.02)
        raise AssertionError("fw_pty wrote no stats file")

    def client(self):
        return Client(self.port, timeout=60)

    def link(self):
        return {k: int(v) for k, v in self.arm.ask("LINK").items()}

    def reset_at_scan_frame(self, k):
        """The controller resets at the k-th frame of the next (or running) scan program."""
        os.write(self.ctl, b"reset %d\n" % k)

    def kill9(self):
        self.proc.send_signal(signal.SIGKILL)
        self.proc.wait(10)

    def close(self):
        if self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(20)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait(10)
        self.proc.stdout.close()
        if self.ctl >= 0:
            os.close(self.ctl)
            self.ctl = -1


@pytest.fixture
def cells():
    started = []
    yield started
    for c in started:
        c.close()
        # fw_pty stops with its parent (PR_SET_PDEATHSIG); never leave a simulator behind
        for _ in range(100):
            if not pid_alive(c.fw_pid):
                break
            time.sleep(0.05)
        else:
            os.kill(c.fw_pid, signal.SIGKILL)
            raise AssertionError("fw_pty %d outlived racs-simcell" % c.fw_pid)


def start(cells, *a, **k):
    c = SimCell(*a, **k)
    cells.append(c)
    return c


def bed(cell):
    # the bed is a rigid-body pour of ~100 bodies: tens of seconds on a loaded machine
    cell.arm.settimeout(600)
    cell.arm.ask("BULK region=bed level=20")
    cell.arm.settimeout(60)


# what cycle() adds to a PLACEMENT's fields from the virtual robot's PUT
MEASURED = ("fall_mm", "slide_mm", "drop_mm")


def cycle(cell, c, speed=200, sga="auto", retries=2):
    """One robot cycle (GRASP, NGA, SGA, PACK, PLACE, PUT). Returns (placement
    fields or None for a rejection, number of scans repeated after a FAIL: a robot
    scans again when a scan fails, e.g. when a loaded machine stalls the simulator)."""
    cell.arm.ask("GRASP kind=wall")
    repeated = 0
    for req, want in ((f"NGA speed={speed}", "DONE NGA"), (f"SGA mode={sga}", "DONE SGA")):
        for attempt in range(retries + 1):
            r = c.job(req)
            if r.startswith(want) or attempt == retries:
                break
            repeated += 1
        assert r.startswith(want), (req, r)
    r = c.job("PACK")
    assert r.startswith("DONE PACK"), r
    if fields(r)["result"] != "place":
        cell.arm.ask("DISCARD")
        if fields(r).get("bulk_fill") == "1":
            c.settimeout(5)
            assert c.line().startswith("NOTICE BULKFILL")
            c.settimeout(60)
            assert c.cmd("BULK_DONE").startswith("OK BULK_DONE")
        return None, repeated
    pl = c.place()
    put = cell.arm.ask("PUT x=%s y=%s z=%s rz=%s" % (pl["x_mm"], pl["y_mm"], pl["z_mm"], pl["rz_deg"]))
    pl["fall_mm"], pl["slide_mm"] = float(put["fall_mm"]), float(put["slide_mm"])
    # the plan's own error: how far above (or below) the first contact of its
    # vertical drop racsd released the nugget (commanded z - contact z, SGA
    # frame), before the physics tips and slides it (which is chaotic: two
    # fault-free runs differ in fall and slide medians by several mm)
    pl["drop_mm"] = float(put["z"]) + pl["fall_mm"] - float(put["contact_z"])
    return pl, repeated


def committed(run):
    """cycle -> the placement file's robot pose, as racsd formats it (3 decimals)."""
    out = {}
    for f in sorted((Path(run) / "cycles").glob("*/placement.yml")):
        t = f.read_text()
        g = {k: float(re.search(r"\n%s: *([-+0-9.e]+)" % k, t).group(1))
             for k in ("robot_x_mm", "robot_y_mm", "robot_z_mm", "robot_rz_deg")}
        out[int(f.parent.name)] = ["%.3f" % g[k] for k in ("robot_x_mm", "robot_y_mm", "robot_z_mm", "robot_rz_deg")]
    return out


def pose(pl):
    return [pl["x_mm"], pl["y_mm"], pl["z_mm"], pl["rz_deg"]]


def charge(cell, n, **kw):
    c = cell.client()
    bed(cell)
    got, repeated = [], 0
    for _ in range(n):
        pl, rep = cycle(cell, c, **kw)
        repeated += rep
        if pl:
            got.append(pl)
    st = c.status()
    c.close()
    return got, repeated, st


def test_serial_faults_never_a_wrong_placement(tmp_path, cells):
    ref = start(cells, tmp_path, "ref")
    want, _, _ = charge(ref, FAULT_CYCLES)
    ref_link = ref.link()
    ref.close()

    t0 = time.monotonic()
    cell = start(cells, tmp_path, "faulty", env={"RACS_FW_FAULT_BER": str(BER), "RACS_FW_FAULT_DROP": str(DROP),
                                                 "RACS_FW_FAULT_SEED": "20261212"})
    # A scan whose index-frame FRAME record is lost or corrupted is refused
    # (reason=pairing, counted as unpaired_refusals) and the robot scans again.
    # At BER 1e-3 and DROP 1e-2 that refusal came 0 and 4 times in the 12 scans
    # of two fresh-clone runs, and one fresh clone beside two busy loops had the
    # same NGA refused three times in a row, the old budget of two repeats.
    # With eight: 20 of 20 runs (AMD EPYC; 15 idle, 5 beside two busy loops at
    # load 3-4), 0-3 repeats a run. At a refusal rate of 1 in 4, eight repeats
    # leave one scan in 260 000 without a result.
    got, repeated, st = charge(cell, FAULT_CYCLES, retries=8)
    wall = time.monotonic() - t0
    link = cell.link()
    cell.arm.ask("STOP")
    cell.proc.wait(20)
    fw = cell.fw_stats()
    # the faults were real: bits flipped and frames lost on the wire, seen by racsd's pairer and link
    assert fw["flipped"] > 0 and fw["dropped"] > 0, fw
    assert link["lost"] + link["corrupt"] > 0, link
    # never a wrong placement: every camera frame racsd planned from was paired with
    # the FRAME record of its own VSYNC (the pairer refuses a frame whose word or
    # timestamp does not fit: a pairing error), and none was refused (a scan with
    # more than hw_max_unpaired_pct of its frames lost is refused and repeated:
    # unpaired_refusals, scans_repeated)
    assert link["pairing_errors"] == 0, link
    # (the fault-free run loses no FRAME record; on a loaded machine it may retry a command
    # whose reply came after 300 ms)
    assert ref_link["pairing_errors"] == 0 and ref_link["lost"] == 0, ref_link
    # every PLACEMENT the robot executed is the one racsd committed, and racsd counts them all
    files = committed(cell.run)
    assert len(got) == int(st["placed"]) == len(files) >= min(FAULT_CYCLES - 1, 20)   # a small crucible fills up
    for pl in got:
        assert files[int(pl["cycle"])] == pose(pl)
    # and they are plans of the same quality as the fault-free run of the same
    # length: racsd released each nugget as close to the first contact of its
    # vertical drop on the true surface (the physics is the truth). Fault-free
    # runs: median |drop| 0.6-1.6 mm (the upper median of 6), worst 4-9 mm; a
    # misplaced band of heights (a misread galvo word) or a nugget scan with a
    # wrong row would move the median by centimetres. (The worst single plan is
    # reported, not bounded: with the 36" demo and the test suite running beside
    # it, one faulty-run plan in 6 missed by 24 mm, fault-free ones by up to 9;
    # misread words, the faults' own failure, are counted above.) (Fall and slide after the contact are reported, not compared:
    # tipping and sliding are chaotic, their medians over 6 cycles differ by up
    # to 8 mm between two fault-free runs of the same seed.)
    med = lambda xs, k: sorted(abs(p[k]) for p in xs)[len(xs) // 2]
    drops = ([round(p["drop_mm"], 2) for p in got], [round(p["drop_mm"], 2) for p in want])
    assert med(got, "drop_mm") <= med(want, "drop_mm") + 4.0, drops
    # retries are explicit: counted by the link and logged one line each
    logged = len(re.findall(r"controller link: retry \d+ of command", cell.log.read_text()))
    assert logged == link["retries"], (logged, link)
    dev = [max(abs(float(a) - float(b)) for a, b in list(zip(pose(p), pose(q)))[:3]) for p, q in zip(got, want)]
    figure("serial_faults", ber=BER, drop=DROP, cycles=FAULT_CYCLES, placed=len(got), correct=len(got),
           median_fall_mm=[med(got, "fall_mm"), med(want, "fall_mm")],
           median_slide_mm=[med(got, "slide_mm"), med(want, "slide_mm")],
           median_drop_mm=[med(got, "drop_mm"), med(want, "drop_mm")],
           drop_mm=drops,
           wrong=0, bytes=fw["bytes"], flipped=fw["flipped"], frames_dropped=fw["dropped"],
           frames_used=link["frames"], frames_lost=link["lost"], before_scan=link["before_scan"],
           corrupt_frames=link["corrupt"], retries=link["retries"], retries_fault_free=ref_link["retries"], retries_per_cycle=round(link["retries"] / FAULT_CYCLES, 2),
           scans_repeated=repeated, pairing_errors=link["pairing_errors"], unpaired_refusals=link["unpaired_refusals"],
           max_dev_vs_fault_free_mm=round(max(dev), 1) if dev else None, wall_s=round(wall, 1))


def test_controller_reset_mid_scan(tmp_path, cells):
    cell = start(cells, tmp_path, "reset")
    c = cell.client()
    bed(cell)
    cycle(cell, c)   # the first map (global SGA)
    recovered, repeats = [], []
    # The reset fires in fw_pty at a frame of the scan program, in simulated time
    # (the NGA's 27th of 368, the SGA's 10th), so it lands inside the scan however
    # late racsd or this test run; a sleep after the ACK landed before the scan
    # on a fresh clone at idle (the NGA then ran without its laser: "no points").
    for req, k in (("NGA speed=60", 27), ("SGA mode=global", 10)):
        if req.startswith("NGA"):
            cell.arm.ask("GRASP kind=wall")
        cell.reset_at_scan_frame(k)
        t = time.monotonic()
        r = c.job(req)
        # a reset during the scan voids it (the controller forgot it; racsd never
        # plans from half a scan) and the robot repeats it
        assert r.startswith("FAIL") and "reason=controller_reset" in r, r
        repeats.append(req)
        r = c.job(req)
        recovered.append(time.monotonic() - t)
        assert r.startswith(("DONE NGA", "DONE SGA")), r
    r = c.job("PACK")
    assert r.startswith("DONE PACK"), r
    if fields(r)["result"] == "place":
        pl = c.place()
        assert committed(cell.run)[int(pl["cycle"])] == pose(pl)
    link = cell.link()
    assert link["resets"] >= 2 and link["restores"] >= 2, link
    assert link["pairing_errors"] == 0, link
    figure("controller_reset", resets=link["resets"], restores=link["restores"],
           scan_done_after_reset_s=[round(x, 2) for x in recovered], scans_repeated=len(repeats))


def test_camera_stops_and_recovers(tmp_path, cells):
    cell = start(cells, tmp_path, "camera")
    c = cell.client()
    bed(cell)
    cycle(cell, c)
    cell.arm.ask("GRASP kind=wall")
    before = c.status()
    cell.arm.ask("CAMERA state=stop")           # before the scan: no frame at all
    t = time.monotonic()
    r = c.job("NGA speed=200")
    t_fail = time.monotonic() - t
    assert r.startswith("FAIL NGA reason=error") and "camera stopped delivering frames" in r, r
    assert t_fail < 10, t_fail                  # a timeout, not a hang
    after = c.status()
    assert after["nga"] == "0" and after["cycle"] == before["cycle"] and after["state"] == "idle"
    assert c.cmd("CAMERA") .startswith("ERR")   # not a racsd verb: the knob is on the sim port
    assert c.cmd("PING") == "OK PING"
    # in the middle of an SGA scan
    assert c.job("NGA speed=200").startswith("FAIL NGA")   # still stopped
    cell.arm.ask("CAMERA state=run")
    t = time.monotonic()
    assert c.job("NGA speed=200").startswith("DONE NGA")   # frames are back: the scan works
    t_recover = time.monotonic() - t
    assert c.cmd("SGA mode=global").startswith("ACK")
    # Whether the stop lands before the scan's first frame or in its middle, the
    # scan fails the same way; a global scan lasts >= 1 s even at idle, so the
    # stop cannot come after its end.
    time.sleep(0.1)
    cell.arm.ask("CAMERA state=stop")
    r = c.line()
    assert r.startswith("FAIL SGA reason=error") and "camera stopped" in r, r
    assert c.status()["sga"] == "0"
    # A short stall in the middle of a scan is ridden through: its frames are
    # lost, the scan goes on. The stall is counted in frames (the camera skips
    # exactly 30 VSYNCs, 0.15 s at 200 frames/s, 4.5 mm of the pass: the nugget
    # spans far more), and it starts after the scan's 5th frame, found by
    # waiting on the camera's own count of in-scan frames, so it lands inside
    # the scan whatever the load. (A stall longer than the whole scan cannot be
    # ridden through: no frame of it reaches racsd.)
    cell.arm.ask("CAMERA state=run")
    assert c.cmd("NGA speed=30").startswith("ACK")
    g0 = int(cell.arm.ask("CAMERA")["gated_frames"])
    t = time.monotonic()
    while int(cell.arm.ask("CAMERA")["gated_frames"]) < g0 + 5:
        assert time.monotonic() - t < 60, "the NGA scan delivered no frames"
        time.sleep(0.01)
    cell.arm.ask("CAMERA frames=30")
    r = c.line()
    assert r.startswith("DONE NGA"), r
    # every frame of the program but the 30 reached racsd: ceil(110 mm / 30 mm/s x 200/s) + 1 = 735
    assert int(cell.arm.ask("CAMERA")["gated_frames"]) - g0 == 735 - 30
    assert c.cmd("SGA mode=global").startswith("ACK")
    assert c.line().startswith("DONE SGA")
    r = c.job("PACK")
    assert r.startswith("DONE PACK"), r
    link = cell.link()
    assert link["camera_timeouts"] == 3, link
    figure("camera_stall", fail_after_s=round(t_fail, 2), timeouts=link["camera_timeouts"],
           next_scan_s=round(t_recover, 2))


def test_robot_disconnects_mid_command_and_fetches_the_lost_placement(tmp_path, cells):
    cell = start(cells, tmp_path, "disconnect")
    bed(cell)
    cell.arm.ask("GRASP kind=wall")
    for req in ("NGA speed=200", "SGA mode=global", "PACK"):
        c = cell.client()
        assert c.cmd(req).startswith("ACK")
        c.close()                               # gone before the DONE
        c = cell.client()
        t = time.monotonic()
        while c.status()["state"] != "idle":
            assert time.monotonic() - t < 30
            time.sleep(0.05)
        c.close()
    c = cell.client()
    st = c.status()
    assert st["nga"] == "1" and st["sga"] == "1" and st["plan"] == "1", st
    c.send("PLACE\n")
    c.close()                                   # the PLACEMENT reply is lost with the connection
    c = cell.client()
    st = c.status()
    assert st["plan"] == "0" and st["placed"] == "1" and st["last_placed_cycle"] == "1", st
    t = time.monotonic()
    pl = c.get_placement()                      # fetched again, nothing re-planned
    t_fetch = time.monotonic() - t
    assert pl == c.get_placement(1) and pl["cycle"] == "1"
    assert committed(cell.run)[1] == pose(pl)
    assert c.status() == st                     # idempotent: the cell did not move on
    cell.arm.ask("PUT x=%s y=%s z=%s rz=%s" % (pl["x_mm"], pl["y_mm"], pl["z_mm"], pl["rz_deg"]))
    nxt, _ = cycle(cell, c)                     # and the next cycle runs normally
    assert nxt is None or nxt["cycle"] == "2"
    figure("disconnect", points=4, losses=0, get_placement_ms=round(1000 * t_fetch, 2))


def finish_cycle(r, st):
    """A robot resuming from STATUS: the steps of the cycle that are not yet
    done (a kill after PACK leaves plan=1: PLACE is next)."""
    if st["bulk_pending"] == "1":
        assert r.cmd("BULK_DONE").startswith("OK")
    if st["plan"] == "0":
        for req, key in (("NGA speed=30", "nga"), ("SGA", "sga")):
            if st[key] == "0":
                assert r.job(req).startswith("DONE"), req
        d = r.job("PACK")
        assert d.startswith("DONE PACK"), d
        if fields(d)["result"] != "place":
            return None
    return r.place()


def test_sigkill_at_random_points_loses_no_acknowledged_placement(tmp_path, cells):
    rng = random.Random(20261212)
    figs = []
    for k in range(KILLS):
        cell = start(cells, tmp_path, f"kill{k}", seed=2 + k)
        c = cell.client()
        bed(cell)
        got = {}
        pl, _ = cycle(cell, c)                  # one acknowledged placement at least
        if pl:
            got[int(pl["cycle"])] = pl
        # a kill in each step of the next cycle in turn (NGA, SGA, PACK scans and
        # planning (a few ms here), PLACE: racing its commit), at a
        # random moment after the request; if that step ends first, a later one gets it
        phase = ("NGA", "SGA", "PACK", "PLACE")[k % 4]
        when = rng.uniform(0.0, {"NGA": 0.4, "SGA": 0.3, "PACK": 0.005, "PLACE": 0.005}[phase])
        timer = None
        try:
            cell.arm.ask("GRASP kind=wall")
            for req in ("NGA speed=200", "SGA", "PACK", "PLACE"):
                if req.split()[0] == phase:
                    timer = threading.Timer(when, cell.proc.send_signal, (signal.SIGKILL,))
                    timer.start()
                if req == "PLACE":
                    pl = c.place()
                    got[int(pl["cycle"])] = pl
                    cell.arm.ask("PUT x=%s y=%s z=%s rz=%s" % (pl["x_mm"], pl["y_mm"], pl["z_mm"], pl["rz_deg"]))
                    continue
                r = c.job(req)
                if not r.startswith("DONE") or (req == "PACK" and fields(r)["result"] != "place"):
                    break                        # a rejection: the kill (if still pending) lands in what follows
            while True:                          # the kill has not landed yet: keep charging
                pl, _ = cycle(cell, c)
                if pl:
                    got[int(pl["cycle"])] = pl
        except (OSError, ProtocolError, RuntimeError, AssertionError):
            pass                                # the cell died under us
        if timer is None:
            cell.proc.send_signal(signal.SIGKILL)
            timer = threading.Timer(0, lambda: None)
            timer.start()
        timer.join()
        cell.proc.wait(10)
        t = time.monotonic()
        while pid_alive(cell.fw_pid):           # the simulator goes with it
            assert time.monotonic() - t < 5, "fw_pty outlived the SIGKILLed racs-simcell"
            time.sleep(0.02)
        # restart: racsd on the same run directory resumes the crucible
        cfg = cell.dir / "racsd.yml"
        cfg.write_text(RACSD_YAML)
        t_restart = time.monotonic()
        d = subprocess.Popen([RACSD, "-p", "0", "-r", str(cell.run), "-c", str(cfg), "-l", "warn"],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        try:
            line = d.stdout.readline()
            m = re.search(r"127\.0\.0\.1:(\d+)", line)
            assert m, (line, d.stderr.read() if d.poll() is not None else "")
            r = Client(int(m.group(1)))
            st = r.status()
            resume_s = time.monotonic() - t_restart     # restart to the first answered STATUS
            # a placement.yml of the cycle in progress was written but never committed
            # (killed between it and state.yml): not acknowledged, PLACE rewrites it
            files = {cy: v for cy, v in committed(cell.run).items() if cy < int(st["cycle"])}
            pending = int(st["cycle"]) in committed(cell.run)
            if pending:
                assert st["plan"] == "1" and r.cmd("GET_PLACEMENT cycle=" + st["cycle"]).startswith("ERR ARG"), st
            # every placement the robot received is committed, unchanged, and racsd counts it
            for cy, p in got.items():
                assert files[cy] == pose(p)
                assert r.get_placement(cy) == {k: v for k, v in p.items() if k not in MEASURED}
            assert int(st["placed"]) == len(files) and len(files) in (len(got), len(got) + 1), (st, got.keys())
            assert not list(cell.run.rglob("*.tmp"))
            # and the resumed cell goes on charging the same crucible
            pl2 = finish_cycle(r, st)
            assert pl2 is None or int(pl2["cycle"]) == int(st["cycle"])
            r.close()
        finally:
            d.kill()
            d.wait(10)
            d.stdout.close()
            d.stderr.close()
        figs.append({"step": phase, "at_s": round(when, 3), "resume_s": round(resume_s, 3),
                     "acknowledged": len(got), "committed": len(files), "uncommitted_placement_file": pending,
                     "state": st["nga"] + st["sga"] + st["plan"]})
    figure("sigkill", kills=KILLS, lost=0, runs=figs)


def test_disk_full_during_the_cell_run(tmp_path, cells):
    mnt = tmp_path / "disk"
    mnt.mkdir()
    r = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=8m", "tmpfs", str(mnt)], capture_output=True, text=True)
    assert r.returncode == 0, "mounting a tmpfs needs root (make test runs as root): " + r.stderr
    try:
        cell = start(cells, tmp_path, "disk", run_dir=mnt / "run")
        c = cell.client()
        bed(cell)
        first, _ = cycle(cell, c)
        assert first
        # fill the disk to the last byte
        filler = mnt / "filler"
        fd = os.open(filler, os.O_WRONLY | os.O_CREAT, 0o600)
        for chunk in (1 << 16, 512, 1):
            try:
                while True:
                    os.write(fd, b"\0" * chunk)
            except OSError:
                pass
        os.close(fd)
        before = c.status()
        snap = {p: p.read_bytes() for p in cell.run.rglob("*") if p.is_file()}
        cell.arm.ask("GRASP kind=wall")
        errors = []
        for req in ("NGA speed=200", "SGA mode=global"):
            r = c.job(req)
            if not r.startswith("DONE"):
                errors.append(r)
        assert errors, "nothing failed on a full disk"
        for e in errors:
            assert "No space left on device" in e and (e.startswith("FAIL") or e.startswith("ERR INTERNAL")), e
        # no corrupt state: every committed file as it was, no temporary left over
        after = c.status()
        for k in ("cycle", "placed", "rejected", "last_placed_cycle"):
            assert after[k] == before[k]
        for p, b in snap.items():
            if p.name == "state.yml" and after["nga"] + after["sga"] != before["nga"] + before["sga"]:
                continue   # a scan that did fit may have been committed
            assert p.read_bytes() == b or p.name == "state.yml", p
        assert not list(cell.run.rglob("*.tmp"))
        assert c.cmd("PING") == "OK PING"
        # room again: the same cell finishes the cycle and the next
        filler.unlink()
        st = c.status()
        for req, key in (("NGA speed=200", "nga"), ("SGA", "sga")):
            if st[key] == "0":                  # the scans the full disk refused
                r = c.job(req)
                assert r.startswith("DONE"), r
        r = c.job("PACK")
        assert r.startswith("DONE PACK"), r
        if fields(r)["result"] == "place":
            pl = c.place()
            assert committed(cell.run)[int(pl["cycle"])] == pose(pl)
        assert committed(cell.run)[int(first["cycle"])] == pose(first)
        figure("disk_full", errors=len(errors), text=errors[0][:120])
        c.close()
        cell.close()
    finally:
        subprocess.run(["umount", "-l", str(mnt)], capture_output=True)
