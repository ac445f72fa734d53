"""The quasi-static indicator of the quasi-static tests, the actuators' work it divides by, and the
adaptive loading rate of the platen tests (``dynamics.labtests.rate``)."""
from __future__ import annotations

import json

import numpy as np
import pytest

from dynamics.labtests.rate import (RISE, ActuatorWork, AdaptiveRate, next_rate_factor, platen_work,
                                    quasi_static_indicator, traction_actuator, wall_actuator)
from dynamics.labtests.uniaxial import run_platen_test
from dynamics.output import read_series
from dynamics.scene import build_specimen, make_packing, preset

RATE = 10.0


@pytest.mark.parametrize("indicator, expected", [
    (2e-3, 3.0),                 # at the tolerance: m holds
    (3e-3, 2.0),                 # m q_tol / q
    (1.9e-3, 3.0 * 2.0 / 1.9),   # just below: a rise under RISE
    (1e-3, 3.0 * RISE),          # far below: at most RISE m
    (0.0, 3.0 * RISE),
    (1e-2, 1.5),                 # far above: at most halved
    (float("nan"), 3.0),         # no work done yet: m holds
])
def test_the_rate_factor_aims_at_the_tolerance_within_its_steps(indicator, expected):
    assert next_rate_factor(3.0, indicator, 2e-3, 8.0) == pytest.approx(expected, rel=1e-15)


def test_the_rate_factor_stays_between_one_and_its_maximum_and_the_descending_branch_releases_it():
    assert next_rate_factor(1.0, 1.0, 2e-3, 8.0) == 1.0             # never below the base rate
    assert next_rate_factor(7.0, 1e-6, 2e-3, 8.0) == 8.0            # never above m_max
    assert next_rate_factor(1.0, 1.0, 2e-3, 8.0, released=True) == 8.0
    assert next_rate_factor(1.2, 1e-9, 2e-3, 1.0) == 1.0            # m_max = 1: the constant rate


def test_quasi_static_indicator_is_kinetic_over_work_and_nan_without_work():
    assert quasi_static_indicator(3.0, 1.5) == 2.0
    assert np.isnan(quasi_static_indicator(1.0, 0.0)) and np.isnan(quasi_static_indicator(1.0, -1.0))


class Wall:
    def __init__(self, z, normal=(0.0, 0.0, 1.0)):
        self.point, self.normal_force, self.normal = np.array([0.0, 0.0, z]), 0.0, np.array(normal, float)


def test_platen_work_is_the_trapezoid_of_force_over_travel_once_a_step():
    top, bottom = Wall(1.0, (0.0, 0.0, -1.0)), Wall(0.0)
    work = platen_work(top, bottom)
    assert work.update(0) == 0.0                                        # where W counts from
    top.point[2], top.normal_force, bottom.point[2], bottom.normal_force = 0.9, 10.0, 0.05, 6.0
    assert work.update(5) == pytest.approx(0.5 * 10.0 * 0.1 + 0.5 * 6.0 * 0.05, rel=1e-15)
    assert work.update(5) == pytest.approx(0.65, rel=1e-15)          # the same step: not again
    saved = work.get_history()
    top.point[2], top.normal_force, bottom.point[2], bottom.normal_force = 0.8, 20.0, 0.07, 8.0
    expected = 0.65 + 0.5 * (10.0 + 20.0) * 0.1 + 0.5 * (6.0 + 8.0) * 0.02
    assert work.update(9) == pytest.approx(expected, rel=1e-15)
    again = platen_work(top, bottom)
    again.set_history(saved)
    assert again.update(9) == work.work
    # a checkpoint of the platens' work as it was kept before the readings (F, s): z_top, not −z_top
    legacy = platen_work(top, bottom)
    legacy.set_history({"work_j": saved["work_j"], "step": saved["step"],
                        "last": np.array([10.0, 6.0, 0.9, 0.05])})
    assert legacy.update(9) == work.work
    with pytest.raises(ValueError, match="older version"):
        ActuatorWork([wall_actuator(top)]).set_history({"work_j": 0.0, "step": 1, "last": np.zeros(2)})


def test_actuator_work_sums_each_actuators_trapezoid_and_counts_work_taken_back():
    """Three actuators, one of them (a servo wall backing off under load) doing negative work."""
    readings = {"a": (0.0, 0.0), "b": (2.0, 1.0), "c": (4.0, -1.0)}
    work = ActuatorWork([lambda name=name: readings[name] for name in "abc"])
    assert work.update(1) == 0.0                                        # a first call at any step
    assert work.last.size == 6
    readings.update(a=(4.0, 0.5), b=(2.0, 1.0), c=(2.0, -1.25))         # b does not move: no work
    first = 0.5 * 4.0 * 0.5 + 0.0 + 0.5 * (4.0 + 2.0) * (-0.25)
    assert work.update(2) == pytest.approx(first, rel=1e-15)
    assert work.indicator(type("S", (), {"step": 2, "masses": np.ones(1), "velocities": np.ones((1, 3)),
                                         "rotary_inertias": np.zeros(1),
                                         "angular_velocities": np.zeros((1, 3))})()) == pytest.approx(1.5 / first)
    readings.update(a=(6.0, 1.0))
    assert work.update(4) == pytest.approx(first + 0.5 * 10.0 * 0.5, rel=1e-15)


