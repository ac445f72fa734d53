"""Non-bonded contacts: Hertz–Mindlin with damping and Coulomb friction (SPEC 3.4).

For two spheres A, B with overlap δ_n = r_A + r_B − |P_B − P_A| > 0 that are not joined
by an intact bond:

    1/E* = (1−ν_A²)/E_A + (1−ν_B²)/E_B            r* = r_A r_B/(r_A + r_B)
    1/G* = 2(2−ν_A)(1+ν_A)/E_A + 2(2−ν_B)(1+ν_B)/E_B   m* = m_A m_B/(m_A + m_B)
    S_n = 2 E* √(r* δ_n)        S_t = 8 G* √(r* δ_n)      β = ln e/√(ln² e + π²)
    F_n = (4/3) E* √r* δ_n^{3/2} − 2√(5/6) β̄ √(S_n m*) v_n        (β̄ = |β|)
    F_t = −S_t δ_t − 2√(5/6) β̄ √(S_t m*) v_t,   |F_t| ≤ μ_s |F_n|  (slip: δ_t = −F_t/S_t)

v_n, v_t are the normal and tangential parts of the velocity of B's contact point relative
to A's (rotation included, ω × lever arm, lever arm = distance from the centre to the
contact point). δ_t is the accumulated tangential displacement; each step it is first
turned back into the current contact plane (projected and rescaled to its length), then
incremented by v_t Δt. F_n is not clipped at zero: the small tension at the end of a damped
impact is what makes the rebound velocity ratio equal e exactly (clipping gives 0.55 for
e = 0.5). Optional rolling resistance (constant directional torque, default μ_r = 0):
M_A = −μ_r |F_n| r* ω̂_rel with ω_rel = ω_A − ω_B, M_B = −M_A.

The single-contact law ``hertz_mindlin_law`` is shared with the walls (``dynamics.walls``,
wall radius → ∞, m* = m).
"""
from __future__ import annotations

import math
from typing import NamedTuple

import numba
import numpy as np

from .neighbours import NeighbourList, sorted_difference

_DAMPING_FACTOR = 2.0 * math.sqrt(5.0 / 6.0)


def damping_ratio(restitution):
    """β̄ = |ln e|/√(ln² e + π²) for e in (0, 1] (SPEC 3.4); raises for e outside."""
    e = np.asarray(restitution, float)
    if np.any(~np.isfinite(e)) or np.any(e <= 0.0) or np.any(e > 1.0):
        bad = np.atleast_1d(e)[~((np.atleast_1d(e) > 0) & (np.atleast_1d(e) <= 1))]
        raise ValueError(f"restitution coefficient must lie in (0, 1]; got {bad.tolist()}")
    log_e = np.log(e)
    return np.abs(log_e) / np.sqrt(log_e**2 + math.pi**2)


# E* and G*: the one copy, called by the pair and wall kernels and from NumPy (scalars or arrays)
@numba.njit(cache=True, inline="always")
def effective_youngs_modulus(youngs_a, poisson_a, youngs_b, poisson_b):
    """E* from 1/E* = (1−ν_A²)/E_A + (1−ν_B²)/E_B in Pa (SPEC 3.4); E_B = inf for a rigid body."""
    return 1.0 / ((1.0 - poisson_a * poisson_a) / youngs_a + (1.0 - poisson_b * poisson_b) / youngs_b)


@numba.njit(cache=True, inline="always")
def effective_shear_modulus(youngs_a, poisson_a, youngs_b, poisson_b):
    """G* from 1/G* = 2(2−ν_A)(1+ν_A)/E_A + 2(2−ν_B)(1+ν_B)/E_B in Pa (SPEC 3.4)."""
    return 1.0 / (2.0 * (2.0 - poisson_a) * (1.0 + poisson_a) / youngs_a
                  + 2.0 * (2.0 - poisson_b) * (1.0 + poisson_b) / youngs_b)


@numba.njit(cache=True, inline="always")
def dot(a, b):
    """a · b for 3-tuples."""
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


@numba.njit(cache=True, inline="always")
def cross(a, b):
    """a × b for 3-tuples (or arrays of 3)."""
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


