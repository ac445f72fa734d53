"""The rig of the single-shear test: the support face, the clamped base, the pulled grip, and
the measurements (load, reaction, slip, strip displacements) and the stop rule.

The loaded end is x = +L_x/2: the x-translation of the concrete particles touching that face
is held (the support plate; a plane wall would also push the strip), the z-translation of those
touching the bottom face is held (the prism is clamped to its base), and the grip rows of the
strip beyond the prism move at the constant pull speed v along +x (all their other DOFs held).

- P = −Σ F_x over the grip particles (the engine's resultant there is minus the reaction);
- the support reaction Σ F_x over the held face (≈ P when the test is quasi-static);
- the slip s at the loaded edge of the bonded zone (x_b = L_x/2 − unbonded length): the mean
  x-displacement of the two strip rows either side of x_b minus that of the concrete
  top-layer particles within one particle diameter of x_b under the strip;
- the quasi-static indicator q = E_k/W (``rate.ActuatorWork``), W the work of the grip, the
  trapezoid of P over the grip travel summed over the samples (the held support face and base
  stand still; E_k includes the grip's own ½ m v²);
- every strip row's mean x-displacement (columns ``strip_u_K``).
"""
from __future__ import annotations

import numpy as np

from ...integrate import kinetic_energy
from ...output import histories_of
from ..measures import peak_record
from ..rate import ActuatorWork
from ..stops import rig_parts_history, set_rig_parts_history
from .geometry import FrpShearGeometry, strip_positions


def rig_layout(state, g: FrpShearGeometry, first_strip_particle) -> dict:
    """Particle sets of the test (JSON-friendly): strip rows, grip, support face, base, the
    concrete surface at the loaded edge, and the row positions."""
    concrete = np.arange(first_strip_particle)
    x, z, r = state.positions[:, 0], state.positions[:, 2], state.radii
    _, row = strip_positions(g)
    strip_index = first_strip_particle + np.arange(len(row))
    built = g.built()
    n_rows = built["bonded_rows"] + built["unbonded_rows"] + g.grip_rows
    rows = [strip_index[row == k].tolist() for k in range(n_rows)]
    grip = strip_index[row >= built["bonded_rows"] + built["unbonded_rows"]]
    r_min = float(r[concrete].min())
    support = concrete[x[concrete] + r[concrete] >= 0.5 * g.prism_length_m - r_min]
    base = concrete[z[concrete] - r[concrete] <= r_min]
    d_mean = 2.0 * float(r[concrete].mean())
    x_b, half = g.loaded_edge_x, 0.5 * built["strip_width_m"]
    surface = concrete[(z[concrete] + r[concrete] >= g.prism_height_m - d_mean)
                       & (np.abs(x[concrete] - x_b) <= d_mean) & (np.abs(state.positions[concrete, 1]) <= half)]
    if len(surface) == 0:
        raise ValueError("no concrete particle lies under the loaded edge of the strip: make the prism finer or "
                         "the strip wider")
    return {"rows": rows, "row_x_m": [float(state.positions[k[0], 0]) for k in rows], "grip": grip.tolist(),
            "support": support.tolist(), "base": base.tolist(), "surface": surface.tolist(),
            "edge_rows": [built["bonded_rows"] - 1, built["bonded_rows"]], "first_strip_particle": int(first_strip_particle),
            "concrete_diameter_mean_m": d_mean}


def hold_supports(state, layout, pull_speed_m_s):
    """Support face: x held; base: z held; grip: all DOFs held, moving at +v along x."""
    state.fixed[layout["support"], 0] = True
    state.fixed[layout["base"], 2] = True
    grip = layout["grip"]
    state.fixed[grip, :] = True
    state.prescribed_velocity[grip, :] = 0.0
    state.prescribed_velocity[grip, 0] = pull_speed_m_s
    state.velocities[grip, 0] = pull_speed_m_s


