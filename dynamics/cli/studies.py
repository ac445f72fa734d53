"""``bondframe sweep`` and ``bondframe calibrate``: studies from the command line.

Both check the whole specification before any run starts (an unknown key, an empty or
non-numeric range, a value outside its valid range: refused naming the key), run on a local
Dask cluster sized to the machine unless told ``--serial`` or ``--scheduler ADDRESS``, and can
be stopped with Ctrl-C and started again with the same command: finished runs are reused,
interrupted ones resumed. ``sweep --test`` runs any test of ``dynamics.labtests.registry``.
"""
from __future__ import annotations

import json
import math
import sys
from pathlib import Path

from bondframe.help_format import HelpFormatter

from ..arguments import allow_negative_numbers, check_output_folder, fail, number, parameters_from_args
from ..labtests.registry import REGISTRY
from ..output import run_provenance, write_json_atomic
from ..scene import PRESETS, scene_file_keys
from ..studies.calibration import (DEFAULT_MODULI, DEFAULT_STRENGTHS, calibrate, calibration_markdown,
                                   calibration_parameters, check_targets, eurocode_targets, fixed_parameters_text,
                                   replaced_by_calibration, replacement_note)
from ..studies.executors import make_executor, run_study
from ..studies.runs import RunSpec, finished_summary
from ..studies.sweep import OUTPUTS, influence_matrix, matrix_lines, plan_study, result_row, run_sweep, write_results

#: Exit status when the study was interrupted (as a shell reports SIGINT).
INTERRUPTED = 130


def scene_options(parser, default_preset, tests=("uniaxial",)):
    """The base scene of a study: --preset (those that fit one of ``tests``), --scene, --set, --out."""
    allow_negative_numbers(parser)
    presets = [name for name in PRESETS if any(name in REGISTRY[test][0].presets() for test in tests)]
    parser.add_argument("--preset", choices=presets, help=f"base parameter set (default: {default_preset})")
    parser.set_defaults(default_preset=default_preset, seed=None)
    parser.add_argument("--scene", help="JSON or TOML scene file with the base parameters")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                        help="change one base parameter (repeatable)")
    parser.add_argument("--out", required=True, help="study folder (runs/, results and figures)")
    parser.add_argument("--strain-per-sample", type=number(float, 0.0), default=1e-5,
                        help="platen travel / h₀ between two rows of each run's series.csv")


def executor_options(parser):
    """Where the runs of a study are made: --serial, --scheduler, --workers, --threads-per-worker, …"""
    group = parser.add_argument_group("where the runs are made")
    group.add_argument("--serial", action="store_true", help="one run after another in this process (debugging)")
    group.add_argument("--scheduler", metavar="ADDRESS",
                       help="attach to a running Dask cluster, e.g. tcp://10.0.0.5:8786 (default: a new local one)")
    group.add_argument("--workers", type=number(int, 0),
                       help="worker processes of the local cluster (default: one per core; not with --scheduler, "
                            "whose cluster has its own workers)")
    group.add_argument("--threads-per-worker", type=number(int, 0),
                       help="numba/BLAS threads of each run (default: on the local cluster cores // workers, so "
                            "workers × threads ≤ cores; with --scheduler or --serial 1)")
    group.add_argument("--retries", type=number(int, 0, strict=False), default=2,
                       help="resubmissions of a run whose task failed")
    group.add_argument("--no-progress", action="store_true", help="no progress bar")
    group.add_argument("--no-plots", action="store_true", help="skip the figures")
    group.add_argument("--keep-files", action="store_true",
                       help="keep each run's VTU snapshots and checkpoint (default: removed when it finishes)")


