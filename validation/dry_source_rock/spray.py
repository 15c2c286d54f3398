#!/usr/bin/env python3
"""Where the blocks of a dry source-rock run go after the bed impact (issue #5 item 6).

Usage: /usr/bin/python3 validation/dry_source_rock/spray.py RUN_DIR --out PREFIX [--crest-x 193.6]
       [--plateau-end-x 393.6] [--terrain-low-z 0]

Reads every block frame RUN_DIR/fields/blocks_NNNNNN.pvtu (.vtu on one rank) (times from RUN_DIR/blocks.pvd) and, per
frame, counts the blocks (cell centroids; one element per block, m = 1) on the opposite slope
(x > 60 m, above the river reach), beyond its crest (x > crest), beyond the plateau's end, and below
the terrain's lowest point, with the median and largest block speed of each group. Writes
PREFIX_spray.csv and PREFIX_spray.png. Needs VTK's Python module (Debian python3-vtk9, in
/usr/bin/python3), numpy and matplotlib.
"""
import argparse
import csv
import os
import re

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import vtk
from vtk.util.numpy_support import vtk_to_numpy


def frames(run, name="blocks"):
    """(time, path) of the frames RUN/<name>.pvd lists ("blocks" or "interfaces")."""
    with open(os.path.join(run, name + ".pvd")) as f:
        text = f.read()
    for t, path in re.findall(r'timestep="([^"]+)"[^>]*file="([^"]+)"', text):
        # a run restarted into a new folder lists the frames before its restart, which are not there
        if os.path.exists(os.path.join(run, path)):
            yield float(t), os.path.join(run, path)


def nearest_frame(run, name, t=None):
    """(time, path) of the frame RUN/<name>.pvd lists nearest to time t (the last one when t is None);
    None when it lists no frame that exists."""
    found = list(frames(run, name))
    if not found:
        return None
    return min(found, key=lambda f: abs(f[0] - t)) if t is not None else found[-1]


def read_grid(path):
    """The unstructured grid of one frame: one rank writes a .vtu, several a .pvtu of their pieces."""
    r = vtk.vtkXMLPUnstructuredGridReader() if path.endswith(".pvtu") else vtk.vtkXMLUnstructuredGridReader()
    r.SetFileName(path)
    r.Update()
    return r.GetOutput()


def block_motion(path):
    """Per block (by block id) its centroid and mean velocity: the means over its elements' corners."""
    g = read_grid(path)
    x = vtk_to_numpy(g.GetPoints().GetData())
    v = vtk_to_numpy(g.GetPointData().GetArray("velocity_m_s"))
    block = vtk_to_numpy(g.GetCellData().GetArray("block_id")).astype(int)
    conn = vtk_to_numpy(g.GetCells().GetConnectivityArray()).reshape(g.GetNumberOfCells(), 8)
    nb = block.max() + 1
    c = np.zeros((nb, 3)), np.zeros((nb, 3)), np.zeros(nb)
    np.add.at(c[0], block, x[conn].mean(axis=1))
    np.add.at(c[1], block, v[conn].mean(axis=1))
    np.add.at(c[2], block, 1.0)
    return c[0] / c[2][:, None], c[1] / c[2][:, None]


def blocks(path):
    """Per block its centroid and speed."""
    c, u = block_motion(path)
    return c, np.linalg.norm(u, axis=1)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("run")
    ap.add_argument("--out", required=True)
    ap.add_argument("--crest-x", type=float, default=193.6, help="m, the opposite slope's crest")
    ap.add_argument("--plateau-end-x", type=float, default=393.6, help="m, the end of the plateau beyond it")
    ap.add_argument("--terrain-low-z", type=float, default=0.0, help="m, the terrain's lowest point")
    a = ap.parse_args()
    rows = []
    for t, path in frames(a.run):
        c, s = blocks(path)
        groups = {"opposite_slope": c[:, 0] > 60, "beyond_crest": c[:, 0] > a.crest_x,
                  "beyond_plateau": c[:, 0] > a.plateau_end_x, "below_terrain": c[:, 2] < a.terrain_low_z}
        row = {"t_s": t, "blocks": len(s), "speed_max_m_s": s.max(), "speed_median_m_s": np.median(s)}
        for k, m in groups.items():
            row[k] = int(m.sum())
            row[k + "_speed_median_m_s"] = float(np.median(s[m])) if m.any() else 0.0
            row[k + "_speed_max_m_s"] = float(s[m].max()) if m.any() else 0.0
        rows.append(row)
    with open(a.out + "_spray.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)
    t = np.array([r["t_s"] for r in rows])
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(8, 7), sharex=True)
    for k in ("opposite_slope", "beyond_crest", "beyond_plateau", "below_terrain"):
        ax1.plot(t, [r[k] for r in rows], marker="o", label=k.replace("_", " "))
    ax1.set_ylabel("blocks")
    ax1.legend()
    ax1.grid(alpha=0.3)
    ax2.plot(t, [r["speed_max_m_s"] for r in rows], marker="o", label="fastest block")
    ax2.plot(t, [r["opposite_slope_speed_median_m_s"] for r in rows], marker="s", label="median, on the opposite slope")
    ax2.set_xlabel("t [s]")
    ax2.set_ylabel("block speed [m/s]")
    ax2.legend()
    ax2.grid(alpha=0.3)
    fig.suptitle(os.path.basename(os.path.normpath(a.run)))
    fig.tight_layout()
    fig.savefig(a.out + "_spray.png", dpi=110)
    for r in rows:
        print("t = %5.1f s: %4d on the opposite slope (median %5.1f m/s), %4d beyond the crest, %4d beyond the plateau, "
              "%4d below the terrain; fastest %5.1f m/s" % (r["t_s"], r["opposite_slope"], r["opposite_slope_speed_median_m_s"],
                                                            r["beyond_crest"], r["beyond_plateau"], r["below_terrain"], r["speed_max_m_s"]))


if __name__ == "__main__":
    main()