@numba.njit(cache=True, inline="always")
def hertz_mindlin_law(overlap, normal, relative_velocity, tangential_displacement,
                      youngs_star, shear_star, radius_star, mass_star, damping, friction, dt):
    """One contact (SPEC 3.4): returns (F_n, F_t, new δ_t) with F_t, δ_t 3-tuples.

    ``normal`` is the unit vector from A to B, ``relative_velocity`` the velocity of B's
    contact point minus A's (m/s), ``tangential_displacement`` the stored δ_t (m), all
    3-tuples; F_n n + F_t is the force on B (N), minus that on A.
    """
    root = math.sqrt(radius_star * overlap)
    normal_stiffness = 2.0 * youngs_star * root
    tangential_stiffness = 8.0 * shear_star * root
    normal_speed = dot(relative_velocity, normal)
    normal_force = (4.0 / 3.0) * youngs_star * root * overlap \
        - _DAMPING_FACTOR * damping * math.sqrt(normal_stiffness * mass_star) * normal_speed
    vx = relative_velocity[0] - normal_speed * normal[0]
    vy = relative_velocity[1] - normal_speed * normal[1]
    vz = relative_velocity[2] - normal_speed * normal[2]

    # turn the stored δ_t into the current contact plane, keeping its length; add v_t Δt
    along_normal = dot(tangential_displacement, normal)
    dx = tangential_displacement[0] - along_normal * normal[0]
    dy = tangential_displacement[1] - along_normal * normal[1]
    dz = tangential_displacement[2] - along_normal * normal[2]
    in_plane2 = dx * dx + dy * dy + dz * dz
    if in_plane2 > 0.0:
        scale = math.sqrt(dot(tangential_displacement, tangential_displacement) / in_plane2)
        dx, dy, dz = dx * scale, dy * scale, dz * scale
    dx, dy, dz = dx + vx * dt, dy + vy * dt, dz + vz * dt

    tangential_damping = _DAMPING_FACTOR * damping * math.sqrt(tangential_stiffness * mass_star)
    fx = -tangential_stiffness * dx - tangential_damping * vx
    fy = -tangential_stiffness * dy - tangential_damping * vy
    fz = -tangential_stiffness * dz - tangential_damping * vz
    magnitude2 = fx * fx + fy * fy + fz * fz
    limit = friction * abs(normal_force)
    if magnitude2 > limit * limit:      # slip: cap |F_t| and rescale δ_t to carry it with the spring
        scale = limit / math.sqrt(magnitude2)
        fx, fy, fz = fx * scale, fy * scale, fz * scale
        dx, dy, dz = -fx / tangential_stiffness, -fy / tangential_stiffness, -fz / tangential_stiffness
    return normal_force, (fx, fy, fz), (dx, dy, dz)


@numba.njit(cache=True, inline="always")
def rolling_resistance(rolling_friction, normal_force, radius_star, relative_angular_velocity):
    """Torque on A (N m, 3-tuple) of the constant directional rolling resistance, ω_rel = ω_A − ω_B."""
    speed = math.sqrt(dot(relative_angular_velocity, relative_angular_velocity))
    if rolling_friction == 0.0 or speed == 0.0:
        return (0.0, 0.0, 0.0)
    size = -rolling_friction * abs(normal_force) * radius_star / speed
    return (size * relative_angular_velocity[0], size * relative_angular_velocity[1],
            size * relative_angular_velocity[2])


@numba.njit(cache=True, inline="always")
def row(array, i):
    """Row i of an (n, 3) array as a 3-tuple."""
    return (array[i, 0], array[i, 1], array[i, 2])


