"""Input checks shared by both branches: one value per item, finite, positive where required."""
from __future__ import annotations

import numpy as np


def one_value_per_item(name, value, count, item="bond", positive=True):
    """A scalar or (count,) array → (count,) float array (a copy).

    Raises ValueError naming the first offending ``item`` when a value is not finite (or not > 0
    when ``positive``), or when the shape is neither scalar nor (count,).
    """
    array = np.asarray(value, float)
    if array.ndim == 0:
        array = np.full(count, float(array))
    if array.shape != (count,):
        raise ValueError(f"{name} must be a scalar or have one value per {item} ({count},), got shape {array.shape}")
    bad = np.flatnonzero(~np.isfinite(array) | ((array <= 0) if positive else False))
    if bad.size:
        rule = "finite and > 0" if positive else "finite"
        raise ValueError(f"{name} of {item} {bad[0]} is {array[bad[0]]!r}: it must be {rule}")
    return array.copy()
