"""Compile the numba kernels into numba's on-disk cache ahead of use, several processes at once.

numba compiles a kernel on its first call (about 75 s of CPU for all of them) and keeps the
machine code in its cache (``__pycache__`` beside the sources, or ``NUMBA_CACHE_DIR``). Processes
that start together on a fresh installation — a study's workers, a test run's workers — would
each compile the same kernels; ``compile_kernels`` compiles them once, its jobs spread over
``processes`` processes, so that every later process loads them from the cache::

    python -m dynamics.precompile            # one process per core

Each job runs a few steps of one kind of simulation (a bonded pair, or a test on its tiny
specimen), so that its kernels are the ones the real runs call.
"""
from __future__ import annotations

import argparse
import os
import sys
import tempfile
from concurrent.futures import ProcessPoolExecutor, as_completed
from multiprocessing import get_context

import numpy as np


def _bonded_pair(law_name, parallel, corotational=False):
    """A few steps of two bonded spheres under ``law_name``, serial or threaded bond kernels."""
    from .bonds import BondForces, attach_bonds
    from .engine import Engine
    from .laws import resolve
    from .scene import preset
    from .state import State
    from .total_deformation import CorotationalBondForces

    p = preset("tiny", bond_law=law_name)
    radius = 1e-3
    state = State.from_particles(np.array([[0.0, 0.0, 0.0], [2 * radius, 0.0, 0.0]]), np.full(2, radius),
                                 p.density_kg_m3, p.particle_youngs_modulus_pa, p.particle_poisson_ratio,
                                 velocities=np.array([[0.0, 0.0, 0.0], [0.1, 0.05, 0.02]]))
    law = resolve(law_name)
    attach_bonds(state, [[0, 1]], p.bond_youngs_modulus_pa, p.bond_poisson_ratio,
                 strengths=np.array([[p.bond_tensile_strength_pa, p.bond_compressive_strength_pa,
                                      p.bond_shear_strength_pa]]), softening=law.bond_parameters(p))
    forces = (CorotationalBondForces(state, parallel=parallel) if corotational
              else BondForces(state, parallel=parallel, law=law))
    Engine(state, [forces], 1e-8).run(3)


def _laboratory_test(test_name, preset_name, steps, **overrides):
    """``steps`` steps of laboratory test ``test_name`` on preset ``preset_name`` (serial kernels;
    enough steps for the samples its summary needs)."""
    from .labtests.registry import lab_test
    from .scene import build_specimen, preset

    specimen = build_specimen(preset(preset_name, **overrides))
    with tempfile.TemporaryDirectory() as out:
        lab_test(test_name).run(specimen, out, progress=False, parallel=False, max_steps=steps)


#: job name → the (function, arguments) it runs in turn, the longest job first. A threaded kernel
#: calls its serial chain, so each chain's serial and threaded variants are one job: two jobs
#: side by side never compile the same chain twice.
JOBS = {
    "packing and the brittle uniaxial test, brittle bond threaded": (
        (_laboratory_test, ("uniaxial", "tiny", 600)), (_bonded_pair, ("brittle", True))),
    "softening bond, serial and threaded": ((_bonded_pair, ("softening", False)), (_bonded_pair, ("softening", True))),
    "corotational bond, serial and threaded": (
        (_bonded_pair, ("brittle", False, True)), (_bonded_pair, ("brittle", True, True))),
}


def _run_job(name):
    for function, arguments in JOBS[name]:
        function(*arguments)
    return name


def compile_kernels(processes=None, jobs=None, progress=None) -> list:
    """Run ``jobs`` (names of ``JOBS``, default all) in ``processes`` spawned processes (default:
    one per core, at most one per job); returns the names in the order they finished.
    ``progress(name)`` is called as each job ends."""
    names = list(JOBS) if jobs is None else list(jobs)
    unknown = [name for name in names if name not in JOBS]
    if unknown:
        raise ValueError(f"unknown precompile job(s) {unknown}; known: {list(JOBS)}")
    if processes is not None and processes < 1:
        raise ValueError(f"processes must be ≥ 1; got {processes}")
    if not names:
        return []
    processes = min(len(names), processes or os.cpu_count() or 1)
    finished = []
    with ProcessPoolExecutor(processes, mp_context=get_context("spawn")) as pool:
        for job in as_completed([pool.submit(_run_job, name) for name in names]):
            finished.append(job.result())
            if progress is not None:
                progress(finished[-1])
    return finished


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m dynamics.precompile", description=__doc__.split("\n\n")[0])
    parser.add_argument("--processes", type=int, default=None, help="processes (default: one per core)")
    args = parser.parse_args(argv)
    compile_kernels(args.processes, progress=lambda name: print(f"compiled: {name}", flush=True))
    return 0


if __name__ == "__main__":
    sys.exit(main())
