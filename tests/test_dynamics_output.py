"""Time series, breakage log, VTU and checkpoint/resume lose nothing (SPEC 7)."""
import shutil

import meshio
import numpy as np

from dynamics.bonds import BondForces, attach_bonds
from dynamics.engine import Engine
from dynamics.output import RunOutput, load_checkpoint, read_breakage_log, read_series, write_vtu
from dynamics.strengths import bond_strengths
from dynamics.timestep import gershgorin_time_step
from dynamics.verify.conservation import bonded_cluster


def breaking_cluster():
    """A cluster pulled apart at +X while its −X face is held: bonds break during the run."""
    state = bonded_cluster(3, seed=5, speed=0.0)
    attach_bonds(state, state.bonds, 35e9, 0.2, radius=state.bond_radii,
                 strengths=bond_strengths(state.n_bonds, 2e6, 20e6, 2e6, 0.5, 0.5, 0.5, seed=1))
    x = state.positions[:, 0]
    state.fixed[x < x.min() + 2e-4] = True
    pulled = x > x.max() - 2e-4
    state.fixed[pulled, :3] = True
    state.prescribed_velocity[pulled, 0] = 0.5
    return state


def test_resume_after_a_hard_crash_loses_nothing(tmp_path):
    """A run killed at step 380 (last checkpoint at 250) resumes bit-identical to an uninterrupted one."""
    reference = breaking_cluster()
    dt = 0.2 * gershgorin_time_step(reference)
    bonds = BondForces(reference)
    Engine(reference, [bonds], dt).run(600, output=RunOutput(tmp_path / "full", series_every=50, bonds=bonds))
    assert len(bonds.break_events) > 3

    crashed = breaking_cluster()
    crashed_bonds = BondForces(crashed)
    checkpoint = tmp_path / "cut" / "checkpoint.npz"
    saved = tmp_path / "checkpoint_at_250.npz"

    def crash_at_380(engine):
        if engine.state.step == 251:          # the stop test runs before the output of its step
            shutil.copy(checkpoint, saved)
        return engine.state.step == 380

    Engine(crashed, [crashed_bonds], dt).run(
        600, output=RunOutput(tmp_path / "cut", series_every=50, checkpoint_every=250, bonds=crashed_bonds),
        stop=crash_at_380)
    assert read_series(tmp_path / "cut")["step"].max() == 350
    shutil.copy(saved, checkpoint)        # a hard crash never wrote the final checkpoint

    state, histories, time_step = load_checkpoint(checkpoint)
    assert state.step == 250
    resumed_bonds = BondForces(state)
    Engine(state, [resumed_bonds], time_step, histories=histories).run(
        350, output=RunOutput(tmp_path / "cut", series_every=50, bonds=resumed_bonds))

    np.testing.assert_array_equal(state.positions, reference.positions)
    np.testing.assert_array_equal(state.bond_alpha_forces, reference.bond_alpha_forces)
    np.testing.assert_array_equal(state.bond_intact, reference.bond_intact)
    assert resumed_bonds.break_events == bonds.break_events
    full, cut = read_series(tmp_path / "full"), read_series(tmp_path / "cut")
    for name in full:
        np.testing.assert_array_equal(cut[name], full[name])
    assert read_breakage_log(tmp_path / "cut") == read_breakage_log(tmp_path / "full")
    assert len(read_breakage_log(tmp_path / "full")) == len(bonds.break_events)


def test_vtu_snapshot_holds_particles_and_bonds(tmp_path):
    state = breaking_cluster()
    state.bond_intact[:3] = False
    state.bond_break_mode[:3] = 2
    write_vtu(tmp_path / "s.vtu", state)
    mesh = meshio.read(tmp_path / "s.vtu")
    np.testing.assert_allclose(mesh.points, state.positions)
    np.testing.assert_allclose(mesh.point_data["radius"], state.radii)
    lines = mesh.cells_dict["line"]
    np.testing.assert_array_equal(lines, state.bonds)
    intact = mesh.cell_data_dict["intact"]["line"]
    np.testing.assert_array_equal(intact, state.bond_intact.astype(float))
    assert mesh.cell_data_dict["break_mode"]["line"][:3].tolist() == [2.0, 2.0, 2.0]


def test_resume_with_contacts_and_a_wall_is_bit_identical(tmp_path):
    """The checkpoint carries the contact and wall histories (δ_t, wall record) too."""
    from dynamics.contacts import ContactParameters, HertzMindlinContacts
    from dynamics.integrate import Gravity
    from dynamics.walls import PlaneWall

    def scene(state=None):
        if state is None:
            state = bonded_cluster(3, seed=3)
            state.velocities[:, 2] = -1.0
        floor = float((bonded_cluster(3, seed=3).positions[:, 2] - 0.5e-3).min()) - 2e-5
        wall = PlaneWall((0, 0, floor), (0, 0, 1), name="floor", youngs_modulus=200e9, poisson_ratio=0.3)
        return state, [BondForces(state), HertzMindlinContacts(ContactParameters(0.5, 0.5, 0.0)), wall, Gravity()]

    state, components = scene()
    engine = Engine(state, components, None)
    engine.run(3000)
    assert components[2].record["contacts"].max() > 0          # the cluster did hit the floor
    first, first_components = scene()
    Engine(first, first_components, engine.time_step).run(1500, output=RunOutput(tmp_path, bonds=first_components[0]))
    saved, histories, time_step = load_checkpoint(tmp_path / "checkpoint.npz")
    saved, resumed_components = scene(saved)
    Engine(saved, resumed_components, time_step, histories=histories).run(1500)
    np.testing.assert_array_equal(saved.positions, state.positions)
    np.testing.assert_array_equal(saved.velocities, state.velocities)
    np.testing.assert_array_equal(resumed_components[2].record["force"], components[2].record["force"])


def test_a_resumed_run_sums_its_bond_loads_in_the_order_it_started_with(tmp_path):
    """The slice count of the bond accumulators sets the order of the sums (it follows the machine's
    core count by default). A run started with 3 slices and resumed where the default is another
    count still equals the uninterrupted 3-slice run bit for bit."""
    def run(slices, steps, state=None, histories=None, dt=None):
        state = breaking_cluster() if state is None else state
        dt = 0.2 * gershgorin_time_step(state) if dt is None else dt
        bonds = BondForces(state, parallel=False, slices=slices)
        engine = Engine(state, [bonds], dt, histories=histories)
        engine.run(steps, output=RunOutput(tmp_path / f"run_{slices}_{steps}", series_every=50, bonds=bonds))
        return state, engine

    three, _ = run(3, 600)
    two, _ = run(2, 600)
    assert not np.array_equal(three.positions, two.positions)       # the order shows in the last bits
    run(3, 250)
    state, histories, dt = load_checkpoint(tmp_path / "run_3_250" / "checkpoint.npz")
    resumed, _ = run(None, 350, state, histories, dt)                 # the default count here
    np.testing.assert_array_equal(resumed.positions, three.positions)
    np.testing.assert_array_equal(resumed.bond_intact, three.bond_intact)
