"""Benchmark: the SPEC 4.2 reference uniaxial test (100 × 200 mm cylinder, ≈ 20,500 particles).

Usage: python benchmarks/uniaxial_reference.py [--preset reference] [--seeds 0 1 2 3 4] [--out DIR]
                                              [--set time_step_s=auto ...]

For each seed: packing, bond fabric, the full compression test to the end criterion, then one
JSON line per seed and a final JSON summary (mean and coefficient of variation of f_c′, ε_c,
E_c(0.4), ν_c(0.4), broken-bond fractions, run times). Before the first run it times the
bond kernel serial and threaded on this machine and uses the faster (reported).
Target (issue 4): one reference test under 15 minutes on the 2-core machine.
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

from dynamics.bonds import BondForces
from dynamics.cli import set_overrides
from dynamics.labtests.uniaxial import run_platen_test
from dynamics.scene import build_specimen, make_packing, preset

QUANTITIES = ("compressive_strength_pa", "strain_at_peak", "secant_modulus_0.4_pa", "poisson_ratio_0.4",
              "poisson_ratio_0.4_fit", "broken_fraction_at_peak", "broken_fraction_at_end", "run_seconds",
              "time_step_s", "steps")


def kernel_seconds(state, parallel, repeats=50):
    """Wall seconds of one bond-kernel call (serial or threaded), after a warm-up call."""
    component = BondForces(state, parallel=parallel)
    forces, moments = np.zeros((state.n_particles, 3)), np.zeros((state.n_particles, 3))
    saved = state.bond_alpha_forces.copy(), state.bond_axes.copy()
    component.add_forces(state, 0.0, forces, moments)
    start = time.perf_counter()
    for _ in range(repeats):
        component.add_forces(state, 0.0, forces, moments)
    state.bond_alpha_forces[:], state.bond_axes[:] = saved
    return (time.perf_counter() - start) / repeats


def table(rows):
    """Mean and coefficient of variation of every quantity over the seeds."""
    out = {}
    for key in QUANTITIES:
        values = np.array([row[key] for row in rows], float)
        mean = float(values.mean())
        out[key] = {"mean": mean, "cv": float(values.std(ddof=1) / abs(mean)) if len(values) > 1 else None,
                    "values": values.tolist()}
    return out


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--preset", default="reference")
    parser.add_argument("--seeds", type=int, nargs="+", default=[0])
    parser.add_argument("--out", default="benchmark_uniaxial")
    parser.add_argument("--no-progress", action="store_true")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                        help="scene parameter override, e.g. time_step_s=auto (repeatable)")
    args = parser.parse_args(argv)
    overrides = set_overrides(args.set)
    rows = []
    for seed in args.seeds:
        out = Path(args.out) / f"{args.preset}_seed{seed}"
        out.mkdir(parents=True, exist_ok=True)
        parameters = preset(args.preset, seed=seed, **overrides)
        start = time.perf_counter()
        specimen = build_specimen(parameters, make_packing(parameters, out / "packing.npz"))
        build_seconds = time.perf_counter() - start
        serial, threaded = kernel_seconds(specimen.state, False), kernel_seconds(specimen.state, True)
        start = time.perf_counter()
        summary = run_platen_test(specimen, out, progress=not args.no_progress, parallel=threaded < serial)
        test_seconds = time.perf_counter() - start
        row = {"preset": args.preset, "seed": seed, "overrides": overrides, "particles": specimen.fabric["particles"],
               "setup_seconds_in_test": test_seconds - summary["run_seconds"], "stability_bound_s": summary["stability_bound_s"],
               "bonds": specimen.fabric["bonds"], "build_seconds": build_seconds,
               "bond_kernel_ms": {"serial": 1e3 * serial, "threaded": 1e3 * threaded},
               "stop_reason": summary["stop_reason"],
               **{key: summary[key] for key in QUANTITIES}}
        rows.append(row)
        print(json.dumps(row), flush=True)
    result = {"benchmark": "uniaxial_reference", "preset": args.preset, "seeds": args.seeds, "overrides": overrides,
              "runs": rows,
              "statistics": table(rows), "target_run_seconds": 900}
    (Path(args.out) / f"{args.preset}_benchmark.json").write_text(json.dumps(result, indent=1))
    print(json.dumps(result))
    return 0


if __name__ == "__main__":
    sys.exit(main())
