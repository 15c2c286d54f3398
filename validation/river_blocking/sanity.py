#!/usr/bin/python3
"""Physical sanity of a river run (issue #7 item 5), from its history.csv.

Usage: /usr/bin/python3 validation/river_blocking/sanity.py RUN_DIR [RUN_DIR ...] [--csv OUT.csv]
       [--slope-deg 45] [--mu 0.2] [--g 9.81] [--release-s 1.0]

Checks, per run (each a line PASS/FAIL with the measured figure), over every history row:
  * water mass: |m(t) + outflow(t) + removed(t) - m(0)| / m(0) <= 1e-12 (round-off; issue #3's bound)
    (water_mass_kg, water_outflow_kg: what left through the open top, water_trace_removed_kg: the
    isolated traces removed by euler.trace_cutoff, when the run has that column);
  * block mass: |M(t) - M(0)| / M(0) <= 1e-12 (blocks_mass_kg);
  * energy balance: |energy_error_J| / the potential energy the blocks have released so far
    (max over t' <= t of Ep_blocks(release) - Ep_blocks(t'), from the release on, where it exceeds
    1 % of its final value) <= 2 %;
  * k = 0 (a single block): from 0.2 s after the release until the first row with a wet coupling
    point (fsi_points_wet > 0), the block slides as one rigid body down the source slope: the
    along-slope acceleration of its centre of mass, a least-squares fit of s(t) = s0 + v0 t + a t^2/2,
    equals g (sin θ - μ cos θ) within 1 %; its rotational kinetic energy stays below 1e-3 of the
    translational; its centre moves off the slope's plane (along the normal) by less than 0.01 m.
Reports (not checked): v-bar and the water's kinetic energy at the end; the trace mass removed.
Exit status 0 when every check of every run passes, 1 otherwise.
"""
import argparse
import csv
import math
import os
import sys

import numpy as np


def read(run):
    with open(os.path.join(run, "history.csv")) as f:
        rows = list(csv.DictReader(f))
    if not rows:
        raise SystemExit(f"sanity.py: {run}/history.csv has no rows")
    return {k: np.array([float(r[k]) if r[k] not in ("", "nan") else np.nan for r in rows]) for k in rows[0]}


def check(run, a):
    h = read(run)
    t = h["t_s"]
    out, ok = [], True

    def verdict(name, value, limit, unit="", fmt="{:.3g}"):
        nonlocal ok
        good = bool(value <= limit)
        ok &= good
        out.append((name, (fmt.format(value) + unit), ("<= " + fmt.format(limit) + unit), "PASS" if good else "FAIL"))

    m0 = h["water_mass_kg"][0]
    # Rows written before the column existed (a run restarted from an older checkpoint) removed nothing.
    removed = np.nan_to_num(h.get("water_trace_removed_kg", np.zeros_like(t)), nan=0.0)
    verdict("water mass + outflow + removed traces, max relative drift",
            float(np.max(np.abs(h["water_mass_kg"] + h["water_outflow_kg"] + removed - m0)) / m0), 1e-12)
    M = h["blocks_mass_kg"]
    verdict("block mass, max relative drift", float(np.max(np.abs(M - M[0])) / M[0]), 1e-12)
    rel = t >= a.release_s
    Ep = h["Ep_blocks_J"]
    i0 = int(np.argmax(rel))
    released = np.maximum.accumulate(np.where(rel, Ep[i0] - Ep, 0.0))
    use = rel & (released > 0.01 * released[-1])
    err = np.abs(h["energy_error_J"][use]) / released[use]
    j = int(np.argmax(err))
    verdict(f"energy balance error / released PE of the blocks (largest, at t = {t[use][j]:.2f} s)",
            100 * float(err[j]), 2.0, " %", "{:.2f}")
    info = [("released PE of the blocks at the end", f"{released[-1]:.4g} J"),
            ("v-bar at the end", f"{h['v_bar_blocks_m_s'][-1]:.3g} m/s"),
            ("Ek of the water at the end", f"{h['Ek_water_J'][-1]:.4g} J"),
            ("end time", f"{t[-1]:.2f} s")]
    if "water_trace_removed_kg" in h:
        info.append(("water removed as traces (euler.trace_cutoff) by the end",
                     f"{removed[-1]:.4g} kg = {removed[-1] / m0:.3g} of the water"))
    if int(h["blocks"][0]) == 1:  # k = 0
        th = math.radians(a.slope_deg)
        d = np.array([math.cos(th), 0.0, -math.sin(th)])  # down the source slope (it rises towards -x)
        n = np.array([math.sin(th), 0.0, math.cos(th)])
        wet = np.nonzero(h["fsi_points_wet"] > 0)[0]
        t_wet = t[wet[0]] if len(wet) else t[-1]
        win = (t >= a.release_s + 0.2) & (t < t_wet)
        X = np.stack([h["blocks_com_x_m"], h["blocks_com_y_m"], h["blocks_com_z_m"]], axis=1)[win]
        tw = t[win]
        s = X @ d
        A = np.stack([np.ones_like(tw), tw, 0.5 * tw ** 2], axis=1)
        acc = float(np.linalg.lstsq(A, s, rcond=None)[0][2])
        want = a.g * (math.sin(th) - a.mu * math.cos(th))
        info.append(("k = 0 sliding window", f"{tw[0]:.2f}-{tw[-1]:.2f} s (first wet point at {t_wet:.2f} s)"))
        verdict(f"k = 0: along-slope acceleration {acc:.4f} m/s^2 vs g (sin θ - μ cos θ) = {want:.4f}, relative error",
                100 * abs(acc - want) / want, 1.0, " %", "{:.3f}")
        rot = h["Ek_rot_blocks_J"][win] / np.maximum(h["Ek_trans_blocks_J"][win], 1e-300)
        verdict("k = 0: Ek_rot / Ek_trans, largest in the window", float(np.max(rot)), 1e-3)
        off = X @ n
        verdict("k = 0: centre's motion along the slope normal, largest", float(np.max(np.abs(off - off[0]))), 0.01, " m")
    return ok, out, info


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--csv", help="write every check as a CSV row (run, check, value, limit, verdict)")
    ap.add_argument("--slope-deg", type=float, default=45.0, help="° the source slope (DESIGN.md §3.2)")
    ap.add_argument("--mu", type=float, default=0.2, help="block-terrain friction (DESIGN.md §2.4)")
    ap.add_argument("--g", type=float, default=9.81, help="m/s^2")
    ap.add_argument("--release-s", type=float, default=1.0, help="s, the end of the equilibrium stage")
    a = ap.parse_args()
    all_ok, table = True, []
    for run in a.runs:
        ok, out, info = check(run, a)
        all_ok &= ok
        print(f"{run}: {'PASS' if ok else 'FAIL'}")
        for name, value, limit, v in out:
            print(f"  {v}  {name}: {value} ({limit})")
            table.append((run, name, value, limit, v))
        for name, value in info:
            print(f"        {name}: {value}")
            table.append((run, name, value, "", ""))
    if a.csv:
        with open(a.csv, "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["run", "check", "value", "limit", "verdict"])
            w.writerows(table)
    sys.exit(0 if all_ok else 1)


if __name__ == "__main__":
    main()
