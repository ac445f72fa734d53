"""Ctrl-C of a study on a local Dask cluster (issue 11 §2): a real ``bondframe sweep`` with two worker
processes is interrupted the way a terminal does it once some runs have finished and others are
under way. It must stop promptly with one clear message and status 130, leave every finished
run complete on disk, leave no worker process behind, and the same command must then make only
the missing runs and write the results.csv of an uninterrupted study."""
import csv
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import psutil

from dynamics.output import run_status

#: The tiny cylinder of the other study tests (≈ 300 particles, ≈ 2,000 steps, ≈ 0.7 s a run here).
FAST = {"strain_rate_per_s": 10.0, "time_step_s": 2e-7, "stop_stress_fraction": 0.9, "stop_strain_factor": 1.3}
#: 4 points × 2 seeds = 8 runs on 2 workers: ≈ 4 rounds, so a moment with some finished and some
#: under way is seen with time to spare.
RUNS = 8
BONDFRAME = Path(sys.executable).parent / "bondframe"


def sweep_command(out, serial=False):
    """The study on a local cluster of two workers, or (``serial``) one run after another in the command's
    process (the cluster's results equal those: test_studies_executors)."""
    return [str(BONDFRAME), "sweep", "--preset", "tiny", *sum((["--set", f"{k}={v}"] for k, v in FAST.items()), []),
            "--vary", "bond_tensile_strength_pa=40e6,80e6,100e6", "--seeds", "2",
            *(["--serial"] if serial else ["--workers", "2"]), "--out", str(out), "--no-plots", "--no-progress"]


def _default_sigint():
    """In the child before exec: SIGINT back to its default. A test run started in the background
    of a non-interactive shell (``nohup … &``) inherits SIGINT ignored, and a command that starts
    with SIGINT ignored keeps ignoring it (as it should): the Ctrl-C under test would never arrive."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def start(out, stdout=subprocess.PIPE, stderr=subprocess.PIPE, serial=False):
    """The sweep as the leader of a process group of its own (its pgid is its pid), so that the
    test can signal the group, and kill all of it if it hangs, without reaching pytest; with
    SIGINT at its default, as in a terminal's foreground job."""
    return subprocess.Popen(sweep_command(out, serial), stdout=stdout, stderr=stderr, text=True, cwd=out.parent,
                            start_new_session=True, preexec_fn=_default_sigint,
                            env={**os.environ, "PYTHONFAULTHANDLER": "1"})


