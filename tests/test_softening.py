"""The softening bond law (``dynamics.laws.softening``) against its closed form and invariants.

The expected values are computed here from the law as docs/dynamics.md writes it, with the
stresses of ``bondframe.element.bond_stresses`` and the energy ½ F_βᵀ K_ββ⁻¹ F_β of
``bondframe``'s K — independent of the kernel's own formulas — and with the effective forces of
an unbreakable brittle twin bond driven by the same motion.
"""
import copy

import numpy as np
import pytest

from bondframe.element import bond_stresses, circular_bond_stiffness
from dynamics.damping import CundallDamping
from dynamics.bonds import BondForces, attach_bonds, bond_end_forces, bond_strain_energy
from dynamics.engine import Engine
from dynamics.integrate import kinetic_energy
from dynamics.state import State
from dynamics.timestep import gershgorin_time_step
from dynamics.verify.conservation import bonded_cluster

AXIS = np.array([0.3, 0.2, 0.1])
X_HAT = AXIS / np.linalg.norm(AXIS)
Y_HAT = np.cross(X_HAT, [0.0, 0.0, 1.0]) / np.linalg.norm(np.cross(X_HAT, [0.0, 0.0, 1.0]))
Z_HAT = np.cross(X_HAT, Y_HAT)
E_BOND, NU_BOND, RADIUS = 30e9, 0.2, 0.05
STRENGTHS = np.array([[5e6, 60e6, 4e6]])                 # σ_T, σ_C, τ [Pa]
ONSET, FRACTURE_ENERGY = 0.55, 400.0                     # φ, G_f [J/m²]
AREA = np.pi * RADIUS**2

#: per load case: (velocity of particle 1 [m/s], its angular velocity [rad/s]) over Δt = 1 s steps
MOTIONS = {
    "tension": (6e-8 * X_HAT, np.zeros(3)),
    "bending": (np.zeros(3), 1.2e-6 * Y_HAT),
    "torsion": (np.zeros(3), 2.5e-6 * X_HAT),
    "shear": (2.5e-7 * Z_HAT, np.zeros(3)),
}


def stress_ratio(kappa, onset, end):
    """s(κ) of docs/dynamics.md, written out independently of the kernel."""
    peak = 2.0 - onset
    if kappa <= onset:
        return kappa
    if kappa <= peak:
        return 1.0 - (peak - kappa) ** 2 / (4.0 * (1.0 - onset))
    return max(0.0, 1.0 - (kappa - peak) / (end - peak)) if end > peak else 0.0


def softening_end(onset, area):
    prepeak = onset**2 / 2 + 2 * (1 - onset) - 2 / 3 * (1 - onset) ** 2
    return 2.0 - onset + 2.0 * max(area - prepeak, 0.0)


def pair(softening=None, strengths=STRENGTHS):
    state = State.from_particles([[0, 0, 0], AXIS], 0.1, 1000.0, 1e9, 0.3)
    return attach_bonds(state, [[0, 1]], E_BOND, NU_BOND, radius=RADIUS, strengths=strengths, softening=softening)


def drive(states_and_components, velocity, spin, steps):
    """Move particle 1 by ``velocity`` Δt (Δt = 1 s) and turn it by ``spin`` Δt per step; yield each step."""
    for step in range(steps):
        for state, component in states_and_components:
            if not state.bond_intact[0]:
                continue
            state.velocities[1] = velocity
            state.angular_velocities[1] = spin
            state.positions[1] += velocity
            component.add_forces(state, 1.0, np.zeros((2, 3)), np.zeros((2, 3)))
        yield step


#: K_ββ of the bond (its end-β block), from bondframe's element: the same for every step
K_BETA = circular_bond_stiffness(np.array([np.linalg.norm(AXIS)]), np.array([RADIUS]), np.array([E_BOND]),
                                 np.array([NU_BOND]), np.array([10 / 9]))[0][6:, 6:]


def expected_damage(effective, damage):
    """D from the effective end forces (12,) of the twin bond by the law of docs/dynamics.md."""
    tension, compression, shear = (float(s[0]) for s in bond_stresses(effective[None], np.array([RADIUS])))
    eta = max(tension / STRENGTHS[0, 0], shear / STRENGTHS[0, 2], 0.0)
    beta = effective[6:]
    psi = 0.5 * beta @ np.linalg.solve(K_BETA, beta)
    if eta <= ONSET:
        return damage
    end = softening_end(ONSET, FRACTURE_ENERGY * AREA * eta**2 / (2.0 * psi))
    return max(damage, 1.0 - stress_ratio(eta, ONSET, end) / eta)


