"""Single-bond breakage in tension, compression and shear (SPEC 1, 3.3, 7).

One bond (SPEC S1 geometry: L = 0.02 m, r_b = 0.005 m, E = 70.2 GPa, ν = 0.35),
particle A held, particle B driven at constant velocity. Closed forms of the
stress at time t: tension/compression σ = E v t / L (B moving along the bond);
torsion (shear criterion) τ = |M_x| r/(2I) = G Ω t r / L (B spinning about the bond
axis). The bond must break in the step where the stress first exceeds its
strength: the stress at breakage lies within one step's increment above it, and
the recorded mode is the one driven.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from bondframe.element import bond_stresses
from bondframe.section import shear_modulus
from bondframe.verify.rows import FamilyReport, Row, stopwatch

from ..bonds import BondForces, attach_bonds, bond_end_forces
from ..engine import Engine
from ..state import BREAK_MODES, State
from ..timestep import exact_time_step

SINGLE_BOND = {"length": 0.02, "radius": 0.005, "youngs_modulus": 70.2e9, "poisson_ratio": 0.35,
               "density": 2700.0, "strength": 50e6}


#: The strength is reached after N = 400.37 increments, so the bond breaks in step 401 with a
#: stress ⌈N⌉ − N = 0.63 increments above its strength.
STEPS_TO_BREAK = 400.37
EXCESS = np.ceil(STEPS_TO_BREAK) - STEPS_TO_BREAK


def single_bond_breakage(mode, axis=(1.0, 0.0, 0.0), strength=SINGLE_BOND["strength"],
                         steps_to_break=STEPS_TO_BREAK):
    """Drive one bond to failure; returns (stress at break, strength, one-step increment,
    break time, predicted break time, mode name, seconds, break events)."""
    p = SINGLE_BOND
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    with stopwatch() as elapsed:
        positions = np.stack([np.zeros(3), p["length"] * axis])
        state = State.from_particles(positions, p["radius"], p["density"], p["youngs_modulus"], p["poisson_ratio"])
        high = 1e3 * strength
        strengths = {"tension": (strength, high, high), "compression": (high, strength, high),
                     "shear": (high, high, strength)}[mode]
        attach_bonds(state, [[0, 1]], p["youngs_modulus"], p["poisson_ratio"], radius=p["radius"],
                     strengths=np.array([strengths]))
        time_step = 0.5 * exact_time_step(state)
        state.fixed[:] = True
        if mode == "shear":
            rate = shear_modulus(p["youngs_modulus"], p["poisson_ratio"]) * p["radius"] / p["length"]  # τ per rad
            spin = strength / (rate * steps_to_break * time_step)
            state.prescribed_velocity[1, 3:] = spin * axis
            stress_rate = rate * spin
        else:
            speed = strength * p["length"] / (p["youngs_modulus"] * steps_to_break * time_step)
            sign = 1.0 if mode == "tension" else -1.0
            state.prescribed_velocity[1, :3] = sign * speed * axis
            stress_rate = p["youngs_modulus"] * speed / p["length"]
        bonds = BondForces(state)
        engine = Engine(state, [bonds], time_step)
        engine.run(int(2 * steps_to_break), stop=lambda e: not e.state.bond_intact[0])
        stresses = bond_stresses(bond_end_forces(state), state.bond_radii)
        stress = {"tension": stresses.tensile, "compression": stresses.compressive, "shear": stresses.shear}[mode][0]
        recorded = BREAK_MODES[int(state.bond_break_mode[0])]
    return (float(stress), strength, stress_rate * time_step, float(state.bond_break_time[0]),
            strength / stress_rate, recorded, elapsed(), bonds.break_events)


def run(output_dir, quick=False) -> FamilyReport:
    """Tension, compression and torsion-shear breakage of one bond, along X, Z and an oblique axis."""
    Path(output_dir).mkdir(parents=True, exist_ok=True)
    report = FamilyReport(name="D-breakage", title="Single-bond breakage within one step",
                          reference="σ = E v t/L (axial), τ = G Ω t r/L (torsion); break in the first step "
                                    "with stress > strength", inputs=dict(SINGLE_BOND))
    axes = ((1.0, 0.0, 0.0),) if quick else ((1.0, 0.0, 0.0), (0.0, 0.0, 1.0), (1.0, -2.0, 0.5))
    for axis in axes:
        for mode in ("tension", "compression", "shear"):
            stress, strength, increment, time, predicted, recorded, seconds, _ = single_bond_breakage(mode, axis)
            case = f"{mode}, bond along {axis}"
            report.rows.append(Row(case, "stress at break − strength, in steps' increments",
                                   (stress - strength) / increment, EXCESS, seconds, tolerance=1e-6,
                                   reference_source="⌈N⌉ − N, N = strength / increment",
                                   remark=f"stress {stress:.6e} Pa, strength {strength:.6e} Pa, mode {recorded}"))
            report.rows.append(Row(case, "break time", time, predicted, seconds,
                                   tolerance=1.0 / STEPS_TO_BREAK, unit="s", reference_source="strength / stress rate"))
            report.rows.append(Row(case, f"mode recorded is {mode}", float(recorded == mode), 1.0, 0.0, tolerance=0.0))
    return report
