#!/usr/bin/python3
"""Interpenetration of the blocks in a state.h5, measured independently of the program's contact code.

Usage: /usr/bin/python3 validation/lab_rockfall/overlap.py STATE.h5 [MIN_DEPTH_M]

Each m = 1 block is taken as the oriented box of its 8 nodes (centre = their mean, half axes = half
the mean of its 4 parallel edges) and every pair whose centres are closer than the sum of their
half diagonals is tested on the 15 separating axes of two boxes (3 face normals each, 9 edge
cross products; Gottschalk et al. 1996, Ericson §4.4). The overlap of a pair is the smallest
r_A + r_B - |L·(c_B - c_A)| over the axes (the depth along the best axis); > 0 means the two boxes
interpenetrate by that much. Prints the pairs deeper than MIN_DEPTH_M (default 1e-4 m), deepest
first, with the axis, and the blocks below the chute's planes are not checked (terrain overlap is
the history's contact_max_penetration_m).
"""
import sys

import h5py
import numpy as np

# VTK hexahedron: edges along the local a (0-1, 3-2, 4-5, 7-6), b (0-3, 1-2, 4-7, 5-6), c (0-4, 1-5, 2-6, 3-7)
_EDGES = (((0, 1), (3, 2), (4, 5), (7, 6)), ((0, 3), (1, 2), (4, 7), (5, 6)), ((0, 4), (1, 5), (2, 6), (3, 7)))


def boxes(path):
    with h5py.File(path, "r") as f:
        x = np.asarray(f["/blocks/points_m"], dtype=float)
        conn = np.asarray(f["/blocks/connectivity"], dtype=np.int64)
        bid = np.asarray(f["/blocks/cell/block_id"]).reshape(-1).astype(np.int64)
        t = float(f.attrs.get("time_s", np.nan))
    p = x[conn]  # [blocks][8][3]
    c = p.mean(axis=1)
    axes = np.zeros((len(conn), 3, 3))
    half = np.zeros((len(conn), 3))
    for k, edges in enumerate(_EDGES):
        v = sum(p[:, j] - p[:, i] for i, j in edges) / 4.0
        ln = np.linalg.norm(v, axis=1)
        axes[:, k] = v / ln[:, None]
        half[:, k] = ln / 2
    return bid, c, axes, half, t


def overlap(cA, AA, hA, cB, AB, hB):
    """Smallest overlap over the 15 axes (> 0: interpenetrating) and the axis label."""
    d = cB - cA
    cand = [(AA[i], f"face A{i}") for i in range(3)] + [(AB[i], f"face B{i}") for i in range(3)]
    for i in range(3):
        for j in range(3):
            L = np.cross(AA[i], AB[j])
            n = np.linalg.norm(L)
            if n > 1e-6:
                cand.append((L / n, f"edge A{i} x B{j}"))
    best, lab = np.inf, ""
    for L, name in cand:
        rA = np.sum(hA * np.abs(AA @ L))
        rB = np.sum(hB * np.abs(AB @ L))
        o = rA + rB - abs(d @ L)
        if o < best:
            best, lab = o, name
    return best, lab


def main(argv):
    path = argv[1]
    min_depth = float(argv[2]) if len(argv) > 2 else 1e-4
    bid, c, axes, half, t = boxes(path)
    reach = np.linalg.norm(half, axis=1)
    found = []
    for a in range(len(c)):
        near = np.nonzero(np.linalg.norm(c[a + 1:] - c[a], axis=1) < reach[a] + reach[a + 1:])[0] + a + 1
        for b in near:
            o, lab = overlap(c[a], axes[a], half[a], c[b], axes[b], half[b])
            if o > min_depth:
                found.append((o, int(bid[a]), int(bid[b]), lab, c[a], c[b]))
    found.sort(key=lambda r: -r[0])
    side = 2 * half.mean()
    print(f"{path}: t = {t:.6g} s, {len(c)} blocks (mean side {side:.4g} m), {len(found)} pair(s) overlapping by "
          f"more than {min_depth:g} m")
    for o, a, b, lab, ca, cb in found[:20]:
        print(f"  blocks {a} and {b}: {o:.4e} m ({o / side:.2%} of the side) along {lab}; centres "
              f"({ca[0]:.4f}, {ca[1]:.4f}, {ca[2]:.4f}) and ({cb[0]:.4f}, {cb[1]:.4f}, {cb[2]:.4f}) m")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