@pytest.mark.parametrize("case", list(MOTIONS))
def test_single_bond_follows_the_closed_form_and_dissipates_fracture_energy_times_area(case):
    """Prescribed end motion in tension, bending, torsion and transverse shear: the carried forces
    are (1 − D) × the effective forces with D of the closed form at every step; the energy
    dissipated to removal is G_f A (removal at D = 1, so the whole curve is traversed)."""
    soft, twin = pair((ONSET, FRACTURE_ENERGY)), pair(None, np.full((1, 3), np.inf))
    components = [(soft, BondForces(soft, removal_damage=1.0)), (twin, BondForces(twin))]
    velocity, spin = MOTIONS[case]
    damage, removed_at, steps = 0.0, None, 0
    got_damage, want_damage, carried, expected, scale = [], [], [], [], []     # every step, checked at the end
    for step in drive(components, velocity, spin, 20000):
        effective = bond_end_forces(twin)[0]
        if not soft.bond_intact[0]:
            removed_at = step
            break
        damage = expected_damage(effective, damage)
        got_damage.append(soft.bond_damage[0])
        want_damage.append(damage)
        carried.append(bond_end_forces(soft)[0])
        expected.append((1.0 - damage) * effective)
        scale.append(np.abs(effective).max())
        steps = step
    assert removed_at is not None and max(want_damage) > 0.5 and steps > 500
    np.testing.assert_allclose(got_damage, want_damage, rtol=1e-9, atol=1e-12)
    np.testing.assert_array_less(np.abs(np.array(carried) - np.array(expected)).max(axis=1),
                                 1e-9 * np.array(scale) + 1e-300)
    # transverse shear turns the chord by up to δ/L ≈ 6e-3 rad before removal: the loading is not
    # exactly proportional (measured 1.5e-3 off); the other three are proportional (1e-7 off)
    tolerance = 3e-3 if case == "shear" else 1e-6
    assert soft.bond_dissipated_energy[0] == pytest.approx(FRACTURE_ENERGY * AREA, rel=tolerance)
    assert soft.bond_break_mode[0] == (3 if case == "torsion" else 1)


def test_tension_force_history_is_the_closed_form_and_the_energy_does_not_depend_on_the_bond_length():
    """Pure tension: N = A σ_T s(η) with η = E δ/(L σ_T) and κ_f from S = G_f E/(σ_T² L); doubling
    L leaves the dissipated energy G_f A unchanged (the crack-band scaling)."""
    energies = []
    for scale in (1.0, 2.0):
        state = State.from_particles([[0, 0, 0], scale * AXIS], 0.1, 1000.0, 1e9, 0.3)
        attach_bonds(state, [[0, 1]], E_BOND, NU_BOND, radius=RADIUS, strengths=STRENGTHS,
                     softening=(ONSET, 4 * FRACTURE_ENERGY))
        component = BondForces(state)
        length, sigma = scale * np.linalg.norm(AXIS), STRENGTHS[0, 0]
        end = softening_end(ONSET, 4 * FRACTURE_ENERGY * E_BOND / (sigma**2 * length))
        velocity = 2e-7 * scale * X_HAT
        for step in drive([(state, component)], velocity, np.zeros(3), 40000):
            if not state.bond_intact[0]:
                break
            eta = E_BOND * (step + 1) * np.linalg.norm(velocity) / (length * sigma)
            np.testing.assert_allclose(bond_end_forces(state)[0, 6], AREA * sigma * stress_ratio(eta, ONSET, end),
                                       rtol=1e-9, atol=1e-9 * AREA * sigma)
        assert not state.bond_intact[0]
        energies.append(state.bond_dissipated_energy[0])
    # removal at the default D_max = 0.999 leaves out a sliver of the curve's tail
    np.testing.assert_allclose(energies, 4 * FRACTURE_ENERGY * AREA, rtol=1e-3)
    assert energies[0] == pytest.approx(energies[1], rel=1e-4)


