#!/usr/bin/env bash
# Set up (install, build) and run the whole test suite with ctest.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$here/scripts/setup.sh"
cd "${RB_BUILD_DIR:-$here/build}"
ctest --output-on-failure -j "$(nproc)" --timeout 600
