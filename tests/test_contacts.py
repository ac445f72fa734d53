"""Hertz–Mindlin particle–particle contacts (SPEC 3.4): hand values, impacts, history, bonds."""
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from dynamics.contacts import ContactParameters, HertzMindlinContacts, damping_ratio
from dynamics.engine import Engine
from dynamics.integrate import angular_momentum, kinetic_energy
from dynamics.state import State
from dynamics.verify.impacts import advance, hertz_contact_time, hertz_peak_force

# two different materials so that E*, G* mix both particles
E_A, NU_A, E_B, NU_B = 40e9, 0.25, 70e9, 0.2
R_A, R_B = 2.0e-3, 3.0e-3
RHO = 2700.0


def pair_state(overlap, velocity_b=(0, 0, 0), spin_a=(0, 0, 0), spin_b=(0, 0, 0), separation_axis=(1, 0, 0)):
    axis = np.asarray(separation_axis, float) / np.linalg.norm(separation_axis)
    positions = [np.zeros(3), (R_A + R_B - overlap) * axis]
    state = State.from_particles(positions, [R_A, R_B], RHO, [E_A, E_B], [NU_A, NU_B],
                                 velocities=[[0, 0, 0], velocity_b], angular_velocities=[spin_a, spin_b])
    return state


def hand_constants(state):
    """E*, G*, r*, m* written out from SPEC 3.4 for the two test materials."""
    youngs_star = 1 / ((1 - NU_A**2) / E_A + (1 - NU_B**2) / E_B)
    shear_star = 1 / (2 * (2 - NU_A) * (1 + NU_A) / E_A + 2 * (2 - NU_B) * (1 + NU_B) / E_B)
    radius_star = R_A * R_B / (R_A + R_B)
    mass_star = state.masses[0] * state.masses[1] / state.masses.sum()
    return youngs_star, shear_star, radius_star, mass_star


def one_step_forces(contacts, state, dt=1e-8):
    forces = np.zeros((state.n_particles, 3))
    moments = np.zeros((state.n_particles, 3))
    contacts.add_forces(state, dt, forces, moments)
    return forces, moments


def test_static_overlap_gives_the_hertz_force_along_the_centre_line():
    overlap = 1e-5
    state = pair_state(overlap, separation_axis=(1, 2, -2))
    forces, moments = one_step_forces(HertzMindlinContacts(ContactParameters(restitution=0.5)), state)
    youngs_star, _, radius_star, _ = hand_constants(state)
    hertz = 4 / 3 * youngs_star * math.sqrt(radius_star) * overlap**1.5
    axis = np.array([1, 2, -2]) / 3
    np.testing.assert_allclose(forces[1], hertz * axis, rtol=1e-12)
    np.testing.assert_allclose(forces[0], -hertz * axis, rtol=1e-12)
    np.testing.assert_allclose(moments, 0, atol=1e-30)


def test_normal_damping_hand_value():
    overlap, approach = 2e-5, 0.3
    restitution = 0.4
    state = pair_state(overlap, velocity_b=(-approach, 0, 0))
    contacts = HertzMindlinContacts(ContactParameters(restitution=restitution))
    forces, _ = one_step_forces(contacts, state)
    youngs_star, _, radius_star, mass_star = hand_constants(state)
    beta = abs(math.log(restitution)) / math.sqrt(math.log(restitution) ** 2 + math.pi**2)
    normal_stiffness = 2 * youngs_star * math.sqrt(radius_star * overlap)
    expected = 4 / 3 * youngs_star * math.sqrt(radius_star) * overlap**1.5 \
        + 2 * math.sqrt(5 / 6) * beta * math.sqrt(normal_stiffness * mass_star) * approach
    assert forces[1, 0] == pytest.approx(expected, rel=1e-12)
    assert contacts.active_contacts == 1 and contacts.load_carrying_contacts == 1


