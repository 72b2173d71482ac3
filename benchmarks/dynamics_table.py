#!/usr/bin/env python3
"""Turns m2r_bench_dynamics JSON output into the Markdown tables of docs/performance.md.

Usage: dynamics_table.py RESULT.json  (Google Benchmark --benchmark_format=json; medians when repeated)
Times are CPU times per call; ratios are peer time / m2r time on the same robot and states.
"""
import json
import sys
from collections import defaultdict


def main(path):
    with open(path) as f:
        data = json.load(f)
    runs = defaultdict(list)
    for b in data["benchmarks"]:
        if b.get("run_type") == "aggregate" and b.get("aggregate_name") != "median":
            continue
        name = b.get("run_name", b["name"]).split("/min_time")[0]
        unit = {"ns": 1.0, "us": 1e3, "ms": 1e6}[b.get("time_unit", "ns")]
        runs[name].append(b["cpu_time"] * unit)
    t = {k: sorted(v)[len(v) // 2] for k, v in runs.items()}  # median, ns

    robots = ["two-branch"] + [f"tree{n}" for n in (6, 12, 24, 48, 96)] + [f"chain{n}" for n in (6, 12, 24, 48, 96)]
    # (robot, time of a benchmark on it in ns or None, modules) for every robot that was measured
    measured = []
    for r in robots:
        g = lambda k, r=r: t.get(f"{k}/{r}")
        if g("Rnea") is not None:
            measured.append((r, g, 6 if r == "two-branch" else int(r.lstrip("treechain"))))
    ctx = data.get("context", {})
    print(f"Host: {ctx.get('host_name', '?')}, {ctx.get('num_cpus', '?')} CPUs @ {ctx.get('mhz_per_cpu', '?')} MHz, "
          f"load average {', '.join(f'{x:.1f}' for x in ctx.get('load_avg', []))}; {ctx.get('date', '')}; "
          f"library build: {ctx.get('library_build_type', '?')}.\n")

    def fmt(ns):
        return f"{ns / 1e3:.1f} µs" if ns >= 1e4 else f"{ns:.0f} ns"

    full = ["KdlRnea", "DartInverseDynamics", "Crba", "DartMassMatrix", "KdlMassMatrixByRnea", "Aba", "Gravity",
            "StaticHolding", "Coriolis"]
    if all(g(k) is not None for _, g, _ in measured for k in full):
        print("Inverse dynamics and mass matrix against the peers (CPU time per call; ratio = peer / m2r):\n")
        print("| robot | modules | m2r RNEA | KDL tree RNEA | ratio | DART inverse dynamics | ratio "
              "| m2r CRBA | DART mass matrix | ratio | KDL M by n RNEA | ratio |")
        print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
        for r, g, n in measured:
            print(f"| {r} | {n} | {fmt(g('Rnea'))} | {fmt(g('KdlRnea'))} | {g('KdlRnea') / g('Rnea'):.1f}× "
                  f"| {fmt(g('DartInverseDynamics'))} | {g('DartInverseDynamics') / g('Rnea'):.1f}× "
                  f"| {fmt(g('Crba'))} | {fmt(g('DartMassMatrix'))} | {g('DartMassMatrix') / g('Crba'):.1f}× "
                  f"| {fmt(g('KdlMassMatrixByRnea'))} | {g('KdlMassMatrixByRnea') / g('Crba'):.1f}× |")

        print("\nAll m2r algorithms (CPU time per call; per module in parentheses for the O(n) ones):\n")
        print("| robot | RNEA | ABA | gravity | static holding | CRBA | Coriolis | global form (Eq. 18–25) |")
        print("|---|---:|---:|---:|---:|---:|---:|---:|")
        for r, g, n in measured:
            lin = lambda k: f"{fmt(g(k))} ({g(k) / n:.0f})"
            gf = g("GlobalForm")
            print(f"| {r} | {lin('Rnea')} | {lin('Aba')} | {lin('Gravity')} | {lin('StaticHolding')} | {fmt(g('Crba'))} "
                  f"| {fmt(g('Coriolis'))} | {fmt(gf) if gf else '—'} |")
    if any(g("RneaFloating") for _, g, _ in measured):
        print("\nFloating base (floating_base.hpp) against the fixed base, same robots and joint states "
              "(ratio = floating / fixed; goal ≤ 1.5):\n")
        print("| robot | fixed RNEA | floating RNEA | ratio | fixed CRBA | floating CRBA | ratio |")
        print("|---|---:|---:|---:|---:|---:|---:|")
        for r, g, n in measured:
            if g("RneaFloating") is None:
                continue
            print(f"| {r} | {fmt(g('Rnea'))} | {fmt(g('RneaFloating'))} | {g('RneaFloating') / g('Rnea'):.2f} "
                  f"| {fmt(g('Crba'))} | {fmt(g('CrbaFloating'))} | {g('CrbaFloating') / g('Crba'):.2f} |")
    if "BM_PaperTrajectory" in t:
        print(f"\nThe paper's whole trajectory (1001 instants of RNEA on the two-branch robot, peaks included): "
              f"{t['BM_PaperTrajectory'] / 1e3:.0f} µs.")


if __name__ == "__main__":
    main(sys.argv[1])
