"""Energy O(Δt²), rigid rotation without bond force, momenta to round-off, breakage within
one step (SPEC 7), at small size."""
import pytest

from dynamics.verify.breakage import EXCESS, single_bond_breakage
from dynamics.verify.conservation import energy_error, momentum_drift, rigid_rotation_force, scheme_difference


def test_energy_error_is_second_order_in_time_step_and_bounded():
    coarse, coarse_drift, _, _ = energy_error(0.2, periods=200)
    fine, fine_drift, _, _ = energy_error(0.1, periods=200)
    assert coarse < 0.02
    assert 3.4 < coarse / fine < 4.6
    # the error oscillates about a constant offset (Verlet's shadow energy): no secular drift
    assert abs(coarse_drift) < 0.01 * coarse and abs(fine_drift) < 0.01 * fine


@pytest.mark.parametrize("axis", [(0, 0, 1), (1, 0, 0), (1, 1, 1)])
def test_rigid_rotation_produces_no_bond_force(axis):
    """Half a turn; about X the bonds along Y pass through the vertical."""
    coarse, coarse_moment, _ = rigid_rotation_force(axis, 400)
    fine, fine_moment, _ = rigid_rotation_force(axis, 800)
    assert fine < 1e-6 and fine_moment < 1e-6
    assert 3.8 < coarse / fine < 4.2            # the residue is the O(Δt²) chord/arc mismatch
    literal, _, _ = rigid_rotation_force(axis, 800, increment_frame="previous")
    assert literal > 1e3 * fine                   # SPEC 3.3's previous-frame rule shortens the bonds
    exact, exact_moment, _ = rigid_rotation_force(axis, 400, corotational=True)
    assert exact < 1e-12 and exact_moment < 1e-12  # the corotational variant: round-off


def test_incremental_scheme_and_corotational_variant_agree():
    difference, _ = scheme_difference(800)
    assert difference < 1e-4


def test_linear_and_angular_momentum_are_conserved_to_round_off():
    dp, dl, _ = momentum_drift(steps=1000)
    assert dp < 1e-13 and dl < 1e-13


@pytest.mark.parametrize("mode", ["tension", "compression", "shear"])
@pytest.mark.parametrize("axis", [(1.0, 0.0, 0.0), (0.0, 0.0, 1.0), (1.0, -2.0, 0.5)])
def test_single_bond_breaks_within_one_step_of_its_strength(mode, axis):
    stress, strength, increment, time, predicted, recorded, _, events = single_bond_breakage(mode, axis)
    assert recorded == mode
    assert (stress - strength) / increment == pytest.approx(EXCESS, abs=1e-6)   # 0.63 of one increment
    assert predicted <= time * (1 + 1e-12) and time <= predicted * (1 + 1.0 / 400)
    assert len(events) == 1 and events[0][1] == 0 and events[0][0] == time
