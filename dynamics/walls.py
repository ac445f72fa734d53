"""Rigid walls: planes with a prescribed velocity (platens), a cylindrical mould and rollers (SPEC 3, 3.4, 4.2).

A particle touches a wall when its overlap δ_n = r − (distance from the centre to the
wall surface) is positive. The contact obeys the Hertz–Mindlin law of
``dynamics.contacts.hertz_mindlin_law`` with the wall as body B: r* = r (wall r → ∞),
m* = m (wall mass → ∞), 1/E* = (1−ν²)/E + (1−ν_w²)/E_w (E_w = inf: rigid), lever arm
r − δ_n, relative velocity = wall velocity − particle contact-point velocity.

Each wall records, every step, the total force the particles exert on it (N), the
largest overlap (m, for h = gap + max overlaps, SPEC 4.3) and the number of contacts.
"""
from __future__ import annotations

import math

import numba
import numpy as np

from .state import poisson_ratio_outside
from .contacts import (check_particles_unchanged, cross, damping_ratio, effective_shear_modulus,
                       effective_youngs_modulus, hertz_mindlin_law, rolling_resistance, row)


@numba.njit(cache=True)
def _wall_forces(touching, normals, overlaps, wall_velocity, velocities, angular_velocities, radii,
                 masses, youngs_modulus, poisson_ratio, type_id, wall_youngs, wall_poisson, damping,
                 friction, rolling, tangential_displacement, dt, forces, moments):
    """Add wall contact forces for the ``touching`` particles; returns the force on the wall (3,)."""
    wall_force = np.zeros(3)
    for q in range(touching.shape[0]):
        i = touching[q]
        normal = row(normals, q if normals.shape[0] > 1 else 0)
        overlap = overlaps[q]
        lever = radii[i] - overlap
        spin = cross(row(angular_velocities, i), normal)
        relative_velocity = (wall_velocity[0] - (velocities[i, 0] + lever * spin[0]),
                             wall_velocity[1] - (velocities[i, 1] + lever * spin[1]),
                             wall_velocity[2] - (velocities[i, 2] + lever * spin[2]))
        e, nu = youngs_modulus[i], poisson_ratio[i]
        youngs_star = effective_youngs_modulus(e, nu, wall_youngs, wall_poisson)
        shear_star = effective_shear_modulus(e, nu, wall_youngs, wall_poisson)
        t = type_id[i]
        normal_force, tangential_force, displacement = hertz_mindlin_law(
            overlap, normal, relative_velocity, row(tangential_displacement, i), youngs_star, shear_star,
            radii[i], masses[i], damping[t], friction[t], dt)
        moment = cross(normal, tangential_force)
        torque = rolling_resistance(rolling[t], normal_force, radii[i], row(angular_velocities, i))
        for k in range(3):
            force_on_wall = normal_force * normal[k] + tangential_force[k]
            forces[i, k] -= force_on_wall
            wall_force[k] += force_on_wall
            moments[i, k] += -lever * moment[k] + torque[k]
            tangential_displacement[i, k] = displacement[k]
    return wall_force


@numba.njit(cache=True)
def _plane_contacts(positions, radii, point, normal, scratch_indices, scratch_overlaps):
    """The particles that overlap the plane, δ_n = r − (P − P₀)·n̂ > 0: (indices, δ_n [m]).

    One pass over the particles into the (n,) scratch arrays, of which the touching few are copied."""
    count = 0
    for i in range(positions.shape[0]):
        overlap = radii[i] - ((positions[i, 0] - point[0]) * normal[0] + (positions[i, 1] - point[1]) * normal[1]
                              + (positions[i, 2] - point[2]) * normal[2])
        if overlap > 0.0:
            scratch_indices[count] = i
            scratch_overlaps[count] = overlap
            count += 1
    return scratch_indices[:count].copy(), scratch_overlaps[:count].copy()


