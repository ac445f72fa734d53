"""Random bond strengths σ_T, σ_C, τ with one shared normal draw per bond (SPEC 1).

σ_C = S_C (1 + ζ_C N), σ_T = S_T (1 + ζ_T N), τ = S_S (1 + ζ_S N), N standard
normal, one draw per bond. Every value must lie in [0, 2 × mean]:
``method="resample"`` (default, the source's "truncated") redraws N until
|N| ≤ 1/max ζ; ``method="clip"`` clips each value into [0, 2 S].
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np


class BondStrengths(NamedTuple):
    """Strengths per bond [Pa], each (m,)."""

    tensile: np.ndarray
    compressive: np.ndarray
    shear: np.ndarray

    def as_columns(self) -> np.ndarray:
        """(m, 3) array in the order tensile, compressive, shear (``State.bond_strengths``)."""
        return np.stack([self.tensile, self.compressive, self.shear], axis=1)


def truncated_normal_draws(count, limit, rng):
    """``count`` standard normal draws with |N| ≤ ``limit``, by resampling the rejected ones."""
    draws = rng.standard_normal(count)
    if not np.isfinite(limit):
        return draws
    outside = np.flatnonzero(np.abs(draws) > limit)
    while outside.size:
        draws[outside] = rng.standard_normal(outside.size)
        outside = outside[np.abs(draws[outside]) > limit]
    return draws


def bond_strengths(count, mean_tensile, mean_compressive, mean_shear,
                   variation_tensile=0.0, variation_compressive=0.0, variation_shear=0.0,
                   seed=0, method="resample") -> BondStrengths:
    """Draw ``count`` bond strengths [Pa]: S (1 + ζ N), each in [0, 2 S] (SPEC 1).

    ``variation_*`` are the ζ (dimensionless, ≥ 0); ``seed`` makes the draw reproducible.
    """
    if not (np.ndim(count) == 0 and float(count) == int(count) and int(count) >= 0):
        raise ValueError(f"count must be a whole number of bonds >= 0, got {count!r}")
    means = np.array([mean_tensile, mean_compressive, mean_shear], float)
    zetas = np.array([variation_tensile, variation_compressive, variation_shear], float)
    for name, value in zip(("mean_tensile", "mean_compressive", "mean_shear"), means):
        if not value > 0:
            raise ValueError(f"{name} must be > 0 (use np.inf for an unbreakable criterion), got {value!r}")
    for name, value in zip(("variation_tensile", "variation_compressive", "variation_shear"), zetas):
        if not (np.isfinite(value) and value >= 0):
            raise ValueError(f"{name} must be finite and >= 0, got {value!r}")
    if method not in ("resample", "clip"):
        raise ValueError(f"unknown method {method!r}: use 'resample' or 'clip'")
    rng = np.random.default_rng(seed)
    if method == "resample":
        active = zetas > 0
        limit = 1.0 / zetas[active].max() if active.any() else np.inf
        draws = truncated_normal_draws(int(count), limit, rng)
        values = means[None, :] * (1.0 + zetas[None, :] * draws[:, None])
    else:
        draws = rng.standard_normal(int(count))
        values = np.clip(means[None, :] * (1.0 + zetas[None, :] * draws[:, None]), 0.0, 2.0 * means[None, :])
    values[:, ~np.isfinite(means)] = np.inf
    return BondStrengths(values[:, 0], values[:, 1], values[:, 2])
