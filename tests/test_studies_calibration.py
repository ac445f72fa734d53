"""Calibration (issue 11 §4): fits, inversion and the secant iterations on synthetic maps."""
import json

import numpy as np
import pytest
from scipy.optimize import fsolve

from dynamics.scene import load_scene_file, preset
from dynamics.studies.calibration import (SPEC5_FIXED, calibrate, calibration_markdown, calibration_parameters,
                                          calibration_table, eurocode_targets, invert, make_fits, predict)

C1 = 1.3                                        # E_b = c₁ E_c(0.4)
E1, E2 = 20e9, 60e9
Q1 = np.array([1e-9, 0.3, 0.0])                 # f_c′ = 1e-9 S² + 0.3 S at E_b = 20 GPa
Q2 = np.array([-5e-10, 0.5, 1e6])               # f_c′ = −5e-10 S² + 0.5 S + 1 MPa at E_b = 60 GPa
MODULI = [20e9, 40e9, 60e9, 80e9]
STRENGTHS = [10e6, 60e6, 100e6, 140e6, 180e6]   # 60 MPa: the base S_T of the E_b runs too


def known_model(eb, st):
    """(E_c(0.4), f_c′) of the known fits: the data the inversion must see through."""
    w = (eb - E1) / (E2 - E1)
    return eb / C1, (1 - w) * np.polyval(Q1, st) + w * np.polyval(Q2, st)


def rows_from(model, points):
    rows = []
    for eb, st in points:
        ec, fc = model(eb, st)
        rows.append({"bond_youngs_modulus_pa": eb, "bond_tensile_strength_pa": st, "secant_modulus_0.4_pa": ec,
                     "compressive_strength_pa": fc})
    return rows


def test_fits_and_inversion_recover_known_parameters():
    fits = make_fits(rows_from(known_model, [(eb, 60e6) for eb in MODULI]),
                     rows_from(known_model, [(eb, st) for eb in (E1, E2) for st in STRENGTHS]))
    assert fits["c1"] == pytest.approx(C1, rel=1e-12)
    np.testing.assert_allclose(fits["strength_curves"][0]["coefficients"], Q1, rtol=1e-6, atol=1e-6 * 1e6)
    np.testing.assert_allclose(fits["strength_curves"][1]["coefficients"], Q2, rtol=1e-6, atol=1e-6 * 1e6)
    for eb, st in ((45e9, 80e6), (25e9, 20e6), (58e9, 160e6), (35e9, 120e6)):
        ec, fc = known_model(eb, st)
        found = invert(fits, fc, ec)
        assert found["bond_youngs_modulus_pa"] == pytest.approx(eb, rel=1e-10)
        assert found["bond_tensile_strength_pa"] == pytest.approx(st, rel=1e-7)
        assert not found["extrapolated"]
        assert predict(fits, eb, st) == pytest.approx((ec, fc), rel=1e-7)
    beyond = invert(fits, *reversed(known_model(70e9, 100e6)))
    assert beyond["extrapolated"] and beyond["bond_youngs_modulus_pa"] == pytest.approx(70e9, rel=1e-10)
    with pytest.raises(ValueError, match="never reaches"):
        invert(fits, 2e8, E2 / C1)             # above the maximum of the concave 60 GPa curve


def true_map(p):
    """A 'simulation' the fits only approximate: E_c softens with S_T, f_c′ has a cubic term."""
    eb, st = p.bond_youngs_modulus_pa, p.bond_tensile_strength_pa
    ec, fc = known_model(eb, st)
    return {"secant_modulus_0.4_pa": ec * (1.0 - 0.3 * st / 200e6), "compressive_strength_pa": fc * (1 + (st / 150e6) ** 3 * 0.2),
            "strain_at_peak": 2e-3, "poisson_ratio_0.4": 0.21}


