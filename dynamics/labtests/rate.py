"""The quasi-static indicator of the quasi-static laboratory tests and the adaptive loading rate it drives.

Indicator (a column of the ``series.csv`` of every quasi-static test, adaptive or not: the
platen tests (uniaxial, cube, Brazilian), direct tension, three-point bending, triaxial and
biaxial, FRP shear):

    q = E_k / W,

E_k the kinetic energy of all the particles (Σ ½ m V² + ½ I_p ω², the series' ``kinetic_energy_j``,
held particles included: the grips of the tension and FRP tests move with the specimen's own
particles) and W the work the test's actuators have done on the specimen since the start
(``ActuatorWork``), summed over the samples by the trapezoid rule,

    W += Σ_a ½ (F_a,prev + F_a) (s_a − s_a,prev),

F_a the force actuator a exerts on the specimen along its line of action and s_a its position
along that line: a platen or servo wall its normal force and the position of its plane along its
inward normal (``wall_actuator``; the walls move along their normals); a grip of held particles
its pull (minus the engine's resultant on them) and their mean position; the loading pin its load
and its travel; a face traction its force and the r²-weighted mean position of its particles.
Fixed supports do no work. A test is quasi-static while the particles' motion holds a vanishing
share of the energy put in: loading too fast shows in q through the stress waves the actuators
send and the energy the breaking bonds release faster than the specimen can settle. q is NaN
until the actuators have done work (W > 0). The impact test has no such column: a dropped sphere
is not loaded quasi-statically (its kinetic energy is the load), so E_k/W measures nothing there.

Adaptive rate (the platen tests, ``PlatenRig``; scene keys ``adaptive_rate_factor`` m_max and
``quasi_static_tolerance`` q_tol; m_max = 1, the default, is the constant rate ε̇ =
``strain_rate_per_s``, and nothing here acts).
The platens move at m times their base speed ε̇ h₀/2, m ∈ [1, m_max]: the base rate is the
slowest, the rate the results are checked against. At every sample (``DescendingBranchStop``)

    m ← clip(m q_tol / q, m/2, RISE m), then clipped to [1, m_max]

(m is proportional to the measured q in the steady state of a constant rate, so this aims at
q = q_tol, halving at most per sample and rising by at most ``RISE``; m holds while q is NaN);
and once the test is on its descending branch with σ < ``RELEASE`` f_c′ so far, m ← m_max: the
outputs f_c′, ε_c, E_c(0.4), ν_c(0.4) and the ascending curve are measured up to the peak, past
it the rate only decides where the test ends (the descending branch is then not quasi-static).
The samples stay ``sample_every`` steps apart, so a row of the series is up to m_max ×
``strain_per_sample`` of platen travel from the next; the step budget is that of the base rate.
"""
from __future__ import annotations

import numpy as np

from ..integrate import kinetic_energy

#: Largest rise of the rate factor from one sample to the next.
RISE = 1.25
#: Past the peak, once σ < RELEASE × the peak stress so far, the platens move at m_max.
RELEASE = 0.9


def quasi_static_indicator(kinetic_energy_j, work_j) -> float:
    """q = E_k / W; NaN while W ≤ 0."""
    return float(kinetic_energy_j / work_j) if work_j > 0 else float("nan")


def next_rate_factor(factor, indicator, tolerance, maximum, released=False) -> float:
    """The rule of the module docstring: the next m from the present m, q, q_tol, m_max, and whether
    the descending branch has released the bound."""
    if released:
        return float(maximum)
    if np.isnan(indicator):
        target = factor
    elif indicator <= 0.0:
        target = RISE * factor
    else:
        target = min(max(factor * tolerance / indicator, 0.5 * factor), RISE * factor)
    return float(min(max(target, 1.0), maximum))


