#!/usr/bin/python3
"""The laboratory-rockfall metrics (validation/lab_rockfall/metrics.py) on a synthetic state.h5 with a
hand-computed answer.

A 2 x 2 x 2 assembly of 0.1 m cubes (rho = 2540 kg/m^3) rests on a 35° slope that falls towards +x,
so each cube is on exactly one of the front/rear faces and one of the top/bottom faces. Every cube is
moved rigidly by a known vector (and one is also turned about its centre, which must not move it):
    front-bottom (4, 0, -2) m, rear-bottom (2, 0, -2) m, front-top (4, 1.5, -2) m, rear-top (2, 1.5, -2) m.
By hand: the cube run-outs are 4, 2, sqrt(4^2 + 1.5^2) = sqrt(18.25), sqrt(2^2 + 1.5^2) = 2.5 m, so the
face means are front (4 + sqrt(18.25))/2, rear (2 + 2.5)/2 = 2.25, top (sqrt(18.25) + 2.5)/2, bottom
(4 + 2)/2 = 3 m; the gravity centre moves by the mean vector (3, 0.75, -2) m: L_cg = sqrt(9 + 0.5625) m,
H_cg = 2 m, mu_eq = 2 / sqrt(9.5625); the mass is 8 x 2540 x 0.001 = 20.32 kg.
Usage: test_lab_rockfall_metrics.py METRICS_PY WORK_DIR   (exit 0: pass)
"""
import csv
import math
import os
import subprocess
import sys

import h5py
import numpy as np

metrics_py, work = sys.argv[1], sys.argv[2]
os.makedirs(work, exist_ok=True)
th = math.radians(35.0)
d = np.array([math.cos(th), 0, -math.sin(th)])  # downslope
n = np.array([math.sin(th), 0, math.cos(th)])   # slope normal
e_y = np.array([0.0, 1.0, 0.0])
a = 0.1
# unit-cube corners in VTK hexahedron order, in the slope frame (along d, along y, along n)
corners = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0), (0, 0, 1), (1, 0, 1), (1, 1, 1), (0, 1, 1)]
base = np.array([-2.0, 0.0, 1.4])  # a point of the slope plane (any: the metrics are differences)
moves = {(1, 0): (4, 0, -2), (0, 0): (2, 0, -2), (1, 1): (4, 1.5, -2), (0, 1): (2, 1.5, -2)}  # (front?, top?)
X, x, conn, bid = [], [], [], []
b = 0
for i in range(2):          # along the slope: i = 1 is further downslope (the front)
    for j in range(2):      # across
        for k in range(2):  # normal: k = 1 is the top layer
            pts0 = [base + a * ((i + ci) * d + (j + cj) * e_y + (k + ck) * n) for ci, cj, ck in corners]
            c0 = np.mean(pts0, axis=0)
            if b == 5:  # turn this cube by 40° about an oblique axis through its centre
                ax = np.array([1.0, 2.0, 3.0]) / math.sqrt(14.0)
                K = np.array([[0, -ax[2], ax[1]], [ax[2], 0, -ax[0]], [-ax[1], ax[0], 0]])
                R = np.eye(3) + math.sin(0.7) * K + (1 - math.cos(0.7)) * K @ K
            else:
                R = np.eye(3)
            mv = np.array(moves[(i, k)], dtype=float)
            pts1 = [c0 + R @ (p - c0) + mv for p in pts0]
            conn.append(list(range(len(X), len(X) + 8)))
            X += pts0
            x += pts1
            bid.append(b)
            b += 1
X, x = np.array(X), np.array(x)
case_yaml = """case:
  name: synthetic_2x2x2
lagrange:
  materials:
    - {name: granite, E: 5.0e9, nu: 0.25, rho: 2540}
terrain:
  - {type: chute, angle_deg: 35, slope_length: 4, runout_length: 10, width_slope: 2, width_runout_end: 6, origin: [0, 0, 0], translate: [0, 0, 0]}
gravity: [0, 0, -9.81]
"""
run = os.path.join(work, "run")
os.makedirs(run, exist_ok=True)
with h5py.File(os.path.join(run, "state.h5"), "w") as f:
    f.attrs["case_yaml"] = case_yaml
    f.attrs["time_s"] = 5.0
    f.attrs["step"] = 1000.0
    f["/blocks/points_m"] = x
    f["/blocks/connectivity"] = np.array(conn, dtype=np.int64)
    f["/blocks/point/displacement_m"] = x - X
    f["/blocks/point/velocity_m_s"] = np.zeros_like(x)
    f["/blocks/cell/block_id"] = np.array(bid, dtype=float)
    f["/blocks/cell/material_id"] = np.zeros(len(bid))
out = os.path.join(work, "out")
subprocess.run(["/usr/bin/python3", metrics_py, out, run], check=True)
with open(os.path.join(out, "summary.csv")) as f:
    row = next(csv.DictReader(f))
