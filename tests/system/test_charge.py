"""A small crucible charged end to end: robot client -> racsd's cell (TCP,
§5.1) -> rendered frames -> peaks, triangulation, grids -> VTE packer ->
placement -> the virtual robot's rigid-body world (Bullet). One charge runs
every phase of §1.2: the bed poured in bulk, a ring of wall nuggets placed in
the annulus with its bulk centre fill, then the crown placed over the whole
crucible; at the end the charge is shaken for its reference density.

What is deterministic is asserted exactly: the bed is poured before any scan
and depends on the seed alone (the engine has a fixed step, fixed order, one
thread), every planned placement is executed, the phases and search spaces.
What passes through the scans is not exact on a loaded machine: a FRAME
record lost on the simulated serial link drops its camera frame (and can make
racsd refuse a scan, which the client repeats), so the map, the plans and the
charge after the bed can differ from run to run. Those figures are bounded by
margins measured over the runs below (docs/reliability.md, flake table):

  AMD EPYC, 2 cores shared with the other engineers' builds, tests and
  simulations, the arguments below, pours on the static charge: 20 runs
  (15 at load 1.6-18.6, 5 beside two busy loops of mine at load 7.5-13.8),
  each 77-201 s wall, 50-113 s CPU. All 20: bed 80 nuggets and 41.19 %
  (identical), every plan executed, 8-9 placed, 88-89 nuggets in the
  crucible; density 37.43-39.47 %, shaken 42.26-45.66 %, stickers 0-1,
  wall impulse 0-0.030 N s, median |rest - plan| 4.6-7.6 mm, at rest on
  >= 3 contacts 88.9-100 %. 19 passed; 1 (beside the busy loops, load
  13.8) placed no nugget that struck the wall, a wall impulse of 0, which
  the test then refused (> 0 was asserted; now >= 0, and the bottom's
  impulse, which includes the bed's landing, > 0); its other figures were
  inside every bound. 15 earlier runs (load 2.6-25) agree: density
  37.2-39.3 %, shaken 42.3-44.7 %, wall impulse 0.003-0.025 N s.
  The margins: about the measured spread again beyond each end.
  Re-measured after the renderer's noise table and the settle that puts its
  bodies to sleep at the time limit (AMD EPYC, 2 cores): 20 runs idle (load
  0.6-1.0, 20-24 s each) and 5 beside two busy loops (load 1.8-2.9, 24-27 s):
  25 of 25 passed; bed exact, 9 placed, density 37.76-40.30 %, shaken
  42.07-45.38 %, stickers 0-1, wall impulse 0.002-0.029 N s, median
  |rest - plan| 4.6-7.9 mm, at rest on >= 3 contacts 88.9-100 %, no settle
  at its time limit: inside the margins, which stay.
  Re-measured with the robot fetching the next nugget while the last one
  settles (PUT wait=0, REST; AMD EPYC Zen 3, 2 cores): 20 runs at load
  3.7-8.4 (a 36" charge, another engineer's builds and this test beside
  each other, 18-48 s each) and 5 beside two busy loops (RUNS_BUSY below):
  bed exact, 9 placed, density 39.53-41.11 %, shaken 42.91-46.19 %,
  stickers 0-1, wall impulse 0-0.018 N s, median |rest - plan| 3.1-7.3 mm,
  at rest on >= 3 contacts 88.9-100 %, no settle at its time limit. The
  density sits ~0.8 points higher than before (the plans differ: the first
  crown nugget is the wall-class one already held); the band's upper end
  moves from 41.5 to 42.5, about that spread again beyond the new maximum.
  Re-measured with the SGA's rays cast against the bodies' hulls (racs-simcell
  --sga-rays bodies, now the default; docs/demo.md "Renderer"; AMD EPYC Zen
  3, 2 cores): 20 runs at load 3.3-9.2 (a 36" charge and an 18" demo beside
  them, 15-66 s each): bed exact, 7-8 placed, density 37.03-41.05 %, shaken
  43.63-46.32 %, stickers 0, spilled 0, wall impulse 0.0019-0.044 N s in 19
  runs and 0.154 in one (a ring nugget that struck the wall), median
  |rest - plan| 5.72-10.77 mm, at rest on >= 3 contacts 85.7-100 %, no
  settle at its time limit. This seed's plans rest farther from plan than
  with the height-field renderer (3.1-7.9 mm; seeds 3-7 rest nearer with
  the bodies, docs/demo.md), so the rest bound moves from 10.5 to 13.5 mm
  (about half the spread beyond the maximum, as before) and the wall
  impulse's from 0.06 to 0.3 N s (twice the maximum, as before). Then 5
  runs beside two busy loops (load 1.3-2.7, 19-20 s each), with the spill
  and renderer assertions: 5 passed; 7 placed, density 39.29-40.22 %,
  shaken 43.89-45.25 %, stickers 0, spilled 0, wall impulse
  0.0009-0.004 N s, median |rest - plan| 5.59-5.72 mm.
"""
import glob
import json
import os
import re
import subprocess
import sys

