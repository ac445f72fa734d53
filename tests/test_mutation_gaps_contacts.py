"""Hertz–Mindlin contacts (SPEC 3.4): the gaps mutation testing found in ``dynamics.contacts``.

Each test compares with an independent closed form (the contact law written with NumPy
vectors), an invariance (Galilean, rigid rotation) or the same motion computed another way
(uninterrupted vs resumed, fresh vs re-made contact).
"""
import math
import re

import numpy as np
import pytest

from dynamics.contacts import (ContactParameters, HertzMindlinContacts, damping_ratio, effective_shear_modulus,
                               effective_youngs_modulus)
from dynamics.engine import Engine
from dynamics.state import State

E_A, NU_A, E_B, NU_B = 40e9, 0.25, 70e9, 0.2
R_A, R_B = 2.0e-3, 3.0e-3
RHO = 2700.0
NORMAL = np.array([0.6, -0.48, 0.64])            # off every axis, unit length
CENTRE_A = np.array([0.01, -0.02, 0.005])


def pair(overlap, velocities=((0, 0, 0), (0, 0, 0)), spins=((0, 0, 0), (0, 0, 0)), normal=NORMAL):
    positions = [CENTRE_A, CENTRE_A + (R_A + R_B - overlap) * np.asarray(normal)]
    return State.from_particles(positions, [R_A, R_B], RHO, [E_A, E_B], [NU_A, NU_B],
                                velocities=[list(v) for v in velocities], angular_velocities=[list(w) for w in spins])


def step(contacts, state, dt):
    forces = np.zeros((state.n_particles, 3))
    moments = np.zeros((state.n_particles, 3))
    contacts.add_forces(state, dt, forces, moments)
    return forces, moments


def hand_first_step(state, restitution, friction, rolling, dt):
    """Forces and moments of a fresh contact's first step, written out from SPEC 3.4 with vectors."""
    x, v, w, r, m = state.positions, state.velocities, state.angular_velocities, state.radii, state.masses
    d = x[1] - x[0]
    distance = np.linalg.norm(d)
    n = d / distance
    overlap = r[0] + r[1] - distance
    lever_a, lever_b = r[0] - overlap / 2, r[1] - overlap / 2
    contact_a = v[0] + np.cross(w[0], lever_a * n)
    contact_b = v[1] + np.cross(w[1], -lever_b * n)
    relative = contact_b - contact_a
    v_n = relative @ n
    v_t = relative - v_n * n
    e_star = 1 / ((1 - NU_A**2) / E_A + (1 - NU_B**2) / E_B)
    g_star = 1 / (2 * (2 - NU_A) * (1 + NU_A) / E_A + 2 * (2 - NU_B) * (1 + NU_B) / E_B)
    r_star = r[0] * r[1] / (r[0] + r[1])
    m_star = m[0] * m[1] / (m[0] + m[1])
    beta = abs(math.log(restitution)) / math.sqrt(math.log(restitution) ** 2 + math.pi**2)
    s_n = 2 * e_star * math.sqrt(r_star * overlap)
    s_t = 8 * g_star * math.sqrt(r_star * overlap)
    f_n = 4 / 3 * e_star * math.sqrt(r_star) * overlap**1.5 - 2 * math.sqrt(5 / 6) * beta * math.sqrt(s_n * m_star) * v_n
    f_t = -s_t * v_t * dt - 2 * math.sqrt(5 / 6) * beta * math.sqrt(s_t * m_star) * v_t
    if np.linalg.norm(f_t) > friction * abs(f_n):
        f_t *= friction * abs(f_n) / np.linalg.norm(f_t)
    on_b = f_n * n + f_t
    spin = w[0] - w[1]
    roll_a = -rolling * abs(f_n) * r_star * spin / np.linalg.norm(spin) if rolling else np.zeros(3)
    moment_a = np.cross(lever_a * n, -f_t) + roll_a
    moment_b = np.cross(-lever_b * n, f_t) - roll_a
    return np.array([-on_b, on_b]), np.array([moment_a, moment_b]), f_n, f_t


