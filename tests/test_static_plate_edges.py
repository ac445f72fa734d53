"""S5 plates with mixed clamped / simply supported and free edges: per-edge supports of the beam grid and
of the Morley reference, against Lévy's series, which is itself checked against Navier and beam theory."""
import numpy as np
import pytest

from bondframe.kirchhoff import (isotropic_rigidities, levy_deflection, navier_centre_deflection, resolve_edges,
                                 richardson, solve_morley_plate)
from bondframe.plates import beam_grid_plate, load_plate, support_edges
from bondframe.section import shear_modulus

T, E, NU = 5e-3, 20e9, 0.3
D = E * T**3 / (12 * (1 - NU**2))
SS, C, F = "simply_supported", "clamped", "free"


def edges(y0, y1, x0=SS, x1=SS):
    return {"x0": x0, "x1": x1, "y0": y0, "y1": y1}


MIXED = {"SS x, clamped y": edges(C, C), "clamped y1": edges(SS, C), "free y1": edges(SS, F)}
PROBE = {"uniform": {"free y1": (0.5, 1.0)}, "point": {}}     # w at the free-edge middle under q


def probe(name, load):
    return PROBE[load].get(name, (0.5, 0.5))


# ------------------------------------------------------------------ Lévy's series
@pytest.mark.parametrize("aspect", [1.0, 1.5])
def test_levy_with_four_simply_supported_edges_is_navier(aspect):
    ss = edges(SS, SS)
    for x, y in [(0.5, aspect / 2), (0.3, 0.2), (0.8, aspect - 0.1)]:
        assert levy_deflection(1.0, aspect, D, NU, ss, "uniform", 100.0, x, y) == pytest.approx(
            _navier_at(1.0, aspect, 100.0, x, y), rel=1e-10)
    # central point load: Navier's own truncation is ~5e-8
    assert levy_deflection(1.0, aspect, D, NU, ss, "point", 50.0, 0.5, aspect / 2) == pytest.approx(
        navier_centre_deflection(1.0, aspect, D, "point", 50.0), rel=1e-7)


def _navier_at(a, b, q, x, y, terms=801):
    """Navier's double sine series for uniform q at any point (T&WK §28)."""
    odd = np.arange(1, terms + 1, 2, dtype=float)
    m, n = odd[:, None], odd[None, :]
    coefficient = 16 * q / (np.pi**6 * D * m * n * ((m / a) ** 2 + (n / b) ** 2) ** 2)
    return float(np.sum(coefficient * np.sin(m * np.pi * x / a) * np.sin(n * np.pi * y / b)))


def test_levy_free_edges_without_poisson_coupling_are_the_simply_supported_beam():
    """ν = 0, y0 and y1 free: w = q x (a³ − 2 a x² + x³)/(24 D) everywhere satisfies the free edges exactly."""
    d0 = E * T**3 / 12
    for x, y in [(0.5, 0.3), (0.2, 0.0), (0.7, 2.0)]:
        beam = 100.0 * x * (1 - 2 * x**2 + x**3) / (24 * d0)
        assert levy_deflection(1.0, 2.0, d0, 0.0, edges(F, F), "uniform", 100.0, x, y) == pytest.approx(beam, rel=1e-10)


@pytest.mark.parametrize("kind", [C, SS, F])
def test_levy_long_plate_is_in_cylindrical_bending_at_mid_length(kind):
    """b = 12 a: far from y0 and y1 the plate is a strip, w = 5 q a⁴/(384 D), whatever those edges are."""
    w = levy_deflection(1.0, 12.0, D, NU, edges(kind, kind), "uniform", 100.0, 0.5, 6.0)
    assert w == pytest.approx(5 * 100.0 / (384 * D), rel=1e-6)


# ------------------------------------------------------------------ Morley with per-edge conditions
@pytest.mark.parametrize("load", ["uniform", "point"])
@pytest.mark.parametrize("name", list(MIXED))
def test_morley_with_mixed_and_free_edges_converges_to_levy(name, load):
    magnitude = 100.0 if load == "uniform" else 50.0
    x, y = probe(name, load)
    exact = levy_deflection(1.0, 1.0, D, NU, MIXED[name], load, magnitude, x, y)
    values = [solve_morley_plate(1.0, 1.0, isotropic_rigidities(D, NU), MIXED[name], load, magnitude, k)
              .deflection_at(x, y) for k in (2, 3, 4, 5)]
    errors = np.abs(np.array(values) / exact - 1)
    assert np.all(np.diff(errors) < 0) and errors[-1] < 0.01
    limit = richardson(values)
    assert limit.rate == pytest.approx(2.0 if load == "uniform" else 1.75, abs=0.2)
    assert abs(limit.value / exact - 1) < max(limit.spread, 1e-6)     # the extrapolation's spread bounds it


def test_morley_uniform_edges_as_strings_and_as_mappings_agree():
    rigidities = isotropic_rigidities(D, NU)
    for kind, spelled in [("clamped", C), ("simply supported", SS)]:
        by_name = solve_morley_plate(1.0, 1.0, rigidities, kind, "uniform", 100.0, 2).solution
        per_edge = solve_morley_plate(1.0, 1.0, rigidities, edges(spelled, spelled, spelled, spelled), "uniform",
                                      100.0, 2).solution
        np.testing.assert_array_equal(by_name, per_edge)


# ------------------------------------------------------------------ beam grids with per-edge supports
def grid_deflection(cells, name, load, grid):
    magnitude = 100.0 if load == "uniform" else 50.0
    plate = support_edges(beam_grid_plate(1.0, 1.0, cells, T, E, NU, grid=grid), MIXED[name])
    load_plate(plate, load, magnitude)
    x, y = probe(name, load)
    return plate.frame.solve(rtol=1e-6).displacements[plate.node_at(x, y), 2], magnitude


