#!/usr/bin/env python3
"""Which blocks of a source rock are thrown after the bed impact, where in the rock they started,
and in which direction they leave (issue #5 item 6; docs/validation.md, session 18).

Usage: /usr/bin/python3 validation/dry_source_rock/launch.py FIRST_FRAME RUN_DIR [--speed 45]
       [--normal NX,NY,NZ] [--out PREFIX]

FIRST_FRAME is the block frame at t = 0 (fields/blocks_000000.pvtu, or .vtu on one rank) of the
run or of the run it was restarted from; RUN_DIR holds the frames to analyse (times from its
blocks.pvd; frames listed there but missing are skipped). The rock's lattice axes come from the
initial block centroids: source rocks number their blocks in lattice order (block b = i + (k+1) j
+ (k+1)^2 l), so blocks 1, k+1 and (k+1)^2 lie one step from block 0 along the three axes. Each
block's initial layer is counted along the slope's outward normal --normal ("top" 0 = the base
layer), downslope ("front" 0 = the rear layer) and across. Per frame the script prints, for the
blocks faster than --speed [m/s], how many started in each layer and their mean direction of
motion (unit vector of the summed velocities), and writes PREFIX_launch.csv with one row per
frame (the per-layer counts as columns). Needs VTK's Python module (Debian python3-vtk9, in
/usr/bin/python3) and numpy.
"""
import argparse
import csv
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from spray import block_motion, frames  # noqa: E402  (the frame reader shared with spray.py)


def lattice_layers(c0, normal, gravity=(0.0, 0.0, -9.81)):
    """Per block its layer index along the rock's three lattice axes: "top" along the slope's
    outward normal (0 = the base layer on the slope), "front" downslope (the gravity component in
    the slope plane; 0 = the rear layer), "across" the third axis."""
    nb = len(c0)
    n1 = round(nb ** (1.0 / 3.0))
    if n1 ** 3 != nb or n1 < 2:
        raise SystemExit(f"launch.py: {nb} blocks is not a lattice of (k+1)^3 >= 8 blocks")
    axes = [c0[1] - c0[0], c0[n1] - c0[0], c0[n1 * n1] - c0[0]]
    step = np.mean([np.linalg.norm(q) for q in axes])
    axes = [q / np.linalg.norm(q) for q in axes]
    n = np.asarray(normal, dtype=float)
    n /= np.linalg.norm(n)
    g = np.asarray(gravity, dtype=float)
    d = g - (g @ n) * n
    d /= np.linalg.norm(d)
    i_top = int(np.argmax([abs(q @ n) for q in axes]))
    i_front = int(np.argmax([abs(q @ d) if i != i_top else -1.0 for i, q in enumerate(axes)]))
    i_across = 3 - i_top - i_front
    C = c0.mean(axis=0)
    layers = {}
    for name, i, ref in (("front", i_front, d), ("top", i_top, n), ("across", i_across, None)):
        q = axes[i] if ref is None or axes[i] @ ref > 0 else -axes[i]
        coord = (c0 - C) @ q
        layers[name] = np.rint((coord - coord.min()) / step).astype(int)
    return layers, n1


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("first_frame")
    ap.add_argument("run")
    ap.add_argument("--speed", type=float, default=45.0, help="m/s: a block faster than this is counted")
    ap.add_argument("--out", default=None, help="prefix of the CSV (default RUN/launch)")
    ap.add_argument("--normal", default="0.70710678,0,0.70710678",
                    help="outward normal of the slope the rock starts on (default: the 45° source slope of the valley cases)")
    a = ap.parse_args()
    c0, _ = block_motion(a.first_frame)
    layers, n1 = lattice_layers(c0, [float(q) for q in a.normal.split(",")])
    rows = []
    for t, path in frames(a.run):
        c, v = block_motion(path)
        sp = np.linalg.norm(v, axis=1)
        fast = sp > a.speed
        row = {"t_s": t, "fast": int(fast.sum()), "speed_max_m_s": float(sp.max())}
        if fast.any():
            d = v[fast].sum(axis=0)
            d /= np.linalg.norm(d)
            row.update({"dir_x": d[0], "dir_y": d[1], "dir_z": d[2]})
        else:
            row.update({"dir_x": 0.0, "dir_y": 0.0, "dir_z": 0.0})
        for name, idx in layers.items():
            counts = np.bincount(idx[fast], minlength=n1)
            for q in range(n1):
                row[f"{name}_{q}"] = int(counts[q])
        rows.append(row)
        top = np.bincount(layers["top"][fast], minlength=n1)
        print(f"t = {t:6.2f} s: {row['fast']:5d} blocks faster than {a.speed:g} m/s (fastest {sp.max():5.1f}), "
              f"direction ({row['dir_x']:+.2f}, {row['dir_y']:+.2f}, {row['dir_z']:+.2f}); "
              f"from the top two layers {int(top[-2:].sum())}, the base two {int(top[:2].sum())}")
    out = (a.out or os.path.join(a.run, "launch")) + "_launch.csv"
    with open(out, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()) if rows else ["t_s"])
        w.writeheader()
        w.writerows(rows)
    print("wrote", out)


if __name__ == "__main__":
    main()
