"""Global non-viscous (Cundall) damping (SPEC 3.5).

Per particle and DOF: F_d,i = −ι_d |F_i| sign(V_i), M_d,i = −ι_d |M_i| sign(ω_i),
with F, M the resultant on the particle; ι_d ∈ [0, 1). It acts on the resultant,
so the engine runs it after every other component.
"""
from __future__ import annotations

from numba import njit


@njit(cache=True)
def add_cundall_damping(forces, moments, velocities, angular_velocities, coefficient):
    """F += −ι |F| sign(V), M += −ι |M| sign(ω) in place (sign(0) = 0)."""
    for i in range(forces.shape[0]):
        for a in range(3):
            v = velocities[i, a]
            if v > 0.0:
                forces[i, a] -= coefficient * abs(forces[i, a])
            elif v < 0.0:
                forces[i, a] += coefficient * abs(forces[i, a])
            w = angular_velocities[i, a]
            if w > 0.0:
                moments[i, a] -= coefficient * abs(moments[i, a])
            elif w < 0.0:
                moments[i, a] += coefficient * abs(moments[i, a])


class CundallDamping:
    """Physics component: Cundall's local damping with coefficient ι_d ∈ [0, 1)."""

    name = "damping"
    acts_on_resultant = True

    def __init__(self, coefficient):
        if not 0.0 <= coefficient < 1.0:
            raise ValueError(f"damping coefficient must lie in [0, 1), got {coefficient!r}")
        self.coefficient = float(coefficient)

    def add_forces(self, state, dt, forces, moments):
        add_cundall_damping(forces, moments, state.velocities, state.angular_velocities, self.coefficient)