@numba.njit(cache=True)
def _cylinder_overlaps(positions, radii, axis_point, axis_direction, radius):
    """δ_n = ρ + r − R and the outward radial unit vectors (zero on the axis) for every particle."""
    n = positions.shape[0]
    overlaps = np.empty(n)
    radial = np.zeros((n, 3))
    for i in range(n):
        relative = (positions[i, 0] - axis_point[0], positions[i, 1] - axis_point[1], positions[i, 2] - axis_point[2])
        along = relative[0] * axis_direction[0] + relative[1] * axis_direction[1] + relative[2] * axis_direction[2]
        d2 = 0.0
        for k in range(3):
            radial[i, k] = relative[k] - along * axis_direction[k]
            d2 += radial[i, k] ** 2
        distance = math.sqrt(d2)
        overlaps[i] = distance + radii[i] - radius
        if distance > 0.0:
            for k in range(3):
                radial[i, k] /= distance
    return overlaps, radial


@numba.njit(cache=True)
def _roller_contacts(positions, radii, axis_point, axis_direction, radius, scratch_indices, scratch_overlaps,
                     scratch_normals):
    """The particles that overlap a cylinder from outside, δ_n = R + r − ρ > 0: (indices, unit
    normals from the particle to the axis, δ_n [m]); one pass into the (n,) scratch arrays."""
    count = 0
    for i in range(positions.shape[0]):
        relative = (positions[i, 0] - axis_point[0], positions[i, 1] - axis_point[1], positions[i, 2] - axis_point[2])
        along = relative[0] * axis_direction[0] + relative[1] * axis_direction[1] + relative[2] * axis_direction[2]
        radial = (relative[0] - along * axis_direction[0], relative[1] - along * axis_direction[1],
                  relative[2] - along * axis_direction[2])
        distance = math.sqrt(radial[0] ** 2 + radial[1] ** 2 + radial[2] ** 2)
        overlap = radius + radii[i] - distance
        if overlap > 0.0 and distance > 0.0:
            scratch_indices[count] = i
            scratch_overlaps[count] = overlap
            for k in range(3):
                scratch_normals[count, k] = -radial[k] / distance
            count += 1
    return scratch_indices[:count].copy(), scratch_normals[:count].copy(), scratch_overlaps[:count].copy()


@numba.njit(cache=True)
def _clear_history_except(tangential_displacement, touching, previous, keep):
    """Zero δ_t of the particles in ``previous`` (the only ones that may hold one) that are not in
    ``touching``: a contact that ended forgets its history. ``keep`` (n,) is False on entry and exit."""
    for i in touching:
        keep[i] = True
    for i in previous:
        if not keep[i]:
            for k in range(3):
                tangential_displacement[i, k] = 0.0
    for i in touching:
        keep[i] = False


def _per_type(value, n_types, what):
    """A scalar or a (k,) array indexed by particle type → (k,) float array."""
    array = np.asarray(value, float)
    if array.ndim == 0:
        return np.full(n_types, float(array))
    if array.ndim != 1 or len(array) < n_types:
        raise ValueError(f"{what} must be a scalar or one value per particle type ({n_types}); "
                         f"got shape {array.shape}")
    return array


def _finite_vector(vector, what):
    vector = np.asarray(vector, float).reshape(3).copy()
    if not np.all(np.isfinite(vector)):
        raise ValueError(f"{what} must be finite; got {vector.tolist()}")
    return vector


def _unit(vector, what):
    vector = np.asarray(vector, float).reshape(3)
    length = np.linalg.norm(vector)
    if not np.isfinite(length) or length == 0:
        raise ValueError(f"{what} must be a finite non-zero 3-vector; got {vector.tolist()}")
    return vector / length


class _Record:
    """Growable per-step record of one wall: time (s), force (N, 3), max overlap (m), contacts."""

    def __init__(self):
        self._data = np.zeros((0, 6))
        self._length = 0

    def append(self, time, force, max_overlap, contacts):
        if self._length == len(self._data):
            grown = np.zeros((max(1024, 2 * len(self._data)), 6))
            grown[: self._length] = self._data[: self._length]
            self._data = grown
        self._data[self._length] = (time, *force, max_overlap, contacts)
        self._length += 1

    def arrays(self):
        data = self._data[: self._length]
        return {"time": data[:, 0].copy(), "force": data[:, 1:4].copy(),
                "max_overlap": data[:, 4].copy(), "contacts": data[:, 5].astype(np.int64)}

    def load(self, arrays):
        time = np.asarray(arrays["time"], float)
        self._data = np.column_stack([time, np.asarray(arrays["force"], float).reshape(-1, 3),
                                      np.asarray(arrays["max_overlap"], float), np.asarray(arrays["contacts"], float)])
        self._length = len(time)


