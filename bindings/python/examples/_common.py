"""Shared bits of the lab scripts: argument parsing, output folder, table printing."""
from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

# Run from a checkout without installing: python bindings/python/examples/X.py
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import matplotlib  # noqa: E402

matplotlib.use(os.environ.get("MPLBACKEND", "Agg"))


def parse_args(description: str) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=description)
    p.add_argument("--out", default="lab-out", help="folder for PNG figures and CSV tables (default: lab-out)")
    p.add_argument("--quick", action="store_true", help="a short run with fewer samples (for tests)")
    p.add_argument("--seed", type=int, default=1, help="random seed (default 1)")
    a = p.parse_args()
    Path(a.out).mkdir(parents=True, exist_ok=True)
    return a


def print_table(header: list[str], rows: list[list], path: Path | None = None) -> None:
    """Print an aligned text table; also write it as CSV when path is given."""
    cells = [[str(h) for h in header]] + [[f"{c:.4g}" if isinstance(c, float) else str(c) for c in r] for r in rows]
    widths = [max(len(r[i]) for r in cells) for i in range(len(header))]
    for k, r in enumerate(cells):
        print("  ".join(c.rjust(w) for c, w in zip(r, widths)))
        if k == 0:
            print("  ".join("-" * w for w in widths))
    if path is not None:
        path.write_text("\n".join(",".join(r) for r in cells) + "\n")
