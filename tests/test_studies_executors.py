"""Executors (issue 11 §2, §5): serial and Dask runs agree bit for bit, a worker killed mid-run
is replaced and its run resumed, a cluster started as separate processes is attached to."""
import json
import os
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from dynamics.scene import preset
from dynamics.studies.executors import DaskExecutor, SerialExecutor, make_executor, plan_workers, run_study
from dynamics.studies.runs import RunSpec, comparable, study_seeds

FAST = {"strain_rate_per_s": 10.0, "time_step_s": 2e-7, "stop_stress_fraction": 0.9, "stop_strain_factor": 1.3}
ROOT = Path(__file__).resolve().parents[1]


def specs(root_seed, count):
    return [RunSpec("uniaxial", preset("tiny", seed=s["seed"], **FAST), seed_record=s)
            for s in study_seeds(root_seed, count)]


def test_worker_plan_never_oversubscribes():
    assert plan_workers(cores=8) == (8, 1)
    assert plan_workers(workers=2, cores=8) == (2, 4)
    assert plan_workers(threads_per_worker=3, cores=8) == (2, 3)
    for workers in range(1, 9):
        w, t = plan_workers(workers=workers, cores=8)
        assert w * t <= 8
    with pytest.raises(ValueError, match="--workers"):
        plan_workers(workers=0, cores=2)
    with pytest.raises(ValueError, match="--serial and --scheduler"):
        make_executor("serial", address="tcp://127.0.0.1:1")


def _kill_first_worker_mid_run(runs_dir: Path, killed: list, stop: threading.Event):
    """SIGKILL the worker process of the first run seen past ≈ 800 of its ≈ 2,000 steps."""
    while not stop.is_set():
        for partial in runs_dir.glob("*.partial"):
            series = partial / "series.csv"
            if series.is_file() and (partial / "checkpoint.npz").is_file():
                if len(series.read_text().splitlines()) > 160:      # one row per 5 steps
                    pid = json.loads((partial / "params.json").read_text())["started_by_pid"]
                    os.kill(pid, signal.SIGKILL)
                    killed.append((partial.name, pid))
                    return
        time.sleep(0.05)


def test_cluster_equals_serial_and_survives_a_killed_worker(tmp_path):
    study = specs(11, 2)
    serial = run_study(study, tmp_path / "serial", SerialExecutor(), progress=False)
    assert [r["status"] for r in serial] == ["finished", "finished"]
    runs_dir = tmp_path / "cluster"
    runs_dir.mkdir()
    killed, stop = [], threading.Event()
    killer = threading.Thread(target=_kill_first_worker_mid_run, args=(runs_dir, killed, stop), daemon=True)
    with DaskExecutor(workers=2, cores=2) as executor:
        assert executor.threads == 1
        pids = set(executor.client.run(os.getpid).values())
        assert len(pids) == 2 and os.getpid() not in pids          # two worker processes, not this one
        killer.start()
        on_cluster = run_study(study, runs_dir, executor, progress=False)
    stop.set()
    killer.join(5)
    assert len(killed) == 1, "no worker was killed mid-run: the test did not test retries"
    assert [r["status"] for r in on_cluster] == ["finished", "finished"]
    assert sorted(r["how"] for r in on_cluster) == ["new", "resumed"]
    for a, b in zip(serial, on_cluster):
        differ = sorted(k for k in comparable(a["summary"]) if comparable(a["summary"])[k] != comparable(b["summary"]).get(k))
        assert not differ, (b["how"], killed, differ)
        assert (Path(a["folder"]) / "series.csv").read_bytes() == (Path(b["folder"]) / "series.csv").read_bytes()
    assert not list(runs_dir.glob("*.partial"))


def _free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_sweep_attaches_to_a_scheduler_started_separately(tmp_path):
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    bin_dir = Path(sys.executable).parent
    logs = open(tmp_path / "cluster.log", "w")
    scheduler = subprocess.Popen([str(bin_dir / "dask"), "scheduler", "--host", "127.0.0.1", "--port", str(port),
                                  "--no-dashboard"], stdout=logs, stderr=logs, cwd=tmp_path)
    worker = None
    try:
        worker = subprocess.Popen([str(bin_dir / "dask"), "worker", address, "--nworkers", "1", "--nthreads", "1",
                                   "--no-dashboard", "--host", "127.0.0.1", "--no-nanny"],
                                  stdout=logs, stderr=logs, cwd=tmp_path)
        out = tmp_path / "study"
        command = [str(bin_dir / "bondframe"), "sweep", "--preset", "tiny", *sum((["--set", f"{k}={v}"] for k, v in FAST.items()), []),
                   "--vary", "bond_tensile_strength_pa=60e6", "--seeds", "1", "--scheduler", address,
                   "--out", str(out), "--no-plots", "--no-progress"]
        done = subprocess.run(command, capture_output=True, text=True, timeout=120, cwd=tmp_path)
        assert done.returncode == 0, done.stdout + done.stderr
        assert f"dask cluster at {address} (1 worker(s) now)" in done.stdout
        folders = sorted((out / "runs").glob("uniaxial-*"))
        assert len(folders) == 1 and not list((out / "runs").glob("*.partial"))
        pids = {json.loads((f / "params.json").read_text())["started_by_pid"] for f in folders}
        assert pids == {worker.pid}                                # made in the separate worker process
        rows = (out / "results.csv").read_text().splitlines()
        assert len(rows) == 2 and all(",finished," in row for row in rows[1:])
    finally:
        for process in (worker, scheduler):
            if process is not None:
                process.terminate()
        for process in (worker, scheduler):
            if process is not None:
                try:
                    process.wait(20)
                except subprocess.TimeoutExpired:
                    process.kill()
                    process.wait(5)
        logs.close()
