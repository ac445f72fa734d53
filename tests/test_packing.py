"""Packing by collective rearrangement (SPEC 4.1) and the specimen presets (SPEC 4.2, 4.5):
brute-force overlap and containment checks, reproducibility, save/load and bad input."""
import importlib.util
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import quad

from dynamics.scene import REFERENCE_RADII, expected_particles, make_packing, mould, preset
from dynamics.packing import Box, Cylinder, Packing, UniformRadii, pack, wall_overlaps

RADII = REFERENCE_RADII
TARGET = 0.02


@pytest.fixture(scope="module")
def box_packing():
    return pack(Box((0.03, 0.025, 0.035)), RADII, seed=11)


@pytest.fixture(scope="module")
def disc_packing():
    """A cylinder lying along y (Brazilian-disc orientation)."""
    return pack(Cylinder(0.02, 0.015, axis="y"), RADII, seed=12)


@pytest.fixture(scope="module")
def small_packing():
    return make_packing(preset("small", seed=1))


def brute_force_pair_ratios(positions, radii):
    """δ_ij / min(r_i, r_j) of every pair i < j (0 when apart), from the full distance matrix."""
    distance = np.linalg.norm(positions[:, None, :] - positions[None, :, :], axis=2)
    overlap = radii[:, None] + radii[None, :] - distance
    ratio = np.maximum(overlap, 0.0) / np.minimum(radii[:, None], radii[None, :])
    return ratio[np.triu_indices(len(radii), k=1)]


@pytest.mark.parametrize("name", ["box_packing", "disc_packing"])
def test_largest_overlap_below_target_brute_force(name, request):
    packing = request.getfixturevalue(name)
    ratio = brute_force_pair_ratios(packing.positions, packing.radii)
    assert len(packing.radii) > 150
    assert ratio.max() <= TARGET * (1 + 1e-12)
    assert packing.stats["max_overlap_ratio"] == pytest.approx(ratio.max(), rel=1e-12)


def test_box_particles_inside_the_mould(box_packing):
    half = np.array([0.015, 0.0125])
    x, r = box_packing.positions, box_packing.radii
    lower = np.array([-half[0], -half[1], 0.0])
    upper = np.array([half[0], half[1], 0.035])
    # every sphere lies inside up to the allowed wall overlap (2 % of its radius)
    assert np.all(x - r[:, None] >= lower - TARGET * r[:, None])
    assert np.all(x + r[:, None] <= upper + TARGET * r[:, None])
    penetration = np.max(np.maximum(lower + r[:, None] - x, x + r[:, None] - upper), axis=1)
    np.testing.assert_allclose(wall_overlaps(box_packing.container, x, r), penetration, atol=1e-15)


def test_disc_particles_inside_the_mould(disc_packing):
    x, r = disc_packing.positions, disc_packing.radii
    radial = np.hypot(x[:, 0], x[:, 2])  # axis along y
    assert np.all(radial + r <= 0.02 + TARGET * r)
    assert np.all(x[:, 1] - r >= -TARGET * r)
    assert np.all(x[:, 1] + r <= 0.015 + TARGET * r)
    expected = np.maximum.reduce([radial + r - 0.02, r - x[:, 1], x[:, 1] + r - 0.015])
    np.testing.assert_allclose(wall_overlaps(disc_packing.container, x, r), expected, atol=1e-15)


def test_statistics_match_independent_computation(box_packing):
    r = box_packing.radii
    stats = box_packing.stats
    volume = 0.03 * 0.025 * 0.035
    assert stats["particles"] == len(r)
    assert stats["porosity"] == pytest.approx(1 - np.sum(4 / 3 * np.pi * r**3) / volume, rel=1e-12)
    assert stats["dispersion_factor"] == pytest.approx((r.max() - r.min()) / r.mean(), rel=1e-12)
    assert stats["inserted"] - stats["removed"] == len(r)
    assert sum(stats["fabric_eigenvalues"]) == pytest.approx(1.0, rel=1e-12)
    assert RADII.minimum <= r.min() and r.max() <= RADII.maximum


def test_small_cylinder_is_dense_and_keeps_the_radius_distribution(small_packing):
    stats = small_packing.stats
    # denser than random loose packing (porosity ≈ 0.40–0.45); the wall zone of this
    # narrow mould (D/d_av ≈ 12) costs ≈ 0.02 against the reference cylinder
    assert stats["porosity"] < 0.40
    assert stats["max_overlap_ratio"] <= TARGET and stats["max_wall_overlap_ratio"] <= TARGET
    # removal is neutral to size: the mean radius stays that of the distribution,
    # (a + b)/2 = 2.15 mm, within ≈ 5 standard errors (σ = (b − a)/√12 ≈ 0.5 mm, n ≈ 2,500)
    assert stats["radius_mean_m"] == pytest.approx(2.15e-3, abs=5e-5)
    # the contact fabric is nearly isotropic
    np.testing.assert_allclose(stats["fabric_eigenvalues"], 1 / 3, atol=0.03)


def test_same_seed_same_packing_other_seed_differs(box_packing):
    again = pack(Box((0.03, 0.025, 0.035)), RADII, seed=11)
    np.testing.assert_array_equal(again.positions, box_packing.positions)
    np.testing.assert_array_equal(again.radii, box_packing.radii)
    other = pack(Box((0.03, 0.025, 0.035)), RADII, seed=12)
    assert len(other.radii) != len(box_packing.radii) or not np.array_equal(other.radii, box_packing.radii)