class _Wall:
    """Common part of the walls: material, contact history, force record."""

    name = "wall"

    def __init__(self, youngs_modulus, poisson_ratio, restitution, sliding_friction, rolling_friction, name):
        if not (youngs_modulus > 0):
            raise ValueError(f"wall {name!r}: youngs_modulus must be > 0 (inf for rigid); got {youngs_modulus}")
        if poisson_ratio_outside(poisson_ratio).size:
            raise ValueError(f"wall {name!r}: poisson_ratio must lie in (−1, 0.5); got {poisson_ratio}")
        self.name = name
        self.youngs_modulus = float(youngs_modulus)
        self.poisson_ratio = float(poisson_ratio)
        self.restitution = restitution
        self.sliding_friction = sliding_friction
        self.rolling_friction = rolling_friction
        damping_ratio(restitution)   # validates now, with the wall's name in the traceback
        self._tables = None
        self._tangential_displacement = None
        self._pending = None
        self._touching = (np.zeros(0, np.int64), np.zeros(0))
        self.velocity = np.zeros(3)     #: wall velocity (m/s)
        self._record = _Record()
        self.force = np.zeros(3)        #: force of the particles on the wall in the last step (N)
        self.max_overlap = 0.0          #: largest particle overlap with the wall in the last step (m)
        self.contacts = 0               #: number of particles touching the wall in the last step

    def _geometry(self, positions, radii):
        """(touching indices, unit normals from particle to wall (one row each, or a single row
        shared by all), overlaps) — per wall type."""
        raise NotImplementedError

    def _prepare(self, state):
        n = len(state.radii)
        n_types = int(np.max(state.type_id)) + 1 if n else 1
        friction = _per_type(self.sliding_friction, n_types, f"wall {self.name!r}: sliding_friction")
        rolling = _per_type(self.rolling_friction, n_types, f"wall {self.name!r}: rolling_friction")
        for what, values in (("sliding_friction", friction), ("rolling_friction", rolling)):
            if np.any(~np.isfinite(values)) or np.any(values < 0):
                raise ValueError(f"wall {self.name!r}: {what} must be finite and ≥ 0; got {values.tolist()}")
        restitution = _per_type(self.restitution, n_types, f"wall {self.name!r}: restitution")
        self._tables = (damping_ratio(restitution), friction, rolling)
        if self._tangential_displacement is None or len(self._tangential_displacement) != n:
            self._tangential_displacement = np.zeros((n, 3))
        if self._pending is not None:
            particles, values = self._pending
            if len(particles) and (particles.min() < 0 or particles.max() >= n):
                raise ValueError(f"wall {self.name!r}: history names particle {int(particles.max())} "
                                 f"but the state has {n}")
            self._tangential_displacement[:] = 0.0
            self._tangential_displacement[particles] = values
            self._pending = None
        # the particles whose δ_t may be nonzero (those touching at the last step), and a scratch mask
        self._with_history = np.flatnonzero(np.any(self._tangential_displacement != 0.0, axis=1))
        self._keep = np.zeros(n, np.bool_)

    def add_forces(self, state, dt, forces, moments):
        """Add wall contact forces (N) and moments (N m); record the force on the wall."""
        if self._tables is None:
            self._prepare(state)
        check_particles_unchanged(state, len(self._tangential_displacement), len(self._tables[0]),
                                  f"wall {self.name!r}")
        touching, normals, overlaps = self._geometry(state.positions, state.radii)
        history = self._tangential_displacement
        _clear_history_except(history, touching, self._with_history, self._keep)
        self._with_history = touching
        damping, friction, rolling = self._tables
        force = _wall_forces(touching, normals, overlaps, np.asarray(self.velocity, float), state.velocities,
                             state.angular_velocities, state.radii, state.masses, state.youngs_modulus,
                             state.poisson_ratio, np.asarray(state.type_id, np.int64), self.youngs_modulus,
                             self.poisson_ratio, damping, friction, rolling, history, float(dt), forces, moments)
        self.force = force
        self.max_overlap = float(overlaps.max()) if len(overlaps) else 0.0
        self.contacts = len(touching)
        self._touching = (touching, overlaps)
        if dt > 0:          # the engine's initial evaluation (Δt = 0) is not a step
            self._record.append(state.time, force, self.max_overlap, self.contacts)

    def elastic_energy(self, state):
        """Σ 8/15 E* √r δ_n^{5/2} over the particles touching the wall in the last step (J)."""
        touching, overlaps = self._touching
        youngs_star = effective_youngs_modulus(state.youngs_modulus[touching], state.poisson_ratio[touching],
                                               self.youngs_modulus, self.poisson_ratio)
        return float(np.sum(8.0 / 15.0 * youngs_star * np.sqrt(state.radii[touching]) * overlaps**2.5))

    @property
    def record(self):
        """Per-step arrays: time (s), force (N, (k, 3)), max_overlap (m), contacts."""
        return self._record.arrays()

    def get_history(self):
        """Checkpoint arrays: touching particles' δ_t, the wall position and the force record."""
        history = self._tangential_displacement
        if history is None:
            particles = np.zeros(0, np.int64)
            values = np.zeros((0, 3))
        else:
            particles = np.flatnonzero(np.any(history != 0.0, axis=1))
            values = history[particles].copy()
        out = {"particles": particles, "tangential_displacement": values, "position": self._position().copy()}
        out.update({f"record_{key}": value for key, value in self.record.items()})
        return out

    def set_history(self, history):
        """Restore ``get_history()`` arrays (needs the particle count at the next step)."""
        particles = np.asarray(history["particles"], np.int64)
        values = np.asarray(history["tangential_displacement"], float).reshape(-1, 3)
        if len(particles) != len(values):
            raise ValueError(f"wall {self.name!r}: {len(particles)} particles but {len(values)} displacements")
        self._pending = (particles, values)
        self._set_position(np.asarray(history["position"], float))
        self._record.load({key[len("record_"):]: value for key, value in history.items() if key.startswith("record_")})
        self._tables = None


