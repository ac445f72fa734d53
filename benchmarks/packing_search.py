"""Benchmark: packing time and packing statistics before and after the packing moved onto the
neighbour search of ``dynamics/neighbours.py`` (issue 13), in one invocation.

    python benchmarks/packing_search.py [--baseline 1b95fd9] [--presets tiny small]
        [--seeds 0 1 2 3 4] [--repeats 3] [--rounds 2] > benchmarks/results/packing_search.json

The baseline revision is exported with ``git archive`` into a temporary folder; each version
runs in its own process with that code first on the path, baseline and working tree alternately
``--rounds`` times (the median is over all rounds, so a change of the load hits both):
one packing to compile the kernels (or load their cache), then per preset the packing of the
first seed ``--repeats`` times (median and all times, wall clock) and one packing of every other
seed, with its statistics (particles, porosity, contacts per particle, sweeps, list builds).
Prints JSON: the machine, the load average around each version, the sizes, the timings and the
statistics, and the new / old ratios of the medians and the seed means.
"""
from __future__ import annotations

import argparse
import hashlib
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
REPORTED = ("particles", "porosity", "contacts_per_particle", "max_overlap_ratio", "inserted", "rounds", "sweeps",
            "neighbour_list_builds")


def measure(presets, seeds, repeats):
    """The timings and statistics of the code first on the path (run in a child process)."""
    import dynamics
    from dynamics.packing import UniformRadii, pack
    from dynamics.scene import mould, preset

    def packed(name, seed):
        p = preset(name, seed=seed)
        start = time.perf_counter()
        packing = pack(mould(p), UniformRadii(p.radius_min_m, p.radius_max_m), seed=seed)
        return time.perf_counter() - start, packing

    def record(seed, seconds, packing):
        digest = hashlib.sha1(packing.positions.tobytes() + packing.radii.tobytes()).hexdigest()
        return {"seed": seed, "seconds": seconds, **{k: packing.stats[k] for k in REPORTED}, "sha1": digest}

    start = time.perf_counter()
    packed("tiny", 99)
    result = {"code": str(Path(dynamics.__file__).parent), "compile_or_cache_s": time.perf_counter() - start,
              "load_average_1min_before": os.getloadavg()[0], "presets": {}}
    for name in presets:
        times, runs = [], []
        for repeat in range(repeats):
            seconds, packing = packed(name, seeds[0])
            times.append(seconds)
        runs.append(record(seeds[0], seconds, packing))
        for seed in seeds[1:]:
            runs.append(record(seed, *packed(name, seed)))
        result["presets"][name] = {
            "container": str(mould(preset(name))), "median_s": statistics.median(times), "times_s": times,
            "seeds": runs,
            "mean": {k: statistics.mean(run[k] for run in runs) for k in ("particles", "porosity",
                                                                          "contacts_per_particle")},
            "stdev": {k: statistics.stdev(run[k] for run in runs) if len(runs) > 1 else 0.0
                      for k in ("particles", "porosity", "contacts_per_particle")},
        }
    result["load_average_1min_after"] = os.getloadavg()[0]
    return result


def run_version(code, args):
    """``measure`` in a child process with ``code`` first on the path."""
    env = dict(os.environ, PYTHONPATH=str(code))
    command = [sys.executable, str(Path(__file__).resolve()), "--measure", "--presets", *args.presets,
               "--seeds", *map(str, args.seeds), "--repeats", str(args.repeats)]
    done = subprocess.run(command, env=env, cwd=tempfile.gettempdir(), capture_output=True, text=True, check=True)
    return json.loads(done.stdout)


def merged(rounds):
    """One version's rounds as one record: all times (median over them), the statistics of the
    first round (a packing is deterministic: every round must give the same), each round's load."""
    result = dict(rounds[0])
    result["rounds"] = [{key: r[key] for key in ("compile_or_cache_s", "load_average_1min_before",
                                                 "load_average_1min_after")}
                        | {f"{name}_median_s": r["presets"][name]["median_s"] for name in r["presets"]}
                        for r in rounds]
    for name, first in result["presets"].items():
        def identity(runs):
            return [{key: value for key, value in run.items() if key != "seconds"} for run in runs]

        if any(identity(r["presets"][name]["seeds"]) != identity(first["seeds"]) for r in rounds[1:]):
            first["seeds_differ_between_rounds"] = True       # cannot happen with a deterministic pack
        first["times_s"] = [t for r in rounds for t in r["presets"][name]["times_s"]]
        first["median_s"] = statistics.median(first["times_s"])
    return result


def git(*arguments):
    return subprocess.run(["git", *arguments], cwd=ROOT, capture_output=True, text=True, check=True).stdout.strip()


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--baseline", default="1b95fd9", help="the revision before the change (default %(default)s)")
    parser.add_argument("--presets", nargs="+", default=["tiny", "small"])
    parser.add_argument("--seeds", nargs="+", type=int, default=[0, 1, 2, 3, 4])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--rounds", type=int, default=2,
                        help="baseline and working tree run alternately this many times (default %(default)s)")
    parser.add_argument("--measure", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.measure:
        print(json.dumps(measure(args.presets, args.seeds, args.repeats)))
        return None

    with tempfile.TemporaryDirectory(prefix="packing_baseline_") as folder:
        archive = subprocess.run(["git", "archive", args.baseline, "dynamics", "bondframe"], cwd=ROOT,
                                 capture_output=True, check=True).stdout
        subprocess.run(["tar", "-x", "-C", folder], input=archive, check=True)
        rounds = [(run_version(folder, args), run_version(ROOT, args)) for _ in range(args.rounds)]
    before, after = (merged([pair[k] for pair in rounds]) for k in (0, 1))
    before["code"] = f"git archive {args.baseline}"
    changed = git("status", "--porcelain", "--", "dynamics/packing.py", "dynamics/neighbours.py")
    result = {
        "benchmark": "benchmarks/packing_search.py",
        "machine": {"host": platform.node(), "platform": platform.platform(), "processor": platform.processor(),
                    "cpu_count": os.cpu_count(), "python": platform.python_version()},
        "baseline": {"revision": git("rev-parse", args.baseline), "search": "packing.py's own cell list + "
                     "Verlet list (numba), overlapping_pairs on scipy cKDTree"},
        "after": {"revision": git("rev-parse", "HEAD"), "uncommitted_packing_changes": bool(changed),
                  "search": "dynamics.neighbours: candidate_pairs, spatial_order, _moved_beyond"},
        "seeds": args.seeds, "repeats_of_first_seed_per_round": args.repeats, "rounds": args.rounds,
        "before": before, "after_results": after,
        "same_packing_as_before": {name: [a["sha1"] == b["sha1"] for a, b in
                                          zip(after["presets"][name]["seeds"], before["presets"][name]["seeds"])]
                                   for name in args.presets},
        "ratios_after_over_before": {
            name: {"median_time": after["presets"][name]["median_s"] / before["presets"][name]["median_s"],
                   **{f"mean_{key}": after["presets"][name]["mean"][key] / before["presets"][name]["mean"][key]
                      for key in before["presets"][name]["mean"]}}
            for name in args.presets},
    }
    print(json.dumps(result, indent=2))
    return result


if __name__ == "__main__":
    main()