@numba.njit(cache=True)
def _pair_forces(pairs, candidates, positions, velocities, angular_velocities, radii, masses,
                 youngs_modulus, poisson_ratio, type_id, damping_table, friction_table,
                 rolling_table, tangential_displacement, dt, forces, moments,
                 overlaps, normal_forces, tangential_forces):
    """Add the Hertz–Mindlin forces of the candidate pairs ``pairs[candidates]`` (those not held by
    an intact bond); update δ_t in place.

    Returns (index of the first visited pair whose centres coincide (no normal) or −1, the number
    of touching pairs, the number of those pressed together (normal force > 0)).
    """
    coincident = -1
    touching = 0
    pressed = 0
    for q in range(candidates.shape[0]):
        p = candidates[q]
        a = pairs[p, 0]
        b = pairs[p, 1]
        gx = positions[b, 0] - positions[a, 0]
        gy = positions[b, 1] - positions[a, 1]
        gz = positions[b, 2] - positions[a, 2]
        distance = math.sqrt(gx * gx + gy * gy + gz * gz)
        overlap = radii[a] + radii[b] - distance
        if distance == 0.0 and coincident < 0:
            coincident = p
        if overlap <= 0.0 or distance == 0.0:
            if overlaps[p] != 0.0 or normal_forces[p] != 0.0 or tangential_displacement[p, 0] != 0.0 \
                    or tangential_displacement[p, 1] != 0.0 or tangential_displacement[p, 2] != 0.0:
                overlaps[p] = 0.0
                normal_forces[p] = 0.0
                for k in range(3):
                    tangential_displacement[p, k] = 0.0
                    tangential_forces[p, k] = 0.0
            continue
        normal = (gx / distance, gy / distance, gz / distance)
        lever_a = radii[a] - 0.5 * overlap
        lever_b = radii[b] - 0.5 * overlap
        spin_a = cross(row(angular_velocities, a), normal)
        spin_b = cross(row(angular_velocities, b), normal)
        relative_velocity = (
            (velocities[b, 0] - lever_b * spin_b[0]) - (velocities[a, 0] + lever_a * spin_a[0]),
            (velocities[b, 1] - lever_b * spin_b[1]) - (velocities[a, 1] + lever_a * spin_a[1]),
            (velocities[b, 2] - lever_b * spin_b[2]) - (velocities[a, 2] + lever_a * spin_a[2]))

        ea, eb = youngs_modulus[a], youngs_modulus[b]
        na, nb = poisson_ratio[a], poisson_ratio[b]
        youngs_star = effective_youngs_modulus(ea, na, eb, nb)
        shear_star = effective_shear_modulus(ea, na, eb, nb)
        radius_star = radii[a] * radii[b] / (radii[a] + radii[b])
        mass_star = masses[a] * masses[b] / (masses[a] + masses[b])
        ta, tb = type_id[a], type_id[b]

        normal_force, tangential_force, displacement = hertz_mindlin_law(
            overlap, normal, relative_velocity, row(tangential_displacement, p), youngs_star, shear_star,
            radius_star, mass_star, damping_table[ta, tb], friction_table[ta, tb], dt)

        moment = cross(normal, tangential_force)
        relative_spin = (angular_velocities[a, 0] - angular_velocities[b, 0],
                         angular_velocities[a, 1] - angular_velocities[b, 1],
                         angular_velocities[a, 2] - angular_velocities[b, 2])
        rolling = rolling_resistance(rolling_table[ta, tb], normal_force, radius_star, relative_spin)
        for k in range(3):
            force_on_b = normal_force * normal[k] + tangential_force[k]
            forces[b, k] += force_on_b
            forces[a, k] -= force_on_b
            moments[a, k] -= lever_a * moment[k] - rolling[k]
            moments[b, k] -= lever_b * moment[k] + rolling[k]
            tangential_displacement[p, k] = displacement[k]
            tangential_forces[p, k] = tangential_force[k]
        overlaps[p] = overlap
        normal_forces[p] = normal_force
        touching += 1
        pressed += normal_force > 0.0
    return coincident, touching, pressed


@numba.njit(cache=True)
def _first_type_outside(type_id, n_types):
    """Index of the first particle whose type_id lies outside 0 … n_types − 1, or −1 (one pass)."""
    for p in range(type_id.shape[0]):
        if type_id[p] < 0 or type_id[p] >= n_types:
            return p
    return -1


def check_particles_unchanged(state, n_particles, n_types, owner):
    """Raise if the particle count changed or a type_id lies outside the parameter tables of ``owner``.
    (Called by each component at every step: one compiled pass, no NumPy reductions.)"""
    if len(state.radii) != n_particles:
        raise ValueError(f"{owner}: the state has {len(state.radii)} particles, the component was set up "
                         f"for {n_particles}; create a new component")
    if not n_particles or _first_type_outside(state.type_id, n_types) < 0:
        return
    if int(np.max(state.type_id)) >= n_types:
        bad = int(np.flatnonzero(np.asarray(state.type_id) >= n_types)[0])
        raise ValueError(f"{owner}: particle {bad} has type_id {int(state.type_id[bad])} but the parameters "
                         f"cover types 0..{n_types - 1}")
    if int(np.min(state.type_id)) < 0:
        bad = int(np.flatnonzero(np.asarray(state.type_id) < 0)[0])
        raise ValueError(f"{owner}: particle {bad} has a negative type_id {int(state.type_id[bad])}")


def _type_table(value, n_types, what):
    """A scalar or a symmetric (k, k) table indexed by particle type → (k, k) float array."""
    table = np.asarray(value, float)
    if table.ndim == 0:
        return np.full((n_types, n_types), float(table))
    if table.ndim != 2 or table.shape[0] != table.shape[1]:
        raise ValueError(f"{what} must be a scalar or a square table indexed by type_id; got shape {table.shape}")
    if table.shape[0] < n_types:
        raise ValueError(f"{what} table covers {table.shape[0]} particle types but type_id goes up to {n_types - 1}")
    bad = np.argwhere(~np.isfinite(table))
    if bad.size:
        a, b = (int(i) for i in bad[0])
        raise ValueError(f"{what} must be finite: table entry [{a}, {b}] (types {a}–{b}) is {table[a, b]!r}")
    if not np.allclose(table, table.T):
        raise ValueError(f"{what} table must be symmetric (type A–B equals B–A)")
    return table