def add_commands(subparsers):
    """Add the ``sweep`` and ``calibrate`` sub-commands."""
    parser = subparsers.add_parser(
        "sweep", help="parametric study: vary scene parameters around a base scene", formatter_class=HelpFormatter,
        description="Vary scene parameters around a base scene (one at a time, or --factorial), each point "
                    "over --seeds seeds; write results.csv, summary.md (a table per input and the "
                    "sign-of-influence matrix), influence.json and figures/.",
        epilog="example: bondframe sweep --preset tiny --set strain_rate_per_s=10 "
               "--vary bond_tensile_strength_pa=40e6,60e6,80e6 --vary bond_youngs_modulus_pa=20e9:50e9:3 "
               "--seeds 3 --out study")
    scene_options(parser, "small", tests=tuple(REGISTRY))
    parser.add_argument("--test", choices=tuple(REGISTRY), default="uniaxial", help="laboratory test of every run")
    parser.add_argument("--vary", action="append", default=[], metavar="KEY=a,b,c|KEY=start:stop:count",
                        help="an input and its values (repeatable; one at a time unless --factorial)")
    parser.add_argument("--factorial", action="store_true", help="every combination of the --vary values")
    parser.add_argument("--seeds", type=number(int, 0), default=3, help="seeds per point")
    parser.add_argument("--root-seed", type=number(int, 0, strict=False), default=0,
                        help="root of numpy.random.SeedSequence the seeds are drawn from")
    parser.add_argument("--dry-run", action="store_true", help="check the study and list its runs, run nothing")
    executor_options(parser)
    parser.set_defaults(handler=sweep_command)
    add_calibrate_command(subparsers)


def executor_from_args(args):
    return make_executor("serial" if args.serial else "dask", args.scheduler, args.workers,
                         args.threads_per_worker, args.retries)


def given_keys(args) -> set:
    """The scene keys the user set: by --set and in the --scene file."""
    given = {item.split("=", 1)[0].strip() for item in args.set}
    return given | scene_file_keys(args.scene) if args.scene else given


def study_parameters(args):
    """The base scene of a study: the command's scene, with the automatic time step (``time_step_s =
    None``, "auto" in scene files) unless the command line or the scene file sets the time step
    (five reference-cylinder seeds moved f_c′, ε_c, E_c(0.4) and ν_c(0.4) by 0.34, 0.67, 0.00 and
    0.03 seed SD against 1e-7 s with 2.4× fewer steps: ``benchmarks/results/uniaxial_reference_auto.json``)."""
    from dataclasses import replace

    base = parameters_from_args(args)
    return base if "time_step_s" in given_keys(args) else replace(base, time_step_s=None)


def list_finished_runs(plan, out):
    """Rewrite ``results.csv`` after an interrupt so that it lists every run finished on disk.

    Its rows are written as results reach this process, but a worker renames a run's folder
    before its result arrives, and runs under way when Ctrl-C came may finish while the cluster
    closes: such runs are on disk, not in the table. Rows already listed are kept as they are.
    """
    import csv

    path = out / "results.csv"
    listed = {}
    if path.exists():
        with open(path, newline="") as handle:
            listed = {row["run"]: row for row in csv.DictReader(handle)}
    rows = []
    for index, spec in enumerate(plan.specs):
        if spec.folder_name not in listed and (summary := finished_summary(spec, out / "runs")) is not None:
            listed[spec.folder_name] = result_row(plan, index, {"status": "finished", "how": "new", "summary": summary})
        if spec.folder_name in listed:
            rows.append(listed[spec.folder_name])
    if rows:
        write_results(path, rows)


def sweep_command(args):
    try:
        base = study_parameters(args)
        plan = plan_study(base, args.vary, test=args.test, factorial=args.factorial, seeds=args.seeds,
                          root_seed=args.root_seed, strain_per_sample=args.strain_per_sample)
        out = check_output_folder(args.out)
        executor = executor_from_args(args)
    except (ValueError, FileNotFoundError) as error:
        return fail(error)
    print(f"sweep: {len(plan.points)} points × {len(plan.seeds)} seed(s) = {len(plan.specs)} runs of {args.test} "
          f"({'factorial' if plan.factorial else 'one at a time'}), in {out}/runs")
    if args.dry_run:
        for spec in plan.specs:
            print(f"  {spec.folder_name}  point {spec.tags['point']} {spec.tags['overrides'] or '(base)'} "
                  f"seed {spec.parameters.seed}")
        return 0
    try:
        with executor:
            print(f"executor: {executor.describe()}")
            rows = run_sweep(plan, out, executor, progress=not args.no_progress, keep_files=args.keep_files)
    except ValueError as error:
        return fail(error)
    except KeyboardInterrupt:
        list_finished_runs(plan, out)
        print(f"\ninterrupted: finished runs are in {out}/runs and results.csv lists them; the same command "
              "continues the study (finished runs reused, interrupted ones resumed)", file=sys.stderr)
        return INTERRUPTED
    matrix = influence_matrix(plan, rows)
    if not args.no_plots:
        from ..studies.plots import study_figures
        study_figures(out, plan, rows, matrix)
    how = {h: sum(r["how"] == h for r in rows) for h in ("new", "resumed", "reused")}
    failed = [r for r in rows if r["status"] != "finished"]
    print(f"runs: {how['new']} new, {how['resumed']} resumed, {how['reused']} reused; {len(failed)} failed")
    for row in failed:
        print(f"  failed: {row['run']}: {row['error']}", file=sys.stderr)
    print("sign of influence (|slope| / standard error in brackets):")
    print("\n".join(matrix_lines(matrix, plan.outputs)))
    print(f"results in {out}/ (results.csv, summary.md, influence.json{', figures/' if not args.no_plots else ''})")
    return 1 if failed else 0


