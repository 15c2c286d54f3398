#!/usr/bin/env bash
# Laboratory rockfall (DESIGN.md §3.4, issue #7 item 4): run the cube assemblies on the chute and
# compute their run-out metrics. Usage:
#   validation/lab_rockfall/run.sh [CASE.yaml ...]   (default: cases/lab_rockfall_{3,5,7,10}.yaml and the
#                                                     stiffness check cases/lab_rockfall_3_E50GPa.yaml)
# Runs go to $RB_RUN_DIR/<case> (default results/validation/<case>); a run is skipped when it has a
# `done` marker there (delete the folder to redo it). Then metrics.py reads every run's state.h5 and
# writes validation/lab_rockfall/results/: <case>_positions.csv (every cube's initial and final
# centre), summary.csv and summary.md (one row per run) and lab_rockfall.png (docs/validation.md,
# "Laboratory rockfall"). Runs under MPI with RB_NP=N (all blocks live on rank 0 in this version, so
# more ranks do not make it faster). Set RB_METRICS_ONLY=1 to skip the runs.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
top="$(cd "$here/../.." && pwd)"
rb="${RB_BUILD_DIR:-$top/build}/src/app/riverblock"
runs="${RB_RUN_DIR:-$top/results/validation}"
cases=("$@")
[ ${#cases[@]} -gt 0 ] || cases=("$top/cases/lab_rockfall_3.yaml" "$top/cases/lab_rockfall_5.yaml"
                                 "$top/cases/lab_rockfall_7.yaml" "$top/cases/lab_rockfall_10.yaml"
                                 "$top/cases/lab_rockfall_3_E50GPa.yaml")
np="${RB_NP:-1}"
dirs=()
for c in "${cases[@]}"; do
  name="$(basename "$c" .yaml)"
  dirs+=("$runs/$name")
  [ "${RB_METRICS_ONLY:-0}" = 1 ] && continue
  if [ -f "$runs/$name/done" ]; then echo "$name: done already"; continue; fi
  mkdir -p "$runs/$name"
  if [ "$np" -gt 1 ]; then
    mpirun --allow-run-as-root --oversubscribe -n "$np" "$rb" run "$c" --out "$runs/$name"
  else
    "$rb" run "$c" --out "$runs/$name"
  fi
  touch "$runs/$name/done"
done
/usr/bin/python3 "$here/metrics.py" "$here/results" "${dirs[@]}"
