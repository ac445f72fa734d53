"""Eurocode 2 curve and the SPEC 4.3 measurements against hand values and synthetic records."""
import numpy as np
import pytest

from dynamics import eurocode
from dynamics.measurements import (axial_strain, bulk_properties, choose_radial_pairs, damage_per_particle,
                                   mean_pair_distance, platen_stress)


def test_eurocode_ultimate_strain_is_table_3_1():
    """ε_cu1 of EN 1992-1-1 Table 3.1 (‰, one decimal) for f_ck = 12 … 90 MPa at f_cm = f_ck + 8, continuous at
    f_ck = 50 MPa and 2.8 ‰ beyond f_cm = 98 MPa."""
    table = {12: 3.5, 30: 3.5, 45: 3.5, 50: 3.5, 55: 3.2, 60: 3.0, 70: 2.8, 80: 2.8, 90: 2.8}
    for f_ck, value in table.items():
        assert round(1e3 * float(eurocode.ultimate_strain(f_ck + 8.0)), 1) == value, f_ck
    assert float(eurocode.ultimate_strain(57.999)) == 3.5e-3
    assert float(eurocode.ultimate_strain(58.0)) == pytest.approx(3.5e-3, abs=1.2e-5)   # 3.49 ‰: the branches meet
    assert float(eurocode.ultimate_strain(120.0)) == 2.8e-3
    np.testing.assert_array_equal(eurocode.ultimate_strain(np.array([38.0, 98.0])), [3.5e-3, 2.8e-3])


def test_eurocode_values_for_c30_37():
    # EN 1992-1-1 table 3.1: f_cm = 38 MPa → E_cm = 33 GPa, ε_c1 = 2.2 ‰ (rounded in the table)
    assert eurocode.secant_modulus_gpa(38.0) == pytest.approx(32.84, abs=0.01)
    assert eurocode.strain_at_peak(38.0) == pytest.approx(0.0007 * 38**0.31)
    assert eurocode.strain_at_peak(38.0) == pytest.approx(0.0022, abs=0.00005)
    assert eurocode.strain_at_peak(500.0) == 0.0028
    assert eurocode.secant_modulus_gpa(38.0, exponent=1 / 3) == pytest.approx(22 * 3.8 ** (1 / 3))
    assert eurocode.aci_modulus_gpa(25.0) == pytest.approx(23.5)


def test_eurocode_curve_peaks_at_f_cm_and_strain_c1():
    f = 40.0
    eps = np.linspace(0, 0.0035, 3501)
    sigma = eurocode.stress_strain_curve(eps, f)
    assert sigma.max() == pytest.approx(f, rel=1e-6)
    assert eps[np.argmax(sigma)] == pytest.approx(eurocode.strain_at_peak(f), abs=2e-6)
    # initial tangent = 1.05 E_cm
    slope = (sigma[1] - sigma[0]) / (eps[1] - eps[0])
    assert slope == pytest.approx(1.05 * eurocode.secant_modulus_gpa(f) * 1e3, rel=2e-3)
    with pytest.raises(ValueError, match="f_cm must be > 0"):
        eurocode.secant_modulus_gpa(-1.0)


def test_bulk_properties_of_a_synthetic_linear_then_softening_record():
    E, nu, f_c = 30e9, 0.18, 40e6
    eps_peak = f_c / E
    eps = np.sort(np.append(np.linspace(0, 0.004, 401), eps_peak))
    sigma = np.where(eps <= eps_peak, E * eps, f_c - 20e9 * (eps - eps_peak))
    radial = nu * eps
    props = bulk_properties(eps, sigma, radial)
    assert props.compressive_strength_pa == pytest.approx(f_c, rel=1e-12)
    assert props.strain_at_peak == pytest.approx(eps_peak, rel=1e-12)
    assert props.secant_modulus_pa == pytest.approx(E, rel=1e-10)
    assert props.poisson_ratio == pytest.approx(nu, rel=1e-10)
    with pytest.raises(ValueError, match="never becomes positive"):
        bulk_properties(eps, -np.abs(sigma))


def test_stress_strain_and_radial_helpers():
    from dynamics.labtests.rigs import loaded_area
    from dynamics.scene import SceneParameters

    area = loaded_area(SceneParameters(diameter_m=0.1))                  # the section the platen rig uses
    assert area == pytest.approx(np.pi * 0.01 / 4)
    assert platen_stress(1e5, 1e5, area) == pytest.approx(1e5 / (np.pi * 0.01 / 4))
    assert platen_stress(1e5, 0.0, area) == pytest.approx(0.5e5 / (np.pi * 0.01 / 4))
    assert axial_strain(0.2, 0.199, 0.0, 0.0005, 0.0005) == pytest.approx(0.0)
    rng = np.random.default_rng(0)
    angles = rng.uniform(0, 2 * np.pi, 8000)
    z = rng.uniform(0, 0.2, 8000)
    positions = np.column_stack([0.05 * np.cos(angles), 0.05 * np.sin(angles), z])
    pairs = choose_radial_pairs(positions, np.full(8000, 0.002), (0, 0, 0))
    assert pairs.shape == (4, 2)
    assert mean_pair_distance(positions, pairs) == pytest.approx(0.1, rel=1e-2)


def test_damage_per_particle():
    bonds = np.array([[0, 1], [1, 2], [0, 2]])
    damage = damage_per_particle(bonds, np.array([True, False, True]), 4)
    assert np.allclose(damage[:3], [0.0, 0.5, 0.5]) and np.isnan(damage[3])
