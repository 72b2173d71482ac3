#!/usr/bin/env bash
# The feasibility level of `m2r enumerate` in each load case (docs/performance.md, "Enumeration: load
# cases"): wall-clock seconds, LP calls and the share of candidate attitudes that needed the LP, for
# n = 6, 7, 8 (floor, cantilever), the floor with exact load ratios (--required-torque), and motion for small
# n. Holds the shared build lock for each run, so that the machine's other work does not share the cores.
# Needs a Release build (scripts/build.sh build).
# Usage: benchmarks/enumeration_load_cases.sh [BUILD_DIR] [MAX_N]
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-$here/build}"
max_n="${2:-8}"
m2r="$build/bin/m2r"
[[ -x "$m2r" ]] || { echo "enumeration_load_cases.sh: $m2r not found (build it first)" >&2; exit 2; }
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
lock() { if command -v flock > /dev/null; then flock /tmp/m2r-build.lock "$@"; else "$@"; fi; }

run() {  # run N LOAD_CASE [extra flags]: one line of the table
  local n="$1" lc="$2"
  shift 2
  lock "$m2r" enumerate --modules "$n" --load-case "$lc" --threads 2 --no-progress --json "$@" > "$tmp/out.json"
  python3 - "$n" "$lc" "$*" "$tmp/out.json" <<'PY'
import json, sys
n, lc, extra, path = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4]
j = json.load(open(path))
att = j.get("attitudes")
lp = j.get("lp_calls")
share = "" if not att else "%.1f %%" % (100.0 * lp / att)
print("| %s | %-10s | %-18s | %12s | %10s | %10s | %8s | %7.1f |" % (
    n, lc, "--required-torque" if "--required-torque" in extra else "-", j["feasible"], "" if j.get("feasible_rings") is None else j["feasible_rings"],
    "" if att is None else att, "" if lp is None else lp, j["seconds"]) + (" " + share if share else ""))
PY
}

echo "| n | load case  | flags              |     feasible | feas. rings |  attitudes |  LP calls | seconds | LP share"
for n in $(seq 6 "$max_n"); do
  run "$n" cantilever
  run "$n" floor
  run "$n" floor --required-torque "$tmp/r.csv"
done
for n in 3 4 5; do run "$n" motion; done
