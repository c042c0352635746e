"""Fault injection on the simulated cell, end to end through racsd (issue 10,
docs/reliability.md), over TCP on 127.0.0.1:

- racsd SIGKILLed at random moments of its cycles and restarted, while a
  robot client reconnects and carries on from STATUS: the crucible and every
  acknowledged placement survive, and the finished charge is the one an
  uninterrupted run produces;
- the robot client disconnects in the middle of a command and reconnects;
- the disk fills (a small tmpfs, and a file-size limit): a clear error, the
  committed state unchanged, and the cell resumes once there is room.

RACS_FAULT_KILLS (default 4, over RACS_FAULT_CYCLES = 5 cycles; 3 and 3
under the sanitizers) sets the number of kills; make soak runs more."""
import os
import random
import re
import resource
import shutil
import signal
import subprocess
import threading
import time

import pytest

from test_racsd import RACSD, SIM_RIG, Client, Racsd, cycle, fields

KILLS = int(os.environ.get("RACS_FAULT_KILLS", "4"))
CYCLES = int(os.environ.get("RACS_FAULT_CYCLES", "5"))


def placements(run_dir):
    """Every committed placement file, by cycle."""
    out = {}
    cdir = run_dir / "cycles"
    if cdir.exists():
        for d in sorted(cdir.iterdir()):
            p = d / "placement.yml"
            if p.exists():
                out[int(d.name)] = p.read_text()
    return out


def robot_step(c):
    """One step of a robot that resumes from STATUS: returns a PLACEMENT's
    fields when this step placed a nugget, else None."""
    st = fields(c.cmd("STATUS"))
    if st["state"] != "idle":
        time.sleep(0.02)
        return None
    if st["plan"] == "1":
        pl = c.cmd("PLACE")
        assert pl.startswith("PLACEMENT "), pl
        return fields(pl)
    if st["nga"] == "0":
        r = c.job("NGA speed=30")
        assert r.startswith(("DONE NGA", "FAIL NGA")), r
    elif st["sga"] == "0":
        r = c.job("SGA")
        assert r.startswith(("DONE SGA", "FAIL SGA")), r
    else:
        r = c.job("PACK")
        assert r.startswith("DONE PACK") and fields(r)["result"] == "place", r
    return None


def test_random_sigkill_loses_nothing_acknowledged(tmp_path):
    # RACS_FAULT_FRAME_MS per simulated camera frame (make soak: 1 ms, so more
    # kills land inside scans; make test: 0, the loaded machine oversleeps)
    cfg = tmp_path / "slow.yml"
    cfg.write_text(f"%YAML:1.0\nsim:\n  frame_ms: {float(os.environ.get('RACS_FAULT_FRAME_MS', '0'))}\n")
    ref_dir = tmp_path / "ref"
    ref = Racsd(ref_dir, cfg)
    c = ref.client()
    want = [cycle(c) for _ in range(CYCLES)]
    c.close()
    ref.close()
    assert all(w is not None for w in want)

    run = tmp_path / "run"
    rng = random.Random(20261212)
    d = Racsd(run, cfg)
    got = {}           # cycle -> PLACEMENT fields the robot received
    kills = 0
    state = {"d": d, "stop": False}
    lock = threading.Lock()

    def killer():
        nonlocal kills
        while kills < KILLS and not state["stop"]:
            time.sleep(rng.uniform(0.005, 0.15))
            with lock:
                p = state["d"].proc
                if state["stop"]:
                    return
                if p.poll() is None:
                    p.send_signal(signal.SIGKILL)
                    kills += 1
            while state["d"].proc is p and not state["stop"]:
                time.sleep(0.01)   # wait for the restart

    t = threading.Thread(target=killer, daemon=True)
    t.start()
    c = None
    deadline = time.monotonic() + 240
    placed = 0
    while placed < CYCLES:
        assert time.monotonic() < deadline, "no progress"
        try:
            if c is None:
                c = state["d"].client()
            pl = robot_step(c)
            if pl:
                got[int(pl["cycle"])] = pl
            placed = int(fields(c.cmd("STATUS"))["placed"])
        except (ConnectionError, OSError, AssertionError) as e:
            if isinstance(e, AssertionError) and state["d"].proc.poll() is None:
                raise
            if c:
                c.close()
            c = None
            if state["d"].proc.poll() is not None:
                state["d"].close()
                state["d"] = Racsd(run, cfg)     # restart on the same run directory
    with lock:
        state["stop"] = True
    t.join(timeout=5)
    c.close()
    rc, err = state["d"].term()
    state["d"].close()
    assert rc == 0, err
    assert kills >= 1
    committed = placements(run)
    assert sorted(committed) == list(range(1, CYCLES + 1))
    # every acknowledged placement is on disk as acknowledged ...
    for cyc, pl in got.items():
        for k in ("x_mm", "y_mm", "z_mm", "rz_deg"):
            m = re.search(rf"^robot_{k}: (\S+)$", committed[cyc], re.M)
            assert m and abs(float(m.group(1)) - float(pl[k])) <= 6e-4, (cyc, k, pl, committed[cyc])
    # ... and the interrupted run built the same charge as the uninterrupted one
    for i, w in enumerate(want, start=1):
        if i in got:
            assert got[i] == w, (i, got[i], w)
    print(f"random SIGKILL: {kills} kills, {CYCLES} placements, {len(got)} acknowledged to the robot, "
          f"{CYCLES - len(got)} committed with the reply lost (visible as last_placed_cycle)")


def wait_idle(c, tries=500):
    """STATUS until the cell is idle (up to tries x 10 ms); the last STATUS fields."""
    for _ in range(tries):
        st = fields(c.cmd("STATUS"))
        if st["state"] == "idle":
            break
        time.sleep(0.01)
    return st