class PlaneWall(_Wall):
    """Rigid plane through ``point`` (m) with unit ``normal`` pointing to the particles' side.

    ``velocity`` (m/s) is prescribed: ``before_step`` moves the plane by velocity·Δt (a platen), so
    that forces at t + Δt see the plane and the particles at the same time.
    ``normal_force`` is the compressive force of the particles on the plane (N, ≥ 0 when pressed).
    """

    def __init__(self, point, normal, velocity=(0.0, 0.0, 0.0), youngs_modulus=np.inf, poisson_ratio=0.0,
                 restitution=0.5, sliding_friction=1.0, rolling_friction=0.0, name="plane"):
        super().__init__(youngs_modulus, poisson_ratio, restitution, sliding_friction, rolling_friction, name)
        self.point = _finite_vector(point, f"wall {name!r}: point")
        self.normal = _unit(normal, f"wall {name!r}: normal")
        self.velocity = _finite_vector(velocity, f"wall {name!r}: velocity")
        self._scratch_indices, self._scratch_overlaps = np.empty(0, np.int64), np.empty(0)

    @property
    def normal_force(self):
        return float(-self.force @ self.normal)

    def _geometry(self, positions, radii):
        if len(self._scratch_indices) != len(radii):
            self._scratch_indices, self._scratch_overlaps = np.empty(len(radii), np.int64), np.empty(len(radii))
        touching, overlaps = _plane_contacts(positions, radii, self.point, self.normal, self._scratch_indices,
                                             self._scratch_overlaps)
        return touching, -self.normal.reshape(1, 3), overlaps       # one normal, particle → plane, shared

    def before_step(self, state, dt):
        """Move the plane to its position at t + Δt, point ← point + v Δt, before the particles drift there."""
        self.point += self.velocity * dt

    def _position(self):
        return self.point

    def _set_position(self, position):
        self.point = position.reshape(3).copy()


