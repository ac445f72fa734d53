"""Cell-list Verlet neighbour search (SPEC 3.4): equals brute force, rebuilt only when needed."""
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from dynamics.neighbours import (NeighbourList, bond_index_of_pairs, candidate_pairs, sorted_difference, sorted_union,
                                 spatial_order)


def brute_force_pairs(positions, radii, skin):
    distance = np.linalg.norm(positions[:, None, :] - positions[None, :, :], axis=2)
    reach = radii[:, None] + radii[None, :] + skin
    a, b = np.nonzero(np.triu(distance < reach, k=1))
    return np.column_stack([a, b]).astype(np.int64)


def polydisperse_cloud(seed, n, box=(0.02, 0.02, 0.04)):
    rng = np.random.default_rng(seed)
    return rng.random((n, 3)) * box, rng.uniform(1.28e-3, 3.02e-3, n)


@pytest.mark.parametrize("seed, n, skin", [(0, 400, 2e-4), (1, 50, 0.0), (2, 600, 1e-3), (3, 2, 1e-4)])
def test_candidate_pairs_equal_brute_force(seed, n, skin):
    positions, radii = polydisperse_cloud(seed, n)
    np.testing.assert_array_equal(candidate_pairs(positions, radii, skin), brute_force_pairs(positions, radii, skin))


@settings(max_examples=25, deadline=None)
@given(st.integers(0, 2**31 - 1), st.integers(2, 120), st.floats(1e-3, 1.0))
def test_candidate_pairs_equal_brute_force_for_any_cloud_shape(seed, n, spread):
    """Flat, elongated, clustered and sparse clouds (the cell grid adapts)."""
    rng = np.random.default_rng(seed)
    positions = rng.normal(size=(n, 3)) * rng.uniform(0, 1, 3) * spread
    radii = rng.uniform(0.001, 0.01, n)
    np.testing.assert_array_equal(candidate_pairs(positions, radii, 0.002), brute_force_pairs(positions, radii, 0.002))


def test_degenerate_clouds():
    assert candidate_pairs(np.zeros((0, 3)), np.zeros(0), 0.1).shape == (0, 2)
    assert candidate_pairs(np.zeros((1, 3)), [1.0], 0.1).shape == (0, 2)
    same_point = candidate_pairs(np.zeros((4, 3)), np.ones(4), 0.0)
    np.testing.assert_array_equal(same_point, [[0, 1], [0, 2], [0, 3], [1, 2], [1, 3], [2, 3]])


def test_list_is_rebuilt_only_after_a_move_beyond_half_the_skin():
    positions, radii = polydisperse_cloud(4, 200)
    skin = 4e-4
    neighbours = NeighbourList(skin)
    assert neighbours.update(positions, radii, np.zeros((0, 2)))
    moved = positions.copy()
    moved[17, 0] += 0.49 * skin
    assert not neighbours.update(moved, radii, np.zeros((0, 2)))
    moved[17, 0] += 0.02 * skin
    assert neighbours.update(moved, radii, np.zeros((0, 2)))
    assert neighbours.builds == 2


def test_list_between_rebuilds_contains_every_touching_pair():
    """Random walks with steps ≪ skin: every pair in contact is always in the (possibly old) list."""
    rng = np.random.default_rng(5)
    positions, radii = polydisperse_cloud(5, 300, box=(0.015, 0.015, 0.015))
    skin = 3e-4
    neighbours = NeighbourList(skin)
    for _ in range(60):
        positions = positions + rng.normal(scale=0.1 * skin, size=positions.shape)
        neighbours.update(positions, radii, np.zeros((0, 2)))
        touching = {tuple(p) for p in brute_force_pairs(positions, radii, 0.0)}
        assert touching <= {tuple(p) for p in neighbours.pairs}
    assert 1 < neighbours.builds < 60


def test_bond_index_marks_bonded_pairs_and_intact_ones_are_excluded():
    positions = np.array([[0, 0, 0], [1.9, 0, 0], [3.8, 0, 0], [0, 1.9, 0]], float)
    radii = np.ones(4)
    bonds = np.array([[2, 1], [0, 3]])
    neighbours = NeighbourList(0.05)
    neighbours.update(positions, radii, bonds)
    np.testing.assert_array_equal(neighbours.pairs, [[0, 1], [0, 3], [1, 2]])
    np.testing.assert_array_equal(neighbours.bond_index, [-1, 1, 0])
    np.testing.assert_array_equal(neighbours.bonded_and_intact([True, False]), [False, False, True])
    np.testing.assert_array_equal(bond_index_of_pairs(np.array([[1, 3]]), bonds, 4), [-1])
    # the mask follows bonds that break (and heal) between rebuilds
    np.testing.assert_array_equal(neighbours.bonded_and_intact([False, False]), [False, False, False])
    np.testing.assert_array_equal(neighbours.bonded_and_intact([True, True]), [False, True, True])
    # the contact kernel visits the complement, a new array only when the mask changed
    candidates = neighbours.contact_candidates([True, True])
    np.testing.assert_array_equal(candidates, [0])
    assert neighbours.contact_candidates([True, True]) is candidates
    np.testing.assert_array_equal(neighbours.contact_candidates([True, False]), [0, 1])


