"""Scene composition: only the used components run and are timed, damping acts on the
resultant, contacts ignore intact bonds and take over when a bond breaks (SPEC 2.3, 3.4, 3.5);
the verification families pass in quick mode."""
import numpy as np
import pytest

from dynamics.bonds import BondForces, attach_bonds
from dynamics.contacts import ContactParameters, HertzMindlinContacts
from dynamics.damping import CundallDamping
from dynamics.engine import Engine
from dynamics.integrate import Gravity
from dynamics.state import State
from dynamics.verify import DYNAMIC_FAMILIES


def overlapping_bonded_pair(strength=np.inf):
    """Two 1 mm spheres 1.9 mm apart (0.1 mm overlap), bonded stress-free."""
    state = State.from_particles([[0, 0, 0], [1.9e-3, 0, 0]], 1e-3, 2700.0, 40e9, 0.25)
    return attach_bonds(state, [[0, 1]], 35e9, 0.2, strengths=np.array([[strength, np.inf, np.inf]]))


def test_report_lists_the_components_in_order_and_their_time():
    state = overlapping_bonded_pair()
    components = [CundallDamping(0.3), BondForces(state), Gravity()]
    engine = Engine(state, components, time_step=None)
    engine.run(20)
    report = engine.report()
    assert report["components"] == ["bonds", "gravity", "damping"]   # damping last: it needs the resultant
    assert set(report["seconds"]) == {"bonds", "gravity", "damping", "integration"}
    assert all(seconds >= 0 for seconds in report["seconds"].values()) and report["steps"] == 20


def test_progress_bar_and_a_scene_without_bonds(capsys):
    state = State.from_particles([[0, 0, 0], [1, 0, 0]], 0.1, 1000.0, 1e9, 0.3)
    attach_bonds(state, [], 1e9, 0.3)
    Engine(state, [BondForces(state), Gravity()], time_step=1e-3).run(50, progress=True)
    assert "50/50" in capsys.readouterr().err
    np.testing.assert_allclose(state.positions[:, 2], -0.5 * 9.81 * 0.05**2, rtol=1e-12)


def test_duplicate_component_names_are_rejected():
    state = overlapping_bonded_pair()
    with pytest.raises(ValueError, match="unique"):
        Engine(state, [Gravity(), Gravity()], time_step=1e-9)


def test_contacts_skip_intact_bonds_and_act_after_breakage():
    state = overlapping_bonded_pair()
    contacts = HertzMindlinContacts(ContactParameters(restitution=1.0, sliding_friction=0.0))
    engine = Engine(state, [BondForces(state), contacts], time_step=1e-9)
    assert np.abs(engine.forces).max() == 0.0            # stress-free bond, overlap ignored
    state.bond_intact[0] = False                          # the bond is gone: Hertz repulsion
    engine.evaluate_forces(0.0)
    e_star = 1.0 / (2 * (1 - 0.25**2) / 40e9)
    expected = 4.0 / 3.0 * e_star * np.sqrt(0.5e-3) * (0.1e-3) ** 1.5
    np.testing.assert_allclose(engine.forces[1], [expected, 0, 0], rtol=1e-12)
    np.testing.assert_allclose(engine.forces[0], [-expected, 0, 0], rtol=1e-12)


def test_rayleigh_warning_when_contacts_are_active():
    """Δt_R = π r √(ρ/G)/(0.1631 ν + 0.8766) = 1.41e-6 s for these spheres."""
    state = State.from_particles([[0, 0, 0], [1.9e-3, 0, 0]], 1e-3, 2700.0, 40e9, 0.25)
    with pytest.warns(RuntimeWarning, match="Rayleigh estimate 1.407e-06"):
        Engine(state, [HertzMindlinContacts()], time_step=1.5e-6)


@pytest.mark.parametrize("family", ["D-conservation", "D-breakage", "D-relaxation"])
def test_family_passes_in_quick_mode(family, tmp_path):
    import importlib

    report = importlib.import_module(DYNAMIC_FAMILIES[family]).run(tmp_path, quick=True)
    failed = [(row.case, row.quantity, row.relative_error) for row in report.rows if not row.passed]
    assert not failed and report.rows
