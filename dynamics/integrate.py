"""Velocity Verlet (central difference) for spheres, translation and rotation (SPEC 3.1).

One step from t to t + Δt, with a(t) known:
  V ← V + a(t) Δt/2,  ω ← ω + M(t)/I_p Δt/2        (``half_kick``)
  P ← P + V Δt,        θ_acc ← θ_acc + ω Δt        (drift; with the kick above: ``kick_and_drift``)
  forces at t + Δt: external loads plus the components' (bonds use the increments V Δt, ω Δt)
  V ← V + a(t+Δt) Δt/2, ω ← ω + M(t+Δt)/I_p Δt/2   (``half_kick``)
Spheres have isotropic inertia, so orientations are only accumulated rotation
increments. A fixed DOF is held at its prescribed velocity after every kick.
"""
from __future__ import annotations

import numpy as np
from numba import prange

from .threads import serial_and_parallel

#: Threaded integration from this many particles on (a round figure: these kernels do little work
#: per particle, so for small scenes starting the threads would cost more than it saves).
PARALLEL_PARTICLES = 5000


def _half_kick(velocities, angular_velocities, forces, moments, masses, rotary_inertias,
               fixed, prescribed_velocity, half_step):
    """V += F/m · Δt/2, ω += M/I_p · Δt/2 in place; fixed DOFs take their prescribed velocity."""
    for i in prange(velocities.shape[0]):
        inverse_mass = half_step / masses[i]
        inverse_inertia = half_step / rotary_inertias[i]
        for a in range(3):
            velocities[i, a] = (prescribed_velocity[i, a] if fixed[i, a]
                                else velocities[i, a] + forces[i, a] * inverse_mass)
            angular_velocities[i, a] = (prescribed_velocity[i, 3 + a] if fixed[i, 3 + a]
                                        else angular_velocities[i, a] + moments[i, a] * inverse_inertia)


def _kick_and_drift(velocities, angular_velocities, forces, moments, masses, rotary_inertias, fixed,
                    prescribed_velocity, positions, accumulated_rotations, external_force, time_step):
    """The half kick by Δt/2 (as ``_half_kick``), then the drift P += V Δt, θ_acc += ω Δt, particle
    by particle in one pass (each particle's data is read once). The loads, spent, are then set
    to the external ones (``external_force``), where the next force evaluation starts. (The kick
    is written out in both kernels: an inlined helper taking the arrays made the serial one slower.)"""
    half_step = 0.5 * time_step
    for i in prange(velocities.shape[0]):
        inverse_mass = half_step / masses[i]
        inverse_inertia = half_step / rotary_inertias[i]
        for a in range(3):
            velocity = (prescribed_velocity[i, a] if fixed[i, a]
                        else velocities[i, a] + forces[i, a] * inverse_mass)
            spin = (prescribed_velocity[i, 3 + a] if fixed[i, 3 + a]
                    else angular_velocities[i, a] + moments[i, a] * inverse_inertia)
            velocities[i, a] = velocity
            angular_velocities[i, a] = spin
            positions[i, a] += velocity * time_step
            accumulated_rotations[i, a] += spin * time_step
            forces[i, a] = external_force[i, a]
            moments[i, a] = external_force[i, 3 + a]


half_kick_serial, half_kick_parallel = serial_and_parallel(_half_kick)
kick_and_drift_serial, kick_and_drift_parallel = serial_and_parallel(_kick_and_drift)


def kinetic_energy(state) -> float:
    """Σ ½ m V² + ½ I_p ω² [J] (by einsum, not a BLAS dot: right after the threaded kernels a
    threaded BLAS dot contends with their spinning threads)."""
    return float(0.5 * (np.einsum("i,ij,ij->", state.masses, state.velocities, state.velocities)
                        + np.einsum("i,ij,ij->", state.rotary_inertias, state.angular_velocities,
                                    state.angular_velocities)))


def linear_momentum(state) -> np.ndarray:
    """Σ m V [kg m/s]."""
    return state.masses @ state.velocities


def angular_momentum(state, origin=(0.0, 0.0, 0.0)) -> np.ndarray:
    """Σ (P − O) × m V + I_p ω [kg m²/s] about ``origin``."""
    arm = state.positions - np.asarray(origin, float)
    return (np.cross(arm, state.masses[:, None] * state.velocities).sum(axis=0)
            + state.rotary_inertias @ state.angular_velocities)


class Gravity:
    """Physics component: body force m g on every particle [N]; g in m/s²."""

    name = "gravity"

    def __init__(self, acceleration=(0.0, 0.0, -9.81)):
        self.acceleration = np.asarray(acceleration, float).reshape(3)
        if not np.isfinite(self.acceleration).all():
            raise ValueError(f"gravity must be finite, got {acceleration!r}")

    def add_forces(self, state, dt, forces, moments):
        forces += state.masses[:, None] * self.acceleration
