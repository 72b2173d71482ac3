#!/usr/bin/env python3
"""The overhead of one m2r.rnea call from Python against the C++ call (docs/performance.md, "Python: call
overhead").

Times m2r.rnea(model, data, q, v, a) on the paper's two-branch robot with timeit in CPU time (the best of
--repeat runs of --number calls, 32 seeded states in turn, as the C++ benchmark), then runs the C++ benchmark of the same call
(build/bin/m2r_bench_dynamics, Rnea/two-branch: the same library, the same robot, the same kind of
states) and prints both and their difference: what the binding adds per call (argument checks, zero-copy maps
of the three arrays, the result array).

    PYTHONPATH=build/python /usr/bin/python3 benchmarks/python_overhead.py [--bench build/bin/m2r_bench_dynamics]
"""
import argparse
import json
import os
import pathlib
import subprocess
import sys
import tempfile
import time
import timeit

import numpy as np

import m2r

ROOT = pathlib.Path(__file__).resolve().parents[1]
# CPU time of this process, as Google Benchmark's cpu_time: on a shared machine wall time counts the other
# processes' turns too.
CPU = time.process_time


def python_times(number, repeat):
    model = m2r.build_model(m2r.load_assembly(str(ROOT / "examples" / "assemblies" / "two-branch.yaml")))
    data = model.create_data()
    rng = np.random.default_rng(2026)
    states = [(rng.uniform(-1, 1, model.nq), rng.uniform(-1, 1, model.nq), rng.uniform(-1, 1, model.nq))
              for _ in range(32)]
    rnea = m2r.rnea
    q, v, a = states[0]
    out = {}
    # One state (the inner loop of a script), and the 32 states in turn.
    out["rnea"] = min(timeit.repeat(lambda: rnea(model, data, q, v, a), number=number, repeat=repeat, timer=CPU)) / number
    it = iter(states * (number // 32 + 1))

    def cycle():
        q, v, a = next(it)
        return rnea(model, data, q, v, a)

    def cycled():
        nonlocal it
        it = iter(states * (number // 32 + 1))
        return min(timeit.repeat(cycle, number=number, repeat=1, timer=CPU)) / number

    out["rnea_32_states"] = min(cycled() for _ in range(repeat))
    # The cost of a Python call of a lambda alone (timeit's own loop adds it to each figure above).
    out["empty_lambda"] = min(timeit.repeat(lambda: None, number=number, repeat=repeat, timer=CPU)) / number
    # The smallest pybind11 call into the module, for scale.
    out["model_nq"] = min(timeit.repeat(lambda: model.nq, number=number, repeat=repeat, timer=CPU)) / number
    return out


def cpp_time(bench):
    if not bench or not pathlib.Path(bench).exists():
        return None
    # --benchmark_out: the peers' setup (DART) prints on stdout.
    with tempfile.NamedTemporaryFile(suffix=".json") as out:
        subprocess.run([bench, "--benchmark_filter=^Rnea/two-branch$", f"--benchmark_out={out.name}",
                        "--benchmark_out_format=json", "--benchmark_repetitions=5",
                        "--benchmark_report_aggregates_only=true"], capture_output=True, text=True, check=True)
        report = json.load(open(out.name))
    runs = report["benchmarks"]
    med = [b for b in runs if b.get("aggregate_name") == "median"]
    b = med[0] if med else runs[0]
    scale = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3}[b["time_unit"]]
    return b["cpu_time"] * scale


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bench", default=str(ROOT / "build" / "bin" / "m2r_bench_dynamics"))
    ap.add_argument("--number", type=int, default=200_000)
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    py = python_times(args.number, args.repeat)
    cpp = cpp_time(args.bench)
    res = {"python": sys.executable, "numpy": np.__version__, "host_cpus": os.cpu_count(),
           "load": os.getloadavg(), **{k + "_ns": v * 1e9 for k, v in py.items()}}
    if cpp is not None:
        res["cpp_rnea_ns"] = cpp * 1e9
        res["overhead_ns"] = (py["rnea"] - cpp) * 1e9
        res["overhead_without_timeit_loop_ns"] = (py["rnea"] - py["empty_lambda"] - cpp) * 1e9
    if args.json:
        print(json.dumps(res))
        return
    print(f"Python {sys.version.split()[0]} ({sys.executable}), numpy {np.__version__}, load {res['load']}")
    print(f"m2r.rnea from Python, one state:       {py['rnea'] * 1e9:8.0f} ns per call (timeit loop included)")
    print(f"m2r.rnea from Python, 32 states:       {py['rnea_32_states'] * 1e9:8.0f} ns per call")
    print(f"timeit's loop with an empty lambda:    {py['empty_lambda'] * 1e9:8.0f} ns")
    print(f"model.nq (the smallest pybind11 call): {py['model_nq'] * 1e9:8.0f} ns")
    if cpp is not None:
        print(f"C++ rnea (Rnea/two-branch, median)  : {cpp * 1e9:8.0f} ns")
        print(f"overhead of the Python call:           {res['overhead_ns']:8.0f} ns "
              f"({res['overhead_without_timeit_loop_ns']:.0f} ns without timeit's own loop)")


if __name__ == "__main__":
    main()
