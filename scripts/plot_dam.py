#!/usr/bin/env python3
"""Plot the landslide dam of a run (docs/outputs.md "Landslide dam").

  python3 scripts/plot_dam.py OUT_DIR

Reads OUT_DIR/dam_height_map.csv and OUT_DIR/dam_profile.csv (written by `riverblock run` when the
case has metrics.dam) and writes OUT_DIR/dam_height_map.png (plan view: height of the deposit's
top above metrics.dam.bed_z per bin) and OUT_DIR/dam_profile.png (along the river: the largest
height across the river and the equivalent thickness, volume / plan area, per row of bins).
"""
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def read(path):
    data = np.genfromtxt(path, delimiter=",", names=True, filling_values=np.nan)
    return np.atleast_1d(data)


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    out = sys.argv[1]
    m = read(os.path.join(out, "dam_height_map.csv"))
    xs, ys = np.unique(m["x_lo_m"]), np.unique(m["y_lo_m"])
    edges_x = np.append(xs, m["x_hi_m"].max())
    edges_y = np.append(ys, m["y_hi_m"].max())
    h = np.full((len(ys), len(xs)), np.nan)
    for r in m:
        i, j = np.searchsorted(xs, r["x_lo_m"]), np.searchsorted(ys, r["y_lo_m"])
        h[j, i] = r["height_m"] if r["volume_m3"] > 0 or r["height_m"] > 0 else np.nan
    fig, ax = plt.subplots(figsize=(6, 7))
    pc = ax.pcolormesh(edges_x, edges_y, h, cmap="viridis", shading="flat")
    fig.colorbar(pc, ax=ax, label="deposit top above the bed [m]")
    ax.set_xlabel("x [m] (across the river)")
    ax.set_ylabel("y [m] (along the river)")
    ax.set_aspect("equal")
    ax.set_title("landslide dam: plan-view height map")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "dam_height_map.png"), dpi=120)
    plt.close(fig)

    p = read(os.path.join(out, "dam_profile.csv"))
    fig, ax = plt.subplots(figsize=(8, 4))
    ax.step(p["y_center_m"], p["max_height_m"], where="mid", label="largest height across the river")
    ax.step(p["y_center_m"], p["equivalent_thickness_m"], where="mid", label="equivalent thickness (volume / area)")
    ax.set_xlabel("y [m] (along the river)")
    ax.set_ylabel("[m]")
    ax.set_title("landslide dam: longitudinal profile")
    ax.legend()
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "dam_profile.png"), dpi=120)
    plt.close(fig)


main()
