"""A small crucible charged end to end: robot client -> racsd's cell (TCP,
§5.1) -> rendered frames -> peaks, triangulation, grids -> VTE packer ->
placement -> the virtual robot's physics. Checks that every planned placement
was executed (robot, racsd's run directory and the simulated world agree) and
that the density lies in the band the packer's own benchmark predicts."""
import glob
import json
import os
import subprocess
import sys

SRC = os.environ.get("RACS_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))

# docs/pack.md: 3-D whole-crucible lowest fit on the packer's own virtual
# crucible, 18": 57.91 %. The simulated cell adds what the virtual packer run
# does not have: physics (the nugget settles where the true surface is, not the
# belief), unseen upper halves, blind zones and random bulk fills; the band
# allows 20 points below and 5 above (docs/demo.md, "The end-to-end test").
BENCH_3D_PCT = 57.91
BAND = (BENCH_3D_PCT - 20, BENCH_3D_PCT + 5)


def test_small_crucible_is_charged_as_planned(tmp_path):
    out = tmp_path / "charge"
    cmd = [sys.executable, os.path.join(SRC, "scripts", "robot_client.py"),
           "--simcell", os.environ["RACS_SIMCELL"], "--fw-pty", os.environ["RACS_FW_PTY"],
           "--fw-elf", os.environ["RACS_FW_ELF"], "--crucible", "12", "--depth-mm", "140",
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
    assert BAND[0] <= s["density_pct"] <= BAND[1], s["density_pct"]
    for f in ("top_view.png", "side_section.png", "density_vs_height.png"):
        assert (out / f).stat().st_size > 1000
    assert "density_pct" in (out / "report.md").read_text()