@pytest.mark.parametrize("friction", [10.0, 0.1])             # stick, slip
def test_spinning_partners_and_an_off_axis_normal_match_the_vector_formulas(friction):
    velocities = ((0.3, -0.1, 0.2), (-0.5, 0.4, 0.1))
    spins = ((400.0, -250.0, 150.0), (-100.0, 350.0, -300.0))
    state = pair(2e-5, velocities, spins)
    dt = 1e-6
    contacts = HertzMindlinContacts(ContactParameters(0.6, friction, 0.07))
    forces, moments = step(contacts, state, dt)
    expected_forces, expected_moments, f_n, f_t = hand_first_step(state, 0.6, friction, 0.07, dt)
    scale = np.abs(expected_forces).max()
    np.testing.assert_allclose(forces, expected_forces, rtol=1e-11, atol=1e-12 * scale)
    np.testing.assert_allclose(moments, expected_moments, rtol=1e-11, atol=1e-12 * np.abs(expected_moments).max())
    snapshot = contacts.snapshot()
    assert snapshot.normal_forces[0] == pytest.approx(f_n, rel=1e-12)
    np.testing.assert_allclose(snapshot.tangential_forces[0], f_t, rtol=1e-11, atol=1e-12 * scale)
    assert (np.linalg.norm(f_t) < friction * f_n) == (friction == 10.0)    # the two cases really differ
    assert np.linalg.norm(f_t) > 0.09 * f_n


def test_forces_are_galilean_invariant():
    velocities = ((0.02, 0.01, -0.03), (-0.01, 0.03, 0.02))
    spins = ((30.0, -20.0, 10.0), (-15.0, 25.0, 5.0))
    drift = np.array([1.7, -2.3, 0.9])
    dt = 1e-6
    results = []
    for shift in (np.zeros(3), drift):
        state = pair(2e-5, [np.add(v, shift) for v in velocities], spins)
        contacts = HertzMindlinContacts(ContactParameters(0.5, 10.0, 0.05), skin=1e-3)
        for _ in range(3):
            forces, moments = step(contacts, state, dt)
        results.append((forces, moments, contacts.get_history()["tangential_displacement"]))
    for still, moving in zip(*results):
        np.testing.assert_allclose(moving, still, rtol=1e-9, atol=1e-9 * np.abs(still).max())


def test_a_rigid_rotation_of_the_pair_makes_no_tangential_or_damping_force():
    """Both particles moving as one rigid body spinning with ω: the contact points move together."""
    omega = np.array([20.0, -35.0, 50.0])
    state = pair(2e-5)
    origin = np.array([0.003, 0.004, -0.002])
    state.velocities[:] = np.cross(omega, state.positions - origin)
    state.angular_velocities[:] = omega
    contacts = HertzMindlinContacts(ContactParameters(0.3, 10.0, 0.1))
    forces, moments = step(contacts, state, 1e-6)
    e_star = 1 / ((1 - NU_A**2) / E_A + (1 - NU_B**2) / E_B)
    hertz = 4 / 3 * e_star * math.sqrt(R_A * R_B / (R_A + R_B)) * 2e-5**1.5
    np.testing.assert_allclose(forces[1], hertz * NORMAL, rtol=1e-9, atol=1e-9 * hertz)
    np.testing.assert_allclose(forces[0], -forces[1], rtol=1e-14)
    np.testing.assert_allclose(moments, 0, atol=1e-9 * hertz * R_A)


def test_separation_clears_the_tangential_history_and_re_contact_starts_afresh():
    sliding = ((0, 0, 0), (0.02, 0.05, -0.03))
    state = pair(2e-5, sliding)
    contacts = HertzMindlinContacts(ContactParameters(0.5, 10.0), skin=1e-3)
    for _ in range(4):
        step(contacts, state, 1e-6)
    assert np.abs(contacts.get_history()["tangential_displacement"]).max() > 0
    touching = state.positions[1].copy()
    state.positions[1] = CENTRE_A + (R_A + R_B + 5e-5) * NORMAL     # apart, within the skin: no rebuild
    forces, moments = step(contacts, state, 1e-6)
    assert contacts.neighbours.builds == 1
    assert np.all(forces == 0) and np.all(moments == 0) and contacts.active_contacts == 0
    assert len(contacts.get_history()["pairs"]) == 0 and len(contacts.snapshot().pairs) == 0
    state.positions[1] = touching
    again, again_moments = step(contacts, state, 1e-6)
    fresh, fresh_moments = step(HertzMindlinContacts(ContactParameters(0.5, 10.0), skin=1e-3), pair(2e-5, sliding),
                                1e-6)
    assert contacts.neighbours.builds == 1 and contacts.active_contacts == 1
    assert np.abs(np.cross(fresh[1], NORMAL)).max() > 0
    np.testing.assert_array_equal(again, fresh)
    np.testing.assert_array_equal(again_moments, fresh_moments)


