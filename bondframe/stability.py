"""Linearised stability of frames: buckling load factors and P-Δ second-order analysis.

Each bond's geometric stiffness K_G(N) (``element.bond_geometric_stiffness``, N the bond's axial
force, tension positive) is condensed at end releases with the static shapes K uses, turned to
global axes and assembled like K.

Buckling: the lowest positive λ of det(K + λ K_G(N_ref)) = 0 on the free DOFs, N_ref the axial
forces of the linear solution under the reference load (a load case or a combination). Solved as
−K_G φ = μ K φ, λ = 1/μ for the largest μ (K is inverted: shift-invert about λ = 0).

Second order (P-Δ): (K + K_G(N_i)) u_{i+1} = f with N_{i+1} from u_{i+1}, starting from the
linear N_0, until ‖u_{i+1} − u_i‖∞ ≤ tolerance ‖u_{i+1}‖∞.
"""
from __future__ import annotations

import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np
import scipy.linalg
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from threadpoolctl import threadpool_limits

from . import element as el
from .assembly import assemble_node_blocks
from .linear_solvers import BLAS_THREADS
from .load_cases import DEFAULT_CASE
from .modal import lanczos_start
from .releases import released_end_values
from .results import StaticResult

#: Up to this many free DOFs the buckling eigenproblem is solved densely (LAPACK), beyond with ARPACK.
DENSE_LIMIT = 1000
#: An axial force below −COMPRESSION_FLOOR · max|N| counts as compression (round-off is not).
COMPRESSION_FLOOR = 1e-12


def axial_forces(bond_forces):
    """Axial force N = (F_βx − F_αx)/2 [N] of local end forces (m, 12), tension positive: the mean
    over the bond (= F_βx = −F_αx without axial member loads)."""
    f = np.atleast_2d(np.asarray(bond_forces, float))
    return 0.5 * (f[:, 6] - f[:, 0])


def axial_force_changes(bond_forces):
    """ΔN = N_β − N_α = F_βx + F_αx [N] along each bond (nonzero under axial member loads, N linear)."""
    f = np.atleast_2d(np.asarray(bond_forces, float))
    return f[:, 6] + f[:, 0]


def condense_geometric(K, K_G, releases):
    """K_G (m, 12, 12) of bonds with end releases, on their kept DOFs: Tᵀ K_G T, where T fills the
    released DOFs with the static shape d_r = −K_rr⁻¹ K_rk d_k (``releases.released_end_values``, the
    shape of ``releases.condense_releases``); released rows and columns are zero. ``K`` is the element
    stiffness before condensation."""
    K_G = np.array(K_G, float)
    which = np.flatnonzero(np.asarray(releases).any(axis=1))
    if which.size:
        released = np.asarray(releases)[which].repeat(12, axis=0)            # row (b, j): bond b, kept DOF e_j
        basis = np.tile(np.eye(12), (which.size, 1)) * ~released
        T = released_end_values(K[which].repeat(12, axis=0), released, basis)
        T = T.reshape(which.size, 12, 12).transpose(0, 2, 1)                 # column j: the shape of e_j
        K_G[which] = np.swapaxes(T, 1, 2) @ K_G[which] @ T
    return K_G


def local_geometric_stiffness(frame, axial_force, axial_force_change=None):
    """K_G (m, 12, 12) of every bond of ``frame`` under mean axial forces N (m,) [N] changing by ΔN along
    the bond (None: constant), releases condensed."""
    change = None if axial_force_change is None or not np.any(axial_force_change) else axial_force_change
    K_G = el.bond_geometric_stiffness(axial_force, frame.lengths, frame.area, frame.second_moment_y,
                                      frame.second_moment_z, frame.youngs_modulus, frame.shear_modulus,
                                      frame.shear_factor, axial_force_change=change)
    if frame.releases.any():
        K_G = condense_geometric(frame.element_stiffness(), K_G, frame.releases)
    return K_G


