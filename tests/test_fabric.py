"""Bond fabric (SPEC 3.6): bonds against a brute-force pair search, radii, type filter,
statistics and bad input."""
import numpy as np
import pytest

from dynamics.fabric import (bond_directions, bond_statistics, bonds_per_particle, create_bonds,
                             fabric_tensor, plot_rose_diagrams, rose_histogram)


def random_particles(n=500, seed=0):
    """Random spheres in a 40 mm box, radii uniform on [1.28, 3.02] mm (dense enough for many bonds)."""
    rng = np.random.default_rng(seed)
    return rng.random((n, 3)) * 0.04, rng.uniform(1.28e-3, 3.02e-3, n)


def brute_force_bonds(positions, radii, eta, type_id=None, allowed=None):
    """All pairs i < j with |P_j − P_i| ≤ η (r_i + r_j), from the full O(n²) distance matrix."""
    distance = np.linalg.norm(positions[:, None, :] - positions[None, :, :], axis=2)
    close = distance <= eta * (radii[:, None] + radii[None, :])
    i, j = np.nonzero(np.triu(close, k=1))  # row-major: sorted by i, then j
    if allowed is not None:
        keep = [tuple(sorted((type_id[a], type_id[b]))) in allowed for a, b in zip(i, j)]
        i, j = i[keep], j[keep]
    return np.column_stack([i, j]).astype(np.int64)


@pytest.mark.parametrize("eta", [1.0, 1.2, 1.4])
def test_bonds_equal_brute_force_pair_search(eta):
    positions, radii = random_particles()
    bonds, _ = create_bonds(positions, radii, contact_radius_multiplier=eta)
    expected = brute_force_bonds(positions, radii, eta)
    assert len(expected) > 500  # the case is not trivial
    assert bonds.dtype == np.int64
    np.testing.assert_array_equal(bonds, expected)  # brute force is i < j, sorted and unique


def test_bond_radii_are_lambda_times_smaller_particle_radius():
    positions, radii = random_particles(seed=1)
    bonds, bond_radii = create_bonds(positions, radii, 1.2, bond_radius_multiplier=0.7)
    for (i, j), radius in zip(bonds, bond_radii):
        assert radius == pytest.approx(0.7 * min(radii[i], radii[j]), rel=1e-15)


def test_type_filter_keeps_only_allowed_type_pairs():
    positions, radii = random_particles(seed=2)
    type_id = np.random.default_rng(3).integers(0, 3, len(radii))
    bonds, _ = create_bonds(positions, radii, 1.2, type_id=type_id, allowed_type_pairs=[(0, 0), (2, 0)])
    expected = brute_force_bonds(positions, radii, 1.2, type_id, {(0, 0), (0, 2)})
    assert len(expected) > 50
    np.testing.assert_array_equal(bonds, expected)
    # type ids alone filter nothing
    everything, _ = create_bonds(positions, radii, 1.2, type_id=type_id)
    np.testing.assert_array_equal(everything, brute_force_bonds(positions, radii, 1.2))


def test_two_touching_particles_and_the_eta_threshold():
    positions = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 0.0045]])
    radii = np.array([2e-3, 2.5e-3])  # exactly touching: distance = r_A + r_B
    np.testing.assert_array_equal(create_bonds(positions, radii, 1.0)[0], [[0, 1]])
    assert create_bonds(positions, radii, 0.999)[0].shape == (0, 2)


@pytest.mark.parametrize(
    "positions, radii, kwargs, message",
    [
        (np.zeros((3, 3)), np.array([1e-3, -1e-3, 1e-3]), {}, r"radii\[1\]"),
        (np.array([[0, 0, 0], [1, np.nan, 0]]), np.ones(2), {}, r"positions\[1\]"),
        (np.zeros((2, 2)), np.ones(2), {}, r"shape \(n, 3\)"),
        (np.zeros((2, 3)), np.ones(3), {}, r"radii must have shape"),
        (np.zeros((2, 3)), np.ones(2), {"contact_radius_multiplier": 0.0}, "contact_radius_multiplier"),
        (np.zeros((2, 3)), np.ones(2), {"bond_radius_multiplier": -1.0}, "bond_radius_multiplier"),
        (np.zeros((2, 3)), np.ones(2), {"allowed_type_pairs": [(0, 0)]}, "needs type_id"),
        (np.zeros((2, 3)), np.ones(2), {"type_id": np.zeros(2, int), "allowed_type_pairs": [(0, 1, 2)]},
         r"\(0, 1, 2\)"),
    ],
)
def test_bad_input_names_the_offending_item(positions, radii, kwargs, message):
    with pytest.raises(ValueError, match=message):
        create_bonds(positions, radii, **kwargs)