def add_calibrate_command(subparsers):
    """The ``calibrate`` sub-command."""
    parser = subparsers.add_parser(
        "calibrate", help="bond E_b and S_T for a target f_c′ and E_c(0.4)", formatter_class=HelpFormatter,
        description="Fit E_b ≈ c₁ E_c(0.4) and f_c′(S_T) at two E_b from runs, invert for the target, verify by a "
                    "run and correct by secant steps until f_c′ and E_c(0.4) are within --tolerance. Writes "
                    "calibration.json, calibration.md, calibrated_scene.json (for bondframe uniaxial --scene), "
                    "calibration_fits.png and runs.csv (every run made, rewritten as each finishes). The procedure "
                    "of Brown's thesis (2013) fixes these parameters (a value your scene or --set gives them is "
                    f"replaced, with a warning, and listed in calibration.json): {fixed_parameters_text()}.",
        epilog="example: bondframe calibrate --target-strength 40e6 --eurocode --preset small --out calib")
    scene_options(parser, "reference")
    parser.add_argument("--target-strength", type=number(float, 0.0), required=True, help="target f_c′ [Pa]")
    which = parser.add_mutually_exclusive_group(required=True)
    which.add_argument("--target-modulus", type=number(float, 0.0), help="target E_c(0.4) [Pa]")
    which.add_argument("--eurocode", action="store_true", help="target E_c = EC2 E_cm at f_cm = the target strength")
    parser.add_argument("--cube-root", action="store_true",
                        help="with --eurocode: the exponent 1/3 of Brown's thesis (2013) instead of Eurocode 2's 0.3")
    parser.add_argument("--seed", type=number(int, 0, strict=False), help="seed of the packing and strengths")
    parser.add_argument("--moduli", default=DEFAULT_MODULI, metavar="a,b,c|start:stop:count",
                        help="E_b values of the linear fit [Pa]")
    parser.add_argument("--strength-moduli", default=None, metavar="E1,E2",
                        help="the two E_b of the S_T runs [Pa] (default: lowest and highest --moduli)")
    parser.add_argument("--strengths", default=DEFAULT_STRENGTHS, metavar="a,b,c|start:stop:count",
                        help="S_T values of the quadratic fits [Pa]")
    parser.add_argument("--tolerance", type=number(float, 0.0), default=0.02,
                        help="relative miss of f_c′ or E_c(0.4) that triggers a correction")
    parser.add_argument("--max-iterations", type=number(int, 0), default=4, help="verification runs at most")
    parser.add_argument("--cache", help="folder of the runs (default OUT/runs); share it between calibrations")
    executor_options(parser)
    parser.set_defaults(handler=calibrate_command)


def option_values(text, key, option):
    """The values of ``option`` (a list or start:stop:count), errors named by the option."""
    from ..studies.sweep import parse_vary
    try:
        return parse_vary(f"{key}={text}")[1]
    except ValueError as error:
        raise ValueError(str(error).replace(f"--vary {key}", option, 1)) from None