def test_tangential_spring_and_damping_hand_value_on_the_first_step():
    overlap, sliding, dt = 2e-5, 1e-3, 1e-8
    restitution, friction = 0.5, 10.0      # friction large: stays in stick
    state = pair_state(overlap, velocity_b=(0, sliding, 0))
    forces, _ = one_step_forces(HertzMindlinContacts(ContactParameters(restitution, friction)), state, dt)
    _, shear_star, radius_star, mass_star = hand_constants(state)
    beta = damping_ratio(restitution)
    tangential_stiffness = 8 * shear_star * math.sqrt(radius_star * overlap)
    expected = -tangential_stiffness * sliding * dt \
        - 2 * math.sqrt(5 / 6) * beta * math.sqrt(tangential_stiffness * mass_star) * sliding
    assert forces[1, 1] == pytest.approx(expected, rel=1e-12)
    assert forces[0, 1] == pytest.approx(-expected, rel=1e-12)


def test_rotation_enters_the_contact_point_velocity_and_moments_balance():
    """B still, A spinning about z: A's contact point moves along +y at ω (r_A − δ/2)."""
    overlap, spin, dt = 2e-5, 5.0, 1e-8
    state = pair_state(overlap, spin_a=(0, 0, spin))
    contacts = HertzMindlinContacts(ContactParameters(restitution=1.0, sliding_friction=10.0))
    forces, moments = one_step_forces(contacts, state, dt)
    _, shear_star, radius_star, _ = hand_constants(state)
    tangential_stiffness = 8 * shear_star * math.sqrt(radius_star * overlap)
    expected = tangential_stiffness * (R_A - overlap / 2) * spin * dt     # B dragged along +y
    assert forces[1, 1] == pytest.approx(expected, rel=1e-12)
    # moments about the contact point cancel: M_A/(r_A − δ/2) = M_B/(r_B − δ/2), both braking A's spin
    assert moments[0, 2] < 0 and moments[1, 2] < 0
    assert moments[0, 2] / (R_A - overlap / 2) == pytest.approx(moments[1, 2] / (R_B - overlap / 2), rel=1e-12)


def test_tangential_force_is_capped_by_coulomb_friction():
    overlap, friction = 2e-5, 0.3
    state = pair_state(overlap, velocity_b=(0, 2.0, 1.0))
    contacts = HertzMindlinContacts(ContactParameters(restitution=0.7, sliding_friction=friction))
    forces, _ = one_step_forces(contacts, state, dt=1e-4)
    snapshot = contacts.snapshot()
    normal_force = snapshot.normal_forces[0]
    tangential = snapshot.tangential_forces[0]
    assert np.linalg.norm(tangential) == pytest.approx(friction * abs(normal_force), rel=1e-12)
    direction = np.array([0, 2.0, 1.0]) / math.sqrt(5)
    np.testing.assert_allclose(tangential / np.linalg.norm(tangential), -direction, atol=1e-12)
    # slip rescales δ_t so that the spring alone carries the capped force
    _, shear_star, radius_star, _ = hand_constants(state)
    history = contacts.get_history()["tangential_displacement"][0]
    np.testing.assert_allclose(-8 * shear_star * math.sqrt(radius_star * overlap) * history, tangential, rtol=1e-12)


def test_rolling_resistance_hand_value():
    overlap, rolling = 2e-5, 0.05
    state = pair_state(overlap, spin_a=(3.0, 0, 0))    # spin about the normal only: no sliding velocity
    contacts = HertzMindlinContacts(ContactParameters(restitution=1.0, sliding_friction=0.0,
                                                      rolling_friction=rolling))
    _, moments = one_step_forces(contacts, state)
    youngs_star, _, radius_star, _ = hand_constants(state)
    hertz = 4 / 3 * youngs_star * math.sqrt(radius_star) * overlap**1.5
    np.testing.assert_allclose(moments[0], [-rolling * hertz * radius_star, 0, 0], rtol=1e-12)
    np.testing.assert_allclose(moments[1], -moments[0], rtol=1e-12)


def two_sphere_impact(restitution, steps_per_contact, friction=0.0, tangential=0.0, skin=1e-4, spin=0.0,
                      duration_factor=1.2):
    speed = 1.0
    state = State.from_particles([[0, 0, 0], [R_A + R_B + 1e-9, 0, 0]], [R_A, R_B], RHO, [E_A, E_B], [NU_A, NU_B],
                                 velocities=[[0.5 * speed, 0, 0], [-0.5 * speed, tangential, 0]],
                                 angular_velocities=[[0, 0, spin], [0, 0, 0]])
    youngs_star, _, radius_star, mass_star = hand_constants(state)
    duration = hertz_contact_time(mass_star, radius_star, youngs_star, speed)
    contacts = HertzMindlinContacts(ContactParameters(restitution, friction), skin=skin)
    peak = [0.0]

    def observe(s):
        peak[0] = max(peak[0], float(np.max(contacts.snapshot().normal_forces, initial=0.0)))

    advance(state, [contacts], duration / steps_per_contact, int(duration_factor * steps_per_contact), observe)
    return state, contacts, peak[0], hertz_peak_force(mass_star, radius_star, youngs_star, speed)


