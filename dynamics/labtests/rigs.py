"""Actuators of the laboratory tests (as LAMMPS fixes): the platen rig, bearing strips, the fixed support.

``make_platens`` closes two rigid planes on a specimen at the strain rate, or two bearing
strips (``StripWall``, EN 12390-6) on a disc; ``PlatenRig`` carries them with the SPEC 4.3
measurements between them (σ, ε, the radial strain of surface pairs and of the surface band);
``support_plane`` is the fixed rigid plane a specimen lies on.
"""
from __future__ import annotations

import numpy as np

from ..integrate import kinetic_energy
from ..measurements import (axial_strain, choose_radial_pairs, choose_surface_band, lateral_strain,
                            mean_pair_distance, platen_stress)
from ..scene import SceneParameters
from ..walls import PlaneWall
from .rate import AdaptiveRate, platen_work

#: Column names of the series written by a platen test (besides step, time).
SERIES_COLUMNS = ("axial_strain", "stress_pa", "radial_strain", "radial_strain_fit", "top_force_n", "bottom_force_n",
                  "broken_tension", "broken_compression", "broken_shear", "intact_bonds",
                  "load_carrying_contacts", "kinetic_energy_j", "quasi_static_indicator")


def loaded_area(p: SceneParameters) -> float:
    """Area of the platen-loaded section [m²]: π D²/4 (cylinder), D² (prism), D t (disc, the
    projected area used only to report a nominal stress; the splitting strength is 2P/(π D t))."""
    if p.shape == "cylinder":
        return np.pi * p.diameter_m**2 / 4.0
    return p.diameter_m * (p.diameter_m if p.shape == "prism" else p.height_m)


def platen_material(p: SceneParameters) -> dict:
    """The ``PlaneWall`` material of the platens and supports (the scene's ``platen_*`` keys)."""
    return dict(youngs_modulus=p.platen_youngs_modulus_pa, poisson_ratio=p.platen_poisson_ratio,
                restitution=p.platen_restitution, sliding_friction=p.platen_sliding_friction)


class StripWall(PlaneWall):
    """A bearing strip of width b (EN 12390-6): the rigid plane of ``PlaneWall``, touching only the
    particles whose centres lie within b/2 of its centre line, |(P − P₀)·â| ≤ b/2, â (``across``)
    the direction across the strip (the centre line runs through ``point`` along n̂ × â).

    A sphere meets a plane at the foot of the perpendicular from its centre, so this is the
    contact with a strip of that width (its edges are not rounded off: a sphere whose centre lies
    outside the width does not touch it).
    """

    def __init__(self, point, normal, width_m, across=(1.0, 0.0, 0.0), velocity=(0.0, 0.0, 0.0), **material):
        super().__init__(point, normal, velocity, **material)
        if not (np.isfinite(width_m) and width_m > 0):
            raise ValueError(f"wall {self.name!r}: strip width must be a positive number of metres; got {width_m!r}")
        across = np.asarray(across, float).reshape(3)
        across = across - (across @ self.normal) * self.normal
        if not np.linalg.norm(across) > 0:
            raise ValueError(f"wall {self.name!r}: the direction across the strip must not be the normal")
        self.width = float(width_m)
        self.across = across / np.linalg.norm(across)

    def _geometry(self, positions, radii):
        touching, normals, overlaps = super()._geometry(positions, radii)
        inside = np.abs((positions[touching] - self.point) @ self.across) <= 0.5 * self.width
        return touching[inside], normals, overlaps[inside]


def make_platens(state, p: SceneParameters, height_m=None, strip=None):
    """Bottom and top ``PlaneWall`` touching the lowest and highest particle surfaces (z), closing at ε̇ h₀.

    ``height_m``: h₀ when resuming (the walls' positions then come from the checkpoint);
    ``strip``: {"width_m", "centre_x_m"} for bearing strips (``StripWall``, across x) instead of platens.
    Returns ``(bottom, top, h₀ [m])``.
    """
    z, r = state.positions[:, 2], state.radii
    bottom_z, top_z = float(np.min(z - r)), float(np.max(z + r))
    height = top_z - bottom_z if height_m is None else float(height_m)
    speed = 0.5 * p.strain_rate_per_s * height
    centre = state.positions[:, :2].mean(axis=0)
    material = platen_material(p)
    if strip is not None:
        centre[0] = strip["centre_x_m"]
        return (StripWall((centre[0], centre[1], bottom_z), (0, 0, 1), strip["width_m"], velocity=(0, 0, speed),
                          name="bottom_strip", **material),
                StripWall((centre[0], centre[1], top_z), (0, 0, -1), strip["width_m"], velocity=(0, 0, -speed),
                          name="top_strip", **material), height)
    bottom = PlaneWall((centre[0], centre[1], bottom_z), (0, 0, 1), (0, 0, speed), name="bottom_platen", **material)
    top = PlaneWall((centre[0], centre[1], top_z), (0, 0, -1), (0, 0, -speed), name="top_platen", **material)
    return bottom, top, height


