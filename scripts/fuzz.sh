#!/usr/bin/env bash
# Fuzz riverblock's input readers with libFuzzer (clang, ASan + UBSan): build the targets of fuzz/
# in their own folder, then run each for a bounded time. Exit code non-zero if any target finds a
# crash, a hang, an out-of-memory, a failed property or a sanitizer report; the reproducer is then
# in fuzz/findings/<target>-<kind>-<sha1> (docs/robustness.md: how to replay it).
#
# Usage: scripts/fuzz.sh [SECONDS per target, default 60] [TARGET ...]
#   targets: fuzz_case_loader fuzz_esri_ascii fuzz_stl_check fuzz_terrain_file (default: all)
#   RB_FUZZ_BUILD_DIR  build folder (default ./build-fuzz; its corpus/ grows from run to run)
#   RB_JOBS            parallel build jobs (default 2)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${RB_FUZZ_BUILD_DIR:-$here/build-fuzz}"
jobs="${RB_JOBS:-2}"
seconds="${1:-60}"
[ $# -gt 0 ] && shift
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(fuzz_case_loader fuzz_esri_ascii fuzz_stl_check fuzz_terrain_file)
cxx="${RB_FUZZ_CXX:-clang++-14}"

# ---- packages: clang and its sanitizer / libFuzzer runtime (as scripts/setup.sh does) ---------
packages=(clang-14 libclang-rt-14-dev cmake ninja-build libyaml-cpp-dev libfmt-dev libvtk9-dev)
# shellcheck source=install-packages.sh
. "$here/scripts/install-packages.sh"
rb_install_packages fuzz "${packages[@]}"

# ---- build ------------------------------------------------------------------------------------
t0=$(date +%s)
if [ ! -f "$build/build.ninja" ]; then
  cmake -S "$here/fuzz" -B "$build" -G Ninja -DCMAKE_CXX_COMPILER="$cxx" -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
fi
cmake --build "$build" -j "$jobs" --target "${targets[@]}"
t1=$(date +%s)
echo "riverblock fuzz: build $((t1 - t0)) s"

# ---- seed corpora (read-only inputs; new inputs go to $build/corpus/<target>) ------------------
seeds="$build/seeds"
rm -rf "$seeds"
mkdir -p "$seeds"/{fuzz_case_loader,fuzz_esri_ascii,fuzz_stl_check,fuzz_terrain_file} "$build/logs" "$here/fuzz/findings"
cp "$here"/cases/*.yaml "$here"/tests/data/bad_cases/*.yaml "$here"/tests/data/checkpoint/*.yaml "$seeds/fuzz_case_loader/"
cp "$here"/tests/data/terrain/*.asc "$seeds/fuzz_esri_ascii/"
cp "$here"/tests/data/terrain/*.stl "$seeds/fuzz_stl_check/"
# fuzz_terrain_file: one selector byte (0 STL, 1 OBJ) in front of the file.
for f in "$here"/tests/data/terrain/*.stl; do
  { printf '\000'; cat "$f"; } > "$seeds/fuzz_terrain_file/$(basename "$f")"
done
for f in "$here"/tests/data/terrain/*.obj; do
  { printf '\001'; cat "$f"; } > "$seeds/fuzz_terrain_file/$(basename "$f")"
done

# Dictionary for the case loader: every key and choice of the schema (kept in step with
# src/core/schema.cpp by extracting its identifier-like string literals), the terrain files
# copied next to the fuzzed case, and YAML syntax that tends to break loaders.
dict="$build/case.dict"
{
  grep -o '"[a-z_][a-z0-9_]*"' "$here/src/core/schema.cpp" | sort -u | while read -r k; do
    echo "$k"
    echo "\"${k:1:-1}: \""
  done
  for f in "$here"/tests/data/terrain/*; do echo "\"$(basename "$f")\""; done
  for t in ': ' '- ' '[' ']' '{' '}' ', ' '&a ' '*a' '<<: ' '!!str ' '!!map ' '---' '...' '? ' '|' '>' '#' \
           'nan' '.nan' '.inf' '-.inf' '1e308' '-1e-320' '0x7fffffffffffffff' '9223372036854775808' '-0' \
           'true' 'false' 'null' '~' "'"; do
    printf '"%s"\n' "$t"
  done
  echo '"\x22"'
} > "$dict"

# ---- run -------------------------------------------------------------------------------------
# Hang: one input taking over 10 s. Memory: 2 GB resident, and no single allocation over it.
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=1:symbolize=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1:symbolize=1}"
failed=()
summary=()
for t in "${targets[@]}"; do
  mkdir -p "$build/corpus/$t"
  extra=()
  [ "$t" = fuzz_case_loader ] && extra+=(-dict="$dict")
  echo "riverblock fuzz: $t for $seconds s (log: $build/logs/$t.log)"
  set +e
  "$build/$t" "$build/corpus/$t" "$seeds/$t" "${extra[@]}" \
      -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
      -artifact_prefix="$here/fuzz/findings/$t-" > "$build/logs/$t.log" 2>&1
  rc=$?
  set -e
  runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$build/logs/$t.log" | grep -o '[0-9]*$' || echo "?")
  cov=$(grep -o 'cov: [0-9]*' "$build/logs/$t.log" | tail -1 | grep -o '[0-9]*' || echo "?")
  size=$(find "$build/corpus/$t" -type f | wc -l)
  line="$t: exit $rc, $runs inputs, coverage $cov edges, corpus $size files"
  summary+=("$line")
  if [ $rc -ne 0 ]; then
    failed+=("$t")
    echo "riverblock fuzz: FINDING in $t — the report:" >&2
    grep -E -A40 'ERROR: (AddressSanitizer|libFuzzer|LeakSanitizer)|runtime error:|PROPERTY FAILED|deadly signal|terminate called' \
      "$build/logs/$t.log" | head -80 >&2 || tail -40 "$build/logs/$t.log" >&2
  fi
done
t2=$(date +%s)

echo "riverblock fuzz: summary (run $((t2 - t1)) s, build $((t1 - t0)) s)"
for l in "${summary[@]}"; do echo "  $l"; done
if [ ${#failed[@]} -gt 0 ]; then
  echo "riverblock fuzz: FAILED: ${failed[*]}; reproducers in fuzz/findings/ (replay: $build/<target> <file>)" >&2
  exit 1
fi
echo "riverblock fuzz: no crash, hang, leak, property failure or sanitizer report"
