#!/usr/bin/env bash
# Installs the build tree into a temporary prefix and runs the installed m2r under mpirun: the MPI plugin must
# be installed with m2r and found relative to it (apps/m2r/enumerate_mpi.cpp), and two ranks must print the
# counts one process prints. Skips (exit 77 with a note, which CTest shows as skipped) without mpirun or without the plugin in the build.
set -euo pipefail
build_dir="$1"
if ! command -v mpirun >/dev/null; then echo "SKIP: mpirun not installed"; exit 77; fi
if [[ ! -f "$build_dir/bin/libm2r_mpi.so" ]]; then echo "SKIP: the MPI plugin was not built"; exit 77; fi
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
cmake --install "$build_dir" --prefix "$work/prefix" >/dev/null
m2r="$work/prefix/bin/m2r"
[[ -x "$m2r" ]] || { echo "m2r not installed in $work/prefix/bin"; exit 1; }
plugin="$(find "$work/prefix" -name libm2r_mpi.so)"
[[ -n "$plugin" ]] || { echo "libm2r_mpi.so not installed"; exit 1; }
echo "plugin installed at ${plugin#"$work/prefix/"}"
# Run from elsewhere, so that nothing is found by accident in the build tree or the working directory.
cd "$work"
one="$("$m2r" enumerate --modules 4 --json)"
two="$(ASAN_OPTIONS=detect_leaks=0 mpirun --allow-run-as-root --oversubscribe -n 2 "$m2r" enumerate --modules 4 --threads 1 --json)"
echo "one process: $one"
echo "two ranks:   $two"
counts() { python3 -c 'import json,sys; j=json.loads(sys.argv[1]); print([j[k] for k in ("modules","descriptions","collision_free","non_isomorphic","feasible","rings")], j["ranks"])' "$1"; }
[[ "$(counts "$one")" == *" 1" ]] || { echo "one process should report 1 rank"; exit 1; }
[[ "$(counts "$two")" == *" 2" ]] || { echo "mpirun -n 2 should report 2 ranks"; exit 1; }
[[ "$(counts "$one" | cut -d' ' -f1-6)" == "$(counts "$two" | cut -d' ' -f1-6)" ]] || { echo "counts differ"; exit 1; }
echo "OK"