def test_secant_iterations_reach_the_target_the_fits_miss():
    calls = []

    def evaluate(parameter_sets):
        calls.append(len(parameter_sets))
        return [true_map(p) for p in parameter_sets]

    base = preset("tiny")
    target = (48e6, 32e9)
    result = calibrate(base, *target, evaluate, moduli=MODULI, strength_moduli=[E1, E2], strengths=STRENGTHS,
                       tolerance=0.02, max_iterations=5)
    first, last = result["iterations"][0], result["iterations"][-1]
    assert max(abs(first["modulus_error"]), abs(first["strength_error"])) > 0.02     # the fits alone miss
    assert result["converged"] and 2 <= len(result["iterations"]) <= 5
    assert max(abs(last["modulus_error"]), abs(last["strength_error"])) <= 0.02
    assert calls[0] == len(MODULI) + 2 * len(STRENGTHS) - 2      # (20 and 60 GPa, 60 MPa) are E_b and S_T runs
    assert calls[1:] == [1] * len(result["iterations"])              # one verification run per iteration

    def residual(u):
        p = calibration_parameters(base, u[0] * 1e9, u[1] * 1e6)
        out = true_map(p)
        return [out["secant_modulus_0.4_pa"] / target[1] - 1, out["compressive_strength_pa"] / target[0] - 1]
    exact = fsolve(residual, [last["bond_youngs_modulus_pa"] / 1e9, last["bond_tensile_strength_pa"] / 1e6])
    assert last["bond_youngs_modulus_pa"] == pytest.approx(exact[0] * 1e9, rel=0.05)
    assert last["bond_tensile_strength_pa"] == pytest.approx(exact[1] * 1e6, rel=0.05)
    once = calibrate(base, *target, evaluate, moduli=MODULI, strength_moduli=[E1, E2], strengths=STRENGTHS,
                     max_iterations=1)
    assert not once["converged"] and len(once["iterations"]) == 1
    table = calibration_table(result)
    assert [row["quantity"] for row in table] == ["f_c′ [Pa]", "E_c(0.4) [Pa]", "ε_c [-]", "ν_c(0.4) [-]",
                                                  "ν_c(0.4), surface fit [-]"]
    assert table[2]["reference"] == pytest.approx(eurocode_targets(48e6)["strain_at_peak"])
    assert "| 1 |" in calibration_markdown(result)


def test_calibrated_parameters_follow_spec5_and_load_as_a_scene_file(tmp_path):
    p = calibration_parameters(preset("small"), 42e9, 55e6)
    for key, value in SPEC5_FIXED.items():
        assert getattr(p, key) == value
    assert (p.bond_compressive_strength_pa, p.bond_shear_strength_pa) == (5 * 55e6, 55e6)
    path = tmp_path / "calibrated_scene.json"
    path.write_text(json.dumps(p.as_dict()))
    assert load_scene_file(path) == p


@pytest.mark.parametrize("kwargs, message", [
    ({"target_strength_pa": -1.0}, "--target-strength"),
    ({"target_modulus_pa": float("nan")}, "--target-modulus"),
    ({"tolerance": 0.0}, "--tolerance"),
    ({"strength_moduli": [E1, E1]}, "--strength-moduli"),
    ({"strengths": [1e6, 2e6]}, "three --strengths"),
    ({"strengths": [-1e6, 2e6, 3e6]}, "bond_tensile_strength_pa"),
])
def test_bad_calibration_inputs_are_refused_before_any_run(kwargs, message):
    args = {"target_strength_pa": 40e6, "target_modulus_pa": 30e9, "moduli": MODULI, "strength_moduli": [E1, E2],
            "strengths": STRENGTHS}
    args.update(kwargs)
    ran = []
    with pytest.raises(ValueError, match=message):
        calibrate(preset("tiny"), args.pop("target_strength_pa"), args.pop("target_modulus_pa"),
                  lambda ps: ran.extend(ps) or [true_map(p) for p in ps], **args)
    assert ran == []


