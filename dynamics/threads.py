"""Serial and threaded compilations of one numba kernel (drivers pick one by problem size)."""
from __future__ import annotations

import types

from numba import njit


def serial_and_parallel(function, **options):
    """Two compilations of one kernel: serial (``prange`` runs as ``range``) and threaded.

    ``options`` go to both ``njit`` calls. The serial copy gets its own qualified name so
    numba's on-disk caches do not collide.
    """
    serial = types.FunctionType(function.__code__, function.__globals__, function.__name__ + "_serial",
                                function.__defaults__, function.__closure__)
    serial.__qualname__ = function.__qualname__ + "_serial"
    return njit(cache=True, **options)(serial), njit(cache=True, parallel=True, **options)(function)
