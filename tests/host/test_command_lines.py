"""The command lines of racsd, racs-calib (and its subcommands) and
racs-simcell (CLI11, docs/racsd.md "Command lines"): --help and --version
everywhere (exit 0, stdout), --opt=value and --opt value alike, and a usage
error -- unknown option, missing or bad value -- exits 2 naming the option."""
import os
import subprocess

import pytest

RACSD = os.environ.get("RACSD", "build/bin/racsd")
RACS_CALIB = os.environ.get("RACS_CALIB", "build/bin/racs-calib")
SIMCELL = os.environ.get("RACS_SIMCELL", "build/bin/racs-simcell")
SUBCOMMANDS = ["intrinsics", "robot", "laser-plane", "galvo", "stepblock"]


def run(*args):
    return subprocess.run(list(args), capture_output=True, text=True, timeout=30)


@pytest.mark.parametrize("cmd", [[RACSD], [SIMCELL], [RACS_CALIB]] + [[RACS_CALIB, s] for s in SUBCOMMANDS])
def test_help_and_version_everywhere(cmd):
    h = run(*cmd, "--help")
    assert h.returncode == 0 and "Usage: " in h.stdout and h.stderr == "", (cmd, h.stderr)
    v = run(*cmd, "--version")
    name = os.path.basename(cmd[0])
    assert v.returncode == 0 and v.stdout.startswith(name + " ") and "libracs" in v.stdout, (cmd, v.stdout)


@pytest.mark.parametrize("args,said", [
    ([RACS_CALIB, "intrinsics", "--images", "x", "--square", "abc"], "--square: must be a positive number of mm, not 'abc'"),
    ([RACS_CALIB, "intrinsics", "--images=x", "--square=-3"], "--square"),
    ([RACS_CALIB, "intrinsics", "--images", "x", "--board", "9by6"], "--board wants WxH"),
    ([RACS_CALIB, "intrinsics"], "--images is required"),
    ([RACS_CALIB, "robot", "--in", "x", "--name", "tcp"], "--name"),
    ([RACS_CALIB, "laser-plane", "--channel=5"], "--channel"),
    ([RACS_CALIB, "fly"], "fly"),
    ([RACS_CALIB], "A subcommand is required"),
    ([SIMCELL, "--fw-elf", "e", "--fw-pty", "p", "--crucible", "abc"], "--crucible"),
    ([SIMCELL, "--fw-elf=e", "--fw-pty=p", "--fps=0"], "--fps"),
    ([SIMCELL, "--crucible", "18"], "--fw-elf is required"),
    ([SIMCELL, "--fw-elf", "e", "--fw-pty", "p", "--port", "-1"], "--port"),
    ([SIMCELL, "--fw-elf", "e", "--fw-pty", "p", "--engine", "nope=1"], "not an engine setting: nope=1"),
    ([SIMCELL, "--fw-elf", "e", "--fw-pty", "p", "--engine=step_s"], "not an engine setting: step_s"),
    ([SIMCELL, "--fw-elf=e", "--fw-pty=p", "--engine=step_s=fast"], "not an engine setting: step_s=fast"),
    ([SIMCELL, "--fw-elf=e", "--fw-pty=p", "--engine=settle_max_s=0"], "settle_max_s must be in (0, 60] s: settle_max_s=0"),
    ([SIMCELL, "--fw-elf=e", "--fw-pty=p", "--sga-rays=hulls"], "--sga-rays: hulls not in {bodies,field}"),
    ([RACSD, "--port=abc"], "--port"),
    ([RACSD, "--log-level", "loud"], "--log-level"),
    ([RACSD, "--config"], "--config"),
])
def test_usage_errors_exit_2_and_name_the_option(args, said):
    r = run(*args)
    assert r.returncode == 2 and said in r.stderr, (args, r.returncode, r.stderr)


def test_runtime_errors_exit_1(tmp_path):
    # the command line is fine, the work fails: 1, with the reason
    r = run(RACS_CALIB, "robot", "--in=%s" % (tmp_path / "missing.yml"))
    assert r.returncode == 1 and "cannot read" in r.stderr, r.stderr
    r = run(RACS_CALIB, "intrinsics", "--images", str(tmp_path))
    assert r.returncode == 1 and "no images" in r.stderr, r.stderr


def test_racsd_refuses_sim_settings_outside_the_sim_section(tmp_path):
    # the simulated rig's settings are its own `sim:` section, read only for `rig: sim`
    old = tmp_path / "old.yml"
    old.write_text("%YAML:1.0\nrig: sim\nsim_frame_ms: 10\n")
    r = run(RACSD, "-c", str(old), "--print-config")
    assert r.returncode == 2 and "'sim_frame_ms' is a setting of the simulated rig" in r.stderr, r.stderr
    assert "'sim:' with '  frame_ms: VALUE'" in r.stderr, r.stderr
    hw = tmp_path / "hw.yml"
    hw.write_text("rig: hardware\nserial_device: /dev/null\nnga_camera: folder:x\nsga_camera: folder:x\n"
                  "nga_intrinsics: a.yml\nsga_intrinsics: b.yml\nsim:\n  seed: 3\n")
    r = run(RACSD, "-c", str(hw), "--print-config")
    assert r.returncode == 2 and "hw.yml' line 8: the 'sim:' section configures the simulated rig" in r.stderr, r.stderr
    assert "rig: hardware" in r.stderr, r.stderr
    bad = tmp_path / "bad.yml"
    bad.write_text("rig: sim\nsim:\n  frame_ms: fast\n")
    r = run(RACSD, "-c", str(bad), "--print-config")
    assert r.returncode == 2 and "line 3: sim: frame_ms must be a number in [0, 1000], not 'fast'" in r.stderr, r.stderr
    good = tmp_path / "good.yml"
    good.write_text("rig: sim\nsim:\n  frame_ms: 5\n  seed: 2\n")
    r = run(RACSD, "-c", str(good), "--print-config")
    assert r.returncode == 0 and "sim_" not in r.stdout and "frame_ms" not in r.stdout, r.stdout
