#!/usr/bin/env bash
# Large valid inputs (docs/performance.md, "Large inputs"): times `m2r validate` on generated snakes and
# combs of about n = 1 000, 10 000 and 100 000 modules, and `m2r bench` on chains of 100 to 3 000 modules,
# so that the growth with n shows. Needs a Release build (scripts/build.sh build).
# Usage: benchmarks/large_inputs.sh [BUILD_DIR] [--gen KIND N FILE]
#   --gen snake N FILE   writes an N-module snake (each C0 on the previous one's C2, orientation 1)
#   --gen comb N FILE    writes a comb of 3*floor(N/3) modules: a straight spine with one module on each side
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"

gen() {  # gen KIND N: the assembly file on stdout
  awk -v kind="$1" -v n="$2" 'BEGIN {
    if (kind == "snake") {
      printf "name: snake-%d\nmodules: [", n
      for (i = 1; i <= n; i++) printf "%sm%d", (i > 1 ? ", " : ""), i
      printf "]\nbase: m1\nconnections:\n"
      for (i = 2; i <= n; i++) printf "  - {active: m%d, passive: m%d, face: C2, orientation: 1}\n", i, i - 1
    } else if (kind == "comb") {
      k = int(n / 3)
      printf "name: comb-%d\nmodules: [", 3 * k
      for (i = 1; i <= k; i++) printf "%ss%d, l%d, r%d", (i > 1 ? ", " : ""), i, i, i
      printf "]\nbase: s1\nconnections:\n"
      for (i = 1; i <= k; i++) {
        if (i > 1) printf "  - {active: s%d, passive: s%d, face: C2, orientation: 0}\n", i, i - 1
        printf "  - {active: l%d, passive: s%d, face: C1, orientation: 0}\n", i, i
        printf "  - {active: r%d, passive: s%d, face: C3, orientation: 0}\n", i, i
      }
    } else { print "large_inputs.sh: unknown kind " kind > "/dev/stderr"; exit 2 }
  }'
}

if [[ ${1:-} == --gen ]]; then gen "$2" "$3" >"$4"; exit 0; fi
build="${1:-$here/build}"
m2r="$build/bin/m2r"
[[ -x $m2r ]] || { echo "large_inputs.sh: $m2r not found; build first (scripts/build.sh build)" >&2; exit 2; }
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT

seconds() { local t0 t1; t0=$(date +%s.%N); "$@" >/dev/null; t1=$(date +%s.%N); echo "$t1 - $t0" | bc -l; }

echo "# m2r validate (wall seconds, best of 3; includes process start and reading the file)"
printf "%-6s %8s %10s\n" kind n seconds
for kind in snake comb; do
  sizes=(1000 10000 100000); [[ $kind == snake ]] || sizes=(999 9999 99999)
  for n in "${sizes[@]}"; do
    gen "$kind" "$n" >"$tmp/a.yaml"
    best=
    for _ in 1 2 3; do
      s=$(seconds "$m2r" validate "$tmp/a.yaml")
      [[ -z $best ]] || (( $(echo "$s < $best" | bc -l) )) && best=$s
    done
    printf "%-6s %8d %10.3f\n" "$kind" "$n" "$best"
  done
done

echo "# m2r bench on snakes (ns per call, default --iterations; each algorithm stops after about 1 s)"
for n in 100 300 1000 3000; do
  gen snake "$n" >"$tmp/a.yaml"
  t0=$(date +%s.%N)
  line=$("$m2r" bench "$tmp/a.yaml" --json)
  t1=$(date +%s.%N)
  printf "n=%-5d wall %.2f s  %s\n" "$n" "$(echo "$t1 - $t0" | bc -l)" "$line"
done
