#!/usr/bin/env bash
# Checkpoint/restart from the command line (docs/checkpoint.md), against an uninterrupted run:
#   kill9    `kill -9` a run after its first checkpoint, restart it with --restart: the final
#            state.h5 is bitwise the uninterrupted one, history.csv and the .pvd files (water,
#            blocks) byte for byte (CASE: a dam break, or blocks in contact on a slope);
#   sigterm  SIGTERM a run: it writes a checkpoint, exits with code 4 and logs the command that
#            resumes it; that command finishes the run with the same results (sigint: SIGINT);
#   refuse   a truncated / bit-flipped checkpoint and one of another case are refused with exit
#            code 2 and a one-line message naming the file; --force accepts the other case.
# Usage: checkpoint_cli.sh MODE RIVERBLOCK CASE OUT_DIR [NP [MPIEXEC...]]
set -uo pipefail
mode=$1 rb=$2 case=$3 out=$4 np=${5:-1}
shift $(( $# < 5 ? $# : 5 ))
launch=("$rb")
if [ "$np" -gt 1 ]; then launch=("$@" -n "$np" "$rb"); fi
py=/usr/bin/python3
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
fail() { echo "FAIL: $*"; exit 1; }

rm -rf "$out" && mkdir -p "$out"
ref="$out/ref" run="$out/run"
"${launch[@]}" run "$case" --out "$ref" > "$out/ref.log" 2>&1 || fail "the uninterrupted run failed: $(tail -3 "$out/ref.log")"

compare() {
  "$py" "$here/compare_h5.py" "$ref/state.h5" "$run/state.h5" || fail "state.h5 differs from the uninterrupted run"
  cmp "$ref/history.csv" "$run/history.csv" || fail "history.csv differs from the uninterrupted run"
  for pvd in water.pvd blocks.pvd; do
    [ -f "$ref/$pvd" ] || continue
    cmp "$ref/$pvd" "$run/$pvd" || fail "$pvd differs from the uninterrupted run"
  done
}

# Start the run in the background and wait for its first checkpoint (at most 60 s).
start_and_wait_for_checkpoint() {
  "${launch[@]}" run "$case" --out "$run" > "$out/run.log" 2>&1 &
  pid=$!
  for _ in $(seq 1 3000); do
    [ -f "$run/checkpoint.h5" ] && return 0
    kill -0 "$pid" 2>/dev/null || fail "the run ended before its first checkpoint: $(tail -3 "$out/run.log")"
    sleep 0.02
  done
  fail "no checkpoint after 60 s"
}

case "$mode" in
  kill9)
    start_and_wait_for_checkpoint
    # Under mpirun: the ranks die (as on a node failure) and mpirun then ends the job; a SIGKILL
    # of mpirun alone could leave its ranks running.
    targets=$pid
    if [ "$np" -gt 1 ]; then targets="$(pgrep -P "$pid") $pid"; fi
    kill -9 $targets
    wait "$pid" 2>/dev/null
    grep -q "^stopped:" "$out/run.log" && fail "the run had finished before the kill (make the case longer)"
    echo "killed after: $(grep -c '^checkpoint at' "$out/run.log") checkpoint(s)"
    for p in $targets; do while kill -0 "$p" 2>/dev/null; do sleep 0.05; done; done
    "${launch[@]}" run "$case" --out "$run" --restart "$run/checkpoint.h5" > "$out/restart.log" 2>&1 \
      || fail "the restart failed: $(tail -3 "$out/restart.log")"
    grep -q "^restarted at step" "$out/restart.log" || fail "no 'restarted at step' line"
    compare
    ;;
  sigterm|sigint)
    sig=TERM
    [ "$mode" = sigint ] && sig=INT
    start_and_wait_for_checkpoint
    # Under mpirun the ranks get the signal, as a scheduler (srun) sends it; mpirun itself, when
    # signalled, forwards it but then exits with its own code 1 (docs/checkpoint.md).
    targets=$pid
    if [ "$np" -gt 1 ]; then targets=$(pgrep -P "$pid"); fi
    kill -$sig $targets
    wait "$pid"
    rc=$?
    [ "$rc" -eq 4 ] || fail "exit code $rc after SIG$sig, expected 4: $(tail -3 "$out/run.log")"
    line=$(grep "resume with:" "$out/run.log") || fail "no 'resume with:' line in the log"
    resume=${line#*resume with:  }
    echo "resume command: $resume"
    # The logged command with this build's binary (and this launcher) in place of `riverblock`.
    resume=${resume#mpirun -n $np }
    read -r -a args <<< "${resume#riverblock }"
    "${launch[@]}" "${args[@]}" > "$out/restart.log" 2>&1 || fail "the resume command failed: $(tail -3 "$out/restart.log")"
    compare
    ;;
  refuse)
    good="$ref/checkpoint.h5"
    size=$(stat -c %s "$good")
    head -c $((size / 2)) "$good" > "$out/truncated.h5"
    cp "$good" "$out/flipped.h5"
    # Flip one byte in the middle of the file's data.
    off=$((size / 2))
    byte=$(od -An -tu1 -j "$off" -N1 "$good" | tr -d ' ')
    printf "$(printf '\\%03o' $(( byte ^ 0x40 )))" | dd of="$out/flipped.h5" bs=1 seek="$off" conv=notrunc status=none
    for f in truncated flipped; do
      "${launch[@]}" run "$case" --out "$out/$f" --restart "$out/$f.h5" > "$out/$f.out" 2> "$out/$f.err"
      rc=$?
      [ "$rc" -eq 2 ] || fail "$f: exit code $rc, expected 2"
      msg=$(grep -v '^\s*$' "$out/$f.err")
      [ "$(printf '%s\n' "$msg" | wc -l)" -eq 1 ] || fail "$f: the error is not one line: $msg"
      case "$msg" in "riverblock: error: $out/$f.h5: refused as a checkpoint: "*) ;; *) fail "$f: unexpected message: $msg" ;; esac
      echo "ok: $msg"
    done
    # Another case (another sound speed): refused, named; accepted with --force.
    sed 's/c0: 30/c0: 31/' "$case" > "$out/other.yaml"
    "${launch[@]}" run "$out/other.yaml" --out "$out/other" --restart "$good" > "$out/other.out" 2> "$out/other.err"
    rc=$?
    [ "$rc" -eq 2 ] || fail "other case: exit code $rc, expected 2"
    grep -q "written for another case" "$out/other.err" || fail "other case: $(cat "$out/other.err")"
    echo "ok: $(cat "$out/other.err")"
    "${launch[@]}" run "$out/other.yaml" --out "$out/other" --restart "$good" --force > "$out/force.out" 2>&1 \
      || fail "--force: $(tail -3 "$out/force.out")"
    ;;
  *) fail "unknown mode $mode" ;;
esac
echo "ok: $mode"