@pytest.mark.parametrize("load", ["uniform", "point"])
@pytest.mark.parametrize("name", list(MIXED))
def test_calibrated_grid_16_with_mixed_and_free_edges_is_within_one_percent_of_levy(name, load):
    calibrated, magnitude = grid_deflection(16, name, load, "calibrated")
    plain, _ = grid_deflection(16, name, load, "plain")
    x, y = probe(name, load)
    exact = levy_deflection(1.0, 1.0, D, NU, MIXED[name], load, magnitude, x, y)
    assert abs(calibrated / exact - 1) < 0.01
    assert abs(calibrated / exact - 1) < 0.2 * abs(plain / exact - 1)


@pytest.mark.parametrize("shear_factor", [0.0, 10.0 / 9.0])
def test_grid_with_two_free_edges_under_uniform_load_is_the_strip(shear_factor):
    """SS on x0, x1, y0 and y1 free: every grid line (free-edge lines with half bonds and half load) is a
    simply supported beam D Δ under lumped nodal loads: w = 5qa⁴/(384D) + f_s q a²/(8 G t) − (qΔ²/12) a²/(8D)
    (the lumped load lacks the consistent end moments q Δ²/12 at the supports)."""
    q, cells = 100.0, 8
    plate = beam_grid_plate(1.0, 0.5, cells, T, E, NU, shear_factor=shear_factor)
    support_edges(plate, edges(F, F))
    load_plate(plate, "uniform", q)
    result = plate.frame.solve(rtol=1e-6)
    middle = np.flatnonzero(plate.grid_index[:, 0] == cells // 2)
    shear = shear_factor * q / (8 * shear_modulus(E, NU) * T)
    expected = 5 * q / (384 * D) + shear - q * plate.spacing**2 / 12 / (8 * D)
    np.testing.assert_allclose(result.displacements[middle, 2], expected, rtol=1e-9)
    assert result.reactions[:, 2].sum() == pytest.approx(-q * 0.5, rel=1e-12)   # free-edge loads are carried


def test_per_edge_supports_fix_the_named_dofs():
    plate = support_edges(beam_grid_plate(1.0, 1.0, 4, T, E, NU), {"x0": C, "x1": SS, "y0": SS, "y1": F})
    fixed = lambda i, j: plate.frame.fixed[plate.node_at(0.25 * i, 0.25 * j)].tolist()  # noqa: E731
    assert fixed(0, 2) == [True] * 6                                  # clamped x0
    assert fixed(4, 2) == [True, True, True, True, False, True]       # SS x1: ry (about the edge line) free
    assert fixed(2, 0) == [True, True, True, False, True, True]       # SS y0: rx free
    assert fixed(2, 4) == [False] * 6                                 # free y1
    assert fixed(0, 4) == [True] * 6                                  # corner clamped / free
    assert fixed(4, 4) == [True, True, True, True, False, True]       # corner SS / free keeps the SS edge's
    assert fixed(4, 0) == [True] * 6                                  # corner SS / SS (SPEC)
    assert plate.edges == {"x0": C, "x1": SS, "y0": SS, "y1": F}
    for kind, spelled in [("clamped", C), ("simply supported", SS)]:
        by_name = support_edges(beam_grid_plate(1.0, 1.0, 4, T, E, NU), kind).frame.fixed
        per_edge = support_edges(beam_grid_plate(1.0, 1.0, 4, T, E, NU), edges(spelled, spelled, spelled, spelled))
        np.testing.assert_array_equal(by_name, per_edge.frame.fixed)


def test_bad_edges_are_named():
    plate = beam_grid_plate(1.0, 1.0, 4, T, E, NU)
    rigidities = isotropic_rigidities(D, NU)
    bad = [({"x0": C, "x1": C, "y0": C, "top": C}, "unknown plate edge 'top'"),
           ({"x0": C, "x1": "pinned", "y0": C, "y1": C}, "unknown support 'pinned' on edge 'x1'"),
           ({"x0": C, "x1": C, "y0": C}, r"edge\(s\) \['y1'\]"),
           (edges(F, F, F, F), "all four plate edges are free"),
           ("hinged", "edges must be one of"),
           (["clamped"] * 4, "edges must be a support name or a mapping")]
    for value, message in bad:
        with pytest.raises(ValueError, match=message):
            support_edges(plate, value)
        with pytest.raises(ValueError, match=message):
            solve_morley_plate(1.0, 1.0, rigidities, value, "uniform", 1.0, 1)
        with pytest.raises(ValueError, match=message):
            resolve_edges(value)
    with pytest.raises(ValueError, match="x0 and x1 simply supported, got x0 'clamped'"):
        levy_deflection(1.0, 1.0, D, NU, edges(SS, SS, x0=C), "uniform", 1.0, 0.5, 0.5)
    with pytest.raises(ValueError, match=r"point \(0.5, 1.2\) is outside"):
        levy_deflection(1.0, 1.0, D, NU, edges(SS, F), "uniform", 1.0, 0.5, 1.2)
    with pytest.raises(ValueError, match=r"point \(0.3, 0.5\) is not a grid node"):
        plate.node_at(0.3, 0.5)
    with pytest.raises(ValueError, match="not a vertex"):
        solve_morley_plate(1.0, 1.0, rigidities, "clamped", "uniform", 1.0, 1).deflection_at(0.3, 0.5)
