#!/usr/bin/env bash
# Regenerates the paper reproduction (docs/paper-reproduction.md): builds the CLI (Release) into build/,
# runs `m2r paper` on the two-branch robot (Section 4 of the paper), the B-value scan and the scan of every
# dock face and orientation (a few minutes on one core).
# Output: out/paper/ (CSVs, SVG plots like Fig. 7-11, claims.json, b-scan.txt, readings.txt).
# Usage: bash scripts/paper-reproduction.sh [BUILD_DIR] [OUT_DIR]
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"
build="${1:-build}"
out="${2:-out/paper}"
M2R_TARGET=m2r bash scripts/build.sh "$build"
m2r="$build/bin/m2r"
mkdir -p "$out"
"$m2r" paper --out "$out" --json > "$out/claims.json.tmp" && mv "$out/claims.json.tmp" "$out/claims.json"
"$m2r" paper --scan > "$out/b-scan.txt.tmp" && mv "$out/b-scan.txt.tmp" "$out/b-scan.txt"
"$m2r" paper --readings > "$out/readings.txt.tmp" && mv "$out/readings.txt.tmp" "$out/readings.txt"
"$m2r" paper --out "$out"
echo "Paper reproduction written to $here/$out (claims.json, b-scan.txt, readings.txt, *.csv, fig*.svg, peak_vs_A.svg)"
