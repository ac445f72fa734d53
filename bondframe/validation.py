"""Input checks shared by both branches: one value per item, finite, positive where required."""
from __future__ import annotations

import numpy as np


def plain(value):
    """A number or array as plain Python numbers for messages: 0.1, [1.0, 2.0] — never np.float64(0.1)."""
    array = np.asarray(value)
    if array.dtype.kind in "biuf":
        return array.tolist()
    return value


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
        raise ValueError(f"{name} of {item} {bad[0]} is {plain(array[bad[0]])}: it must be {rule}")
    return array.copy()


def checked_ids(ids, count, item):
    """Ids, an id array or a boolean mask of length ``count`` → int64 ids.

    An id must be an integer (1.0 is accepted, 1.5 is not) in 0 … count−1; the first
    offending one is named.
    """
    array = np.atleast_1d(np.asarray(ids))
    if array.dtype == bool:
        if array.shape != (count,):
            raise ValueError(f"a boolean mask of {item}s must have one entry per {item} ({count},), "
                             f"got shape {array.shape}")
        return np.flatnonzero(array)
    if array.dtype == object or array.dtype.kind not in "iuf":
        raise ValueError(f"{item} ids must be integers, got {ids!r}")
    array = array.ravel()
    if array.dtype.kind == "f":
        bad = np.flatnonzero(~np.isfinite(array) | (np.mod(array, 1) != 0))
        if bad.size:
            raise ValueError(f"{item} id {plain(array[bad[0]])} is not an integer (ids are 0 … {count - 1})")
    array = array.astype(np.int64)
    bad = array[(array < 0) | (array >= count)]
    if bad.size:
        raise ValueError(f"{item} {bad[0]} does not exist (there are {count} {item}s, ids 0 … {count - 1})")
    return array


def per_item_vectors(name, value, ids, components, item="node", what=""):
    """A (components,) vector or one per id, (len(ids), components) → (len(ids), components) floats.

    ``what`` describes the components for the message, e.g. "(Fx, Fy, Fz) [N]". Raises
    ValueError naming ``name`` when the shape is wrong, or the first ``item`` whose entry
    is not finite.
    """
    ids = np.asarray(ids)
    count = ids.size
    try:
        array = np.asarray(value, float)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be {components} numbers {what}, got {value!r}") from None
    if array.shape == (components,):
        array = np.broadcast_to(array, (count, components))
    elif array.shape != (count, components):
        raise ValueError(f"{name} must have {components} components {what} (one vector, or one per {item}: "
                         f"shape ({count}, {components})), got shape {array.shape}")
    bad = np.flatnonzero(~np.isfinite(array).all(axis=1))
    if bad.size:
        raise ValueError(f"{name} on {item} {ids[bad[0]]} is {plain(array[bad[0]])}: it must be finite")
    return np.array(array)
