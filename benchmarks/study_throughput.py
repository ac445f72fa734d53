"""Throughput of a study and the cost of the study machinery (issue 11 §6) → JSON on stdout.

A fixed small study: ``--runs`` uniaxial tests of the ``--preset`` cylinder (default ``tiny``,
≈ 300 particles, loaded at ε̇ = 10 /s and stopped at 0.9 f_c′ past the peak), seeds 0 … N−1 of
one root seed, each made in a fresh folder, in five ways:

- ``by_hand``: the same tests one after another in one process, as a script would call them
  (``make_packing``, ``build_specimen``, ``run_platen_test``), no study code;
- ``serial``: ``run_study`` with the ``SerialExecutor`` (run folders, params.json, packing cache,
  atomic rename); overhead per run = (serial − by_hand) / runs;
- ``dask_1``, ``dask_2``: a ``LocalCluster`` with 1 and 2 worker processes; runs per hour from
  the first submission to the last result (cluster start-up reported apart);
- ``cli_by_hand`` (``--cli``): ``bondframe uniaxial`` once per run, as a user would by hand.

Every way must give the same summaries (timings aside): ``identical`` says whether they did.
Usage: python benchmarks/study_throughput.py [--runs 8] [--preset tiny] [--cli] [--out DIR]
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

FAST = {"strain_rate_per_s": 10.0, "time_step_s": 2e-7, "stop_stress_fraction": 0.9, "stop_strain_factor": 1.3}


def study(preset_name, runs):
    from dynamics.scene import preset
    from dynamics.studies.runs import RunSpec, study_seeds

    return [RunSpec("uniaxial", preset(preset_name, seed=s["seed"], **FAST), seed_record=s)
            for s in study_seeds(0, runs)]


def by_hand(specs, folder):
    from dynamics.labtests.uniaxial import run_platen_test
    from dynamics.scene import build_specimen, make_packing
    from dynamics.studies.runs import configure_threads

    configure_threads(1)
    summaries = []
    for k, spec in enumerate(specs):
        out = Path(folder) / f"run{k}"
        specimen = build_specimen(spec.parameters, make_packing(spec.parameters, out / "packing.npz"))
        summaries.append(run_platen_test(specimen, out, progress=False, parallel=False))
    return summaries


def cli_by_hand(specs, folder):
    summaries = []
    for k, spec in enumerate(specs):
        out = Path(folder) / f"run{k}"
        sets = sum((["--set", f"{key}={value}"] for key, value in FAST.items()), [])
        subprocess.run([str(Path(sys.executable).parent / "bondframe"), "uniaxial", "--preset", PRESET, *sets,
                        "--seed", str(spec.parameters.seed), "--out", str(out), "--no-plots", "--no-progress",
                        "--serial"], check=True, capture_output=True)
        summaries.append(json.loads((out / "summary.json").read_text()))
    return summaries


def main(argv=None):
    global PRESET
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--runs", type=int, default=8)
    parser.add_argument("--preset", default="tiny")
    parser.add_argument("--cli", action="store_true", help="also run bondframe uniaxial once per run")
    parser.add_argument("--out", help="JSON file to write besides stdout")
    args = parser.parse_args(argv)
    PRESET = args.preset

    from dynamics.studies.executors import DaskExecutor, SerialExecutor, machine_cores, run_study
    from dynamics.studies.runs import comparable

    specs = study(args.preset, args.runs)
    root = Path(tempfile.mkdtemp(prefix="study_throughput_"))
    timings, results = {}, {}
    try:
        by_hand(specs[:1], root / "warm")                      # numba caches loaded, first packing timed apart
        start = time.perf_counter()
        results["by_hand"] = by_hand(specs, root / "by_hand")
        timings["by_hand"] = {"seconds": time.perf_counter() - start}
        start = time.perf_counter()
        records = run_study(specs, root / "serial", SerialExecutor(), progress=False)
        timings["serial"] = {"seconds": time.perf_counter() - start}
        results["serial"] = [r["summary"] for r in records]
        for workers in (1, 2):
            start = time.perf_counter()
            with DaskExecutor(workers=workers, cores=max(workers, machine_cores())) as executor:
                up = time.perf_counter()
                executor.client.run(lambda: __import__("dynamics.studies.runs"))     # imports done on every worker
                warm = time.perf_counter()
                records = run_study(specs, root / f"dask_{workers}", executor, progress=False)
                end = time.perf_counter()
            timings[f"dask_{workers}"] = {"seconds": end - warm, "cluster_start_seconds": up - start,
                                          "worker_import_seconds": warm - up, "with_start_seconds": end - start}
            results[f"dask_{workers}"] = [r["summary"] for r in records]
        if args.cli:
            start = time.perf_counter()
            results["cli_by_hand"] = cli_by_hand(specs, root / "cli")
            timings["cli_by_hand"] = {"seconds": time.perf_counter() - start}
    finally:
        shutil.rmtree(root, ignore_errors=True)
    reference = [comparable(s) for s in results["by_hand"]]
    for name, value in timings.items():
        value["runs_per_hour"] = 3600.0 * args.runs / value["seconds"]
        value["seconds_per_run"] = value["seconds"] / args.runs
    report = {
        "benchmark": "study_throughput",
        "machine": {"host": platform.node(), "cores": machine_cores(), "python": platform.python_version(),
                    "load_average_1min_at_end": os.getloadavg()[0]},
        "study": {"preset": args.preset, "runs": args.runs, "overrides": FAST,
                  "particles": results["by_hand"][0]["specimen"]["particles"],
                  "steps_per_run_mean": sum(s["steps"] for s in results["by_hand"]) / args.runs},
        "timings": timings,
        "overhead_per_run_seconds": (timings["serial"]["seconds"] - timings["by_hand"]["seconds"]) / args.runs,
        "speedup_2_workers_over_1": timings["dask_1"]["seconds"] / timings["dask_2"]["seconds"],
        "identical": {name: [comparable(s) for s in summaries] == reference for name, summaries in results.items()},
    }
    text = json.dumps(report, indent=1)
    print(text)
    if args.out:
        Path(args.out).write_text(text + "\n")
    return report


PRESET = "tiny"

if __name__ == "__main__":
    main()