def support_plane(state, p: SceneParameters, particles):
    """The fixed rigid plane under ``particles`` (at their lowest surface, z), named ``support``."""
    bottom = float(np.min(state.positions[particles, 2] - state.radii[particles]))
    centre = state.positions[particles, :2].mean(axis=0)
    return PlaneWall((centre[0], centre[1], bottom), (0, 0, 1), name="support", **platen_material(p))


def platen_layout(state, p: SceneParameters) -> dict:
    """The particle sets of the platen measurements (JSON): h₀, 4 radial pairs at mid-height and
    their mean distance, the surface band of the middle third (none on a disc)."""
    height = float(np.max(state.positions[:, 2] + state.radii) - np.min(state.positions[:, 2] - state.radii))
    pairs = choose_radial_pairs(state.positions, state.radii)
    surface = None if p.shape == "disc" else choose_surface_band(state.positions, state.radii, p.shape)
    return {"height_m": height, "radial_pairs": pairs.tolist(),
            "radial_distance_m": mean_pair_distance(state.positions, pairs),
            "surface_particles": None if surface is None else surface.tolist()}


class PlatenRig:
    """Two platens closing on a specimen and the measurements of SPEC 4.3 between them, with the
    work they did and the quasi-static indicator (``work``, ``rate.ActuatorWork``) and, when the scene's
    ``adaptive_rate_factor`` exceeds 1, the adaptive rate (``rate``, ``rate.AdaptiveRate``; else None)."""

    def __init__(self, state, p: SceneParameters, layout: dict, initial_positions):
        self.state, self.parameters = state, p
        self.bottom, self.top, _ = make_platens(state, p, layout["height_m"], layout.get("strip"))
        self.walls = (self.bottom, self.top)
        self.work = platen_work(self.top, self.bottom)
        self.rate = (AdaptiveRate(self, p.adaptive_rate_factor, p.quasi_static_tolerance)
                     if p.adaptive_rate_factor > 1.0 else None)
        self.contacts = None                    # set by the runner once the engine is built
        self.height = float(layout["height_m"])
        self.area = loaded_area(p)
        self.radial_pairs = np.asarray(layout["radial_pairs"], np.int64)
        self.radial_distance = float(layout["radial_distance_m"])
        surface = layout["surface_particles"]
        self.surface = None if surface is None else np.asarray(surface, np.int64)
        self.surface_positions = None if surface is None else np.asarray(initial_positions, float)[self.surface]

    def strain(self) -> float:
        """ε = (h₀ − h)/h₀ (SPEC 4.3)."""
        return float(axial_strain(self.height, self.top.point[2], self.bottom.point[2],
                                  self.top.max_overlap, self.bottom.max_overlap))

    def stress(self) -> float:
        """σ = (F_top + F_bottom)/(2 A) [Pa], compressive forces on the platens (SPEC 4.3)."""
        return platen_stress(self.top.normal_force, self.bottom.normal_force, self.area)

    def radial_strain(self) -> float:
        """ε_r = (D̄ − D̄₀)/D̄₀ (SPEC 4.3), positive for expansion."""
        return (mean_pair_distance(self.state.positions, self.radial_pairs) - self.radial_distance) / self.radial_distance

    def radial_strain_fit(self) -> float:
        """Least-squares lateral strain of the surface particles of the middle third
        (``measurements.lateral_strain``); NaN for a disc."""
        if self.surface is None:
            return float("nan")
        return lateral_strain(self.surface_positions, self.state.positions[self.surface])

    def quantities(self, labels=None) -> dict:
        """Series columns → f(engine) for ``RunOutput`` (see ``SERIES_COLUMNS``)."""
        state = self.state

        def broken(mode):
            return lambda engine: int(np.count_nonzero(state.bond_break_mode == mode))

        return {"axial_strain": lambda engine: self.strain(), "stress_pa": lambda engine: self.stress(),
                "radial_strain": lambda engine: self.radial_strain(),
                "radial_strain_fit": lambda engine: self.radial_strain_fit(),
                "top_force_n": lambda engine: self.top.normal_force,
                "bottom_force_n": lambda engine: self.bottom.normal_force,
                "broken_tension": broken(1), "broken_compression": broken(2), "broken_shear": broken(3),
                "intact_bonds": lambda engine: int(np.count_nonzero(state.bond_intact)),
                "load_carrying_contacts": lambda engine: int(self.contacts.load_carrying_contacts),
                "kinetic_energy_j": lambda engine: kinetic_energy(state),
                "quasi_static_indicator": lambda engine: self.work.indicator(state)}