def test_elastic_impact_conserves_energy_and_matches_hertz_peak_force():
    """KE after an e = 1 impact equals KE before, converging faster than first order in Δt.

    (The Hertz force is only C¹ at δ = 0, so the observed rate lies between 1.5 and 2.)
    """
    errors, peak_errors = [], []
    for steps in (200, 800):
        state, contacts, peak, theory_peak = two_sphere_impact(1.0, steps)
        assert contacts.active_contacts == 0
        kinetic = kinetic_energy(state)
        initial = 0.5 * state.masses.sum() * 0.25
        errors.append(abs(kinetic / initial - 1))
        peak_errors.append(abs(peak / theory_peak - 1))
        initial_momentum = 0.5 * (state.masses[0] - state.masses[1])
        np.testing.assert_allclose(state.masses @ state.velocities, [initial_momentum, 0, 0], rtol=1e-12)
    assert errors[1] < 1e-7
    assert errors[0] / errors[1] > 5.0              # 4× finer Δt: better than first order
    assert peak_errors[1] < 1e-3                     # Hertz F_max (closed form)
    assert peak_errors[0] / peak_errors[1] > 12.0    # second order


@pytest.mark.parametrize("restitution", [0.5, 0.2])
def test_restitution_is_recovered(restitution):
    """Rebound ratio = e within 1 % (SPEC 3.4), converging as Δt → 0."""
    errors = []
    for steps in (200, 800):
        state, contacts, _, _ = two_sphere_impact(restitution, steps, duration_factor=2.0)
        assert contacts.active_contacts == 0
        rebound = (state.velocities[1, 0] - state.velocities[0, 0]) / 1.0
        errors.append(abs(rebound / restitution - 1))
    assert errors[1] < 0.01
    assert errors[1] < errors[0] / 2


def test_oblique_impact_conserves_angular_momentum():
    """L = Σ (x × m v + I ω) is the same before and after a rolling, sliding, damped impact."""
    state, _, _, _ = two_sphere_impact(0.6, 200, friction=0.3, tangential=0.4, spin=-200.0)
    before = State.from_particles([[0, 0, 0], [R_A + R_B + 1e-9, 0, 0]], [R_A, R_B], RHO, [E_A, E_B],
                                  [NU_A, NU_B], velocities=[[0.5, 0, 0], [-0.5, 0.4, 0]],
                                  angular_velocities=[[0, 0, -200.0], [0, 0, 0]])
    reference = angular_momentum(before)
    np.testing.assert_allclose(angular_momentum(state), reference, rtol=1e-9, atol=1e-12 * abs(reference[2]))
    assert abs(state.angular_velocities[0, 2] + 200.0) > 1.0      # friction really acted


