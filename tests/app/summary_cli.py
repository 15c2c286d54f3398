#!/usr/bin/env python3
"""The run metrics end to end (docs/outputs.md "Wave metrics", "Run summary", "Landslide dam").

  summary_cli.py RB WAVE_CASE DAM_CASE OUT [MPIEXEC ...]

Runs WAVE_CASE (water only) and DAM_CASE (blocks with metrics.dam) with the riverblock binary RB
into OUT/, then checks, independently of the C++ code that wrote them:
  * summary.json parses, and its metrics equal the maxima, their times and the final values of
    history.csv computed here; summary.csv holds the same numbers;
  * the wave arrival times equal the first crossing of the threshold by the eta_abs_max_y_*
    columns, linearly interpolated between the bracketing rows (recomputed here);
  * the running maxima equal the maxima of the instantaneous columns so far;
  * the dam files: their volumes sum to the summary's volume in the river, the blocks' volume is
    the 1 m cube's, the highest bin is the dam height; plot_dam.py makes the two PNGs;
  * the arrival time against the long-wave speed sqrt(g d), and the same at both ends (symmetry);
  * a run stopped at step 400 and restarted from its checkpoint has the same summary metrics
    (bitwise on 1 rank; to round-off when continued on 2 ranks);
  * with MPIEXEC: the wave case on 2 ranks gives the same wave columns to round-off.
"""
import csv
import json
import math
import os
import shutil
import subprocess
import sys

failures = []


def check(cond, msg):
    if not cond:
        failures.append(msg)
        print("FAIL:", msg)


def close(a, b, tol, msg):
    ok = (a is None and b is None) or (a is not None and b is not None and
                                       (abs(a - b) <= tol * max(1.0, abs(b))))
    check(ok, f"{msg}: {a} vs {b}")


def run(cmd, out):
    shutil.rmtree(out, ignore_errors=True)
    r = subprocess.run(cmd + ["--out", out], capture_output=True, text=True)
    if r.returncode != 0:
        print(r.stdout, r.stderr)
        sys.exit(f"{' '.join(cmd)} exited with {r.returncode}")


def history(out):
    with open(os.path.join(out, "history.csv")) as f:
        rows = list(csv.DictReader(f))
    cols = {k: [float(r[k]) if r[k] not in ("", "nan", "-nan") else math.nan for r in rows] for k in rows[0]}
    return cols


def maximum(cols, name):
    """Largest non-NaN value and the time of its first occurrence."""
    best, t = None, None
    for v, tt in zip(cols[name], cols["t_s"]):
        if not math.isnan(v) and (best is None or v > best):
            best, t = v, tt
    return best, t


def last(cols, name):
    v = cols[name][-1]
    return None if math.isnan(v) else v


def summary(out):
    with open(os.path.join(out, "summary.json")) as f:
        s = json.load(f)
    with open(os.path.join(out, "summary.csv")) as f:
        rows = list(csv.DictReader(f))
    check(len(rows) == 1, "summary.csv has one row")
    for k, v in s["metrics"].items():
        c = rows[0].get(k)
        check(c is not None, f"summary.csv has {k}")
        if c is not None:
            close(float(c) if c != "" else None, v, 1e-15, f"summary.csv {k} = summary.json")
    return s


def arrival(cols, name, thr):
    prev_t = prev_v = None
    for v, t in zip(cols[name], cols["t_s"]):
        if math.isnan(v):
            continue
        if v >= thr:
            if prev_v is not None and prev_v < thr and v > prev_v:
                return prev_t + (thr - prev_v) / (v - prev_v) * (t - prev_t)
            return t
        prev_t, prev_v = t, v
    return None


