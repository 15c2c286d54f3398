#!/usr/bin/python3
"""Surge front of the dam-break runs against Koshizuka & Oka (1996).

Reads results/<case>/history.csv (column water_front_x_m: the furthest bottom-row water,
x_lo + alpha h of the last bottom cell with alpha >= 0.5) and the measured front
(../shared/data/koshizuka_oka_1996_front_pysph.csv: T = t sqrt(2g/L), Z = x/L, L = 0.146 m).
Writes front.png and front_errors.md: for each case the front Z interpolated at the measured T
(up to the wall, Z < 4), the error, and its RMS — unshifted in time. The experiment's gate takes
a little time to lift, which delays the measured front early on; no time shift is applied.
"""
import csv, math, os, sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

here = os.path.dirname(os.path.abspath(__file__))
results = sys.argv[1] if len(sys.argv) > 1 else os.path.join(here, "results")
data_file = os.path.join(here, "..", "..", "..", "shared", "data", "koshizuka_oka_1996_front_pysph.csv")
if not os.path.exists(data_file):
    data_file = "/work/shared/data/koshizuka_oka_1996_front_pysph.csv"
L, g = 0.146, 9.81

exp = []
with open(data_file) as f:
    rows = [l for l in f if not l.startswith("#")]
for r in list(csv.reader(rows))[1:]:
    exp.append((float(r[0]), float(r[1])))

def interp(xs, ys, x):
    for i in range(1, len(xs)):
        if xs[i] >= x:
            t = (x - xs[i - 1]) / (xs[i] - xs[i - 1])
            return ys[i - 1] + t * (ys[i] - ys[i - 1])
    return float("nan")

fig, ax = plt.subplots(figsize=(6, 4.5))
ax.plot([e[0] for e in exp], [e[1] for e in exp], "ko", label="Koshizuka & Oka (1996), measured")
lines = ["# Dam-break surge front: riverblock against Koshizuka & Oka (1996)", "",
         "Z = x/L at the measured T = t sqrt(2g/L), no time shift; only points with Z_exp < 4 (before the wall).", ""]
for name in sorted(os.listdir(results)):
    h = os.path.join(results, name, "history.csv")
    if not os.path.exists(h):
        continue
    with open(h) as f:
        rows = list(csv.DictReader(f))
    T = [float(r["t_s"]) * math.sqrt(2 * g / L) for r in rows]
    Z = [float(r["water_front_x_m"]) / L for r in rows]
    ax.plot(T, Z, "-", label=name)
    errs = []
    lines += [f"## {name}", "", "| T | Z measured | Z riverblock | error |", "|---|---|---|---|"]
    for Te, Ze in exp:
        if Ze >= 4 or Te > T[-1]:
            continue
        Zs = interp(T, Z, Te)
        errs.append(Zs - Ze)
        lines.append(f"| {Te:.2f} | {Ze:.2f} | {Zs:.2f} | {Zs - Ze:+.2f} |")
    if errs:
        rms = math.sqrt(sum(e * e for e in errs) / len(errs))
        lines += ["", f"RMS error of Z, all points before the wall: {rms:.3f} (mean {sum(errs) / len(errs):+.3f}) over {len(errs)} points"]
    # The measure: 0.8 <= T <= 3.0, unshifted and with the best single time shift s in
    # [0, 0.3] (the simulation delayed by s: Z_sim(T - s) against Z_exp(T), for the gate's lift).
    def window_rms(shift):
        e = [interp(T, Z, Te - shift) - Ze for Te, Ze in exp if 0.8 <= Te <= 3.0 and Ze < 4]
        return math.sqrt(sum(x * x for x in e) / len(e)) if e else float("nan")
    best = min((window_rms(k / 100), k / 100) for k in range(0, 31))
    lines += [f"RMS over 0.8 <= T <= 3.0: unshifted {window_rms(0.0):.3f}; best shift +{best[1]:.2f} in T: {best[0]:.3f}",
              "(OpenFOAM interFoam at h = 5 mm, issue #3: 0.33 unshifted, 0.10 after +0.28)", ""]
ax.set_xlabel("T = t sqrt(2g/L)")
ax.set_ylabel("Z = x/L")
ax.set_xlim(0, 3.5)
ax.set_ylim(0.8, 4.2)
ax.grid(alpha=0.3)
ax.legend()
fig.tight_layout()
fig.savefig(os.path.join(here, "front.png"), dpi=120)
with open(os.path.join(here, "front_errors.md"), "w") as f:
    f.write("\n".join(lines) + "\n")
print("\n".join(lines))