def calibrate_command(args):
    try:
        check_targets(args.target_strength, args.target_modulus)
        base = study_parameters(args)
        replaced = replaced_by_calibration(base, given_keys(args))
        for item in replaced:
            print(f"warning: {replacement_note(item)}", file=sys.stderr)
        moduli = option_values(args.moduli, "bond_youngs_modulus_pa", "--moduli")
        strengths = option_values(args.strengths, "bond_tensile_strength_pa", "--strengths")
        strength_moduli = (option_values(args.strength_moduli, "bond_youngs_modulus_pa", "--strength-moduli")
                           if args.strength_moduli
                           else [min(moduli), max(moduli)])
        if len(strength_moduli) != 2:
            raise ValueError(f"--strength-moduli {args.strength_moduli}: give exactly two E_b values")
        if args.cube_root and not args.eurocode:
            raise ValueError("--cube-root applies to --eurocode only")
        exponent = 1.0 / 3.0 if args.cube_root else 0.3
        target_modulus = (eurocode_targets(args.target_strength, exponent)["secant_modulus_0.4_pa"] if args.eurocode
                          else args.target_modulus)
        out = check_output_folder(args.out)
        cache = Path(args.cache) if args.cache else out / "runs"
        executor = executor_from_args(args)
        RunSpec("uniaxial", calibration_parameters(base, moduli[0], strengths[0]))   # the specimen fits the test
    except (ValueError, FileNotFoundError) as error:
        return fail(error)

    asked = {}                      # folder name → RunSpec, every run the calibration has asked for

    def list_runs(*_):
        """OUT/runs.csv: the runs asked for so far, in order; finished ones (on disk) with their results."""
        rows = []
        for spec in asked.values():
            summary = finished_summary(spec, cache)
            rows.append({"run": spec.folder_name, "status": "finished" if summary is not None else "not finished",
                         "bond_youngs_modulus_pa": spec.parameters.bond_youngs_modulus_pa,
                         "bond_tensile_strength_pa": spec.parameters.bond_tensile_strength_pa,
                         **{q: float((summary or {}).get(q, math.nan)) for q in OUTPUTS}})
        write_results(out / "runs.csv", rows)
        return rows

    def evaluate(parameter_sets):
        specs = [RunSpec("uniaxial", p, args.strain_per_sample) for p in parameter_sets]
        asked.update((spec.folder_name, spec) for spec in specs)
        list_runs()
        records = run_study(specs, cache, executor, progress=not args.no_progress, keep_files=args.keep_files,
                            description=f"{len(specs)} run(s)", on_result=list_runs)
        for record in records:
            if record["status"] != "finished":
                print(f"  run {record['key']} failed: {record['error']}", file=sys.stderr)
        return [record["summary"] if record["status"] == "finished" else None for record in records]

    try:
        with executor:
            print(f"executor: {executor.describe()}")
            result = calibrate(base, args.target_strength, target_modulus, evaluate, moduli=moduli,
                               strength_moduli=strength_moduli, strengths=strengths, tolerance=args.tolerance,
                               max_iterations=args.max_iterations, log=print)
    except ValueError as error:
        return fail(error)
    except KeyboardInterrupt:
        finished = sum(row["status"] == "finished" for row in list_runs())   # runs that ended during shutdown too
        print(f"\ninterrupted: {finished} of the {len(asked)} runs asked for are finished in {cache} "
              f"(listed in {out / 'runs.csv'}); the same command continues", file=sys.stderr)
        return INTERRUPTED
    result["eurocode_exponent"] = exponent if args.eurocode else None
    result["replaced_user_values"] = replaced
    result["provenance"] = run_provenance()
    write_json_atomic(out / "calibration.json", result)
    (out / "calibration.md").write_text(calibration_markdown(result, exponent))
    if result["parameters"] is not None:
        (out / "calibrated_scene.json").write_text(json.dumps(result["parameters"], indent=1))
    if not args.no_plots:
        from ..studies.plots import calibration_figure
        calibration_figure(result, out / "calibration_fits.png")
    print(calibration_markdown(result, exponent))
    print(f"results in {out}/ (calibration.json, calibration.md, calibrated_scene.json, runs.csv"
          f"{', calibration_fits.png' if not args.no_plots else ''}); "
          f"check with: bondframe uniaxial --scene {out}/calibrated_scene.json --out {out}/check")
    return 0 if result["converged"] else 1