def assemble_active(local_matrices, frame, gamma, active):
    """Σ_e T_eᵀ K_e T_e (CSR) over the active DOFs per node of ``frame`` (node-major)."""
    matrices = el.rotate_to_global(local_matrices, gamma)
    if len(active) < 6:
        keep = list(active) + [6 + i for i in active]
        matrices = matrices[:, keep][:, :, keep]
    return assemble_node_blocks(matrices, frame.bonds, frame.n_nodes).tocsr()


def reference_solution(frame, case=None, dofs="auto"):
    """Linear result of the reference load and its factors ``{case: factor}``: ``case`` is a load case
    (None: the default case, as ``Frame.solve``) or a combination ``{case: factor}`` (``Frame.combine``)."""
    if isinstance(case, Mapping):
        return frame.combine(dict(case), dofs=dofs), dict(case)
    name = DEFAULT_CASE if case is None else case
    return frame.solve(name, dofs=dofs), {name: 1.0}


def reference_actions(frame, factors, gamma):
    """Σ factor · (nodal loads with member-load equivalents (n, 6), local P_e (m, 12), prescribed values (n, 6))."""
    n = frame.n_nodes
    nodal, P, prescribed = np.zeros((n, 6)), np.zeros((frame.n_bonds, 12)), np.zeros((n, 6))
    for case, factor in factors.items():
        nodal += factor * frame.loads.get(case, np.zeros((n, 6)))
        prescribed += factor * frame.settlements.get(case, np.zeros((n, 6)))
        member = frame.local_member_loads(case, gamma)
        if member is not None and member.any:
            P_case, equivalent = frame.member_load_vectors(member, gamma)
            nodal += factor * equivalent
            P += factor * P_case
    return nodal, P, prescribed


class LinearSystem(NamedTuple):
    """K on the active DOFs (CSR, without and with the grounded springs) and the DOF partition."""

    active: tuple
    K: sp.csr_matrix            #: assembled bonds only (reactions are K u − f)
    K_total: sp.csr_matrix      #: with the springs
    K_local: np.ndarray
    gamma: np.ndarray
    free: np.ndarray
    constrained: np.ndarray
    springs: np.ndarray


def linear_system(frame, dofs="auto"):
    active, _ = frame.choose_dofs(dofs)
    K, K_local, gamma = frame.stiffness_matrix(active)
    K = K.tocsr()
    springs = frame.springs[:, list(active)].ravel()
    fixed = frame.fixed[:, list(active)].ravel()
    K_total = K + sp.diags(springs) if springs.any() else K
    return LinearSystem(tuple(active), K, K_total.tocsr(), K_local, gamma, np.flatnonzero(~fixed),
                        np.flatnonzero(fixed), springs)


def lowest_load_factors(K_ff, G_ff, count):
    """The ``count`` lowest positive λ (ascending) of (K + λ K_G) φ = 0 and their φ (columns), K SPD.

    λ = 1/μ for the largest μ of −K_G φ = μ K φ: dense (LAPACK ``eigh``) up to ``DENSE_LIMIT``
    equations, else ARPACK (``eigsh`` with M = K and the SuperLU factors of K as M⁻¹, which = "LA").
    Fewer than ``count`` come back when fewer are positive.
    """
    n = K_ff.shape[0]
    if n <= DENSE_LIMIT:
        k = min(count, n)
        with threadpool_limits(limits=BLAS_THREADS):   # more BLAS threads only contend on a shared machine
            mu, phi = scipy.linalg.eigh(-G_ff.toarray(), K_ff.toarray(), subset_by_index=[n - k, n - 1])
    else:
        factors = spla.splu(sp.csc_matrix(K_ff))
        inverse = spla.LinearOperator(K_ff.shape, matvec=factors.solve, dtype=float)
        mu, phi = spla.eigsh(-G_ff, k=min(count, n - 1), M=K_ff, Minv=inverse, which="LA", tol=0.0,
                             v0=lanczos_start(n))
    order = np.argsort(mu)[::-1]
    mu, phi = mu[order], phi[:, order]
    positive = mu > COMPRESSION_FLOOR * np.abs(mu).max(initial=0.0)
    return 1.0 / mu[positive], phi[:, positive]


