#!/usr/bin/env bash
# The whole swarm simulator at scale (docs/performance.md, "Swarm: the whole simulator"): N free modules
# scattered by `m2r world --random N --behaviour wander` (4 modules per m², seed 1) wander for D simulated
# seconds under `m2r simulate` (planar physics: every module's sensors, its controller, the physics step),
# for each N and time step; prints N, the step, the simulated and wall seconds and their ratio (the
# real-time factor). Needs a Release build (scripts/build.sh build).
# Usage: benchmarks/swarm_scale.sh [BUILD_DIR] [--modules 100,1000,10000,30000] [--steps 0.01,0.05,0.1]
#                                  [--duration 20] [--threads K]
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build=build
modules=100,1000,10000,30000 steps=0.01,0.05,0.1 duration=20 threads=0
if [[ $# -gt 0 && $1 != --* ]]; then build=$1; shift; fi
while [[ $# -gt 0 ]]; do
  case $1 in
    --modules) modules=$2; shift 2 ;;
    --steps) steps=$2; shift 2 ;;
    --duration) duration=$2; shift 2 ;;
    --threads) threads=$2; shift 2 ;;
    *) echo "swarm_scale.sh: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
m2r="$here/$build/bin/m2r"
[[ -x $m2r ]] || { echo "swarm_scale.sh: $m2r not found: build first (scripts/build.sh $build)" >&2; exit 2; }
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
printf '%8s %6s %8s %9s %9s\n' modules step sim_s wall_s realtime
for n in ${modules//,/ }; do
  "$m2r" world --random "$n" --seed 1 --group 0 --behaviour wander -o "$tmp/w.yaml" > /dev/null
  for dt in ${steps//,/ }; do
    sed "s/time_step: [0-9.e-]*/time_step: $dt/" "$tmp/w.yaml" > "$tmp/w-$dt.yaml"
    grep -q "time_step: $dt" "$tmp/w-$dt.yaml" || { echo "swarm_scale.sh: no time_step in the world file" >&2; exit 1; }
    json=$("$m2r" simulate "$tmp/w-$dt.yaml" --duration "$duration" --threads "$threads" --json)
    sim=$(sed 's/.*"sim_seconds":\([0-9.e+-]*\).*/\1/' <<<"$json")
    wall=$(sed 's/.*"wall_seconds":\([0-9.e+-]*\).*/\1/' <<<"$json")
    awk -v n="$n" -v dt="$dt" -v s="$sim" -v w="$wall" 'BEGIN { printf "%8d %6s %8.1f %9.2f %8.2fx\n", n, dt, s, w, s / w }'
  done
done
