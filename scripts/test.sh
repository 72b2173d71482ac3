#!/usr/bin/env bash
# The README's test command: installs what is missing, builds (Release) into build/ and runs the whole
# test suite with CTest. Leaves the CLI at build/bin/m2r.
# Every test carries its own timeout (docs/testing.md); --timeout only bounds one registered without.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"
bash scripts/build.sh build -DM2R_BUILD_TESTS=ON -DM2R_BUILD_BENCHMARKS=ON
ctest --test-dir build --output-on-failure -j "$(nproc)" --timeout 300