expect = {
    "cubes": 8, "L_cg_m": math.sqrt(9.5625), "H_cg_m": 2.0, "mu_eq": 2.0 / math.sqrt(9.5625),
    "runout_front_m": (4 + math.sqrt(18.25)) / 2, "runout_rear_m": 2.25,
    "runout_top_m": (math.sqrt(18.25) + 2.5) / 2, "runout_bottom_m": 3.0,
    "travel_mean_m": (4 + 2 + math.sqrt(18.25) + 2.5) / 4, "dt_mean_s": 5.0 / 1000,
}
bad = []
for k, v in expect.items():
    got = float(row[k])
    ok = abs(got - v) <= 1e-9 * max(1.0, abs(v))
    print(f"{k}: {got:.12g} expected {v:.12g} {'ok' if ok else 'WRONG'}")
    if not ok:
        bad.append(k)
with open(os.path.join(out, "synthetic_2x2x2_positions.csv")) as f:
    pos = list(csv.DictReader(f))
mass = sum(float(p["mass_kg"]) for p in pos)
print(f"mass {mass:.12g} kg expected 20.32; groups front/rear/top/bottom:",
      [sum(int(p[g]) for p in pos) for g in ("front", "rear", "top", "bottom")])
if abs(mass - 20.32) > 1e-9 or any(sum(int(p[g]) for p in pos) != 4 for g in ("front", "rear", "top", "bottom")):
    bad.append("mass or group sizes")
# the turned cube (block 5: i = 1 front, k = 1 top) ends exactly 4 + c0 shifted: its run-out sqrt(18.25)
p5 = next(p for p in pos if p["block_id"] == "5")
if abs(float(p5["runout_m"]) - math.sqrt(18.25)) > 1e-9 or p5["front"] != "1" or p5["top"] != "1":
    bad.append("turned cube")
if not os.path.exists(os.path.join(out, "lab_rockfall.png")):
    bad.append("no plot")
# Where the cubes ended, against the chute's outline and the ground around its run-out. The final
# centres are 0.51-0.65 m below z = 0: beyond the 0.5 m tolerance all 8 are off the chute and, with
# no ground, fell out. With the chute lowered by 0.6 m (translate; the other metrics are differences
# and do not change) they lie within 0.05 m of its level: the four at y = 0.05, 0.15 m are on the
# run-out (half width 1 + 0.2 x >= 1.01 m at x = 0.07-2.21 m); the four at y = 1.55, 1.65 m are beside it,
# off the chute, and fell out unless a ground margin (here 3 m) holds them.
r_all = row
if (int(r_all["off_chute"]), int(r_all["lost"])) != (8, 8):
    bad.append(f"off chute / fell out {r_all['off_chute']} / {r_all['lost']}, expected 8 / 8")
for margin, lost in ((None, 4), (3.0, 0)):
    extra = f", ground_margin: {margin}" if margin is not None else ""
    yaml_v = case_yaml.replace("translate: [0, 0, 0]}", "translate: [0, 0, -0.6]" + extra + "}")
    with h5py.File(os.path.join(run, "state.h5"), "a") as f:
        f.attrs["case_yaml"] = yaml_v
    out_v = os.path.join(work, f"out_ground_{margin}")
    subprocess.run(["/usr/bin/python3", metrics_py, out_v, run], check=True, stdout=subprocess.DEVNULL)
    with open(os.path.join(out_v, "summary.csv")) as f:
        rv = next(csv.DictReader(f))
    got = (int(rv["off_chute"]), int(rv["lost"]), float(rv["L_cg_m"]))
    print(f"chute lowered 0.6 m, ground_margin {margin}: off chute {got[0]}, fell out {got[1]} (expected 4, {lost})")
    if got[:2] != (4, lost) or abs(got[2] - math.sqrt(9.5625)) > 1e-9:
        bad.append(f"ground margin {margin}")
# The hillside (chute `hillside: true`): beside the slope, in the slope's plane, out to the ground's
# half width W = max(w0, w1)/2 + g = 3 + 3 = 6 m. Points 1 m up the slope (u = -cos 35°), by hand:
# on the plane at y = 3 m and y = -5.9 m (inside W) are on it; 0.6 m below the plane, or at y = 6.2 m
# (beyond W), or with the hillside off, they are not; the run-out's ground is unaffected.
sys.path.insert(0, os.path.dirname(os.path.abspath(metrics_py)))
import metrics as lab_metrics  # noqa: E402
geo = {"theta": th, "L": 4.0, "Lr": 10.0, "w0": 2.0, "w1": 6.0, "ground": 3.0, "hillside": True}
u1, z1 = -math.cos(th), math.sin(th)
P = np.array([[u1, 3.0, z1], [u1, -5.9, z1], [u1, 3.0, z1 - 0.6], [u1, 6.2, z1], [5.0, 5.0, 0.0]])
want = [True, True, False, False, True]
got_h = list(lab_metrics.on_ground(P, np.zeros(3), geo))
got_n = list(lab_metrics.on_ground(P, np.zeros(3), dict(geo, hillside=False)))
print(f"hillside: on the ground/hillside {got_h} (expected {want}); without it {got_n}")
if got_h != want or got_n != [False, False, False, False, True]:
    bad.append("hillside")
print("FAIL: " + ", ".join(bad) if bad else "PASS")
sys.exit(1 if bad else 0)