def test_history_survives_neighbour_rebuilds():
    """Rebuilding the list every step (skin 0) must not change an oblique, sticking impact."""
    rebuilt, contacts_rebuilt, _, _ = two_sphere_impact(0.8, 200, friction=0.5, tangential=0.1, skin=0.0)
    kept, contacts_kept, _, _ = two_sphere_impact(0.8, 200, friction=0.5, tangential=0.1, skin=1e-3)
    assert contacts_rebuilt.neighbours.builds > 100 and contacts_kept.neighbours.builds == 1
    np.testing.assert_allclose(rebuilt.velocities, kept.velocities, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(rebuilt.angular_velocities, kept.angular_velocities, rtol=1e-12, atol=1e-12)


def test_history_checkpoint_round_trip_continues_identically():
    def fresh():
        return State.from_particles([[0, 0, 0], [R_A + R_B - 1e-5, 0, 0]], [R_A, R_B], RHO, [E_A, E_B],
                                    [NU_A, NU_B], velocities=[[0, 0, 0], [0, 0.05, 0]])
    parameters = ContactParameters(0.5, 0.5)
    dt = 1e-8
    straight = Engine(fresh(), [HertzMindlinContacts(parameters, skin=1e-4)], dt).run(60).state
    first = Engine(fresh(), [HertzMindlinContacts(parameters, skin=1e-4)], dt).run(30)
    checkpoint = first.histories()
    assert np.any(checkpoint["hertz_mindlin_contacts/tangential_displacement"] != 0)
    resumed = Engine(State.from_arrays(first.state.as_arrays()), [HertzMindlinContacts(parameters, skin=1e-4)], dt)
    resumed.restore(checkpoint)
    resumed.run(30)
    np.testing.assert_allclose(resumed.state.velocities, straight.velocities, rtol=1e-12, atol=1e-18)
    np.testing.assert_allclose(resumed.state.positions, straight.positions, rtol=1e-14)


def test_intact_bonds_are_excluded_and_broken_bonds_become_contacts():
    overlap = 1e-5
    state = pair_state(overlap)
    state.bonds = np.array([[1, 0]], np.int64)     # either order
    state.bond_intact = np.array([True])
    contacts = HertzMindlinContacts(ContactParameters(), skin=1e-4)
    forces, _ = one_step_forces(contacts, state)
    assert np.all(forces == 0) and contacts.active_contacts == 0
    state.bond_intact[0] = False                     # breaks between two builds
    forces, _ = one_step_forces(contacts, state)
    youngs_star, _, radius_star, _ = hand_constants(state)
    assert contacts.neighbours.builds == 1
    assert forces[1, 0] == pytest.approx(4 / 3 * youngs_star * math.sqrt(radius_star) * overlap**1.5, rel=1e-12)
    assert contacts.active_contacts == 1


def test_a_contact_that_gets_bonded_loses_its_tangential_history():
    """Bonding two touching particles (a new bond array) clears their contact state; when the bond
    breaks, the contact starts afresh, exactly like a contact that never slid."""
    sliding = pair_state(1e-5, velocity_b=(0, 0.05, 0))
    contacts = HertzMindlinContacts(ContactParameters(sliding_friction=1.0), skin=1e-4)
    for _ in range(3):
        one_step_forces(contacts, sliding)
    assert np.abs(contacts._history).max() > 0
    sliding.bonds, sliding.bond_intact = np.array([[0, 1]], np.int64), np.array([True])
    forces, _ = one_step_forces(contacts, sliding)
    assert np.all(forces == 0) and contacts.active_contacts == 0 and np.all(contacts._history == 0)
    sliding.bond_intact[0] = False
    resumed, _ = one_step_forces(contacts, sliding)
    fresh, _ = one_step_forces(HertzMindlinContacts(ContactParameters(sliding_friction=1.0), skin=1e-4),
                               pair_state(1e-5, velocity_b=(0, 0.05, 0)))
    assert np.abs(fresh[1, 1]) > 0
    np.testing.assert_array_equal(resumed, fresh)


@pytest.mark.parametrize("bad, message", [
    (dict(restitution=0.0), "restitution"), (dict(restitution=1.5), "restitution"),
    (dict(sliding_friction=-0.1), "sliding_friction"), (dict(rolling_friction=np.nan), "rolling_friction"),
    (dict(restitution=[[0.5, 0.4], [0.3, 0.5]]), "symmetric"),
    (dict(sliding_friction=[[0.5, np.nan], [np.nan, 0.5]]), r"sliding_friction must be finite: table entry \[0, 1\]"),
])
def test_bad_parameters_are_rejected_by_name(bad, message):
    state = pair_state(1e-5)
    state.type_id = np.array([0, 1])
    with pytest.raises(ValueError, match=message):
        one_step_forces(HertzMindlinContacts(ContactParameters(**bad)), state)


def test_per_type_tables_pick_the_pair_value():
    state = pair_state(1e-5, velocity_b=(-0.2, 0, 0))
    state.type_id = np.array([0, 1])
    table = [[0.9, 0.3], [0.3, 0.9]]
    mixed, _ = one_step_forces(HertzMindlinContacts(ContactParameters(restitution=table)), state)
    uniform, _ = one_step_forces(HertzMindlinContacts(ContactParameters(restitution=0.3)), state)
    np.testing.assert_allclose(mixed, uniform, rtol=1e-14)


def test_impact_verification_family_passes_in_quick_mode(tmp_path):
    """D-impacts (Chung & Ooi tests 1–4): every toleranced row within 1 %, the time-step plot written."""
    from dynamics.verify import impacts

    report = impacts.run(tmp_path, quick=True)
    failed = [(row.case, row.quantity, row.relative_error) for row in report.rows if not row.passed]
    assert not failed
    assert sum(row.tolerance is not None for row in report.rows) >= 20
    assert all(path.exists() for path in report.figures)


def test_stored_tangential_displacement_turns_with_the_contact_plane():
    """Rigidly rotating a stuck contact (no velocity) keeps |F_t| and turns it into the new tangent plane."""
    overlap = 2e-5
    state = pair_state(overlap, velocity_b=(0, 0.02, 0))
    contacts = HertzMindlinContacts(ContactParameters(restitution=1.0, sliding_friction=10.0))
    one_step_forces(contacts, state, dt=1e-6)
    before = contacts.snapshot().tangential_forces[0]
    angle = 0.3                                     # rotate B about the z axis through A
    rotation = np.array([[np.cos(angle), -np.sin(angle), 0], [np.sin(angle), np.cos(angle), 0], [0, 0, 1]])
    state.positions[1] = rotation @ state.positions[1]
    state.velocities[:] = 0
    one_step_forces(contacts, state, dt=1e-6)
    after = contacts.snapshot().tangential_forces[0]
    normal = state.positions[1] / np.linalg.norm(state.positions[1])
    assert np.linalg.norm(after) == pytest.approx(np.linalg.norm(before), rel=1e-12)
    assert abs(after @ normal) < 1e-12 * np.linalg.norm(after)
    np.testing.assert_allclose(after, rotation @ before, rtol=1e-9)


def test_coincident_particles_raise_naming_the_pair():
    state = pair_state(R_A + R_B)                  # centres at the same point
    with pytest.raises(ValueError, match="particles 0 and 1 sit at the same point"):
        one_step_forces(HertzMindlinContacts(ContactParameters()), state)


@settings(max_examples=40, deadline=None)
@given(st.lists(st.integers(-300, 300), min_size=12, max_size=12), st.floats(1e-7, 5e-5),
       st.one_of(st.just(0.0), st.floats(1e-3, 1.0)),
       st.floats(0.05, 1.0))
def test_tangential_force_stays_in_the_contact_plane_and_under_the_coulomb_cap(values, overlap, friction,
                                                                               restitution):
    """Any velocities, spins and a stored δ_t: F_t ⟂ n and |F_t| ≤ μ |F_n|; forces and moments balance."""
    velocity_b, spin_a, spin_b, history = np.reshape(values, (4, 3)) / 100.0     # m/s, 100 rad/s, μm
    state = pair_state(overlap, velocity_b=velocity_b, spin_a=100 * spin_a, spin_b=100 * spin_b,
                       separation_axis=(1.0, 0.3, -0.2))
    contacts = HertzMindlinContacts(ContactParameters(restitution, friction))
    contacts.set_history({"pairs": [[0, 1]], "tangential_displacement": [1e-6 * history]})
    forces, moments = one_step_forces(contacts, state, dt=1e-7)
    snapshot = contacts.snapshot()
    normal = state.positions[1] / np.linalg.norm(state.positions[1])
    tangential = snapshot.tangential_forces[0]
    assert np.linalg.norm(tangential) <= friction * abs(snapshot.normal_forces[0]) * (1 + 1e-12) + 1e-300
    assert abs(tangential @ normal) <= 1e-9 * np.linalg.norm(tangential) + 1e-300
    np.testing.assert_allclose(forces[0], -forces[1], rtol=1e-14, atol=1e-300)
    torque_about_a = np.cross(state.positions[1], forces[1]) + moments.sum(axis=0)   # A sits at the origin
    scale = np.linalg.norm(state.positions[1]) * np.linalg.norm(forces[1]) + np.abs(moments).sum()
    np.testing.assert_allclose(torque_about_a, 0, atol=1e-12 * scale + 1e-300)
