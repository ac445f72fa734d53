"""Three-point bending of a notched beam: the specimen, the rollers, Timoshenko's beam below
cracking, resume, the command and its size series (the fracture measures: tests/test_fracture.py)."""
import json

import numpy as np
import pytest

from bondframe.cli import main
from dynamics.engine import Engine
from dynamics.fabric import create_bonds
from dynamics.labtests.bending import TEST, BendingRig, bending_layout
from dynamics.labtests.rigs import platen_material
from dynamics.labtests.runner import physics_components, run_test, scene_time_step
from dynamics.output import read_series
from dynamics.scene import (BEAM_LENGTH_RATIO, build_specimen, make_packing, mould, preset, radii_for_mean)
from dynamics.state import State
from dynamics.studies.executors import SerialExecutor
from dynamics.studies.runs import comparable
from dynamics.studies.size_effect import run_size_series
from dynamics.walls import PlaneWall, RollerWall

#: a short, fast bending run of the tiny beam (the pin at 20 ε̇ D; ends at 0.1 % of D of pin travel)
FAST = dict(strain_rate_per_s=20.0, max_strain=0.001)


@pytest.fixture(scope="module")
def tiny():
    p = preset("beam_tiny")
    return p, make_packing(p)


def test_the_beam_mould_is_the_scaled_rilem_prism_and_no_bond_crosses_the_notch(tiny):
    p, packing = tiny
    depth, width = p.diameter_m, p.height_m
    assert mould(p).lengths == pytest.approx((BEAM_LENGTH_RATIO * depth, width, depth))
    specimen = build_specimen(p, packing)
    state = specimen.state
    x, z, r = state.positions[:, 0], state.positions[:, 2], state.radii
    a0 = 0.3 * depth
    # the notch removed the particles that cut the plane x = 0 with their centre below a₀, and only those
    cut = (np.abs(packing.positions[:, 0]) < packing.radii) & (packing.positions[:, 2] < a0)
    assert 0 < state.n_particles <= len(packing.radii) - np.count_nonzero(cut)
    assert not np.any((np.abs(x) < r) & (z < a0))
    a, b = state.positions[state.bonds[:, 0]], state.positions[state.bonds[:, 1]]
    crosses = np.sign(a[:, 0]) != np.sign(b[:, 0])
    height = a[:, 2] + (b[:, 2] - a[:, 2]) * (-a[:, 0]) / np.where(crosses, b[:, 0] - a[:, 0], 1.0)
    assert not np.any(crosses & (height < a0))              # no bond across the notch …
    assert np.count_nonzero(crosses & (height > a0)) >= 3   # … and the ligament above it is bonded
    touching, _ = create_bonds(state.positions, r, 1.0)     # no unbonded pair starts overlapping across it
    ta, tb = state.positions[touching[:, 0]], state.positions[touching[:, 1]]
    across = np.sign(ta[:, 0]) != np.sign(tb[:, 0])
    assert not np.any(across & (np.minimum(ta[:, 2], tb[:, 2]) < a0 - r.max()))
    # without a notch every particle stays and bonds cross the mid-span plane at every height
    plain = build_specimen(preset("beam_tiny", notch_depth_ratio=0.0), packing).state
    assert plain.n_particles == len(packing.radii)
    pa, pb = plain.positions[plain.bonds[:, 0]], plain.positions[plain.bonds[:, 1]]
    low = (np.sign(pa[:, 0]) != np.sign(pb[:, 0])) & (np.minimum(pa[:, 2], pb[:, 2]) < a0)
    assert np.count_nonzero(low) >= 1
    with pytest.raises(ValueError, match="notch_depth_ratio"):
        preset("beam_tiny", notch_depth_ratio=1.0)
    with pytest.raises(ValueError, match="needs a beam"):
        TEST.check_specimen(preset("tiny"))


def test_a_roller_pushes_a_particle_outside_it_along_the_radius():
    """δ_n = R + r − ρ and the force along the radius from the axis (Hertz, rigid roller): 4/3 E* √r δ^1.5."""
    radius, r, rho = 0.01, 0.002, 0.0115
    state = State.from_particles([[rho * 0.6, 0.3, rho * 0.8]], r, 2700.0, 40e9, 0.25)
    roller = RollerWall((0, 0, 0), (0, 1, 0), radius, youngs_modulus=np.inf, poisson_ratio=0.3, restitution=1.0)
    forces, moments = np.zeros((1, 3)), np.zeros((1, 3))
    roller.add_forces(state, 0.0, forces, moments)
    overlap = radius + r - rho
    youngs_star = 1.0 / ((1 - 0.25**2) / 40e9)
    expected = 4.0 / 3.0 * youngs_star * np.sqrt(r) * overlap**1.5
    np.testing.assert_allclose(forces[0], expected * np.array([0.6, 0.0, 0.8]), rtol=1e-12)
    assert roller.contacts == 1 and roller.max_overlap == pytest.approx(overlap, rel=1e-12)
    state.positions[0] = [0.0, 0.0, radius + r + 1e-9]        # just outside: no contact
    roller.add_forces(state, 0.0, forces, moments)
    assert roller.contacts == 0


