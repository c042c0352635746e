"""racs-simcell's sim port speaks the robot protocol's grammar through the
same line reader and field parser as racsd's port (cell/protocol.h): bad
values get a clear error reply and change nothing; the port stays usable."""
import contextlib
import os
import subprocess
import sys
from pathlib import Path

SRC = Path(os.environ.get("RACS_SOURCE_DIR", Path(__file__).resolve().parents[2]))
sys.path.insert(0, str(SRC / "bindings" / "python"))
from racs.robot import LineConnection, fields  # noqa: E402


@contextlib.contextmanager
def simcell(tmp_path, *args):
    """racs-simcell on a new run directory; yields its first stdout line (the ports)."""
    cmd = [os.environ["RACS_SIMCELL"], "--fw-elf=" + os.environ["RACS_FW_ELF"], "--fw-pty", os.environ["RACS_FW_PTY"],
           *args, "-r", str(tmp_path / "run")]
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        first = p.stdout.readline()
        assert "listening" in first, first + p.stderr.read()
        yield first
    finally:
        p.kill()
        p.wait(10)
        p.stdout.close()
        p.stderr.close()


def test_sim_port_refuses_bad_values_clearly(tmp_path):
    with simcell(tmp_path, "--crucible", "12", "--depth-mm", "140") as first:
        arm = LineConnection(int(fields(first)["sim_port"]), timeout=60)
        bad = {
            "PUT x=abc y=0 z=0 rz=0": "ERR text=\"x must be a plain decimal number, not 'abc'\"",
            "PUT x=1e3 y=0 z=0 rz=0": "ERR text=\"x must be a plain decimal number, not '1e3'\"",
            "PUT x=0 y=0 z=0": "ERR text=\"PUT needs rz=NUMBER\"",
            "PUT\tx=0 y=0 z=0 rz=0": "ERR text=\"control or non-ASCII byte in the line (fields are separated by spaces)\"",
            "GRASP kind=wall kind=crown": "ERR text=\"argument 'kind' appears more than once\"",
            "GRASP kind=sideways": "ERR GRASP text=\"kind must be wall or crown\"",
            "BULK region=bed level=+3": "ERR text=\"level must be a plain decimal number, not '+3'\"",
            "BULK region=bed level=3 max=2.5": "ERR BULK text=\"max must be a whole number in [0, 1000000]\"",
            "BULK region=bed level=3 live=-1": "ERR BULK text=\"live must be in [0, 1000] mm\"",
            "BULK region=bed level=3 live=x": "ERR text=\"live must be a plain decimal number, not 'x'\"",
            "CAMERA state": "ERR text=\"argument 'state' is not key=value\"",
            "": "ERR text=\"empty line\"",
            "REFERENCE": "ERR REFERENCE text=\"no reference is computed (racs-simcell --reference-level-mm)\"",
            "LEVEL density=2": "ERR LEVEL text=\"density must be 0 or 1\"",
            "LEVEL density=yes": "ERR text=\"density must be a plain decimal number, not 'yes'\"",
        }
        before = arm.cmd("LEVEL")
        for line, want in bad.items():
            assert arm.cmd(line) == want, line
        arm.send("X" * 5000 + "\n")
        assert arm.line().startswith("ERR text=\"line longer than")
        assert arm.cmd("LEVEL") == before                      # nothing changed
        # density=0: the same levels without the density (which walks every body)
        lean = fields(arm.cmd("LEVEL density=0"))
        assert "density_pct" not in lean and lean == {k: v for k, v in fields(before).items() if k != "density_pct"}
        assert arm.cmd("GRASP kind=wall\r").startswith("OK GRASP id=")   # CRLF, and the port still works
        arm.close()


def test_reference_is_the_population_poured_and_shaken_beside_the_charge(tmp_path):
    """--reference-level-mm pours the same population into a crucible of its own
    on a thread of its own and shakes it; REFERENCE waits for it. The port
    answers other commands meanwhile (the charge goes on)."""
    with simcell(tmp_path, "--crucible", "8", "--depth-mm", "120", "--reference-level-mm", "30",
                 "--reference-shake-s", "0.5") as first:
        arm = LineConnection(int(fields(first)["sim_port"]), timeout=600)
        assert fields(arm.cmd("LEVEL"))["nuggets"] == "0"     # the charge's world is not the reference's
        r = fields(arm.cmd("REFERENCE"))
        assert int(r["nuggets"]) > 20 and float(r["level_mm"]) == 30.0 and float(r["shake_s"]) == 0.5
        # poured to 30 mm: a bowl's loose pour; the shake compacts it (never loosens it by more than noise)
        assert 25 < float(r["poured_pct"]) < 60 and float(r["shaken_pct"]) > float(r["poured_pct"]) - 1, r
        assert fields(arm.cmd("LEVEL"))["nuggets"] == "0"
        arm.close()


def test_put_without_waiting_rests_exactly_as_a_waited_put(tmp_path):
    """PUT wait=0 answers at the release and the engine settles the nugget
    while the port goes on (the robot fetches the next one); REST then gives
    where it came to rest: exactly what a waited PUT of the same nugget on the
    same world gives (one world, stepped by one thread at a time). A PUT while
    one still settles is refused and keeps the held nugget."""
    poses = [(30, 0, 200, 0), (-40, 20, 200, 45), (0, -50, 200, 90), (10, 45, 200, 30)]
    rests = {}
    for mode in ("wait", "overlap"):
        (tmp_path / mode).mkdir()
        with simcell(tmp_path / mode, "--crucible", "12", "--depth-mm", "140") as first:
            arm = LineConnection(int(fields(first)["sim_port"]), timeout=120)
            assert arm.cmd("BULK region=bed level=15").startswith("OK BULK dropped=")
            assert arm.cmd("REST") == "ERR REST text=\"no placement is settling (PUT wait=0 first)\""
            assert arm.cmd("GRASP kind=wall").startswith("OK GRASP id=")
            got = []
            for k, (x, y, z, rz) in enumerate(poses):
                put = "PUT x=%g y=%g z=%g rz=%g" % (x, y, z, rz)
                if mode == "wait":
                    r = fields(arm.cmd(put))
                    if k + 1 < len(poses):
                        assert arm.cmd("GRASP kind=wall").startswith("OK GRASP id=")
                else:
                    r = fields(arm.cmd(put + " wait=0"))
                    assert r["settling"] == "1" and "tilt_deg" not in r and "contact_z" in r, r
                    del r["settling"]
                    if k + 1 < len(poses):
                        g = fields(arm.cmd("GRASP kind=wall"))    # the next nugget, during the settle
                        assert arm.cmd(put + " wait=0") == "ERR PUT text=\"the last placement is still settling: REST first\""
                    r.update(fields(arm.cmd("REST")))
                    assert arm.cmd("REST").startswith("ERR REST text=\"no placement is settling")
                    if k + 1 < len(poses):
                        assert arm.cmd("CAMERA").startswith("OK CAMERA")   # the port still works
                got.append(r)
            if mode == "overlap":   # the refused PUT kept the nugget: the last one placed is the last grasped
                assert got[-1]["id"] == g["id"]
            rests[mode] = got
            assert arm.cmd("PUT x=0 y=0 z=200 rz=0 wait=2") == "ERR PUT text=\"wait must be 0 or 1\""
            rests[mode + "_level"] = arm.cmd("LEVEL")
            arm.close()
    assert rests["overlap"] == rests["wait"]
    assert rests["overlap_level"] == rests["wait_level"]
    assert all(float(r["tilt_deg"]) >= 0 and int(r["steps"]) > 0 for r in rests["wait"])
