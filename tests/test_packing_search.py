"""Packing on the neighbour search of ``dynamics.neighbours`` (issue 13): the overlap pairs
against scipy's k-d tree, the relaxation driver against a NumPy transcription of SPEC 4.1's
sweep and against itself with one and with many list builds, and the packing cache that
must not hand back a packing made by another version of the algorithm."""
import numpy as np
import pytest
from scipy.spatial import cKDTree

from dynamics import packing as packing_module
from dynamics.packing import PACKING_VERSION, Box, Packing, overlapping_pairs, pack
from dynamics.scene import REFERENCE_RADII, make_packing, mould, preset

BOX = Box((0.02, 0.018, 0.022))


def kd_tree_overlaps(positions, radii):
    """The pairs i < j with δ_ij > 0 and δ_ij / min(r_i, r_j), from scipy's cKDTree (the search
    ``overlapping_pairs`` used before it moved to ``neighbours.candidate_pairs``)."""
    pairs = cKDTree(positions).query_pairs(2.0 * radii.max(), output_type="ndarray")
    delta = radii[pairs[:, 0]] + radii[pairs[:, 1]] - np.linalg.norm(positions[pairs[:, 1]] - positions[pairs[:, 0]],
                                                                     axis=1)
    keep = delta > 0
    ratio = delta[keep] / np.minimum(radii[pairs[keep, 0]], radii[pairs[keep, 1]])
    order = np.lexsort((pairs[keep, 1], pairs[keep, 0]))
    return pairs[keep][order], ratio[order]


@pytest.fixture(scope="module")
def random_spheres():
    """Spheres dropped at random in a box at a nominal solid fraction of 0.8: many overlaps."""
    rng = np.random.default_rng(3)
    radii = REFERENCE_RADII.sample(rng, 900)
    positions = rng.random((900, 3)) * [0.04, 0.035, 0.03]
    return positions, radii


@pytest.fixture(scope="module")
def box_packing():
    return pack(BOX, REFERENCE_RADII, seed=4)


@pytest.mark.parametrize("which", ["random", "packed"])
def test_overlapping_pairs_are_those_of_a_kd_tree(which, random_spheres, box_packing):
    positions, radii = random_spheres if which == "random" else (box_packing.positions, box_packing.radii)
    expected, expected_ratio = kd_tree_overlaps(positions, radii)
    pairs, ratio = overlapping_pairs(positions, radii)
    assert len(expected) > (1000 if which == "random" else 100)
    np.testing.assert_array_equal(pairs, expected)
    np.testing.assert_allclose(ratio, expected_ratio, rtol=1e-12)
    _, strain = overlapping_pairs(positions, radii, "strain")
    contact = radii[pairs[:, 0]] + radii[pairs[:, 1]]
    np.testing.assert_allclose(strain, 2.0 * expected_ratio * np.minimum(radii[pairs[:, 0]], radii[pairs[:, 1]])
                               / contact, rtol=1e-12)


def reference_relax(positions, radii, lengths, measure, relaxation, momentum, limit, max_sweeps, check_interval,
                    stall_fraction):
    """SPEC 4.1's sweeps in a box written out with NumPy over all pairs (no neighbour list):
    (sweeps, worst ratio per sphere); ``positions`` move in place."""
    lower = np.array([-lengths[0] / 2, -lengths[1] / 2, 0.0])
    upper = lower + lengths
    i, j = np.triu_indices(len(radii), k=1)
    step = np.zeros_like(positions)
    reference, sweeps = np.inf, 0
    while True:
        separation = positions[j] - positions[i]
        distance = np.linalg.norm(separation, axis=1)
        contact = radii[i] + radii[j]
        touching = distance < contact
        a, b, normal = i[touching], j[touching], separation[touching] / distance[touching, None]
        delta = contact[touching] - distance[touching]
        displacement = np.zeros_like(positions)
        np.add.at(displacement, a, -(delta * radii[b] / contact[touching])[:, None] * normal)
        np.add.at(displacement, b, (delta * radii[a] / contact[touching])[:, None] * normal)
        ratio = delta / np.minimum(radii[a], radii[b]) if measure == 0 else 2.0 * delta / contact[touching]
        worst = np.zeros(len(radii))
        np.maximum.at(worst, a, ratio)
        np.maximum.at(worst, b, ratio)
        below = np.maximum(radii[:, None] - (positions - lower), 0.0)   # into the lower walls
        above = np.maximum(positions + radii[:, None] - upper, 0.0)
        displacement += below - above
        wall = np.maximum(below, above).max(axis=1) / radii
        worst = np.maximum(worst, wall)
        energy = np.sum(ratio**2) + np.sum(wall**2)
        if worst.max() <= limit or sweeps >= max_sweeps:
            return sweeps, worst
        if sweeps % check_interval == 0:
            if energy > (1.0 - stall_fraction) * reference:
                return sweeps, worst
            reference = energy
        if momentum > 0 and np.sum(step * displacement) < 0:
            step[:] = 0.0
        step = momentum * step + relaxation * displacement
        positions += step
        sweeps += 1