class ContactParameters(NamedTuple):
    """Particle–particle contact parameters (SPEC 3.4, 4.2): scalars or symmetric (k, k) tables by type_id.

    restitution e in (0, 1], sliding friction μ_s ≥ 0, rolling friction μ_r ≥ 0 (dimensionless).
    Stiffness comes from each particle's ``youngs_modulus`` and ``poisson_ratio`` in the state.
    """

    restitution: object = 0.5
    sliding_friction: object = 1.0
    rolling_friction: object = 0.0

    def tables(self, n_types):
        """(β̄, μ_s, μ_r) as (k, k) arrays; raises on out-of-range values."""
        damping = damping_ratio(_type_table(self.restitution, n_types, "restitution"))
        friction = _type_table(self.sliding_friction, n_types, "sliding_friction")
        rolling = _type_table(self.rolling_friction, n_types, "rolling_friction")
        for name, table in (("sliding_friction", friction), ("rolling_friction", rolling)):
            if np.any(~np.isfinite(table)) or np.any(table < 0):
                raise ValueError(f"{name} must be finite and ≥ 0; got {table.tolist()}")
        return damping, friction, rolling


class ContactSnapshot(NamedTuple):
    """The active particle–particle contacts of the last step."""

    pairs: np.ndarray              #: (c, 2) particle indices A < B
    overlaps: np.ndarray           #: (c,) δ_n in m
    normal_forces: np.ndarray      #: (c,) F_n in N (compression positive)
    tangential_forces: np.ndarray  #: (c, 3) F_t on B in N


