#!/usr/bin/env python3
"""A 3-D crucible fill with the lowest-fit packer: top-view height map and a section.

Nuggets with the appendix H mass distribution (random polyhedra, at most
76 mm) are presented one by one to the height-matrix packer (racs/pack.h) in
a cylindrical crucible (18" by default), on-line: each is placed where it
sits lowest with at least 3 contacts, and nothing placed moves again. A
nugget that fits nowhere is rejected (the thesis' signal to bulk fill).
Prints the density; draws the final surface from above, a vertical section
through the centre, and density against fill height.

    python bindings/python/examples/crucible_fill.py --out lab-out [--crucible 36] [--cell 2]
"""
from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np

from _common import print_table

import matplotlib.pyplot as plt  # noqa: E402
import racs  # noqa: E402

CRUCIBLE_DEPTH_MM = {18: 14 * 25.4, 36: 23.5 * 25.4}  # appendix E h' (without the crown)
HUMAN_PCT = {18: 49.8, 36: 59.7}


def args():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", default="lab-out")
    p.add_argument("--quick", action="store_true", help="a shallow fill (for tests)")
    p.add_argument("--seed", type=int, default=7)
    p.add_argument("--crucible", type=int, choices=(18, 36), default=18, help="crucible size in inches")
    p.add_argument("--cell", type=float, default=2.0, help="height-matrix resolution in mm (thesis: 1)")
    p.add_argument("--wrist", action="store_true", help="use the 3-dof wrist's tilts (30 deg cone)")
    a = p.parse_args()
    Path(a.out).mkdir(parents=True, exist_ok=True)
    return a


def main() -> None:
    a = args()
    cell = a.cell
    diameter = racs.crucible_diameter_mm(a.crucible)
    depth = CRUCIBLE_DEPTH_MM[a.crucible] * (0.25 if a.quick else 1.0)
    n = int(math.ceil(diameter / cell)) + 2
    mask = racs.cylinder_mask(diameter, cell, n, n)
    item_max = int(math.ceil(76.0 / cell)) + 4
    wrist = dict(yaw_steps=4, tilt_max_deg=30.0, tilt_step_deg=15.0, tilt_azimuths=4) if a.wrist else {}
    pk = racs.Packer(width=n, height=n, cell_mm=cell, item_max=item_max, cost="lowest", dh_mm=0,
                     crown_rim_mm=depth, crown_height_mm=0.0, **wrist)
    pk.set_container(np.zeros((n, n), np.float32), mask)
    rng = racs.Rng(a.seed)
    area_mm2 = float(mask.sum()) * cell * cell
    volume = 0.0
    placed = rejected = 0
    levels = []  # (mean surface level, cumulative item volume) after each placement
    t0 = time.time()
    times = []
    while True:
        bottom, top, m, vol, mass = racs.random_nugget(rng, cell_mm=cell, cap=item_max)
        t = time.perf_counter()
        p = pk.place(bottom, top, m)
        times.append(time.perf_counter() - t)
        if p.placed:
            pk.commit()
            placed += 1
            volume += vol
            rejected = 0
        else:
            rejected += 1
        surface = pk.container()[mask.astype(bool)]
        levels.append((float(surface.mean()), volume))
        if sys.stdout.isatty() or placed % 25 == 0:
            print(f"\r{placed} placed, surface at {surface.mean():6.1f} of {depth:.0f} mm "
                  f"({time.time() - t0:5.1f} s)", end="", flush=True)
        if rejected >= 10 or p.sector_low_mm >= depth - 76.0:
            break
    print()
    heights = pk.container()
    fill = float(heights[mask.astype(bool)].mean())
    density = 100.0 * volume / (area_mm2 * fill) if fill > 0 else 0.0
    out = Path(a.out)
    print_table(["crucible_in", "cell_mm", "wrist", "nuggets_placed", "fill_height_mm", "density_pct", "human_pct",
                 "ms_per_placement_median"],
                [[a.crucible, cell, "yes" if a.wrist else "no", placed, round(fill, 1), round(density, 2),
                  HUMAN_PCT[a.crucible], round(1e3 * float(np.median(times)), 2)]], out / "crucible_fill.csv")

    fig, axes = plt.subplots(1, 3, figsize=(15, 4.6))
    view = np.where(mask.astype(bool), heights, np.nan)
    ext = [0, n * cell, 0, n * cell]
    im = axes[0].imshow(view, origin="lower", extent=ext, cmap="viridis")
    fig.colorbar(im, ax=axes[0], label="height (mm)")
    axes[0].set_title(f'{a.crucible}" crucible from above: {placed} nuggets')
    axes[0].set_xlabel("x (mm)")
    axes[0].set_ylabel("y (mm)")
    row = n // 2
    xs = np.arange(n) * cell
    inside = mask[row].astype(bool)
    axes[1].fill_between(xs[inside], 0, heights[row][inside], step="mid", color="0.6")
    axes[1].axhline(depth, color="r", ls="--", label="fill limit")
    axes[1].set_title("section through the centre")
    axes[1].set_xlabel("x (mm)")
    axes[1].set_ylabel("z (mm)")
    axes[1].set_aspect("equal")
    axes[1].legend()
    lv = np.array(levels)
    ok = lv[:, 0] > 5
    axes[2].plot(lv[ok, 0], 100 * lv[ok, 1] / (area_mm2 * lv[ok, 0]))
    axes[2].axhline(HUMAN_PCT[a.crucible], color="k", ls=":", label=f"human packers ({HUMAN_PCT[a.crucible]}%)")
    axes[2].set_xlabel("mean surface height (mm)")
    axes[2].set_ylabel("density (%)")
    axes[2].set_title("density against fill height")
    axes[2].grid(True, alpha=0.3)
    axes[2].legend()
    fig.tight_layout()
    fig.savefig(out / "crucible_fill.png", dpi=100)
    # The final surface as a .npy height grid (origin 0,0; cell size) that numpy and racs read back.
    racs.write_npy_grid(str(out / "crucible_fill.npy"), np.where(mask.astype(bool), heights, np.nan), 0.0, 0.0, cell)
    print(f"wrote {out / 'crucible_fill.png'}, {out / 'crucible_fill.csv'} and {out / 'crucible_fill.npy'}")


if __name__ == "__main__":
    main()