def start_of_packing(seed=2, count=160):
    rng = np.random.default_rng(seed)
    radii = REFERENCE_RADII.sample(rng, count)
    lower = np.array([-BOX.lengths[0] / 2, -BOX.lengths[1] / 2, 0.0])
    positions = lower + radii[:, None] + (np.array(BOX.lengths) - 2 * radii[:, None]) * rng.random((count, 3))
    return np.ascontiguousarray(positions), radii


@pytest.mark.parametrize("measure, max_sweeps, stall_fraction", [(1, 60, 0.0), (0, 400, 0.3)])
def test_relax_follows_the_rule_across_list_rebuilds(measure, max_sweeps, stall_fraction):
    """Momentum, reference energy and sweep count carry over a rebuild: a list rebuilt every few
    sweeps (skin 0.01 r_max) moves the spheres bit for bit like one built once for all
    (skin 20 r_max), and both follow the all-pairs NumPy sweep to round-off."""
    positions, radii = start_of_packing()
    kind, dimensions, _, _ = packing_module._kernel_geometry(BOX)
    arguments = (measure, 0.5, 0.8, 1e-3, max_sweeps, 10, stall_fraction)
    results = {}
    for skin in (0.01, 20.0):
        moved = positions.copy()
        results[skin] = moved, packing_module._relax(moved, radii, kind, dimensions, skin * radii.max(), *arguments)
    (rebuilt, (sweeps, builds, worst)), (once, (sweeps_once, builds_once, worst_once)) = results.values()
    assert builds > 5 and builds_once == 1
    assert sweeps == sweeps_once
    np.testing.assert_array_equal(rebuilt, once)
    np.testing.assert_array_equal(worst, worst_once)
    expected = positions.copy()
    expected_sweeps, expected_worst = reference_relax(expected, radii, np.array(BOX.lengths), *arguments)
    assert sweeps == expected_sweeps
    if stall_fraction == 0.0:
        assert sweeps == max_sweeps
    else:
        assert sweeps < max_sweeps and sweeps % 10 == 0   # stopped by the stall test
    np.testing.assert_allclose(rebuilt, expected, rtol=0, atol=1e-12 * BOX.smallest_dimension())
    np.testing.assert_allclose(worst, expected_worst, rtol=0, atol=1e-9)


def test_an_old_or_foreign_packing_cache_is_replaced(tmp_path, monkeypatch):
    """A packing file whose key lacks the current ``PACKING_VERSION`` (written by the code before
    the packing moved to ``neighbours``: same seed, another packing) is not reused but packed anew
    and overwritten; a file with the current key is reused as it is."""
    import dynamics.scene as scene

    p = preset("tiny", seed=3)
    calls = []
    real_pack = scene.pack
    monkeypatch.setattr(scene, "pack", lambda *args, **kwargs: calls.append(1) or real_pack(*args, **kwargs))
    fresh = make_packing(p)
    assert fresh.stats["key"]["packing_version"] == PACKING_VERSION and len(calls) == 1
    path = tmp_path / "packing.npz"
    old_key = {key: value for key, value in fresh.stats["key"].items() if key != "packing_version"}
    stale = Packing(fresh.positions[:-1] + 1e-4, fresh.radii[:-1], fresh.container, p.seed,
                    {**fresh.stats, "key": old_key})
    stale.save(path)
    rebuilt = make_packing(p, path)
    assert len(calls) == 2
    np.testing.assert_array_equal(rebuilt.positions, fresh.positions)
    assert Packing.load(path).stats["key"] == fresh.stats["key"]
    # a file of the current version and scene is reused without packing
    current = Packing(stale.positions, stale.radii, mould(p), p.seed, {**fresh.stats})
    current.save(path)
    reused = make_packing(p, path)
    assert len(calls) == 2
    np.testing.assert_array_equal(reused.positions, stale.positions)
    # another seed in the same file is packed anew
    other = make_packing(preset("tiny", seed=4), path)
    assert len(calls) == 3 and other.stats["key"]["seed"] == 4
