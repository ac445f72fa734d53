"""Multiaxial tests (``bondframe triaxial``, ``bondframe biaxial``): the servo law, the servo walls
and the stress ratio on tiny cubes, the Poisson ratio of the multiaxial rig against the uniaxial
test on the same packing, the confinement slope fit, resume, the command line.

Specimens: the ``cube_tiny`` preset (25 mm, about 190 particles), seed 1; elastic ones have
unbreakable bonds (strengths 1e15 Pa). Loading at 30 s⁻¹ (elastic runs and the ratio run) keeps
the runs short; the platens and walls are frictionless (the tests' default).
"""
import json

import numpy as np
import pytest

from bondframe.cli import main
from dynamics.labtests import registry
from dynamics.labtests.multiaxial import KUPFER_POINTS, kupfer_gerstle_envelope
from dynamics.labtests.cube import TEST as CUBE
from dynamics.labtests.multiaxial import MultiaxialRun, confinement_times, fit_confinement_slope
from dynamics.labtests.runner import run_test
from dynamics.output import read_series
from dynamics.scene import build_specimen, make_packing, preset
from dynamics.servo import SERVO_FRACTION, servo_speed
from dynamics.studies.sweep import plan_study

ELASTIC = dict(bond_tensile_strength_pa=1e15, bond_compressive_strength_pa=1e15, bond_shear_strength_pa=1e15)
RATE = 30.0


class RecordedRun(MultiaxialRun):
    """A multiaxial run whose series also records, for the check of its quasi-static indicator,
    every wall's force on the cube along its axis (−F_k of the particles on it) and its position
    there, and every traction's force and the r²-weighted mean position of its particles."""

    def rig(self, state, p, layout, options, initial_positions):
        rig = super().rig(state, p, layout, options, initial_positions)
        columns = rig.quantities

        def quantities(labels=None):
            recorded = columns(labels)
            for wall in rig.walls:
                k = int(np.argmax(np.abs(wall.direction if hasattr(wall, "shares") else wall.normal)))
                if hasattr(wall, "shares"):           # a traction: force σ_t A along its direction
                    recorded[f"{wall.name}_force_n"] = lambda e, w=wall, k=k: float(w.force * w.direction[k])
                    recorded[f"{wall.name}_at_m"] = lambda e, w=wall, k=k: float(
                        np.sum(w.shares * state.positions[w.particles, k]))
                else:
                    recorded[f"{wall.name}_force_n"] = lambda e, w=wall, k=k: -float(w.force[k])
                    recorded[f"{wall.name}_at_m"] = lambda e, w=wall, k=k: float(w.point[k])
            return recorded

        rig.quantities = quantities
        return rig


def assert_indicator_is_kinetic_over_the_work_of_the_walls(series):
    """q = E_k/W with W the trapezoid of each wall's (traction's) force over its recorded positions."""
    work = np.zeros(len(series["step"]))
    for name in [key[:-len("_force_n")] for key in series if key.endswith("_force_n")]:
        force, position = series[f"{name}_force_n"], series[f"{name}_at_m"]
        work[1:] += np.cumsum(0.5 * (force[1:] + force[:-1]) * np.diff(position))
    assert np.isnan(series["quasi_static_indicator"][0]) and np.count_nonzero(work > 0) > len(work) // 2
    expected = np.where(work > 0, series["kinetic_energy_j"] / np.where(work > 0, work, 1.0), np.nan)
    np.testing.assert_allclose(series["quasi_static_indicator"], expected, rtol=1e-9)


RUN = RecordedRun("multiaxial-run")


@pytest.fixture(scope="module")
def packing():
    return make_packing(preset("cube_tiny", seed=1))


def run(packing, out, kind, value, **changes):
    p = preset("cube_tiny", seed=1, **changes)
    key = "lateral_pressure_pa" if kind == "triaxial" else "stress_ratio"
    options = {"kind": kind, key: float(value), "wall_friction": 0.0, "strain_per_sample": 1e-5}
    summary = run_test(RUN, out, build_specimen(p, packing), options=options, progress=False, parallel=False)
    return summary, read_series(out)


def incremental_ratio(strain, stress, lateral):
    """−dε_lat/dε_axial: the slope of the lateral (compression positive) against the axial strain
    between 0.3 and 0.9 of the last stress (past the seating of the platens)."""
    chosen = (stress > 0.3 * stress[-1]) & (stress < 0.9 * stress[-1])
    return -float(np.polyfit(strain[chosen], lateral[chosen], 1)[0])


