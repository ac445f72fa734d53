"""Rigid walls (SPEC 3.4, 4.2): Hertz–Mindlin against a plane or a cylinder, recorded wall forces."""
import math

import numpy as np
import pytest

from dynamics.engine import Engine
from dynamics.integrate import kinetic_energy
from dynamics.state import State
from dynamics.verify.impacts import hertz_contact_time, sliding_impulse_theory
from dynamics.packing import Box, Cylinder, pack, wall_overlaps
from dynamics.scene import REFERENCE_RADII
from dynamics.walls import CylinderWall, PlaneWall, mould_walls
from test_contacts import one_step_forces

E_P, NU_P, RHO = 40e9, 0.25, 2700.0
E_W, NU_W = 200e9, 0.3            # steel platen (SPEC 4.2)


def wall_youngs_star():
    return 1 / ((1 - NU_P**2) / E_P + (1 - NU_W**2) / E_W)


def test_plane_force_is_hertz_and_equals_minus_the_sum_of_particle_forces():
    rng = np.random.default_rng(3)
    n = 12
    radii = rng.uniform(1.28e-3, 3.02e-3, n)
    overlaps = rng.uniform(-2e-5, 4e-5, n)                    # some particles do not touch
    normal = np.array([0.3, -0.4, 1.0]) / np.linalg.norm([0.3, -0.4, 1.0])
    tangent = np.cross(normal, [1, 0, 0])
    point = np.array([0.01, 0.02, -0.03])
    positions = point + (radii - overlaps)[:, None] * normal + rng.uniform(-0.05, 0.05, (n, 1)) * tangent
    state = State.from_particles(positions, radii, RHO, E_P, NU_P)
    wall = PlaneWall(point, normal, youngs_modulus=E_W, poisson_ratio=NU_W, restitution=0.5, sliding_friction=1.0)
    forces, moments = one_step_forces(wall, state)
    touching = overlaps > 0
    hertz = 4 / 3 * wall_youngs_star() * np.sqrt(radii) * np.clip(overlaps, 0, None) ** 1.5
    np.testing.assert_allclose(forces, hertz[:, None] * normal, rtol=1e-12, atol=1e-30)
    np.testing.assert_allclose(wall.force, -forces.sum(axis=0), rtol=1e-12)
    assert wall.normal_force == pytest.approx(hertz.sum(), rel=1e-12)
    assert wall.contacts == touching.sum()
    assert wall.max_overlap == pytest.approx(overlaps.max(), rel=1e-12)
    np.testing.assert_allclose(moments, 0, atol=1e-30)
    record = wall.record
    assert len(record["time"]) == 1
    np.testing.assert_allclose(record["force"][0], wall.force)
    assert record["max_overlap"][0] == wall.max_overlap


def sphere_on_plane(normal_speed, tangential_speed=0.0, restitution=1.0, friction=0.0, steps_per_contact=400,
                    wall_velocity=(0.0, 0.0, 0.0), particle_velocity=None):
    radius = 2e-3
    velocity = [tangential_speed, 0.0, -normal_speed] if particle_velocity is None else particle_velocity
    state = State.from_particles([[0, 0, radius * (1 + 1e-9)]], radius, RHO, E_P, NU_P, velocities=[velocity])
    wall = PlaneWall([0, 0, 0], [0, 0, 1], velocity=wall_velocity, youngs_modulus=E_W, poisson_ratio=NU_W,
                     restitution=restitution, sliding_friction=friction)
    duration = hertz_contact_time(state.masses[0], radius, wall_youngs_star(), normal_speed)
    engine = Engine(state, [wall], duration / steps_per_contact)   # KE passes through ~0: no false blow-up
    engine.run(int(2.0 * steps_per_contact))
    return state, wall, duration


def test_normal_impact_on_a_plane_recovers_restitution_and_records_every_step():
    errors = []
    for steps in (200, 800):
        state, wall, _ = sphere_on_plane(1.0, restitution=0.5, steps_per_contact=steps)
        errors.append(abs(state.velocities[0, 2] / 0.5 - 1))
        assert wall.contacts == 0
        assert len(wall.record["time"]) == int(2.0 * steps)
    assert errors[1] < 0.01 and errors[1] < errors[0] / 2


def test_elastic_impact_on_a_plane_contact_duration_matches_hertz():
    state, wall, duration = sphere_on_plane(1.0, steps_per_contact=1000)
    record = wall.record
    in_contact = record["contacts"] > 0
    dt = record["time"][1] - record["time"][0]
    assert in_contact.sum() * dt == pytest.approx(duration, abs=1.5 * dt)
    assert state.velocities[0, 2] == pytest.approx(1.0, rel=1e-5)
    # impulse on the wall = change of particle momentum = 2 m v
    impulse = record["force"][:, 2].sum() * dt
    assert impulse == pytest.approx(-2 * state.masses[0] * 1.0, rel=1e-3)