def test_a_contact_that_only_just_separates_has_no_force():
    state = pair(0.0, ((0, 0, 0), (0, 0.05, 0)))
    state.positions[1] = CENTRE_A + (R_A + R_B) * NORMAL * (1 + 1e-12)
    contacts = HertzMindlinContacts(ContactParameters(), skin=1e-3)
    forces, _ = step(contacts, state, 1e-6)
    assert np.all(forces == 0) and contacts.active_contacts == 0 and contacts.load_carrying_contacts == 0


def sliding_run(steps, skin, restore=None, split=None):
    """Two particles pressed together and sliding: the uninterrupted run, or one resumed at ``split``."""
    def fresh():
        return State.from_particles([[0, 0, 0], [R_A + R_B - 1e-5, 0, 0]], [R_A, R_B], RHO, [E_A, E_B],
                                    [NU_A, NU_B], velocities=[[0, 0, 0], [0, 0.05, 0.02]])
    parameters = ContactParameters(0.5, 0.5)
    dt = 1e-8
    if split is None:
        engine = Engine(fresh(), [HertzMindlinContacts(parameters, skin=skin)], dt)
        engine.run(steps)
        return engine
    first = Engine(fresh(), [HertzMindlinContacts(parameters, skin=skin)], dt).run(split)
    checkpoint = first.histories()
    resumed = Engine(State.from_arrays(first.state.as_arrays()), [HertzMindlinContacts(parameters, skin=skin)], dt)
    resumed.restore(checkpoint)
    resumed.run(steps - split)
    return resumed


def test_resume_then_rebuilds_at_every_step_continue_like_the_uninterrupted_run():
    """The restored checkpoint history is applied at the first neighbour build only: with skin 0 the
    list is rebuilt at every step after the resume, and each must carry the current history."""
    straight = sliding_run(40, skin=0.0)
    resumed = sliding_run(40, skin=0.0, split=20)
    np.testing.assert_allclose(resumed.state.velocities, straight.state.velocities, rtol=1e-12, atol=1e-18)
    np.testing.assert_allclose(resumed.state.positions, straight.state.positions, rtol=1e-14)
    straight_history, resumed_history = straight.histories(), resumed.histories()
    for key, values in straight_history.items():
        np.testing.assert_allclose(resumed_history[key], values, rtol=1e-12, atol=1e-24)


def test_a_history_restored_before_the_first_step_is_used_once():
    """Restored δ_t gives −S_t δ_t at once; sliding on, a list rebuilt at every step (skin 0) gives
    what a list never rebuilt gives; restoring an empty history then clears it."""
    stored = np.cross(NORMAL, [0.0, 0.0, 1.0]) * 1e-7                           # in the contact plane
    g_star = 1 / (2 * (2 - NU_A) * (1 + NU_A) / E_A + 2 * (2 - NU_B) * (1 + NU_B) / E_B)
    s_t = 8 * g_star * math.sqrt(R_A * R_B / (R_A + R_B) * 2e-5)
    runs = []
    for skin in (0.0, 1e-3):
        state = pair(2e-5)
        contacts = HertzMindlinContacts(ContactParameters(1.0, 10.0), skin=skin)
        contacts.set_history({"pairs": [[0, 1]], "tangential_displacement": [stored]})
        first, _ = step(contacts, state, 1e-6)
        tangential = first[1] - (first[1] @ NORMAL) * NORMAL
        np.testing.assert_allclose(tangential, -s_t * stored, rtol=1e-9, atol=1e-12 * s_t * 1e-7)
        state.velocities[1] = (0.0, 0.0, 0.04)
        for _ in range(4):
            state.positions[1] += state.velocities[1] * 1e-6      # moved: a skin-0 list is rebuilt
            forces, _ = step(contacts, state, 1e-6)
        runs.append((contacts, forces, contacts.get_history()["tangential_displacement"]))
    (rebuilt, forces_rebuilt, history_rebuilt), (kept, forces_kept, history_kept) = runs
    assert rebuilt.neighbours.builds == 5 and kept.neighbours.builds == 1
    np.testing.assert_allclose(forces_rebuilt, forces_kept, rtol=1e-12)
    np.testing.assert_allclose(history_rebuilt, history_kept, rtol=1e-12)
    assert np.linalg.norm(history_kept[0] - stored) > 0.5 * np.linalg.norm(stored)     # it really slid
    contacts, state = rebuilt, pair(2e-5)
    contacts.set_history({"pairs": np.zeros((0, 2), int), "tangential_displacement": np.zeros((0, 3))})
    cleared, _ = step(contacts, state, 1e-6)
    assert np.abs(cleared[1] - (cleared[1] @ NORMAL) * NORMAL).max() < 1e-12 * np.abs(cleared[1]).max()


