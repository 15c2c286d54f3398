#!/usr/bin/env bash
# Reproducer of the contact defect found in the laboratory rockfall (docs/validation.md, "Laboratory
# rockfall"; docs/contact.md, "What remains"): in cases/lab_rockfall_3.yaml two tumbling cubes of one
# column (block ids 1 and 9) interpenetrate without a contact point between them, until a point
# appears at 6.35 mm depth at step 24 240 and adds ~342 J. Runs the case to the given steps (default
# 23000 23600 24200; one rank, deterministic) and measures the block-block overlap of each state
# with overlap.py, next to the contact's own largest penetration from the history.
# Measured with the contact of main at a8b3490 (build that commit and point RB_BUILD_DIR at it):
# step 23000 none (1.5 mm apart), 23600 2.2 mm, 24200 6.0 mm, while contact_max_penetration_m was
# 5e-6 m and 1.3e-6 m. The edge-edge fix of branch s5-rockfall (docs/contact.md) gives such pairs a
# point, which changes the trajectory: with it no overlap above 0.1 mm appears at these
# steps (checked at 23600 and 24200; the remaining band-entry events are in docs/validation.md).
# Usage: validation/lab_rockfall/repro_overlap.sh [STEP ...]   (about 1 min per step count here)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
top="$(cd "$here/../.." && pwd)"
rb="${RB_BUILD_DIR:-$top/build}/src/app/riverblock"
work="${RB_RUN_DIR:-$top/results/validation}/repro_overlap"
steps=("$@")
[ ${#steps[@]} -gt 0 ] || steps=(23000 23600 24200)
mkdir -p "$work"
for n in "${steps[@]}"; do
  sed -e "s/^  end_time: 8.0$/  end_time: 8.0\n  max_steps: $n/" -e "s/^  name: lab_rockfall_3$/  name: repro_overlap_$n/" \
      -e 's/^  field_interval: 0.5$/  field_interval: 0/' "$top/cases/lab_rockfall_3.yaml" > "$work/step_$n.yaml"
  "$rb" run "$work/step_$n.yaml" --out "$work/step_$n" > /dev/null
  /usr/bin/python3 "$here/overlap.py" "$work/step_$n/state.h5" 1e-4
  tail -1 "$work/step_$n/history.csv" | /usr/bin/python3 -c "
import csv, sys
head = open('$work/step_$n/history.csv').readline().strip().split(',')
row = dict(zip(head, next(csv.reader(sys.stdin))))
print('  contact (history, step %s): largest penetration %.3e m, %s points, balance error %.4g J' % (
    row['step'], float(row['contact_max_penetration_m']), row['contacts'], float(row['energy_error_J'])))"
done
