#!/usr/bin/env bash
# Set up (install, build) and run riverblock. No arguments: the embedded default case.
# Otherwise the arguments go to `riverblock run`, e.g.  scripts/run.sh cases/dam_break.yaml --out res
# Ranks: RB_NP=2 scripts/run.sh ...  runs under mpirun.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$here/scripts/setup.sh"
rb="${RB_BUILD_DIR:-$here/build}/src/app/riverblock"
np="${RB_NP:-1}"
if [ "$np" -gt 1 ]; then
  exec mpirun --allow-run-as-root --oversubscribe -n "$np" "$rb" run "$@"
fi
exec "$rb" run "$@"