def test_oblique_impact_in_gross_sliding_follows_rigid_body_theory():
    normal_speed, tangential_speed, friction = 1.0, 3.0, 0.2          # 3 ≥ 3.5 × 0.2 × 2: sliding
    state, _, _ = sphere_on_plane(normal_speed, tangential_speed, restitution=1.0, friction=friction)
    change, spin_speed, sliding = sliding_impulse_theory(normal_speed, tangential_speed, friction, 1.0)
    assert sliding
    assert tangential_speed - state.velocities[0, 0] == pytest.approx(change, rel=1e-3)
    # spin: same impulse, lever arm r − δ (δ/r ≈ 1e-3 here), so within 1 %
    assert state.angular_velocities[0, 1] * state.radii[0] == pytest.approx(spin_speed, rel=0.01)
    assert state.angular_velocities[0, 0] == 0 and state.angular_velocities[0, 2] == 0


def test_tangential_wall_force_never_exceeds_friction_times_normal_force():
    state, wall, _ = sphere_on_plane(1.0, 3.0, restitution=0.3, friction=0.2)
    force = wall.record["force"]
    tangential = np.linalg.norm(force[:, :2], axis=1)
    assert np.all(tangential <= 0.2 * np.abs(force[:, 2]) * (1 + 1e-12))
    assert np.any(tangential > 0)


def test_moving_platen_hits_a_resting_particle_like_a_particle_hits_a_resting_wall():
    """Galilean invariance: wall at +v against a still sphere = sphere at −v against a still wall."""
    moving_state, moving_wall, _ = sphere_on_plane(1.0, restitution=0.5, wall_velocity=(0, 0, 1.0),
                                                   particle_velocity=[0, 0, 0])
    still_state, _, _ = sphere_on_plane(1.0, restitution=0.5)
    assert moving_state.velocities[0, 2] - 1.0 == pytest.approx(still_state.velocities[0, 2], rel=1e-9)
    steps = len(moving_wall.record["time"])
    assert moving_wall.point[2] == pytest.approx(steps * moving_wall.record["time"][0] * 1.0, rel=1e-9)


def test_cylinder_wall_pushes_radially_inward_with_the_hertz_force():
    axis_point, axis = np.array([0.01, -0.02, 0.0]), np.array([0.0, 1.0, 1.0]) / math.sqrt(2)
    mould_radius = 0.05
    radii = np.array([2e-3, 3e-3, 2.5e-3])
    overlaps = np.array([1e-5, -1e-5, 3e-5])
    directions = np.array([[1.0, 0, 0], [0, 1, -1] / np.sqrt(2), [-1.0, 0, 0]])      # radial, ⊥ axis
    heights = np.array([0.0, 0.03, -0.02])
    positions = axis_point + heights[:, None] * axis + (mould_radius - radii + overlaps)[:, None] * directions
    state = State.from_particles(positions, radii, RHO, E_P, NU_P)
    wall = CylinderWall(axis_point, axis, mould_radius, youngs_modulus=E_W, poisson_ratio=NU_W)
    forces, _ = one_step_forces(wall, state)
    hertz = 4 / 3 * wall_youngs_star() * np.sqrt(radii) * np.clip(overlaps, 0, None) ** 1.5
    np.testing.assert_allclose(forces, -hertz[:, None] * directions, rtol=1e-9, atol=1e-12 * hertz.max())
    np.testing.assert_allclose(wall.force, -forces.sum(axis=0), rtol=1e-12)
    assert wall.contacts == 2 and wall.max_overlap == pytest.approx(3e-5, rel=1e-6)


def test_particle_bounces_off_the_cylinder_with_restitution():
    radius, mould_radius = 2e-3, 0.01
    state = State.from_particles([[mould_radius - radius - 1e-9, 0, 0]], radius, RHO, E_P, NU_P,
                                 velocities=[[1.0, 0, 0]])
    wall = CylinderWall([0, 0, 0], [0, 0, 1], mould_radius, youngs_modulus=E_W, poisson_ratio=NU_W, restitution=0.5)
    duration = hertz_contact_time(state.masses[0], radius, wall_youngs_star(), 1.0)
    Engine(state, [wall], duration / 800).run(1600)
    assert state.velocities[0, 0] == pytest.approx(-0.5, rel=0.01)
    np.testing.assert_allclose(state.velocities[0, 1:], 0, atol=1e-12)


