#!/usr/bin/env bash
# Regenerates the dynamics table of docs/performance.md: builds m2r_bench_dynamics (Release) into
# build-bench/, runs it (3 interleaved repetitions, medians of CPU time) and prints the Markdown tables.
# Usage: bash benchmarks/run_dynamics.sh [BUILD_DIR] [FILTER]   (raw JSON: out/bench/dynamics.json)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"
build="${1:-build-bench}"
filter="${2:-.}"
M2R_TARGET=m2r_bench_dynamics bash scripts/build.sh "$build" -DM2R_BUILD_BENCHMARKS=ON -DM2R_BUILD_TESTS=OFF
mkdir -p out/bench
"$build/bin/m2r_bench_dynamics" --benchmark_filter="$filter" --benchmark_repetitions=3 \
  --benchmark_enable_random_interleaving=true --benchmark_min_time=0.2 \
  --benchmark_format=json --benchmark_out=out/bench/dynamics.json --benchmark_out_format=json \
  > /dev/null 2> out/bench/dynamics.stderr  # DART prints a note per renamed shape on stderr
python3 benchmarks/dynamics_table.py out/bench/dynamics.json
