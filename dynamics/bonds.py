"""Bonded contacts: the source's incremental Timoshenko-bond scheme (SPEC 1, 3.3, 3.6).

The stiffness comes from ``bondframe`` once, at bond creation: the six distinct terms of the
circular Timoshenko bond (``bondframe.element.stiffness_terms``; ``STIFFNESS_ENTRIES`` there
places them in K); the per-step kernel applies them. Each step, for each intact bond:

1. increments Δd = V Δt, Δθ = ω Δt of both particles (V, ω at mid-step);
2. Δu = blockdiag(γ…) Δu_g with γ the mid-step frame (the average of the previous
   and the updated frame, re-orthonormalised; ``increment_frame="previous"`` uses the
   previous frame as SPEC 3.3 step 2 says — first order, it shortens a rigidly
   rotating bond by φ²L/2 per step, the midpoint frame does not);
3. ΔF = K Δu; F ← F + ΔF in the bond's local frame;
4. frame update: x̂ along the new centre line, ŷ carried by the minimal rotation
   x̂_old → x̂_new, then turned about x̂ by the mean axial spin ½(ω_A + ω_B)·x̂ Δt;
5. the β-end forces follow from equilibrium at the current length L:
   F_β = −F_α, M_βx = −M_αx, M_βy = −M_αy + L F_βz, M_βz = −M_αz − L F_βy
   (so the particles receive an exactly self-equilibrated load: linear and angular
   momentum are conserved to round-off); stresses (SPEC 1) against strengths when
   the scene is breakable; a broken bond applies no force from this step on;
   otherwise −Tᵀ F is applied to the two particles.

A bond stores only what the next step needs: x̂, ŷ (``State.bond_axes``; ẑ = x̂ × ŷ), the
α-end forces (``State.bond_alpha_forces``; ``bond_end_forces`` rebuilds all twelve by step 5)
and the six distinct stiffness terms. The kernel advances the bonds in batches of
``BOND_BATCH`` whose arithmetic is vectorised (SIMD); docs/dynamics.md, "Speed", describes it.

``CorotationalBondForces`` is the corotational total-deformation cross-check of SPEC 3.3
(same K, same step 5): exact for rigid motions, it agrees with the incremental scheme.
"""
from __future__ import annotations

import numba
import numpy as np
from numba import njit, prange

from bondframe import Frame
from bondframe.element import STIFFNESS_ENTRIES, bond_stresses, circular_bond_stiffness, stiffness_from_terms

from .state import State
from .threads import serial_and_parallel

#: Serial kernels below this many bonds (thread start-up costs more than it saves).
PARALLEL_THRESHOLD = 4000

#: Bonds per batch of the vectorised kernel: their inputs are copied into a (fields, batch)
#: work buffer, so that the arithmetic runs over contiguous lanes (SIMD) with no array
#: aliasing to disprove; 32 keeps the buffer (15 kB) in the L1 cache.
BOND_BATCH = 32

#: Largest axial spin φ [rad per step] for which the batch kernel's cos/sin series is exact to
#: round-off; a faster-spinning bond is redone by the libm kernel (``_update_bond``).
SERIES_SPIN_LIMIT = 0.1

# rows of a batch work buffer (each BOND_BATCH long): inputs, then outputs written in place
_CHORD, _VELOCITY, _OMEGA_A, _OMEGA_B = 0, 3, 6, 9          # P_j − P_i, V_i − V_j, ω_i, ω_j
_AXES, _FORCE, _TERMS, _COEFFICIENTS = 12, 18, 24, 30       # x̂ ŷ (→ new), F_α (→ new), K terms, c
_CONSTANT_ROWS = 10                                         # the terms and coefficients rows, one block
_LOADS, _MODE, _SPIN = 34, 43, 44                           # nine end loads, failure mode, φ
_BATCH_ROWS = 45


def stiffness_terms(local_stiffness):
    """The six terms (m, 6) of local matrices (m, 12, 12) of circular bonds (``bondframe.element``:
    ``STIFFNESS_ENTRIES`` places them); ValueError naming the first K that is not one."""
    K = np.asarray(local_stiffness, float)
    first = {}
    for row, column, term, sign in STIFFNESS_ENTRIES:
        first.setdefault(term, (row, column, sign))
    terms = np.stack([sign * K[:, row, column] for row, column, sign in (first[t] for t in range(10))], axis=1)
    return circular_terms(terms, K, "local stiffness")


def circular_terms(terms, K=None, what="stiffness terms"):
    """Columns 0–5 of ten terms (m, 10), after checking that both bending planes are alike (and,
    given ``K``, that the terms rebuild it); ValueError naming the first bond that fails."""
    wrong = np.any(terms[:, 2:6] != terms[:, 6:10], axis=1)
    if K is not None:
        scale = np.abs(K).max(axis=(1, 2), keepdims=True)
        wrong |= (np.abs(stiffness_from_terms(terms) - K) > 1e-12 * scale).any(axis=(1, 2))
    if wrong.any():
        raise ValueError(f"{what} of bond {np.flatnonzero(wrong)[0]} does not have the circular Timoshenko "
                         "pattern of SPEC 1 (both bending planes alike)")
    return np.ascontiguousarray(terms[:, :6])


