"""Element properties of SPEC 7 as property-based tests over random geometry and orientation."""
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import bondframe as bf
from bondframe.element import bond_frames, rotate_to_global, to_global, to_local

unit_vectors = st.tuples(*(st.floats(-1, 1) for _ in range(3))).filter(lambda v: np.linalg.norm(v) > 0.1)
slenderness = st.floats(0.5, 1e4)  # L / r
poisson = st.floats(-0.9, 0.49)


def rigid_body_modes(start, end):
    """The six rigid-body motions of a bond (global 12-vectors): 3 translations, 3 small rotations about A."""
    modes = []
    for axis in range(3):
        t = np.zeros(12)
        t[axis] = t[6 + axis] = 1.0
        modes.append(t)
    for axis in range(3):
        e = np.zeros(3)
        e[axis] = 1.0
        r = np.zeros(12)
        r[3:6] = r[9:12] = e
        r[6:9] = np.cross(e, np.asarray(end) - np.asarray(start))
        modes.append(r)
    return np.array(modes)


def global_matrix(direction, length, radius, nu, shear_factor=10 / 9):
    direction = np.asarray(direction) / np.linalg.norm(direction)
    start, end = np.zeros(3), length * direction
    K = bf.circular_bond_stiffness(length, radius, 30e9, nu, shear_factor)
    return rotate_to_global(K, bond_frames(start, end))[0], start, end


@settings(max_examples=60, deadline=None)
@given(unit_vectors, slenderness, poisson)
def test_symmetric_psd_with_exactly_six_zero_eigenvalues(direction, ratio, nu):
    radius = 0.01
    K, start, end = global_matrix(direction, ratio * radius, radius, nu)
    assert np.allclose(K, K.T, rtol=0, atol=1e-12 * np.abs(K).max())
    # scale rotations to the length so translations and rotations are commensurate
    length = ratio * radius
    D = np.diag(np.r_[np.ones(3), np.full(3, 1 / length), np.ones(3), np.full(3, 1 / length)])
    values = np.linalg.eigvalsh(D @ K @ D)
    assert values.min() > -1e-9 * values.max()
    positive = values > 1e-11 * values.max()
    assert np.count_nonzero(~positive) == 6


@settings(max_examples=60, deadline=None)
@given(unit_vectors, slenderness, poisson)
def test_rigid_body_modes_give_zero_force(direction, ratio, nu):
    radius = 0.01
    K, start, end = global_matrix(direction, ratio * radius, radius, nu)
    for mode in rigid_body_modes(start, end):
        force = K @ mode
        assert np.abs(force).max() <= 1e-9 * np.abs(K).max() * np.abs(mode).max()


@settings(max_examples=40, deadline=None)
@given(unit_vectors, unit_vectors)
def test_orientation_independence_of_local_response(direction_a, direction_b):
    """The same local deformation gives the same local forces whatever the bond's direction."""
    rng = np.random.default_rng(0)
    local_u = rng.normal(size=12)
    forces = []
    for direction in (direction_a, direction_b):
        K, start, end = global_matrix(direction, 0.05, 0.01, 0.3)
        gamma = bond_frames(start, end)
        global_u = to_global(local_u[None], gamma)
        forces.append(to_local((K @ global_u[0])[None], gamma)[0])
    assert np.allclose(forces[0], forces[1], rtol=1e-10, atol=1e-10 * np.abs(forces[0]).max())


@settings(max_examples=40, deadline=None)
@given(unit_vectors)
def test_frames_are_right_handed_orthonormal_with_x_along_bond(direction):
    direction = np.asarray(direction) / np.linalg.norm(direction)
    gamma = bond_frames(np.zeros(3), 2.0 * direction)[0]
    assert np.allclose(gamma @ gamma.T, np.eye(3), atol=1e-14)
    assert np.isclose(np.linalg.det(gamma), 1.0)
    assert np.allclose(gamma[0], direction)


def test_a_nearly_vertical_bond_gets_an_orthonormal_frame():
    """x̂ = (0, 2e-14, 1)/|…| falls in the collinear branch; ŷ must still be ⟂ x̂ to round-off
    (it was Ŷ itself, 2e-14 off; found by hypothesis)."""
    direction = np.array([0.0, 1e-14, 0.5])
    gamma = bond_frames(np.zeros(3), direction)[0]
    assert np.abs(gamma @ gamma.T - np.eye(3)).max() < 1e-15
    assert np.allclose(gamma[0], direction / np.linalg.norm(direction), atol=1e-16)