def test_effective_moduli_mix_both_materials():
    e_star = effective_youngs_modulus(E_A, NU_A, E_B, NU_B)
    g_star = effective_shear_modulus(E_A, NU_A, E_B, NU_B)
    assert e_star == pytest.approx(1 / ((1 - NU_A**2) / E_A + (1 - NU_B**2) / E_B), rel=1e-14)
    assert g_star == pytest.approx(1 / (2 * (2 - NU_A) * (1 + NU_A) / E_A + 2 * (2 - NU_B) * (1 + NU_B) / E_B),
                                   rel=1e-14)
    assert effective_shear_modulus(E_B, NU_B, E_A, NU_A) == pytest.approx(g_star, rel=1e-14)
    # a rigid partner leaves one material: G* = E/(2 (2 − ν)(1 + ν)); equal spheres halve it
    assert effective_shear_modulus(E_A, NU_A, np.inf, 0.0) == pytest.approx(E_A / (2 * 1.75 * 1.25), rel=1e-14)
    assert effective_shear_modulus(E_B, NU_B, E_B, NU_B) == pytest.approx(E_B / (4 * 1.8 * 1.2), rel=1e-14)
    assert effective_youngs_modulus(E_B, NU_B, np.inf, 0.3) == pytest.approx(E_B / (1 - NU_B**2), rel=1e-14)


@pytest.mark.parametrize("table, message", [
    (np.ones((2, 3)), "{} must be a scalar or a square table"), (np.ones(2), "{} must be a scalar or a square"),
    (np.ones((2, 2, 2)), "{} must be a scalar or a square table"), (np.ones((1, 1)), "{} table covers 1 particle"),
])
def test_type_tables_must_be_square_and_cover_every_type(table, message):
    state = pair(1e-5)
    state.type_id = np.array([0, 1])
    for name in ("restitution", "sliding_friction", "rolling_friction"):
        parameters = ContactParameters(**{name: 0.5 * table})
        with pytest.raises(ValueError, match=message.format(name)):
            step(HertzMindlinContacts(parameters), state, 1e-6)


def test_a_larger_table_than_the_types_is_accepted():
    table = np.array([[0.5, 0.4, 0.3], [0.4, 0.5, 0.2], [0.3, 0.2, 0.9]])
    damping, friction, rolling = ContactParameters(restitution=table, sliding_friction=table,
                                                   rolling_friction=table).tables(2)
    np.testing.assert_array_equal(friction, table)
    np.testing.assert_allclose(damping, damping_ratio(table), rtol=1e-15)


