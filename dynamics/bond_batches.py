"""Scheduling of the bond law over all bonds: batches for SIMD, slices for threads (SPEC 3.3).

The bonds are cut into contiguous slices, one per accumulator (one per thread at most), and
each slice into batches of ``BOND_BATCH`` bonds. A batch's inputs are copied into a
(fields, batch) work buffer, the incremental update (``dynamics.bond_law``) and the bond law's
``verdict`` run over its lanes — plain arithmetic at fixed offsets, which LLVM vectorises — and
the results are written back: x̂, ŷ and F_α, the end loads into the slice's accumulator, broken
bonds marked. A bond spinning faster than ``SERIES_SPIN_LIMIT`` about its axis is redone with
libm cos/sin (``update_bond``). docs/dynamics.md, "Speed", describes it.

The law enters through one interface (``dynamics.laws.law.BondLaw``): its numba ``verdict``
for one bond, how many per-bond constants it reads and whether it keeps a per-bond damage D
and dissipated energy. ``law_kernels(law)`` compiles this chain for a law (numba freezes
globals as constants, so each law gets a branch-free loop of its own); the functions of this
module are the chain of the brittle law, the reference of the tests and benchmarks.

The per-bond constants live in one array in the batch layout (``batched_constants``): the six
stiffness terms, the four failure coefficients and the law's constants (``LAW_CONSTANT_ROWS``).
"""
from __future__ import annotations

import hashlib
import inspect
import types
from pathlib import Path

import numpy as np
from numba import njit, prange

from .bond_law import beta_end_and_loads, incremental_update
from .laws import brittle
from .threads import serial_and_parallel

# the law the chain is compiled for (here the brittle law; ``law_kernels`` rebinds them):
law_verdict = brittle.verdict    # its step for one bond (``dynamics.laws.law``)
_LAW_ROWS = 0                    # how many per-bond constants it reads (rows of the batch layout)
_LAW_STATE = False               # whether it keeps a per-bond damage D and dissipated energy

#: Bonds per batch of the vectorised kernel: their inputs are copied into a (fields, batch)
#: work buffer, so that the arithmetic runs over contiguous lanes (SIMD) with no array
#: aliasing to disprove; 32 keeps the buffer (49 rows × 32 × 8 B = 12.5 kB) in the L1 cache.
BOND_BATCH = 32

#: Largest axial spin φ [rad per step] for which the batch kernel's cos/sin series is exact to
#: round-off; a faster-spinning bond is redone by the libm kernel (``update_bond``).
SERIES_SPIN_LIMIT = 0.1

# rows of a batch work buffer (each BOND_BATCH long): inputs, then outputs written in place
_CHORD, _VELOCITY, _OMEGA_A, _OMEGA_B = 0, 3, 6, 9          # P_j − P_i, V_i − V_j, ω_i, ω_j
_AXES, _FORCE, _TERMS, _COEFFICIENTS = 12, 18, 24, 30       # x̂ ŷ (→ new), F_α (→ new), K terms, c
_LAW = 34                                                   # the law's constants (softening: φ, G_f A)
LAW_CONSTANT_ROWS = 2                                       # at most this many per bond
BRITTLE_CONSTANT_ROWS = 10                                  # rows of a block of ``batched_constants``
_LOADS, _MODE, _SPIN = 36, 45, 46                           # nine end loads, failure mode, φ
_DAMAGE, _DISSIPATED = 47, 48                               # the law's D (→ new), energy dissipated [J]
BATCH_ROWS = 49