def attach_bonds(state: State, pairs, youngs_modulus, poisson_ratio, *, radius=None,
                 radius_multiplier=1.0, shear_factor=10.0 / 9.0, strengths=None) -> State:
    """Create bonds between particle pairs (m, 2), stress-free, in the current configuration.

    r_b = ``radius`` if given, else λ min(r_A, r_B) with λ = ``radius_multiplier`` (SPEC 1).
    ``youngs_modulus`` [Pa], ``poisson_ratio``: scalar or per bond. ``strengths``: a
    ``BondStrengths`` or (m, 3) array (tensile, compressive, shear) [Pa]; None = unbreakable.
    Bad pairs (missing particle, self, duplicate, zero length) raise ValueError naming the bond.
    Replaces any bonds the state had; returns the state.
    """
    pairs = np.asarray(pairs)
    if pairs.size == 0:
        pairs = np.zeros((0, 2), np.int64)
    if pairs.ndim != 2 or pairs.shape[1] != 2:
        raise ValueError(f"bond pairs must have shape (m, 2), got {pairs.shape}")
    if not np.issubdtype(pairs.dtype, np.integer):
        if not np.all(np.mod(pairs, 1) == 0):
            raise ValueError("bond pairs must hold integer particle indices")
        pairs = pairs.astype(np.int64)
    outside = np.flatnonzero((pairs < 0).any(axis=1) | (pairs >= state.n_particles).any(axis=1))
    if outside.size:
        raise ValueError(f"bond {outside[0]} {pairs[outside[0]].tolist()} refers to a missing particle "
                         f"(there are {state.n_particles} particles)")
    if radius is None:
        if not radius_multiplier > 0:
            raise ValueError(f"radius_multiplier must be > 0, got {radius_multiplier!r}")
        radius = radius_multiplier * np.minimum(state.radii[pairs[:, 0]], state.radii[pairs[:, 1]])
    # bondframe validates the pairs and material and builds the same K and frames as the static branch
    frame = Frame(state.positions, pairs, radius, youngs_modulus, poisson_ratio, shear_factor)
    m = frame.n_bonds
    state.bonds = frame.bonds
    state.bond_intact = np.ones(m, bool)
    state.bond_axes = np.ascontiguousarray(frame.frames()[:, :2])
    state.bond_alpha_forces = np.zeros((m, 6))
    state.bond_stiffness_terms = circular_terms(frame.stiffness_terms()) if m else np.zeros((0, 6))
    state.bond_lengths = frame.lengths
    state.bond_radii = frame.radius
    state.bond_youngs_modulus = frame.youngs_modulus
    state.bond_poisson_ratio = frame.poisson_ratio
    state.bond_shear_factor = frame.shear_factor
    if strengths is None:
        state.bond_strengths = np.full((m, 3), np.inf)
    else:
        values = strengths.as_columns() if hasattr(strengths, "as_columns") else np.asarray(strengths, float)
        values = np.array(np.broadcast_to(values, (m, 3)), float)
        bad = np.flatnonzero((np.isnan(values) | (values < 0)).any(axis=1))
        if bad.size:
            raise ValueError(f"strengths of bond {bad[0]} are {values[bad[0]].tolist()}: they must be >= 0")
        state.bond_strengths = values
    state.bond_break_time = np.full(m, np.nan)
    state.bond_break_mode = np.zeros(m, np.int8)
    return state


def failure_coefficients(radii, strengths):
    """(m, 4) constants of the three failure ratios (SPEC 1), so the kernel multiplies instead of dividing.

    With A = π r², I = π r⁴/4 (so r/I = u/A, u = 4/r) the SPEC 1 stresses over strengths are
    σ_T/σ_T,max = c₀ (F_βx + u M),  σ_C/σ_C,max = c₁ (u M − F_βx),  τ/τ_max = c₂ (3/8 u |M_αx| + V),
    c₀ = 1/(A σ_T), c₁ = 1/(A σ_C), c₂ = 4/(3 A τ), c₃ = u, with M the larger end bending moment
    and V the shear force; an infinite strength gives 0.
    """
    r = np.asarray(radii, float)
    area = np.pi * r**2
    tensile, compressive, shear = (np.asarray(strengths, float)[:, k] for k in range(3))
    return np.column_stack([1.0 / (area * tensile), 1.0 / (area * compressive), 4.0 / (3.0 * area * shear), 4.0 / r])


