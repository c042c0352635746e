#!/usr/bin/env python3
"""The appendix E resolution table, recomputed from its design parameters.

Eqs. 2-9 and 2-10 (dX, dY = R / pixels; dZ = W tan(alpha) / pixels) applied
to the NGA and SGA parameters of appendix E, lab and factory, beside the
thesis' printed values. docs/geometry.md derives why the factory SGA entries
at B need an 11.1 in crown instead of the one the table implies.

    python bindings/python/examples/appendix_e_resolution.py --out lab-out
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from _common import parse_args, print_table

import matplotlib.pyplot as plt  # noqa: E402
import racs  # noqa: E402

IN = 25.4
DEG = math.pi / 180


def nga(h_in, gamma_deg, alpha_deg, pixels):
    w = racs.fov_width(h_in * IN, gamma_deg * DEG)
    return racs.resolution_z(w, alpha_deg * DEG, pixels), racs.resolution_xy(w, pixels)


def main() -> None:
    a = parse_args(__doc__.splitlines()[0])
    rows = []
    # NGA (Figure E-2): h = 10 in; lab gamma 21, alpha 70, 500 px; factory gamma 12, alpha 84, 1000 px.
    for name, g, al, px, z_t, xy_t in (("NGA lab", 21, 70, 500, 1.07, 0.39),
                                       ("NGA factory", 12, 84, 1000, 1.03, 0.11)):
        z, xy = nga(10, g, al, px)
        rows += [[name, "Z", z_t, round(z, 3)], [name, "XY", xy_t, round(xy, 3)]]
    # SGA (Figure E-1): camera 54 in above the crucible top; bottom depth = h' + crown.
    for name, depth_in, w_in, b_in, a1, a2, px, th in (
            ("SGA lab", 72.0, 18, 36, 50.3, 63.4, 500, (0.9, 1.2, 1.1, 2.4)),
            ("SGA factory", 88.6, 36, 47, 47.9, 56.8, 1000, (0.9, 1.5, 1.0, 2.3))):
        d = racs.sga_design(54 * IN, depth_in * IN, w_in * IN, b_in * IN, a1 * DEG, a2 * DEG, px)
        for label, key, t in (("XY at A", "xy_a", th[0]), ("XY at B", "xy_b", th[1]),
                              ("Z at A", "z_a", th[2]), ("Z at B", "z_b", th[3])):
            rows.append([name, label, t, round(d[key], 3)])
    out = Path(a.out)
    for r in rows:
        r.append(round(r[3] - r[2], 3))
        r[2] = str(r[2])  # keep the table's printed digits ("1.0", not "1")
    print("Appendix E resolutions (mm): thesis vs recomputed from the listed parameters")
    print_table(["system", "quantity", "thesis_mm", "racs_mm", "diff_mm"], rows, out / "appendix_e.csv")

    labels = [f"{r[0]}\n{r[1]}" for r in rows]
    x = np.arange(len(rows))
    fig, ax = plt.subplots(figsize=(10, 4.2))
    ax.bar(x - 0.2, [float(r[2]) for r in rows], 0.4, label="thesis (appendix E)")
    ax.bar(x + 0.2, [r[3] for r in rows], 0.4, label="racs resolution calculator")
    ax.set_xticks(x, labels, fontsize=7)
    ax.set_ylabel("resolution (mm)")
    ax.set_title("Appendix E: NGA and SGA resolutions")
    ax.legend()
    ax.grid(True, axis="y", alpha=0.3)
    fig.tight_layout()
    fig.savefig(out / "appendix_e.png", dpi=120)
    print(f"wrote {out / 'appendix_e.png'} and {out / 'appendix_e.csv'}")


if __name__ == "__main__":
    main()
