"""Direct tension between rigid grips and the splitting test through bearing strips.

Tiny specimens at 10 s⁻¹ (the ``tiny`` preset, 25 × 50 mm, about 300 particles; a 30 × 15 mm
disc): the shape each command builds, the grips holding exactly the end-slice particles, the
elastic branch of a simple cubic lattice against its closed form E = π E_b λ²/4, exact resume,
the strip contact within the strip width, and the first-drop rule on made-up series and on a
disc.
"""
import json

import numpy as np
import pytest

from bondframe.cli import main
from dynamics.labtests.brazilian import TEST as BRAZILIAN, brazilian_options, run_brazilian
from dynamics.labtests.measures import first_major_drop, splitting_strength, splitting_values
from dynamics.labtests.rigs import StripWall
from dynamics.labtests.tension import post_peak_curve, run_tension, tension_figures
from dynamics.output import histories_of, load_checkpoint, read_series
from dynamics.packing import Box, Packing
from dynamics.scene import build_specimen, parameters_from_mapping, preset
from dynamics.state import State

RATE = 10.0
TINY = dict(seed=1, strain_rate_per_s=RATE)


@pytest.fixture(scope="module")
def tension_run(tmp_path_factory):
    """A finished tension run on the tiny cylinder: (out, summary)."""
    out = tmp_path_factory.mktemp("tension")
    summary = run_tension(build_specimen(preset("tiny", **TINY)), out, progress=False, parallel=False)
    return out, summary


# ----------------------------------------------------------------------------- direct tension
def test_tension_measures_f_t_at_the_peak_and_ends_past_it(tension_run):
    out, summary = tension_run
    series = read_series(out)
    stress, strain = series["stress_pa"], series["grip_strain"]
    peak = int(np.argmax(stress))
    assert summary["tensile_strength_pa"] == stress[peak] > 0
    assert summary["strain_at_peak"] == series["gauge_strain"][peak]
    assert stress[-1] <= 0.1 * stress[peak] < stress[-2]          # the default stop rule, first reached at the end
    area = np.pi * 0.025**2 / 4
    assert np.allclose(stress, (series["top_force_n"] + series["bottom_force_n"]) / (2 * area))
    # the grips separate at ε̇ L: the grip strain grows with time at ε̇ exactly
    assert np.allclose(strain, RATE * series["time"], rtol=1e-9, atol=1e-12)
    # the crack opens after the peak (w ≈ 0 on the elastic branch, to 0.4 f_t) and tension breaks dominate
    elastic = slice(0, int(np.flatnonzero(stress >= 0.4 * stress[peak])[0]) + 1)
    assert np.max(np.abs(series["crack_opening_m"][elastic])) < 0.05 * series["crack_opening_m"][-1]
    modes = summary["broken_bonds_at_end"]
    assert modes["tension"] > 5 * (modes["compression"] + modes["shear"])
    inner = summary["grips"]["inner_faces_m"]
    assert 0 <= summary["crack_distance_from_grip_m"] <= 0.5 * (inner[1] - inner[0])
    paths = tension_figures(out)
    assert [path.name for path in paths] == ["stress_strain.png", "stress_opening.png", "crack_pattern.png"]
    assert all(path.stat().st_size > 0 for path in paths)


def kinetic_over_work(series, work):
    """E_k/W from the series' kinetic energy and a W recomputed from its columns; NaN where W ≤ 0."""
    return np.where(work > 0, series["kinetic_energy_j"] / np.where(work > 0, work, 1.0), np.nan)


def test_the_tension_series_indicator_is_kinetic_energy_over_the_work_of_the_grips(tension_run):
    """Each grip moves half the grip separation δ = ε_grip L: W from the series' grip forces and strain."""
    out, _ = tension_run
    series = read_series(out)
    free_length = json.loads((out / "run.json").read_text())["layout"]["free_length_m"]
    force = series["top_force_n"] + series["bottom_force_n"]
    travel = 0.5 * free_length * series["grip_strain"]                  # of each grip
    work = np.concatenate([[0.0], np.cumsum(0.5 * (force[1:] + force[:-1]) * np.diff(travel))])
    assert np.isnan(series["quasi_static_indicator"][0]) and np.all(work[1:] > 0)
    np.testing.assert_allclose(series["quasi_static_indicator"], kinetic_over_work(series, work), rtol=1e-9)


