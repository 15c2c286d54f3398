#!/usr/bin/env python3
"""Plots of a dry-avalanche run (cases/dry_avalanche_k9.yaml, issue #4 items 5 and 6).

Usage: python3 validation/dry_avalanche/plot.py RUN_DIR [RUN_DIR ...] --out PNG_PREFIX

For each run directory (riverblock's --out: history.csv, and state.h5 for the deposit) it writes
  PREFIX_energy.png   released potential energy, kinetic energy, friction and damping dissipation,
                      and the balance error over the energy released so far (%), against time;
  PREFIX_deposit.png  plan view of the blocks' final centres, coloured by height (first run);
and prints the balance-error table (largest error / released energy, and at 10, 20, 30 s).
Needs numpy, matplotlib and h5py (Debian: python3-numpy python3-matplotlib python3-h5py).
"""
import argparse
import csv
import os

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np


def history(run):
    with open(os.path.join(run, "history.csv")) as f:
        rows = list(csv.DictReader(f))
    col = lambda k: np.array([float(r[k]) for r in rows])
    return {k: col(k) for k in ("t_s", "Ep_blocks_J", "Ek_blocks_J", "friction_contact_J", "damping_contact_J",
                                "energy_error_J", "v_bar_blocks_m_s")}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--out", required=True)
    a = ap.parse_args()
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(8, 8), sharex=True)
    print("| run | largest error / released PE (released > 5 % of the final) | at 10 s | at 20 s | at 30 s | v̄ at the end [m/s] |")
    print("|---|---|---|---|---|---|")
    for i, run in enumerate(a.runs):
        h = history(run)
        t, drop = h["t_s"], h["Ep_blocks_J"][0] - h["Ep_blocks_J"]
        err = h["energy_error_J"]
        ok = drop > 0.05 * drop[-1]
        rel = np.where(ok, 100 * err / np.where(drop > 0, drop, 1), np.nan)
        name = os.path.basename(os.path.normpath(run))
        at = lambda s: rel[np.argmin(abs(t - s))] if t[-1] >= s - 1e-9 else float("nan")
        print("| %s | %.2f %% | %.2f %% | %.2f %% | %.2f %% | %.3g |" % (name, np.nanmax(np.abs(rel)), at(10), at(20), at(30),
                                                                  h["v_bar_blocks_m_s"][-1]))
        ls = ["-", "--", ":", "-."][i % 4]
        if i == 0:
            ax1.plot(t, drop / 1e9, "k" + ls, label="released potential energy")
            ax1.plot(t, h["Ek_blocks_J"] / 1e9, "b" + ls, label="kinetic")
            ax1.plot(t, h["friction_contact_J"] / 1e9, "r" + ls, label="friction dissipation")
            ax1.plot(t, h["damping_contact_J"] / 1e9, "g" + ls, label="contact damping")
        ax2.plot(t, rel, ls, label=name)
    ax1.set_ylabel("energy [GJ]")
    ax1.legend()
    ax1.grid(alpha=0.3)
    ax2.axhline(1.0, color="k", lw=0.8)
    ax2.set_ylabel("balance error / released PE [%]")
    ax2.set_xlabel("t [s]")
    ax2.legend()
    ax2.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(a.out + "_energy.png", dpi=110)
    state = os.path.join(a.runs[0], "state.h5")
    if os.path.exists(state):
        import h5py
        with h5py.File(state, "r") as f:
            p = f["blocks/points_m"][:]
        c = p.reshape(-1, 8, 3).mean(axis=1)
        fig, ax = plt.subplots(figsize=(6, 8))
        sc = ax.scatter(c[:, 0], c[:, 1], c=c[:, 2], s=6, cmap="viridis")
        for x, lab in ((-10, "source bank (water line)"), (0, "bed"), (2.68, ""), (20, "opposite bank")):
            ax.axvline(x, color="grey", lw=0.6)
        ax.axhline(0, color="k", lw=1.5)
        ax.axhline(150, color="k", lw=1.5)
        ax.set_aspect("equal")
        ax.set_xlabel("x [m] (across the river)")
        ax.set_ylabel("y [m] (along the river; end walls at 0 and 150)")
        fig.colorbar(sc, label="block centre height z [m]")
        ax.set_title("final deposit: %s" % os.path.basename(os.path.normpath(a.runs[0])))
        fig.tight_layout()
        fig.savefig(a.out + "_deposit.png", dpi=110)


if __name__ == "__main__":
    main()
