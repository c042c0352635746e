"""A small crucible charged end to end: robot client -> racsd's cell (TCP,
§5.1) -> rendered frames -> peaks, triangulation, grids -> VTE packer ->
placement -> the virtual robot's physics. Checks that every planned placement
was executed (robot, racsd's run directory and the simulated world agree) and
that the density lies in the band the packer's own benchmark predicts."""
import glob
import json
import os
import statistics
import subprocess
import sys

SRC = os.environ.get("RACS_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
sys.path.insert(0, os.path.join(SRC, "bindings", "python"))

CRUCIBLE_IN, DEPTH_MM, CELL_MM = 12, 140.0, 2.0
SEEDS = 5


def packer_prediction():
    """The packer's own benchmark for this crucible: racs_pack_sim's 3-D fill
    (appendix H nuggets presented one by one, lowest fit, the cell's 2 mm
    resolution, no wrist) of the same 12" x 140 mm crucible, over SEEDS
    seeds: mean density and its seed-to-seed standard deviation."""
    import racs
    d = []
    for seed in range(1, SEEDS + 1):
        sim = racs.PackSimulation("nuggets", seed=seed, bin_width_mm=CRUCIBLE_IN * 25.4, bin_height_mm=DEPTH_MM,
                                  max_items=4000, cell_mm=CELL_MM, cost="lowest", dh_mm=0)
        sim.run()
        d.append(sim.stat("density_pct"))
    return statistics.mean(d), statistics.stdev(d)


def predicted_band(mu, sigma, placed_fraction, bulk_pct):
    """The charge is part packed (the placed nuggets' volume fraction f, at
    the packer's predicted density mu) and part poured in bulk (at the
    density the bed reached on its own, measured in the same run). Volumes
    add, so the predicted density is 1 / (f / mu + (1 - f) / bulk). The
    tolerance is the packer's own 3 sigma, not shrunk by f, which leaves the
    bulk share's scatter room (docs/demo.md)."""
    f = placed_fraction
    pred = 1.0 / (f / mu + (1.0 - f) / bulk_pct)
    return pred, (pred - 3 * sigma, pred + 3 * sigma)


def test_small_crucible_is_charged_as_planned(tmp_path):
    out = tmp_path / "charge"
    cmd = [sys.executable, os.path.join(SRC, "scripts", "robot_client.py"),
           "--simcell", os.environ["RACS_SIMCELL"], "--fw-pty", os.environ["RACS_FW_PTY"],
           "--fw-elf", os.environ["RACS_FW_ELF"], "--crucible", str(CRUCIBLE_IN), "--depth-mm", str(DEPTH_MM),
           "--nuggets", "8", "--ring", "8", "--seed", "2", "--quiet", "--out", str(out)]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=220)
    assert r.returncode == 0, r.stdout + r.stderr
    s = json.load(open(out / "summary.json"))
    # every planned placement was executed: the robot's PLACEMENTs, its PUTs on
    # the virtual robot, racsd's placement files and racsd's own count agree
    assert s["nuggets_placed"] == 8
    assert s["planned_placements"] == s["executed_placements"] == s["racsd_placement_files"] == 8
    assert " placed=8 " in s["racsd_status"]
    cycles = json.load(open(out / "cycles.json"))
    placed = [c for c in cycles if c["result"] == "placed"]
    files = sorted(glob.glob(str(out / "run" / "cycles" / "*" / "placement.yml")))
    assert [int(os.path.basename(os.path.dirname(f))) for f in files] == [c["cycle"] for c in placed]
    # the vision stages really ran on rendered frames
    assert all(c["nga_frames"] > 50 and c["sga_frames"] > 10 for c in placed)
    assert s["extraction_s_median"] > 0 and s["planning_s_median"] > 0
    # the charge: bed + wall ring + bulk centre, density in the predicted band
    assert s["bulk_fills"] >= 1 and s["nuggets_in_crucible"] > 100
    mu, sigma = packer_prediction()
    assert 50 < mu < 70 and 0 < sigma < 5, (mu, sigma)
    assert 0 < s["placed_volume_fraction"] < 1 and 30 < s["bed_density_pct"] < 70
    pred, band = predicted_band(mu, sigma, s["placed_volume_fraction"], s["bed_density_pct"])
    assert band[0] <= s["density_pct"] <= band[1], (s["density_pct"], pred, band, mu, sigma)
    # physics: the nuggets rest where they were planned (the TCP within a few
    # mm of the plan, most often), each over >= 3 contacts. The median of the 8
    # placements is not deterministic (the settle follows the rendered scans'
    # timing): 3.4-6.2 mm in 20 runs (load ~2, two at a time), but 8.03, 9.2 and
    # 9.59 mm in three fresh-clone runs, where an 8 mm bound failed. 12 mm is
    # 1.25x the largest seen and still fails a plan half a nugget (~20 mm) off.
    assert s["rest_minus_plan_abs_mm"]["median"] < 12, s["rest_minus_plan_abs_mm"]
    assert s["settled_3contacts_pct"] >= 75, s["settled_3contacts_pct"]
    for f in ("top_view.png", "side_section.png", "density_vs_height.png"):
        assert (out / f).stat().st_size > 1000
    assert "density_pct" in (out / "report.md").read_text()


def test_crown_is_packed_over_the_whole_crucible(tmp_path):
    """§1.2's last phase: from 10 cm below the rim (in this shallow crucible
    the bed reaches it after one ring) the crown's nuggets are planned over
    the whole crucible (PACK space=whole), the rings' in the annulus; racsd
    records the space of every plan, and every crown placement is executed."""
    import re
    out = tmp_path / "crown"
    cmd = [sys.executable, os.path.join(SRC, "scripts", "robot_client.py"),
           "--simcell", os.environ["RACS_SIMCELL"], "--fw-pty", os.environ["RACS_FW_PTY"],
           "--fw-elf", os.environ["RACS_FW_ELF"], "--crucible", str(CRUCIBLE_IN), "--depth-mm", str(DEPTH_MM),
           "--crown", "6", "--seed", "2", "--quiet", "--out", str(out)]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=220)
    assert r.returncode == 0, r.stdout + r.stderr
    s = json.load(open(out / "summary.json"))
    assert s["completed"] and s["phase_reached"] == "crown" and s["crown_nuggets"] == 6, s
    assert s["planned_placements"] == s["executed_placements"] == s["racsd_placement_files"] == s["nuggets_placed"]
    phase = {c["cycle"]: c["phase"] for c in json.load(open(out / "cycles.json")) if c["result"] == "placed"}
    space = {}
    for f in glob.glob(str(out / "run" / "cycles" / "*" / "placement.yml")):
        space[int(os.path.basename(os.path.dirname(f)))] = re.search(r"\nsearch_space: *(\w+)", open(f).read()).group(1)
    assert sorted(space) == sorted(phase)
    assert all(space[c] == ("whole" if p == "crown" else "annulus") for c, p in phase.items()), (space, phase)
    assert sum(p == "crown" for p in phase.values()) == 6 and sum(p == "ring" for p in phase.values()) >= 1
    assert s["settled_3contacts_pct"] >= 75, s["settled_3contacts_pct"]
