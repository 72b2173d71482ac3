#!/usr/bin/env bash
# Installs the build tree into a temporary prefix, builds the consumer project against it and runs it.
set -euo pipefail
build_dir="$1"; source_dir="$2"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
cmake --install "$build_dir" --prefix "$work/prefix" >/dev/null
cmake -S "$source_dir/tests/cmake_export" -B "$work/build" -G Ninja -DCMAKE_PREFIX_PATH="$work/prefix" >/dev/null
cmake --build "$work/build" >/dev/null
out="$("$work/build/consumer" "$source_dir/examples/assemblies/two-branch.yaml")"
echo "$out"
[[ "$out" == "6 joints, 6 kg" ]]
