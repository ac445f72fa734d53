"""Eurocode 2 (EN 1992-1-1, 3.1.5) and ACI 318 concrete properties (SPEC 4.4).

f_cm in MPa, moduli in GPa where the codes state them so; functions say which.
"""
from __future__ import annotations

import numpy as np


def secant_modulus_gpa(f_cm_mpa, exponent=0.3):
    """E_cm = 22 (f_cm/10)^0.3 [GPa]. ``exponent=1/3`` reproduces the source's cube root (SPEC 9)."""
    f = np.asarray(f_cm_mpa, float)
    if np.any(f <= 0):
        raise ValueError(f"f_cm must be > 0 MPa, got {f_cm_mpa!r}")
    return 22.0 * (f / 10.0) ** exponent


def strain_at_peak(f_cm_mpa):
    """ε_c1 = 0.0007 f_cm^0.31 ≤ 0.0028 (f_cm in MPa)."""
    return np.minimum(0.0007 * np.asarray(f_cm_mpa, float) ** 0.31, 0.0028)


def ultimate_strain(f_cm_mpa):
    """ε_cu1, where the curve of ``stress_strain_curve`` ends (EN 1992-1-1 Table 3.1): 3.5 ‰ for
    f_ck = f_cm − 8 MPa < 50 MPa, else 2.8 ‰ + 27 ‰ ((98 − f_cm)/100)⁴ (2.8 ‰ from f_cm = 98 MPa on)."""
    f = np.asarray(f_cm_mpa, float)
    high = 2.8e-3 + 27e-3 * (np.maximum(98.0 - f, 0.0) / 100.0) ** 4
    return np.where(f - 8.0 < 50.0, 3.5e-3, high)


def stress_strain_curve(strain, f_cm_mpa, exponent=0.3):
    """σ/f_cm = (kη − η²)/(1 + (k−2)η), η = ε/ε_c1, k = 1.05 E_cm ε_c1/f_cm → σ [MPa].

    Valid for 0 ≤ ε ≤ ε_cu1; beyond the point where σ returns to zero the curve is cut at 0.
    """
    f = float(f_cm_mpa)
    eps_c1 = strain_at_peak(f)
    k = 1.05 * secant_modulus_gpa(f, exponent) * 1e3 * eps_c1 / f
    eta = np.asarray(strain, float) / eps_c1
    sigma = f * (k * eta - eta**2) / (1.0 + (k - 2.0) * eta)
    return np.clip(sigma, 0.0, None)


def mean_tensile_strength_mpa(f_ck_mpa):
    """f_ctm [MPa] (EN 1992-1-1 Table 3.1): 0.30 f_ck^(2/3) up to C50/60, 2.12 ln(1 + f_cm/10) above,
    with f_cm = f_ck + 8 MPa (f_ck in MPa, > 0)."""
    f_ck = np.asarray(f_ck_mpa, float)
    if np.any(f_ck <= 0):
        raise ValueError(f"f_ck must be > 0 MPa, got {f_ck_mpa!r}")
    return np.where(f_ck <= 50.0, 0.30 * f_ck ** (2.0 / 3.0), 2.12 * np.log(1.0 + (f_ck + 8.0) / 10.0))


#: f_ct = SPLITTING_TO_AXIAL f_ct,sp: the axial tensile strength from a splitting test (EN 1992-1-1 3.1.2(8)).
SPLITTING_TO_AXIAL = 0.9


def aci_modulus_gpa(f_c_mpa):
    """ACI 318: E_c = 4.7 √f_c′ [GPa] (f_c′ in MPa)."""
    return 4.7 * np.sqrt(np.asarray(f_c_mpa, float))


#: Accepted ranges for normal concrete (SPEC 8), used to annotate results.
NORMAL_CONCRETE_RANGES = {
    "compressive_strength_mpa": (10.0, 70.0),
    "secant_modulus_gpa": (14.0, 42.0),
    "poisson_ratio": (0.15, 0.20),
    "strain_at_peak": (0.002, 0.003),
}
