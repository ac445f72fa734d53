"""Run output: time series, breakage log, VTU snapshots and checkpoints (SPEC 7).

Everything is written as it is produced (CSV rows appended and flushed), so an
interrupted run loses nothing: ``RunOutput`` checkpoints the whole ``State`` and
every component's history, and on resume cuts the CSV files back to the
checkpoint before appending again.
"""
from __future__ import annotations

import csv
import os
from pathlib import Path

import numpy as np

from .bonds import bond_end_forces
from .engine import max_speed
from .integrate import kinetic_energy
from .state import BREAK_MODES, State

#: Quantities a time series records unless told otherwise: name → f(engine).
DEFAULT_QUANTITIES = {
    "kinetic_energy": lambda engine: kinetic_energy(engine.state),
    "max_speed": lambda engine: max_speed(engine.state),
    "intact_bonds": lambda engine: int(engine.state.bond_intact.sum()),
}

BREAK_LOG_COLUMNS = ("time", "bond", "mode", "x", "y", "z")


def save_checkpoint(path, engine):
    """Write the state and all histories to ``path`` (npz), atomically (tmp file + rename)."""
    path = Path(path)
    arrays = {f"state/{k}": v for k, v in engine.state.as_arrays().items()}
    arrays.update({f"history/{k}": np.asarray(v) for k, v in engine.histories().items()})
    arrays["meta/time_step"] = np.array(engine.time_step)
    temporary = path.with_name(path.name + ".tmp.npz")
    np.savez(temporary, **arrays)
    os.replace(temporary, path)


def load_checkpoint(path):
    """``(state, histories, time_step)`` from ``save_checkpoint``; pass histories to ``Engine``."""
    with np.load(path) as data:
        state = State.from_arrays({k[6:]: data[k] for k in data.files if k.startswith("state/")})
        histories = {k[8:]: data[k] for k in data.files if k.startswith("history/")}
        time_step = float(data["meta/time_step"])
    return state, histories, time_step


def write_vtu(path, state):
    """Particles as vertices (radius, velocity, angular velocity) and bonds as lines
    (intact, break mode, tensile/compressive/shear stress [Pa]) in one VTU file (meshio)."""
    import meshio

    from bondframe.element import bond_stresses

    n, m = state.n_particles, state.n_bonds
    stresses = bond_stresses(bond_end_forces(state), state.bond_radii) if m else (np.zeros(0),) * 3
    cells = [("vertex", np.arange(n).reshape(-1, 1))]
    cell_data = {"intact": [np.ones(n)], "break_mode": [np.zeros(n)], "tensile_stress": [np.zeros(n)],
                 "compressive_stress": [np.zeros(n)], "shear_stress": [np.zeros(n)]}
    if m:
        cells.append(("line", state.bonds))
        for name, values in zip(("intact", "break_mode", "tensile_stress", "compressive_stress", "shear_stress"),
                                (state.bond_intact, state.bond_break_mode, *stresses)):
            cell_data[name].append(np.asarray(values, float))
    mesh = meshio.Mesh(state.positions, cells,
                       point_data={"radius": state.radii, "velocity": state.velocities,
                                   "angular_velocity": state.angular_velocities, "type_id": state.type_id},
                       cell_data=cell_data)
    mesh.write(path)


def _truncate_csv(path, keep):
    """Keep the header and the rows for which ``keep(row)`` is true."""
    with open(path, newline="") as handle:
        rows = list(csv.reader(handle))
    with open(path, "w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerows(rows[:1] + [row for row in rows[1:] if row and keep(row)])


class RunOutput:
    """Records a run into ``directory``: ``series.csv`` every ``series_every`` steps,
    ``breakage.csv`` as bonds break, ``snapshot_<step>.vtu`` every ``snapshot_every`` steps,
    ``checkpoint.npz`` every ``checkpoint_every`` steps and when the run ends or is interrupted.

    ``quantities``: name → f(engine) → number (default ``DEFAULT_QUANTITIES``);
    ``bonds``: the ``BondForces`` component whose ``break_events`` are logged.
    """

    def __init__(self, directory, quantities=None, series_every=100, snapshot_every=None,
                 checkpoint_every=None, bonds=None):
        self.directory = Path(directory)
        self.quantities = dict(DEFAULT_QUANTITIES if quantities is None else quantities)
        self.series_every = series_every
        self.snapshot_every = snapshot_every
        self.checkpoint_every = checkpoint_every
        self.bonds = bonds
        self._events_written = 0

    @property
    def checkpoint_path(self):
        return self.directory / "checkpoint.npz"

    def start(self, engine):
        """Open (or, when resuming, cut back to the checkpoint) the CSV files."""
        self.directory.mkdir(parents=True, exist_ok=True)
        state = engine.state
        series = self.directory / "series.csv"
        header = ["step", "time", *self.quantities]
        if series.exists():
            _truncate_csv(series, lambda row: int(row[0]) <= state.step)
        else:
            with open(series, "w", newline="") as handle:
                csv.writer(handle).writerow(header)
            self._write_series(engine)
        log = self.directory / "breakage.csv"
        if log.exists():
            _truncate_csv(log, lambda row: float(row[0]) <= state.time)
        else:
            with open(log, "w", newline="") as handle:
                csv.writer(handle).writerow(BREAK_LOG_COLUMNS)
        self._events_written = len(self.bonds.break_events) if self.bonds is not None else 0

    def _write_series(self, engine):
        row = [engine.state.step, repr(engine.state.time)] + [repr(f(engine)) for f in self.quantities.values()]
        with open(self.directory / "series.csv", "a", newline="") as handle:
            csv.writer(handle).writerow(row)

    def _write_events(self):
        if self.bonds is None or len(self.bonds.break_events) == self._events_written:
            return
        new = self.bonds.break_events[self._events_written:]
        with open(self.directory / "breakage.csv", "a", newline="") as handle:
            writer = csv.writer(handle)
            for time, bond, mode, x, y, z in new:
                writer.writerow([repr(time), bond, BREAK_MODES[mode], repr(x), repr(y), repr(z)])
        self._events_written += len(new)

    def after_step(self, engine):
        step = engine.state.step
        self._write_events()
        if self.series_every and step % self.series_every == 0:
            self._write_series(engine)
        if self.snapshot_every and step % self.snapshot_every == 0:
            write_vtu(self.directory / f"snapshot_{step:08d}.vtu", engine.state)
        if self.checkpoint_every and step % self.checkpoint_every == 0:
            save_checkpoint(self.checkpoint_path, engine)

    def flush(self, engine):
        """End of a run (also on an exception or Ctrl-C): log pending events, checkpoint."""
        self._write_events()
        save_checkpoint(self.checkpoint_path, engine)


def read_series(directory) -> dict:
    """``series.csv`` as {column: array}."""
    with open(Path(directory) / "series.csv", newline="") as handle:
        rows = list(csv.reader(handle))
    return {name: np.array([float(r[i]) for r in rows[1:]]) for i, name in enumerate(rows[0])}


def read_breakage_log(directory) -> list:
    """``breakage.csv`` as a list of (time, bond, mode name, x, y, z)."""
    with open(Path(directory) / "breakage.csv", newline="") as handle:
        rows = list(csv.reader(handle))[1:]
    return [(float(t), int(b), mode, float(x), float(y), float(z)) for t, b, mode, x, y, z in rows]
