#!/usr/bin/env bash
# Installs every Debian package m2r needs to build, test and benchmark, and the npm packages of the 3-D viewer
# (apps/viewer/package-lock.json). Idempotent; run as root. Only what is missing is installed, so a second run
# costs a few seconds.
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build ccache pkg-config
  # the library's own dependencies
  libeigen3-dev libboost-graph-dev libyaml-cpp-dev nlohmann-json3-dev libcli11-dev
  libfcl-dev libccd-dev libtbb-dev libopenmpi-dev openmpi-bin libompl-dev
  # the swarm simulator's physics: Box2D (planar) and MuJoCo (mujoco; also a test oracle for the dynamics)
  libbox2d-dev libmujoco-dev
  # the contact statics LP solver (dynamics/src/torque_lp.cpp)
  coinor-libclp-dev
  # tests and benchmarks: independent oracles and peers (never linked into the library)
  libgtest-dev libgmock-dev libbenchmark-dev
  liburdfdom-dev liborocos-kdl-dev libkdl-parser-dev
  libdart-dev libdart-utils-urdf-dev
  # renders reports in tests (Chromium screenshots, checked with libpng: tests/apps/render)
  chromium libpng-dev
  # fuzzing (scripts/fuzz.sh): clang and its libFuzzer runtime (libclang_rt.fuzzer in libclang-rt-14-dev)
  clang libclang-rt-14-dev
  # the Python module (apps/python, built against Debian's /usr/bin/python3) and its tests and example
  python3-dev pybind11-dev python3-numpy python3-pytest python3-matplotlib
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

# apt_install WHAT PACKAGE...: installs the packages (as root; else exit 2 saying WHAT is missing).
apt_install() {
  local what=$1
  shift
  if [[ $(id -u) -ne 0 ]]; then
    echo "setup-deps: $what missing; run this script as root" >&2
    exit 2
  fi
  echo "setup-deps: installing $*"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "$@"
}

if ((${#missing[@]})); then
  apt_install "packages ${missing[*]}" "${missing[@]}"
else
  echo "setup-deps: all ${#PACKAGES[@]} packages present"
fi

# node and npm for the 3-D viewer (apps/viewer): node bundles three.js at build time and drives Chromium in
# its tests. Any node >= 18 with its npm will do (a node from elsewhere may ship npm itself): Debian's nodejs
# and npm are installed only when a command is missing.
if ! command -v node >/dev/null || ! command -v npm >/dev/null; then
  apt_install "node or npm" nodejs npm
fi

# The viewer's npm packages, exactly as the lock file pins them: `npm ci` when node_modules is missing or older
# than the lock file (npm ci writes node_modules/.package-lock.json, whose time stamps the install).
viewer="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)/apps/viewer"
stamp="$viewer/node_modules/.package-lock.json"
if [[ ! -e $stamp || $viewer/package-lock.json -nt $stamp ]]; then
  echo "setup-deps: npm ci in apps/viewer"
  (cd "$viewer" && npm ci --no-audit --no-fund --loglevel=error >/dev/null)
  touch "$stamp"
else
  echo "setup-deps: apps/viewer/node_modules up to date"
fi