class ActuatorWork:
    """W of the module docstring, updated at most once a step, at the first call of that step
    (``update``); the first call (the series' row at the start) sets where W counts from.

    ``actuators``: callables, each returning (F [N], s [m]) now: the force the actuator exerts on
    the specimen along its line of action and its position along that line (the forces and
    positions of the last force evaluation). ``legacy``: turns the ``last`` of a checkpoint written
    before the readings were kept as (F, s) (``platen_work``'s) into them; without it such a
    checkpoint is refused.
    """

    def __init__(self, actuators, legacy=None):
        self.actuators, self.legacy = tuple(actuators), legacy
        self.work = 0.0
        self.step = -1
        self.last = np.zeros(0)         #: (F_1 … F_n, s_1 … s_n) at the last update

    def update(self, step) -> float:
        """W [J] at ``step``."""
        if step != self.step:
            readings = [actuator() for actuator in self.actuators]
            now = np.array([force for force, _ in readings] + [position for _, position in readings], float)
            if self.last.size:
                n = len(readings)
                self.work += sum(0.5 * (now[a] + self.last[a]) * (now[n + a] - self.last[n + a]) for a in range(n))
            self.last, self.step = now, step
        return self.work

    def indicator(self, state) -> float:
        """q = E_k / W at the state's step."""
        return quasi_static_indicator(kinetic_energy(state), self.update(state.step))

    def get_history(self) -> dict:
        return {"work_j": np.array(self.work), "step": np.array(self.step), "readings": self.last.copy()}

    def set_history(self, history: dict):
        self.work, self.step = float(history["work_j"]), int(history["step"])
        if "readings" in history:
            self.last = np.asarray(history["readings"], float).copy()
        elif self.legacy is not None:
            self.last = self.legacy(np.asarray(history["last"], float))
        else:
            raise ValueError("the checkpoint's actuator work has no readings (F, s): it was written by an older "
                             "version that kept another layout; rerun the test from the start")


def wall_actuator(wall):
    """(F, s) of a plane wall moving along its normal n̂ (a platen, a servo wall): its normal
    force (the compressive force of its particles on it, ``normal_force``) and P·n̂ of its point P."""
    return lambda: (wall.normal_force, float(wall.point @ wall.normal))


def traction_actuator(traction, state):
    """(F, s) of a face traction (``servo.FaceTraction``): its force σ_t A along its direction d̂
    and the position along d̂ of its particles, weighted as it shares the force (Σ share_i P_i·d̂)."""
    return lambda: (traction.force,
                    float(traction.shares @ (state.positions[traction.particles] @ traction.direction)))


def platen_work(top, bottom) -> ActuatorWork:
    """W of two platen walls (``top`` pressed from above, ``bottom`` from below). A checkpoint of
    the platens' work from before the readings (F, s) kept (F_top, F_bottom, z_top, z_bottom):
    s_top = −z_top, s_bottom = z_bottom, so it resumes as it was written."""
    return ActuatorWork((wall_actuator(top), wall_actuator(bottom)),
                        legacy=lambda last: last * np.array([1.0, 1.0, -1.0, 1.0]))


class AdaptiveRate:
    """The adaptive rate of a ``PlatenRig`` (module docstring): ``update`` at every sample sets the
    platens' velocities to m times those they were made with."""

    def __init__(self, rig, maximum, tolerance):
        self.rig, self.maximum, self.tolerance = rig, float(maximum), float(tolerance)
        self.base = [wall.velocity.copy() for wall in rig.walls]
        self.factor = 1.0

    def apply(self, factor):
        self.factor = float(factor)
        for wall, base in zip(self.rig.walls, self.base):
            wall.velocity = self.factor * base

    def update(self, state, stress, peak_stress, strain, peak_strain):
        """Choose m from q at this sample (and the descending branch: σ below the peak at a larger strain)."""
        released = strain > peak_strain and stress < RELEASE * peak_stress
        self.apply(next_rate_factor(self.factor, self.rig.work.indicator(state), self.tolerance, self.maximum,
                                    released))

    def get_history(self) -> dict:
        return {"factor": np.array(self.factor)}

    def set_history(self, history: dict):
        self.apply(float(history["factor"]))