def test_a_wall_actuator_is_its_normal_force_over_its_travel_along_the_normal_and_a_traction_its_shares():
    wall = Wall(0.3, (0.0, 0.0, -1.0))
    wall.point[:2], wall.normal_force = (5.0, -7.0), 12.0
    assert wall_actuator(wall)() == (12.0, -0.3)                         # x, y of the point play no part
    state = type("S", (), {"positions": np.array([[1.0, 0.0, 0.0], [3.0, 9.0, 9.0], [7.0, 0.0, 0.0]])})()
    traction = type("T", (), {"force": 5.0, "particles": np.array([0, 1]), "shares": np.array([0.25, 0.75]),
                              "direction": np.array([-1.0, 0.0, 0.0])})()
    assert traction_actuator(traction, state)() == (5.0, -(0.25 * 1.0 + 0.75 * 3.0))


class Rig:
    """Two walls at ±1 m/s and a fixed indicator q = q_tol: the rate rule alone moves m."""

    def __init__(self):
        self.walls = (Wall(0.0), Wall(1.0))
        self.walls[0].velocity, self.walls[1].velocity = np.array([0.0, 0.0, 1.0]), np.array([0.0, 0.0, -1.0])
        self.work = type("Work", (), {"indicator": staticmethod(lambda state: 2e-3)})()


@pytest.mark.parametrize("stress, strain, expected", [
    (8.99, 2.0, 8.0),       # past the peak and below 0.9 of it (the documented rule): m_max
    (9.01, 2.0, 1.0),       # past the peak, above 0.9 of it: the rule (q = q_tol holds m)
    (5.0, 1.0, 1.0),        # below 0.9 of the peak but not past the peak's strain
])
def test_the_descending_branch_releases_the_rate_below_its_fraction_of_the_peak(stress, strain, expected):
    rig = Rig()
    rate = AdaptiveRate(rig, 8.0, 2e-3)
    rate.update(None, stress, 10.0, strain, 1.0)
    assert rate.factor == expected
    assert rig.walls[0].velocity[2] == expected and rig.walls[1].velocity[2] == -expected
    again = AdaptiveRate(Rig(), 8.0, 2e-3)
    again.set_history(rate.get_history())
    assert again.factor == expected and again.rig.walls[1].velocity[2] == -expected


@pytest.fixture(scope="module")
def tiny_packing():
    return make_packing(preset("tiny", seed=1))


def run(tiny_packing, out, **changes):
    p = preset("tiny", seed=1, strain_rate_per_s=RATE, **changes)
    return run_platen_test(build_specimen(p, tiny_packing), out, progress=False, parallel=False,
                           checkpoint_every=None)


@pytest.fixture(scope="module")
def constant(tiny_packing, tmp_path_factory):
    """(summary, folder) of the tiny test at the constant rate."""
    out = tmp_path_factory.mktemp("constant")
    return run(tiny_packing, out), out


def test_the_series_indicator_is_kinetic_energy_over_the_platen_work_of_the_series(constant):
    """At a constant rate each platen moves v Δt per step: W from the series' own forces and times."""
    _, tmp_path = constant
    series = read_series(tmp_path)
    speed = 0.5 * RATE * json.loads((tmp_path / "run.json").read_text())["layout"]["height_m"]
    force, time = series["top_force_n"] + series["bottom_force_n"], series["time"]
    work = np.concatenate([[0.0], np.cumsum(0.5 * (force[1:] + force[:-1]) * speed * np.diff(time))])
    expected = np.where(work > 0, series["kinetic_energy_j"] / np.where(work > 0, work, 1.0), np.nan)
    np.testing.assert_allclose(series["quasi_static_indicator"], expected, rtol=1e-9)


def test_the_adaptive_rate_takes_fewer_steps_and_resumes_bit_for_bit(tiny_packing, constant, tmp_path):
    adaptive = run(tiny_packing, tmp_path / "adaptive", adaptive_rate_factor=4.0)
    assert adaptive["steps"] < constant[0]["steps"]
    series = read_series(tmp_path / "adaptive")
    speed_ratio = np.diff(series["axial_strain"]) / np.diff(series["time"]) / RATE
    assert speed_ratio.max() > 1.5                                              # sped up
    p = preset("tiny", seed=1, strain_rate_per_s=RATE, adaptive_rate_factor=4.0)
    run_platen_test(build_specimen(p, tiny_packing), tmp_path / "cut", progress=False, parallel=False,
                    max_steps=adaptive["steps"] // 2)
    resumed = run_platen_test(None, tmp_path / "cut", progress=False, parallel=False, resume=True)
    for key in ("compressive_strength_pa", "strain_at_peak", "secant_modulus_0.4_pa", "steps"):
        assert resumed[key] == adaptive[key], key
    again = read_series(tmp_path / "cut")
    for column in ("axial_strain", "stress_pa", "quasi_static_indicator"):
        np.testing.assert_array_equal(again[column], series[column])


@pytest.mark.parametrize("key, value", [("adaptive_rate_factor", 0.5), ("adaptive_rate_factor", float("inf")),
                                        ("quasi_static_tolerance", 0.0), ("quasi_static_tolerance", "x")])
def test_bad_adaptive_keys_are_named(key, value):
    with pytest.raises(ValueError, match=key):
        preset("tiny", **{key: value})