def test_client_disconnects_mid_command_and_reconnects(tmp_path):
    run = tmp_path / "run"
    d = Racsd(run)
    try:
        c = d.client()
        c.send("NGA speed=30\n")
        c.close()                               # gone before the ACK
        c = d.client()
        st = wait_idle(c)
        assert st["state"] == "idle" and st["nga"] == "1", st   # the job finished and is kept
        assert c.job("SGA").startswith("DONE SGA")
        c.send("PACK\n")
        c.close()                               # gone while the planner runs
        c = d.client()
        st = wait_idle(c)
        assert st["plan"] == "1", st
        c.send("PLACE\n")
        c.close()                               # the PLACEMENT reply is lost
        c = d.client()
        st = fields(c.cmd("STATUS"))
        assert st["last_placed_cycle"] == "1" and st["placed"] == "1" and st["cycle"] == "2", st
        assert cycle(c) is not None             # and the next cycle runs normally
        c.close()
    finally:
        d.close()


def fill_cycles(d, limit=40):
    """Runs cycles until one fails; returns (good cycles, the failing reply, STATUS before it)."""
    c = d.client()
    n = 0
    for _ in range(limit):
        before = c.cmd("STATUS")
        for req in ("NGA speed=30", "SGA", "PACK"):
            r = c.job(req)
            if not r.startswith("DONE"):
                return n, r, before, c
            before = c.cmd("STATUS")
        r = c.cmd("PLACE")
        if not r.startswith("PLACEMENT"):
            return n, r, before, c
        n += 1
    return n, None, before, c


def check_full_disk_behaviour(d, run):
    n, failed, before, c = fill_cycles(d)
    assert failed is not None, "the disk never filled"
    assert ("space" in failed.lower() or "too large" in failed.lower()), failed
    after = c.cmd("STATUS")
    assert d.proc.poll() is None, "racsd died on a full disk"
    # the failing step left the committed state as it was
    strip = lambda s: {k: v for k, v in fields(s).items() if k not in ("state", "job")}
    assert strip(after) == strip(before), (before, after)
    assert not list(run.rglob("*.tmp")), "temporary files left behind"
    c.close()
    return n, failed


def test_disk_full_tmpfs(tmp_path):
    if os.geteuid() != 0:
        pytest.fail("mounting the small tmpfs needs root (make test runs as root; see test_disk_full_rlimit)")
    mnt = tmp_path / "small"
    mnt.mkdir()
    subprocess.run(["mount", "-t", "tmpfs", "-o", "size=300k", "tmpfs", str(mnt)], check=True)
    try:
        run = mnt / "run"
        d = Racsd(run)
        try:
            n, failed = check_full_disk_behaviour(d, run)
            rc, err = d.term()
            assert rc == 0, err
        finally:
            d.close()
        # room again: the same run directory resumes with every placement
        subprocess.run(["mount", "-o", "remount,size=20m", str(mnt)], check=True)
        d = Racsd(run)
        try:
            c = d.client()
            st = fields(c.cmd("STATUS"))
            assert int(st["placed"]) == n, (st, n)
            assert cycle(c) is not None
            c.close()
        finally:
            d.close()
        print(f"disk full (300 KiB tmpfs): {n} cycles, then '{failed[:90]}'; resumed after remount")
    finally:
        subprocess.run(["umount", "-l", str(mnt)], check=False)


def test_disk_full_rlimit(tmp_path):
    """The same without privileges: a 64 KiB file-size limit (writes fail with EFBIG)."""
    run = tmp_path / "run"

    def limit():
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (64 * 1024, 64 * 1024))

    args = [RACSD, *SIM_RIG, "-p", "0", "-r", str(run), "-l", "info"]
    proc = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, preexec_fn=limit)
    d = Racsd.__new__(Racsd)
    d.proc = proc
    m = re.search(r"listening on 127\.0\.0\.1:(\d+)", proc.stdout.readline())
    assert m, proc.stderr.read()
    d.port = int(m.group(1))
    try:
        n, failed = check_full_disk_behaviour(d, run)
    finally:
        d.close()
    d = Racsd(run)
    try:
        c = d.client()
        assert int(fields(c.cmd("STATUS"))["placed"]) == n
        c.close()
    finally:
        d.close()


def test_camera_stops_delivering_frames(tmp_path):
    """Every 3rd scan the simulated camera stalls: the job FAILs with the
    reason, the committed state is unchanged, the robot repeats the scan and
    the charge is the same as without stalls."""
    ref = Racsd(tmp_path / "ref")
    c = ref.client()
    want = [cycle(c) for _ in range(3)]
    c.close()
    ref.close()
    cfg = tmp_path / "stall.yml"
    cfg.write_text("%YAML:1.0\nsim:\n  camera_stall_every: 3\n")
    d = Racsd(tmp_path / "run", cfg)
    try:
        c = d.client()
        got, fails = [], 0
        while len(got) < 3:
            before = {k: v for k, v in fields(c.cmd("STATUS")).items() if k not in ("state", "job")}
            st = before
            if st["plan"] == "1":
                got.append(fields(c.cmd("PLACE")))
                continue
            req = "NGA speed=30" if st["nga"] == "0" else "SGA" if st["sga"] == "0" else "PACK"
            r = c.job(req)
            if r.startswith("FAIL"):
                fails += 1
                assert "camera stopped delivering frames" in r, r
                after = {k: v for k, v in fields(c.cmd("STATUS")).items() if k not in ("state", "job")}
                assert after == before, (before, after)
            assert fails < 20
        assert fails >= 2   # 3 cycles = 9 scans: every 3rd stalls
        assert got == want
        c.close()
    finally:
        d.close()
