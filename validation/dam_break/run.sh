#!/usr/bin/env bash
# Dam-break validation (DESIGN.md §3.1): run the dam-break cases and compare the surge front with
# Koshizuka & Oka (1996). Usage:
#   validation/dam_break/run.sh [CASE.yaml ...]     (default: Koshizuka & Oka at h = 10, 5, 2.5 mm
#                                                   with c0 = 30 m/s, at 10 mm with c0 = 1500 m/s,
#                                                   Martin & Moyce at h = a/29, and the elastic glass
#                                                   tank at 10 and 5 mm with c0 = 1500 m/s)
# Results: validation/dam_break/results/<case>/history.csv (copied from the run folder),
#          validation/dam_break/front.png and front_errors.md (written by compare.py).
# Runs under MPI with RB_NP=N. Each run is skipped when its history already reaches end_time
# (delete results/<case> to redo it).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
top="$(cd "$here/../.." && pwd)"
rb="${RB_BUILD_DIR:-$top/build}/src/app/riverblock"
runs="${RB_RUN_DIR:-$top/results/validation}"
cases=("$@")
[ ${#cases[@]} -gt 0 ] || cases=("$top/cases/dam_break_wc_h10mm.yaml" "$top/cases/dam_break_wc.yaml"
                                 "$top/cases/dam_break_wc_h2p5mm.yaml" "$top/cases/dam_break_c1500_h10mm.yaml"
                                 "$top/cases/dam_break_martin_moyce_wc.yaml" "$top/cases/dam_break_glass_h10mm.yaml"
                                 "$top/cases/dam_break_glass.yaml")
np="${RB_NP:-1}"
for c in "${cases[@]}"; do
  name="$(basename "$c" .yaml)"
  mkdir -p "$here/results/$name"
  if [ -f "$here/results/$name/done" ]; then echo "$name: done already"; continue; fi
  if [ "$np" -gt 1 ]; then
    mpirun --allow-run-as-root --oversubscribe -n "$np" "$rb" run "$c" --out "$runs/$name"
  else
    "$rb" run "$c" --out "$runs/$name"
  fi
  cp "$runs/$name/history.csv" "$here/results/$name/history.csv"
  touch "$here/results/$name/done"
done
/usr/bin/python3 "$here/compare.py" "$here/results"
