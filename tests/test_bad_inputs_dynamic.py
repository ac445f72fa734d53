"""Bad input to the laboratory commands and the DEM core: refused before any work, with a
message that names the item in plain numbers (never ``np.float64(…)``) and says what to do."""
import json

import numpy as np
import pytest

from bondframe.cli import main
from dynamics.bonds import attach_bonds
from dynamics.engine import Engine
from dynamics.state import State
from dynamics.timestep import TimeStepError

TINY = ["uniaxial", "--preset", "tiny", "--no-progress", "--no-plots", "--single-thread"]


def cli_error(argv, capsys):
    """(exit code, stderr) of the command; argparse's own errors exit through SystemExit."""
    capsys.readouterr()
    try:
        code = main(argv)
    except SystemExit as exit_:
        code = exit_.code
    return code, capsys.readouterr().err


@pytest.fixture
def file_in_the_way(tmp_path):
    path = tmp_path / "a_file"
    path.write_text("not a folder")
    return path


def _scene(tmp_path, name, text):
    path = tmp_path / name
    path.write_text(text)
    return str(path)


# argv (with {out}, {file}, {tmp} placeholders), the words the message must contain
COMMAND_LINES = [
    (TINY + ["--checkpoint-every", "-5"], ["--checkpoint-every", "-5", ">= 1"]),
    (TINY + ["--checkpoint-every", "0"], ["--checkpoint-every", ">= 1"]),
    (TINY + ["--checkpoint-every", "often"], ["--checkpoint-every", "'often'", "whole number"]),
    (TINY + ["--strain-per-sample", "0"], ["--strain-per-sample", "> 0"]),
    (TINY + ["--strain-per-sample", "-1e-5"], ["--strain-per-sample", "-1e-5", "> 0"]),
    (TINY + ["--strain-per-sample", "nan"], ["--strain-per-sample", "finite"]),
    (TINY + ["--strain-per-sample", "1e-9"], ["--strain-per-sample 1e-09", "one step", "1e-07"]),
    (TINY + ["--snapshot-strains", "-0.001"], ["--snapshot-strains", "> 0"]),
    (TINY + ["--snapshot-strains", "0.5"], ["--snapshot-strains 0.5", "max_strain = 0.05"]),
    (TINY + ["--seed", "-1"], ["--seed", ">= 0"]),
    (TINY + ["--set", "diameter_m=-0.1"], ["diameter_m = -0.1", "positive"]),
    (TINY + ["--set", "diameter_m"], ["--set 'diameter_m'", "KEY=VALUE"]),
    (TINY + ["--set", "diameter=0.1"], ["unknown parameter 'diameter'", "diameter_m"]),
    (TINY + ["--set", "time_step_s=1e-5"], ["stability bound", "--set time_step_s="]),
    (["cube", "--preset", "cube_small", "--set", "height_m=0.1", "--no-progress"],
     ["cube test needs a cube", "a prism 50 × 50 × 100 mm", "cube, cube_small"]),
    (["brazilian", "--preset", "disc_small", "--set", "shape=cylinder", "--no-progress"],
     ["brazilian test needs a disc", "disc, disc_small"]),
    (["uniaxial", "--preset", "tiny", "--set", "shape=disc", "--no-progress"],
     ["uniaxial test needs a cylinder", "reference"]),
    (["impact", "--preset", "impact_disc", "--set", "height_m=0.1", "--no-progress"],
     ["impact test needs a flat cylinder", "impact_disc"]),
    (["cube", "--preset", "small", "--no-progress"], ["--preset", "invalid choice: 'small'", "cube_small"]),
    (["impact", "--preset", "small", "--no-progress"], ["--preset", "invalid choice: 'small'", "impact_disc"]),
    (["impact", "--speeds", "0", "--no-progress"], ["--speeds", "> 0"]),
    (["impact", "--sphere-radius", "-0.01", "--no-progress"], ["--sphere-radius", "> 0"]),
    (["impact", "--duration", "0", "--no-progress"], ["--duration", "> 0"]),
    (TINY + ["--resume"], ["nothing to resume"]),
]


@pytest.mark.parametrize("argv, words", COMMAND_LINES, ids=lambda v: " ".join(v) if isinstance(v[0], str) else "")
def test_bad_command_lines_are_refused_before_any_work(argv, words, tmp_path, capsys):
    out = tmp_path / "out"
    code, err = cli_error(argv + ["--out", str(out)], capsys)
    assert code == 2, err
    for word in words:
        assert word in err, (word, err)
    assert "np.float64" not in err and "Traceback" not in err
    assert not (out / "series.csv").exists()              # no simulation
    if "time_step_s=1e-5" not in argv:                    # the bound needs the bonded packing (kept for a retry)
        assert not (out / "packing.npz").exists()


@pytest.mark.parametrize("where, words", [
    ("file", ["exists and is not a folder"]),
    ("through_file", ["is a file, not a folder"]),
])
def test_an_unusable_output_folder_is_one_line_of_error(where, words, file_in_the_way, capsys):
    out = file_in_the_way if where == "file" else file_in_the_way / "sub" / "run"
    code, err = cli_error(TINY + ["--out", str(out)], capsys)
    assert code == 2 and len(err.strip().splitlines()) == 1
    for word in words:
        assert word in err and str(out) in err