def test_the_grips_hold_exactly_the_end_slices_and_move_with_them(tension_run):
    out, summary = tension_run
    saved = json.loads((out / "run.json").read_text())
    layout = saved["layout"]
    with np.load(out / "initial_fabric.npz") as initial:
        x0 = initial["positions"]
    state, _, _ = load_checkpoint(out / "checkpoint.npz")
    p = parameters_from_mapping(saved["parameters"])
    depth = p.radius_min_m + p.radius_max_m                 # the default: one mean diameter
    radii = state.radii
    bottom_face, top_face = np.min(x0[:, 2] - radii), np.max(x0[:, 2] + radii)
    assert sorted(layout["bottom_grip"]) == np.flatnonzero(x0[:, 2] <= bottom_face + depth).tolist()
    assert sorted(layout["top_grip"]) == np.flatnonzero(x0[:, 2] >= top_face - depth).tolist()
    held = np.zeros(len(radii), bool)
    held[layout["bottom_grip"] + layout["top_grip"]] = True
    assert np.all(state.fixed[held]) and not np.any(state.fixed[~held])
    # each grip moved rigidly by ∓ v t along z, v = ε̇ L/2; nothing else of it moved
    travel = 0.5 * RATE * layout["free_length_m"] * state.time
    for grip, sign in ((layout["bottom_grip"], -1), (layout["top_grip"], 1)):
        moved = state.positions[grip] - x0[grip]
        assert np.allclose(moved[:, 2], sign * travel, rtol=1e-9)
        assert np.all(moved[:, :2] == 0.0)
        assert np.all(state.angular_velocities[grip] == 0.0)
    # the free particles next to the grips did not move with them
    free = np.flatnonzero(~held)
    assert np.all(np.abs(state.positions[free, 2] - x0[free, 2]) < 0.999 * travel + 1e-3)
    assert summary["grips"]["particles"] == [len(layout["bottom_grip"]), len(layout["top_grip"])]


def lattice_specimen(n_across=3, n_along=10, radius=2e-3, **changes):
    """A simple cubic lattice of touching equal spheres (a prism): the bonds join nearest neighbours only."""
    spacing = 2 * radius
    lengths = (n_across * spacing, n_across * spacing, n_along * spacing)
    i, j, k = np.meshgrid(*(np.arange(n) for n in (n_across, n_across, n_along)), indexing="ij")
    centres = np.column_stack([(i.ravel() + 0.5) * spacing - 0.5 * lengths[0],
                               (j.ravel() + 0.5) * spacing - 0.5 * lengths[1], (k.ravel() + 0.5) * spacing])
    packing = Packing(centres, np.full(len(centres), radius), Box(lengths))
    p = preset("tiny", shape="prism", diameter_m=lengths[0], height_m=lengths[2], radius_min_m=radius,
               radius_max_m=radius, bond_tensile_strength_pa=1e12, bond_shear_strength_pa=1e12,
               bond_compressive_strength_pa=1e12, strain_rate_per_s=RATE, **changes)
    return build_specimen(p, packing)


@pytest.mark.parametrize("bond_radius_multiplier", [1.0, 0.6])
def test_the_elastic_branch_of_a_cubic_lattice_gives_its_closed_form_modulus(tmp_path, bond_radius_multiplier):
    """Columns of bonds in series, n² of them over the section (2 r n)²: σ = n² E_b π (λ r)² ε_b/(2 r n)²,
    so E_t = π E_b λ²/4 whatever the number of bonds in series, measured on the gauge strain."""
    specimen = lattice_specimen(bond_radius_multiplier=bond_radius_multiplier)
    assert specimen.fabric["bonds"] == 2 * (2 * 3 * 10) + 3 * 3 * 9      # nearest neighbours only
    summary = run_tension(specimen, tmp_path, options={"max_strain": 2e-4, "strain_per_sample": 2e-6},
                          progress=False, parallel=False)
    expected = np.pi * specimen.parameters.bond_youngs_modulus_pa * bond_radius_multiplier**2 / 4
    assert summary["tensile_modulus_0.4_pa"] == pytest.approx(expected, rel=0.01)
    series = read_series(tmp_path)
    late = series["grip_strain"] > 5e-5
    assert np.allclose(series["stress_pa"][late] / series["gauge_strain"][late], expected, rtol=0.01)
    assert summary["broken_bonds_at_end"] == {"tension": 0, "compression": 0, "shear": 0}


