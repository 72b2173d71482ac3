#!/usr/bin/env bash
# Configures and builds m2r. Usage: scripts/build.sh BUILD_DIR [extra cmake args...]
# Installs missing Debian packages first (as root). Uses Ninja and ccache when present.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${1:-build}"; shift || true
bash "$here/scripts/setup-deps.sh"
jobs="$(nproc)"
cmake -S "$here" -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=Release "$@" >/dev/null
cmake --build "$build_dir" -j "$jobs"