def test_default_parameters_are_the_reference_case_of_spec_4_2():
    """e = 0.5, μ_s = 1.0, μ_r = 0 (SPEC 4.2): the same forces as those set explicitly, in slip."""
    state = pair(2e-5, ((0, 0, 0), (0.5, 10.0, -0.4)), ((0, 0, 0), (0, 50.0, 0)))
    defaults, default_moments = step(HertzMindlinContacts(), state, 1e-5)
    explicit, explicit_moments = step(HertzMindlinContacts(ContactParameters(0.5, 1.0, 0.0)), state, 1e-5)
    np.testing.assert_array_equal(defaults, explicit)
    np.testing.assert_array_equal(default_moments, explicit_moments)
    expected, _, f_n, f_t = hand_first_step(state, 0.5, 1.0, 0.0, 1e-5)
    assert np.linalg.norm(f_t) == pytest.approx(1.0 * f_n, rel=1e-12)          # slipping: the cap is μ_s = 1
    np.testing.assert_allclose(defaults, expected, rtol=1e-11, atol=1e-12 * np.abs(expected).max())


def test_pressed_and_touching_counts():
    # A–B pressed (approaching), B–C touching but pulled apart fast enough for F_n < 0, D far away
    positions = [[0, 0, 0], [R_A + R_A - 1e-5, 0, 0], [3 * R_A - 2e-5 + R_A, 0, 0], [0.1, 0, 0]]
    state = State.from_particles(positions, [R_A] * 4, RHO, E_A, NU_A,
                                 velocities=[[0, 0, 0], [0, 0, 0], [50.0, 0, 0], [0, 0, 0]])
    contacts = HertzMindlinContacts(ContactParameters(0.1), skin=1e-3)
    step(contacts, state, 1e-8)
    assert contacts.active_contacts == 2 and contacts.load_carrying_contacts == 1
    snapshot = contacts.snapshot()
    np.testing.assert_array_equal(snapshot.pairs, [[0, 1], [1, 2]])
    assert snapshot.normal_forces[0] > 0 > snapshot.normal_forces[1]


def test_particle_count_and_type_changes_are_rejected():
    state = pair(1e-5)
    contacts = HertzMindlinContacts(skin=1e-3)
    step(contacts, state, 1e-6)
    state.type_id = np.array([0, 1])
    with pytest.raises(ValueError, match="particle 1 has type_id 1"):
        step(contacts, state, 1e-6)
    state.type_id = np.array([-1, 0])
    with pytest.raises(ValueError, match="particle 0 has a negative type_id"):
        step(contacts, state, 1e-6)
    bigger = State.from_particles([[0, 0, 0], [1, 0, 0], [2, 0, 0]], [R_A] * 3, RHO, E_A, NU_A)
    with pytest.raises(ValueError, match="has 3 particles"):
        step(contacts, bigger, 1e-6)


@pytest.mark.parametrize("skin", [-1e-4, np.inf, np.nan])
def test_bad_skin_is_rejected(skin):
    with pytest.raises(ValueError, match="skin"):
        HertzMindlinContacts(skin=skin)


@pytest.mark.parametrize("history, message", [
    ({"pairs": [[1, 0]], "tangential_displacement": [[0, 0, 0]]}, "not ordered"),
    ({"pairs": [[0, 1], [0, 2]], "tangential_displacement": [[0, 0, 0]]}, "2 pairs but 1"),
    ({"pairs": [[0, 1]], "tangential_displacement": [[np.nan, 0, 0]]}, "NaN"),
])
def test_bad_histories_are_rejected(history, message):
    with pytest.raises(ValueError, match=message):
        HertzMindlinContacts().set_history(history)


def test_elastic_energy_is_the_hertz_potential():
    state = pair(3e-5)
    contacts = HertzMindlinContacts()
    step(contacts, state, 1e-6)
    e_star = 1 / ((1 - NU_A**2) / E_A + (1 - NU_B**2) / E_B)
    r_star = R_A * R_B / (R_A + R_B)
    assert contacts.elastic_energy(state) == pytest.approx(8 / 15 * e_star * math.sqrt(r_star) * 3e-5**2.5, rel=1e-9)


@pytest.mark.parametrize("restitution, bad", [([0.5, 1.5, 1.0], "[1.5]"), ([0.5, np.nan], "[nan]"),
                                              ([1.0, 0.0, 0.2], "[0.0]")])
def test_a_bad_restitution_is_named_among_good_ones(restitution, bad):
    with pytest.raises(ValueError, match=f"must lie in \\(0, 1\\]; got {re.escape(bad)}$"):
        damping_ratio(np.array(restitution))


