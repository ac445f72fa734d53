"""Rigid grips (an actuator, as a LAMMPS fix) and the measurements between them: direct tension.

The particles whose centres lie within the grip depth g of a specimen's end faces (z) are the
grips: every degree of freedom of theirs is held, the bottom grip moving at −v and the top one
at +v along z, v = ε̇ L/2 with L = h₀ − 2 g the free length between the grips' inner faces
(so the free part is stretched at about ε̇). The other particles start on the velocity field
of a uniform stretch between the grips (``hold_grips``): a bar stretched at a constant rate
that way is in dynamic equilibrium, so no start-up wave runs through the specimen.

Measurements (``GripRig``; compression counts negative here, tension positive):

- grip forces T_top = −Σ F_z over the top grip, T_bottom = Σ F_z over the bottom one (the
  engine's resultant on a held particle is minus what the grip exerts), σ = (T_top + T_bottom)/(2 A)
  (``measurements.platen_stress``, A the section: π D²/4 or D²);
- the free part is cut into slices about one mean particle diameter thick; ū_k is the mean z
  displacement of slice k, z̄_k its initial mean z; the grips are the first and last points of
  this profile, at their inner faces (the part of a grip beyond its face does not stretch);
- gauge strain ε_g = (ū_b − ū_a)/(z̄_b − z̄_a), a and b the slices nearest to z_m ∓ L_g/2
  (an extensometer away from the grips);
- crack opening w = Σ_k (Δū_k − ε_el Δz̄_k) over the gaps between neighbouring slices, with
  ε_el = median_k Δū_k/Δz̄_k the strain of the uncracked slices: the grip separation less the
  elastic stretch, so w ≈ 0 before cracking and the opening of the crack(s) after; the crack
  lies in the gap of the largest excess Δū_k − ε_el Δz̄_k (its height is ``crack_z_m``);
- the quasi-static indicator q = E_k/W (``rate.ActuatorWork``), W the work of the grips:
  the trapezoid of T_top over the top grip's mean z and of T_bottom over minus the bottom
  grip's mean z, summed over the samples (E_k includes the grips' own ½ m v²).
"""
from __future__ import annotations

import numpy as np

from ..integrate import kinetic_energy
from ..measurements import platen_stress
from .rate import ActuatorWork
from .rigs import loaded_area

#: Series columns of a grip test (besides step, time).
SERIES_COLUMNS = ("grip_strain", "gauge_strain", "stress_pa", "crack_opening_m", "crack_z_m", "top_force_n",
                  "bottom_force_n", "broken_tension", "broken_compression", "broken_shear", "intact_bonds",
                  "kinetic_energy_j", "quasi_static_indicator")


def mean_diameter(p) -> float:
    """2 r_av of the scene's radii [m]."""
    return p.radius_min_m + p.radius_max_m