@pytest.mark.parametrize("name, text, words", [
    ("scene.toml", "diameter_m = = 0.1\n", ["scene.toml", "not valid TOML"]),
    ("scene.json", '{"diameter_m": 0.1,,}', ["scene.json", "not valid JSON"]),
    ("scene.yaml", "diameter_m: 0.1", ["scene.yaml", ".json or .toml"]),
    ("scene.json", '{"preset": "tiny"}', ["names preset 'tiny'", "preset 'small' was given too"]),
])
def test_scene_file_errors_name_the_file(name, text, words, tmp_path, capsys):
    scene = _scene(tmp_path, name, text)
    code, err = cli_error(["uniaxial", "--scene", scene, "--preset", "small", "--out", str(tmp_path / "o"),
                           "--no-progress"] if "preset" in text else
                          ["uniaxial", "--scene", scene, "--out", str(tmp_path / "o"), "--no-progress"], capsys)
    assert code == 2
    for word in words:
        assert word in err, (word, err)


def test_a_missing_scene_file_is_named(tmp_path, capsys):
    code, err = cli_error(["uniaxial", "--scene", str(tmp_path / "none.toml"), "--out", str(tmp_path / "o")], capsys)
    assert code == 2 and "none.toml" in err and "cannot be read" in err


def test_preset_is_the_base_of_a_scene_file_without_one(tmp_path):
    from dynamics.arguments import parameters_from_args
    from argparse import Namespace

    scene = _scene(tmp_path, "scene.json", json.dumps({"bond_tensile_strength_pa": 4e7}))
    p = parameters_from_args(Namespace(set=[], seed=None, scene=scene, preset="tiny", default_preset="small"))
    assert p.diameter_m == 0.025 and p.bond_tensile_strength_pa == 4e7
    p = parameters_from_args(Namespace(set=[], seed=None, scene=scene, preset=None, default_preset="small"))
    assert p.diameter_m == 0.100            # no preset anywhere: the reference values


def test_negative_numbers_can_be_typed_and_are_then_checked(tmp_path, capsys):
    """'-1e-5' is read as a value (argparse would call it an unknown option), then refused by range."""
    code, err = cli_error(TINY + ["--strain-per-sample", "-1e-5", "--out", str(tmp_path)], capsys)
    assert "expected one argument" not in err and "-1e-5 must be > 0" in err


# ----------------------------------------------------------------------------- DEM core (SPEC 7)
def _two_particles(**changes):
    positions = changes.pop("positions", np.array([[0.0, 0, 0], [2e-3, 0, 0], [4e-3, 0, 0]]))
    radii = changes.pop("radii", np.full(3, 1e-3))
    return State.from_particles(positions, radii, 2700.0, 40e9, changes.pop("poisson", 0.25))


CORE = [
    (lambda: _two_particles(radii=np.array([1e-3, -1e-3, 1e-3])), ["radius", "particle 1", "-0.001"]),
    (lambda: _two_particles(positions=np.array([[0.0, 0, 0], [np.nan, 0, 0], [4e-3, 0, 0]])), ["particle 1"]),
    (lambda: _two_particles(poisson=0.5), ["poisson", "0.5"]),
    (lambda: attach_bonds(_two_particles(), [[0, 1], [1, 0]], 35e9, 0.2), ["duplicate", "bonds 0 and 1"]),
    (lambda: attach_bonds(_two_particles(), [[0, 0]], 35e9, 0.2), ["bond 0", "itself"]),
    (lambda: attach_bonds(_two_particles(), [[0, 7]], 35e9, 0.2), ["bond 0", "7"]),
    (lambda: attach_bonds(_two_particles(positions=np.array([[0.0, 0, 0], [0.0, 0, 0], [4e-3, 0, 0]])),
                          [[0, 1]], 35e9, 0.2), ["bond 0", "length"]),
    (lambda: attach_bonds(_two_particles(), [[0, 1]], 35e9, 0.7), ["poisson", "0.7"]),
]


@pytest.mark.parametrize("make, words", CORE)
def test_bad_scene_arrays_name_the_item(make, words):
    with pytest.raises(ValueError) as error:
        make()
    message = str(error.value)
    for word in words:
        assert word.lower() in message.lower(), (word, message)
    assert "np.float64" not in message


def test_a_time_step_above_the_bound_names_both_values():
    state = _two_particles()
    attach_bonds(state, [[0, 1], [1, 2]], 35e9, 0.2)
    from dynamics.bonds import BondForces
    from dynamics.timestep import gershgorin_time_step

    bound = gershgorin_time_step(state)
    with pytest.raises(TimeStepError) as error:
        Engine(state, [BondForces(state)], 2 * bound)
    assert f"{2 * bound:.4g}" in str(error.value) and f"{bound:.4g}" in str(error.value)


def test_precompile_names_an_unknown_job():
    from dynamics.precompile import JOBS, compile_kernels

    with pytest.raises(ValueError, match="unknown precompile job.*'nope'"):
        compile_kernels(jobs=["nope"])
    with pytest.raises(ValueError, match="processes must be ≥ 1; got 0"):
        compile_kernels(processes=0)
    assert compile_kernels(jobs=[]) == []
    assert "softening bond, serial and threaded" in JOBS
