"""Stop rules of the laboratory tests: engine ``stop`` callables that keep their state in the checkpoint."""
from __future__ import annotations

import numpy as np

from ..output import histories_of
from .measures import peak_record


#: The parts of a rig whose state a stop rule keeps in the checkpoint: the actuators' work
#: (``rate.ActuatorWork``, every quasi-static test) and the adaptive rate (``rate.AdaptiveRate``).
RIG_PARTS = ("work", "rate")


def rig_parts_history(rig) -> dict:
    """The checkpoint entries ``work/…``, ``rate/…`` of the ``RIG_PARTS`` the rig has."""
    history = {}
    for name in RIG_PARTS:
        part = getattr(rig, name, None)
        if part is not None:
            history.update({f"{name}/{key}": value for key, value in part.get_history().items()})
    return history


def set_rig_parts_history(rig, history):
    """Inverse of ``rig_parts_history`` (from a checkpoint's stop history)."""
    for name in RIG_PARTS:
        part = getattr(rig, name, None)
        saved = histories_of(history, name)
        if part is not None and saved:
            part.set_history(saved)


class DescendingBranchStop:
    """Stops a platen test on the descending branch: σ ≤ ``stop_stress_fraction`` f_c′ or
    ε ≥ ``stop_strain_factor`` ε_c (both only once σ has dropped below the peak), or at ``max_strain``.

    Every ``every`` steps it measures ε and σ on the rig, keeps the peak (value, strain, and the
    bond and contact state there for the pictures), writes the snapshots asked for at given
    strains, updates the progress bar and checks the end criteria. ``fraction``, ``factor`` and
    ``max_strain`` replace the scene's ``stop_stress_fraction``, ``stop_strain_factor`` and
    ``max_strain`` (a test with its own end rule, e.g. direct tension). A rig with ``work`` (the
    actuators' work, ``rate.ActuatorWork``) has it kept in the checkpoint here, and one with a ``rate``
    (``rate.AdaptiveRate``) has it choose the platen speed at every sample, after the peak is updated.
    """

    def __init__(self, rig, every, progress=None, snapshot_strains=(), on_snapshot=None, *, fraction=None,
                 factor=None, max_strain=None):
        self.rig, self.every, self.progress = rig, max(1, int(every)), progress
        p = rig.parameters
        self.fraction = p.stop_stress_fraction if fraction is None else float(fraction)
        self.factor = p.stop_strain_factor if factor is None else float(factor)
        self.max_strain = p.max_strain if max_strain is None else float(max_strain)
        self.peak_stress, self.peak_strain, self.peak_state = 0.0, 0.0, None
        self.pending_snapshots = sorted(float(s) for s in snapshot_strains)
        self.on_snapshot = on_snapshot
        self.reason = None
        self.last = (0.0, 0.0)

    def peak_values(self) -> dict:
        """The peak's values kept beside its record in ``peak_state.npz``."""
        return {"peak_stress_pa": self.peak_stress, "peak_strain": self.peak_strain}

    def get_history(self) -> dict:
        """What a checkpoint keeps: the peak (and its record), pending snapshots, the end reason."""
        history = {"peak_stress_pa": np.array(self.peak_stress), "peak_strain": np.array(self.peak_strain),
                   "last": np.array(self.last, float), "pending_snapshots": np.array(self.pending_snapshots, float),
                   "reason": np.array(self.reason or "")}
        history.update({f"peak_state/{key}": value for key, value in (self.peak_state or {}).items()})
        history.update(rig_parts_history(self.rig))
        return history

    def set_history(self, history: dict):
        """Inverse of ``get_history`` (from a checkpoint)."""
        self.peak_stress, self.peak_strain = float(history["peak_stress_pa"]), float(history["peak_strain"])
        self.last = tuple(float(v) for v in history["last"])
        self.pending_snapshots = [float(v) for v in history["pending_snapshots"]]
        self.reason = str(history["reason"]) or None
        self.peak_state = {key: np.array(value) for key, value in histories_of(history, "peak_state").items()} or None
        set_rig_parts_history(self.rig, history)

    def __call__(self, engine) -> bool:
        if engine.state.step % self.every:
            return False
        strain, stress = self.rig.strain(), self.rig.stress()
        self.last = (strain, stress)
        if stress > self.peak_stress:
            self.peak_stress, self.peak_strain = stress, strain
            self.peak_state = peak_record(engine.state, self.rig.contacts)
        rate = getattr(self.rig, "rate", None)
        if rate is not None:
            rate.update(engine.state, stress, self.peak_stress, strain, self.peak_strain)
        while self.pending_snapshots and strain >= self.pending_snapshots[0]:
            level = self.pending_snapshots.pop(0)
            if self.on_snapshot is not None:
                self.on_snapshot(engine.state, level)
        if self.progress is not None:
            self.progress.n = min(strain, self.progress.total)
            self.progress.set_postfix_str(f"σ={stress / 1e6:.2f} MPa  broken={int(np.count_nonzero(~engine.state.bond_intact))}",
                                          refresh=False)
            self.progress.refresh()
        descending = stress < self.peak_stress and strain > self.peak_strain
        if descending and stress <= self.fraction * self.peak_stress:
            self.reason = f"stress fell to {self.fraction:g} of the peak"
        elif descending and strain >= self.factor * self.peak_strain:
            self.reason = f"strain reached {self.factor:g} × the strain at the peak"
        elif strain >= self.max_strain:
            self.reason = f"strain reached max_strain = {self.max_strain:g}"
        return self.reason is not None
