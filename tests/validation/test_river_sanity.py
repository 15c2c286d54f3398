#!/usr/bin/python3
"""validation/river_blocking/sanity.py on synthetic histories with hand-made answers.

A single block (k = 0) is released at t = 1 s on the 45° source slope and slides at
a = g (sin 45° - 0.2 cos 45°) = 5.5494 m/s^2 (s = a (t - 1)^2 / 2 along d = (cos 45°, 0, -sin 45°)) until
it meets the water at t = 2.5 s; its potential energy falls by M g (sin 45°) s; the ledger's error is
0.5 % of that; the water's mass moves to the outflow exactly. Expected: every check passes. Then one
fault at a time, each of which must fail exactly its own check: the acceleration 2 % too large, the
water's mass + outflow off by 1e-11 relative, the energy error 2.5 % of the released energy, a rotation
of 1 % of the translational kinetic energy.
Usage: test_river_sanity.py SANITY_PY WORK_DIR   (exit 0: pass)
"""
import csv
import math
import os
import subprocess
import sys

sanity, work = sys.argv[1], sys.argv[2]
os.makedirs(work, exist_ok=True)
g, th, mu, M = 9.81, math.radians(45), 0.2, 1.5625e7
a_true = g * (math.sin(th) - mu * math.cos(th))
cols = ["t_s", "water_mass_kg", "water_outflow_kg", "blocks", "blocks_mass_kg", "Ep_blocks_J", "energy_error_J",
        "v_bar_blocks_m_s", "Ek_water_J", "fsi_points_wet", "blocks_com_x_m", "blocks_com_y_m", "blocks_com_z_m",
        "Ek_trans_blocks_J", "Ek_rot_blocks_J"]


def history(name, acc=a_true, mass_err=0.0, err_frac=0.005, rot=0.0):
    run = os.path.join(work, name)
    os.makedirs(run, exist_ok=True)
    with open(os.path.join(run, "history.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(cols)
        for i in range(61):
            t = 0.05 * i
            s = 0.5 * acc * max(t - 1.0, 0.0) ** 2
            v = acc * max(t - 1.0, 0.0)
            out = 1000.0 * t
            released = M * g * math.sin(th) * s
            ek = 0.5 * M * v * v
            w.writerow([f"{t:.17g}", f"{2.4e7 - out + (mass_err * 2.4e7 if t > 2 else 0):.17g}", f"{out:.17g}", 1,
                        f"{M:.17g}", f"{1e12 - released:.17g}", f"{err_frac * released:.17g}", f"{v:.17g}", "0",
                        1 if t >= 2.5 else 0, f"{-107 + s * math.cos(th):.17g}", "75",
                        f"{125 - s * math.sin(th):.17g}", f"{ek:.17g}", f"{rot * ek:.17g}"])
    return run


def verdicts(run):
    p = subprocess.run(["/usr/bin/python3", sanity, run, "--csv", os.path.join(run, "checks.csv")],
                       stdout=subprocess.PIPE, text=True)
    print(p.stdout)
    with open(os.path.join(run, "checks.csv")) as f:
        rows = [r for r in csv.DictReader(f) if r["verdict"]]
    return p.returncode, {r["check"]: r["verdict"] for r in rows}


bad = []
rc, v = verdicts(history("good"))
if rc != 0 or set(v.values()) != {"PASS"} or len(v) != 6:
    bad.append(f"good run: exit {rc}, {v}")
for name, kw, which in (("fast", {"acc": 1.02 * a_true}, "k = 0: along-slope"),
                        ("mass", {"mass_err": 1e-11}, "water mass + outflow"),
                        ("energy", {"err_frac": 0.025}, "energy balance error"),
                        ("rotating", {"rot": 0.01}, "k = 0: Ek_rot / Ek")):
    rc, v = verdicts(history(name, **kw))
    failed = [k for k, x in v.items() if x == "FAIL"]
    if rc != 1 or len(failed) != 1 or not failed[0].startswith(which):
        bad.append(f"{name}: exit {rc}, failed {failed} (expected only '{which}...')")
print("FAIL: " + "; ".join(bad) if bad else "PASS")
sys.exit(1 if bad else 0)
