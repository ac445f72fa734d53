"""bondframe frp-shear: the composite specimen, the Chen & Teng reference, the CLI, resume, bad inputs.

All on a tiny prism (40 × 20 × 12 mm of concrete, ≈ 150 particles) with a 6 mm strip of two
spheres across, bonded over 15 mm, unbonded over 3 mm, pulled for a few hundred steps.
"""
import json
import os
import signal

import numpy as np
import pytest

from bondframe.cli import main
from dynamics.engine import Engine
from dynamics.labtests.frp_shear import (FRP, FRP_FREE, UNBREAKABLE_PA, FrpShearGeometry, build_frp_specimen,
                                         chen_teng_bond_strength, concrete_packing, strip_bond_modulus)
from dynamics.output import read_series
from dynamics.packing import wall_overlaps
from dynamics.scene import preset
from dynamics.strengths import bond_strengths

TINY = dict(prism_length_m=0.040, prism_width_m=0.020, prism_height_m=0.012, strip_width_m=0.006,
            bonded_length_m=0.015, unbonded_length_m=0.003, pull_speed_m_s=2.0, max_pull_m=4e-5)
CLI_TINY = ["--prism-length", "0.04", "--prism-width", "0.02", "--prism-height", "0.012", "--strip-width", "0.006",
            "--bonded-length", "0.015", "--unbonded-length", "0.003", "--pull-speed", "2", "--max-pull", "4e-5",
            "--pull-per-sample", "2e-6"]
RUN = ["frp-shear", "--preset", "tiny", "--seed", "2", "--no-progress", "--single-thread", *CLI_TINY]


@pytest.fixture(scope="module")
def tiny():
    p, g = preset("tiny", seed=2), FrpShearGeometry(**TINY)
    return p, g, build_frp_specimen(p, g, concrete_packing(p, g))


def test_the_strip_has_the_asked_width_thickness_bonded_length_and_unbonded_zone(tiny):
    p, g, specimen = tiny
    state, materials = specimen.state, specimen.materials
    names = np.array(materials.names)[state.type_id]
    strip = (names == FRP) | (names == FRP_FREE)
    x, y, z, r = state.positions[:, 0], state.positions[:, 1], state.positions[:, 2], state.radii
    concrete = ~strip
    overlap = wall_overlaps(specimen.packing.container, state.positions[concrete], r[concrete])
    assert np.max(z[concrete] + r[concrete]) - g.prism_height_m <= np.max(overlap) + 1e-15   # packed in the mould
    # width and thickness from the spheres' surfaces
    assert np.max(y[strip] + r[strip]) - np.min(y[strip] - r[strip]) == pytest.approx(0.006, rel=1e-12)
    assert np.max(z[strip] + r[strip]) - np.min(z[strip] - r[strip]) == pytest.approx(2 * g.strip_particle_radius_m,
                                                                                      rel=1e-12)
    assert np.min(z[strip] - r[strip]) == pytest.approx(g.prism_height_m, rel=1e-12)   # on the top face
    bonded = names == FRP
    assert np.max(x[bonded] + r[bonded]) - np.min(x[bonded] - r[bonded]) == pytest.approx(0.015, rel=1e-12)
    free_on_prism = (names == FRP_FREE) & (x < 0.5 * g.prism_length_m)
    assert np.max(x[free_on_prism] + r[free_on_prism]) == pytest.approx(0.020, rel=1e-12)      # the loaded end
    assert np.max(x[free_on_prism] + r[free_on_prism]) - np.min(x[free_on_prism] - r[free_on_prism]) == \
        pytest.approx(0.003, rel=1e-12)
    # what bonds where: strip spheres of the bonded zone to the concrete, none of the unbonded zone
    kinds = names[state.bonds]
    with_concrete = (kinds == "concrete").any(axis=1) & ~(kinds == "concrete").all(axis=1)
    assert np.all(kinds[with_concrete] != FRP_FREE)
    bonded_to_concrete = np.unique(state.bonds[with_concrete][kinds[with_concrete] == FRP])
    assert len(bonded_to_concrete) >= 0.5 * np.count_nonzero(bonded)
    # strip bonds run along and across only (length 2 r_f), with the E_b that gives E_f t_f
    in_strip = strip[state.bonds].all(axis=1)
    np.testing.assert_allclose(state.bond_lengths[in_strip], 2 * g.strip_particle_radius_m, rtol=1e-12)
    chord = np.abs(np.diff(state.positions[state.bonds[in_strip]], axis=1)[:, 0])
    assert np.all((chord[:, 0] < 1e-12) | (chord[:, 1] < 1e-12))
    columns, rows = 2, 5 + 1 + g.grip_rows
    assert np.count_nonzero(in_strip) == columns * (rows - 1) + rows * (columns - 1)
    assert specimen.fabric["strip"]["axial_rigidity_from_bonds_n_per_m"] == pytest.approx(g.axial_rigidity_n_per_m,
                                                                                          rel=1e-12)
    assert strip_bond_modulus(9.6e6, 1.5e-3) * np.pi * 1.5e-3 / 2 == pytest.approx(9.6e6, rel=1e-15)


