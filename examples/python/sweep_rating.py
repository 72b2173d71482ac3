#!/usr/bin/env python3
"""Sweeps the motor rating over every configuration of n modules and plots the fraction that can stand.

For each n, m2r.required_torques(n) judges every non-isomorphic configuration (and ring) resting on the
floor at its best attitude, as `m2r enumerate --required-torque` does: the torque its most loaded motor
needs, s* x rating (contact statics LP, docs/statics.md). A configuration is feasible at rating R when it is
stable and needs at most R. The figure shows the feasible fraction against R, one curve per n, with the
module's own rating marked.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/sweep_rating.py --modules 4 -o sweep.png
"""
import argparse
import json
import sys

import matplotlib

matplotlib.use("Agg")  # no display needed
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import m2r  # noqa: E402


def feasible_fraction(records, ratings):
    """Fraction of the configurations feasible at each rating (N m)."""
    need = np.array([r["required"] if r["stable"] else np.inf for r in records])
    return np.array([(need <= R).sum() / len(need) for R in ratings])


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--modules", type=int, default=4, help="largest n (1..8 is quick; default 4)")
    ap.add_argument("--min-modules", type=int, default=2)
    ap.add_argument("--max-rating", type=float, default=None, help="N m (default 3x the module's rating)")
    ap.add_argument("--steps", type=int, default=200)
    ap.add_argument("-o", "--output", default="sweep_rating.png")
    ap.add_argument("--json", default=None, help="also write the curves as JSON here")
    args = ap.parse_args(argv)

    module = m2r.default_module()
    r_max = args.max_rating or 3 * module.effort
    ratings = np.linspace(0, r_max, args.steps)
    curves = {}
    fig, ax = plt.subplots(figsize=(7, 4.5), dpi=100)
    for n in range(args.min_modules, args.modules + 1):
        records = m2r.required_torques(n)
        frac = feasible_fraction(records, ratings)
        curves[n] = {"configurations": len(records), "fraction": frac.tolist(),
                     "at_module_rating": float(feasible_fraction(records, [module.effort])[0])}
        ax.plot(ratings, frac, label=f"n = {n} ({len(records)} configurations)")
    ax.axvline(module.effort, color="gray", linestyle="--", label=f"{module.name} rating {module.effort:g} N m")
    ax.set_xlabel("motor rating [N m]")
    ax.set_ylabel("feasible fraction on the floor")
    ax.set_ylim(-0.02, 1.02)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="lower right", fontsize=8)
    ax.set_title("Configurations that stand, against the motor rating")
    fig.tight_layout()
    fig.savefig(args.output)
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"ratings": ratings.tolist(), "curves": curves}, f)
    print(f"wrote {args.output}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