# ----------------------------------------------------------------------------- the servo law
def test_servo_speed_removes_the_fraction_alpha_of_the_error_and_is_clipped():
    area, stiffness, dt = 6e-4, 2e8, 1e-7
    # 0.1 MPa too much: the wall retracts by α A Δσ / K in one step
    speed = servo_speed(2.1e6, 2.0e6, area, stiffness, dt, 10.0)
    assert speed * dt * stiffness / area == pytest.approx(SERVO_FRACTION * 0.1e6, rel=1e-12)
    assert servo_speed(1.9e6, 2.0e6, area, stiffness, dt, 10.0) == pytest.approx(-speed, rel=1e-12)
    assert servo_speed(2.0e6, 2.0e6, area, stiffness, dt, 10.0) == 0.0
    assert servo_speed(3e6, 2e6, area, stiffness, dt, 0.25) == 0.25
    assert servo_speed(1e6, 2e6, area, stiffness, dt, 0.25) == -0.25
    # no contact: approach at the limit while the target is above the stress, else stand
    assert servo_speed(0.0, 1.0, area, 0.0, dt, 0.25) == -0.25
    assert servo_speed(0.0, 0.0, area, 0.0, dt, 0.25) == 0.0


def test_confinement_rises_at_the_stress_rate_and_is_held():
    p = preset("cube_small")
    rise, hold = confinement_times(p, 7e6, [0.05, 0.05, 0.05])
    assert rise == pytest.approx(7e6 / (p.bond_youngs_modulus_pa * p.strain_rate_per_s))
    transit = 0.05 / np.sqrt(p.bond_youngs_modulus_pa / p.density_kg_m3)
    assert hold == pytest.approx(max(0.25 * rise, 20 * transit))
    assert confinement_times(p, 0.0, [0.05] * 3) == (0.0, 0.0)


# ----------------------------------------------------------------------------- servo walls, ratio
SHORT = dict(strain_rate_per_s=RATE, max_strain=1.5e-3, **ELASTIC)
PRESSURE = 2e6


@pytest.fixture(scope="module")
def confined(packing, tmp_path_factory):
    """An elastic cube at 2 MPa lateral pressure, loaded to 1.8e-3 of platen travel."""
    return run(packing, tmp_path_factory.mktemp("confined"), "triaxial", PRESSURE, **SHORT)


def test_servo_walls_hold_the_lateral_pressure_on_an_elastic_cube(confined):
    pressure = PRESSURE
    summary, series = confined
    loading = series["time"] >= summary["loading_starts_s"]
    assert loading.sum() > 50 and not loading[0]
    # the hydrostatic stage ends with all six faces at the target …
    last = np.flatnonzero(~loading)[-1]
    for column in ("axial_stress_pa", "stress_x_pa", "stress_y_pa"):
        assert abs(series[column][last] - pressure) <= 0.02 * pressure, column
    # … and the four lateral walls hold it while the platens load the cube to several times it
    for column in ("stress_x_pa", "stress_y_pa"):
        assert np.max(np.abs(series[column][loading] - pressure)) <= 0.02 * pressure, column
    assert series["axial_stress_pa"][-1] > 2 * pressure
    assert np.allclose(series["volumetric_strain"],
                       series["axial_strain"] + series["strain_x"] + series["strain_y"], rtol=0, atol=1e-15)
    assert_indicator_is_kinetic_over_the_work_of_the_walls(series)


def test_biaxial_stress_ratio_holds_up_to_the_peak(packing, tmp_path):
    ratio = 0.5
    summary, series = run(packing, tmp_path, "biaxial", ratio, strain_rate_per_s=RATE)
    stress = series["axial_stress_pa"]
    peak = int(np.argmax(stress))
    assert summary["peak_axial_stress_pa"] == stress[peak] and peak < len(stress) - 1     # past the peak
    # from the first sample at 10 % of the peak (the x walls have met the cube) to the peak
    first = int(np.flatnonzero(stress >= 0.1 * stress[peak])[0])
    held = series["stress_x_pa"][first:peak + 1] / stress[first:peak + 1]
    assert np.max(np.abs(held - ratio)) <= 0.02 * ratio
    assert summary["stress_x_at_peak_pa"] == series["stress_x_pa"][peak]
    assert np.all(series["stress_y_pa"] == 0.0)                      # the third direction is free
    assert_indicator_is_kinetic_over_the_work_of_the_walls(series)


