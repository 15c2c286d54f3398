#!/usr/bin/python3
"""A picture of one moment of a river run, from its VTK frames (issue #7 item 7; docs/river-tutorial.md).

Usage: /usr/bin/python3 validation/river_blocking/snapshot.py RUN_DIR --time T --out PNG [--y Y] [--slab S]

Takes the water and block frames of RUN_DIR (water.pvd, blocks.pvd; one rank's .vti/.vtu or several
ranks' .pvti/.pvtu) nearest to T seconds and draws, side by side:
  * a plan view: the water's column depth D = h sum_k alpha (m, shaded where D > 1 cm) with every
    block's centroid coloured by its speed;
  * a cross-section across the river at y = Y (default: the middle of the grid): the water's volume
    fraction alpha of that row of cells, the terrain's solid (1 - open_fraction) in grey, the terrain
    surface's trace on the plane (from RUN_DIR's terrain frame), and the block elements that reach
    within S m of the plane (default 2 m), coloured by speed; blocks are drawn as their elements' faces.
This is what ParaView shows with a Slice of the water at y = Y and the blocks' Cell Centers, for
machines without ParaView (or without a display: VTK's own renderer needs one). Needs VTK's Python
module (Debian python3-vtk9, in /usr/bin/python3), numpy and matplotlib.
"""
import argparse
import os
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import vtk
from vtk.util.numpy_support import vtk_to_numpy

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "dry_source_rock"))
from spray import nearest_frame, read_grid  # noqa: E402  (the frames' readers, shared)
from matplotlib.collections import PolyCollection  # noqa: E402

# The six faces of a VTK hexahedron (node order 0-3 bottom, 4-7 top).
_FACES = ((0, 1, 2, 3), (4, 5, 6, 7), (0, 1, 5, 4), (1, 2, 6, 5), (2, 3, 7, 6), (3, 0, 4, 7))


def elements(path):
    """Corners [elements][8][3] of every hexahedron of a block frame and its speed (the mean of its corners')."""
    g = read_grid(path)
    x = vtk_to_numpy(g.GetPoints().GetData())
    v = vtk_to_numpy(g.GetPointData().GetArray("velocity_m_s"))
    conn = vtk_to_numpy(g.GetCells().GetConnectivityArray()).reshape(g.GetNumberOfCells(), 8)
    return x[conn], np.linalg.norm(v[conn].mean(axis=1), axis=1)


def draw_elements(ax, corners, speed, axes, vmax):
    """Every element's six faces projected on the plane of the two coordinate axes, filled by speed."""
    polys = corners[:, _FACES, :][..., list(axes)].reshape(-1, 4, 2)
    pc = PolyCollection(polys, array=np.repeat(speed, 6), cmap="inferno", clim=(0, vmax), edgecolors="none")
    ax.add_collection(pc)
    return pc


def nearest(run, name, t):
    """(time, path) of RUN/<name>.pvd's frame nearest to t."""
    found = nearest_frame(run, name, t)
    if found is None:
        raise SystemExit(f"snapshot.py: {run}/{name}.pvd lists no frame on disk")
    return found


def read_water(path):
    """Cell arrays of a water frame as (nz, ny, nx) arrays, with origin and spacing."""
    r = vtk.vtkXMLPImageDataReader() if path.endswith(".pvti") else vtk.vtkXMLImageDataReader()
    r.SetFileName(path)
    r.Update()
    g = r.GetOutput()
    nx, ny, nz = (d - 1 for d in g.GetDimensions())
    cd = g.GetCellData()
    arr = {cd.GetArrayName(i): vtk_to_numpy(cd.GetArray(i)) for i in range(cd.GetNumberOfArrays())}
    shape = (nz, ny, nx)
    out = {k: (v.reshape(shape) if v.ndim == 1 else v.reshape(shape + (v.shape[1],))) for k, v in arr.items()}
    return out, np.array(g.GetOrigin()), np.array(g.GetSpacing())