class CylinderWall(_Wall):
    """Rigid cylindrical mould (particles inside): axis through ``axis_point`` along ``axis_direction``, radius in m."""

    def __init__(self, axis_point, axis_direction, radius, youngs_modulus=np.inf, poisson_ratio=0.0,
                 restitution=0.5, sliding_friction=1.0, rolling_friction=0.0, name="cylinder"):
        super().__init__(youngs_modulus, poisson_ratio, restitution, sliding_friction, rolling_friction, name)
        self.axis_point = _finite_vector(axis_point, f"wall {name!r}: axis_point")
        self.axis_direction = _unit(axis_direction, f"wall {name!r}: axis_direction")
        if not (np.isfinite(radius) and radius > 0):
            raise ValueError(f"wall {name!r}: radius must be finite and > 0; got {radius}")
        self.radius = float(radius)

    def _geometry(self, positions, radii):
        overlaps, radial = _cylinder_overlaps(positions, radii, self.axis_point, self.axis_direction, self.radius)
        touching = np.flatnonzero(overlaps > 0)
        normals = radial[touching]
        on_axis = touching[~np.any(normals != 0.0, axis=1)]
        if len(on_axis):
            raise ValueError(f"wall {self.name!r}: particle {int(on_axis[0])} sits on the axis and is wider "
                             f"than the mould (r = {radii[on_axis[0]]} m ≥ R = {self.radius} m)")
        return touching, normals, overlaps[touching]

    def _position(self):
        return self.axis_point

    def _set_position(self, position):
        self.axis_point = position.reshape(3).copy()


class RollerWall(CylinderWall):
    """Rigid cylinder with the particles outside it (a support or loading roller): δ_n = R + r − ρ,
    ρ the distance of the particle centre from the axis; moves at the prescribed ``velocity`` (m/s)
    like a ``PlaneWall`` (``before_step``)."""

    def __init__(self, axis_point, axis_direction, radius, velocity=(0.0, 0.0, 0.0), youngs_modulus=np.inf,
                 poisson_ratio=0.0, restitution=0.5, sliding_friction=1.0, rolling_friction=0.0, name="roller"):
        super().__init__(axis_point, axis_direction, radius, youngs_modulus, poisson_ratio, restitution,
                         sliding_friction, rolling_friction, name)
        self.velocity = _finite_vector(velocity, f"wall {name!r}: velocity")
        self._scratch = (np.empty(0, np.int64), np.empty(0), np.empty((0, 3)))

    def _geometry(self, positions, radii):
        if len(self._scratch[0]) != len(radii):
            self._scratch = (np.empty(len(radii), np.int64), np.empty(len(radii)), np.empty((len(radii), 3)))
        touching, normals, overlaps = _roller_contacts(positions, radii, self.axis_point, self.axis_direction,
                                                       self.radius, *self._scratch)
        return touching, normals, overlaps

    def before_step(self, state, dt):
        """Move the axis to its position at t + Δt."""
        self.axis_point += self.velocity * dt


def mould_walls(container, **material):
    """The rigid walls of a packing mould (``dynamics.packing.Cylinder`` or ``Box``) for the DEM:
    the same geometry the packing filled — a ``CylinderWall`` with its base and top planes, or
    the six faces of the box. ``material``: the walls' keyword arguments (E, ν, restitution, …)."""
    from .packing import Box, Cylinder

    if isinstance(container, Cylinder):
        axis = np.zeros(3)
        axis["xyz".index(container.axis)] = 1.0
        return [CylinderWall(np.zeros(3), axis, container.radius, name="mould_side", **material),
                PlaneWall(np.zeros(3), axis, name="mould_base", **material),
                PlaneWall(container.height * axis, -axis, name="mould_top", **material)]
    if isinstance(container, Box):
        lower = np.array([-0.5 * container.lengths[0], -0.5 * container.lengths[1], 0.0])
        upper = lower + np.asarray(container.lengths)
        walls = []
        for k, axis in enumerate("xyz"):
            normal = np.zeros(3)
            normal[k] = 1.0
            walls.append(PlaneWall(np.where(normal > 0, lower, 0.0), normal, name=f"mould_{axis}_low", **material))
            walls.append(PlaneWall(np.where(normal > 0, upper, 0.0), -normal, name=f"mould_{axis}_high", **material))
        return walls
    raise TypeError(f"a mould is a Cylinder or a Box, got {type(container).__name__}")
