"""A preset or scene file that chooses the softening law takes the softening concrete's bonds
(``dynamics.laws.softening.CONCRETE``) unless one of its layers sets them; brittle scenes are unchanged."""
from __future__ import annotations

import argparse
from dataclasses import fields, replace

import pytest

from dynamics.arguments import scene_from_args
from dynamics.laws import LAW_KEYS, LAWS
from dynamics.laws.softening import CONCRETE, SCENE_KEYS as SOFTENING_KEYS
from dynamics.scene import PRESETS, SCENE_KEYS, SceneParameters, load_scene, preset, scene_default


def _args(*sets, preset_name="tiny", scene=None):
    return argparse.Namespace(set=list(sets), seed=None, scene=scene, preset=preset_name)


def test_the_concrete_is_the_bonds_of_a_scene_and_no_law_key():
    """Every law's bond defaults are scene keys of their own (not a law's key) with a value of the key's type."""
    assert LAWS["softening"].bond_defaults is CONCRETE and LAWS["brittle"].bond_defaults == {}
    for law in LAWS.values():
        for key, value in law.bond_defaults.items():
            assert key in SCENE_KEYS and key not in LAW_KEYS, key
            assert type(value) is type(scene_default(key)), key
    assert set(CONCRETE) == {"bond_youngs_modulus_pa", "bond_tensile_strength_pa", "bond_shear_strength_pa"}
    assert all(CONCRETE[key] != scene_default(key) for key in CONCRETE)    # else the test below proves nothing


@pytest.mark.parametrize("name", sorted(PRESETS))
def test_brittle_presets_are_the_reference_with_their_overrides(name):
    """Without a law, every preset is the reference with its own overrides, field for field."""
    expected = replace(SceneParameters(), **PRESETS[name])
    got = preset(name)
    assert got == expected and got.bond_law == "brittle"
    assert all(getattr(got, item.name) == getattr(expected, item.name) for item in fields(SceneParameters))
    assert preset(name, bond_law="brittle") == expected


def test_bond_law_softening_on_a_preset_takes_the_softening_concrete():
    """``--preset tiny --set bond_law=softening``: E_b, S_T, S_S of the concrete and the law's onset and
    fracture energy; every other key as in the brittle preset."""
    p, materials = scene_from_args(_args("bond_law=softening"))
    assert materials is None and p.bond_law == "softening"
    for key, value in CONCRETE.items():
        assert getattr(p, key) == value, key
    for key, value in SOFTENING_KEYS.items():
        assert getattr(p, key) == value, key
    brittle = preset("tiny")
    assert p == replace(brittle, bond_law="softening", **CONCRETE)
    assert preset("tiny", bond_law="softening") == p


@pytest.mark.parametrize("key", sorted(CONCRETE))
def test_a_value_the_user_sets_wins_over_the_concrete(key):
    """One explicit ``--set`` of a concrete key (even the reference value itself) wins; the others stay the concrete's."""
    for value in (scene_default(key), 0.5 * CONCRETE[key]):
        p = scene_from_args(_args("bond_law=softening", f"{key}={value!r}"))[0]
        assert getattr(p, key) == value
        assert all(getattr(p, other) == CONCRETE[other] for other in CONCRETE if other != key)
    p = scene_from_args(_args(f"{key}=1.5e7", "bond_law=softening"))[0]     # the order of --set does not matter
    assert getattr(p, key) == 1.5e7


def test_scene_files_take_the_concrete_by_layer(tmp_path):
    """A scene file naming the law takes the concrete (on any preset); its own value of a key wins, and so
    does ``--set``; a ``--set bond_law=brittle`` over it gives the reference bonds back."""
    scene = tmp_path / "soft.toml"
    scene.write_text('bond_law = "softening"\nbond_shear_strength_pa = 40e6\n')
    p, _ = load_scene(scene, "tiny")
    assert (p.bond_youngs_modulus_pa, p.bond_tensile_strength_pa, p.bond_shear_strength_pa) == (
        CONCRETE["bond_youngs_modulus_pa"], CONCRETE["bond_tensile_strength_pa"], 40e6)
    assert p.diameter_m == PRESETS["tiny"]["diameter_m"]
    p = scene_from_args(_args("bond_tensile_strength_pa=2e7", scene=scene))[0]
    assert (p.bond_tensile_strength_pa, p.bond_shear_strength_pa) == (2e7, 40e6)
    p = scene_from_args(_args("bond_law=brittle", scene=scene))[0]
    assert p.bond_law == "brittle" and p.bond_shear_strength_pa == 40e6
    assert (p.bond_youngs_modulus_pa, p.bond_tensile_strength_pa) == (
        scene_default("bond_youngs_modulus_pa"), scene_default("bond_tensile_strength_pa"))
    with_preset = tmp_path / "with_preset.toml"
    with_preset.write_text('preset = "tiny"\nbond_law = "softening"\n')
    assert load_scene(with_preset)[0] == preset("tiny", bond_law="softening")


def test_a_bad_law_name_is_still_refused_by_name(tmp_path):
    with pytest.raises(ValueError, match="bond_law = 'plastic' must be one of"):
        preset("tiny", bond_law="plastic")
    with pytest.raises(ValueError, match="'bond_law' must be a string"):
        preset("tiny", bond_law=3.0)
    with pytest.raises(ValueError, match="unknown preset 'huge'"):
        preset("huge", bond_law="softening")