def check_wave(out, thr):
    cols, s = history(out), summary(out)
    m = s["metrics"]
    for key, col in [("eta_max", "eta_max_m"), ("eta_max_outside_splash", "eta_max_outside_splash_m"),
                     ("water_Ek_max", "Ek_water_J")]:
        v, t = maximum(cols, col)
        unit = "_J" if key.startswith("water") else "_m"
        close(m[key + unit], v, 1e-15, f"{key} = max of {col}")
        close(m[key + "_t_s"], t, 1e-15, f"{key} time")
    close(m["water_Ek_final_J"], last(cols, "Ek_water_J"), 1e-15, "final water Ek")
    close(m["steps"], cols["step"][-1], 0, "steps")
    close(m["mean_dt_s"], cols["t_s"][-1] / cols["step"][-1], 1e-14, "mean dt")
    close(m["energy_error_rel_final"], last(cols, "energy_error_rel"), 1e-15, "final energy error")
    for end in ("y_min", "y_max"):
        a = arrival(cols, f"eta_abs_max_{end}_m", thr)
        check(a is not None, f"the wave reached the {end} end")
        close(m[f"wave_arrival_{end}_s"], a, 1e-12, f"arrival at {end} recomputed from eta_abs_max_{end}_m")
    # Physics: the long-wave speed sqrt(g d) = 1.566 m/s over the 0.525 m from the ridge's edge
    # (y = 0.55 / 0.65 m) to the end rows' centres (y = 0.025 / 1.175 m) gives 0.335 s; the front
    # must cross the 0.02 m threshold within a factor 1.5 of it, and at both ends alike (symmetry).
    for end in ("y_min", "y_max"):
        a = m[f"wave_arrival_{end}_s"]
        check(a is not None and 0.335 / 1.5 < a < 0.335 * 1.5, f"arrival at {end} = {a} s vs 0.335 s")
    close(m["wave_arrival_y_min_s"], m["wave_arrival_y_max_s"], 1e-6, "symmetric arrivals")
    # Running maxima: at every row, the max of the instantaneous column so far.
    run_max = -math.inf
    for k, v in enumerate(cols["eta_max_m"]):
        run_max = max(run_max, v)
        close(cols["eta_max_running_m"][k], run_max, 1e-15, f"running max at row {k}")
    check(m["eta_max_outside_splash_m"] <= m["eta_max_m"], "outside-splash max <= max")
    check(s["columns"]["eta_quarter_m"]["max"] is not None, "gauge column eta_quarter_m")
    # The ridge: eta = 0.15 m over the still level at t = 0, inside the splash zone.
    close(cols["eta_max_m"][0], 0.15, 1e-9, "eta_max at t = 0 (the ridge)")
    close(cols["eta_max_outside_splash_m"][0], 0.0, 1e-9, "eta outside the splash zone at t = 0")
    return cols


def check_dam(out, rb_dir):
    s = summary(out)
    m = s["metrics"]
    with open(os.path.join(out, "dam_height_map.csv")) as f:
        bins = list(csv.DictReader(f))
    with open(os.path.join(out, "dam_profile.csv")) as f:
        prof = list(csv.DictReader(f))
    close(sum(float(b["volume_m3"]) for b in bins), m["dam_volume_in_river_m3"], 1e-12, "bin volumes sum")
    close(sum(float(p["volume_m3"]) for p in prof), m["dam_volume_in_river_m3"], 1e-12, "profile volumes sum")
    close(m["blocks_volume_m3"], 1.0, 2e-3, "blocks' volume = the 1 m cube's")
    close(m["dam_volume_in_river_m3"], 1.0, 2e-3, "all of it inside the region")
    close(max(float(b["height_m"]) for b in bins), m["dam_height_m"], 1e-15, "dam height = highest bin")
    close(max(float(p["max_height_m"]) for p in prof), m["dam_height_m"], 1e-15, "profile max = dam height")
    cols = history(out)
    v, t = maximum(cols, "v_bar_blocks_m_s")
    close(m["blocks_v_bar_max_m_s"], v, 1e-15, "v_bar max")
    close(m["blocks_v_bar_max_t_s"], t, 1e-15, "v_bar max time")
    close(m["friction_dissipation_J"], last(cols, "friction_contact_J"), 1e-15, "friction dissipation")
    try:
        import matplotlib  # noqa: F401
        r = subprocess.run([sys.executable, os.path.join(rb_dir, "scripts", "plot_dam.py"), out],
                           capture_output=True, text=True)
        check(r.returncode == 0, f"plot_dam.py: {r.stderr}")
        for f in ("dam_height_map.png", "dam_profile.png"):
            check(os.path.getsize(os.path.join(out, f)) > 1000, f"{f} written")
    except ImportError:
        print("matplotlib not available: plot_dam.py not tried")