def test_fabric_tensor_closed_forms_and_rotation():
    axes = np.eye(3)
    np.testing.assert_allclose(fabric_tensor(np.repeat(axes, 4, axis=0)), np.eye(3) / 3, atol=1e-15)
    rng = np.random.default_rng(4)
    directions = rng.normal(size=(200, 3))
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    tensor = fabric_tensor(directions)
    assert np.trace(tensor) == pytest.approx(1.0, rel=1e-14)
    rotation, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    np.testing.assert_allclose(fabric_tensor(directions @ rotation.T), rotation @ tensor @ rotation.T,
                               atol=1e-14)
    # a large isotropic sample: eigenvalues 1/3 within a few standard errors (≈ 0.3/√m)
    many = rng.normal(size=(200_000, 3))
    many /= np.linalg.norm(many, axis=1, keepdims=True)
    np.testing.assert_allclose(np.linalg.eigvalsh(fabric_tensor(many)), 1 / 3, atol=5e-3)


def test_bond_statistics_are_consistent():
    positions, radii = random_particles(seed=5)
    bonds, _ = create_bonds(positions, radii, 1.2)
    stats = bond_statistics(positions, bonds)
    per_particle = np.zeros(len(radii), int)
    for i, j in bonds:
        per_particle[i] += 1
        per_particle[j] += 1
    np.testing.assert_array_equal(bonds_per_particle(bonds, len(radii)), per_particle)
    assert stats["bonds"] == len(bonds)
    assert stats["bonds_per_particle_mean"] == pytest.approx(2 * len(bonds) / len(radii))
    assert stats["bonds_per_particle_histogram"] == np.bincount(per_particle).tolist()
    assert sum(stats["fabric_eigenvalues"]) == pytest.approx(1.0)
    directions = bond_directions(positions, bonds)
    np.testing.assert_allclose(np.linalg.norm(directions, axis=1), 1.0, rtol=1e-14)


def test_rose_histogram_symmetry_and_closed_forms():
    directions = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, np.sqrt(0.5), np.sqrt(0.5)]])
    edges, weights = rose_histogram(directions, "XY", bins=8)
    # x bond: weight 1 at 0 and π; z bond: nothing; the yz bond: √½ at π/2 and 3π/2
    expected = np.zeros(8)
    expected[[0, 4]] = 1.0
    expected[[2, 6]] = np.sqrt(0.5)
    np.testing.assert_allclose(weights, expected, atol=1e-15)
    np.testing.assert_allclose(edges, np.linspace(0, 2 * np.pi, 9))
    rng = np.random.default_rng(6)
    random_directions = rng.normal(size=(1000, 3))
    random_directions /= np.linalg.norm(random_directions, axis=1, keepdims=True)
    for plane, (a, b) in {"XY": (0, 1), "XZ": (0, 2), "YZ": (1, 2)}.items():
        _, weights = rose_histogram(random_directions, plane, bins=36)
        np.testing.assert_allclose(weights[:18], weights[18:], rtol=1e-12)  # point symmetry
        assert weights.sum() == pytest.approx(2 * np.hypot(random_directions[:, a], random_directions[:, b]).sum())
    with pytest.raises(ValueError, match="'XW'"):
        rose_histogram(random_directions, "XW")


def test_plot_rose_diagrams_writes_png(tmp_path):
    positions, radii = random_particles(n=100, seed=7)
    bonds, _ = create_bonds(positions, radii, 1.4)
    path = plot_rose_diagrams(bond_directions(positions, bonds), tmp_path / "rose.png", title="test")
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