def test_a_particle_that_leaves_the_wall_forgets_its_tangential_history():
    def touching_state():
        return State.from_particles([[0, 0, 2e-3 - 1e-5], [0.1, 0, 2e-3 - 1e-5]], 2e-3, RHO, E_P, NU_P,
                                    velocities=[[0.05, 0, 0], [0, 0.05, 0]])
    state = touching_state()
    wall = PlaneWall([0, 0, 0], [0, 0, 1], restitution=0.5, sliding_friction=0.5)
    for _ in range(3):
        one_step_forces(wall, state)
    assert np.all(np.abs(wall._tangential_displacement).max(axis=1) > 0)
    state.positions[0, 2] += 1e-4                         # particle 0 leaves, particle 1 keeps sliding
    one_step_forces(wall, state)
    assert wall.contacts == 1 and np.all(wall._tangential_displacement[0] == 0)
    assert np.abs(wall._tangential_displacement[1]).max() > 0
    state.positions[0, 2] -= 1e-4                         # … and comes back: a fresh contact
    again, _ = one_step_forces(wall, state)
    fresh, _ = one_step_forces(PlaneWall([0, 0, 0], [0, 0, 1], restitution=0.5, sliding_friction=0.5),
                               touching_state())
    assert abs(fresh[0, 0]) > 0
    np.testing.assert_array_equal(again[0], fresh[0])


def test_wall_history_checkpoint_round_trip():
    def scene():
        state = State.from_particles([[0, 0, 2e-3 - 1e-5]], 2e-3, RHO, E_P, NU_P, velocities=[[0.05, 0, 0]])
        wall = PlaneWall([0, 0, 0], [0, 0, 1], velocity=(0, 0, 1e-3), restitution=0.5, sliding_friction=0.5)
        return state, wall
    dt = 1e-8
    state, straight_wall = scene()
    straight = Engine(state, [straight_wall], dt).run(60)
    state, wall = scene()
    first = Engine(state, [wall], dt).run(30)
    checkpoint = first.histories()
    assert np.any(checkpoint["plane/tangential_displacement"] != 0)
    _, fresh_wall = scene()
    resumed = Engine(State.from_arrays(first.state.as_arrays()), [fresh_wall], dt)
    resumed.restore(checkpoint)
    resumed.run(30)
    np.testing.assert_allclose(resumed.state.velocities, straight.state.velocities, rtol=1e-12, atol=1e-18)
    np.testing.assert_allclose(fresh_wall.point, straight_wall.point, rtol=1e-14)
    np.testing.assert_allclose(fresh_wall.record["force"], straight_wall.record["force"], rtol=1e-12)


@pytest.mark.parametrize("build, message", [
    (lambda: PlaneWall([0, 0, 0], [0, 0, 0]), "normal"),
    (lambda: PlaneWall([0, np.nan, 0], [0, 0, 1]), "point"),
    (lambda: PlaneWall([0, 0, 0], [0, 0, 1], restitution=0.0), "restitution"),
    (lambda: PlaneWall([0, 0, 0], [0, 0, 1], poisson_ratio=0.5), "poisson_ratio"),
    (lambda: CylinderWall([0, 0, 0], [0, 0, 1], -1.0), "radius"),
])
def test_bad_walls_are_rejected_by_name(build, message):
    with pytest.raises(ValueError, match=message):
        build()


def test_negative_wall_friction_is_rejected_with_the_wall_name():
    state = State.from_particles([[0, 0, 1e-3]], 2e-3, RHO, E_P, NU_P)
    with pytest.raises(ValueError, match="'platen'.*sliding_friction"):
        one_step_forces(PlaneWall([0, 0, 0], [0, 0, 1], sliding_friction=-1, name="platen"), state)


def test_platen_force_is_evaluated_at_the_platen_position_of_the_same_time():
    """A held particle pressed by a platen at v: F(t) = Hertz(δ = v t − gap) at every recorded t."""
    radius, gap, speed, dt = 2e-3, 1e-7, 0.1, 1e-8
    state = State.from_particles([[0, 0, 0]], radius, RHO, E_P, NU_P)
    state.fixed[:] = True
    platen = PlaneWall([0, 0, radius + gap], [0, 0, -1], velocity=(0, 0, -speed), youngs_modulus=E_W,
                       poisson_ratio=NU_W, restitution=1.0, name="top")
    Engine(state, [platen], dt).run(40)
    record = platen.record
    overlap = np.clip(speed * record["time"] - gap, 0, None)
    np.testing.assert_allclose(record["max_overlap"], overlap, rtol=1e-9, atol=1e-18)
    hertz = 4 / 3 * wall_youngs_star() * math.sqrt(radius) * overlap**1.5
    np.testing.assert_allclose(record["force"][:, 2], hertz, rtol=1e-9, atol=1e-12 * hertz.max())
    assert platen.normal_force == pytest.approx(hertz[-1], rel=1e-9)