def stop_group(process):
    """A command still running: its threads' stacks to its stderr (faulthandler), then the whole group killed."""
    if process.poll() is None:
        process.send_signal(signal.SIGABRT)
        time.sleep(1)
        try:
            os.killpg(process.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        process.wait(10)


def run_to_the_end(out, timeout=90, serial=False):
    process = start(out, serial=serial)
    try:
        stdout, stderr = process.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        stop_group(process)
        stdout, stderr = process.communicate()
        raise AssertionError(f"bondframe sweep still running after {timeout} s:\n{stdout}\n{stderr}") from None
    assert process.returncode == 0, stdout + stderr
    return stdout


def finished_folders(runs_dir):
    return {p.name: p for p in runs_dir.glob("uniaxial-*") if p.is_dir() and not p.name.endswith(".partial")} \
        if runs_dir.is_dir() else {}


def partial_folders(runs_dir):
    return sorted(runs_dir.glob("*.partial")) if runs_dir.is_dir() else []


def results(path):
    with open(path, newline="") as handle:
        return list(csv.DictReader(handle))


def run_counts(stdout):
    """(new, resumed, reused) from the command's ``runs: N new, M resumed, K reused; F failed`` line."""
    line = next(line for line in stdout.splitlines() if line.startswith("runs: "))
    words = line.replace(",", " ").replace(";", " ").split()
    return int(words[1]), int(words[3]), int(words[5])


def group_members(pgid):
    alive = []
    for process in psutil.process_iter(["pid"]):
        try:
            if os.getpgid(process.pid) == pgid:
                alive.append(process)
        except (ProcessLookupError, PermissionError):
            pass
    return alive


def test_ctrl_c_of_a_cluster_study_keeps_finished_runs_and_restarts_with_the_missing_ones(tmp_path):
    started = time.perf_counter()
    # -- the uninterrupted study: the results.csv to reach after the interruption (serial: no cluster
    # to start, one core left to the rest of the test run)
    assert run_counts(run_to_the_end(tmp_path / "reference", serial=True)) == (RUNS, 0, 0)
    reference_seconds = time.perf_counter() - started

    # -- the same study, interrupted
    out = tmp_path / "study"
    runs_dir = out / "runs"
    log_out, log_err = open(tmp_path / "stdout.txt", "w+"), open(tmp_path / "stderr.txt", "w+")
    # A terminal's Ctrl-C sends SIGINT to the whole foreground process group: the command and the
    # LocalCluster's worker processes (multiprocessing children, in the same group) all get it.
    # Signalling only the command would test an easier case than the user's (the workers would
    # never see the signal), so the command is started as the leader of a group of its own
    # (start_new_session: its pgid is its pid, and killpg cannot reach pytest) and the group is
    # signalled, as the terminal would.
    process = start(out, log_out, log_err)
    try:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and process.poll() is None:
            finished = finished_folders(runs_dir)
            under_way = [p for p in partial_folders(runs_dir) if (p / "checkpoint.npz").is_file()]
            if finished and under_way:
                break
            time.sleep(0.02)
        assert process.poll() is None, "the study ended before one run had finished and another was under way"
        assert finished and len(finished) < RUNS, finished
        workers = [child for child in psutil.Process(process.pid).children(recursive=True)
                   if "spawn_main" in " ".join(child.cmdline())]
        assert len(workers) == 2 and all(os.getpgid(w.pid) == process.pid for w in workers)
        before = {name: (folder / "summary.json").read_bytes() for name, folder in finished.items()}
        descendants = psutil.Process(process.pid).children(recursive=True)
        signalled = time.perf_counter()
        os.killpg(process.pid, signal.SIGINT)
        code = process.wait(60)
        stop_seconds = time.perf_counter() - signalled
    finally:
        stop_group(process)
    log_out.seek(0), log_err.seek(0)
    stdout, stderr = log_out.read(), log_err.read()
    log_out.close(), log_err.close()

    # a prompt stop with one clear message and the shell's status for SIGINT (dynamics.cli._interrupted)
    assert code == 130, stdout + stderr
    assert stop_seconds < 20, stop_seconds          # ≈ 1.5 s here: the in-flight runs get ≤ 4 s to end
    assert "interrupted: finished runs are in" in stderr and "the same command continues the study" in stderr
    assert "Traceback" not in stderr and "KeyboardInterrupt" not in stderr, stderr   # no worker's dying words
    # no process of the study is left: neither a worker nor anything else of its process group
    _, alive = psutil.wait_procs(descendants, timeout=10)
    assert not alive, alive
    assert not group_members(process.pid)

    # every run finished before the signal is still there, unchanged and complete
    after = finished_folders(runs_dir)
    assert set(before) <= set(after) and len(after) < RUNS, (sorted(before), sorted(after))
    for name, folder in after.items():
        summary = (folder / "summary.json").read_bytes()
        json.loads(summary)
        assert run_status(folder) == "finished"
        assert json.loads((folder / "params.json").read_text())["started_by_pid"] in {w.pid for w in workers}
        if name in before:
            assert summary == before[name]
    resumable = 0
    for partial in partial_folders(runs_dir):        # an unfinished run never looks finished
        assert run_status(partial) != "finished", partial
        resumable += run_status(partial) == "partial" and (partial / "checkpoint.npz").is_file()
    assert {row["run"] for row in results(out / "results.csv")} == set(after)   # results.csv lists them
    mtimes = {name: (folder / "summary.json").stat().st_mtime_ns for name, folder in after.items()}

    # -- the same command again: only the missing runs are made, and the results are the uninterrupted ones
    again = run_to_the_end(out)
    new, resumed, reused = run_counts(again)
    assert reused == len(after) and resumed == resumable and new == RUNS - len(after) - resumable, again
    assert len(finished_folders(runs_dir)) == RUNS and not partial_folders(runs_dir)
    assert {name: (folder / "summary.json").stat().st_mtime_ns for name, folder in after.items()} == mtimes
    expected, got = results(tmp_path / "reference" / "results.csv"), results(out / "results.csv")
    timing = {"run_seconds", "how"}                  # the machine's time and how the run came about
    assert [{k: v for k, v in row.items() if k not in timing} for row in got] == \
        [{k: v for k, v in row.items() if k not in timing} for row in expected]   # exact: repr of every float
    print(f"reference study {reference_seconds:.1f} s; interrupted with {len(before)} of {RUNS} runs finished, "
          f"stopped {stop_seconds:.2f} s after SIGINT with {len(after)} finished and {resumable} resumable; "
          f"rerun: {new} new, {resumed} resumed, {reused} reused; total {time.perf_counter() - started:.1f} s")