def batched_constants(terms, coefficients, law=None):
    """The per-bond constants in the batch kernel's layout: (batches, rows × BOND_BATCH), batch q
    holding, for its BOND_BATCH bonds from q × BOND_BATCH on, the six stiffness terms, the four
    failure coefficients and (given ``law`` (m, k), k ≤ ``LAW_CONSTANT_ROWS``: the law's constants,
    e.g. the softening law's φ and G_f A) ``LAW_CONSTANT_ROWS`` rows more, row by row (a bond's
    lane is its index mod BOND_BATCH; lanes past the last bond and rows past k are 0)."""
    m = terms.shape[0]
    rows = BRITTLE_CONSTANT_ROWS if law is None else BRITTLE_CONSTANT_ROWS + LAW_CONSTANT_ROWS
    batches = -(-m // BOND_BATCH)
    block = np.zeros((batches * BOND_BATCH, rows))
    block[:m, :6], block[:m, 6:10] = terms, coefficients
    if law is not None:
        law = np.asarray(law, float).reshape(m, -1)
        if law.shape[1] > LAW_CONSTANT_ROWS:
            raise ValueError(f"a bond law has at most {LAW_CONSTANT_ROWS} constants per bond, got {law.shape[1]}")
        block[:m, 10:10 + law.shape[1]] = law
    return np.ascontiguousarray(block.reshape(batches, BOND_BATCH, rows).transpose(0, 2, 1)
                                ).reshape(batches, rows * BOND_BATCH)


@njit(cache=True, inline="always")
def _constant(constants, b, row):
    """Row ``row`` of bond b in the batch layout."""
    return constants[b // BOND_BATCH, row * BOND_BATCH + b % BOND_BATCH]


@njit(cache=True, error_model="numpy", inline="always", fastmath={"contract", "arcp"})
def update_bond(b, positions, velocities, angular_velocities, dt, bonds, axes, forces, terms, midpoint):
    """Steps 1–4 of SPEC 3.3 for bond b with libm cos/sin: ``incremental_update``'s result."""
    i = bonds[b, 0]
    j = bonds[b, 1]
    g = axes
    return incremental_update(
        positions[j, 0] - positions[i, 0], positions[j, 1] - positions[i, 1], positions[j, 2] - positions[i, 2],
        velocities[i, 0] - velocities[j, 0], velocities[i, 1] - velocities[j, 1], velocities[i, 2] - velocities[j, 2],
        angular_velocities[i, 0], angular_velocities[i, 1], angular_velocities[i, 2],
        angular_velocities[j, 0], angular_velocities[j, 1], angular_velocities[j, 2],
        (g[b, 0, 0], g[b, 0, 1], g[b, 0, 2], g[b, 1, 0], g[b, 1, 1], g[b, 1, 2]),
        (forces[b, 0], forces[b, 1], forces[b, 2], forces[b, 3], forces[b, 4], forces[b, 5]),
        terms, dt, midpoint, False)


@njit(cache=True, error_model="numpy", inline="always", fastmath={"contract", "arcp"})
def bond_outcome(update, old, terms, coefficients, law, damage, breakable, removal_damage):
    """Step 5 and the bond law's ``law_verdict`` from ``incremental_update``'s result: (mode
    (0 = holds), the nine end loads, 1 − D, D, energy dissipated [J]); a law that keeps a damage
    (``_LAW_STATE``) scales the loads of the effective forces by 1 − D."""
    f0, f1, f2, f3, f4, f5, length, xnx, xny, xnz, ynx, yny, ynz, znx, zny, znz, _ = update
    ends = beta_end_and_loads(f0, f1, f2, f3, f4, f5, length, xnx, xny, xnz, ynx, yny, ynz, znx, zny, znz)
    mode, scale, damage, dissipated = law_verdict(f0, f1, f2, f3, f4, f5, ends[0], ends[4], ends[5], old, terms,
                                                  coefficients, law, damage, breakable, removal_damage)
    if _LAW_STATE:
        return (mode, scale * ends[6], scale * ends[7], scale * ends[8], scale * ends[9], scale * ends[10],
                scale * ends[11], scale * ends[12], scale * ends[13], scale * ends[14], scale, damage, dissipated)
    return (mode, ends[6], ends[7], ends[8], ends[9], ends[10], ends[11], ends[12], ends[13], ends[14], 1.0,
            damage, 0.0)


@njit(cache=True, inline="always")
def add_end_loads(accumulator, i, j, f0, f1, f2, m0, m1, m2, n0, n1, n2):
    """Add a bond's end loads to rows i, j of the (n, 6) force–moment accumulator: force f and
    moment m on α, minus f and moment n on β."""
    accumulator[i, 0] += f0
    accumulator[i, 1] += f1
    accumulator[i, 2] += f2
    accumulator[i, 3] += m0
    accumulator[i, 4] += m1
    accumulator[i, 5] += m2
    accumulator[j, 0] -= f0
    accumulator[j, 1] -= f1
    accumulator[j, 2] -= f2
    accumulator[j, 3] += n0
    accumulator[j, 4] += n1
    accumulator[j, 5] += n2


@njit(cache=True, inline="always")
def settle_bond(b, result, bonds, intact, time, break_time, break_mode, accumulator):
    """Act on a bond's verdict ``result`` (failure mode, nine end loads, …): a broken bond (mode > 0)
    is marked broken at ``time`` and 1 returned; else its loads go to the accumulator, 0 returned."""
    if result[0]:
        break_mode[b] = result[0]
        break_time[b] = time
        intact[b] = False
        return 1
    add_end_loads(accumulator, bonds[b, 0], bonds[b, 1], result[1], result[2], result[3], result[4], result[5],
                  result[6], result[7], result[8], result[9])
    return 0


@njit(cache=True, inline="always")
def store_bond(b, update, axes, forces):
    """Write the new x̂, ŷ and effective F_α of ``incremental_update``'s result for bond b."""
    f0, f1, f2, f3, f4, f5, _, xnx, xny, xnz, ynx, yny, ynz, _, _, _, _ = update
    forces[b, 0], forces[b, 1], forces[b, 2] = f0, f1, f2
    forces[b, 3], forces[b, 4], forces[b, 5] = f3, f4, f5
    axes[b, 0, 0], axes[b, 0, 1], axes[b, 0, 2] = xnx, xny, xnz
    axes[b, 1, 0], axes[b, 1, 1], axes[b, 1, 2] = ynx, yny, ynz


@njit(cache=True, inline="always")
def slice_bounds(count, index, slices):
    """First and one-past-last item of contiguous slice ``index`` of ``slices`` over ``count`` items,
    cut at multiples of BOND_BATCH (so that every batch is one block of ``batched_constants``)."""
    batches = (count + BOND_BATCH - 1) // BOND_BATCH
    first = min(count, BOND_BATCH * ((batches * index) // slices))
    return first, min(count, BOND_BATCH * ((batches * (index + 1)) // slices))


@njit(cache=True, inline="always")
def load_bond_batch(first, count, positions, velocities, angular_velocities, bonds, axes, forces, constants,
                    breakable, damage, work):
    """Copy the inputs of bonds first … first + count − 1 (first a multiple of BOND_BATCH) into the
    rows of ``work``, one lane per bond; the constants are one block of ``batched_constants`` (the
    failure coefficients only if ``breakable`` or the law has constants of its own, those only
    then). An element loop: a numba slice assignment copies slower."""
    n = BOND_BATCH
    block = first // n
    rows = (BRITTLE_CONSTANT_ROWS + LAW_CONSTANT_ROWS if _LAW_ROWS
            else (BRITTLE_CONSTANT_ROWS if breakable else _COEFFICIENTS - _TERMS))
    for k in range(rows * n):
        work[_TERMS * n + k] = constants[block, k]
    for lane in range(count):
        b = first + lane
        i = bonds[b, 0]
        j = bonds[b, 1]
        for a in range(3):
            work[(_CHORD + a) * n + lane] = positions[j, a] - positions[i, a]
            work[(_VELOCITY + a) * n + lane] = velocities[i, a] - velocities[j, a]
            work[(_OMEGA_A + a) * n + lane] = angular_velocities[i, a]
            work[(_OMEGA_B + a) * n + lane] = angular_velocities[j, a]
            work[(_AXES + a) * n + lane] = axes[b, 0, a]
            work[(_AXES + 3 + a) * n + lane] = axes[b, 1, a]
        for k in range(6):
            work[(_FORCE + k) * n + lane] = forces[b, k]
        if _LAW_STATE:
            work[_DAMAGE * n + lane] = damage[b]


@njit(cache=True, error_model="numpy", fastmath={"contract", "arcp"})
def advance_bond_batch(count, dt, midpoint, breakable, removal_damage, work):
    """SPEC 3.3 steps 1–5 and the bond law for the ``count`` lanes of ``work``: new x̂, ŷ and F_α
    in place, the nine end loads, the failure mode (0 = holds), the axial spin φ and, for a law
    that keeps a damage, the new D and the energy dissipated. Reads and writes ``work`` only, at fixed row offsets,
    so LLVM vectorises the loop (series cos/sin)."""
    n = BOND_BATCH
    for lane in range(count):
        r = _CHORD * n + lane
        v = _VELOCITY * n + lane
        wa = _OMEGA_A * n + lane
        wb = _OMEGA_B * n + lane
        g = _AXES * n + lane
        f = _FORCE * n + lane
        t = _TERMS * n + lane
        k = _COEFFICIENTS * n + lane
        w = _LAW * n + lane
        d = _DAMAGE * n + lane
        old = (work[f], work[f + n], work[f + 2 * n], work[f + 3 * n], work[f + 4 * n], work[f + 5 * n])
        terms = (work[t], work[t + n], work[t + 2 * n], work[t + 3 * n], work[t + 4 * n], work[t + 5 * n])
        update = incremental_update(
            work[r], work[r + n], work[r + 2 * n], work[v], work[v + n], work[v + 2 * n],
            work[wa], work[wa + n], work[wa + 2 * n], work[wb], work[wb + n], work[wb + 2 * n],
            (work[g], work[g + n], work[g + 2 * n], work[g + 3 * n], work[g + 4 * n], work[g + 5 * n]),
            old, terms, dt, midpoint, True)
        outcome = bond_outcome(update, old, terms, (work[k], work[k + n], work[k + 2 * n], work[k + 3 * n]),
                               (work[w], work[w + n]), work[d], breakable, removal_damage)
        f0, f1, f2, f3, f4, f5, _, xnx, xny, xnz, ynx, yny, ynz, _, _, _, spin = update
        work[g], work[g + n], work[g + 2 * n] = xnx, xny, xnz
        work[g + 3 * n], work[g + 4 * n], work[g + 5 * n] = ynx, yny, ynz
        work[f], work[f + n], work[f + 2 * n] = f0, f1, f2
        work[f + 3 * n], work[f + 4 * n], work[f + 5 * n] = f3, f4, f5
        o = _LOADS * n + lane
        work[o], work[o + n], work[o + 2 * n] = outcome[1], outcome[2], outcome[3]
        work[o + 3 * n], work[o + 4 * n], work[o + 5 * n] = outcome[4], outcome[5], outcome[6]
        work[o + 6 * n], work[o + 7 * n], work[o + 8 * n] = outcome[7], outcome[8], outcome[9]
        work[_MODE * n + lane] = outcome[0]
        work[_SPIN * n + lane] = spin
        if _LAW_STATE:
            work[d] = outcome[11]
            work[_DISSIPATED * n + lane] = outcome[12]


@njit(cache=True, inline="always")
def store_bond_batch(first, count, positions, velocities, angular_velocities, dt, bonds, intact, axes, forces,
                     midpoint, breakable, removal_damage, constants, time, break_time, break_mode, damage,
                     dissipated, accumulator, work):
    """Write the batch's results back for its intact bonds: x̂, ŷ and F_α (a law that keeps a
    damage: D, and the energy dissipated added to ``dissipated``); then mark the broken ones, add the others' end
    loads to ``accumulator``; a lane with |φ| > ``SERIES_SPIN_LIMIT`` is redone by ``update_bond``.
    Returns how many bonds broke."""
    n = BOND_BATCH
    breaks = 0
    for lane in range(count):
        b = first + lane
        if not intact[b]:
            continue
        if abs(work[_SPIN * n + lane]) > SERIES_SPIN_LIMIT:
            breaks += redo_bond(b, positions, velocities, angular_velocities, dt, bonds, intact, axes, forces,
                                midpoint, breakable, removal_damage, constants, time, break_time, break_mode,
                                damage, dissipated, accumulator)
            continue
        for a in range(3):
            axes[b, 0, a] = work[(_AXES + a) * n + lane]
            axes[b, 1, a] = work[(_AXES + 3 + a) * n + lane]
        for k in range(6):
            forces[b, k] = work[(_FORCE + k) * n + lane]
        if _LAW_STATE:
            damage[b] = work[_DAMAGE * n + lane]
            dissipated[b] += work[_DISSIPATED * n + lane]
        # the same as settle_bond, written out: packing the lane into a tuple made this loop slower
        mode = int(work[_MODE * n + lane])
        if mode:
            break_mode[b] = mode
            break_time[b] = time
            intact[b] = False
            breaks += 1
            continue
        o = _LOADS * n + lane
        add_end_loads(accumulator, bonds[b, 0], bonds[b, 1], work[o], work[o + n], work[o + 2 * n],
                      work[o + 3 * n], work[o + 4 * n], work[o + 5 * n], work[o + 6 * n], work[o + 7 * n],
                      work[o + 8 * n])
    return breaks


@njit(cache=True)
def redo_update(b, positions, velocities, angular_velocities, dt, bonds, axes, forces, terms, midpoint):
    """``update_bond`` as the libm redo runs it (numba's default flags, no fastmath): a function
    of its own, so that it is compiled once for every law's chain rather than inlined into each."""
    return update_bond(b, positions, velocities, angular_velocities, dt, bonds, axes, forces, terms, midpoint)


@njit(cache=True)
def redo_bond(b, positions, velocities, angular_velocities, dt, bonds, intact, axes, forces, midpoint, breakable,
              removal_damage, constants, time, break_time, break_mode, damage, dissipated, accumulator):
    """Bond b by libm cos/sin with its constants from the batch layout; returns 1 if it broke.
    Compiled with numba's default flags (no fastmath), those of ``update_bond_slice``, which it was
    once inlined into: other flags would change the last bits of a fast-spinning bond's result."""
    c = constants
    terms = (_constant(c, b, 0), _constant(c, b, 1), _constant(c, b, 2), _constant(c, b, 3), _constant(c, b, 4),
             _constant(c, b, 5))
    coefficients = (_constant(c, b, 6), _constant(c, b, 7), _constant(c, b, 8), _constant(c, b, 9))
    law = (_constant(c, b, 10), _constant(c, b, 11)) if _LAW_ROWS else (1.0, 0.0)
    old = (forces[b, 0], forces[b, 1], forces[b, 2], forces[b, 3], forces[b, 4], forces[b, 5])
    update = redo_update(b, positions, velocities, angular_velocities, dt, bonds, axes, forces, terms, midpoint)
    outcome = bond_outcome(update, old, terms, coefficients, law, damage[b] if _LAW_STATE else 0.0, breakable,
                           removal_damage)
    store_bond(b, update, axes, forces)
    if _LAW_STATE:
        damage[b] = outcome[11]
        dissipated[b] += outcome[12]
    return settle_bond(b, outcome, bonds, intact, time, break_time, break_mode, accumulator)


@njit(cache=True)
def update_bond_slice(first, last, positions, velocities, angular_velocities, dt, bonds, intact, axes, forces,
                      midpoint, breakable, removal_damage, constants, time, break_time, break_mode, damage,
                      dissipated, accumulator, work):
    """Bonds first … last − 1 in batches of ``BOND_BATCH``: load, advance (SIMD), store."""
    breaks = 0
    for start in range(first, last, BOND_BATCH):
        count = min(BOND_BATCH, last - start)
        load_bond_batch(start, count, positions, velocities, angular_velocities, bonds, axes, forces, constants,
                        breakable, damage, work)
        advance_bond_batch(count, dt, midpoint, breakable, removal_damage, work)
        breaks += store_bond_batch(start, count, positions, velocities, angular_velocities, dt, bonds, intact,
                                   axes, forces, midpoint, breakable, removal_damage, constants, time, break_time,
                                   break_mode, damage, dissipated, accumulator, work)
    return breaks


def _update_bonds(positions, velocities, angular_velocities, dt, bonds, intact, axes, forces, midpoint, breakable,
                  removal_damage, constants, time, break_time, break_mode, damage, dissipated, accumulators,
                  workspaces):
    """Every intact bond, its end loads summed into ``accumulators`` (slices, n, 6); returns how many broke.

    The bonds are split into as many contiguous slices as there are accumulators, run in
    parallel; each slice adds into its own accumulator (and uses its own row of
    ``workspaces`` (slices, BATCH_ROWS × BOND_BATCH)), so no two threads write one row.
    """
    slices = accumulators.shape[0]
    broken = 0
    for s in prange(slices):
        first, last = slice_bounds(bonds.shape[0], s, slices)
        broken += update_bond_slice(first, last, positions, velocities, angular_velocities, dt, bonds, intact,
                                    axes, forces, midpoint, breakable, removal_damage, constants, time, break_time,
                                    break_mode, damage, dissipated, accumulators[s], workspaces[s])
    return broken


@njit(cache=True, error_model="numpy", fastmath={"contract", "arcp"})
def update_bonds_one_by_one(positions, velocities, angular_velocities, dt, bonds, intact, axes, forces, terms,
                            midpoint, breakable, failure_coefficients, time, break_time, break_mode, accumulator):
    """The reference for the batch kernel (brittle law): every intact bond in turn by
    ``update_bond`` (libm cos/sin, no batches, one thread), end loads added to the (n, 6)
    ``accumulator``; returns how many broke."""
    broken = 0
    for b in range(bonds.shape[0]):
        if intact[b]:
            t = (terms[b, 0], terms[b, 1], terms[b, 2], terms[b, 3], terms[b, 4], terms[b, 5])
            c = failure_coefficients
            old = (forces[b, 0], forces[b, 1], forces[b, 2], forces[b, 3], forces[b, 4], forces[b, 5])
            update = update_bond(b, positions, velocities, angular_velocities, dt, bonds, axes, forces, t, midpoint)
            outcome = bond_outcome(update, old, t, (c[b, 0], c[b, 1], c[b, 2], c[b, 3]), (1.0, 0.0), 0.0,
                                   breakable, 1.0)
            store_bond(b, update, axes, forces)
            broken += settle_bond(b, outcome, bonds, intact, time, break_time, break_mode, accumulator)
    return broken


def slice_rows(bonds, slices):
    """(slices, 2) the first and one-past-last particle row that the bonds of each slice touch
    (``slice_bounds``); (0, 0) for an empty slice. Rows outside stay zero in that slice's accumulator."""
    rows = np.zeros((slices, 2), np.int64)
    for s in range(slices):
        first, last = slice_bounds(len(bonds), s, slices)
        if last > first:
            rows[s] = bonds[first:last].min(), bonds[first:last].max() + 1
    return rows


def _add_accumulated(accumulators, rows, forces, moments):
    """forces += Σ_s accumulators[s, :, :3], moments += Σ_s accumulators[s, :, 3:], summed in slice
    order (so the result does not depend on the thread count) over the rows each slice touches
    (``slice_rows``: the others hold exact zeros); zeroes the accumulators."""
    for p in prange(forces.shape[0]):
        for a in range(3):
            force = 0.0
            moment = 0.0
            for s in range(accumulators.shape[0]):
                if rows[s, 0] <= p < rows[s, 1]:
                    force += accumulators[s, p, a]
                    moment += accumulators[s, p, 3 + a]
                    accumulators[s, p, a] = 0.0
                    accumulators[s, p, 3 + a] = 0.0
            forces[p, a] += force
            moments[p, a] += moment


KERNEL_OPTIONS = dict(error_model="numpy", fastmath={"contract", "arcp"})


#: the functions of the chain that read the law's globals, compiled again for each law
_CHAIN = ("bond_outcome", "load_bond_batch", "advance_bond_batch", "store_bond_batch", "redo_bond",
          "update_bond_slice")
_COMPILED = {}


def _law_sources(law):
    """Digest of the sources a law's chain embeds: its verdict's module, the laws package and the
    incremental update. Part of the compiled names, so that numba's on-disk cache (which only
    watches this file) never serves a chain compiled from an older law."""
    files = {Path(inspect.getsourcefile(law.verdict.py_func)), Path(inspect.getsourcefile(beta_end_and_loads.py_func))}
    files.update(Path(inspect.getsourcefile(brittle.failure_mode.py_func)).parent.glob("*.py"))
    digest = hashlib.sha1()
    for path in sorted(files):
        digest.update(path.read_bytes())
    return digest.hexdigest()[:10]


def law_kernels(law):
    """(serial, parallel) of ``update_bonds_*`` compiled for ``law`` (a ``dynamics.laws.BondLaw``):
    copies of the chain whose globals name its verdict, its constant rows and its state (numba
    freezes globals as constants), so each law gets a branch-free loop of its own. Same arguments
    as ``update_bonds_serial``; compiled once per law and process."""
    if law.constant_rows > LAW_CONSTANT_ROWS:
        raise ValueError(f"bond law {law.name!r}: {law.constant_rows} constants per bond, the batch kernel holds "
                         f"at most {LAW_CONSTANT_ROWS}")
    key = (law.name, law.verdict, law.constant_rows, law.keeps_damage)
    if key not in _COMPILED:
        suffix = f"_{law.name}_{_law_sources(law)}"
        namespace = dict(globals(), law_verdict=law.verdict, _LAW_ROWS=law.constant_rows,
                         _LAW_STATE=law.keeps_damage)
        for name in _CHAIN:
            dispatcher = globals()[name]
            function = types.FunctionType(dispatcher.py_func.__code__, namespace, name + suffix)
            function.__qualname__ = name + suffix
            options = {key: value for key, value in dispatcher.targetoptions.items() if key != "nopython"}
            namespace[name] = njit(**options)(function)
        function = types.FunctionType(_update_bonds.__code__, namespace, "_update_bonds" + suffix)
        function.__qualname__ = "_update_bonds" + suffix
        _COMPILED[key] = serial_and_parallel(function, **KERNEL_OPTIONS)
    return _COMPILED[key]


#: the brittle law's chain, the one ``BondForces`` runs for it (one compilation serves both)
update_bonds_serial, update_bonds_parallel = law_kernels(brittle.LAW)


add_accumulated_serial, add_accumulated_parallel = serial_and_parallel(_add_accumulated, **KERNEL_OPTIONS)
