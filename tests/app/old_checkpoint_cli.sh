#!/usr/bin/env bash
# A 2-rank checkpoint written before session 16 restarts correctly (docs/checkpoint.md,
# docs/lagrange.md "Parallel"). Until session 15 a block pair across two ranks was evaluated on
# both, so each rank's checkpoint holds a copy of its points; since session 16 one rank evaluates
# it, and on restart each rank drops its copies of the pairs evaluated elsewhere. Without that the
# copies end at the first step on the rank that no longer evaluates them, and their last half
# step of damping and friction is counted twice.
# The stored checkpoint (tests/data/checkpoint/blocks_slope_small_np2_session15.h5) is step 1000
# of blocks_slope_small.yaml on 2 ranks, written by the session-15 binary (it carries the case's
# fingerprint: editing that case file makes the restart refuse it).
# Truth: the restarted run continues the same state as an uninterrupted run of this binary, up to
# the round-off by which the two binaries' summation orders differ. Measured: the contact counts
# agree in every row, the friction dissipation and the balance error at 0.5 s to 1e-9 of the
# friction (2018 J); with the copies kept the error is 0.109 J (5e-5) off.
# Usage: old_checkpoint_cli.sh RIVERBLOCK CASE CHECKPOINT OUT_DIR MPIEXEC...
set -uo pipefail
rb=$1 case=$2 ckpt=$3 out=$4
shift 4
py=/usr/bin/python3
fail() { echo "FAIL: $*"; exit 1; }
rm -rf "$out" && mkdir -p "$out/run"
cp "$ckpt" "$out/run/old_checkpoint.h5"
"$@" -n 2 "$rb" run "$case" --out "$out/ref" > "$out/ref.log" 2>&1 || fail "the uninterrupted run failed: $(tail -3 "$out/ref.log")"
"$@" -n 2 "$rb" run "$case" --out "$out/run" --restart "$out/run/old_checkpoint.h5" > "$out/run.log" 2>&1 ||
  fail "the restart from the session-15 checkpoint failed: $(tail -3 "$out/run.log")"
"$py" - "$out/ref/history.csv" "$out/run/history.csv" <<'PY' || exit 1
import csv, sys
ref = list(csv.DictReader(open(sys.argv[1])))
run = list(csv.DictReader(open(sys.argv[2])))
t0 = float(run[0]['t_s'])
after = [r for r in ref if float(r['t_s']) >= t0 - 1e-12]
if len(after) != len(run) or len(run) < 10:
    sys.exit(f"FAIL: {len(run)} rows after the restart at t = {t0} s, the uninterrupted run has {len(after)}")
for a, b in zip(after, run):
    if a['contacts'] != b['contacts']:
        sys.exit(f"FAIL: at t = {a['t_s']} s {b['contacts']} contact points after the restart, {a['contacts']} uninterrupted")
fa, fb = float(after[-1]['friction_contact_J']), float(run[-1]['friction_contact_J'])
ea, eb = float(after[-1]['energy_error_J']), float(run[-1]['energy_error_J'])
tol = 1e-5 * abs(fa)
print(f"{len(run)} rows (the restarted run's history starts with the checkpoint's): friction {fb:.9g} / {fa:.9g} J, balance error {eb:.9g} / {ea:.9g} J (tolerance {tol:.3g} J)")
if abs(fb - fa) > tol or abs(eb - ea) > tol:
    sys.exit("FAIL: the restarted run's ledger is off the uninterrupted one's")
PY
echo "PASS"