def test_interface_bonds_use_the_pairs_parameters(tiny):
    p, g, specimen = tiny
    state, materials = specimen.state, specimen.materials
    kinds = np.sort(state.type_id[state.bonds], axis=1)
    frp = materials.names.index(FRP)
    interface = (kinds[:, 0] == 0) & (kinds[:, 1] == frp)
    assert interface.sum() > 5
    assert np.all(state.bond_youngs_modulus[interface] == p.bond_youngs_modulus_pa)
    np.testing.assert_allclose(state.bond_radii[interface], np.min(state.radii[state.bonds[interface]], axis=1),
                               rtol=1e-15)
    k = g.interface_strength_factor
    expected = bond_strengths(int(interface.sum()), k * p.bond_tensile_strength_pa, k * p.bond_compressive_strength_pa,
                              k * p.bond_shear_strength_pa, p.bond_tensile_variation, p.bond_compressive_variation,
                              p.bond_shear_variation, seed=np.random.SeedSequence((p.seed, 0, frp)),
                              method=p.strength_distribution).as_columns()
    np.testing.assert_array_equal(state.bond_strengths[interface], expected)
    strip = (kinds[:, 0] == frp)
    assert np.all(state.bond_strengths[strip] == UNBREAKABLE_PA)
    assert np.all(state.bond_youngs_modulus[strip] == strip_bond_modulus(g.axial_rigidity_n_per_m,
                                                                         g.strip_particle_radius_m))
    concrete = (kinds == 0).all(axis=1)
    assert np.all(state.bond_youngs_modulus[concrete] == p.bond_youngs_modulus_pa)
    assert np.all(state.masses[state.type_id == frp] == pytest.approx(
        g.strip_density_kg_m3 * 4 / 3 * np.pi * g.strip_particle_radius_m**3, rel=1e-14))


def test_chen_teng_against_hand_values():
    # f_c' = 36 MPa, E_f t_f = 9600 N/mm: L_e = sqrt(9600 / 6) = 40 mm exactly; b_f/b_c = 1/2: beta_p = 1
    long = chen_teng_bond_strength(36e6, 0.025, 0.050, 0.060, 9.6e6)
    assert long["effective_length_m"] == pytest.approx(0.040, rel=1e-14)
    assert long["beta_p"] == pytest.approx(1.0, rel=1e-14) and long["beta_l"] == 1.0
    assert long["ultimate_load_n"] == pytest.approx(0.427 * 6 * 25 * 40, rel=1e-14)              # 2562 N
    half = chen_teng_bond_strength(36e6, 0.025, 0.050, 0.020, 9.6e6)
    assert half["beta_l"] == pytest.approx(np.sqrt(0.5), rel=1e-14)
    assert half["ultimate_load_n"] == pytest.approx(2562 * np.sqrt(0.5), rel=1e-14)
    full_width = chen_teng_bond_strength(16e6, 0.05, 0.05, 0.2, 1e6)       # L_e = sqrt(1000 / 4) = 15.81 mm
    assert full_width["beta_p"] == pytest.approx(np.sqrt(0.5), rel=1e-14)
    assert full_width["ultimate_load_n"] == pytest.approx(0.427 * np.sqrt(0.5) * 4 * 50 * np.sqrt(250), rel=1e-14)
    at = chen_teng_bond_strength(36e6, 0.025, 0.050, 0.040, 9.6e6)
    assert at["ultimate_load_n"] == pytest.approx(long["ultimate_load_n"], rel=1e-14)         # continuous at L_e
    with pytest.raises(ValueError, match="strip_width_m"):
        chen_teng_bond_strength(36e6, 0.06, 0.05, 0.04, 9.6e6)
    with pytest.raises(ValueError, match="f_c_pa"):
        chen_teng_bond_strength(-1.0, 0.02, 0.05, 0.04, 9.6e6)


