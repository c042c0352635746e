"""`pip install ./bindings/python` in a fresh virtualenv builds and bundles libracs."""
import os
import subprocess
import sys
import venv
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def test_pip_install_into_fresh_venv(tmp_path):
    env_dir = tmp_path / "venv"
    venv.EnvBuilder(with_pip=True).create(env_dir)
    py = env_dir / "bin" / "python"
    env = {k: v for k, v in os.environ.items() if k not in ("RACS_LIBRARY", "PYTHONPATH")}
    r = subprocess.run([str(py), "-m", "pip", "install", "-q", "--disable-pip-version-check",
                        str(ROOT / "bindings" / "python")], env=env, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr[-2000:]
    # Run from an unrelated folder so the checkout's package cannot be imported by accident.
    code = ("import racs, racs._native as n, pathlib; "
            "p = pathlib.Path(n.lib._name); "
            "assert p.parent == pathlib.Path(racs.__file__).parent, p; "
            "print(racs.__version__, racs.library_version())")
    r = subprocess.run([str(py), "-c", code], env=env, cwd=tmp_path, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    version = (ROOT / "bindings/python/racs/_version.py").read_text().split('"')[1]
    assert r.stdout.split() == [version, version]
