"""Dynamic relaxation reproduces the static branch for small loads and shows the
geometric nonlinearity for large ones (SPEC 2.1 S2, S3, S6; 3.5; 7)."""
import pytest

from bondframe.structures import cantilever, ring, ring_case_name, simply_supported_beam
from dynamics.verify.relaxation import elastica_tip_deflection, frame_to_state, relax_frame


def test_cantilever_small_load_matches_linear_static():
    frame, ids = cantilever(5, load=1e3)
    u, rotation, static, _, _ = relax_frame(frame)
    tip = ids["tip"]
    assert u[tip, 1] == pytest.approx(static.displacements[tip, 1], rel=1e-5)
    assert rotation[tip, 2] == pytest.approx(static.rotations[tip, 2], rel=1e-5)


def test_cantilever_large_load_matches_the_elastica():
    frame, ids = cantilever(5, load=100e3)
    u, _, static, _, _ = relax_frame(frame)
    tip = ids["tip"]
    assert -u[tip, 1] == pytest.approx(elastica_tip_deflection(4.0, 0.1, 100e3, 200e9, 0.3, 10 / 9), rel=1e-4)
    assert -u[tip, 1] < -static.displacements[tip, 1] * (1 - 5e-4)  # visibly below linear statics


def test_simply_supported_beam_matches_closed_form():
    frame, ids = simply_supported_beam(9)
    u, _, _, _, _ = relax_frame(frame)
    assert -u[ids["centre"], 1] == pytest.approx(28.7169e-3, rel=1e-3)


def test_ring_is_linear_for_small_loads_and_departs_in_proportion_to_the_load():
    departures = []
    for load in (0.01, 0.1):
        frame, ids = ring(16, loads=(load,))
        u, _, static, _, _ = relax_frame(frame, ring_case_name(load))
        dem = u[ids["top"], 1] - u[ids["bottom"], 1]
        linear = static.displacements[ids["top"], 1] - static.displacements[ids["bottom"], 1]
        departures.append(dem / linear - 1)
    assert abs(departures[0]) < 1e-3
    assert departures[1] / departures[0] == pytest.approx(10.0, rel=0.1)


def test_frame_with_prescribed_displacement_is_rejected():
    frame, _ = cantilever(3)
    frame.prescribe(2, "uz", 1e-3)
    with pytest.raises(ValueError, match="prescribed non-zero displacements"):
        frame_to_state(frame)


def test_ring_dem_matches_the_corotational_static_solve_at_one_newton():
    """Two independent geometrically nonlinear models of the pinched ring agree (issue: < 0.1 % at W = 1 N)."""
    from bondframe.corotational import solve_corotational

    frame, ids = ring(16, loads=(1.0,))
    u, _, static, _, _ = relax_frame(frame, ring_case_name(1.0))
    reference = solve_corotational(frame, ring_case_name(1.0), increments=5).displacements
    for axis, (a, b) in ((0, ("right", "left")), (1, ("top", "bottom"))):
        dem = u[ids[a], axis] - u[ids[b], axis]
        exact = reference[ids[a], axis] - reference[ids[b], axis]
        linear = static.displacements[ids[a], axis] - static.displacements[ids[b], axis]
        assert dem == pytest.approx(exact, rel=1e-3)
        assert abs(exact / linear - 1) > 5e-3   # the nonlinearity is well above the agreement