@pytest.mark.parametrize("extra, message", [
    (["--target-modulus", "30e9", "--cube-root"], "--cube-root applies to --eurocode only"),
    (["--eurocode", "--strengths", "1e6,x"], "--strengths: 'x' is not a number"),
    (["--eurocode", "--strength-moduli", "20e9,40e9,60e9"], "--strength-moduli 20e9,40e9,60e9: give exactly two"),
    (["--eurocode", "--moduli", "2e10:3e10:1"], "--moduli=2e10:3e10:1: count must be >= 2"),
    (["--eurocode", "--set", "bond_strenght=1"], "unknown parameter 'bond_strenght'"),
])
def test_calibrate_command_refuses_bad_options_before_running(tmp_path, capsys, extra, message):
    from bondframe import cli

    code = cli.main(["calibrate", "--preset", "tiny", "--target-strength", "40e6", "--out", str(tmp_path / "c"),
                     "--serial", *extra])
    err = capsys.readouterr().err
    assert code == 2 and message in err and "Traceback" not in err
    assert not (tmp_path / "c" / "runs").exists()


def test_interrupted_calibration_lists_its_finished_runs(tmp_path, capsys):
    """Ctrl-C during the fit runs: exit 130, and OUT/runs.csv lists every run asked for, the
    finished ones with the results their folders hold (read from disk, so a run that ends while
    the executor shuts down is listed too)."""
    from dynamics.studies.sweep import read_results
    from test_studies_sweep import SETS, main_interrupted_in_second_run

    out = tmp_path / "calibration"
    argv = ["calibrate", "--preset", "tiny", *SETS, "--target-strength", "30e6", "--eurocode",
            "--moduli", "20e9,40e9", "--strengths", "40e6,60e6,80e6", "--out", str(out), "--serial", "--no-progress"]
    assert main_interrupted_in_second_run(argv, out / "runs") == 130
    rows = read_results(out / "runs.csv")
    assert len(rows) == 6                                      # 2 E_b × 3 S_T (the E_b runs at the base 60 MPa among them)
    finished = [row for row in rows if row["status"] == "finished"]
    on_disk = sorted(p.name for p in (out / "runs").glob("uniaxial-*") if not p.name.endswith(".partial"))
    assert len(finished) >= 1 and sorted(row["run"] for row in finished) == on_disk
    for row in finished:
        summary = json.loads((out / "runs" / row["run"] / "summary.json").read_text())
        assert row["compressive_strength_pa"] == summary["compressive_strength_pa"]
        assert row["secant_modulus_0.4_pa"] == summary["secant_modulus_0.4_pa"]
    assert all(np.isnan(row["compressive_strength_pa"]) for row in rows if row["status"] != "finished")
    err = capsys.readouterr().err
    assert f"interrupted: {len(finished)} of the 6 runs asked for are finished" in err and "Traceback" not in err


def test_values_the_calibration_replaces_are_named():
    """A user's value of a fixed parameter, or of one the calibration chooses, is listed with what
    replaces it; a fixed value the user repeats is not, nor a parameter outside the fixed set."""
    from dynamics.studies.calibration import SPEC5_FIXED, replaced_by_calibration

    base = preset("tiny", particle_sliding_friction=0.3, contact_radius_multiplier=SPEC5_FIXED["contact_radius_multiplier"],
                  bond_tensile_strength_pa=45e6, density_kg_m3=2500.0)
    given = {"particle_sliding_friction", "contact_radius_multiplier", "bond_tensile_strength_pa", "density_kg_m3"}
    assert replaced_by_calibration(base, given) == [
        {"key": "bond_tensile_strength_pa", "user_value": 45e6, "calibration_value": None},
        {"key": "particle_sliding_friction", "user_value": 0.3,
         "calibration_value": SPEC5_FIXED["particle_sliding_friction"]}]
    assert replaced_by_calibration(base, set()) == []


def test_calibrate_command_warns_of_a_replaced_value_before_any_run(tmp_path, capsys):
    from bondframe import cli

    code = cli.main(["calibrate", "--preset", "tiny", "--target-strength", "40e6", "--eurocode", "--serial",
                     "--set", "particle_sliding_friction=0.3", "--strengths", "1e6,x", "--out", str(tmp_path / "c")])
    err = capsys.readouterr().err
    assert code == 2 and "--strengths: 'x' is not a number" in err        # refused, after the warning
    assert "warning: particle_sliding_friction = 0.3 is not used: the calibration fixes it at 0.5" in err
    assert not (tmp_path / "c" / "runs").exists()