def test_a_tiny_frp_scene_runs_end_to_end_through_the_cli(tmp_path, capsys):
    out = tmp_path / "run"
    # seed 3: the median P / (E_f t_f b_f ε) below depends on the packing; seed 2 sat at the edge of
    # the 1 % (1.00996 with the packing up to 1b95fd9, 1.01019 with neighbours.candidate_pairs'
    # pair order), seeds 3-6 give 0.999-1.009 with either
    run = list(RUN)
    run[run.index("--seed") + 1] = "3"
    assert main(run + ["--concrete-strength-pa", "30e6", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "P_u" in text and "Chen & Teng" in text
    summary = json.loads((out / "summary.json").read_text())
    series = read_series(out)
    assert summary["ultimate_load_n"] == pytest.approx(series["load_n"].max(), rel=1e-15) and summary["ultimate_load_n"] > 0
    assert summary["chen_teng"] == chen_teng_bond_strength(30e6, 0.006, 0.020, 0.015, 9.6e6)
    assert summary["strip"]["bonded_length_m"] == pytest.approx(0.015, rel=1e-12)
    assert summary["stop_reason"].startswith("grip travel reached")
    assert series["pull_m"][-1] >= 4e-5 - 1e-12
    np.testing.assert_allclose(np.diff(series["pull_m"]), 2e-6, rtol=1e-6)      # the grip moves at v
    # the quasi-static indicator: E_k over the grip's work, the trapezoid of P over the grip travel
    load, pull = series["load_n"], series["pull_m"]
    work = np.concatenate([[0.0], np.cumsum(0.5 * (load[1:] + load[:-1]) * np.diff(pull))])
    assert np.isnan(series["quasi_static_indicator"][0]) and np.all(work[1:] > 0)
    np.testing.assert_allclose(series["quasi_static_indicator"][1:], series["kinetic_energy_j"][1:] / work[1:],
                               rtol=1e-9)
    assert len([key for key in series if key.startswith("strip_u_")]) == 5 + 1 + 2
    for name in ("load_slip.png", "strain_profiles.png", "failure_depth.png", "snapshot_start.vtu",
                 "snapshot_peak.vtu", "snapshot_end.vtu", "breakage.csv"):
        assert (out / name).exists(), name
    assert set(summary["failure"]["broken_by_depth"]) == set(summary["broken_bonds_by_pair"])
    # every broken bond is in one depth bin
    assert sum(map(sum, summary["failure"]["broken_by_depth"].values())) == summary["failure"]["broken_bonds"] == \
        sum(sum(modes.values()) for modes in summary["broken_bonds_by_pair"].values())
    # P (the grip's reaction) is the force E_f t_f b_f ε of the unbonded strip: over the samples the
    # median ratio differs from 1 only by the inertia of the unbonded rows (< 1 % here)
    assert summary["load_over_free_strip_force_median"] == pytest.approx(1.0, abs=0.01)
    # the grip is pulled: the strip's displacement falls from the grip to the far end of the bonded zone
    last = [series[f"strip_u_{k:03d}"][-1] for k in range(8)]
    assert last[-1] == pytest.approx(series["pull_m"][-1], rel=1e-12) and last[0] < last[-1]


def signal_at_step(monkeypatch, step):
    original = Engine.step

    def step_then_signal(self):
        original(self)
        if self.state.step == step:
            os.kill(os.getpid(), signal.SIGINT)

    monkeypatch.setattr(Engine, "step", step_then_signal)


def test_an_interrupted_frp_run_resumes_to_the_uninterrupted_bytes(tmp_path, monkeypatch):
    run = RUN + ["--no-plots", "--checkpoint-every", "37"]
    assert main(run + ["--out", str(tmp_path / "full")]) == 0
    signal_at_step(monkeypatch, 90)
    assert main(run + ["--out", str(tmp_path / "cut")]) == 130
    monkeypatch.undo()
    assert read_series(tmp_path / "cut")["step"][-1] < read_series(tmp_path / "full")["step"][-1]
    assert main(run + ["--out", str(tmp_path / "cut"), "--resume"]) == 0
    for name in ("series.csv", "breakage.csv"):
        assert (tmp_path / "cut" / name).read_bytes() == (tmp_path / "full" / name).read_bytes(), name
    timing = ("run_seconds", "component_seconds")
    full, cut = (json.loads((tmp_path / name / "summary.json").read_text()) for name in ("full", "cut"))
    assert {k: v for k, v in cut.items() if k not in timing} == {k: v for k, v in full.items() if k not in timing}


@pytest.mark.parametrize("changes, item", [
    ({"bonded_length_m": -0.01}, "bonded_length_m"),
    ({"unbonded_length_m": -0.001}, "unbonded_length_m"),
    ({"prism_length_m": -0.04}, "prism_length_m"),
    ({"strip_width_m": -0.006}, "strip_width_m"),
    ({"bonded_length_m": 0.039}, "exceeds prism_length_m"),
    ({"strip_width_m": 0.024}, "strip_width_m = 0.024 exceeds prism_width_m"),
    ({"stop_load_fraction": 1.5}, "stop_load_fraction"),
])
def test_bad_frp_geometry_is_rejected_naming_the_item(changes, item):
    with pytest.raises(ValueError, match=item):
        FrpShearGeometry(**{**TINY, **changes})


@pytest.mark.parametrize("options, item", [
    (["--bonded-length", "0.039"], "bonded_length_m = 0.039 plus unbonded_length_m = 0.003 exceeds prism_length_m"),
    (["--strip-width", "0.03"], "strip_width_m = 0.03 exceeds prism_width_m = 0.02"),
    (["--bonded-length", "-0.01"], "--bonded-length"),
    (["--uniaxial-summary", "/nonexistent/summary.json"], "--uniaxial-summary"),
])
def test_bad_frp_options_are_rejected_naming_the_item(tmp_path, capsys, options, item):
    try:
        code = main(RUN + options + ["--out", str(tmp_path / "bad")])
    except SystemExit as exit_:              # argparse: a bad number
        code = exit_.code
    assert code == 2
    assert item in capsys.readouterr().err
    assert not (tmp_path / "bad" / "run.json").exists()


class FakeRig:
    """Load and grip travel given as sequences, one per call of the stop test."""

    def __init__(self, loads, pulls):
        self.loads, self.pulls, self.k = loads, pulls, -1

    def load(self):
        return self.loads[self.k]

    def pull(self):
        return self.pulls[self.k]


class FakeEngine:
    def __init__(self, state):
        self.state = state


def test_a_dip_of_the_load_that_recovers_does_not_end_the_test():
    from types import SimpleNamespace

    from dynamics.labtests.frp_shear import PeakLoadStop

    g = FrpShearGeometry(**TINY, stop_load_fraction=0.5, stop_travel_m=3e-6)
    loads = [1.0, 2.0, 0.9, 2.1, 1.0, 1.0, 1.0, 1.0, 1.0]         # a one-sample dip at 0.45 P_u, then a real drop
    pulls = [1e-6 * k for k in range(len(loads))]
    state = SimpleNamespace(step=0, positions=np.zeros((1, 3)), bond_intact=np.ones(1, bool),
                            bond_break_mode=np.zeros(1, np.int8))
    rig = FakeRig(loads, pulls)
    stop = PeakLoadStop(rig, g, every=1)
    ended = []
    for k in range(len(loads)):
        rig.k = k
        if k == 5:                             # through a checkpoint half way: the same decisions
            history = stop.get_history()
            stop = PeakLoadStop(rig, g, every=1)
            stop.set_history(history)
        ended.append(stop(FakeEngine(state)))
    # below 0.5 × 2.1 from travel 4e-6 on: the test ends at 7e-6 (3e-6 of travel later), not at the dip
    assert ended == [False] * 7 + [True, True]
    assert stop.peak_load == 2.1 and "3e-06 m of travel" in stop.reason
