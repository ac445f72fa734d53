"""Test-session set-up: under pytest-xdist each worker process gets its share of the cores.

The default run has one worker per core (``-n auto`` in pyproject). A worker's numba kernels and
BLAS calls then use one thread each unless a test asks for more (``numba.set_num_threads``), so
two workers do not run four busy threads on two cores. Results do not depend on the threads in
use: the bond kernels' slice count, which fixes the order of their sums, stays
``NUMBA_NUM_THREADS``.

Before the workers start, the numba kernels are compiled into numba's cache once, their jobs
spread over the workers' cores (``dynamics.precompile``): otherwise every worker, and every
process a test starts (a study's Dask workers, a command run as a subprocess), compiles the same
kernels on a fresh installation — measured 420 s of CPU more than with a warm cache, against
about 75 s to compile them once.
"""
import os

import pytest


@pytest.hookimpl(tryfirst=True)
def pytest_sessionstart(session):
    """In the controller of a pytest-xdist run, before the workers start: the kernels compiled once."""
    config = session.config
    workers = getattr(config.option, "numprocesses", None) or 0
    if "PYTEST_XDIST_WORKER" in os.environ or not workers or config.option.collectonly:
        return
    import time

    from dynamics.precompile import compile_kernels

    reporter = config.pluginmanager.get_plugin("terminalreporter")
    say = reporter.write_line if reporter is not None else (lambda line: None)
    started = time.perf_counter()
    say("compiling the numba kernels into numba's cache (dynamics.precompile) ...")
    compile_kernels(processes=int(workers) if str(workers).isdigit() else os.cpu_count())
    say(f"... done in {time.perf_counter() - started:.0f} s")


def pytest_configure(config):
    if "PYTEST_XDIST_WORKER" not in os.environ:
        return
    import numba
    from threadpoolctl import threadpool_limits

    workers = int(os.environ.get("PYTEST_XDIST_WORKER_COUNT", "1"))
    share = max(1, (os.cpu_count() or 1) // workers)
    numba.set_num_threads(min(share, numba.config.NUMBA_NUM_THREADS))
    config._thread_limits = threadpool_limits(share)
