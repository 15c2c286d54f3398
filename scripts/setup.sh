#!/usr/bin/env bash
# riverblock set-up: install the missing Debian packages, configure and build (Release).
# Idempotent: with everything installed and built it only checks and re-runs an incremental build.
# Usage: scripts/setup.sh            (build folder: $RB_BUILD_DIR, default ./build)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${RB_BUILD_DIR:-$here/build}"

packages=(
  cmake g++ make ninja-build pkg-config
  libopenmpi-dev openmpi-bin libpetsc-real-dev libhdf5-openmpi-dev libeigen3-dev libvtk9-dev
  libyaml-cpp-dev libcli11-dev libspdlog-dev libfmt-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  python3-numpy python3-matplotlib python3-h5py
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "riverblock setup: installing ${#missing[@]} Debian package(s): ${missing[*]}"
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

if [ ! -f "$build/build.ninja" ]; then
  cmake -S "$here" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
fi
cmake --build "$build" -j "$(nproc)"
