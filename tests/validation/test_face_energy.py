#!/usr/bin/python3
"""validation/river_blocking/face_energy.py on a real run: its face-by-face kinetic energy must add
up to the ledger's Ek_water_J at the checkpoint's time (the same staggered sum, computed
independently from the checkpoint's masses and face velocities), and a bad run folder must give a
one-line error.
Usage: test_face_energy.py RIVERBLOCK CASE FACE_ENERGY_PY WORK_DIR   (exit 0: pass)
"""
import csv
import os
import re
import shutil
import subprocess
import sys

rb, case, tool, work = sys.argv[1:5]
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
run = os.path.join(work, "run")
subprocess.run([rb, "run", case, "--out", run], check=True, stdout=subprocess.DEVNULL)
out = subprocess.run([sys.executable, tool, run, "--c0", "40"], check=True, capture_output=True, text=True).stdout
print(out)
total = float(re.search(r"total face kinetic energy ([0-9.eE+-]+) J", out).group(1))
last = list(csv.DictReader(open(os.path.join(run, "history.csv"))))[-1]
ek = float(last["Ek_water_J"])
ok = abs(total - ek) <= 1e-9 * ek and ek > 0
print(f"face sum {total:.6e} J, history's Ek_water_J {ek:.6e} J at t = {last['t_s']} s: {'PASS' if ok else 'FAIL'}")
bad = subprocess.run([sys.executable, tool, work], capture_output=True, text=True)
msg = bad.stderr.strip()
ok_bad = bad.returncode != 0 and msg.count("\n") == 0 and "no checkpoint" in msg
print(f"bad folder: exit {bad.returncode}, '{msg}': {'PASS' if ok_bad else 'FAIL'}")
sys.exit(0 if ok and ok_bad else 1)