def nodal_shapes(vectors, free, n_nodes, active):
    """Free-DOF vectors (f, k) → (k, n, 6) nodal displacements/rotations (zero where supported)."""
    k = vectors.shape[1]
    full = np.zeros((k, n_nodes * len(active)))
    full[:, free] = vectors.T
    shapes = np.zeros((k, n_nodes, 6))
    shapes[:, :, list(active)] = full.reshape(k, n_nodes, len(active))
    return shapes


def normalise_modes(shapes, size):
    """Scale each mode (k, n, 6) to a largest nodal translation |u| of 1 and that translation's largest
    component positive (ties within 1e-6: the first node, the first component); a mode whose
    translations are below 1e-9 of its rotations × ``size`` [m] (a torsional mode) is scaled to a
    largest rotation of 1 instead."""
    out = np.array(shapes, float)
    for mode in out:
        translation = np.linalg.norm(mode[:, :3], axis=1)
        rotation = np.linalg.norm(mode[:, 3:], axis=1)
        part = slice(0, 3) if translation.max() >= 1e-9 * size * rotation.max() else slice(3, 6)
        lengths = np.linalg.norm(mode[:, part], axis=1)
        node = int(np.argmax(lengths >= (1 - 1e-6) * lengths.max()))     # ties: the first such node
        values = mode[node, part]
        component = values[int(np.argmax(np.abs(values) >= (1 - 1e-6) * np.abs(values).max()))]
        mode *= np.sign(component) / lengths.max()
    return out


def compressed(N, dN=0.0):
    """Bonds compressed somewhere along them: min(N ± ΔN/2) < −COMPRESSION_FLOOR · max|N ± ΔN/2|."""
    smallest = N - 0.5 * np.abs(dN)
    return smallest < -COMPRESSION_FLOOR * np.abs(N + 0.5 * np.abs(dN)).max(initial=0.0)


def _check_count(name, value, smallest=1):
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < smallest:
        raise ValueError(f"{name} must be an integer >= {smallest}, got {value!r}")
    return int(value)


def _refuse_no_compression(N, dN, case):
    if not compressed(N, dN).any():
        raise ValueError(f"the reference load {case!r} puts no bond in compression (smallest axial force "
                         f"{(N - 0.5 * np.abs(dN)).min(initial=0.0):.6g} N): there is nothing to buckle; load "
                         "the frame in compression or pick another load case or combination")


@dataclass
class BucklingResult:
    """What ``Frame.buckling`` returns: load factors λ on the reference load and the mode shapes."""

    frame: object
    case: str                   #: the reference load case or combination
    load_factors: np.ndarray    #: (k,) lowest positive λ, ascending: buckling under λ × reference load
    modes: np.ndarray           #: (k, n, 6) nodal (u, θ) of each mode, largest translation |u| = 1
    axial_forces: np.ndarray    #: (m,) reference axial forces N [N] (mean over each bond), tension positive
    active_dofs: str            #: which DOFs per node were analysed (planar scenes: in-plane modes only)
    reference: StaticResult     #: the linear solution that gave N
    axial_force_changes: np.ndarray = None   #: (m,) N_β − N_α [N] (axial member loads); N is linear along a bond
    seconds: dict = field(default_factory=dict)

    @property
    def critical_axial_forces(self):
        """λ₁ N (m,) [N]: the bond forces at the first buckling load."""
        return self.load_factors[0] * self.axial_forces

    def write_vtu(self, path):
        """Write the modes to VTU (ParaView, warp by vector): point data ``buckling mode k translation
        (λ = …)`` and ``… rotation (λ = …)``, line data ``reference axial force [N]``."""
        import meshio

        point_data = {}
        for k, (shape, factor) in enumerate(zip(self.modes, self.load_factors)):
            point_data[f"buckling mode {k} translation (λ = {factor:.6g})"] = shape[:, :3]
            point_data[f"buckling mode {k} rotation (λ = {factor:.6g})"] = shape[:, 3:]
        mesh = meshio.Mesh(self.frame.nodes, [("line", self.frame.bonds)], point_data=point_data,
                           cell_data={"reference axial force [N]": [self.axial_forces]})
        mesh.write(path)
        return path

    def summary(self):
        return (f"buckling under {self.case!r}: {self.active_dofs}\n  load factors λ = "
                + ", ".join(f"{v:.6g}" for v in self.load_factors))


