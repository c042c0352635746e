"""A run that stops on an error still writes its report (issue 9): the
camera is stopped on purpose (the sim port's CAMERA state=stop, through the
robot client's --fail-camera-after) before the SGA of the cycle after the
second placement; the SGA and its global retry fail, the client stops, and
summary.json says completed: false with the error, the placed count, and the
figures and report.md show what was charged so far.

The bed is poured before any scan from the seed alone, so it is asserted
exactly (121 nuggets, 36.47 %), and so are the bodies (the bed and the two
placed nuggets: the ring of 8 is not closed, so no centre fill). The rest is
exact by the procedure. Measured on the rigid-body world (AMD EPYC, 2 cores
shared with the other engineers' builds and simulations): see
docs/reliability.md, "Tests that must not flake"."""
import json
import os
import subprocess
import sys

SRC = os.environ.get("RACS_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
BED_DROPPED, BED_DENSITY_PCT = 121, 36.47          # exact: seed 2, the same on every run


def test_a_failed_run_writes_its_report(tmp_path):
    out = tmp_path / "fail"
    cmd = [sys.executable, os.path.join(SRC, "scripts", "robot_client.py"),
           "--simcell", os.environ["RACS_SIMCELL"], "--fw-pty", os.environ["RACS_FW_PTY"],
           "--fw-elf", os.environ["RACS_FW_ELF"], "--crucible", "12", "--depth-mm", "140",
           "--nuggets", "8", "--ring", "8", "--bed-mm", "20", "--shake-s", "0", "--seed", "2", "--quiet", "--out", str(out),
           "--fail-camera-after", "2"]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=200)
    assert r.returncode == 1, r.stdout + r.stderr          # a failed run is not a success
    s = json.load(open(out / "summary.json"))
    assert s["completed"] is False
    assert "FAIL SGA" in s["error"] and "camera" in s["error"], s["error"]
    assert s["nuggets_placed"] == 2 and s["planned_placements"] == s["executed_placements"] == 2, s
    assert s["racsd_placement_files"] == 2 and " placed=2 " in s["racsd_status"], s["racsd_status"]
    assert s["phase_reached"] == "ring" and s["density_pct"] > 0
    events = json.load(open(out / "events.json"))
    assert events[0] == {"event": "bed", "level": 20.0, "dropped": BED_DROPPED}, events[0]
    assert s["bed_density_pct"] == BED_DENSITY_PCT, s["bed_density_pct"]
    assert s["bulk_fills"] == 0 and s["nuggets_in_crucible"] == BED_DROPPED + 2, s
    # the stopped camera fails the SGA and each of the client's three global retries
    assert s["sga_retries"] >= 3 and events[-1]["event"] == "sga_retry" and "camera" in events[-1]["reply"], events[-3:]
    for f in ("top_view.png", "side_section.png", "density_vs_height.png"):
        assert (out / f).stat().st_size > 1000
    md = (out / "report.md").read_text()
    assert "stopped on an error" in md and "FAIL SGA" in md
    assert "run stopped after 2 placed" in r.stdout, r.stdout
    # the cell is gone: no racs-simcell or fw_pty of this run is left behind
    ps = subprocess.run(["ps", "-eo", "args"], capture_output=True, text=True).stdout
    assert str(out) not in ps, ps
