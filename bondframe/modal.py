"""Modal analysis with lumped sphere masses; exact explicit critical time step (SPEC 2).

K φ = ω² M φ with M diagonal: per node (m, m, m, I_p, I_p, I_p),
sphere m = ρ 4/3 π r³, I_p = 2/5 m r². Solved as the standard problem of
S = M^{-1/2} K M^{-1/2}. The highest ω gives Δt_crit = 2/ω_max, the
stability limit of the central-difference scheme for the same network.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg
import scipy.sparse as sp
import scipy.sparse.linalg as spla

DENSE_LIMIT = 1500  #: up to this many equations the eigenproblem is solved densely


def lanczos_start(size):
    """The start vector of every Lanczos (ARPACK) solve: the same for a given size in every call
    and process. Without one, ARPACK draws it from a generator that advances with each solve, so
    ω_max — and an automatic time step taken from it — would change in its last bits with what the
    process solved before (a study's worker, a second run in one script)."""
    return np.random.default_rng(0).uniform(-1.0, 1.0, size)


def sphere_volume(radius):
    """V = 4/3 π r³ [m³] of spheres of radius ``radius`` [m] (elementwise)."""
    return 4.0 / 3.0 * np.pi * np.asarray(radius, float) ** 3


def sphere_rotary_inertia(mass, radius):
    """I_p = 2/5 m r² [kg m²] of solid spheres of mass ``mass`` [kg] and radius ``radius`` [m]."""
    return 0.4 * np.asarray(mass, float) * np.asarray(radius, float) ** 2


def sphere_mass_and_inertia(radius, density):
    """m = ρ 4/3 π r³ [kg] and I_p = 2/5 m r² [kg m²] of solid spheres."""
    radius = np.asarray(radius, float)
    mass = np.asarray(density, float) * 4.0 / 3.0 * np.pi * radius**3
    return mass, sphere_rotary_inertia(mass, radius)


@dataclass
class ModalResult:
    angular_frequencies: np.ndarray   #: (k,) lowest ω [rad/s]
    mode_shapes: np.ndarray           #: (k, n, 6) displacement/rotation shapes, M-normalised
    highest_angular_frequency: float  #: ω_max [rad/s]
    active_dofs: str

    @property
    def frequencies(self):
        """Lowest natural frequencies f = ω/2π [Hz]."""
        return self.angular_frequencies / (2 * np.pi)

    @property
    def critical_time_step(self):
        """Δt_crit = 2/ω_max [s] (SPEC 3.2)."""
        return stable_time_step(self.highest_angular_frequency)


def _scaled_system(frame, mass, rotary_inertia, supported, dofs):
    n = frame.n_nodes
    mass = np.broadcast_to(np.asarray(mass, float), (n,))
    rotary_inertia = np.broadcast_to(np.asarray(rotary_inertia, float), (n,))
    bad = np.flatnonzero(~(mass > 0) | ~(rotary_inertia > 0))
    if bad.size:
        raise ValueError(f"node {bad[0]} has mass {float(mass[bad[0]])} and rotary inertia "
                         f"{float(rotary_inertia[bad[0]])}: both must be > 0")
    if dofs == "auto":
        active, description = frame.choose_dofs("auto")
    else:
        active, description = frame.choose_dofs(dofs)
    K, _, _ = frame.stiffness_matrix(active)
    K = K.tocsr()
    if supported:
        K = K + sp.diags(frame.springs[:, active].ravel())
    diagonal_mass = np.concatenate([np.repeat(mass[:, None], 3, 1), np.repeat(rotary_inertia[:, None], 3, 1)], 1)
    m_active = diagonal_mass[:, active].ravel()
    free = np.flatnonzero(~frame.fixed[:, active].ravel()) if supported else np.arange(m_active.size)
    scale = 1.0 / np.sqrt(m_active[free])
    S = sp.diags(scale) @ K[free][:, free] @ sp.diags(scale)
    return S, scale, free, active, description


def highest_angular_frequency(frame, mass, rotary_inertia, supported=False, dofs="3d", tolerance=1e-10):
    """ω_max [rad/s] of the lumped-mass network (free particles by default, as in the DEM);
    ``tolerance``: relative accuracy of the Lanczos eigenvalue (large networks)."""
    S, *_ = _scaled_system(frame, mass, rotary_inertia, supported, dofs)
    if S.shape[0] <= DENSE_LIMIT:
        return float(np.sqrt(max(scipy.linalg.eigvalsh(S.toarray())[-1], 0.0)))
    value = spla.eigsh(S, k=1, which="LA", return_eigenvectors=False, tol=tolerance, v0=lanczos_start(S.shape[0]))[0]
    return float(np.sqrt(value))


def critical_time_step(frame, mass, rotary_inertia, supported=False, tolerance=1e-10):
    """Exact explicit stability limit Δt_crit = 2/ω_max [s] (SPEC 2, 3.2)."""
    return stable_time_step(highest_angular_frequency(frame, mass, rotary_inertia, supported=supported,
                                                      tolerance=tolerance))


def stable_time_step(highest_angular_frequency_rad_s):
    """Δt_crit = 2/ω_max [s]: the stability limit of central differences (velocity Verlet)."""
    return 2.0 / highest_angular_frequency_rad_s


def modal_analysis(frame, mass, rotary_inertia, n_modes=6, supported=True, dofs="3d"):
    """Lowest ``n_modes`` modes (shift-invert about a small negative shift) and ω_max."""
    S, scale, free, active, description = _scaled_system(frame, mass, rotary_inertia, supported, dofs)
    size = S.shape[0]
    if size <= DENSE_LIMIT:
        k = min(n_modes, size)
        values, vectors = scipy.linalg.eigh(S.toarray())
        highest = values[-1]
        values, vectors = values[:k], vectors[:, :k]
    else:
        k = min(n_modes, size - 1)
        shift = -1e-8 * S.diagonal().max()
        values, vectors = spla.eigsh(S, k=k, sigma=shift, which="LM", v0=lanczos_start(size))
        order = np.argsort(values)
        values, vectors = values[order], vectors[:, order]
        highest = spla.eigsh(S, k=1, which="LA", return_eigenvectors=False, tol=1e-10, v0=lanczos_start(size))[0]
    shapes_active = np.zeros((k, frame.n_nodes * len(active)))
    shapes_active[:, free] = (vectors * scale[:, None]).T
    shapes = np.zeros((k, frame.n_nodes, 6))
    shapes[:, :, active] = shapes_active.reshape(k, frame.n_nodes, len(active))
    omegas = np.sqrt(np.clip(values, 0.0, None))
    return ModalResult(omegas, shapes, float(np.sqrt(highest)), description)