def grip_layout(state, p, grip_depth_m=None, gauge_fraction=0.5) -> dict:
    """The particle sets of the grips, the slices and the gauge (JSON).

    ``grip_depth_m``: g (default one mean particle diameter); ``gauge_fraction``: L_g / L.
    ValueError when a grip holds no particle, the grips leave no free length, or a slice is empty.
    """
    z, r = state.positions[:, 2], state.radii
    depth = mean_diameter(p) if grip_depth_m is None else float(grip_depth_m)
    if not (np.isfinite(depth) and depth > 0):
        raise ValueError(f"grip depth = {depth!r} m must be a positive number")
    if not 0.0 < gauge_fraction <= 1.0:
        raise ValueError(f"gauge fraction = {gauge_fraction!r} must lie in (0, 1]")
    bottom_face, top_face = float(np.min(z - r)), float(np.max(z + r))
    inner_bottom, inner_top = bottom_face + depth, top_face - depth
    free_length = inner_top - inner_bottom
    if free_length < 3.0 * mean_diameter(p):
        raise ValueError(f"grip depth {depth:g} m leaves a free length of {free_length:g} m between the grips of "
                         f"a {top_face - bottom_face:g} m specimen; give at most "
                         f"{0.5 * (top_face - bottom_face - 3 * mean_diameter(p)):g} m")
    bottom = np.flatnonzero(z <= inner_bottom)
    top = np.flatnonzero(z >= inner_top)
    free = np.flatnonzero((z > inner_bottom) & (z < inner_top))
    n_slices = max(3, int(round(free_length / mean_diameter(p))))
    edges = np.linspace(inner_bottom, inner_top, n_slices + 1)
    which = np.clip(np.searchsorted(edges, z[free], side="right") - 1, 0, n_slices - 1)
    slices = [free[which == k] for k in range(n_slices)]
    empty = [k for k, chosen in enumerate(slices) if len(chosen) == 0]
    if len(bottom) == 0 or len(top) == 0 or empty:
        raise ValueError(f"the grip depth {depth:g} m leaves an empty grip or slice {empty}: the specimen is too "
                         "coarse for grips this thin; give a larger grip depth")
    middle = 0.5 * (inner_bottom + inner_top)
    centres = 0.5 * (edges[:-1] + edges[1:])
    half = 0.5 * gauge_fraction * free_length
    a = int(np.argmin(np.abs(centres - (middle - half))))
    b = int(np.argmin(np.abs(centres - (middle + half))))
    if a == b:
        raise ValueError(f"gauge fraction {gauge_fraction:g} gives a gauge shorter than one slice; give more")
    return {"bottom_grip": bottom.tolist(), "top_grip": top.tolist(), "grip_depth_m": depth,
            "inner_faces_m": [inner_bottom, inner_top], "free_length_m": free_length,
            "slices": [chosen.tolist() for chosen in slices], "slice_edges_m": edges.tolist(),
            "gauge_slices": [a + 1, b + 1]}            # indices in the profile (grips first and last)


def grip_speed(p, layout) -> float:
    """v = ε̇ L/2 [m/s], the speed of each grip."""
    return 0.5 * p.strain_rate_per_s * layout["free_length_m"]


def hold_grips(state, p, layout):
    """Hold every DOF of the grip particles, moving them apart at ±v along z; the others start on
    the field that stretches the free part uniformly, V_z = −v + 2 v (z − z_b)/(z_t − z_b), z_b
    and z_t the centres of the bottom grip's highest and the top grip's lowest particles (the
    ends of the bonds that stretch); their other velocity components are unchanged."""
    v = grip_speed(p, layout)
    bottom, top = layout["bottom_grip"], layout["top_grip"]
    z = state.positions[:, 2]
    z_b, z_t = float(np.max(z[bottom])), float(np.min(z[top]))
    state.velocities[:, 2] = -v + 2.0 * v * (z - z_b) / (z_t - z_b)
    for grip, speed in ((bottom, -v), (top, v)):
        state.fixed[grip, :] = True
        state.prescribed_velocity[grip, :] = 0.0
        state.prescribed_velocity[grip, 2] = speed
        state.velocities[grip, :] = 0.0
        state.velocities[grip, 2] = speed
        state.angular_velocities[grip, :] = 0.0


def slice_profile(displacements, initial_z, gauge_slices):
    """(gauge strain, crack opening w [m], index of the crack gap) from the slices' mean z
    displacements ū_k and initial mean heights z̄_k (grips first and last); see the module docstring."""
    u, z0 = np.asarray(displacements, float), np.asarray(initial_z, float)
    a, b = gauge_slices
    gauge = (u[b] - u[a]) / (z0[b] - z0[a])
    gaps, spacings = np.diff(u), np.diff(z0)
    elastic = float(np.median(gaps / spacings))
    excess = gaps - elastic * spacings
    return float(gauge), float(np.sum(excess)), int(np.argmax(excess))