def terrain_trace(path, y):
    """Segments (x0, z0, x1, z1) where the terrain's triangles cross the plane y."""
    g = read_grid(path)
    p = vtk_to_numpy(g.GetPoints().GetData())
    tri = vtk_to_numpy(g.GetCells().GetConnectivityArray()).reshape(-1, 3)
    segs = []
    for t in tri:
        q = p[t]
        s = q[:, 1] - y
        pts = []
        for a, b in ((0, 1), (1, 2), (2, 0)):
            if (s[a] < 0) != (s[b] < 0):
                w = s[a] / (s[a] - s[b])
                pts.append(q[a] + w * (q[b] - q[a]))
        if len(pts) == 2:
            segs.append((pts[0][0], pts[0][2], pts[1][0], pts[1][2]))
    return segs


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("run")
    ap.add_argument("--time", type=float, required=True, help="s; the frames nearest to it are drawn")
    ap.add_argument("--out", required=True, help="PNG file")
    ap.add_argument("--y", type=float, default=None, help="m; the cross-section's plane (default: the grid's middle)")
    ap.add_argument("--slab", type=float, default=2.0, help="m; blocks within this distance of the plane are drawn")
    a = ap.parse_args()

    tw, wpath = nearest(a.run, "water", a.time)
    tb, bpath = nearest(a.run, "blocks", a.time)
    w, o, h = read_water(wpath)
    alpha = w["alpha"]
    nz, ny, nx = alpha.shape
    y = a.y if a.y is not None else o[1] + 0.5 * ny * h[1]
    j = int(np.clip(np.floor((y - o[1]) / h[1]), 0, ny - 1))
    corners, speed = elements(bpath)
    c = corners.mean(axis=1)
    vmax = max(float(speed.max()), 1e-9)

    fig, ax = plt.subplots(1, 2, figsize=(16, 5.2), gridspec_kw={"width_ratios": [1, 1.5]})
    D = alpha.sum(axis=0) * h[2]
    ext_xy = [o[0], o[0] + nx * h[0], o[1], o[1] + ny * h[1]]
    im = ax[0].imshow(np.ma.masked_less(D, 0.01), origin="lower", extent=ext_xy, cmap="Blues", aspect="equal")
    fig.colorbar(im, ax=ax[0], label="water column depth D = h Σα [m]", shrink=0.8)
    draw_elements(ax[0], corners, speed, (0, 1), vmax)
    ax[0].axhline(y, color="0.3", lw=0.8, ls="--")
    ax[0].set(xlabel="x [m] (across the river)", ylabel="y [m] (along the river)",
              title=f"plan view, t = {tw:.2f} s (blocks at {tb:.2f} s)")

    ext_xz = [o[0], o[0] + nx * h[0], o[2], o[2] + nz * h[2]]
    if "open_fraction" in w:
        ax[1].imshow(np.ma.masked_less(1.0 - w["open_fraction"][:, j, :], 0.02), origin="lower", extent=ext_xz,
                     cmap="Greys", vmin=0, vmax=1.5, aspect="equal")
    im = ax[1].imshow(np.ma.masked_less(alpha[:, j, :], 1e-3), origin="lower", extent=ext_xz, cmap="Blues",
                      vmin=0, vmax=1, aspect="equal")
    fig.colorbar(im, ax=ax[1], label="water volume fraction α", shrink=0.8)
    tt = nearest_frame(a.run, "terrain", a.time)
    if tt:
        for x0, z0, x1, z1 in terrain_trace(tt[1], y):
            ax[1].plot([x0, x1], [z0, z1], color="0.2", lw=0.8)
    near = np.abs(c[:, 1] - y) <= a.slab + 0.5 * np.ptp(corners[:, :, 1], axis=1)  # elements reaching the slab
    sc = draw_elements(ax[1], corners[near], speed[near], (0, 2), vmax)
    fig.colorbar(sc, ax=ax[1], label="block speed [m/s]", shrink=0.8)
    ax[1].set(xlabel="x [m]", ylabel="z [m]", xlim=ext_xz[:2], ylim=ext_xz[2:],
              title=f"section y = {o[1] + (j + 0.5) * h[1]:.1f} m: water, terrain, blocks within {a.slab:g} m")
    fig.tight_layout()
    fig.savefig(a.out, dpi=110)
    print(f"snapshot.py: {a.out}: water {os.path.basename(wpath)} (t = {tw:.3f} s), blocks {os.path.basename(bpath)} "
          f"(t = {tb:.3f} s), {len(c)} elements, {int(near.sum())} near the section, fastest {vmax:.2f} m/s")


if __name__ == "__main__":
    main()
