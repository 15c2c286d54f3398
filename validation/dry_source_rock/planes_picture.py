#!/usr/bin/env python3
"""Pictures of the broken structural planes of a source-rock run (issue #5 item 6).

Usage: /usr/bin/python3 validation/dry_source_rock/planes_picture.py --out PNG RUN_DIR[:T] [RUN_DIR[:T] ...]

One panel per RUN_DIR:T: the interface frame of RUN_DIR (fields/interfaces_NNNNNN.pvtu, or .vtu
on one rank, listed in RUN_DIR/interfaces.pvd) nearest to time T [s] (default: the last frame).
The planes are drawn in their current (deformed) place in a 3-D view: the broken ones coloured by
the time they broke (cell array break_time_s, docs/cohesive.md; each panel its own colour range),
the intact ones faint grey. The
title gives the time and the number of broken face pairs (two triangles each). Needs VTK's Python
module (Debian python3-vtk9, in /usr/bin/python3), numpy and matplotlib; renders without a display.
"""
import argparse
import os
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
from mpl_toolkits.mplot3d.art3d import Poly3DCollection
from vtk.util.numpy_support import vtk_to_numpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from spray import nearest_frame, read_grid  # noqa: E402  (the frame reader shared with spray.py)


def frame_near(run, t):
    found = nearest_frame(run, "interfaces", t)
    if found is None:
        raise SystemExit(f"planes_picture.py: {run}/interfaces.pvd lists no interface frame that exists")
    return found


def planes(path):
    g = read_grid(path)
    x = vtk_to_numpy(g.GetPoints().GetData())
    conn = vtk_to_numpy(g.GetCells().GetConnectivityArray()).reshape(g.GetNumberOfCells(), 3)
    bt = vtk_to_numpy(g.GetCellData().GetArray("break_time_s"))
    return x[conn], bt


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", required=True)
    ap.add_argument("runs", nargs="+", help="RUN_DIR[:T]")
    ap.add_argument("--elev", type=float, default=20.0, help="view elevation [deg]")
    ap.add_argument("--azim", type=float, default=-60.0, help="view azimuth [deg]")
    a = ap.parse_args()
    n = len(a.runs)
    fig = plt.figure(figsize=(6.5 * n, 6))
    panels = []
    for item in a.runs:
        run, _, t = item.partition(":")
        ts, path = frame_near(run, float(t) if t else None)
        tri, bt = planes(path)
        panels.append((os.path.basename(os.path.normpath(run)), ts, tri, bt))
    cmap = plt.get_cmap("plasma")
    for i, (name, ts, tri, bt) in enumerate(panels):
        ax = fig.add_subplot(1, n, i + 1, projection="3d")
        broken = bt >= 0
        if (~broken).any():
            ax.add_collection3d(Poly3DCollection(tri[~broken], facecolor=(0.6, 0.6, 0.6, 0.04), edgecolor="none"))
        # each panel its own colour range: the break times of its broken planes
        t0, t1 = (bt[broken].min(), bt[broken].max()) if broken.any() else (0.0, 1.0)
        norm = plt.Normalize(t0, max(t1, t0 + 1e-6))
        if broken.any():
            ax.add_collection3d(Poly3DCollection(tri[broken], facecolor=cmap(norm(bt[broken])), edgecolor="none"))
        lo, hi = tri.reshape(-1, 3).min(axis=0), tri.reshape(-1, 3).max(axis=0)
        mid, half = 0.5 * (lo + hi), 0.5 * (hi - lo).max()
        ax.set_xlim(mid[0] - half, mid[0] + half)
        ax.set_ylim(mid[1] - half, mid[1] + half)
        ax.set_zlim(mid[2] - half, mid[2] + half)
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_zlabel("z [m]")
        ax.view_init(elev=a.elev, azim=a.azim)
        ax.set_title(f"{name}, t = {ts:.2f} s: {int(broken.sum()) // 2} of {len(bt) // 2} face pairs broken", fontsize=9)
        fig.colorbar(plt.cm.ScalarMappable(cmap=cmap, norm=norm), ax=ax, shrink=0.5, pad=0.1, label="break time [s]")
    fig.savefig(a.out, dpi=110, bbox_inches="tight")
    print("wrote", a.out)


if __name__ == "__main__":
    main()
