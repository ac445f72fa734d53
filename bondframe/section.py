"""Cross-section and material properties of a circular bond (SPEC 1).

Every function works on scalars or on arrays of any shape (one value per bond).
"""
from __future__ import annotations

import numpy as np

#: Default shear form factor of the source, f_s = 10/9 (SPEC 1).
SOURCE_SHEAR_FACTOR = 10.0 / 9.0


def shear_modulus(youngs_modulus, poisson_ratio):
    """G = E / (2 (1 + ν))  [Pa]."""
    return np.asarray(youngs_modulus, float) / (2.0 * (1.0 + np.asarray(poisson_ratio, float)))


def hutchinson_shear_factor(poisson_ratio):
    """f_s = 1/κ with Hutchinson's circular-section κ(ν) = (6+12ν+6ν²)/(7+12ν+4ν²)."""
    nu = np.asarray(poisson_ratio, float)
    kappa = (6.0 + 12.0 * nu + 6.0 * nu**2) / (7.0 + 12.0 * nu + 4.0 * nu**2)
    return 1.0 / kappa


def resolve_shear_factor(shear_factor, poisson_ratio):
    """Turn the user's choice into numbers f_s (one per bond).

    ``shear_factor`` is a number (10/9 is the default of SPEC 1, 0 gives
    Euler–Bernoulli), an array with one value per bond, or one of the names
    ``"source"`` (10/9), ``"hutchinson"`` (1/κ(ν)) and ``"euler-bernoulli"`` (0).
    """
    if isinstance(shear_factor, str):
        name = shear_factor.lower().replace("_", "-")
        if name == "source":
            return np.full(np.shape(poisson_ratio), SOURCE_SHEAR_FACTOR)
        if name == "hutchinson":
            return hutchinson_shear_factor(poisson_ratio)
        if name in ("euler-bernoulli", "euler", "eb"):
            return np.zeros(np.shape(poisson_ratio))
        raise ValueError(
            f"unknown shear_factor {shear_factor!r}: use a number, 'source' (10/9), "
            "'hutchinson' or 'euler-bernoulli'"
        )
    value = np.asarray(shear_factor, float)
    if np.any(~np.isfinite(value)) or np.any(value < 0):
        bad = np.flatnonzero(np.ravel(~np.isfinite(value) | (value < 0)))
        where = f" of bond {bad[0]}" if value.ndim else ""
        raise ValueError(f"shear_factor{where} is {np.ravel(value)[bad[0]].item()}: it must be finite and >= 0")
    return value


def circular_section(radius):
    """Area A = π r², second moment I = π r⁴/4, polar moment J = 2I of a circle [m², m⁴, m⁴]."""
    r = np.asarray(radius, float)
    area = np.pi * r**2
    second_moment = np.pi * r**4 / 4.0
    return area, second_moment, 2.0 * second_moment


def shear_parameter(youngs_modulus, second_moment, shear_factor, shear_modulus_, area, length):
    """Φ = 12 E I f_s / (G A L²) (dimensionless; SPEC 1)."""
    return (
        12.0
        * np.asarray(youngs_modulus, float)
        * np.asarray(second_moment, float)
        * np.asarray(shear_factor, float)
        / (np.asarray(shear_modulus_, float) * np.asarray(area, float) * np.asarray(length, float) ** 2)
    )
