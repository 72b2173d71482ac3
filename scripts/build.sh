#!/usr/bin/env bash
# Configures and builds m2r. Usage: scripts/build.sh BUILD_DIR [extra cmake args...]
# Installs missing Debian packages first (as root). Uses Ninja and ccache when present.
# M2R_TARGET=<target> builds only that target (default: everything).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${1:-build}"; shift || true
bash "$here/scripts/setup-deps.sh"
# ccache: paths under the repository hashed relative to it, so that clones in other folders (CI's) share the
# cache; a cache large enough for the Release, sanitizer and fuzz builds.
export CCACHE_BASEDIR="${CCACHE_BASEDIR:-$here}" CCACHE_NOHASHDIR=1 CCACHE_MAXSIZE="${CCACHE_MAXSIZE:-20G}"
cmake -S "$here" -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=Release "$@" >/dev/null
cmake --build "$build_dir" -j "$(nproc)" ${M2R_TARGET:+--target "$M2R_TARGET"}