class GripRig:
    """The two grips of ``grip_layout`` and the measurements between them (the module docstring),
    with the work the grips did (``work``, ``rate.ActuatorWork``)."""

    walls = ()

    def __init__(self, state, p, layout, initial_positions):
        self.state, self.parameters, self.layout = state, p, layout
        self.contacts = self.engine = None      # set by the runner once the engine is built
        self.area = loaded_area(p)
        self.bottom = np.asarray(layout["bottom_grip"], np.int64)
        self.top = np.asarray(layout["top_grip"], np.int64)
        self.groups = [self.bottom] + [np.asarray(k, np.int64) for k in layout["slices"]] + [self.top]
        z0 = np.asarray(initial_positions, float)[:, 2]
        self.initial_positions_z = [z0[k].mean() for k in self.groups]
        # the grips' profile points are their inner faces: the part of a grip beyond them does not stretch
        self.initial_z = np.array([layout["inner_faces_m"][0]] + [z0[k].mean() for k in self.groups[1:-1]]
                                  + [layout["inner_faces_m"][1]])
        self.free_length = float(layout["free_length_m"])
        self.gauge_slices = tuple(layout["gauge_slices"])
        self.gap_z = 0.5 * (self.initial_z[:-1] + self.initial_z[1:])
        self.inner_faces = tuple(layout["inner_faces_m"])
        self._profile = (-1, None)
        self.work = ActuatorWork((lambda: (self.forces()[0], float(self.state.positions[self.top, 2].mean())),
                                  lambda: (self.forces()[1], -float(self.state.positions[self.bottom, 2].mean()))))

    def displacements(self) -> np.ndarray:
        """ū_k of the grips and slices [m]."""
        z = self.state.positions[:, 2]
        return np.array([z[k].mean() - z0 for k, z0 in zip(self.groups, self.initial_positions_z)])

    def strain(self) -> float:
        """Grip strain δ/L (what the stop rule follows: it grows at ε̇ whatever the specimen does)."""
        z = self.state.positions[:, 2]
        delta = (z[self.top].mean() - self.initial_positions_z[-1]) - (z[self.bottom].mean() - self.initial_positions_z[0])
        return float(delta / self.free_length)

    def forces(self) -> tuple:
        """(T_top, T_bottom) [N], tensile positive."""
        forces = self.engine.forces
        return float(-np.sum(forces[self.top, 2])), float(np.sum(forces[self.bottom, 2]))

    def stress(self) -> float:
        """σ = (T_top + T_bottom)/(2 A) [Pa], tension positive."""
        return platen_stress(*self.forces(), self.area)

    def profile(self) -> tuple:
        """(gauge strain, crack opening [m], crack height z [m]) now (computed once a step)."""
        if self._profile[0] != self.state.step:
            gauge, opening, gap = slice_profile(self.displacements(), self.initial_z, self.gauge_slices)
            self._profile = (self.state.step, (gauge, opening, float(self.gap_z[gap])))
        return self._profile[1]

    def quantities(self, labels=None) -> dict:
        """Series columns → f(engine) for ``RunOutput`` (``SERIES_COLUMNS``)."""
        state = self.state

        def broken(mode):
            return lambda engine: int(np.count_nonzero(state.bond_break_mode == mode))

        return {"grip_strain": lambda engine: self.strain(), "gauge_strain": lambda engine: self.profile()[0],
                "stress_pa": lambda engine: self.stress(), "crack_opening_m": lambda engine: self.profile()[1],
                "crack_z_m": lambda engine: self.profile()[2], "top_force_n": lambda engine: self.forces()[0],
                "bottom_force_n": lambda engine: self.forces()[1],
                "broken_tension": broken(1), "broken_compression": broken(2), "broken_shear": broken(3),
                "intact_bonds": lambda engine: int(np.count_nonzero(state.bond_intact)),
                "kinetic_energy_j": lambda engine: kinetic_energy(state),
                "quasi_static_indicator": lambda engine: self.work.indicator(state)}