def test_vertical_bonds_use_the_collinear_branch():
    for sign in (1.0, -1.0):
        gamma = bond_frames(np.zeros(3), [0, 0, sign])[0]
        assert np.allclose(gamma[1], [0, 1, 0])
        assert np.isclose(np.linalg.det(gamma), 1.0)


def test_zero_shear_factor_is_euler_bernoulli_and_small_phi_converges():
    L, r, E, nu = 2.0, 0.01, 200e9, 0.3
    I = np.pi * r**4 / 4
    K = bf.circular_bond_stiffness(L, r, E, nu, 0.0)[0]
    euler = {(1, 1): 12 * E * I / L**3, (1, 5): 6 * E * I / L**2, (5, 5): 4 * E * I / L, (5, 11): 2 * E * I / L}
    for (i, j), value in euler.items():
        assert K[i, j] == pytest.approx(value, rel=1e-14)
    # Φ → 0 as the bond gets slender: Timoshenko → Euler–Bernoulli with error O(Φ)
    errors = []
    for length in (0.1, 1.0, 10.0):
        timoshenko = bf.circular_bond_stiffness(length, r, E, nu)[0]
        bernoulli = bf.circular_bond_stiffness(length, r, E, nu, 0.0)[0]
        errors.append(abs(timoshenko[1, 1] / bernoulli[1, 1] - 1))
    assert errors[0] > errors[1] > errors[2]
    assert errors[2] == pytest.approx(20 * r**2 * (1 + nu) / (3 * 10.0**2), rel=1e-3)


def test_spec_entries_and_shear_parameter():
    """SPEC S1: Φ = 0.5625 for L = 0.02, r = 0.005, ν = 0.35; (4+Φ) and (2−Φ) rotation terms."""
    L, r, E, nu = 0.02, 0.005, 70.2e9, 0.35
    A, I, J = bf.circular_section(r)
    G = bf.shear_modulus(E, nu)
    phi = 20 * r**2 * (1 + nu) / (3 * L**2)
    assert phi == pytest.approx(0.5625, rel=1e-12)
    K = bf.circular_bond_stiffness(L, r, E, nu)[0]
    c = E * I / (1 + phi)
    assert K[0, 0] == pytest.approx(E * A / L) and K[0, 6] == pytest.approx(-E * A / L)
    assert K[3, 3] == pytest.approx(G * J / L) and K[3, 9] == pytest.approx(-G * J / L)
    assert K[5, 5] == pytest.approx((4 + phi) * c / L) and K[5, 11] == pytest.approx((2 - phi) * c / L)
    assert K[4, 4] == pytest.approx((4 + phi) * c / L) and K[4, 10] == pytest.approx((2 - phi) * c / L)
    assert K[1, 5] == pytest.approx(6 * c / L**2) and K[2, 4] == pytest.approx(-6 * c / L**2)
    assert K[4, 8] == pytest.approx(6 * c / L**2) and K[5, 7] == pytest.approx(-6 * c / L**2)


def test_hutchinson_factor_values():
    assert bf.hutchinson_shear_factor(0.0) == pytest.approx(7 / 6)
    assert bf.hutchinson_shear_factor(0.5) == pytest.approx((7 + 6 + 1) / (6 + 6 + 1.5))
    with pytest.raises(ValueError, match="unknown shear_factor"):
        bf.Frame([[0, 0, 0], [1, 0, 0]], [[0, 1]], 0.1, 1e9, 0.3, shear_factor="timoshenko-ish")


def test_bond_stresses_of_pure_tension_bending_and_torsion():
    r = 0.01
    A, I, J = bf.circular_section(r)
    forces = np.zeros((3, 12))
    forces[0, 0], forces[0, 6] = -1e3, 1e3            # tension 1 kN
    forces[1, 5], forces[1, 11] = -50.0, 50.0         # uniform bending 50 N m
    forces[2, 3], forces[2, 9] = -20.0, 20.0          # torsion 20 N m
    s = bf.bond_stresses(forces, r)
    assert s.tensile[0] == pytest.approx(1e3 / A) and s.compressive[0] == pytest.approx(-1e3 / A)
    assert s.tensile[1] == pytest.approx(50 * r / I) and s.compressive[1] == pytest.approx(50 * r / I)
    assert s.shear[2] == pytest.approx(20 * r / (2 * I)) and s.shear[0] == 0