def batched_constants(terms, coefficients):
    """The per-bond constants in the batch kernel's layout: (batches, 10 × BOND_BATCH), batch q
    holding, for its BOND_BATCH bonds from q × BOND_BATCH on, the six stiffness terms then the
    four failure coefficients, row by row (a bond's lane is its index mod BOND_BATCH; lanes
    past the last bond are 0)."""
    m = terms.shape[0]
    batches = -(-m // BOND_BATCH)
    block = np.zeros((batches * BOND_BATCH, _CONSTANT_ROWS))
    block[:m, :6], block[:m, 6:] = terms, coefficients
    return np.ascontiguousarray(block.reshape(batches, BOND_BATCH, _CONSTANT_ROWS).transpose(0, 2, 1)
                                ).reshape(batches, _CONSTANT_ROWS * BOND_BATCH)


def local_frames(state: State) -> np.ndarray:
    """(m, 3, 3) local frames, rows x̂, ŷ, ẑ = x̂ × ŷ, from the stored axes ``state.bond_axes``."""
    x, y = state.bond_axes[:, 0], state.bond_axes[:, 1]
    return np.stack([x, y, np.cross(x, y)], axis=1)


def bond_end_forces(state: State) -> np.ndarray:
    """(m, 12) local end forces F_α, M_α, F_β, M_β, in the order of bondframe's ``bond_forces``.

    The state stores the α end (``bond_alpha_forces``); the β end follows from equilibrium at the
    current length L = |P_β − P_α| (SPEC 3.3 step 5): F_β = −F_α, M_βx = −M_αx,
    M_βy = −M_αy + L F_βz, M_βz = −M_αz − L F_βy. For an intact bond these are the forces of the
    last update; a broken bond keeps the α-end forces it broke with.
    """
    alpha = state.bond_alpha_forces
    length = np.linalg.norm(state.positions[state.bonds[:, 1]] - state.positions[state.bonds[:, 0]], axis=1)
    beta = -alpha
    beta[:, 4] += length * beta[:, 2]
    beta[:, 5] -= length * beta[:, 1]
    return np.concatenate([alpha, beta], axis=1)


def bond_strain_energy(state: State) -> float:
    """Σ ½ F_βᵀ K_ββ⁻¹ F_β over intact bonds [J] (α end held, K from ``bondframe``)."""
    intact = np.flatnonzero(state.bond_intact)
    if intact.size == 0:
        return 0.0
    K = circular_bond_stiffness(state.bond_lengths[intact], state.bond_radii[intact],
                                state.bond_youngs_modulus[intact], state.bond_poisson_ratio[intact],
                                state.bond_shear_factor[intact])
    f_beta = bond_end_forces(state)[intact, 6:]
    return float(0.5 * np.einsum("mi,mi->", f_beta, np.linalg.solve(K[:, 6:, 6:], f_beta[..., None])[..., 0]))


def utilisation(state: State) -> np.ndarray:
    """Stress / strength (m, 3) of every bond for tension, compression, shear (SPEC 1)."""
    stresses = bond_stresses(bond_end_forces(state), state.bond_radii)
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.stack(stresses, axis=1) / state.bond_strengths
    return np.where(np.isfinite(state.bond_strengths), ratio, 0.0)


# ----------------------------------------------------------------------------- kernels
@njit(cache=True, error_model="numpy", inline="always")
def _chord(b, positions, bonds):
    """Particles i, j of bond b, its current length L and unit axis x̂ = (P_j − P_i)/L."""
    i = bonds[b, 0]
    j = bonds[b, 1]
    rx = positions[j, 0] - positions[i, 0]
    ry = positions[j, 1] - positions[i, 1]
    rz = positions[j, 2] - positions[i, 2]
    length = np.sqrt(rx * rx + ry * ry + rz * rz)
    return i, j, length, rx / length, ry / length, rz / length


@njit(cache=True, error_model="numpy", inline="always", fastmath={"contract", "arcp"})
def _complete_frame(xx, xy, xz, yx, yy, yz):
    """ŷ, ẑ of a right-handed frame: ŷ = the given vector made ⟂ x̂ and normalised, ẑ = x̂ × ŷ."""
    d = yx * xx + yy * xy + yz * xz
    yx, yy, yz = yx - d * xx, yy - d * xy, yz - d * xz
    norm = np.sqrt(yx * yx + yy * yy + yz * yz)
    yx, yy, yz = yx / norm, yy / norm, yz / norm
    return yx, yy, yz, xy * yz - xz * yy, xz * yx - xx * yz, xx * yy - xy * yx


@njit(cache=True, error_model="numpy", inline="always", fastmath={"contract", "arcp"})
def _incremental_update(rx, ry, rz, vx, vy, vz, wax, way, waz, wbx, wby, wbz, axes, force, terms, dt, midpoint,
                        series):
    """Steps 1–4 of SPEC 3.3 for one bond, from plain numbers (no array access).

    r = P_j − P_i, v = V_i − V_j, ω_A, ω_B; ``axes`` the previous x̂, ŷ as six numbers (ẑ = x̂ × ŷ),
    ``force`` the previous α-end forces F₀…F₅, ``terms`` the six stiffness terms. ``series``
    evaluates cos, sin of the axial spin φ by their Taylor series to φ¹⁰, φ¹¹ (exact to
    round-off for |φ| ≤ ``SERIES_SPIN_LIMIT``; a loop without libm calls vectorises), else
    by libm. Returns (F₀…F₅ new, current length L, new x̂, ŷ, ẑ, φ).
    """
    length = np.sqrt(rx * rx + ry * ry + rz * rz)
    inverse = 1.0 / length
    xnx, xny, xnz = rx * inverse, ry * inverse, rz * inverse
    xox, xoy, xoz, yox, yoy, yoz = axes
    # minimal rotation x̂_old → x̂_new applied to ŷ_old (Rodrigues with k = x̂_old × x̂_new)
    c = xox * xnx + xoy * xny + xoz * xnz
    kx = xoy * xnz - xoz * xny
    ky = xoz * xnx - xox * xnz
    kz = xox * xny - xoy * xnx
    kdy = (kx * yox + ky * yoy + kz * yoz) / (1.0 + c)
    ypx = yox * c + (ky * yoz - kz * yoy) + kx * kdy
    ypy = yoy * c + (kz * yox - kx * yoz) + ky * kdy
    ypz = yoz * c + (kx * yoy - ky * yox) + kz * kdy
    # mid-step axis and mean axial spin φ = ½(ω_A + ω_B)·x̂ Δt
    xmx, xmy, xmz = xox + xnx, xoy + xny, xoz + xnz
    norm = np.sqrt(xmx * xmx + xmy * xmy + xmz * xmz)
    xmx, xmy, xmz = xmx / norm, xmy / norm, xmz / norm
    spin = (0.5 * (wax + wbx) * xmx + 0.5 * (way + wby) * xmy + 0.5 * (waz + wbz) * xmz) * dt
    if series:
        s2 = spin * spin
        cs = 1.0 + s2 * (-1.0 / 2 + s2 * (1.0 / 24 + s2 * (-1.0 / 720 + s2 * (1.0 / 40320
                                                                              + s2 * (-1.0 / 3628800)))))
        sn = spin * (1.0 + s2 * (-1.0 / 6 + s2 * (1.0 / 120 + s2 * (-1.0 / 5040 + s2 * (1.0 / 362880
                                                                                        + s2 * (-1.0 / 39916800))))))
    else:
        cs, sn = np.cos(spin), np.sin(spin)
    ynx = ypx * cs + (xny * ypz - xnz * ypy) * sn
    yny = ypy * cs + (xnz * ypx - xnx * ypz) * sn
    ynz = ypz * cs + (xnx * ypy - xny * ypx) * sn
    ynx, yny, ynz, znx, zny, znz = _complete_frame(xnx, xny, xnz, ynx, yny, ynz)
    # frame that turns the increments into local axes
    if midpoint:
        ymx, ymy, ymz, zmx, zmy, zmz = _complete_frame(xmx, xmy, xmz, yox + ynx, yoy + yny, yoz + ynz)
    else:
        xmx, xmy, xmz = xox, xoy, xoz
        ymx, ymy, ymz = yox, yoy, yoz
        zmx, zmy, zmz = xoy * yoz - xoz * yoy, xoz * yox - xox * yoz, xox * yoy - xoy * yox
    # local increments: relative translation α − β and end rotations
    vx, vy, vz = vx * dt, vy * dt, vz * dt
    du_x = vx * xmx + vy * xmy + vz * xmz
    du_y = vx * ymx + vy * ymy + vz * ymz
    du_z = vx * zmx + vy * zmy + vz * zmz
    ax, ay, az = wax * dt, way * dt, waz * dt
    bx, by, bz = wbx * dt, wby * dt, wbz * dt
    ta_x = ax * xmx + ay * xmy + az * xmz
    ta_y = ax * ymx + ay * ymy + az * ymz
    ta_z = ax * zmx + ay * zmy + az * zmz
    tb_x = bx * xmx + by * xmy + bz * xmz
    tb_y = bx * ymx + by * ymy + bz * ymz
    tb_z = bx * zmx + by * zmy + bz * zmz
    # ΔF = K Δu on the six independent end forces of α (the x̂–ẑ plane's coupling term is −terms[3])
    f0 = force[0] + terms[0] * du_x
    f1 = force[1] + terms[2] * du_y + terms[3] * (ta_z + tb_z)
    f2 = force[2] + terms[2] * du_z - terms[3] * (ta_y + tb_y)
    f3 = force[3] + terms[1] * (ta_x - tb_x)
    f4 = force[4] - terms[3] * du_z + terms[4] * ta_y + terms[5] * tb_y
    f5 = force[5] + terms[3] * du_y + terms[4] * ta_z + terms[5] * tb_z
    return (f0, f1, f2, f3, f4, f5, length, xnx, xny, xnz, ynx, yny, ynz, znx, zny, znz, spin)


@njit(cache=True, error_model="numpy", inline="always", fastmath={"contract", "arcp"})
def _beta_end_and_loads(f0, f1, f2, f3, f4, f5, length, xnx, xny, xnz, ynx, yny, ynz, znx, zny, znz):
    """Step 5 of SPEC 3.3: the β-end forces F₆…F₁₁ from equilibrium at length L, and the nine
    particle loads −Tᵀ F in the current frame (force and moment on α, moment on β; the force
    on β is minus the force on α)."""
    f6, f7, f8, f9 = -f0, -f1, -f2, -f3
    f10 = -f4 + length * f8
    f11 = -f5 - length * f7
    return (f6, f7, f8, f9, f10, f11,
            -(f0 * xnx + f1 * ynx + f2 * znx), -(f0 * xny + f1 * yny + f2 * zny), -(f0 * xnz + f1 * ynz + f2 * znz),
            -(f3 * xnx + f4 * ynx + f5 * znx), -(f3 * xny + f4 * yny + f5 * zny), -(f3 * xnz + f4 * ynz + f5 * znz),
            -(f9 * xnx + f10 * ynx + f11 * znx), -(f9 * xny + f10 * yny + f11 * zny),
            -(f9 * xnz + f10 * ynz + f11 * znz))


@njit(cache=True, error_model="numpy", inline="always", fastmath={"contract", "arcp"})
def _failure_mode(f1, f2, f3, f4, f5, f6, f10, f11, coefficients):
    """0 if the bond holds, else the failure mode 1 tension, 2 compression, 3 shear (SPEC 1).

    Stresses over strengths by the formulas of ``bondframe.element.bond_stresses`` with the
    constants folded into ``coefficients`` (the row of ``failure_coefficients()``; tests compare).
    Written with selects only, so that a batch loop vectorises.
    """
    fibre = coefficients[3] * np.sqrt(max(f4 * f4 + f5 * f5, f10 * f10 + f11 * f11))   # u M: A × bending stress
    ratio_t = coefficients[0] * (f6 + fibre)
    ratio_c = coefficients[1] * (fibre - f6)
    ratio_s = coefficients[2] * (0.375 * coefficients[3] * abs(f3) + np.sqrt(f1 * f1 + f2 * f2))
    broke = (ratio_t > 1.0) | (ratio_c > 1.0) | (ratio_s > 1.0)
    shear_or_tension = 3 if (ratio_s > ratio_t) & (ratio_s > ratio_c) else 1
    mode = 2 if (ratio_c > ratio_t) & (ratio_c >= ratio_s) else shear_or_tension
    return mode if broke else 0


@njit(cache=True, error_model="numpy", inline="always", fastmath={"contract", "arcp"})
def _update_bond(b, positions, velocities, angular_velocities, dt, bonds, axes, forces, terms,
                 midpoint, breakable, failure_coefficients):
    """One bond, steps 1–5 of SPEC 3.3 with libm cos/sin; returns ``_finish_bond``'s result.

    The reference for the batched kernel, and its path for bonds spinning faster than
    ``SERIES_SPIN_LIMIT`` per step."""
    i = bonds[b, 0]
    j = bonds[b, 1]
    g = axes
    update = _incremental_update(
        positions[j, 0] - positions[i, 0], positions[j, 1] - positions[i, 1], positions[j, 2] - positions[i, 2],
        velocities[i, 0] - velocities[j, 0], velocities[i, 1] - velocities[j, 1], velocities[i, 2] - velocities[j, 2],
        angular_velocities[i, 0], angular_velocities[i, 1], angular_velocities[i, 2],
        angular_velocities[j, 0], angular_velocities[j, 1], angular_velocities[j, 2],
        (g[b, 0, 0], g[b, 0, 1], g[b, 0, 2], g[b, 1, 0], g[b, 1, 1], g[b, 1, 2]),
        (forces[b, 0], forces[b, 1], forces[b, 2], forces[b, 3], forces[b, 4], forces[b, 5]),
        (terms[b, 0], terms[b, 1], terms[b, 2], terms[b, 3], terms[b, 4], terms[b, 5]), dt, midpoint, False)
    f0, f1, f2, f3, f4, f5, length, xnx, xny, xnz, ynx, yny, ynz, znx, zny, znz, _ = update
    return _finish_bond(b, f0, f1, f2, f3, f4, f5, length, xnx, xny, xnz, ynx, yny, ynz, znx, zny, znz,
                        forces, axes, breakable, failure_coefficients)


@njit(cache=True, error_model="numpy", inline="always", fastmath={"contract", "arcp"})
def _finish_bond(b, f0, f1, f2, f3, f4, f5, length, xnx, xny, xnz, ynx, yny, ynz, znx, zny, znz,
                 forces, axes, breakable, failure_coefficients):
    """Step 5 of SPEC 3.3 from the α-end forces f0…f5 and the current frame: store F_α and x̂, ŷ,
    check the strengths; returns (failure mode, 0 if it holds; its nine end loads)."""
    ends = _beta_end_and_loads(f0, f1, f2, f3, f4, f5, length, xnx, xny, xnz, ynx, yny, ynz, znx, zny, znz)
    forces[b, 0], forces[b, 1], forces[b, 2] = f0, f1, f2
    forces[b, 3], forces[b, 4], forces[b, 5] = f3, f4, f5
    axes[b, 0, 0], axes[b, 0, 1], axes[b, 0, 2] = xnx, xny, xnz
    axes[b, 1, 0], axes[b, 1, 1], axes[b, 1, 2] = ynx, yny, ynz
    mode = 0
    if breakable:
        c = failure_coefficients
        mode = _failure_mode(f1, f2, f3, f4, f5, ends[0], ends[4], ends[5],
                             (c[b, 0], c[b, 1], c[b, 2], c[b, 3]))
    return (mode, ends[6], ends[7], ends[8], ends[9], ends[10], ends[11], ends[12], ends[13], ends[14])


@njit(cache=True, inline="always")
def _add_end_loads(accumulator, i, j, f0, f1, f2, m0, m1, m2, n0, n1, n2):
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
def _settle_bond(b, result, bonds, intact, time, break_time, break_mode, accumulator):
    """Act on ``_finish_bond``'s result (failure mode, nine end loads) for bond b: a broken bond is
    marked broken at ``time`` and 1 returned; else its loads go to the accumulator, 0 returned."""
    if result[0]:
        break_mode[b] = result[0]
        break_time[b] = time
        intact[b] = False
        return 1
    _add_end_loads(accumulator, bonds[b, 0], bonds[b, 1], result[1], result[2], result[3], result[4], result[5],
                   result[6], result[7], result[8], result[9])
    return 0


@njit(cache=True, inline="always")
def _slice_bounds(count, index, slices):
    """First and one-past-last item of contiguous slice ``index`` of ``slices`` over ``count`` items,
    cut at multiples of BOND_BATCH (so that every batch is one block of ``batched_constants``)."""
    batches = (count + BOND_BATCH - 1) // BOND_BATCH
    first = min(count, BOND_BATCH * ((batches * index) // slices))
    return first, min(count, BOND_BATCH * ((batches * (index + 1)) // slices))


@njit(cache=True, inline="always")
def _rotate(q, p, vx, vy, vz):
    """R(q_p) v for the unit quaternion q[p] = (w, x, y, z)."""
    w, x, y, z = q[p, 0], q[p, 1], q[p, 2], q[p, 3]
    return ((1.0 - 2.0 * (y * y + z * z)) * vx + 2.0 * (x * y - w * z) * vy + 2.0 * (x * z + w * y) * vz,
            2.0 * (x * y + w * z) * vx + (1.0 - 2.0 * (x * x + z * z)) * vy + 2.0 * (y * z - w * x) * vz,
            2.0 * (x * z - w * y) * vx + 2.0 * (y * z + w * x) * vy + (1.0 - 2.0 * (x * x + y * y)) * vz)


@njit(cache=True, inline="always")
def _dot(a, bx, by, bz):
    return a[0] * bx + a[1] * by + a[2] * bz


@njit(cache=True, error_model="numpy", inline="always", fastmath={"contract", "arcp"})
def _corotated_bond(b, positions, orientations, bonds, reference_frames, reference_lengths, axes, forces,
                    terms, breakable, failure_coefficients):
    """Total-deformation variant: F = K u with u measured in the corotated frame (x̂ along the
    chord, ŷ from the mean of the two ends' material ŷ); returns ``_finish_bond``'s result."""
    i, j, length, xx, xy, xz = _chord(b, positions, bonds)
    g = reference_frames
    ax = _rotate(orientations, i, g[b, 0, 0], g[b, 0, 1], g[b, 0, 2])   # material frame of the α end
    ay = _rotate(orientations, i, g[b, 1, 0], g[b, 1, 1], g[b, 1, 2])
    az = _rotate(orientations, i, g[b, 2, 0], g[b, 2, 1], g[b, 2, 2])
    bx = _rotate(orientations, j, g[b, 0, 0], g[b, 0, 1], g[b, 0, 2])   # … and of the β end
    by = _rotate(orientations, j, g[b, 1, 0], g[b, 1, 1], g[b, 1, 2])
    bz = _rotate(orientations, j, g[b, 2, 0], g[b, 2, 1], g[b, 2, 2])
    yx, yy, yz, zx, zy, zz = _complete_frame(xx, xy, xz, ay[0] + by[0], ay[1] + by[1], ay[2] + by[2])
    # end rotations relative to the corotated frame: the skew part of Γ Eᵀ
    ta_x = 0.5 * (_dot(ay, zx, zy, zz) - _dot(az, yx, yy, yz))
    ta_y = 0.5 * (_dot(az, xx, xy, xz) - _dot(ax, zx, zy, zz))
    ta_z = 0.5 * (_dot(ax, yx, yy, yz) - _dot(ay, xx, xy, xz))
    tb_x = 0.5 * (_dot(by, zx, zy, zz) - _dot(bz, yx, yy, yz))
    tb_y = 0.5 * (_dot(bz, xx, xy, xz) - _dot(bx, zx, zy, zz))
    tb_z = 0.5 * (_dot(bx, yx, yy, yz) - _dot(by, xx, xy, xz))
    f0 = -terms[b, 0] * (length - reference_lengths[b])
    f1 = terms[b, 3] * (ta_z + tb_z)
    f2 = -terms[b, 3] * (ta_y + tb_y)
    f3 = terms[b, 1] * (ta_x - tb_x)
    f4 = terms[b, 4] * ta_y + terms[b, 5] * tb_y
    f5 = terms[b, 4] * ta_z + terms[b, 5] * tb_z
    return _finish_bond(b, f0, f1, f2, f3, f4, f5, length, xx, xy, xz, yx, yy, yz, zx, zy, zz,
                        forces, axes, breakable, failure_coefficients)


@njit(cache=True)
def advance_orientations(orientations, angular_velocities, dt):
    """q ← exp(ω Δt / 2) ⊗ q for every particle (unit quaternions (n, 4), w first), in place."""
    for p in range(orientations.shape[0]):
        ax = angular_velocities[p, 0] * dt
        ay = angular_velocities[p, 1] * dt
        az = angular_velocities[p, 2] * dt
        angle = np.sqrt(ax * ax + ay * ay + az * az)
        c = np.cos(0.5 * angle)
        s = np.sin(0.5 * angle) / angle if angle > 0.0 else 0.5
        dw, dx, dy, dz = c, ax * s, ay * s, az * s
        w, x, y, z = orientations[p, 0], orientations[p, 1], orientations[p, 2], orientations[p, 3]
        nw = dw * w - dx * x - dy * y - dz * z
        nx = dw * x + dx * w + dy * z - dz * y
        ny = dw * y - dx * z + dy * w + dz * x
        nz = dw * z + dx * y - dy * x + dz * w
        norm = np.sqrt(nw * nw + nx * nx + ny * ny + nz * nz)
        orientations[p, 0], orientations[p, 1] = nw / norm, nx / norm
        orientations[p, 2], orientations[p, 3] = ny / norm, nz / norm


@njit(cache=True, inline="always")
def _load_bond_batch(first, count, positions, velocities, angular_velocities, bonds, axes, forces, constants,
                     breakable, work):
    """Copy the inputs of bonds first … first + count − 1 (first a multiple of BOND_BATCH) into the
    rows of ``work``, one lane per bond; the constants are one block of ``batched_constants`` (the
    failure coefficients only if ``breakable``). An element loop: a numba slice assignment copies slower."""
    n = BOND_BATCH
    block = first // n
    for k in range((_CONSTANT_ROWS if breakable else _COEFFICIENTS - _TERMS) * n):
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


@njit(cache=True, error_model="numpy", fastmath={"contract", "arcp"})
def _advance_bond_batch(count, dt, midpoint, breakable, work):
    """SPEC 3.3 steps 1–5 for the ``count`` lanes of ``work``: new x̂, ŷ and F_α in place, the
    nine end loads, the failure mode (0 = holds) and the axial spin φ. Reads and writes
    ``work`` only, at fixed row offsets, so LLVM vectorises the loop (series cos/sin)."""
    n = BOND_BATCH
    for lane in range(count):
        r = _CHORD * n + lane
        v = _VELOCITY * n + lane
        wa = _OMEGA_A * n + lane
        wb = _OMEGA_B * n + lane
        g = _AXES * n + lane
        f = _FORCE * n + lane
        t = _TERMS * n + lane
        update = _incremental_update(
            work[r], work[r + n], work[r + 2 * n], work[v], work[v + n], work[v + 2 * n],
            work[wa], work[wa + n], work[wa + 2 * n], work[wb], work[wb + n], work[wb + 2 * n],
            (work[g], work[g + n], work[g + 2 * n], work[g + 3 * n], work[g + 4 * n], work[g + 5 * n]),
            (work[f], work[f + n], work[f + 2 * n], work[f + 3 * n], work[f + 4 * n], work[f + 5 * n]),
            (work[t], work[t + n], work[t + 2 * n], work[t + 3 * n], work[t + 4 * n], work[t + 5 * n]),
            dt, midpoint, True)
        f0, f1, f2, f3, f4, f5, length, xnx, xny, xnz, ynx, yny, ynz, znx, zny, znz, spin = update
        ends = _beta_end_and_loads(f0, f1, f2, f3, f4, f5, length, xnx, xny, xnz, ynx, yny, ynz, znx, zny, znz)
        mode = 0
        if breakable:
            k = _COEFFICIENTS * n + lane
            mode = _failure_mode(f1, f2, f3, f4, f5, ends[0], ends[4], ends[5],
                                 (work[k], work[k + n], work[k + 2 * n], work[k + 3 * n]))
        work[g], work[g + n], work[g + 2 * n] = xnx, xny, xnz
        work[g + 3 * n], work[g + 4 * n], work[g + 5 * n] = ynx, yny, ynz
        work[f], work[f + n], work[f + 2 * n] = f0, f1, f2
        work[f + 3 * n], work[f + 4 * n], work[f + 5 * n] = f3, f4, f5
        o = _LOADS * n + lane
        work[o], work[o + n], work[o + 2 * n] = ends[6], ends[7], ends[8]
        work[o + 3 * n], work[o + 4 * n], work[o + 5 * n] = ends[9], ends[10], ends[11]
        work[o + 6 * n], work[o + 7 * n], work[o + 8 * n] = ends[12], ends[13], ends[14]
        work[_MODE * n + lane] = mode
        work[_SPIN * n + lane] = spin


@njit(cache=True, inline="always")
def _store_bond_batch(first, count, positions, velocities, angular_velocities, dt, bonds, intact, axes, forces,
                      terms, midpoint, breakable, coefficients, time, break_time, break_mode, accumulator, work):
    """Write the batch's results back for its intact bonds: x̂, ŷ and F_α; then mark the broken
    ones, add the others' end loads to ``accumulator``; a lane with |φ| > ``SERIES_SPIN_LIMIT``
    is redone by ``_update_bond``. Returns how many bonds broke."""
    n = BOND_BATCH
    breaks = 0
    for lane in range(count):
        b = first + lane
        if not intact[b]:
            continue
        if abs(work[_SPIN * n + lane]) > SERIES_SPIN_LIMIT:
            result = _update_bond(b, positions, velocities, angular_velocities, dt, bonds, axes, forces,
                                  terms, midpoint, breakable, coefficients)
            breaks += _settle_bond(b, result, bonds, intact, time, break_time, break_mode,
                                   accumulator)
            continue
        for a in range(3):
            axes[b, 0, a] = work[(_AXES + a) * n + lane]
            axes[b, 1, a] = work[(_AXES + 3 + a) * n + lane]
        for k in range(6):
            forces[b, k] = work[(_FORCE + k) * n + lane]
        # the same as _settle_bond, written out: packing the lane into a result tuple made this loop slower
        mode = int(work[_MODE * n + lane])
        if mode:
            break_mode[b] = mode
            break_time[b] = time
            intact[b] = False
            breaks += 1
            continue
        o = _LOADS * n + lane
        _add_end_loads(accumulator, bonds[b, 0], bonds[b, 1], work[o], work[o + n], work[o + 2 * n],
                       work[o + 3 * n], work[o + 4 * n], work[o + 5 * n], work[o + 6 * n], work[o + 7 * n],
                       work[o + 8 * n])
    return breaks


@njit(cache=True)
def _update_bond_slice(first, last, positions, velocities, angular_velocities, dt, bonds, intact, axes, forces,
                       terms, midpoint, breakable, coefficients, constants, time, break_time, break_mode,
                       accumulator, work):
    """Bonds first … last − 1 in batches of ``BOND_BATCH``: load, advance (SIMD), store."""
    breaks = 0
    for start in range(first, last, BOND_BATCH):
        count = min(BOND_BATCH, last - start)
        _load_bond_batch(start, count, positions, velocities, angular_velocities, bonds, axes, forces, constants,
                         breakable, work)
        _advance_bond_batch(count, dt, midpoint, breakable, work)
        breaks += _store_bond_batch(start, count, positions, velocities, angular_velocities, dt, bonds, intact,
                                    axes, forces, terms, midpoint, breakable, coefficients, time, break_time,
                                    break_mode, accumulator, work)
    return breaks


def _update_bonds(positions, velocities, angular_velocities, dt, bonds, intact, axes, forces, terms,
                  midpoint, breakable, failure_coefficients, constants, time, break_time, break_mode, accumulators,
                  workspaces):
    """Every intact bond, its end loads summed into ``accumulators`` (slices, n, 6); returns how many broke.

    The bonds are split into as many contiguous slices as there are accumulators, run in
    parallel; each slice adds into its own accumulator (and uses its own row of
    ``workspaces`` (slices, rows × BOND_BATCH)), so no two threads write one row.
    """
    slices = accumulators.shape[0]
    broken = 0
    for s in prange(slices):
        first, last = _slice_bounds(bonds.shape[0], s, slices)
        broken += _update_bond_slice(first, last, positions, velocities, angular_velocities, dt, bonds, intact,
                                     axes, forces, terms, midpoint, breakable, failure_coefficients, constants,
                                     time, break_time, break_mode, accumulators[s], workspaces[s])
    return broken


def _corotate_bonds(positions, orientations, bonds, intact, reference_frames, reference_lengths, axes, forces,
                    terms, breakable, failure_coefficients, time, break_time, break_mode, accumulators):
    """Every intact bond by the corotational variant (sliced as ``_update_bonds``); returns how many broke."""
    slices = accumulators.shape[0]
    broken = 0
    for s in prange(slices):
        first, last = _slice_bounds(bonds.shape[0], s, slices)
        accumulator = accumulators[s]
        count = 0
        for b in range(first, last):
            if intact[b]:
                result = _corotated_bond(b, positions, orientations, bonds, reference_frames, reference_lengths,
                                         axes, forces, terms, breakable, failure_coefficients)
                count += _settle_bond(b, result, bonds, intact, time, break_time, break_mode,
                                      accumulator)
        broken += count
    return broken


@njit(cache=True, error_model="numpy", fastmath={"contract", "arcp"})
def update_bonds_one_by_one(positions, velocities, angular_velocities, dt, bonds, intact, axes, forces, terms,
                            midpoint, breakable, failure_coefficients, time, break_time, break_mode, accumulator):
    """The reference for the batch kernel: every intact bond in turn by ``_update_bond`` (libm
    cos/sin, no batches, one thread), end loads added to the (n, 6) ``accumulator``; returns how
    many broke. Same arguments as the batch driver, with one accumulator."""
    broken = 0
    for b in range(bonds.shape[0]):
        if intact[b]:
            result = _update_bond(b, positions, velocities, angular_velocities, dt, bonds, axes, forces, terms,
                                  midpoint, breakable, failure_coefficients)
            broken += _settle_bond(b, result, bonds, intact, time, break_time, break_mode,
                                   accumulator)
    return broken


def slice_rows(bonds, slices):
    """(slices, 2) the first and one-past-last particle row that the bonds of each slice touch
    (``_slice_bounds``); (0, 0) for an empty slice. Rows outside stay zero in that slice's accumulator."""
    rows = np.zeros((slices, 2), np.int64)
    for s in range(slices):
        first, last = _slice_bounds(len(bonds), s, slices)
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


_KERNEL_OPTIONS = dict(error_model="numpy", fastmath={"contract", "arcp"})
_update_bonds_serial, _update_bonds_parallel = serial_and_parallel(_update_bonds, **_KERNEL_OPTIONS)
_add_accumulated_serial, _add_accumulated_parallel = serial_and_parallel(_add_accumulated, **_KERNEL_OPTIONS)
_corotate_bonds_serial, _corotate_bonds_parallel = serial_and_parallel(_corotate_bonds, **_KERNEL_OPTIONS)


class BondForces:
    """Physics component: the bonds of ``state`` (SPEC 3.3).

    ``breakable=None`` evaluates stresses only when some strength is finite (SPEC 2.3).
    ``increment_frame``: ``"midpoint"`` (default) or ``"previous"`` (SPEC 3.3 literally).
    ``parallel=None`` uses the threaded kernels from ``PARALLEL_THRESHOLD`` bonds on.
    The per-slice load accumulators are sized here: create the component after ``attach_bonds``.
    Broken bonds are appended to ``break_events`` as (time [s], bond, mode, x, y, z [m]).
    """

    name = "bonds"

    def __init__(self, state: State, breakable=None, increment_frame="midpoint", parallel=None, slices=None):
        if increment_frame not in ("midpoint", "previous"):
            raise ValueError(f"unknown increment_frame {increment_frame!r}: use 'midpoint' or 'previous'")
        self.breakable = bool(np.isfinite(state.bond_strengths).any()) if breakable is None else bool(breakable)
        self.midpoint = increment_frame == "midpoint"
        self.parallel = state.n_bonds >= PARALLEL_THRESHOLD if parallel is None else bool(parallel)
        # one force-moment accumulator per bond slice, by default as many slices as numba may ever use
        # threads: the sums, and so the results, are the same for every thread count. The slice count
        # sets the order of the sums, so a checkpoint keeps it and a resumed run (on any machine) uses it.
        self._set_slices(state.n_particles, max(1, numba.config.NUMBA_NUM_THREADS) if slices is None else slices)
        self.failure_coefficients = failure_coefficients(state.bond_radii, state.bond_strengths)
        self.constants = batched_constants(state.bond_stiffness_terms, self.failure_coefficients)
        self.break_events = []
        self._logged = state.bond_break_mode > 0   # broken before this component existed: not logged

    def add_forces(self, state: State, dt, forces, moments):
        """Advance every intact bond by one increment and add its loads to ``forces``, ``moments``."""
        self._check_sizes(state)
        if state.n_bonds == 0:
            return
        update = _update_bonds_parallel if self.parallel else _update_bonds_serial
        broken = update(state.positions, state.velocities, state.angular_velocities, float(dt), state.bonds,
                        state.bond_intact, state.bond_axes, state.bond_alpha_forces, state.bond_stiffness_terms,
                        self.midpoint, self.breakable, self.failure_coefficients, self.constants,
                        float(state.time), state.bond_break_time, state.bond_break_mode, self.accumulators,
                        self.workspaces)
        self._add_loads(state, forces, moments)
        if broken:
            self._record(state)

    def _set_slices(self, n_particles, slices):
        if isinstance(slices, bool) or not isinstance(slices, (int, np.integer)) or slices < 1:
            raise ValueError(f"{self.name}: slices must be a whole number >= 1, got {slices!r}")
        self.accumulators = np.zeros((int(slices), n_particles, 6))
        self.workspaces = np.zeros((int(slices), _BATCH_ROWS * BOND_BATCH))
        self._bonds_of_rows = None          # the bond array ``_rows`` (slice_rows) was computed for

    def _check_sizes(self, state):
        """The per-bond and per-particle arrays sized at construction must still fit the state."""
        if state.n_bonds != len(self.failure_coefficients) or state.n_particles != self.accumulators.shape[1]:
            raise ValueError(f"{self.name}: the state has {state.n_bonds} bonds and {state.n_particles} particles, "
                             f"the component was set up for {len(self.failure_coefficients)} and "
                             f"{self.accumulators.shape[1]}; create it again after attach_bonds")

    def _add_loads(self, state, forces, moments):
        """Move the accumulated end loads into ``forces`` and ``moments`` (and zero the accumulators)."""
        if state.bonds is not self._bonds_of_rows:           # a new bond array: its slices touch other rows
            self._rows = slice_rows(state.bonds, self.accumulators.shape[0])
            self._bonds_of_rows = state.bonds
        add = _add_accumulated_parallel if self.parallel else _add_accumulated_serial
        add(self.accumulators, self._rows, forces, moments)

    def _record(self, state):
        """Append the bonds broken since the last record (ordered by bond id) to ``break_events``."""
        new = np.flatnonzero((state.bond_break_mode > 0) & ~self._logged)
        self._logged[new] = True
        middle = 0.5 * (state.positions[state.bonds[new, 0]] + state.positions[state.bonds[new, 1]])
        for bond, point in zip(new, middle):
            self.break_events.append((float(state.time), int(bond), int(state.bond_break_mode[bond]),
                                      float(point[0]), float(point[1]), float(point[2])))

    def get_history(self) -> dict:
        """Arrays the checkpoint must keep: the broken-bond log and the slice count (the order of the sums)."""
        return {"break_events": np.array(self.break_events, float).reshape(-1, 6),
                "slices": np.array(self.accumulators.shape[0])}

    def set_history(self, history: dict):
        if "slices" in history and int(history["slices"]) != self.accumulators.shape[0]:
            self._set_slices(self.accumulators.shape[1], int(history["slices"]))
        events = np.asarray(history.get("break_events", np.zeros((0, 6))))
        self.break_events = [(float(t), int(b), int(m), float(x), float(y), float(z)) for t, b, m, x, y, z in events]
        self._logged[[event[1] for event in self.break_events]] = True


class CorotationalBondForces(BondForces):
    """Physics component: the corotational total-deformation cross-check of SPEC 3.3.

    Each particle carries an orientation quaternion (advanced by exp(ω Δt/2) each step);
    each bond end a material frame R_particle γ₀ (γ₀ = the frame at creation). The bond's
    frame has x̂ along the chord and ŷ from the mean of the two material ŷ; the deformation
    is u = (L − L₀ axially, end rotations = skew part of Γ Eᵀ), F = K u with the same K.
    A rigid motion leaves u = 0 exactly, so it produces no force to round-off. Forces reach
    the particles as in ``BondForces`` (same equilibrium, stresses, breakage and log).
    """

    def __init__(self, state: State, breakable=None, parallel=None):
        super().__init__(state, breakable=breakable, parallel=parallel)
        self.orientations = np.zeros((state.n_particles, 4))
        self.orientations[:, 0] = 1.0
        self.reference_frames = local_frames(state)
        self.reference_lengths = state.bond_lengths.copy()

    def add_forces(self, state: State, dt, forces, moments):
        """Advance the orientations by ω Δt, evaluate every intact bond and add its loads."""
        self._check_sizes(state)
        if dt > 0:
            advance_orientations(self.orientations, state.angular_velocities, float(dt))
        if state.n_bonds == 0:
            return
        update = _corotate_bonds_parallel if self.parallel else _corotate_bonds_serial
        broken = update(state.positions, self.orientations, state.bonds, state.bond_intact, self.reference_frames,
                        self.reference_lengths, state.bond_axes, state.bond_alpha_forces, state.bond_stiffness_terms,
                        self.breakable, self.failure_coefficients, float(state.time),
                        state.bond_break_time, state.bond_break_mode, self.accumulators)
        self._add_loads(state, forces, moments)
        if broken:
            self._record(state)

    def get_history(self) -> dict:
        return dict(super().get_history(), orientations=self.orientations.copy(),
                    reference_frames=self.reference_frames.copy(), reference_lengths=self.reference_lengths.copy())

    def set_history(self, history: dict):
        super().set_history(history)
        self.orientations = np.array(history["orientations"], float)
        self.reference_frames = np.array(history["reference_frames"], float)
        self.reference_lengths = np.array(history["reference_lengths"], float)


def set_threads(count):
    """Numba threads used by the parallel kernels (``numba.set_num_threads``)."""
    numba.set_num_threads(int(count))