class ShearRig:
    """Load, reaction, slip and strip displacements of the single-shear test, and the work of the
    grip (``work``, ``rate.ActuatorWork``)."""

    def __init__(self, state, layout, initial_positions):
        self.state, self.layout = state, layout
        self.x0 = np.asarray(initial_positions, float)[:, 0].copy()
        self.rows = [np.asarray(k, np.int64) for k in layout["rows"]]
        self.grip = np.asarray(layout["grip"], np.int64)
        self.support = np.asarray(layout["support"], np.int64)
        self.surface = np.asarray(layout["surface"], np.int64)
        self.edge = np.concatenate([self.rows[k] for k in layout["edge_rows"]])
        self.engine = None
        self.work = ActuatorWork((lambda: (self.load(), self.pull()),))

    def displacement(self, particles) -> float:
        return float(np.mean(self.state.positions[particles, 0] - self.x0[particles]))

    def pull(self) -> float:
        """Grip travel [m]."""
        return self.displacement(self.grip)

    def load(self) -> float:
        """P = −Σ F_x over the grip [N]."""
        return float(-np.sum(self.engine.forces[self.grip, 0]))

    def reaction(self) -> float:
        """Σ F_x over the support face [N] (the concrete pushing on the support)."""
        return float(np.sum(self.engine.forces[self.support, 0]))

    def slip(self) -> float:
        """Strip displacement at x_b minus that of the concrete surface there [m]."""
        return self.displacement(self.edge) - self.displacement(self.surface)

    def quantities(self, labels) -> dict:
        state = self.state
        columns = {"pull_m": lambda engine: self.pull(), "load_n": lambda engine: self.load(),
                   "support_reaction_n": lambda engine: self.reaction(), "slip_m": lambda engine: self.slip()}
        for name in sorted(set(labels.tolist())):
            chosen = labels == name
            columns[f"broken_{name}"] = lambda engine, chosen=chosen: int(np.count_nonzero(~state.bond_intact[chosen]))
        columns["kinetic_energy_j"] = lambda engine: kinetic_energy(state)
        columns["quasi_static_indicator"] = lambda engine: self.work.indicator(state)
        for k, row in enumerate(self.rows):
            columns[f"strip_u_{k:03d}"] = lambda engine, row=row: self.displacement(row)
        return columns


class PeakLoadStop:
    """Engine stop test: keeps the peak load (and the bond state there), updates the progress bar,
    ends the run once P has stayed at or below ``stop_load_fraction`` P_u after the peak for
    ``stop_travel_m`` of grip travel, or at ``max_pull_m``; keeps the grip's work (``rig.work``) in
    the checkpoint."""

    def __init__(self, rig: ShearRig, g: FrpShearGeometry, every, progress=None):
        self.rig, self.every, self.progress = rig, max(1, int(every)), progress
        self.fraction, self.max_pull, self.travel = g.stop_load_fraction, g.max_pull_m, g.stop_travel_m
        self.peak_load, self.peak_pull, self.peak_state, self.reason = 0.0, 0.0, None, None
        self.below_since = np.nan               #: grip travel at which P last fell to the fraction (NaN: above)

    def get_history(self) -> dict:
        history = {"peak_load_n": np.array(self.peak_load), "peak_pull_m": np.array(self.peak_pull),
                   "below_since_m": np.array(self.below_since), "reason": np.array(self.reason or "")}
        history.update({f"peak_state/{key}": value for key, value in (self.peak_state or {}).items()})
        history.update(rig_parts_history(self.rig))
        return history

    def set_history(self, history: dict):
        self.peak_load, self.peak_pull = float(history["peak_load_n"]), float(history["peak_pull_m"])
        self.below_since = float(history["below_since_m"])
        self.reason = str(history["reason"]) or None
        self.peak_state = {key: np.array(value) for key, value in histories_of(history, "peak_state").items()} or None
        set_rig_parts_history(self.rig, history)

    def __call__(self, engine) -> bool:
        if engine.state.step % self.every:
            return False
        load, pull = self.rig.load(), self.rig.pull()
        if load > self.peak_load:
            self.peak_load, self.peak_pull = load, pull
            self.peak_state = peak_record(engine.state)
        if self.progress is not None:
            self.progress.n = min(pull, self.progress.total)
            self.progress.set_postfix_str(f"P={load / 1e3:.3f} kN  P_u={self.peak_load / 1e3:.3f} kN  broken="
                                          f"{int(np.count_nonzero(~engine.state.bond_intact))}", refresh=False)
            self.progress.refresh()
        low = pull > self.peak_pull and self.peak_load > 0 and load <= self.fraction * self.peak_load
        if not low:
            self.below_since = np.nan
        elif np.isnan(self.below_since):
            self.below_since = pull
        if low and pull - self.below_since >= self.travel * (1 - 1e-9):
            self.reason = f"load stayed at or below {self.fraction:g} of the peak for {self.travel:g} m of travel"
        elif pull >= self.max_pull:
            self.reason = f"grip travel reached max_pull_m = {self.max_pull:g}"
        return self.reason is not None
