#!/usr/bin/env bash
# Build riverblock with AddressSanitizer + UndefinedBehaviorSanitizer (RB_SANITIZE=address, g++,
# RelWithDebInfo for file:line in the reports) in a build folder of its own, run the whole ctest
# suite under it, and print the wall time of the build and of the suite (docs/robustness.md).
#
# Usage: scripts/sanitize.sh [ctest arguments, e.g. -R test_case]
#   RB_ASAN_BUILD_DIR  build folder (default ./build-asan)
#   RB_JOBS            parallel build / test jobs (default 2)
#
# Leaks: LeakSanitizer is off (detect_leaks=0). Open MPI, PMIx, hwloc and PETSc keep many
# allocations alive at exit by design (and the test binaries run under mpirun); the suppression
# list needed to silence them would be long, tied to the library versions, and would hide any
# leak whose stack passes through MPI or PETSc — where ours would be. riverblock's own memory is
# owned by containers (RAII); use-after-free, overflows and UB are what this run is for.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${RB_ASAN_BUILD_DIR:-$here/build-asan}"
jobs="${RB_JOBS:-2}"

# Every report is fatal (exit code 1 from ASan, abort from UBSan) so ctest sees the failure;
# stack traces with symbols, file:line; the first UB report stops the test.
export ASAN_OPTIONS="detect_leaks=0:abort_on_error=0:halt_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1:check_initialization_order=1:symbolize=1:print_summary=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:symbolize=1:report_error_type=1"
# Open MPI's memory hooks (the "patcher" that intercepts munmap/madvise for registration caches)
# fight ASan's own interception; they are only useful for RDMA networks.
export OMPI_MCA_memory="^patcher"
# Oversubscribed ranks on a loaded machine: yield instead of busy-polling.
export OMPI_MCA_mpi_yield_when_idle=1

t0=$(date +%s)
if [ ! -f "$build/build.ninja" ]; then
  cmake -S "$here" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DRB_SANITIZE=address \
        -DRB_BUILD_BENCHMARKS=OFF >/dev/null
fi
cmake --build "$build" -j "$jobs"
t1=$(date +%s)

set +e
( cd "$build" && ctest --output-on-failure -j "$jobs" --timeout 1800 "$@" )
rc=$?
set -e
t2=$(date +%s)

echo "riverblock sanitize: build $((t1 - t0)) s, test suite $((t2 - t1)) s, total $((t2 - t0)) s (wall clock)"
if [ $rc -ne 0 ]; then
  echo "riverblock sanitize: FAILED (ctest exit code $rc); the sanitizer reports are in the output above" >&2
fi
exit $rc