def test_unloading_and_reloading_follow_the_secant_and_create_no_energy():
    """Tension into the softening branch, back to zero elongation, then forward again: D and the
    dissipated energy stay fixed, the force is (1 − D) E A/L δ, the closed cycle's work is zero, and
    past the earlier maximum the bond softens again."""
    state = pair((ONSET, FRACTURE_ENERGY))
    component = BondForces(state)
    stiffness = E_BOND * AREA / np.linalg.norm(AXIS)
    rate = 8e-8

    def elongation():
        return np.linalg.norm(state.positions[1]) - np.linalg.norm(AXIS)

    forward = list(drive([(state, component)], rate * X_HAT, np.zeros(3), 1500))
    assert 0.2 < state.bond_damage[0] < 0.9
    damage, dissipated = state.bond_damage[0], state.bond_dissipated_energy[0]
    work, previous, unloading = 0.0, (elongation(), bond_end_forces(state)[0, 6]), 0
    for direction in (-1.0, 1.0):                # unload to zero elongation, then reload as far
        for _ in drive([(state, component)], direction * rate * X_HAT, np.zeros(3),
                       2 * len(forward) if direction < 0 else unloading):
            unloading += direction < 0
            delta, force = elongation(), bond_end_forces(state)[0, 6]
            work += 0.5 * (force + previous[1]) * (delta - previous[0])
            previous = (delta, force)
            assert state.bond_damage[0] == pytest.approx(damage, rel=1e-12)
            assert state.bond_dissipated_energy[0] == pytest.approx(dissipated, rel=1e-12)
            assert force == pytest.approx((1.0 - damage) * stiffness * delta, rel=1e-9, abs=1e-9 * stiffness * rate)
            if direction < 0 and delta <= rate / 2:
                break
    cycle_scale = (1.0 - damage) * stiffness * elongation() ** 2
    assert abs(elongation() - rate * len(forward)) < 1e-9 * rate * len(forward)
    assert abs(work) < 1e-9 * cycle_scale
    list(drive([(state, component)], rate * X_HAT, np.zeros(3), 50))
    assert state.bond_damage[0] > damage and state.bond_dissipated_energy[0] > dissipated


def test_compression_does_not_soften_and_crushes_at_the_carried_compressive_strength():
    """Axial compression never enters the measure: D stays 0 up to σ_C, where the bond breaks in
    compression as the brittle law breaks it (at the same step)."""
    soft, brittle = pair((ONSET, FRACTURE_ENERGY)), pair()
    components = [(soft, BondForces(soft)), (brittle, BondForces(brittle))]
    broke = {}
    for step in drive(components, -5e-7 * X_HAT, np.zeros(3), 5000):
        assert soft.bond_damage[0] == 0.0
        for name, state in (("softening", soft), ("brittle", brittle)):
            if not state.bond_intact[0]:
                broke.setdefault(name, step)
        if len(broke) == 2:
            break
    assert broke["softening"] == broke["brittle"] > 100
    assert soft.bond_break_mode[0] == brittle.bond_break_mode[0] == 2


@pytest.mark.parametrize("spin", [1.0, 10.0])
def test_brittle_limit_of_the_softening_law_is_the_brittle_law_bit_for_bit(spin):
    """φ = 1, G_f = 0 through the softening kernel path: forces, frames, loads, breaks and their
    modes and times equal the brittle law's exactly, with bonds breaking in every mode (and, at
    the higher spin, bonds redone by the libm path)."""
    base = bonded_cluster(4, seed=3, speed=2e-2, spin=spin)
    dt = 0.2 * gershgorin_time_step(base)
    rng = np.random.default_rng(1)
    base.bond_strengths = np.abs(rng.normal(1.0, 0.3, (base.n_bonds, 3))) * np.array([8e5, 6e5, 3e5])
    brittle, limit = copy.deepcopy(base), copy.deepcopy(base)
    limit.bond_softening[:] = (1.0, 0.0)
    engines = [Engine(brittle, [BondForces(brittle, slices=3)], dt),
               Engine(limit, [BondForces(limit, slices=3, softening=True)], dt)]
    assert engines[1].components[0].softening and not engines[0].components[0].softening
    for _ in range(300):
        for engine in engines:
            engine.step()
        np.testing.assert_array_equal(engines[0].forces, engines[1].forces)
        np.testing.assert_array_equal(engines[0].moments, engines[1].moments)
    for name in ("bond_alpha_forces", "bond_axes", "bond_intact", "bond_break_mode", "bond_break_time",
                 "positions", "velocities", "angular_velocities"):
        np.testing.assert_array_equal(getattr(brittle, name), getattr(limit, name))
    modes = np.bincount(brittle.bond_break_mode, minlength=4)
    assert (modes[1:] >= 3).all() and limit.bond_damage[limit.bond_intact].max() == 0.0


