"""The lab scripts in bindings/python/examples run, write their figures, and
print tables whose numbers hold what the thesis and the issues claim."""
import csv
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "bindings" / "python" / "examples"


def run_example(name, out, *extra):
    env = dict(os.environ, MPLBACKEND="Agg")
    r = subprocess.run([sys.executable, str(EXAMPLES / name), "--quick", "--out", str(out), *extra],
                       env=env, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr[-3000:]
    return r.stdout


def read_csv(path):
    with open(path) as f:
        return list(csv.reader(f))


def is_png(path):
    return path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_peak_accuracy_script(tmp_path):
    out = run_example("peak_accuracy.py", tmp_path)
    assert "best / CRLB" in out
    assert is_png(tmp_path / "peak_accuracy.png")
    rows = read_csv(tmp_path / "peak_accuracy.csv")
    header, body = rows[0], rows[1:]
    table = {r[0]: [float(x) for x in r[1:]] for r in body}
    crlb = table.pop("CRLB")
    assert set(table) == {"cog", "gauss3", "parabola3", "br4", "br8", "fir", "saturation"}
    # The goal: for sigma in {1,2,3,4} px the best detector is within 1.3x the bound
    # (the quick run has fewer samples, so allow 1.45x here).
    for i, h in enumerate(header[1:]):
        if h == "sigma=0.5":
            continue
        best = min(v[i] for v in table.values())
        assert best <= 1.45 * crlb[i], (h, best, crlb[i])
        assert best >= 0.7 * crlb[i], "below the Cramer-Rao bound: the error measure is broken"
    # 3-point estimators turn noise-limited on wide stripes (Naidu & Fisher).
    assert table["gauss3"][-1] > 3 * table["fir"][-1]


def test_appendix_e_script(tmp_path):
    run_example("appendix_e_resolution.py", tmp_path)
    assert is_png(tmp_path / "appendix_e.png")
    rows = read_csv(tmp_path / "appendix_e.csv")[1:]
    assert len(rows) == 12
    for system, quantity, thesis, ours, diff in rows:
        # Every entry rounds to the table's printed digits (half a unit of the last digit).
        digits = len(thesis.split(".")[1]) if "." in thesis else 0
        assert abs(float(ours) - float(thesis)) <= 0.5 * 10 ** -digits + 1e-9, (system, quantity, thesis, ours)
