#!/usr/bin/env bash
# scripts/sweep from the command line (docs/sweep.md), on a tiny dry case swept over
# lagrange.source_rock[0].k = 0, 1 (tests/data/sweep/blocks_slope_tiny.yaml, ~1-2 s per run):
#   basic    both runs exist with their k in the effective configuration (riverblock.log) and in
#            the derived case; the summary has 2 rows whose figures are those of each history.csv;
#            the figures are written; a second invocation skips both runs; --dry-run runs nothing;
#            a bad key path, a value the schema refuses and a bad --param each exit with 2 and
#            one line on stderr;
#   kill9    the sweep and its run are killed with kill -9 after k_0 finished and k_1 wrote its
#            first checkpoint; the same command again does not rerun k_0 and continues k_1 from its
#            checkpoint to a history.csv byte for byte that of an uninterrupted run;
#   sigterm  the same with SIGTERM to the sweep: it passes it on, riverblock checkpoints, the
#            sweep exits with 4; then the same resume;
#   loop     --emit-mpirun-loop (NP ranks under MPIEXEC) and --emit-slurm: both pass bash -n; the
#            loop runs both cases; scripts/sweep then skips both (same done markers); one Slurm
#            array task, run here with `env` in place of srun, runs its case and the sweep skips it.
# Usage: sweep_cli.sh MODE RIVERBLOCK SWEEP CASE OUT_DIR [NP [MPIEXEC...]]
set -uo pipefail
mode=$1 rb=$2 sweep=$3 case=$4 out=$5 np=${6:-1}
shift $(( $# < 6 ? $# : 6 ))
mpiexec=("$@")
py=/usr/bin/python3
fail() { echo "FAIL: $*"; exit 1; }
param='lagrange.source_rock[0].k=0,1'
sw=("$py" "$sweep" "$case" --out "$out/s" --riverblock "$rb")

rm -rf "$out" && mkdir -p "$out"

# check_runs DIR: each run's effective configuration (the YAML the log echoes) and derived case
# hold its k; the summary has one row per run with the figures of its history.csv.
check_runs() {
  "$py" - "$1" <<'EOF' || fail "the runs or the summary are not what they should be"
import csv, math, os, re, sys
import yaml
d = sys.argv[1]
rows = list(csv.DictReader(open(os.path.join(d, "sweep_summary.csv"))))
assert len(rows) == 2, f"{len(rows)} rows in sweep_summary.csv, expected 2"
for k, row in zip((0, 1), rows):
    name = f"k_{k}"
    run = os.path.join(d, "runs", name)
    assert row["case"] == name and row["status"] == "done", row
    assert int(row["lagrange.source_rock[0].k"]) == k, row
    log = open(os.path.join(run, "riverblock.log")).read()
    m = re.search(r"effective configuration \(every default filled in\):\n(.*?)\n\[", log, re.S)
    eff = yaml.safe_load(m.group(1))
    assert eff["lagrange"]["source_rock"][0]["k"] == k, f"{name}: k in the log is {eff['lagrange']['source_rock'][0]['k']}"
    assert eff["case"]["name"] == f"sweep_blocks_slope_{name}", eff["case"]["name"]
    assert re.search(rf"^\s+k: {k}$", open(os.path.join(d, "cases", name + ".yaml")).read(), re.M), "derived case"
    h = list(csv.DictReader(open(os.path.join(run, "history.csv"))))
    t = [float(r["t_s"]) for r in h]
    ek = [float(r["Ek_blocks_J"]) for r in h]
    vb = [float(r["v_bar_blocks_m_s"]) for r in h]
    i = max(range(len(ek)), key=lambda j: ek[j])
    checks = {"t_end_s": t[-1], "steps": float(h[-1]["step"]), "Ek_blocks_max_J": ek[i], "t_Ek_blocks_max_s": t[i],
              "v_bar_blocks_max_m_s": max(vb), "Ek_blocks_end_J": ek[-1],
              "energy_error_rel_end": float(h[-1]["energy_error_rel"])}
    for col, want in checks.items():
        got = float(row[col])
        assert got == want, f"{name}: {col} = {got} in the summary, {want} in history.csv"
    # every run writes summary.json (docs/outputs.md): its entries join the row, the figures above still agree
    assert float(row["wall_s"]) > 0 and row["metrics_from"] in ("history.csv", "summary.json+history.csv"), row
    # k = 1 is eight blocks, k = 0 one: the run must show it.
    assert int(float(h[0]["blocks"])) == (k + 1) ** 3, f"{name}: {h[0]['blocks']} blocks"
print("ok: 2 rows, each with its k and its history's figures")
EOF
}

log_sums() { md5sum "$1"/runs/k_0/riverblock.log "$1"/runs/k_0/history.csv "$1"/runs/k_0/sweep_status.json; }

# Start the sweep in the background and wait until k_1 has written its first checkpoint.
start_and_wait_for_second() {
  "${sw[@]}" --param "$param" --no-plots > "$out/sweep1.log" 2>&1 &
  pid=$!
  for _ in $(seq 1 3000); do
    [ -f "$out/s/runs/k_1/checkpoint.h5" ] && return 0
    kill -0 "$pid" 2>/dev/null || fail "the sweep ended before k_1's first checkpoint: $(tail -3 "$out/sweep1.log")"
    sleep 0.02
  done
  fail "no checkpoint of k_1 after 60 s"
}

resume_and_check() {
  grep -q "k_0: done in" "$out/sweep1.log" || fail "k_0 had not finished: $(cat "$out/sweep1.log")"
  grep -q "^stopped: end time" "$out/s/runs/k_1/sweep_run.out" && fail "k_1 had finished before the kill (make the case longer)"
  before=$(log_sums "$out/s")
  "${sw[@]}" --param "$param" > "$out/sweep2.log" 2>&1 || fail "the resumed sweep failed: $(tail -5 "$out/sweep2.log")"
  grep -q "k_0: done already, skipped" "$out/sweep2.log" || fail "k_0 was not skipped: $(cat "$out/sweep2.log")"
  [ "$before" = "$(log_sums "$out/s")" ] || fail "k_0's run folder changed"
  grep -q "k_1: running from its checkpoint" "$out/sweep2.log" || fail "k_1 did not continue from its checkpoint"
  grep -q "^stopped: end time reached" "$out/s/runs/k_1/sweep_run.out" || fail "k_1 did not finish"
  grep -q "restarted at step" "$out/s/runs/k_1/riverblock.log" || fail "no 'restarted at step' in k_1's log"
  # An uninterrupted run of the same derived case: the same history, byte for byte (docs/checkpoint.md).
  "$rb" run "$out/s/cases/k_1.yaml" --out "$out/ref" > "$out/ref.log" 2>&1 || fail "the reference run failed"
  cmp "$out/ref/history.csv" "$out/s/runs/k_1/history.csv" || fail "k_1's history differs from an uninterrupted run"
  check_runs "$out/s"
}

case "$mode" in
  basic)
    "${sw[@]}" --param "$param" > "$out/sweep1.log" 2>&1 || fail "the sweep failed: $(tail -5 "$out/sweep1.log")"
    cat "$out/sweep1.log"
    check_runs "$out/s"
    for f in sweep_summary.md sweep_Ek_blocks.png sweep_v_bar_blocks.png; do
      [ -s "$out/s/$f" ] || fail "no $f"
    done
    grep -q "Not plotted: sweep_Ek_water.png" "$out/s/sweep_summary.md" || fail "the absent water columns are not reported"
    "$py" -c 'import sys, yaml; d = yaml.safe_load(open(sys.argv[1]))["case"]["description"]; sys.exit(not d.endswith("[sweep: lagrange.source_rock[0].k = 1]"))' \
      "$out/s/cases/k_1.yaml" || fail "k_1's case does not say its swept value in its description"
    before=$(log_sums "$out/s")
    "${sw[@]}" --param "$param" --no-plots > "$out/sweep2.log" 2>&1 || fail "the second sweep failed: $(tail -5 "$out/sweep2.log")"
    [ "$(grep -c 'done already, skipped' "$out/sweep2.log")" -eq 2 ] || fail "the second sweep did not skip both: $(cat "$out/sweep2.log")"
    [ "$before" = "$(log_sums "$out/s")" ] || fail "the second sweep changed k_0's run folder"
    check_runs "$out/s"
    "${sw[@]}" --param "$param" --dry-run > "$out/dry.log" 2>&1 || fail "--dry-run failed"
    [ "$(grep -c 'skip (done)' "$out/dry.log")" -eq 2 ] || fail "--dry-run: $(cat "$out/dry.log")"
    # A run's summary.json (issue 7 item 2) gives its row; a dam_profile.csv its dam profile.
    printf '{"Ek_blocks_max_J": 1.5, "dam": {"length_m": 12, "profile": [1, 2]}}\n' > "$out/s/runs/k_0/summary.json"
    printf 'y_m,height_m\n0,0.1\n1,0.4\n2,0.2\n' > "$out/s/runs/k_1/dam_profile.csv"
    rm -f "$out/s/runs/k_1/summary.json"  # riverblock writes one: k_1 checks the history-only path
    "${sw[@]}" --param "$param" --summary-only > "$out/summary.log" 2>&1 || fail "--summary-only: $(cat "$out/summary.log")"
    "$py" - "$out/s" <<'EOF' || fail "summary.json is not taken into the row"
import csv, os, sys
rows = list(csv.DictReader(open(os.path.join(sys.argv[1], "sweep_summary.csv"))))
assert rows[0]["Ek_blocks_max_J"] == "1.5" and rows[0]["dam.length_m"] == "12", rows[0]
assert rows[0]["dam.profile"] == "1;2" and rows[0]["metrics_from"] == "summary.json+history.csv", rows[0]
assert rows[1]["dam.length_m"] == "" and rows[1]["metrics_from"] == "history.csv", rows[1]
print("ok: summary.json row")
EOF
    [ -s "$out/s/sweep_dam_profile.png" ] || fail "no sweep_dam_profile.png from dam_profile.csv"
    # The wave-height figure takes riverblock's own column (eta_max_outside_splash_m; session 19: the
    # sweep looked for wave_height* only and never drew it for a river run).
    "$py" - "$out/s/runs/k_1/history.csv" <<'EOF' || fail "could not add the wave column"
import csv, sys
rows = list(csv.reader(open(sys.argv[1])))
rows[0].append("eta_max_outside_splash_m")
for i, r in enumerate(rows[1:]):
    r.append(str(0.1 * i))
csv.writer(open(sys.argv[1], "w", newline="")).writerows(rows)
EOF
    "${sw[@]}" --param "$param" --summary-only > "$out/summary2.log" 2>&1 || fail "--summary-only: $(cat "$out/summary2.log")"
    [ -s "$out/s/sweep_wave_height.png" ] || fail "no sweep_wave_height.png from eta_max_outside_splash_m"
    # Bad input: exit code 2, one line on stderr, nothing run.
    expect_error() {  # PATTERN ARGS...
      local pat=$1; shift
      "${sw[@]}" "$@" --out "$out/bad" > "$out/bad.out" 2> "$out/bad.err"
      rc=$?
      [ "$rc" -eq 2 ] || fail "$*: exit code $rc, expected 2"
      msg=$(grep -v '^\s*$' "$out/bad.err")
      [ "$(printf '%s\n' "$msg" | wc -l)" -eq 1 ] || fail "$*: the error is not one line: $msg"
      case "$msg" in "sweep: error: "*"$pat"*) ;; *) fail "$*: unexpected message: $msg" ;; esac
      [ -d "$out/bad/runs" ] && fail "$*: something was run"
      echo "ok: $msg"
    }
    expect_error "no key 'source_rok' in lagrange" --param 'lagrange.source_rok[0].k=0,1'
    expect_error "has 1 item(s), no item [2]" --param 'lagrange.source_rock[2].k=0,1'
    expect_error "unknown key" --param 'lagrange.source_rock[0].kk=0,1'
    expect_error "must be >= 0 (got -1)" --param 'lagrange.source_rock[0].k=0,-1'
    expect_error "bad key path" --param 'lagrange..k=0'
    expect_error "expected KEY=V1,V2" --param 'lagrange.source_rock[0].k'
    ;;
  kill9)
    start_and_wait_for_second
    # A node failure: the sweep and its run die at once.
    child=$(pgrep -P "$pid")
    kill -9 "$pid" $child
    wait "$pid" 2>/dev/null
    for p in $child; do while kill -0 "$p" 2>/dev/null; do sleep 0.05; done; done
    resume_and_check
    ;;
  sigterm)
    start_and_wait_for_second
    kill -TERM "$pid"
    wait "$pid"
    rc=$?
    [ "$rc" -eq 4 ] || fail "the sweep exited with $rc after SIGTERM, expected 4: $(tail -3 "$out/sweep1.log")"
    grep -q "k_1: interrupted (exit 4)" "$out/sweep1.log" || fail "$(cat "$out/sweep1.log")"
    grep -q '"state": "interrupted"' "$out/s/runs/k_1/sweep_status.json" || fail "k_1 is not marked interrupted"
    resume_and_check
    ;;
  loop)
    "${sw[@]}" --param "$param" --np "$np" --mpirun "${mpiexec[*]}" --emit-mpirun-loop > "$out/emit.log" 2>&1 \
      || fail "--emit-mpirun-loop: $(cat "$out/emit.log")"
    "${sw[@]}" --param "$param" --np "$np" --emit-slurm >> "$out/emit.log" 2>&1 || fail "--emit-slurm: $(cat "$out/emit.log")"
    [ -d "$out/s/runs" ] && fail "--emit-* ran something"
    bash -n "$out/s/sweep_mpirun_loop.sh" || fail "the mpirun loop does not parse"
    bash -n "$out/s/sweep.slurm" || fail "the Slurm script does not parse"
    grep -q "^#SBATCH --array=0-1$" "$out/s/sweep.slurm" || fail "the Slurm script has no --array=0-1"
    "$out/s/sweep_mpirun_loop.sh" > "$out/loop.log" 2>&1 || fail "the mpirun loop failed: $(tail -5 "$out/loop.log")"
    cat "$out/loop.log"
    grep -q -- "-n $np " "$out/s/runs/k_1/sweep_run.out" || fail "the loop did not run under mpirun -n $np"
    "${sw[@]}" --param "$param" > "$out/sweep2.log" 2>&1 || fail "the sweep after the loop failed: $(tail -5 "$out/sweep2.log")"
    [ "$(grep -c 'done already, skipped' "$out/sweep2.log")" -eq 2 ] || fail "the sweep did not skip the loop's runs: $(cat "$out/sweep2.log")"
    check_runs "$out/s"
    "$out/s/sweep_mpirun_loop.sh" > "$out/loop2.log" 2>&1 || fail "the second loop failed"
    [ "$(grep -c 'done already, skipped' "$out/loop2.log")" -eq 2 ] || fail "the loop did not skip: $(cat "$out/loop2.log")"
    # One Slurm array task, with `env` in place of srun, in a fresh sweep folder.
    sw=("$py" "$sweep" "$case" --out "$out/slurm" --riverblock "$rb")
    "${sw[@]}" --param "$param" --emit-slurm > /dev/null 2>&1 || fail "--emit-slurm"
    SLURM_ARRAY_TASK_ID=1 RB_LAUNCH=env bash "$out/slurm/sweep.slurm" > "$out/slurm.log" 2>&1 \
      || fail "the Slurm array task failed: $(tail -5 "$out/slurm.log")"
    grep -q '"writer": "slurm array"' "$out/slurm/runs/k_1/sweep_status.json" || fail "no status from the Slurm task"
    "${sw[@]}" --param "$param" --dry-run > "$out/dry.log" 2>&1 || fail "--dry-run"
    grep -q "k_1: skip (done)" "$out/dry.log" && grep -q "k_0: run from zero" "$out/dry.log" \
      || fail "the sweep does not see the Slurm task's result: $(cat "$out/dry.log")"
    ;;
  *) fail "unknown mode $mode" ;;
esac
echo "ok: $mode"