def test_the_supports_and_the_pin_touch_the_beam_where_they_should(tiny):
    p, packing = tiny
    state = build_specimen(p, packing).state
    layout = bending_layout(state, p)
    depth, half_span, radius = p.diameter_m, 2.0 * p.diameter_m, layout["roller_radius_m"]
    x, z, r = state.positions[:, 0], state.positions[:, 2], state.radii
    for name, x0 in (("left_axis", -half_span), ("right_axis", half_span), ("pin_axis", 0.0)):
        axis = np.asarray(layout[name])
        gap = np.hypot(x - axis[0], z - axis[2]) - radius - r
        assert axis[0] == x0 and gap.min() == pytest.approx(0.0, abs=1e-15)      # each just touches
    p = preset("beam_tiny", **FAST)
    rig = BendingRig(state, p, layout, state.positions.copy())
    components, _, contacts = physics_components(state, p, rig.walls, False)
    time_step, bound = scene_time_step(state, p)
    engine = Engine(state, components, time_step, stability_bound=bound)
    engine.run(1000)
    x, z = state.positions[:, 0], state.positions[:, 2]

    def touching(wall):
        axis = wall.axis_point
        return np.flatnonzero(np.hypot(x - axis[0], z - axis[2]) < radius + r)

    pin, left, right = (touching(wall) for wall in (rig.pin, rig.left, rig.right))
    assert [len(pin), len(left), len(right)] == [rig.pin.contacts, rig.left.contacts, rig.right.contacts]
    assert len(pin) and len(left) and len(right)
    assert np.all(z[pin] + r[pin] > depth - 2 * r.max()) and np.all(np.abs(x[pin]) < radius + r.max())
    for touching, x0 in ((left, -half_span), (right, half_span)):
        assert np.all(z[touching] - r[touching] < 2 * r.max()) and np.all(np.abs(x[touching] - x0) < radius + r.max())
    assert rig.load() > 0 and rig.support_force() > 0


def settle(engine, walls, ramp, hold):
    """Move ``walls`` for ``ramp`` steps, stop them and let the damped specimen settle for ``hold`` steps."""
    engine.run(ramp)
    for wall in walls:
        wall.velocity[:] = 0.0
    engine.run(hold)


def test_an_unnotched_beam_below_cracking_deflects_as_a_timoshenko_beam():
    """The mid-span (yoke) deflection of an elastic unnotched beam (unbreakable bonds, Cundall
    damping 0.7, loaded and held until it settles) against P S³/(48 E I) + P S/(4 κ G A), κ = 5/6,
    ν = 0.2, with E of the same packing compressed along the beam's axis between two platens (the
    strain from the mean displacements of two particle sections L/2 apart): within 10 %. That
    axial run is the cheap stand-in for the uniaxial test's E_c(0.4), which would need a cylinder
    run to its peak; measured ratio 0.98 here (1.07–1.08 on seeds 1 and 2)."""
    depth, width = 0.012, 0.006                                    # 12 particles r_av deep, 440 particles
    p = preset("beam_tiny", diameter_m=depth, height_m=width, notch_depth_ratio=0.0, **radii_for_mean(1e-3),
               bond_tensile_strength_pa=1e12, bond_shear_strength_pa=1e12, bond_compressive_strength_pa=1e12,
               global_damping=0.7, time_step_s="auto")
    packing = make_packing(p)
    ramp, hold, travel = 1000, 2000, 2e-3 * depth

    state = build_specimen(p, packing).state
    rig = BendingRig(state, p, bending_layout(state, p), state.positions.copy())
    components, _, _ = physics_components(state, p, rig.walls, False)
    time_step, bound = scene_time_step(state, p)
    rig.pin.velocity[:] = (0.0, 0.0, -travel / (ramp * time_step))
    settle(Engine(state, components, time_step, stability_bound=bound), [rig.pin], ramp, hold)
    stiffness = rig.load() / rig.yoke_deflection()

    state = build_specimen(p, packing).state
    x, r = state.positions[:, 0], state.radii
    low, high = float(np.min(x - r)), float(np.max(x + r))
    speed = 0.5 * 0.2 * travel / (ramp * time_step)
    walls = [PlaneWall((low, 0, 0), (1, 0, 0), (speed, 0, 0), name="a", **platen_material(p)),
             PlaneWall((high, 0, 0), (-1, 0, 0), (-speed, 0, 0), name="b", **platen_material(p))]
    components, _, _ = physics_components(state, p, walls, False)
    start = state.positions[:, 0].copy()
    quarter = 0.25 * (high - low)
    left, right = np.abs(start + quarter) < r.max(), np.abs(start - quarter) < r.max()
    settle(Engine(state, components, time_step, stability_bound=bound), walls, ramp, hold)
    shortening = (state.positions[left, 0] - start[left]).mean() - (state.positions[right, 0] - start[right]).mean()
    strain = shortening / (start[right].mean() - start[left].mean())
    youngs = 0.5 * (walls[0].normal_force + walls[1].normal_force) / (width * depth) / strain

    span, inertia, area = 4 * depth, width * depth**3 / 12, width * depth
    shear_modulus = youngs / (2 * 1.2)
    compliance = span**3 / (48 * youngs * inertia) + span / (4 * 5 / 6 * shear_modulus * area)
    assert stiffness * compliance == pytest.approx(1.0, abs=0.10)