class HertzMindlinContacts:
    """Physics component: Hertz–Mindlin contacts between particles not joined by an intact bond.

    ``skin`` (m) is the Verlet-list margin of the neighbour search; None → 0.2 × the
    smallest radius. Contact history δ_t is keyed by particle pair, survives neighbour-list
    rebuilds and is exported with ``get_history()`` / ``set_history()`` for checkpoints.
    Diagnostics after each step: ``active_contacts``, ``load_carrying_contacts`` (active with
    F_n > 0) and ``snapshot()``.
    """

    name = "hertz_mindlin_contacts"
    contact_stiffness = True        #: the engine checks Δt against the Rayleigh estimate

    def __init__(self, parameters: ContactParameters = ContactParameters(), skin=None):
        self.parameters = parameters
        if skin is not None and (not np.isfinite(skin) or skin < 0):
            raise ValueError(f"skin must be a finite distance ≥ 0 in m; got {skin}")
        self.skin = skin
        self.neighbours = None
        self._tables = None
        self._history = np.zeros((0, 3))
        self._pending_history = None
        self._overlaps = np.zeros(0)
        self._normal_forces = np.zeros(0)
        self._tangential_forces = np.zeros((0, 3))
        self._candidates = None            # the neighbour list's contact candidates last visited
        self.active_contacts = 0
        self.load_carrying_contacts = 0

    def _prepare(self, state):
        n_types = int(np.max(state.type_id)) + 1 if len(state.type_id) else 1
        self._tables = self.parameters.tables(n_types)
        self._n_particles = len(state.radii)
        skin = self.skin if self.skin is not None else 0.2 * float(np.min(state.radii))
        self.neighbours = NeighbourList(skin)

    def add_forces(self, state, dt, forces, moments):
        """Add contact forces (N) and moments (N m) into ``forces`` and ``moments`` (n, 3)."""
        if self._tables is None:
            self._prepare(state)
        check_particles_unchanged(state, self._n_particles, len(self._tables[0]), self.name)
        old_pairs = self.neighbours.pairs
        if self.neighbours.update(state.positions, state.radii, state.bonds):
            self._history = _carry_history(old_pairs, self._history, self.neighbours.pairs, len(state.radii))
            if self._pending_history is not None:
                pairs, values = self._pending_history
                self._history = _carry_history(pairs, values, self.neighbours.pairs, len(state.radii))
                self._pending_history = None
            count = len(self.neighbours.pairs)
            self._overlaps = np.zeros(count)
            self._normal_forces = np.zeros(count)
            self._tangential_forces = np.zeros((count, 3))
            self._candidates = None
        candidates = self.neighbours.contact_candidates(state.bond_intact)
        if candidates is not self._candidates:
            # pairs held by an intact bond keep no contact state: after a rebuild, check them all
            # (the carried history may name a pair bonded since); else those no longer visited
            if self._candidates is None:
                stale = self.neighbours.bonded_and_intact(state.bond_intact)
            else:
                stale = sorted_difference(self._candidates, candidates)
            for values in (self._overlaps, self._normal_forces, self._tangential_forces, self._history):
                values[stale] = 0.0
            self._candidates = candidates
        damping, friction, rolling = self._tables
        coincident, touching, pressed = _pair_forces(
            self.neighbours.pairs, candidates, state.positions, state.velocities, state.angular_velocities,
            state.radii, state.masses, state.youngs_modulus, state.poisson_ratio,
            np.asarray(state.type_id, np.int64), damping, friction, rolling, self._history, float(dt), forces,
            moments, self._overlaps, self._normal_forces, self._tangential_forces)
        if coincident >= 0:
            a, b = self.neighbours.pairs[coincident]
            raise ValueError(f"{self.name}: particles {a} and {b} sit at the same point {state.positions[a].tolist()}; "
                             "their contact normal is undefined")
        self.active_contacts, self.load_carrying_contacts = int(touching), int(pressed)

    def elastic_energy(self, state):
        """Σ 8/15 E* √r* δ_n^{5/2} over the active contacts of the last step (J): the normal Hertz energy.

        The tangential spring (stiffness varying with δ_n) has no exact potential and is left out.
        """
        pairs, overlaps = self.snapshot()[:2]
        a, b = pairs[:, 0], pairs[:, 1]
        youngs_star = effective_youngs_modulus(state.youngs_modulus[a], state.poisson_ratio[a],
                                               state.youngs_modulus[b], state.poisson_ratio[b])
        radius_star = state.radii[a] * state.radii[b] / (state.radii[a] + state.radii[b])
        return float(np.sum(8.0 / 15.0 * youngs_star * np.sqrt(radius_star) * overlaps**2.5))

    def snapshot(self) -> ContactSnapshot:
        """Active contacts of the last ``add_forces`` call (copies)."""
        active = self._overlaps > 0
        pairs = self.neighbours.pairs if self.neighbours is not None else np.zeros((0, 2), np.int64)
        return ContactSnapshot(pairs[active].copy(), self._overlaps[active].copy(),
                               self._normal_forces[active].copy(), self._tangential_forces[active].copy())

    def get_history(self):
        """Checkpoint arrays: {'pairs': (h, 2) int64, 'tangential_displacement': (h, 3) m}."""
        if self._pending_history is not None:
            pairs, values = self._pending_history
            return {"pairs": pairs.copy(), "tangential_displacement": values.copy()}
        if self.neighbours is None:
            return {"pairs": np.zeros((0, 2), np.int64), "tangential_displacement": np.zeros((0, 3))}
        keep = np.any(self._history != 0.0, axis=1)
        return {"pairs": self.neighbours.pairs[keep].copy(), "tangential_displacement": self._history[keep].copy()}

    def set_history(self, history):
        """Restore ``get_history()`` arrays; applied at the next neighbour-list build."""
        pairs = np.asarray(history["pairs"], np.int64).reshape(-1, 2)
        values = np.asarray(history["tangential_displacement"], float).reshape(-1, 3)
        if len(pairs) != len(values):
            raise ValueError(f"history has {len(pairs)} pairs but {len(values)} tangential displacements")
        if len(pairs) and np.any(pairs[:, 0] >= pairs[:, 1]):
            bad = int(np.flatnonzero(pairs[:, 0] >= pairs[:, 1])[0])
            raise ValueError(f"history pair {bad} = {pairs[bad].tolist()} is not ordered A < B")
        if not np.all(np.isfinite(values)):
            raise ValueError("history tangential displacements contain NaN or inf")
        self._pending_history = (pairs, values)
        if self.neighbours is not None:
            self.neighbours.invalidate()


def _carry_history(old_pairs, old_values, new_pairs, n_particles):
    """Values of ``old_pairs`` moved to the rows of the same pairs in ``new_pairs`` (others zero)."""
    new_values = np.zeros((len(new_pairs), 3))
    if len(old_pairs) == 0 or len(new_pairs) == 0:
        return new_values
    old_keys = old_pairs[:, 0] * n_particles + old_pairs[:, 1]
    new_keys = new_pairs[:, 0] * n_particles + new_pairs[:, 1]   # sorted by construction
    where = np.searchsorted(new_keys, old_keys)
    where = np.minimum(where, len(new_keys) - 1)
    found = new_keys[where] == old_keys
    new_values[where[found]] = old_values[found]
    return new_values