def pulled_bar(particles, length=0.06, bond_radius=2e-3):
    """Energy [J] dissipated by a bar of ``particles`` particles (bond radius fixed), one bond 2 %
    weaker so that the crack localises, pulled apart slowly to the first removal, and the count of
    removed bonds."""
    spacing = length / (particles - 1)
    positions = np.zeros((particles, 3))
    positions[:, 0] = np.arange(particles) * spacing
    state = State.from_particles(positions, 0.5 * spacing, 2700.0, 40e9, 0.25)
    pairs = np.column_stack([np.arange(particles - 1), np.arange(1, particles)])
    strengths = np.tile([3e6, 60e6, 3e6], (particles - 1, 1))
    strengths[(particles - 1) // 2, 0] *= 0.98
    attach_bonds(state, pairs, E_BOND, NU_BOND, radius=bond_radius, strengths=strengths, softening=(ONSET, 50.0))
    state.fixed[0] = state.fixed[-1] = True
    state.prescribed_velocity[-1, 0] = 2e-3                           # m/s
    engine = Engine(state, [BondForces(state), CundallDamping(0.3)], 0.3 * gershgorin_time_step(state))
    while state.bond_intact.all():
        engine.run(200)
    engine.run(2000)
    return state.bond_dissipated_energy.sum(), np.count_nonzero(~state.bond_intact)


def test_a_pulled_bar_dissipates_the_same_energy_whatever_its_particle_count():
    """A 60 mm bar of 4, 8 or 16 particles: the energy dissipated (the one crack, G_f A, plus the
    damage spread along the bar before the peak, a volume term) agrees within 5 %."""
    results = [pulled_bar(particles) for particles in (4, 8, 16)]
    energies = np.array([energy for energy, _ in results])
    assert all(removed == 1 for _, removed in results)
    assert energies.min() > 50.0 * np.pi * 2e-3**2
    assert energies.max() / energies.min() - 1 < 0.05


def test_energy_balance_of_a_damaged_specimen():
    """A bonded block pulled at its top layer (bottom held; no contacts, no damping): the work of the
    prescribed layer equals kinetic + elastic + dissipated energy within 1 %, after damage has
    spread and some bonds have been removed."""
    state = bonded_cluster(5, seed=2)
    state.bond_strengths = np.tile([2e6, 60e6, 4e6], (state.n_bonds, 1)) * np.random.default_rng(4).uniform(
        0.7, 1.3, (state.n_bonds, 1))
    state.bond_softening[:] = (0.5, 0.5)
    z = state.positions[:, 2]
    bottom, top = z < z.min() + 0.3e-3, z > z.max() - 0.3e-3
    state.fixed[bottom | top] = True
    state.prescribed_velocity[top, 2] = 0.05                        # m/s
    engine = Engine(state, [BondForces(state)], 0.2 * gershgorin_time_step(state))
    start = kinetic_energy(state) + bond_strain_energy(state)
    work = 0.0
    reaction = -engine.forces[top, 2].sum()
    for _ in range(6000):
        engine.step()
        new_reaction = -engine.forces[top, 2].sum()
        work += 0.5 * (reaction + new_reaction) * 0.05 * engine.time_step
        reaction = new_reaction
        if np.count_nonzero(~state.bond_intact) > 0.1 * state.n_bonds:
            break
    dissipated = state.bond_dissipated_energy.sum()
    balance = kinetic_energy(state) + bond_strain_energy(state) + dissipated - start
    assert np.count_nonzero(~state.bond_intact) > 5 and np.count_nonzero(state.bond_damage > 0.1) > 20
    assert dissipated > 0.3 * work
    assert balance == pytest.approx(work, rel=1e-2)


def test_scene_and_component_refuse_bad_softening_parameters():
    from dynamics.scene import SceneParameters
    for key, value, words in [("bond_law", "plastic", "bond_law"),
                              ("bond_softening_onset", 0.0, "bond_softening_onset must lie in"),
                              ("bond_softening_onset", 1.5, "bond_softening_onset must lie in"),
                              ("bond_fracture_energy_j_m2", -1.0, "bond_fracture_energy_j_m2 must be a finite"),
                              ("bond_fracture_energy_j_m2", float("nan"), "bond_fracture_energy_j_m2 must be a finite"),
                              ("bond_removal_damage", 0.0, "bond_removal_damage must lie in")]:
        with pytest.raises(ValueError, match=words):
            SceneParameters(**{key: value})
    with pytest.raises(ValueError, match="softening=False"):
        BondForces(pair((ONSET, FRACTURE_ENERGY)), softening=False)
    with pytest.raises(ValueError, match="removal"):
        BondForces(pair((ONSET, FRACTURE_ENERGY)), removal_damage=1.5)
    from dynamics.total_deformation import CorotationalBondForces
    with pytest.raises(ValueError, match="brittle bond law only"):
        CorotationalBondForces(pair((ONSET, FRACTURE_ENERGY)))


def test_uniaxial_command_runs_the_softening_law_and_logs_the_energy_of_each_removed_bond(tmp_path):
    """``bondframe uniaxial --set bond_law=softening`` on the tiny cylinder: the run finishes, every
    logged removal carries a positive dissipated energy, the summary records the law and the bonds of
    its concrete (``softening.CONCRETE``, which the preset takes with the law), and the bonds lose
    stiffness before the peak: ε_c exceeds the brittle reference's on the same packing."""
    import csv
    import json

    from bondframe.cli import main

    summaries = {}
    for law in ("brittle", "softening"):
        out = tmp_path / law
        code = main(["uniaxial", "--preset", "tiny", "--out", str(out), "--no-progress", "--single-thread",
                     "--no-plots", "--set", "strain_rate_per_s=10", "--set", "time_step_s=2e-7",
                     "--set", f"bond_law={law}"])
        assert code == 0
        summaries[law] = json.loads((out / "summary.json").read_text())
        with open(out / "breakage.csv", newline="") as handle:
            rows = list(csv.DictReader(handle))
        assert rows
        if law == "softening":
            assert all(float(row["dissipated_energy_j"]) > 0 for row in rows)
        else:
            assert "dissipated_energy_j" not in rows[0]
    assert summaries["softening"]["inputs"]["bond_law"] == "softening"
    from dynamics.laws.softening import CONCRETE                  # the law's concrete, as the preset took it
    assert {key: summaries["softening"]["inputs"][key] for key in CONCRETE} == CONCRETE
    assert {key: summaries["brittle"]["inputs"][key] for key in CONCRETE} != CONCRETE
    assert summaries["softening"]["strain_at_peak"] > 1.1 * summaries["brittle"]["strain_at_peak"]


def test_the_softening_concrete_scene_file_is_the_measured_one():
    """examples/softening_concrete.toml holds exactly the parameters the committed benchmark measured
    (benchmarks/results/softening_reference.json) and the row chosen in softening_choice.json."""
    import json
    from pathlib import Path

    from dynamics.scene import load_scene_file

    root = Path(__file__).resolve().parents[1]
    p = load_scene_file(root / "examples" / "softening_concrete.toml")
    measured = json.loads((root / "benchmarks" / "results" / "softening_reference.json").read_text())
    written = p.as_dict()                       # as a scene file writes them (time_step_s = "auto")
    for key, value in measured["overrides"].items():
        assert written[key] == value, key
    assert p.bond_law == "softening"
    chosen = [row for row in json.loads((root / "benchmarks" / "results" / "softening_choice.json").read_text())["rows"]
              if row["config"] == measured["chosen_config"]][0]
    assert (p.bond_softening_onset, p.bond_fracture_energy_j_m2, p.bond_youngs_modulus_pa,
            p.bond_tensile_strength_pa, p.bond_shear_strength_pa) == (
        chosen["onset"], chosen["G_f"], chosen["E_b"], chosen["S_T"], chosen["S_S"])


def test_each_bond_pair_takes_its_own_softening_parameters_or_the_scenes():
    """A two-material scene with bond_law = softening: the FRP–FRP pair's own onset and G_f reach its
    bonds, the interface pair (which gives none) takes the scene's, and the brittle law ignores both."""
    from dynamics.materials import materials_from_tables
    from dynamics.packing import Box, Packing
    from dynamics.scene import build_specimen, preset

    r, n = 1e-3, 6
    packing = Packing(np.column_stack([2 * r * np.arange(n), np.zeros(n), np.zeros(n)]), np.full(n, r),
                      Box((0.02, 0.004, 0.004)))
    frp = {"like": "concrete", "youngs_modulus_pa": 150e9}
    frp_bonds = {"like": "concrete-concrete", "youngs_modulus_pa": 200e9, "softening_onset": 0.9,
                 "fracture_energy_j_m2": 10.0}
    interface = {"like": "concrete-concrete", "tensile_strength_pa": 3e6}
    regions = [{"material": "frp", "lower_m": [5 * r, -1, -1], "upper_m": [1, 1, 1]}]
    for law in ("softening", "brittle"):
        p = preset("tiny", bond_law=law, bond_softening_onset=0.3, bond_fracture_energy_j_m2=700.0)
        materials = materials_from_tables(p, {"frp": frp}, {"frp-frp": frp_bonds, "concrete-frp": interface}, regions)
        state = build_specimen(p, packing, materials=materials).state
        assert state.bonds.tolist() == [[0, 1], [1, 2], [2, 3], [3, 4], [4, 5]]
        expected = [[0.3, 700.0]] * 3 + [[0.9, 10.0]] * 2 if law == "softening" else [[1.0, 0.0]] * 5
        np.testing.assert_array_equal(state.bond_softening, expected)
        assert BondForces(state).softening == (law == "softening")