def test_changed_particle_count_or_unknown_type_is_rejected():
    state = State.from_particles([[0, 0, 1e-3]], 2e-3, RHO, E_P, NU_P)
    wall = PlaneWall([0, 0, 0], [0, 0, 1], name="floor")
    one_step_forces(wall, state)
    state.type_id[0] = 3
    with pytest.raises(ValueError, match="floor.*particle 0 has type_id 3"):
        one_step_forces(wall, state)
    bigger = State.from_particles([[0, 0, 1e-3], [0, 0, 1]], 2e-3, RHO, E_P, NU_P)
    with pytest.raises(ValueError, match="2 particles"):
        one_step_forces(wall, bigger)


def granular_gas(skin, steps=1500, dt=2e-8):
    """60 elastic, frictionless spheres in a cylinder between two platens, random velocities."""
    from dynamics.contacts import ContactParameters, HertzMindlinContacts

    rng = np.random.default_rng(11)
    n, radius = 60, 1e-3
    grid = np.array([(x, y, z) for x in range(-2, 2) for y in range(-2, 2) for z in range(4)], float)[:n]
    positions = (grid + 0.5) * 2.15 * radius
    state = State.from_particles(positions, rng.uniform(0.95, 1.05, n) * radius, RHO, E_P, NU_P,
                                 velocities=rng.normal(scale=5.0, size=(n, 3)))
    contacts = HertzMindlinContacts(ContactParameters(restitution=1.0, sliding_friction=0.0), skin=skin)
    walls = [CylinderWall([0, 0, 0], [0, 0, 1], 5.65 * radius, E_W, NU_W, 1.0, 0.0, name="mould"),
             PlaneWall([0, 0, 0], [0, 0, 1], youngs_modulus=E_W, poisson_ratio=NU_W, restitution=1.0,
                       sliding_friction=0.0, name="bottom"),
             PlaneWall([0, 0, 8.7 * radius], [0, 0, -1], youngs_modulus=E_W, poisson_ratio=NU_W, restitution=1.0,
                       sliding_friction=0.0, name="top")]
    engine = Engine(state, [contacts, *walls], dt)
    energies = []
    for _ in range(steps):
        engine.step()
        kinetic = kinetic_energy(state)
        energies.append(kinetic + contacts.elastic_energy(state) + sum(w.elastic_energy(state) for w in walls))
    return state, contacts, walls, np.array(energies)


def test_elastic_frictionless_gas_conserves_energy_and_skin_does_not_change_the_trajectory():
    state, contacts, walls, energies = granular_gas(skin=2e-4)
    exact_state, exact_contacts, _, _ = granular_gas(skin=0.0)          # rebuilt every step
    assert 1 < contacts.neighbours.builds < exact_contacts.neighbours.builds
    assert sum(len(w.record["time"][w.record["contacts"] > 0]) for w in walls) > 10   # walls were hit
    np.testing.assert_allclose(state.positions, exact_state.positions, rtol=0, atol=1e-15)
    _, _, _, coarse_energies = granular_gas(skin=2e-4, steps=750, dt=4e-8)
    drift, coarse_drift = np.ptp(energies) / energies[0], np.ptp(coarse_energies) / coarse_energies[0]
    assert drift < 1e-5                  # total energy (kinetic + Hertz) conserved ...
    assert coarse_drift / drift > 3.0    # ... to second order in Δt


@pytest.mark.parametrize("container", [Cylinder(0.012, 0.02, "y"), Cylinder(0.01, 0.03, "z"), Box((0.02, 0.016, 0.025))])
def test_mould_walls_are_the_geometry_the_packing_filled(container):
    """Each sphere's deepest penetration into the walls of ``mould_walls`` equals the packing's
    own wall overlap (``packing.wall_overlaps``), for the spheres that touch a wall; moved
    outwards, every sphere's overlap grows by the same amount in both."""
    packing = pack(container, REFERENCE_RADII, seed=3)
    walls = mould_walls(container)
    for positions in (packing.positions, packing.positions * 1.05):    # inside, then pushed through the walls
        reference = wall_overlaps(container, positions, packing.radii)
        deepest = np.full(len(packing.radii), -np.inf)
        for wall in walls:
            touching, _, overlaps = wall._geometry(positions, packing.radii)
            deepest[touching] = np.maximum(deepest[touching], overlaps)
        touching = reference > 0
        np.testing.assert_allclose(deepest[touching], reference[touching], rtol=0, atol=1e-15)
        assert np.all(np.isinf(deepest[~touching]) | (deepest[~touching] <= 0))
    assert touching.sum() > 0