def buckling_analysis(frame, case=None, modes=1, dofs="auto"):
    """The ``modes`` lowest buckling load factors of ``frame`` under a reference load (``reference_solution``)."""
    count = _check_count("modes", modes)
    seconds = {}
    start = time.perf_counter()
    reference, _ = reference_solution(frame, case, dofs)
    seconds["reference solve"] = time.perf_counter() - start
    N, dN = axial_forces(reference.bond_forces), axial_force_changes(reference.bond_forces)
    _refuse_no_compression(N, dN, reference.case)
    start = time.perf_counter()
    system = linear_system(frame, dofs)
    free = system.free
    G = assemble_active(local_geometric_stiffness(frame, N, dN), frame, system.gamma, system.active)
    seconds["assembly"] = time.perf_counter() - start
    start = time.perf_counter()
    factors, vectors = lowest_load_factors(system.K_total[free][:, free], G[free][:, free], count)
    seconds["eigensolve"] = time.perf_counter() - start
    if factors.size == 0:
        raise ValueError(f"the reference load {reference.case!r} compresses bonds, but no positive load factor "
                         "exists: the compressed bonds have no free DOF to buckle in")
    shapes = nodal_shapes(vectors, free, frame.n_nodes, system.active)
    size = max(float(np.ptp(frame.nodes, axis=0).max()), 1e-300)
    return BucklingResult(frame=frame, case=reference.case, load_factors=factors,
                          modes=normalise_modes(shapes, size), axial_forces=N, active_dofs=reference.active_dofs,
                          reference=reference, axial_force_changes=dN, seconds=seconds)


@dataclass
class SecondOrderResult(StaticResult):
    """A ``StaticResult`` of the P-Δ equilibrium (K + K_G(N)) u = f; ``iterations`` counts its solves."""

    amplification: np.ndarray = None    #: (n, 6) second-order / first-order value of every DOF (u, θ); NaN
    #:                                      where the first-order value is ≤ 1e-9 of the largest of its kind
    first_order: StaticResult = None    #: the linear solution under the same load
    critical_load_factor: float = None  #: λ₁ of the reference load (None when no bond is compressed)
    change: float = 0.0                 #: last ‖u_{i+1} − u_i‖∞/‖u_{i+1}‖∞

    @property
    def peak_amplification(self):
        """Amplification of the translation component with the largest first-order value (e.g. a sway)."""
        first = self.first_order.displacements
        node, axis = np.unravel_index(int(np.argmax(np.abs(first))), first.shape)
        return float(self.amplification[node, axis])


def dof_amplification(second, first):
    """second/first (n, 6) per DOF; NaN where |first| ≤ 1e-9 of the largest of its kind (u or θ)."""
    out = np.full(first.shape, np.nan)
    for part in (slice(0, 3), slice(3, 6)):
        values = first[:, part]
        significant = np.abs(values) > 1e-9 * np.abs(values).max(initial=0.0)
        out[:, part][significant] = second[:, part][significant] / values[significant]
    return out