@pytest.mark.parametrize("law", ["brittle", "softening"])
def test_an_interrupted_bending_run_resumes_exactly(tmp_path, tiny, law):
    p0, packing = tiny
    p = preset("beam_tiny", bond_law=law, **FAST)
    whole = run_test(TEST, tmp_path / "whole", build_specimen(p, packing), options=TEST.study_options(1e-5),
                     progress=False)
    run_test(TEST, tmp_path / "parts", build_specimen(p, packing), options=TEST.study_options(1e-5), progress=False,
             max_steps=500, checkpoint_every=200)
    resumed = run_test(TEST, tmp_path / "parts", resume=True, progress=False)
    assert comparable(resumed) == comparable(whole)
    assert (tmp_path / "parts" / "series.csv").read_text() == (tmp_path / "whole" / "series.csv").read_text()
    assert whole["peak_load_n"] > 0 and "fracture_energy_j_m2" in whole and whole["thin_beam"]


def test_the_bending_command_and_its_size_series(tmp_path):
    out = tmp_path / "b"
    sets = [f"--set={k}={v}" for k, v in FAST.items()]
    assert main(["bending", "--preset", "beam_tiny", *sets, "--out", str(out), "--no-progress",
                 "--tensile-strength", "3e6", "--youngs-modulus", "30e9"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    series = read_series(out)
    peak = int(np.argmax(series["load_n"]))
    assert summary["peak_load_n"] == series["load_n"][peak]
    assert summary["nominal_strength_pa"] == pytest.approx(1.5 * summary["peak_load_n"] * 0.08 / (0.01 * 0.02**2))
    assert summary["characteristic_length_m"] == pytest.approx(30e9 * summary["fracture_energy_j_m2"] / 9e12)
    assert (out / "bending_curves.png").is_file() and (out / "crack_face.png").is_file()
    # the quasi-static indicator: E_k over the pin's work, the trapezoid of P over the pin travel
    load, travel = series["load_n"], series["pin_travel_m"]
    work = np.concatenate([[0.0], np.cumsum(0.5 * (load[1:] + load[:-1]) * np.diff(travel))])
    expected = np.where(work > 0, series["kinetic_energy_j"] / np.where(work > 0, work, 1.0), np.nan)
    assert np.isnan(series["quasi_static_indicator"][0]) and np.count_nonzero(work > 0) > len(work) // 2
    np.testing.assert_allclose(series["quasi_static_indicator"], expected, rtol=1e-9)
    assert main(["bending", "--out", str(out), "--resume", "--no-progress"]) == 0
    assert main(["bending", "--preset", "beam_tiny", "--out", str(tmp_path / "x"), "--depths", "0.02"]) == 2
    base = preset("beam_tiny", **FAST)
    series_summary = run_size_series(base, [0.016, 0.02], tmp_path / "size", executor=SerialExecutor(),
                                     progress=False)
    assert [row["depth_m"] for row in series_summary["rows"]] == [0.016, 0.02]
    assert all(row["status"] == "finished" for row in series_summary["rows"])
    again = run_size_series(None, None, tmp_path / "size", resume=True, progress=False)
    assert again == series_summary
