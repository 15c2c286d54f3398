#!/usr/bin/env python3
"""Overlay the throw of several runs (the *_spray.csv of spray.py and the *_launch.csv of launch.py).

Usage: /usr/bin/python3 validation/dry_source_rock/spray_compare.py --out PNG LABEL=PREFIX [LABEL=PREFIX ...]

PREFIX is what spray.py and launch.py were given as --out: PREFIX_spray.csv and PREFIX_launch.csv
are read (the launch file is optional). Three panels against time: the blocks on the opposite
slope (x > 60 m), the fastest block's speed, and the blocks faster than launch.py's --speed.
"""
import argparse
import csv
import os

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt


def read(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", required=True)
    ap.add_argument("runs", nargs="+", help="LABEL=PREFIX")
    a = ap.parse_args()
    fig, ax = plt.subplots(1, 3, figsize=(15, 4.5))
    for item in a.runs:
        label, prefix = item.rsplit("=", 1)  # labels may hold "=", paths do not
        s = read(prefix + "_spray.csv")
        t = [float(r["t_s"]) for r in s]
        ax[0].plot(t, [int(r["opposite_slope"]) for r in s], "o-", ms=3, label=label)
        ax[1].plot(t, [float(r["speed_max_m_s"]) for r in s], "o-", ms=3, label=label)
        if os.path.exists(prefix + "_launch.csv"):
            q = read(prefix + "_launch.csv")
            ax[2].plot([float(r["t_s"]) for r in q], [int(r["fast"]) for r in q], "o-", ms=3, label=label)
    ax[0].set_ylabel("blocks on the opposite slope (x > 60 m)")
    ax[1].set_ylabel("fastest block [m/s]")
    ax[2].set_ylabel("blocks faster than 45 m/s")
    for q in ax:
        q.set_xlabel("t [s]")
        q.grid(alpha=0.3)
        q.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(a.out, dpi=110)
    print("wrote", a.out)


if __name__ == "__main__":
    main()
