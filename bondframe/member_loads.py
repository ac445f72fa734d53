"""Loads along bonds: equivalent nodal loads and section-force integrals of Timoshenko beams.

Pure functions over arrays (every function handles all bonds of a load set at once).
Loads are in local axes here; ``Frame`` resolves global ones with the bond frames γ.

A load set is a linearly varying distributed force q(x) = q_α + (q_β − q_α) x/L [N/m]
over the whole bond, plus point forces P [N] and moments C [N·m] at x = a.

Exactness. The Timoshenko element's shape functions (below) solve the homogeneous beam
equations exactly, so by Betti's theorem the work-equivalent load P_e = ∫ Nᵀ q dx + Σ N(a)ᵀ P
equals minus the fixed-end forces: nodal displacements are exact, and the end forces are
F = K d − P_e. Between the nodes the section forces follow from equilibrium of the part
[0, x] and the deflection from integrating θ' = M/(E I), v' = θ + f_s V/(G A) in closed form.
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np

#: Gauss–Legendre points on [0, 1]: 3 points integrate N (cubic) × q (linear) exactly.
_GAUSS_POINTS = 0.5 + 0.5 * np.array([-np.sqrt(0.6), 0.0, np.sqrt(0.6)])
_GAUSS_WEIGHTS = 0.5 * np.array([5.0, 8.0, 5.0]) / 9.0


class LocalLoads(NamedTuple):
    """Member loads of one case in local axes (see the module docstring)."""

    distributed: np.ndarray    #: (m, 2, 3) q at end α and end β [N/m], local x, y, z
    point_bonds: np.ndarray    #: (p,) bond of each point load
    point_s: np.ndarray        #: (p,) position a/L in [0, 1]
    point_force: np.ndarray    #: (p, 3) local force [N]
    point_moment: np.ndarray   #: (p, 3) local moment [N·m]

    def scaled(self, factor):
        return LocalLoads(factor * self.distributed, self.point_bonds, self.point_s,
                          factor * self.point_force, factor * self.point_moment)

    @property
    def any(self):
        return bool(self.distributed.any() or self.point_force.any() or self.point_moment.any())


def empty_local_loads(m):
    return LocalLoads(np.zeros((m, 2, 3)), np.zeros(0, np.int64), np.zeros(0), np.zeros((0, 3)), np.zeros((0, 3)))


def sum_local_loads(items):
    """Σ factor · loads for ``[(factor, LocalLoads), …]`` of the same bonds."""
    items = [loads.scaled(f) for f, loads in items]
    return LocalLoads(sum(x.distributed for x in items),
                      *(np.concatenate([getattr(x, name) for x in items])
                        for name in ("point_bonds", "point_s", "point_force", "point_moment")))


def bending_shape_functions(xi, length, phi):
    """Timoshenko shape functions of one bending plane (x–y: v, θ_z), exact for unloaded spans.

    With μ = 1/(1+Φ), ξ = x/L and DOFs (v_α, θ_α, v_β, θ_β):
    N_v = μ [2ξ³ − 3ξ² − Φξ + 1 + Φ,  L(ξ³ − (2 + Φ/2)ξ² + (1 + Φ/2)ξ),
             −2ξ³ + 3ξ² + Φξ,          L(ξ³ − (1 − Φ/2)ξ² − (Φ/2)ξ)],
    N_θ = μ [6(ξ² − ξ)/L, 3ξ² − (4 + Φ)ξ + 1 + Φ, −6(ξ² − ξ)/L, 3ξ² − (2 − Φ)ξ],
    so that θ = v' + (Φ L²/12) v''' (constant shear strain). Shapes broadcast over xi, length, phi;
    the last axis holds the four DOFs. In the x–z plane (w, θ_y = −w' for no shear) the θ
    columns and the θ field change sign.
    """
    xi, L, phi = np.broadcast_arrays(*(np.asarray(v, float) for v in (xi, length, phi)))
    mu = 1.0 / (1.0 + phi)
    v = mu[..., None] * np.stack([
        2 * xi**3 - 3 * xi**2 - phi * xi + 1 + phi,
        L * (xi**3 - (2 + phi / 2) * xi**2 + (1 + phi / 2) * xi),
        -2 * xi**3 + 3 * xi**2 + phi * xi,
        L * (xi**3 - (1 - phi / 2) * xi**2 - (phi / 2) * xi)], axis=-1)
    theta = mu[..., None] * np.stack([
        6 * (xi**2 - xi) / L,
        3 * xi**2 - (4 + phi) * xi + 1 + phi,
        -6 * (xi**2 - xi) / L,
        3 * xi**2 - (2 - phi) * xi], axis=-1)
    return v, theta


#: local DOFs of the two bending planes: (v_α, θz_α, v_β, θz_β) and (w_α, θy_α, w_β, θy_β)
_XY_DOFS = np.array([1, 5, 7, 11])
_XZ_DOFS = np.array([2, 4, 8, 10])
_XZ_SIGNS = np.array([1.0, -1.0, 1.0, -1.0])   # N_w = N_v with the θ columns negated


def _point_vector(xi, length, phi_y, phi_z, force, moment):
    """Equivalent nodal loads (k, 12) of point forces/moments (k, 3) at ξ (k,) (local axes)."""
    out = np.zeros((xi.shape[0], 12))
    linear = np.stack([1.0 - xi, xi], axis=1)
    out[:, [0, 6]] = linear * force[:, [0]]
    out[:, [3, 9]] = linear * moment[:, [0]]
    nv, nt = bending_shape_functions(xi, length, phi_z)
    out[:, _XY_DOFS] = nv * force[:, [1]] + nt * moment[:, [2]]
    nv, nt = bending_shape_functions(xi, length, phi_y)
    # w = Σ N_w d, θ_y = −Σ N_θ·signs d: a moment C_y works on θ_y
    out[:, _XZ_DOFS] = _XZ_SIGNS * (nv * force[:, [2]] - nt * moment[:, [1]])
    return out


def equivalent_nodal_loads(loads, length, phi_y, phi_z):
    """P_e = ∫₀ᴸ Nᵀ q dx + Σ N(a)ᵀ (P, C): (m, 12) local, exact (= −fixed-end forces).

    ``length``, ``phi_y`` (Φ of the x–z plane, from I_y) and ``phi_z`` (from I_z) are (m,).
    """
    L, phi_y, phi_z = (np.asarray(v, float) for v in (length, phi_y, phi_z))
    m = L.shape[0]
    q = loads.distributed
    out = np.zeros((m, 12))
    if q.any():
        for xi, weight in zip(_GAUSS_POINTS, _GAUSS_WEIGHTS):
            intensity = (1 - xi) * q[:, 0] + xi * q[:, 1]
            out += weight * L[:, None] * _point_vector(np.full(m, xi), L, phi_y, phi_z, intensity, np.zeros((m, 3)))
    if loads.point_bonds.size:
        b = loads.point_bonds
        vectors = _point_vector(loads.point_s, L[b], phi_y[b], phi_z[b], loads.point_force, loads.point_moment)
        np.add.at(out, b, vectors)
    return out


def load_integrals(loads, bond_ids, x, length):
    """Iterated integrals of the loads of the bonds ``bond_ids`` at x (k, p) from end α.

    Returns ``(F1, F2, F3, F4, C0, C1, C2)``: F_j (k, p, 3) = ∫₀ˣ (x − ξ)^(j−1)/(j−1)! q(ξ) dξ
    (+ the point forces P⟨x − a⟩^(j−1)/(j−1)!), C_j (k, p, 3) = Σ C ⟨x − a⟩^j/j! of the point
    moments (⟨·⟩ zero left of the load; a load at x = a counts from just right of it).
    """
    bond_ids = np.asarray(bond_ids)
    k, p = x.shape
    q = loads.distributed[bond_ids]                        # (k, 2, 3)
    L = np.asarray(length, float)[:, None, None]
    q0, dq = q[:, None, 0], (q[:, None, 1] - q[:, None, 0]) / L
    X = x[:, :, None]
    F = [q0 * X + dq * X**2 / 2, q0 * X**2 / 2 + dq * X**3 / 6,
         q0 * X**3 / 6 + dq * X**4 / 24, q0 * X**4 / 24 + dq * X**5 / 120]
    C = [np.zeros((k, p, 3)) for _ in range(3)]
    if loads.point_bonds.size:
        where = np.full(loads.distributed.shape[0], -1)
        where[bond_ids] = np.arange(bond_ids.size)
        rows = where[loads.point_bonds]
        keep = rows >= 0
        rows = rows[keep]
        a = loads.point_s[keep][:, None] * np.asarray(length, float)[rows][:, None]   # (j, 1)
        beyond = np.maximum(x[rows] - a, 0.0)                                           # (j, p)
        right = (x[rows] > a).astype(float)
        powers = [right, beyond, beyond**2 / 2, beyond**3 / 6]
        P, M = loads.point_force[keep][:, None, :], loads.point_moment[keep][:, None, :]
        for j in range(4):
            np.add.at(F[j], rows, powers[j][:, :, None] * P)
        for j in range(3):
            np.add.at(C[j], rows, powers[j][:, :, None] * M)
    return (*F, *C)