def second_order_analysis(frame, case=None, tolerance=1e-10, max_iterations=50, dofs="auto"):
    """P-Δ analysis: iterate (K + K_G(N_i)) u_{i+1} = f, N_{i+1} from u_{i+1}, to ``tolerance``.

    Refuses (ValueError naming λ₁) when the first buckling load factor of the load is λ₁ ≤ 1; a
    RuntimeError when ``max_iterations`` solves do not reach the tolerance.
    """
    tolerance = float(tolerance)
    if not (np.isfinite(tolerance) and tolerance > 0):
        raise ValueError(f"tolerance must be finite and > 0, got {tolerance!r}")
    max_iterations = _check_count("max_iterations", max_iterations)
    seconds = {}
    start = time.perf_counter()
    first, factors = reference_solution(frame, case, dofs)
    system = linear_system(frame, dofs)
    n, k = frame.n_nodes, len(system.active)
    active, free, constrained = list(system.active), system.free, system.constrained
    nodal, P, prescribed = reference_actions(frame, factors, system.gamma)
    loads = nodal[:, active].ravel()
    u = np.concatenate([first.displacements, first.rotations], axis=1)[:, active].ravel()
    u_c = prescribed[:, active].ravel()[constrained]
    N, dN = axial_forces(first.bond_forces), axial_force_changes(first.bond_forces)
    seconds["first order"] = time.perf_counter() - start
    critical = None
    if compressed(N, dN).any():
        start = time.perf_counter()
        G = assemble_active(local_geometric_stiffness(frame, N, dN), frame, system.gamma, active)
        found, _ = lowest_load_factors(system.K_total[free][:, free], G[free][:, free], 1)
        critical = float(found[0]) if found.size else None
        seconds["buckling check"] = time.perf_counter() - start
        if critical is not None and critical <= 1.0:
            raise ValueError(f"load {first.case!r} is at or above the first buckling load: load factor "
                             f"λ_cr = {critical:.6g} <= 1, so no second-order equilibrium exists; reduce the load "
                             "(Frame.buckling gives the modes)")
    start = time.perf_counter()
    gamma, K_local = system.gamma, system.K_local
    for iteration in range(1, max_iterations + 1):
        G_local = local_geometric_stiffness(frame, N, dN)
        G = assemble_active(G_local, frame, gamma, active)
        A = system.K_total + G
        rows = A[free]
        A_ff = rows[:, free]
        rhs = loads[free] - rows[:, constrained] @ u_c
        u_new = np.zeros_like(u)
        u_new[constrained] = u_c
        u_new[free] = spla.splu(sp.csc_matrix(A_ff)).solve(rhs)
        full = np.zeros((n, 6))
        full[:, active] = u_new.reshape(n, k)
        d = el.to_local(np.concatenate([full[frame.bonds[:, 0]], full[frame.bonds[:, 1]]], axis=1), gamma)
        forces = np.einsum("mij,mj->mi", K_local + G_local, d) - P
        size = np.abs(u_new).max(initial=0.0)
        change = float(np.abs(u_new - u).max(initial=0.0) / size) if size > 0 else 0.0
        u, N, dN = u_new, axial_forces(forces), axial_force_changes(forces)
        if change <= tolerance:
            break
    else:
        raise RuntimeError(f"P-Δ iteration for {first.case!r} did not converge in {max_iterations} solves: "
                           f"relative change {change:.2e} > tolerance {tolerance:g} (first buckling load factor "
                           f"λ_cr = {critical}); raise max_iterations or reduce the load")
    seconds["P-Δ iterations"] = time.perf_counter() - start
    u_f = u[free]
    residual_vector = A_ff @ u_f - rhs
    reference = np.linalg.norm(rhs)
    residual = float(np.linalg.norm(residual_vector) / reference) if reference > 0 else 0.0
    row_sums = np.asarray(abs(A_ff).sum(axis=1)).ravel()
    scale = row_sums.max(initial=0.0) * np.abs(u_f).max(initial=0.0) + np.abs(rhs).max(initial=0.0)
    backward = float(np.abs(residual_vector).max(initial=0.0) / scale) if scale > 0 else 0.0
    reactions_active = (system.K + G) @ u - loads    # K u − f at supports and springs, as Frame.solve
    reactions_active[np.setdiff1d(free, np.flatnonzero(system.springs))] = 0.0
    reactions = np.zeros((n, 6))
    reactions[:, active] = reactions_active.reshape(n, k)
    return SecondOrderResult(
        frame=frame, case=first.case, displacements=full[:, :3], rotations=full[:, 3:], reactions=reactions,
        bond_forces=forces, bond_stresses=frame.bond_stresses(forces), residual=residual, backward_error=backward,
        condition_estimate=first.condition_estimate, active_dofs=first.active_dofs,
        solver="direct (SuperLU), P-Δ iteration", n_equations=int(free.size), iterations=iteration,
        seconds=seconds, member_loads=first.member_loads,
        amplification=dof_amplification(full, np.concatenate([first.displacements, first.rotations], axis=1)),
        first_order=first, critical_load_factor=critical, change=change)