def test_rolling_friction_of_one_gives_its_torque():
    state = pair(2e-5, spins=((0, 0, 0), (20.0, -30.0, 10.0)))
    _, moments = step(HertzMindlinContacts(ContactParameters(1.0, 10.0, 1.0)), state, 1e-6)
    _, expected, _, _ = hand_first_step(state, 1.0, 10.0, 1.0, 1e-6)
    np.testing.assert_allclose(moments, expected, rtol=1e-11, atol=1e-12 * np.abs(expected).max())


def test_three_particles_at_one_point_name_the_first_pair():
    state = State.from_particles([[0, 0, 0]] * 3, [R_A] * 3, RHO, E_A, NU_A)
    with pytest.raises(ValueError, match="particles 0 and 1 sit at the same point"):
        step(HertzMindlinContacts(), state, 1e-6)


@pytest.mark.parametrize("component", [0, 1, 2])
def test_a_restored_history_of_a_pair_that_does_not_touch_is_dropped(component):
    state = pair(-1e-5)                                   # 10 μm apart, inside the skin
    stored = np.zeros(3)
    stored[component] = 1e-7
    contacts = HertzMindlinContacts(skin=1e-3)
    contacts.set_history({"pairs": [[0, 1]], "tangential_displacement": [stored]})
    forces, _ = step(contacts, state, 1e-6)
    assert np.all(forces == 0) and len(contacts.get_history()["pairs"]) == 0


def test_a_fresh_component_reports_no_contacts():
    contacts = HertzMindlinContacts()
    assert contacts.active_contacts == 0 and contacts.load_carrying_contacts == 0
    snapshot = contacts.snapshot()
    assert snapshot.pairs.shape == (0, 2) and snapshot.tangential_forces.shape == (0, 3)
    assert len(contacts.get_history()["pairs"]) == 0


def test_history_is_carried_when_other_pairs_leave_the_neighbour_list():
    """A third particle near B (listed, never touching) flies off and forces a rebuild: the A–B history
    is carried to the new list, so A and B feel what they feel without the third particle."""
    sliding = ((0, 0, 0), (0.0, 0.03, 0.02))
    runs = []
    for with_third in (False, True):
        state = pair(2e-5, sliding)
        if with_third:
            third = state.positions[1] + (R_B + R_A + 2e-4) * NORMAL
            state = State.from_particles(np.vstack([state.positions, third]), [R_A, R_B, R_A], RHO,
                                         [E_A, E_B, E_A], [NU_A, NU_B, NU_A],
                                         velocities=[[0, 0, 0], list(sliding[1]), [0, 0, 0]])
        contacts = HertzMindlinContacts(ContactParameters(0.5, 10.0), skin=1e-3)
        for k in range(6):
            if with_third and k == 3:
                state.positions[2] += 0.05 * NORMAL        # far beyond the skin: a rebuild
            forces, moments = step(contacts, state, 1e-6)
            if with_third and k == 0:
                assert len(contacts.neighbours.pairs) == 2         # B and the third one are listed
        if with_third:
            assert contacts.neighbours.builds == 2 and len(contacts.neighbours.pairs) == 1
        runs.append((forces[:2], moments[:2], contacts.get_history()["tangential_displacement"]))
    for alone, among in zip(*runs):
        np.testing.assert_array_equal(among, alone)


@pytest.mark.parametrize("name", ["sliding_friction", "rolling_friction"])
def test_an_infinite_entry_of_a_friction_table_is_rejected_by_name(name):
    table = np.array([[0.5, np.inf], [np.inf, 0.5]])
    with pytest.raises(ValueError, match=f"{name} must be finite"):
        ContactParameters(**{name: table}).tables(2)


def test_a_fresh_component_exports_an_empty_history_of_matching_shapes():
    history = HertzMindlinContacts().get_history()
    assert history["pairs"].shape == (0, 2) and history["tangential_displacement"].shape == (0, 3)


@pytest.mark.parametrize("name", ["sliding_friction", "rolling_friction"])
def test_one_negative_entry_of_a_friction_table_is_rejected_by_name(name):
    table = np.array([[0.5, -0.1], [-0.1, 0.5]])
    with pytest.raises(ValueError, match=f"{name} must be finite and ≥ 0"):
        ContactParameters(**{name: table}).tables(2)