def test_save_load_round_trip(tmp_path, disc_packing):
    path = tmp_path / "nested" / "disc.npz"
    disc_packing.save(path)
    loaded = Packing.load(path)
    np.testing.assert_array_equal(loaded.positions, disc_packing.positions)
    np.testing.assert_array_equal(loaded.radii, disc_packing.radii)
    assert loaded.container == disc_packing.container
    assert loaded.seed == disc_packing.seed
    assert loaded.stats == disc_packing.stats


def test_plain_rule_without_momentum_and_a_cylinder_along_x():
    """β = 0 (each sphere moves by ω times its summed overlap vectors) also reaches the target."""
    packing = pack(Cylinder(0.015, 0.03, axis="x"), RADII, seed=5, momentum=0.0)
    x, r = packing.positions, packing.radii
    assert brute_force_pair_ratios(x, r).max() <= TARGET * (1 + 1e-12)
    assert np.all(np.hypot(x[:, 1], x[:, 2]) + r <= 0.015 + TARGET * r)
    assert np.all((x[:, 0] - r >= -TARGET * r) & (x[:, 0] + r <= 0.03 + TARGET * r))


def test_packing_rejects_bad_arrays():
    with pytest.raises(ValueError, match=r"radii\[2\]"):
        Packing(np.zeros((3, 3)), np.array([1e-3, 1e-3, 0.0]), Box((0.1, 0.1, 0.1)))
    with pytest.raises(TypeError, match="Cylinder or a Box"):
        Packing(np.zeros((1, 3)), np.ones(1), container="mould")
    with pytest.raises(TypeError, match="seed"):
        pack(Box((0.02, 0.02, 0.02)), RADII, seed=1.5)


def test_uniform_radii_mean_volume_and_from_mean():
    a, b = 1.28e-3, 3.02e-3
    integral, _ = quad(lambda r: 4 / 3 * np.pi * r**3 / (b - a), a, b)
    assert UniformRadii(a, b).mean_volume() == pytest.approx(integral, rel=1e-12)
    assert UniformRadii(a, a).mean_volume() == pytest.approx(4 / 3 * np.pi * a**3, rel=1e-15)
    radii = UniformRadii.from_mean(2.70e-3, 0.81)
    assert (radii.minimum + radii.maximum) / 2 == pytest.approx(2.70e-3)
    assert (radii.maximum - radii.minimum) / 2.70e-3 == pytest.approx(0.81)


@pytest.mark.parametrize(
    "make, message",
    [
        (lambda: UniformRadii(-1e-3, 2e-3), "minimum"),
        (lambda: UniformRadii(1e-3, np.nan), "maximum"),
        (lambda: UniformRadii(3e-3, 2e-3), "exceeds maximum"),
        (lambda: Box((0.1, 0.0, 0.1)), "along y"),
        (lambda: Cylinder(0.05, -0.1), "height"),
        (lambda: Cylinder(0.05, 0.1, axis="w"), "axis"),
        (lambda: pack(Box((0.004, 0.1, 0.1)), RADII), "container too small"),
        (lambda: pack(Cylinder(0.0025, 0.1), RADII), "container too small"),
        (lambda: pack(Box((0.02, 0.02, 0.02)), RADII, initial_porosity=1.2), "initial_porosity"),
        (lambda: pack(Box((0.02, 0.02, 0.02)), RADII, target_overlap_ratio=0.0), "target_overlap_ratio"),
        (lambda: preset("banana"), "banana"),
    ],
)
def test_bad_input_gives_a_clear_error(make, message):
    with pytest.raises(ValueError, match=message):
        make()


def test_presets_match_the_specification():
    reference = preset("reference")
    assert mould(reference) == Cylinder(0.05, 0.2)
    assert UniformRadii(reference.radius_min_m, reference.radius_max_m) == RADII
    # N = (1 − n) V / E[v] at n = 0.37: the ≈ 20,500 particles of SPEC 4.2
    assert expected_particles(reference, 0.37) == pytest.approx(20_500, rel=0.01)
    for name, mean, count in [("coarse", 2.70e-3, 10_200), ("fine", 1.92e-3, 29_000)]:
        p = preset(name)
        assert (p.radius_min_m + p.radius_max_m) / 2 == pytest.approx(mean)
        assert (p.radius_max_m - p.radius_min_m) / mean == pytest.approx(0.81)
        assert mould(p) == Cylinder(0.05, 0.2)
        assert expected_particles(p, 0.37) == pytest.approx(count, rel=0.02)
    assert mould(preset("small")) == Cylinder(0.025, 0.1)
    assert mould(preset("disc")) == Cylinder(0.05, 0.05, axis="y")
    assert mould(preset("cube")) == Box((0.1, 0.1, 0.1))


def test_example_packs_bonds_and_draws_roses(tmp_path):
    path = Path(__file__).parents[1] / "examples" / "packing_reference.py"
    spec = importlib.util.spec_from_file_location("packing_reference_example", path)
    example = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(example)
    summary = example.run("cube_small", seed=3, out_dir=tmp_path, diameter_m=0.03, height_m=0.03)
    packing, bonds = summary["packing"], summary["bonds"]
    assert packing.container == Box((0.03, 0.03, 0.03))
    assert summary["bond_stats"]["bonds_per_particle_mean"] == pytest.approx(2 * len(bonds) / len(packing.radii))
    assert summary["roses"].read_bytes()[:4] == b"\x89PNG"
