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
  python3-numpy python3-matplotlib python3-h5py python3-yaml
)

# shellcheck source=install-packages.sh
. "$here/scripts/install-packages.sh"
rb_install_packages setup "${packages[@]}"

if [ ! -f "$build/build.ninja" ]; then
  cmake -S "$here" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
fi
cmake --build "$build" -j "$(nproc)"