def test_tension_compression_traction_follows_the_ratio_exactly(packing, tmp_path):
    _, series = run(packing, tmp_path, "biaxial", -0.1, strain_rate_per_s=RATE, max_strain=1e-3, **ELASTIC)
    loaded = series["axial_stress_pa"] > 0
    assert np.allclose(series["stress_x_pa"][loaded], -0.1 * series["axial_stress_pa"][loaded], rtol=1e-12, atol=0)
    assert series["strain_x"][-1] < 0 < series["axial_strain"][-1]    # the tension pair stretches
    assert_indicator_is_kinetic_over_the_work_of_the_walls(series)


def test_lateral_strains_of_an_elastic_cube_give_the_poisson_ratio_of_the_uniaxial_test(packing, tmp_path):
    p = preset("cube_tiny", seed=1, strain_rate_per_s=RATE, max_strain=4e-3, platen_sliding_friction=0.0, **ELASTIC)
    CUBE.run(build_specimen(p, packing), tmp_path / "uniaxial", progress=False, parallel=False)
    uniaxial = read_series(tmp_path / "uniaxial")
    strain, stress = uniaxial["axial_strain"], uniaxial["stress_pa"]
    fit = incremental_ratio(strain, stress, -uniaxial["radial_strain_fit"])      # the surface band
    pairs = incremental_ratio(strain, stress, -uniaxial["radial_strain"])        # the 4 surface pairs
    _, series = run(packing, tmp_path / "triaxial", "triaxial", 0.0, strain_rate_per_s=RATE, max_strain=4e-3,
                    **ELASTIC)
    lateral = 0.5 * (series["strain_x"] + series["strain_y"])                   # from the servo walls
    walls = incremental_ratio(series["axial_strain"], series["axial_stress_pa"], lateral)
    assert 0.1 < fit < 0.45 and 0.1 < walls < 0.45
    # the walls' ν lies within the uniaxial test's own spread between its two measures of ν
    assert abs(walls - fit) <= abs(pairs - fit)


# ----------------------------------------------------------------------------- the slope fit
def test_confinement_slope_fit_recovers_a_known_line():
    lateral = np.array([0.0, 2e6, 4e6, 6e6])
    fit = fit_confinement_slope(lateral, 31e6 + 3.7 * lateral)
    assert fit["slope_k"] == pytest.approx(3.7, rel=1e-12) and fit["intercept_pa"] == pytest.approx(31e6, rel=1e-12)
    # noise that sums to zero and is orthogonal to σ_lat leaves the least-squares line unchanged
    noise = 1e5 * np.array([1.0, -1.0, -1.0, 1.0])
    fit = fit_confinement_slope(lateral, 31e6 + 3.7 * lateral + noise)
    assert fit["slope_k"] == pytest.approx(3.7, rel=1e-9) and fit["intercept_pa"] == pytest.approx(31e6, rel=1e-9)
    with pytest.raises(ValueError, match="at least two distinct lateral pressures"):
        fit_confinement_slope([2e6, 2e6], [40e6, 41e6])


def test_kupfer_gerstle_envelope_gives_the_quoted_strengths():
    assert kupfer_gerstle_envelope(0.0) == 1.0
    for ratio in (0.5, 1.0):
        assert kupfer_gerstle_envelope(ratio) == pytest.approx(KUPFER_POINTS[ratio], abs=0.01)