SRC = os.environ.get("RACS_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))

# An 8" crucible 125 mm deep with a 20 mm bed and a 40 mm annulus: the
# smallest charge that has a ring, its centre fill and a crown (the crown
# starts 10 cm below the rim, §1.2), ~100 bodies in the engine.
ARGS = ["--crucible", "8", "--depth-mm", "125", "--bed-mm", "20", "--annulus", "40", "--nuggets", "12",
        "--ring", "4", "--crown", "4", "--seed", "2", "--shake-s", "1", "--quiet"]
BED_DROPPED, BED_DENSITY_PCT = 80, 41.19          # exact: seed 2, the same on every run
# margins over the 20 runs measured above
DENSITY_BAND = (35.0, 42.5)
SHAKEN_MAX = 49.0
STICKERS_MAX = 4
WALL_IMPULSE_MAX_NS = 0.3
REST_MEDIAN_MAX_MM = 13.5
SETTLED_MIN_PCT = 75.0


def test_small_crucible_is_charged_as_planned(tmp_path):
    out = tmp_path / "charge"
    cmd = [sys.executable, os.path.join(SRC, "scripts", "robot_client.py"),
           "--simcell", os.environ["RACS_SIMCELL"], "--fw-pty", os.environ["RACS_FW_PTY"],
           "--fw-elf", os.environ["RACS_FW_ELF"], "--out", str(out)] + ARGS
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=400)
    assert r.returncode == 0, r.stdout + r.stderr
    s = json.load(open(out / "summary.json"))
    # every planned placement was executed: the robot's PLACEMENTs, its PUTs on
    # the virtual robot, racsd's placement files and racsd's own count agree
    # the bounded figures, for the margins' measurement (pytest -s / ctest -V show it)
    print("charge figures:", json.dumps({k: s[k] for k in ("density_pct", "shaken_density_pct", "stickers", "wall_impulse_max_ns",
                                                           "settled_3contacts_pct", "nuggets_placed", "settle_timeouts", "spilled")},
                                        sort_keys=True), s["rest_minus_plan_abs_mm"]["median"])
    assert s["completed"] and s["phase_reached"] == "crown" and s["crown_nuggets"] == 4, s
    n = s["nuggets_placed"]
    assert s["planned_placements"] == s["executed_placements"] == s["racsd_placement_files"] == n
    assert (" placed=%d " % n) in s["racsd_status"]
    cycles = json.load(open(out / "cycles.json"))
    placed = [c for c in cycles if c["result"] == "placed"]
    files = sorted(glob.glob(str(out / "run" / "cycles" / "*" / "placement.yml")),
                   key=lambda f: int(os.path.basename(os.path.dirname(f))))
    assert [int(os.path.basename(os.path.dirname(f))) for f in files] == [c["cycle"] for c in placed]
    # the rings' nuggets were planned in the annulus, the crown's over the whole crucible
    space = {int(os.path.basename(os.path.dirname(f))): re.search(r"\nsearch_space: *(\w+)", open(f).read()).group(1)
             for f in files}
    phase = {c["cycle"]: c["phase"] for c in placed}
    assert all(space[c] == ("whole" if p == "crown" else "annulus") for c, p in phase.items()), (space, phase)
    assert sum(p == "crown" for p in phase.values()) == 4 and sum(p == "ring" for p in phase.values()) >= 1
    # the vision stages really ran on rendered frames
    assert all(c["nga_frames"] > 50 and c["sga_frames"] > 10 for c in placed)
    assert s["extraction_s_median"] > 0 and s["planning_s_median"] > 0
    # the bed: poured before any scan, from the seed alone
    events = json.load(open(out / "events.json"))
    assert events[0] == {"event": "bed", "level": 20.0, "dropped": BED_DROPPED}, events[0]
    assert s["bed_density_pct"] == BED_DENSITY_PCT, s["bed_density_pct"]
    assert s["physics_engine"].startswith("Bullet "), s["physics_engine"]
    # the ring's centre fill is requested; in this small crucible on the static
    # pours it finds the centre already at the ring's level (0 dropped in 8 of 8
    # runs), so the bodies are the bed and the placed nuggets at least
    assert s["bulk_fills"] >= 1 and s["nuggets_in_crucible"] >= BED_DROPPED + n
    # crucible protection: nuggets resting with a face on the wall, the peak
    # impulses. The wall's is 0 in a run where no nugget strikes the wall (the
    # bed keeps clear of it, and 1 of the measured runs placed no nugget
    # against it); the bottom's includes the bed's landing, which every run has.
    assert 0 <= s["stickers"] <= STICKERS_MAX, s["stickers"]
    # the crown stays 75 mm under this crucible's lip: nothing can roll over it
    assert s["spilled"] == 0 and sum(s["spilled_by_origin"].values()) == 0, (s["spilled"], s["spilled_by_origin"])
    assert s["sga_rays"] == "bodies", s["sga_rays"]
    assert 0 <= s["wall_impulse_max_ns"] < WALL_IMPULSE_MAX_NS, s["wall_impulse_max_ns"]
    assert s["bottom_impulse_max_ns"] > 0, s["bottom_impulse_max_ns"]
    # the charge after the bed, within the margins of the 20 runs
    assert DENSITY_BAND[0] <= s["density_pct"] <= DENSITY_BAND[1], s["density_pct"]
    assert s["density_pct"] < s["shaken_density_pct"] <= SHAKEN_MAX, (s["density_pct"], s["shaken_density_pct"])
    assert 0 < s["placed_volume_fraction"] < 1
    # physics: the nuggets rest near where they were planned, at rest on >= 3 contacts
    assert s["rest_minus_plan_abs_mm"]["median"] < REST_MEDIAN_MAX_MM, s["rest_minus_plan_abs_mm"]
    assert s["settled_3contacts_pct"] >= SETTLED_MIN_PCT, s["settled_3contacts_pct"]
    for f in ("top_view.png", "side_section.png", "density_vs_height.png"):
        assert (out / f).stat().st_size > 1000
    md = (out / "report.md").read_text()
    assert all(k in md for k in ("density_pct", "shaken_density_pct", "stickers", "wall_impulse_max_ns", "physics_engine"))
