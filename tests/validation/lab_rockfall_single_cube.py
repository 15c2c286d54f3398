#!/usr/bin/python3
"""One laboratory-rockfall cube on the chute's 35° slope (tests/data/lab_rockfall/single_cube_slope.yaml),
run by the program from the case file, against independent truths:

* tan 35° = 0.700 > mu = 0.63, so the rigid cube slides at a = g (sin 35° - 0.63 cos 35°) = 0.56418 m/s^2;
  the acceleration fitted to the history's centre of mass (s(t) along the slope, 0.1 s < t <= 1 s)
  must agree within 1 % (the margin sin - mu cos is 10 % of sin 35°, so 1 % of a is 0.1 % of the
  friction force);
* the lab-rockfall metrics of its final state (validation/lab_rockfall/metrics.py): the cube is still
  on the slope, so its equivalent friction coefficient H_cg / L_cg is the slope's tan 35° (within
  1e-4: the cube only sinks by its penalty depth, 3e-7 m), and its run-out L_cg is the horizontal part
  of 1/2 a t^2 (within 1 %), and equals the history's centre-of-mass travel (within 1e-9 m, two
  independent computations of one state).
Usage: lab_rockfall_single_cube.py RIVERBLOCK CASE METRICS_PY WORK_DIR   (exit 0: pass)
"""
import csv
import math
import os
import subprocess
import sys

import numpy as np

rb, case, metrics_py, work = sys.argv[1:5]
g, theta, mu = 9.81, math.radians(35.0), 0.63
run = os.path.join(work, "run")
subprocess.run([rb, "run", case, "--out", run], check=True, stdout=subprocess.DEVNULL)
with open(os.path.join(run, "history.csv")) as f:
    rows = list(csv.DictReader(f))
t = np.array([float(r["t_s"]) for r in rows])
x = np.array([float(r["blocks_com_x_m"]) for r in rows])
z = np.array([float(r["blocks_com_z_m"]) for r in rows])
s = (x - x[0]) * math.cos(theta) - (z - z[0]) * math.sin(theta)  # downslope travel
m = t > 0.1
a = 2 * np.polyfit(t[m], s[m], 2)[0]
a_true = g * (math.sin(theta) - mu * math.cos(theta))
bad = []
print(f"a = {a:.6f} m/s^2, g (sin 35 - 0.63 cos 35) = {a_true:.6f} m/s^2, error {a / a_true - 1:.2e}")
if abs(a / a_true - 1) > 0.01:
    bad.append("acceleration")
out = os.path.join(work, "metrics")
subprocess.run(["/usr/bin/python3", metrics_py, out, run], check=True, stdout=subprocess.DEVNULL)
with open(os.path.join(out, "summary.csv")) as f:
    row = next(csv.DictReader(f))
L, H, mu_eq, T = float(row["L_cg_m"]), float(row["H_cg_m"]), float(row["mu_eq"]), float(row["t_end_s"])
L_true = 0.5 * a_true * T * T * math.cos(theta)
L_hist = abs(x[-1] - x[0])
print(f"L_cg = {L:.6f} m (1/2 a t^2 cos 35 = {L_true:.6f} m, error {L / L_true - 1:.2e}; history {L_hist:.9f} m), "
      f"mu_eq = {mu_eq:.6f} (tan 35 = {math.tan(theta):.6f})")
if abs(L / L_true - 1) > 0.01:
    bad.append("run-out")
if abs(mu_eq - math.tan(theta)) > 1e-4:
    bad.append("mu_eq")
if abs(L - L_hist) > 1e-9:
    bad.append("run-out against the history")
print("FAIL: " + ", ".join(bad) if bad else "PASS")
sys.exit(1 if bad else 0)