# ----------------------------------------------------------------------------- resume
@pytest.mark.parametrize("kind, value, interrupt", [("triaxial", PRESSURE, 600), ("biaxial", 0.5, 400)])
def test_interrupted_run_resumes_to_the_same_series(packing, confined, tmp_path, kind, value, interrupt):
    """Interrupted while the pressure is held (triaxial: the servo state is in the checkpoint) or
    while the ratio servo follows the platens (biaxial)."""
    full, series = confined if kind == "triaxial" else run(packing, tmp_path / "full", kind, value, **SHORT)
    p = preset("cube_tiny", seed=1, **SHORT)
    key = "lateral_pressure_pa" if kind == "triaxial" else "stress_ratio"
    options = {"kind": kind, key: value, "wall_friction": 0.0, "strain_per_sample": 1e-5}
    partial = run_test(RUN, tmp_path / "part", build_specimen(p, packing), options=options, progress=False,
                       parallel=False, max_steps=interrupt)
    assert partial["steps"] == interrupt < full["steps"]
    resumed = run_test(RUN, tmp_path / "part", None, progress=False, parallel=False, resume=True)
    again = read_series(tmp_path / "part")
    for column in series:
        assert np.array_equal(again[column], series[column], equal_nan=True), column
    assert {k: v for k, v in resumed.items() if k != "run_seconds"} == {k: v for k, v in full.items()
                                                                         if k != "run_seconds"}


# ----------------------------------------------------------------------------- command line, studies
def test_commands_run_summarise_resume_and_refuse_bad_input(tmp_path, capsys):
    common = ["--preset", "cube_tiny", "--seed", "1", "--set", f"strain_rate_per_s={RATE}", "--set", "max_strain=5e-4",
              "--no-progress", "--single-thread"]
    for key, value in ELASTIC.items():
        common += ["--set", f"{key}={value}"]
    assert main(["triaxial", "--out", str(tmp_path / "t"), "--pressures", "0,1e6", *common]) == 0
    summary = json.loads((tmp_path / "t" / "summary.json").read_text())
    assert summary["lateral_pressures_pa"] == [0.0, 1e6] and len(summary["runs"]) == 2
    assert summary["slope_k"] == pytest.approx(fit_confinement_slope([0, 1e6], summary["peak_axial_stress_pa"])["slope_k"])
    assert (tmp_path / "t" / "triaxial.png").exists() and (tmp_path / "t" / "pressure_1e+06" / "series.csv").exists()
    capsys.readouterr()
    assert main(["triaxial", "--out", str(tmp_path / "t"), "--resume", "--no-progress"]) == 0
    assert "already finished" in capsys.readouterr().out
    # biaxial: r = 0 is added for f_c; the envelope is over it
    assert main(["biaxial", "--out", str(tmp_path / "b"), "--ratios", "-0.1", "--no-plots", *common]) == 0
    summary = json.loads((tmp_path / "b" / "summary.json").read_text())
    assert [row["stress_ratio"] for row in summary["envelope"]] == [0.0, -0.1]
    f_c = summary["runs"][0]["peak_axial_stress_pa"]
    assert summary["uniaxial_strength_pa"] == f_c and summary["envelope"][0]["sigma_1_over_f_c"] == 1.0
    tension = summary["envelope"][1]
    assert tension["sigma_1_over_f_c"] == summary["runs"][1]["peak_axial_stress_pa"] / f_c
    assert tension["sigma_2_over_f_c"] == pytest.approx(-0.1 * tension["sigma_1_over_f_c"], rel=1e-12)
    capsys.readouterr()
    bad = ["--out", str(tmp_path / "bad"), "--no-progress"]
    for argv, message in ((["triaxial", "--pressures", "0,-1e6"], "-1e6 must be >= 0"),
                          (["triaxial", "--preset", "small"], "invalid choice: 'small'")):
        with pytest.raises(SystemExit):
            main([*argv, *bad])
        assert message in capsys.readouterr().err
    for argv, message in ((["biaxial", "--ratios", "0,1.5"], "must lie in [-1, 1]; got [1.5]"),
                          (["biaxial", "--ratios", "0.5,0.5"], "a ratio is given twice")):
        assert main([*argv, *bad]) == 2
        assert message in capsys.readouterr().err


def test_both_tests_are_registered_and_can_be_swept():
    for name in ("triaxial", "biaxial"):
        test = registry.lab_test(name)
        assert registry.default_preset(name) == "cube_small" and "cube_tiny" in test.presets()
        with pytest.raises(ValueError, match=f"the {name} test needs a cube"):
            registry.check_specimen_for(name, preset("small"))
        plan = plan_study(preset("cube_tiny"), ["particle_sliding_friction=0.5,1"], test=name)
        assert plan.outputs is test.study_outputs and len(plan.specs) == 2
    assert "slope_k" in registry.lab_test("triaxial").study_outputs
    assert "peak_over_f_c_at_0.5" in registry.lab_test("biaxial").study_outputs
