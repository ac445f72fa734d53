"""Interrupt a real ``bondframe uniaxial`` process at several points, resume it, compare.

For each interruption (signal, share of the uninterrupted run's series rows) the run is
started in a subprocess, signalled once ``series.csv`` holds that share of rows, resumed with
``--resume``, and compared with the uninterrupted run: f_c′, ε_c, E_c(0.4), ν_c(0.4) and
whether ``series.csv`` / ``breakage.csv`` are byte-identical. Also reports what the automatic
checkpoints cost: their write time as a share of the uninterrupted run's time, and the same
run with checkpoints only at the end, timed in the same invocation.

    python benchmarks/interruption.py [--preset small] [--set KEY=VALUE] [--out DIR] > benchmarks/results/interruption.json
"""
from __future__ import annotations

import argparse
import json
import platform
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

KEYS = ("compressive_strength_pa", "strain_at_peak", "secant_modulus_0.4_pa", "poisson_ratio_0.4", "steps")


SETTINGS = []      # --set KEY=VALUE options passed on to every run


def command(preset, out, extra=()):
    settings = [word for item in SETTINGS for word in ("--set", item)]
    return [sys.executable, "-m", "bondframe.cli", "uniaxial", "--preset", preset, "--seed", "0", "--out", str(out),
            "--no-progress", "--no-plots", *settings, *extra]


def rows(out):
    try:
        return sum(1 for _ in open(out / "series.csv")) - 1
    except FileNotFoundError:
        return 0


def run(preset, out, extra=()):
    start = time.perf_counter()
    subprocess.run(command(preset, out, extra), check=True, stdout=subprocess.DEVNULL)
    return time.perf_counter() - start


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--preset", default="small")
    parser.add_argument("--out", default="/tmp/bondframe_interruption")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="scene override (repeatable)")
    args = parser.parse_args(argv)
    SETTINGS[:] = args.set
    base = Path(args.out)
    shutil.rmtree(base, ignore_errors=True)
    full = base / "full"
    wall_auto = run(args.preset, full)
    wall_end_only = run(args.preset, base / "end_only", ["--checkpoint-every", "100000000"])
    reference = json.loads((full / "summary.json").read_text())
    saved = json.loads((full / "run.json").read_text())
    total = rows(full)
    results = []
    for name, share in (("SIGINT", 0.1), ("SIGINT", 0.4), ("SIGTERM", 0.7), ("SIGKILL", 0.4), ("SIGKILL", 0.95)):
        out = base / f"{name}_{share:g}"
        process = subprocess.Popen(command(args.preset, out), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        while rows(out) < share * total and process.poll() is None:
            time.sleep(0.01)
        process.send_signal(getattr(signal, name))
        process.communicate()
        row_at_signal = rows(out)
        subprocess.run(command(args.preset, out, ["--resume"]), check=True, stdout=subprocess.DEVNULL)
        resumed = json.loads((out / "summary.json").read_text())
        results.append({"signal": name, "share_of_rows": share, "rows_when_signalled": row_at_signal,
                        "exit_code": process.returncode,
                        **{key: resumed[key] for key in KEYS},
                        "equal_to_uninterrupted": all(resumed[key] == reference[key] for key in KEYS),
                        "series_bytes_equal": (out / "series.csv").read_bytes() == (full / "series.csv").read_bytes(),
                        "breakage_bytes_equal":
                            (out / "breakage.csv").read_bytes() == (full / "breakage.csv").read_bytes()})
    print(json.dumps({
        "machine": {"platform": platform.platform(), "processor": platform.processor(), "python": sys.version.split()[0]},
        "preset": args.preset, "settings": args.set, "particles": reference["specimen"]["particles"], "bonds": reference["bonds"],
        "uninterrupted": {key: reference[key] for key in KEYS},
        "checkpoints": {"count": saved["checkpoints"], "write_seconds": saved["checkpoint_seconds"],
                        "run_seconds": saved["run_seconds"],
                        "share_of_run_time": saved["checkpoint_seconds"] / saved["run_seconds"],
                        "process_wall_seconds_auto": wall_auto, "process_wall_seconds_end_only": wall_end_only},
        "interruptions": results}, indent=1))


if __name__ == "__main__":
    main()
