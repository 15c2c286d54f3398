#!/usr/bin/env python3
"""Where the water's kinetic energy sits, face by face, in a run's checkpoint.

    face_energy.py RUN [--time T] [--c0 1500] [--rho0 1000] [--top 10]

Reads RUN/checkpoint.h5 (face velocities u, ub; cell masses and water volumes) and the open
fractions of the terrain's cut cells from the water frame RUN/water.pvd lists nearest to T (default:
the last one; the open fractions do not change in time). The staggered kinetic energy of face f is ½ M_f u_f², M_f = ½ (m_L + m_R), as in the
ledger's Ek_water. Prints per axis: all faces, the free-surface faces (one side empty) and among them
those beside a film (a cut cell less than 80 % full, nothing wet beyond it), split into outward
(carrying the film into the air) and inward (driving the air into the film); then the largest
inward faces with their cell's fill, open fraction and pressure (from the Us-Up EOS with s = 0).
docs/coupling.md, "Session 20", shows what it found in the river case.
"""
import argparse
import os
import sys

import h5py
import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "dry_source_rock"))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from spray import nearest_frame  # noqa: E402  (the frames' readers, shared)
from snapshot import read_water  # noqa: E402


def open_fraction(run, t):
    """The cut cells' open fractions (z, y, x) and h from the water frame nearest to t, and its path."""
    found = nearest_frame(run, "water", t)
    if found is None:
        sys.exit(f"face_energy.py: {run}/water.pvd lists no frame on disk")
    cells, _, spacing = read_water(found[1])
    if "open_fraction" not in cells:
        sys.exit(f"face_energy.py: {found[1]}: no cell field open_fraction")
    return cells["open_fraction"], spacing[0], found[1]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("run")
    ap.add_argument("--time", type=float, help="s; the water frame nearest to it gives the open fractions")
    ap.add_argument("--c0", type=float, default=1500.0)
    ap.add_argument("--rho0", type=float, default=1000.0)
    ap.add_argument("--top", type=int, default=10)
    a = ap.parse_args()
    path = os.path.join(a.run, "checkpoint.h5")
    if not os.path.exists(path):
        sys.exit(f"face_energy.py: {path}: no checkpoint")
    f = h5py.File(path, "r")["euler"]
    m, W = f["m_kg"][:], f["W_m3"][:]
    u = [f["ux_m_s"][:], f["uy_m_s"][:], f["uz_m_s"][:]]
    th, h, frame_path = open_fraction(a.run, a.time)
    V = h ** 3
    F = np.divide(W, th * V, out=np.zeros_like(W), where=th > 0)
    empty = W < 1e-6 * V
    print(f"checkpoint {path}, open fractions from {frame_path}, h = {h} m")
    total = 0.0
    for d, ax in ((0, 2), (1, 1), (2, 0)):  # arrays are (z, y, x)
        n = m.shape[ax]
        sl = lambda lo, hi: tuple(slice(lo, hi) if q == ax else slice(None) for q in range(3))
        uf = u[d][sl(1, n)]  # interior faces: face i between cells i-1 and i
        M = 0.5 * (m[sl(0, n - 1)] + m[sl(1, n)])
        ke = 0.5 * M * uf ** 2
        eL, eR = empty[sl(0, n - 1)], empty[sl(1, n)]
        pad = np.concatenate([np.ones_like(empty[sl(0, 1)]), empty, np.ones_like(empty[sl(0, 1)])], axis=ax)
        farL, farR = pad[sl(0, n - 1)], pad[sl(3, n + 2)]  # the cells beyond the left / right surface cell
        cutL, cutR = th[sl(0, n - 1)] < 1, th[sl(1, n)] < 1
        filmL = eR & ~eL & (F[sl(0, n - 1)] < 0.8) & farL & cutL
        filmR = eL & ~eR & (F[sl(1, n)] < 0.8) & farR & cutR
        out = (filmL & (uf > 0)) | (filmR & (uf < 0))
        inw = (filmL & (uf < 0)) | (filmR & (uf > 0))
        total += ke.sum()
        print(f"axis {'xyz'[d]}: all faces {ke.sum():.3e} J; free-surface faces {ke[eL ^ eR].sum():.3e} J; "
              f"beside a film on the terrain: outward {ke[out].sum():.3e} J, inward {ke[inw].sum():.3e} J")
        if d == 2 and inw.any():
            print(f"  largest inward z faces (film cell below, air above):")
            for q in np.argsort(np.where(inw, ke, 0).ravel())[::-1][:a.top]:
                k, j, i = np.unravel_index(q, ke.shape)
                c = (k, j, i) if filmL[k, j, i] else (k + 1, j, i)
                rho = m[c] / W[c] if W[c] > 0 else 0.0
                p = a.rho0 * a.c0 ** 2 * (rho / a.rho0 - 1)
                print(f"    face z index {k + 1}, y {j}, x {i}: u = {uf[k, j, i]:.2f} m/s, {ke[k, j, i]:.3e} J; "
                      f"film cell theta {th[c]:.3f}, fill {F[c]:.3f}, m {m[c]:.4g} kg, p {p:.3e} Pa")
    print(f"total face kinetic energy {total:.9e} J")


if __name__ == "__main__":
    main()
