"""Benchmark: the SPEC 5 verification of ``bondframe calibrate`` (issue 11 §4) → JSON on stdout.

Calibrates the ``--preset`` cylinder (default ``reference``, ≈ 20,500 particles) to the source's
targets f_c′ = 10, 55 and 100 MPa with E_c(0.4) from Eurocode 2 (``--cube-root`` exponent 1/3 by
default, as the source did), the three calibrations sharing one cache of fit runs, then
collects from each ``calibration.json``: the calibrated E_b and S_T, the single pass of the
source (fits and inversion, first verification run) and the final errors on f_c′ and E_c(0.4),
ε_c against Eurocode's ε_c1 and ν_c(0.4) (four pairs and surface fit), the verification runs
needed and the seconds of stepping. Goal (issue 11): f_c′ and E_c(0.4) within 3 % of target
for all three. With ``--figure PATH`` it draws the errors of every verification run.

Usage:
  python benchmarks/calibration_reference.py --out DIR [--preset reference] [--targets 10e6,55e6,100e6]
      [--moduli E1,E2] [--strengths S1,...] [--set KEY=VALUE ...]
      [--workers N] [--figure PATH] > benchmarks/results/calibration_reference.json

The run folders live in DIR/runs (the shared cache): a second invocation reuses every run and
only re-collects.
"""
from __future__ import annotations

import argparse
import contextlib
import csv
import json
import os
import platform
import statistics
import sys
import time
from pathlib import Path

GOAL = 0.03


def calibrate_target(target, args):
    from bondframe import cli

    out = Path(args.out) / f"target_{target / 1e6:g}MPa"
    argv = ["calibrate", "--preset", args.preset, "--target-strength", repr(target), "--eurocode",
            "--moduli", args.moduli, "--strengths", args.strengths, "--cache", str(Path(args.out) / "runs"),
            "--out", str(out), "--no-progress"]
    argv += ["--cube-root"] if not args.exponent_0_3 else []
    argv += sum((["--set", item] for item in args.set), [])
    argv += ["--workers", str(args.workers)] if args.workers else []
    start = time.perf_counter()
    with contextlib.redirect_stdout(sys.stderr):          # stdout is for the JSON
        code = cli.main(argv)
    seconds = time.perf_counter() - start
    if code not in (0, 1):
        raise SystemExit(f"bondframe calibrate for {target:g} Pa ended with exit code {code}")
    return out, seconds


def run_seconds(folder: Path) -> float:
    """Seconds of stepping of the run whose summary is in ``folder``."""
    return float(json.loads((folder / "summary.json").read_text())["run_seconds"])


def row(out: Path, wall_seconds: float) -> dict:
    from dynamics.studies.calibration import eurocode_targets

    c = json.loads((out / "calibration.json").read_text())
    first, best = c["iterations"][0], c["best"]
    target = c["target"]
    strain_ec2 = eurocode_targets(target["compressive_strength_pa"])["strain_at_peak"]
    return {
        "target_strength_pa": target["compressive_strength_pa"], "target_modulus_pa": target["secant_modulus_0.4_pa"],
        "bond_youngs_modulus_pa": best["bond_youngs_modulus_pa"],
        "bond_tensile_strength_pa": best["bond_tensile_strength_pa"],
        "single_pass_strength_error": first["strength_error"], "single_pass_modulus_error": first["modulus_error"],
        "verification_runs": len(c["iterations"]), "converged": c["converged"],
        "compressive_strength_pa": best["compressive_strength_pa"], "strength_error": best["strength_error"],
        "secant_modulus_0.4_pa": best["secant_modulus_0.4_pa"], "modulus_error": best["modulus_error"],
        "within_goal": abs(best["strength_error"]) <= GOAL and abs(best["modulus_error"]) <= GOAL,
        "strain_at_peak": best["strain_at_peak"], "eurocode_peak_strain": strain_ec2,
        "poisson_ratio_0.4": best["poisson_ratio_0.4"], "poisson_ratio_0.4_fit": best["poisson_ratio_0.4_fit"],
        "iterations": [{k: it[k] for k in ("bond_youngs_modulus_pa", "bond_tensile_strength_pa", "strength_error",
                                           "modulus_error")} for it in c["iterations"]],
        "wall_seconds_of_this_invocation": wall_seconds,
    }


def figure(rows, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(9, 3.6), sharey=True)
    for ax, key, title in ((axes[0], "strength_error", "f_c′"), (axes[1], "modulus_error", "E_c(0.4)")):
        for r in rows:
            errors = [100 * it[key] for it in r["iterations"]]
            ax.plot(range(1, len(errors) + 1), errors, "o-", label=f"{r['target_strength_pa'] / 1e6:g} MPa")
        ax.axhspan(-100 * GOAL, 100 * GOAL, color="0.9", zorder=0, label="±3 % goal")
        ax.axhline(0, color="0.5", lw=0.8)
        ax.set_xlabel("verification run")
        ax.set_title(f"{title}: error against the target")
        ax.xaxis.get_major_locator().set_params(integer=True)
    axes[0].set_ylabel("error [%]")
    axes[1].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def main(argv=None):
    from dynamics.cli import set_overrides
    from dynamics.studies.calibration import DEFAULT_MODULI, DEFAULT_STRENGTHS

    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", required=True, help="folder of the calibrations and their shared runs/")
    parser.add_argument("--preset", default="reference")
    parser.add_argument("--targets", default="10e6,55e6,100e6", help="target f_c′ values [Pa]")
    parser.add_argument("--moduli", default=DEFAULT_MODULI, help="E_b of the fits [Pa] (bondframe calibrate --moduli)")
    parser.add_argument("--strengths", default=DEFAULT_STRENGTHS, help="S_T of the fits [Pa] (--strengths)")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="scene change (repeatable)")
    parser.add_argument("--exponent-0-3", action="store_true", help="Eurocode's exponent 0.3, not the source's 1/3")
    parser.add_argument("--workers", type=int, help="local cluster workers (default: one per core)")
    parser.add_argument("--figure", help="PNG of the errors of every verification run")
    args = parser.parse_args(argv)
    set_overrides(args.set)                       # a malformed --set fails here, an unknown key in calibrate
    targets = [float(t) for t in args.targets.split(",")]
    folders = [calibrate_target(t, args) for t in targets]
    rows = [row(*folder) for folder in folders]
    if args.figure:
        figure(rows, args.figure)
    used = set()                                  # the runs the calibrations asked for (their runs.csv)
    for out, _ in folders:
        with open(out / "runs.csv", newline="") as handle:
            used |= {r["run"] for r in csv.DictReader(handle) if r["status"] == "finished"}
    made = [run_seconds(Path(args.out) / "runs" / name) for name in sorted(used)]
    print(json.dumps({
        "benchmark": "calibration_reference (SPEC 5 verification, issue 11 §4)",
        "machine": {"platform": platform.platform(), "processor": platform.processor() or platform.machine(),
                    "cpus": os.cpu_count(), "python": sys.version.split()[0]},
        "preset": args.preset, "moduli": args.moduli, "strengths": args.strengths, "set": args.set,
        "eurocode_exponent": 0.3 if args.exponent_0_3 else 1 / 3, "goal": GOAL,
        "runs": len(made), "run_seconds_total": sum(made),
        "run_seconds_median": statistics.median(made) if made else None,
        "all_within_goal": all(r["within_goal"] for r in rows), "targets": rows,
    }, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