def main():
    rb, wave_case, dam_case, out = sys.argv[1:5]
    mpiexec = sys.argv[5:]
    rb_dir = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    run([rb, "run", wave_case], os.path.join(out, "wave_np1"))
    c1 = check_wave(os.path.join(out, "wave_np1"), 0.02)
    # Restart: stop at step 400 with a checkpoint, continue to the end; the summary's metrics
    # (but the wall time, the memory and the stop reason) equal the uninterrupted run's, bitwise.
    with open(wave_case) as f:
        text = f.read()
    stop_case = os.path.join(out, "wave_stop.yaml")
    full_case = os.path.join(out, "wave_full.yaml")
    os.makedirs(out, exist_ok=True)
    with open(stop_case, "w") as f:
        f.write(text.replace("  end_time: 0.8\n", "  end_time: 0.8\n  max_steps: 400\n")
                .replace("checkpoint_at_end: false", "checkpoint_at_end: true"))
    with open(full_case, "w") as f:
        f.write(text.replace("checkpoint_at_end: false", "checkpoint_at_end: true"))
    restarted = os.path.join(out, "wave_restart")
    run([rb, "run", stop_case], restarted)
    r = subprocess.run([rb, "run", full_case, "--out", restarted, "--restart", os.path.join(restarted, "checkpoint.h5")],
                       capture_output=True, text=True)
    check(r.returncode == 0, f"restart: {r.stderr}")
    m1 = summary(os.path.join(out, "wave_np1"))["metrics"]
    m2 = summary(restarted)["metrics"]
    for k in m1:
        if k not in ("wall_time_s", "peak_rss_max_rank_MB", "peak_rss_all_ranks_MB"):
            check(m1[k] == m2[k], f"restarted run: {k} = {m2[k]}, uninterrupted {m1[k]}")
    run([rb, "run", dam_case], os.path.join(out, "dam_np1"))
    check_dam(os.path.join(out, "dam_np1"), rb_dir)
    if mpiexec:
        run(mpiexec + ["-n", "2", rb, "run", wave_case], os.path.join(out, "wave_np2"))
        c2 = check_wave(os.path.join(out, "wave_np2"), 0.02)
        for name in c1:
            if name.startswith("eta_") or name.startswith("wave_arrival"):
                for k, (a, b) in enumerate(zip(c1[name], c2[name])):
                    if math.isnan(a) and math.isnan(b):
                        continue
                    close(b, a, 1e-7, f"{name} row {k}: 2 ranks vs 1")
    if mpiexec:
        # Restart on another rank count: stopped on 1 rank, continued on 2 (the still depths come
        # back from the checkpoint's global array into the other layout); round-off agreement.
        other = os.path.join(out, "wave_restart_np2")
        run([rb, "run", stop_case], other)
        r = subprocess.run(mpiexec + ["-n", "2", rb, "run", full_case, "--out", other, "--restart",
                                      os.path.join(other, "checkpoint.h5")], capture_output=True, text=True)
        check(r.returncode == 0, f"restart on 2 ranks: {r.stderr}")
        m3 = summary(other)["metrics"]
        for k in ("eta_max_outside_splash_m", "eta_max_outside_splash_t_s", "eta_min_m", "wave_arrival_y_min_s",
                  "wave_arrival_y_max_s", "water_Ek_max_J", "steps"):
            close(m3[k], m1[k], 1e-7, f"restarted on 2 ranks: {k}")
    if failures:
        sys.exit(f"{len(failures)} check(s) failed")
    print("all checks passed")


main()
