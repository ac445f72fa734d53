"""Neighbour search for the contact list: cell list with a Verlet skin (SPEC 3.4).

A pair (A, B), A < B, is a *candidate* when |P_B − P_A| < r_A + r_B + s (s = skin, m).
The list stays valid — every pair that can touch is in it — until some particle has
moved more than s/2 since the build; only then is it rebuilt. Pairs joined by an intact
bond are left out per step (``contact_candidates``), so a bond that breaks between two
builds turns into an ordinary contact at once.
"""
from __future__ import annotations

import math

import numba
import numpy as np

from .state import per_particle


def _cell_sort(positions, cell_size, max_cells):
    """Cells of edge ≥ ``cell_size`` over the bounding box: (shape (3,), start offsets, members by cell)."""
    lower = positions.min(axis=0)
    extent = positions.max(axis=0) - lower
    shape = np.maximum(1, (extent / cell_size).astype(np.int64))
    while np.prod(shape) > max_cells:            # sparse clouds: fewer, larger cells
        shape = np.maximum(1, shape // 2)
    width = np.where(extent > 0, extent / shape, 1.0)
    cell = np.minimum((positions - lower) / width, shape - 1).astype(np.int64)
    linear = np.ravel_multi_index(cell.T, shape)
    members = np.argsort(linear, kind="stable")
    start = np.searchsorted(linear[members], np.arange(np.prod(shape) + 1))
    return shape, start, members


def spatial_order(positions, cell_size):
    """Permutation (n,) listing particles cell by cell (cells of edge ≥ ``cell_size`` [m]).

    Numbering particles in this order keeps neighbours close in memory, so the bond and
    contact kernels, which gather particle data per bond or pair, hit the caches.
    """
    positions = np.asarray(positions, float)
    if not (math.isfinite(cell_size) and cell_size > 0):
        raise ValueError(f"cell_size must be a finite length > 0 in m; got {cell_size}")
    return _cell_sort(positions, cell_size, 8 * len(positions) + 27)[2]


@numba.njit(cache=True)
def moved_beyond(positions, reference, limit):
    """True if some particle is farther than ``limit`` from its reference position (or not finite)."""
    limit2 = limit * limit
    for i in range(positions.shape[0]):
        d2 = 0.0
        for k in range(3):
            d2 += (positions[i, k] - reference[i, k]) ** 2
        if not d2 <= limit2:
            return True
    return False


#: the 13 neighbour-cell offsets of a half shell: each pair of adjacent cells is visited once
_HALF_SHELL = np.array([(dx, dy, dz) for dx in (-1, 0, 1) for dy in (-1, 0, 1) for dz in (-1, 0, 1)
                        if (dx, dy, dz) > (0, 0, 0)], np.int64)


@numba.njit(cache=True)
def _pair_keys_from_cells(positions, radii, skin, shape, start, members, half_shell):
    """Keys A·n + B (A < B) of the candidate pairs: each cell against itself and its half shell."""
    n = positions.shape[0]
    keys = np.empty(max(16, 8 * n), np.int64)
    count = 0
    for cx in range(shape[0]):
        for cy in range(shape[1]):
            for cz in range(shape[2]):
                c = (cx * shape[1] + cy) * shape[2] + cz
                for neighbour in range(-1, half_shell.shape[0]):
                    if neighbour < 0:
                        other = c
                    else:
                        ox = cx + half_shell[neighbour, 0]
                        oy = cy + half_shell[neighbour, 1]
                        oz = cz + half_shell[neighbour, 2]
                        if ox < 0 or ox >= shape[0] or oy < 0 or oy >= shape[1] or oz < 0 or oz >= shape[2]:
                            continue
                        other = (ox * shape[1] + oy) * shape[2] + oz
                    for slot_a in range(start[c], start[c + 1]):
                        a = members[slot_a]
                        first = slot_a + 1 if other == c else start[other]
                        for slot_b in range(first, start[other + 1]):
                            b = members[slot_b]
                            reach = radii[a] + radii[b] + skin
                            d2 = 0.0
                            for k in range(3):
                                d2 += (positions[b, k] - positions[a, k]) ** 2
                            if d2 < reach * reach:
                                if count == keys.shape[0]:
                                    grown = np.empty(2 * count, np.int64)
                                    for i in range(count):   # (a slice copy compiles seconds of error handling)
                                        grown[i] = keys[i]
                                    keys = grown
                                keys[count] = min(a, b) * n + max(a, b)
                                count += 1
    return keys[:count]


def candidate_pairs(positions, radii, skin):
    """Pairs (p, 2) int64, A < B, sorted, with |P_B − P_A| < r_A + r_B + skin (m)."""
    positions = np.ascontiguousarray(positions, float)
    if positions.ndim != 2 or positions.shape[1] != 3:
        raise ValueError(f"positions must have shape (n, 3); got {positions.shape}")
    radii = per_particle("radius", radii, len(positions))
    bad = np.flatnonzero(~np.all(np.isfinite(positions), axis=1))
    if len(bad):
        raise ValueError(f"particle {int(bad[0])} has a non-finite position {positions[bad[0]].tolist()}")
    if not (math.isfinite(skin) and skin >= 0):
        raise ValueError(f"skin must be a finite distance ≥ 0 in m; got {skin}")
    if len(positions) < 2:
        return np.zeros((0, 2), np.int64)
    shape, start, members = _cell_sort(positions, 2.0 * radii.max() + skin, 8 * len(positions) + 27)
    keys = np.sort(_pair_keys_from_cells(positions, radii, float(skin), shape, start, members, _HALF_SHELL))
    n = len(positions)
    return np.column_stack([keys // n, keys % n])


def bond_index_of_pairs(pairs, bonds, n_particles):
    """For each pair, the index of a bond joining the same two particles, −1 if none."""
    index = np.full(len(pairs), -1, np.int64)
    bonds = np.asarray(bonds, np.int64).reshape(-1, 2)
    if len(bonds) == 0 or len(pairs) == 0:
        return index
    bond_keys = np.minimum(bonds[:, 0], bonds[:, 1]) * n_particles + np.maximum(bonds[:, 0], bonds[:, 1])
    order = np.argsort(bond_keys, kind="stable")
    sorted_keys = bond_keys[order]
    pair_keys = pairs[:, 0] * n_particles + pairs[:, 1]
    where = np.minimum(np.searchsorted(sorted_keys, pair_keys), len(sorted_keys) - 1)
    found = sorted_keys[where] == pair_keys
    index[found] = order[where[found]]
    return index


@numba.njit(cache=True)
def _unbonded_pairs(bond_index, bond_intact):
    """Indices of the pairs p with no bond (bond_index[p] < 0) or a broken one (count, then fill)."""
    count = 0
    for p in range(bond_index.shape[0]):
        count += bond_index[p] < 0 or not bond_intact[bond_index[p]]
    keep = np.empty(count, np.int64)
    count = 0
    for p in range(bond_index.shape[0]):
        if bond_index[p] < 0 or not bond_intact[bond_index[p]]:
            keep[count] = p
            count += 1
    return keep


@numba.njit(cache=True)
def sorted_union(a, b):
    """Union of two ascending arrays of unique integers, ascending (one merge pass)."""
    union = np.empty(a.shape[0] + b.shape[0], np.int64)
    i = j = count = 0
    while i < a.shape[0] or j < b.shape[0]:
        if j == b.shape[0] or (i < a.shape[0] and a[i] < b[j]):
            union[count] = a[i]
            i += 1
        elif i == a.shape[0] or b[j] < a[i]:
            union[count] = b[j]
            j += 1
        else:
            union[count] = a[i]
            i += 1
            j += 1
        count += 1
    return union[:count].copy()


@numba.njit(cache=True)
def sorted_difference(a, b):
    """The entries of ascending unique ``a`` that are not in ascending unique ``b`` (one merge pass)."""
    difference = np.empty(a.shape[0], np.int64)
    j = count = 0
    for i in range(a.shape[0]):
        while j < b.shape[0] and b[j] < a[i]:
            j += 1
        if j == b.shape[0] or b[j] != a[i]:
            difference[count] = a[i]
            count += 1
    return difference[:count].copy()


class NeighbourList:
    """Verlet list of candidate contact pairs, rebuilt only when a particle moved > skin/2."""

    def __init__(self, skin):
        if not (math.isfinite(skin) and skin >= 0):
            raise ValueError(f"skin must be a finite distance ≥ 0 in m; got {skin}")
        self.skin = float(skin)
        self.pairs = np.zeros((0, 2), np.int64)
        self.bond_index = np.zeros(0, np.int64)
        self.builds = 0
        self._reference_positions = None
        self._radii = None
        self._bonds = None
        self._radii_source = self._bonds_source = None
        self._candidates = np.zeros(0, np.int64)
        self._intact_seen = None             # bond_intact when the candidates were last updated
        self._pair_of_bond = None            # candidate pair of each bond (−1: none)

    def invalidate(self):
        """Force a rebuild at the next ``update``."""
        self._reference_positions = None

    def needs_rebuild(self, positions, radii, bonds):
        """True when the list may miss a pair: first call, changed particles/bonds, or a move > skin/2.

        Radii and bonds passed as the very arrays of the last build count as unchanged (no
        element-wise comparison): to change them, pass new arrays rather than editing in place.
        """
        if self._reference_positions is None or positions.shape != self._reference_positions.shape:
            return True
        if not (radii is self._radii_source or np.array_equal(radii, self._radii)):
            return True
        if not (bonds is self._bonds_source
                or np.array_equal(np.asarray(bonds, np.int64).reshape(-1, 2), self._bonds)):
            return True
        return moved_beyond(positions, self._reference_positions, 0.5 * self.skin)

    def update(self, positions, radii, bonds):
        """Rebuild if needed; returns True when the list was rebuilt."""
        if not self.needs_rebuild(positions, radii, bonds):
            return False
        self.pairs = candidate_pairs(positions, radii, self.skin)
        self.bond_index = bond_index_of_pairs(self.pairs, bonds, len(radii))
        self._reference_positions = np.array(positions, float)
        self._radii = np.array(radii, float)
        self._bonds = np.array(bonds, np.int64).reshape(-1, 2)
        # the arrays themselves, so an unchanged scene skips the element-wise comparison
        self._radii_source, self._bonds_source = radii, bonds
        self._intact_seen = None
        self.builds += 1
        return True

    def contact_candidates(self, bond_intact):
        """Indices (c,) int64 of the candidate pairs not joined by an intact bond: the pairs the
        contact kernel visits.

        The bonds whose ``bond_intact`` changed since the last call are found by comparison;
        the pairs of those that broke are added. A mended bond or a rebuilt list recounts in
        full. A changed list is a new array; an unchanged one is the same array.
        """
        bond_intact = np.asarray(bond_intact, bool)
        seen = self._intact_seen
        if seen is None or len(seen) != len(bond_intact):
            changed = None
        else:
            changed = np.flatnonzero(seen != bond_intact)
            if changed.size == 0:
                return self._candidates
        if changed is None or bond_intact[changed].any():
            self._candidates = _unbonded_pairs(self.bond_index, bond_intact)
            self._intact_seen = bond_intact.copy()
            self._pair_of_bond = np.full(len(bond_intact), -1, np.int64)
            bonded = np.flatnonzero(self.bond_index >= 0)
            self._pair_of_bond[self.bond_index[bonded]] = bonded
        else:
            opened = self._pair_of_bond[changed]
            opened = opened[opened >= 0]
            if opened.size:
                self._candidates = sorted_union(self._candidates, np.sort(opened))
            self._intact_seen[changed] = False
        return self._candidates

    def bonded_and_intact(self, bond_intact):
        """(p,) bool: candidate pairs joined by an intact bond (excluded from contact)."""
        excluded = np.ones(len(self.pairs), bool)
        excluded[self.contact_candidates(bond_intact)] = False
        return excluded
