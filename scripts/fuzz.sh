#!/usr/bin/env bash
# Builds the libFuzzer targets (fuzz/, clang with ASan + UBSan) into build-fuzz/ and runs each for SECONDS
# (default 60) on a corpus seeded from examples/, modules/, tests/data/ and fuzz/corpus/. docs/testing.md.
# Usage: scripts/fuzz.sh [SECONDS] [TARGET...]   TARGET: assembly, module_spec, trajectory_csv (default all)
# Exit 0 when no fuzzer found a crash; otherwise 1, with the input that crashed in build-fuzz/crashes/.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"
seconds="${1:-60}"; shift || true
targets=("$@")
((${#targets[@]})) || targets=(assembly module_spec trajectory_csv)
out=build-fuzz

bash scripts/setup-deps.sh
export CCACHE_BASEDIR="${CCACHE_BASEDIR:-$here}" CCACHE_NOHASHDIR=1 CCACHE_MAXSIZE="${CCACHE_MAXSIZE:-20G}"
# Debug with -O1 and line tables only: asserts on, quick to compile, stack traces with file:line.
cmake -S fuzz -B "$out" -G Ninja -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS_DEBUG="-O1 -gline-tables-only" \
  -DCMAKE_CXX_COMPILER=clang++ >/dev/null
cmake --build "$out" -j "$(nproc)" --target m2r_fuzzers

seeds_of() {
  case "$1" in
    assembly) echo examples/assemblies tests/data ;;
    module_spec) echo modules ;;
    trajectory_csv) echo fuzz/corpus/trajectory_csv ;;
    *) echo "fuzz.sh: unknown target '$1' (expected assembly, module_spec or trajectory_csv)" >&2; exit 2 ;;
  esac
}

status=0
for t in "${targets[@]}"; do
  seeds=$(seeds_of "$t")
  dict=(); [[ $t == trajectory_csv ]] || dict=(-dict=fuzz/yaml.dict)
  corpus="$out/corpus/$t" crashes="$out/crashes"
  mkdir -p "$corpus" "$crashes"
  echo "== fuzz $t for ${seconds} s (seeds: $seeds; corpus: $corpus)"
  # New inputs go to the first folder (build-fuzz/corpus/T); the seed folders are only read.
  # -timeout: one input taking longer than 10 s counts as a hang; -malloc_limit_mb: one allocation of more than
  # 2 GiB is a blow-up; -rss_limit_mb: 4 GiB in all (the process grows to about 1 GiB in 3 minutes).
  # shellcheck disable=SC2086
  if ! ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
      "$out/bin/m2r_fuzz_$t" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=4096 -malloc_limit_mb=2048 -max_len=16384 \
      "${dict[@]}" -artifact_prefix="$crashes/$t-" -print_final_stats=1 "$corpus" $seeds \
      >"$out/fuzz-$t.log" 2>&1; then
    echo "fuzz.sh: $t FAILED; input: $(ls -t "$crashes/$t-"* 2>/dev/null | head -1); log: $out/fuzz-$t.log" >&2
    tail -40 "$out/fuzz-$t.log" >&2
    status=1
  else
    grep -E "stat::number_of_executed_units|cov: " "$out/fuzz-$t.log" | tail -2
  fi
done
exit $status