def test_an_interrupted_tension_run_resumes_to_the_same_files(tension_run, tmp_path):
    full, summary = tension_run
    partial = run_tension(build_specimen(preset("tiny", **TINY)), tmp_path, progress=False, parallel=False,
                          max_steps=summary["steps"] // 2)
    assert partial["stop_reason"] == "step limit reached"
    resumed = run_tension(None, tmp_path, progress=False, parallel=False, resume=True)
    for name in ("series.csv", "breakage.csv"):
        assert (tmp_path / name).read_bytes() == (full / name).read_bytes(), name
    for key in ("tensile_strength_pa", "strain_at_peak", "tensile_modulus_0.4_pa", "post_peak", "crack_z_m", "steps"):
        assert resumed[key] == summary[key], key


def test_post_peak_curve_reads_the_openings_and_integrates_the_work():
    opening = np.array([0.0, 1.0, 2.0, 3.0, 4.0]) * 1e-6
    stress = np.array([3.0, 2.5, 1.5, 0.9, 0.3]) * 1e6
    curve = post_peak_curve(opening, stress, 0)
    assert curve["crack_opening_at_fraction_m"] == {"0.8": 2e-6, "0.6": 2e-6, "0.4": 3e-6, "0.2": 4e-6}
    assert curve["post_peak_work_j_m2"] == pytest.approx(1e-6 * 1e6 * (2.75 + 2.0 + 1.2 + 0.6))
    assert post_peak_curve(opening[:3], stress[:3], 2)["crack_opening_at_fraction_m"]["0.2"] is None


def test_tension_command_builds_a_cylinder_and_refuses_a_disc(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["tension", "--preset", "tiny", "--seed", "1", "--out", str(out), "--no-progress", "--no-plots",
                 "--single-thread", "--set", f"strain_rate_per_s={RATE}", "--max-strain", "1e-5"]) == 0
    with np.load(out / "initial_fabric.npz") as data:
        x = data["positions"]
    p = parameters_from_mapping(json.loads((out / "run.json").read_text())["parameters"])
    radial = np.hypot(x[:, 0], x[:, 1])
    assert radial.max() <= 0.5 * p.diameter_m and radial.max() > 0.5 * p.diameter_m - 2 * p.radius_max_m
    assert x[:, 2].min() >= 0 and x[:, 2].max() <= p.height_m and np.ptp(x[:, 2]) > p.height_m - 4 * p.radius_max_m
    assert "f_t =" in capsys.readouterr().out
    with pytest.raises(SystemExit):                     # a disc preset is no choice of the command
        main(["tension", "--preset", "disc_small", "--out", str(tmp_path / "disc")])
    assert main(["tension", "--preset", "tiny", "--set", "shape=disc", "--out", str(tmp_path / "disc")]) == 2
    assert "tension test needs a cylinder or a prism" in capsys.readouterr().err
    assert main(["tension", "--preset", "tiny", "--grip-depth", "0.02", "--out", str(tmp_path / "deep")]) == 2
    assert "--grip-depth 0.02 m must lie in" in capsys.readouterr().err


# ----------------------------------------------------------------------------- splitting
def test_first_major_drop_on_made_up_series():
    rise = np.linspace(0.0, 10.0, 11)
    assert first_major_drop(np.r_[rise, 9.0, 3.0, 1.0]) == 10                        # a plain peak
    # split at 10, a drop to 6, then the halves crushed up to 15: the split, not the maximum
    crushed = np.r_[rise, 6.0, 8.0, 12.0, 15.0, 14.0]
    assert first_major_drop(crushed) == 10 and int(np.argmax(crushed)) == 14
    # wiggles of less than the drop fraction are no split; nor is a big relative dip at a low load
    wiggly = np.r_[0.0, 1.0, 0.5, 2.0, 3.0, 2.5, 5.0, 4.2, 7.0, 10.0, 5.0]
    assert first_major_drop(wiggly) == 9
    assert first_major_drop(wiggly, drop_fraction=0.1) == 4 and first_major_drop(wiggly, floor_fraction=0.0) == 1
    assert first_major_drop(rise) is None
    for bad in ([], [1.0, np.nan, 2.0], [[1.0, 2.0]]):
        with pytest.raises(ValueError, match="non-empty 1-D"):
            first_major_drop(bad)
    with pytest.raises(ValueError, match="drop fraction 1.5"):
        first_major_drop(rise, drop_fraction=1.5)
    assert splitting_strength(1000.0, 0.1, 0.05) == pytest.approx(2000.0 / (np.pi * 0.005))
    p = preset("disc_small")
    series = {"top_force_n": crushed, "bottom_force_n": crushed, "axial_strain": np.arange(len(crushed)) * 1e-4}
    values = splitting_values(series, p)
    assert values["splitting_force_n"] == 10.0 and values["peak_force_n"] == 15.0
    assert values["splitting_strength_pa"] == splitting_strength(10.0, p.diameter_m, p.height_m)
    assert values["platen_travel_at_split"] == 10e-4 and values["splitting_rule"] == "first major drop"
    rising = splitting_values({**series, "top_force_n": rise, "bottom_force_n": rise}, p)
    assert rising["splitting_force_n"] == rising["peak_force_n"] == 10.0 and "never dropped" in rising["splitting_rule"]


def test_a_strip_touches_only_the_particles_within_its_width():
    width, r, overlap = 4e-3, 1e-3, 1e-5
    offsets = np.array([0.0, 0.3, 0.49, 0.51, 0.8, -0.49, -0.51]) * width
    positions = np.column_stack([offsets, np.zeros(len(offsets)), np.full(len(offsets), r - overlap)])
    forces = {}
    for kind in ("strip", "plane"):
        state = State.from_particles(positions, np.full(len(offsets), r), 2700.0, 40e9, 0.25)
        wall = (StripWall((0, 0, 0), (0, 0, 1), width) if kind == "strip" else
                StripWall((0, 0, 0), (0, 0, 1), 1.0))            # a strip wider than every offset: a plane
        force, moment = np.zeros((len(offsets), 3)), np.zeros((len(offsets), 3))
        wall.add_forces(state, 1e-8, force, moment)
        forces[kind] = force[:, 2]
    inside = np.abs(offsets) <= 0.5 * width
    assert np.all(forces["plane"] > 0)
    assert np.all(forces["strip"][inside] == forces["plane"][inside]) and np.all(forces["strip"][~inside] == 0)
    with pytest.raises(ValueError, match="strip width"):
        StripWall((0, 0, 0), (0, 0, 1), 0.0)
    with pytest.raises(ValueError, match="across the strip"):
        StripWall((0, 0, 0), (0, 0, 1), width, across=(0, 0, 2))


def test_splitting_a_disc_through_strips(tmp_path):
    p = preset("disc_small", diameter_m=0.03, height_m=0.015, seed=2, strain_rate_per_s=RATE)
    summary = run_brazilian(build_specimen(p), tmp_path, progress=False, parallel=False)
    width = summary["strip_width_m"]
    assert width == pytest.approx(0.003) and summary["strip"]["width_m"] == width
    series = read_series(tmp_path)
    force = 0.5 * (series["top_force_n"] + series["bottom_force_n"])
    split = first_major_drop(force)
    assert split is not None and summary["splitting_rule"] == "first major drop"
    assert summary["splitting_force_n"] == force[split] and summary["peak_force_n"] == force.max()
    assert summary["splitting_strength_pa"] == pytest.approx(2 * force[split] / (np.pi * 0.03 * 0.015), rel=1e-12)
    # the drop is the through-crack: tension breaks dominate, and the disc is weaker than S_T
    modes = summary["broken_bonds_at_end"]
    assert modes["tension"] > modes["compression"] + modes["shear"]
    assert 0 < summary["splitting_strength_pa"] < p.bond_tensile_strength_pa
    # the particles the strips touched at the end lie within the strip width of the loaded diameter
    state, histories, _ = load_checkpoint(tmp_path / "checkpoint.npz")
    centre = summary["strip"]["centre_x_m"]
    touched = np.concatenate([histories_of(histories, name)["particles"] for name in ("top_strip", "bottom_strip")])
    assert len(touched) > 0
    assert np.all(np.abs(state.positions[touched, 0] - centre) <= 0.5 * width)
    with pytest.raises(ValueError, match="needs a disc"):
        BRAZILIAN.check_specimen(preset("tiny"))
    with pytest.raises(ValueError, match="--strip-width 0.04 m must lie in"):
        brazilian_options(p, strip_width_m=0.04)
    assert brazilian_options(p, flat_platens=True)["strip_width_m"] is None
