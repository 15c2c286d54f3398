#!/usr/bin/env bash
# Numerical faults from the command line (docs/robustness.md, "Numerical faults"): a run that
# blows up stops with exit code 3 and one line naming the module, the quantity and its value,
# where (cell / element / node / contact point, with its position) and when (step, time), the last
# good state and the last checkpoint; that checkpoint is whole and restarts:
#   inject   `--inject-unstable-step STEP:FACTOR` forces steps beyond the stable bound from STEP
#            on; the restart from the named checkpoint, without the injection, finishes and its
#            state.h5 and history.csv are bitwise those of a run that was never disturbed;
#   physical the case itself faults (e.g. a penetration beyond half a block); the restart from
#            the named checkpoint reaches the same fault, with the same diagnostic, at the same step.
# Usage: fault_cli.sh MODE RIVERBLOCK CASE OUT_DIR MODULE [STEP:FACTOR]
set -uo pipefail
mode=$1 rb=$2 case=$3 out=$4 module=$5 inject=${6:-}
py=/usr/bin/python3
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
fail() { echo "FAIL: $*"; exit 1; }

rm -rf "$out" && mkdir -p "$out"
run="$out/run"
args=()
[ "$mode" = inject ] && args=(--inject-unstable-step "$inject")
"$rb" run "$case" --out "$run" "${args[@]}" > "$out/run.log" 2> "$out/run.err"
rc=$?
[ "$rc" -eq 3 ] || fail "exit code $rc, expected 3 (numerical blow-up): $(tail -3 "$out/run.err")"
msg=$(grep -v '^\s*$' "$out/run.err")
[ "$(printf '%s\n' "$msg" | wc -l)" -eq 1 ] || fail "the error is not one line: $msg"
echo "diagnostic: $msg"
num='-?[0-9.]+(e[-+]?[0-9]+)?'
re="^riverblock: error: numerical blow-up at step [0-9]+, t = $num s: $module: .+ = ($num|-?nan|-?inf) at .+ \(x = $num, $num, $num m\) \(rank [0-9]+\); last good state: .+; last checkpoint: (.+) \(step ([0-9]+)\)$"
[[ "$msg" =~ $re ]] || fail "the diagnostic does not name '$module', the quantity, where (with x) and when: $msg"
ckpt=${BASH_REMATCH[-2]} ckpt_step=${BASH_REMATCH[-1]}
fault_step=$(sed -E 's/.*numerical blow-up at step ([0-9]+),.*/\1/' <<< "$msg")
[ "$ckpt_step" -lt "$fault_step" ] || fail "the last checkpoint (step $ckpt_step) is not before the fault (step $fault_step)"
[ -f "$ckpt" ] || fail "no checkpoint $ckpt"
# The summary of the rows before the fault (docs/outputs.md "Run summary"), whose stop reason says so.
"$py" -c "import json, sys; s = json.load(open(sys.argv[1])); sys.exit(0 if s['stop_reason'].startswith('numerical blow-up') and s['metrics']['steps'] > 0 else 1)" \
  "$run/summary.json" || fail "no summary.json with the blow-up as its stop reason"

"$rb" run "$case" --out "$run" --restart "$ckpt" > "$out/restart.log" 2> "$out/restart.err"
rc=$?
grep -q "restarted at step $ckpt_step" "$run/riverblock.log" || fail "no 'restarted at step $ckpt_step' in the log"
case "$mode" in
  inject)
    [ "$rc" -eq 0 ] || fail "the restart without the injection failed ($rc): $(tail -3 "$out/restart.err")"
    "$rb" run "$case" --out "$out/ref" > "$out/ref.log" 2>&1 || fail "the undisturbed run failed"
    "$py" "$here/compare_h5.py" "$out/ref/state.h5" "$run/state.h5" || fail "state.h5 differs from the undisturbed run"
    cmp "$out/ref/history.csv" "$run/history.csv" || fail "history.csv differs from the undisturbed run"
    ;;
  physical)
    [ "$rc" -eq 3 ] || fail "the restart ended with $rc, expected the same fault (3)"
    again=$(grep -v '^\s*$' "$out/restart.err")
    [ "${again%%; last good state*}" = "${msg%%; last good state*}" ] || fail "another fault after the restart: $again"
    ;;
  *) fail "unknown mode $mode" ;;
esac
echo "ok: $mode $module, restarted from step $ckpt_step of a fault at step $fault_step"