def test_contact_candidates_follow_bonds_breaking_in_batches_as_a_full_recount_does():
    rng = np.random.default_rng(8)
    positions = rng.uniform(0.0, 6.0, (300, 3))
    radii = np.full(300, 0.5)
    neighbours = NeighbourList(0.1)
    neighbours.update(positions, radii, np.zeros((0, 2), np.int64))
    bonds = neighbours.pairs[::2].copy()                          # every other touching pair is bonded
    bonds = np.vstack([bonds, [[0, 299], [1, 298]]])              # and two far-apart bonds (no candidate)
    neighbours.update(positions, radii, bonds)
    intact = np.ones(len(bonds), bool)
    for broken in ([], [len(bonds) - 1], [0, 3, 5], list(range(10, 40)), [len(bonds) - 2, 1]):
        intact[broken] = False
        expected = np.flatnonzero((neighbours.bond_index < 0) | ~intact[np.maximum(neighbours.bond_index, 0)])
        np.testing.assert_array_equal(neighbours.contact_candidates(intact), expected)
    intact[[0, 3]] = True                                         # mended bonds: recounted in full
    expected = np.flatnonzero((neighbours.bond_index < 0) | ~intact[np.maximum(neighbours.bond_index, 0)])
    np.testing.assert_array_equal(neighbours.contact_candidates(intact.copy()), expected)
    intact[[0, 5]] = False, True                                  # one breaks, one mends: same count
    expected = np.flatnonzero((neighbours.bond_index < 0) | ~intact[np.maximum(neighbours.bond_index, 0)])
    np.testing.assert_array_equal(neighbours.contact_candidates(intact), expected)


def test_list_notices_bonds_changed_in_place_of_a_new_array():
    positions = np.array([[0, 0, 0], [1.9, 0, 0], [3.8, 0, 0]], float)
    neighbours = NeighbourList(0.05)
    neighbours.update(positions, np.ones(3), np.array([[0, 1]]))
    assert not neighbours.update(positions, np.ones(3), np.array([[0, 1]]))
    assert neighbours.update(positions, np.ones(3), np.array([[1, 2]]))
    np.testing.assert_array_equal(neighbours.bond_index, [-1, 0])


def test_spatial_order_is_a_permutation_that_brings_neighbours_together():
    positions, radii = polydisperse_cloud(6, 3000, box=(0.1, 0.1, 0.2))
    order = spatial_order(positions, 2.0 * radii.max())
    np.testing.assert_array_equal(np.sort(order), np.arange(len(positions)))
    pairs = candidate_pairs(positions, radii, 0.0)
    rank = np.empty_like(order)
    rank[order] = np.arange(len(order))
    # index distance between touching particles: random numbering ~ n/3, cell order ≪ that
    assert np.median(np.abs(rank[pairs[:, 0]] - rank[pairs[:, 1]])) < 0.1 * np.median(np.abs(pairs[:, 0] - pairs[:, 1]))
    with pytest.raises(ValueError, match="cell_size"):
        spatial_order(positions, 0.0)


@pytest.mark.parametrize("positions, radii, message", [
    ([[0, 0, 0], [np.nan, 0, 0]], [1, 1], "particle 1"),
    ([[0, 0, 0], [1, 0, 0]], [1, -1], "particle 1"),
    ([[0, 0], [1, 0]], [1, 1], "shape"),
])
def test_bad_input_names_the_particle(positions, radii, message):
    with pytest.raises(ValueError, match=message):
        candidate_pairs(np.array(positions, float), np.array(radii, float), 0.1)


def test_negative_skin_is_rejected():
    with pytest.raises(ValueError, match="skin"):
        NeighbourList(-1.0)


@settings(max_examples=200, deadline=None)
@given(st.sets(st.integers(0, 60)), st.sets(st.integers(0, 60)))
def test_sorted_union_and_difference_equal_numpys_set_routines(first, second):
    a = np.array(sorted(first), np.int64)
    b = np.array(sorted(second), np.int64)
    np.testing.assert_array_equal(sorted_union(a, b), np.union1d(a, b))
    np.testing.assert_array_equal(sorted_difference(a, b), np.setdiff1d(a, b))
