"""Verification family D-impacts: single impacts against Hertz theory (Chung & Ooi 2011 tests 1–4).

Cases (after Chung & Ooi, Granular Matter 13 (2011) 643–656; the material data are
documented inputs, and the references are the closed forms that benchmark itself uses):

1. elastic normal impact of two identical spheres (glass, limestone): contact duration
   t_c = c (m*²/(r* E*² v))^{1/5}, c = 2 (15/16)^{2/5} √π Γ(7/5)/Γ(9/10) ≈ 2.868, peak
   force F_max = 4/3 E* √r* δ_max^{3/2}, δ_max = (15 m* v²/(16 E* √r*))^{2/5};
2. normal impact of a sphere on a rigid plane with restitution e: rebound ratio = e
   (Al alloy, Mg alloy for the elastic t_c, F_max rows);
3. oblique impact of a sphere on a rigid plane at a constant speed and several angles
   (Al oxide): in gross sliding, v_t0/v_n0 ≥ 7/2 μ (1+e), the rigid-body impulse theory
   gives Δv_t = μ (1+e) v_n0 and ω r = 5/2 μ (1+e) v_n0; in the sticking regime the
   reference is an independent adaptive (scipy RK45) integration of the same contact law;
4. oblique impact at a constant normal and varying tangential speed (Al alloy, nylon):
   the same two references across the stick → slide transition.

Oblique cases use e = 1 (no damping) so the sliding cap μ|F_n| is exactly μ F_Hertz and
the ODE reference is the plain Hertz–Mindlin system.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from bondframe.verify.rows import FamilyReport, Row, stopwatch

from ..engine import Engine
from ..contacts import ContactParameters, HertzMindlinContacts, effective_shear_modulus, effective_youngs_modulus
from ..state import State
from ..walls import PlaneWall

#: documented inputs (SI) of the Chung & Ooi (2011) benchmark materials
MATERIALS = {
    "glass": dict(youngs_modulus=4.8e10, poisson_ratio=0.20, density=2800.0, radius=0.010),
    "limestone": dict(youngs_modulus=2.0e10, poisson_ratio=0.25, density=2500.0, radius=0.010),
    "aluminium alloy": dict(youngs_modulus=7.0e10, poisson_ratio=0.33, density=2700.0, radius=0.10),
    "magnesium alloy": dict(youngs_modulus=4.0e10, poisson_ratio=0.35, density=1800.0, radius=0.10),
    "aluminium oxide": dict(youngs_modulus=3.8e11, poisson_ratio=0.23, density=4000.0, radius=0.00255),
    "nylon": dict(youngs_modulus=2.5e9, poisson_ratio=0.40, density=1000.0, radius=0.10),
}

HERTZ_DURATION_CONSTANT = 2.0 * (15.0 / 16.0) ** 0.4 * math.sqrt(math.pi) * math.gamma(1.4) / math.gamma(0.9)


def hertz_peak_overlap(mass_star, radius_star, youngs_star, speed):
    """δ_max = (15 m* v²/(16 E* √r*))^{2/5} in m (elastic Hertz impact at approach speed v)."""
    return (15.0 * mass_star * speed**2 / (16.0 * youngs_star * math.sqrt(radius_star))) ** 0.4


def hertz_peak_force(mass_star, radius_star, youngs_star, speed):
    """F_max = 4/3 E* √r* δ_max^{3/2} in N."""
    return 4.0 / 3.0 * youngs_star * math.sqrt(radius_star) * hertz_peak_overlap(
        mass_star, radius_star, youngs_star, speed) ** 1.5


def hertz_contact_time(mass_star, radius_star, youngs_star, speed):
    """t_c = 2.868 (m*²/(r* E*² v))^{1/5} in s (elastic Hertz impact)."""
    return HERTZ_DURATION_CONSTANT * (mass_star**2 / (radius_star * youngs_star**2 * speed)) ** 0.2


def sliding_impulse_theory(normal_speed, tangential_speed, friction, restitution):
    """Rigid-body oblique impact of a solid sphere on a plane (no initial spin).

    Returns (Δv_t, ω r, sliding) in m/s: in gross sliding (v_t0 ≥ 7/2 μ (1+e) v_n0)
    Δv_t = μ (1+e) v_n0 and ω r = 5/2 Δv_t; otherwise the sphere ends rolling:
    Δv_t = 2/7 v_t0, ω r = 5/7 v_t0 (no tangential elasticity).
    """
    sliding = tangential_speed >= 3.5 * friction * (1.0 + restitution) * normal_speed
    change = friction * (1.0 + restitution) * normal_speed if sliding else 2.0 / 7.0 * tangential_speed
    return change, 2.5 * change, sliding


def advance(state, components, dt, steps, observe=None):
    """Run up to ``steps`` velocity-Verlet steps of the engine; ``observe(state)`` after each, True stops."""
    engine = Engine(state, components, dt)
    for _ in range(steps):
        engine.step()
        if observe is not None and observe(state):
            break
    return state


def _crossing_time(times, overlaps, index):
    """Time where the overlap crosses zero between samples index and index + 1 (linear)."""
    d0, d1 = overlaps[index], overlaps[index + 1]
    return times[index] + (times[index + 1] - times[index]) * d0 / (d0 - d1)


def _run_impact(state, components, dt, steps_per_contact, overlap_of, normal_force_of):
    """Run until the bodies separate; returns (measured contact duration s, peak normal force N)."""
    times, overlaps, forces = [state.time], [overlap_of(state)], [0.0]

    def observe(s):
        times.append(s.time)
        overlaps.append(overlap_of(s))
        forces.append(normal_force_of())
        return overlaps[-1] <= 0.0 < max(overlaps)

    advance(state, components, dt, 20 * steps_per_contact, observe)
    overlaps = np.array(overlaps)
    if overlaps[-1] > 0 or not np.any(overlaps > 0):
        raise RuntimeError(f"impact did not end within {20 * steps_per_contact} steps")
    inside = np.flatnonzero(overlaps > 0)
    duration = _crossing_time(times, overlaps, inside[-1]) - _crossing_time(times, overlaps, inside[0] - 1)
    return duration, float(np.max(forces))


def normal_sphere_impact(material, speed, steps_per_contact=1000, restitution=1.0):
    """Two identical spheres, approach speed v (m/s): (t_c, F_max, rebound ratio, (Hertz t_c, Hertz F_max))."""
    m = MATERIALS[material]
    r = m["radius"]
    state = State.from_particles([[0, 0, 0], [2 * r * (1 + 1e-9), 0, 0]], r, m["density"], m["youngs_modulus"],
                                 m["poisson_ratio"], velocities=[[0.5 * speed, 0, 0], [-0.5 * speed, 0, 0]])
    mass_star = 0.5 * state.masses[0]
    radius_star = 0.5 * r
    youngs_star = float(effective_youngs_modulus(m["youngs_modulus"], m["poisson_ratio"],
                                                 m["youngs_modulus"], m["poisson_ratio"]))
    duration = hertz_contact_time(mass_star, radius_star, youngs_star, speed)
    contacts = HertzMindlinContacts(ContactParameters(restitution=restitution, sliding_friction=0.0), skin=0.1 * r)

    def normal_force():
        return float(np.sum(contacts.snapshot().normal_forces))

    measured_duration, peak = _run_impact(state, [contacts], duration / steps_per_contact, steps_per_contact,
                                          lambda s: 2 * r - (s.positions[1, 0] - s.positions[0, 0]), normal_force)
    rebound = (state.velocities[1, 0] - state.velocities[0, 0]) / speed
    return measured_duration, peak, rebound, (duration, hertz_peak_force(mass_star, radius_star, youngs_star, speed))


def wall_impact(material, normal_speed, tangential_speed=0.0, restitution=1.0, friction=0.0,
                steps_per_contact=1000):
    """Sphere hitting a rigid plane z = 0: dict of rebound ratio, Δv_t and ω r (m/s), t_c, F_max and theory."""
    m = MATERIALS[material]
    r = m["radius"]
    state = State.from_particles([[0, 0, r * (1 + 1e-9)]], r, m["density"], m["youngs_modulus"], m["poisson_ratio"],
                                 velocities=[[tangential_speed, 0, -normal_speed]])
    youngs_star = float(effective_youngs_modulus(m["youngs_modulus"], m["poisson_ratio"], np.inf, 0.0))
    mass = float(state.masses[0])
    duration = hertz_contact_time(mass, r, youngs_star, normal_speed)
    wall = PlaneWall([0, 0, 0], [0, 0, 1], restitution=restitution, sliding_friction=friction)
    measured_duration, peak = _run_impact(state, [wall], duration / steps_per_contact, steps_per_contact,
                                          lambda s: r - s.positions[0, 2], lambda: wall.normal_force)
    return dict(rebound=state.velocities[0, 2] / normal_speed,
                tangential_change=tangential_speed - state.velocities[0, 0],
                spin_speed=state.angular_velocities[0, 1] * r,
                duration=measured_duration, peak_force=peak,
                theory_duration=duration, theory_peak_force=hertz_peak_force(mass, r, youngs_star, normal_speed))


def oblique_wall_reference(material, normal_speed, tangential_speed, friction):
    """Independent reference: scipy RK45 integration of the undamped Hertz–Mindlin sphere–plane system.

    Unknowns: overlap δ, its rate, tangential displacement δ_t, tangential velocity, spin ω.
    Stick while |δ_t| < μ E* δ/(6 G*) (that is S_t |δ_t| < μ F_n); in slip δ_t follows the cap.
    Returns (Δv_t, ω r) in m/s.
    """
    from scipy.integrate import solve_ivp

    m = MATERIALS[material]
    r = m["radius"]
    mass = m["density"] * 4.0 / 3.0 * math.pi * r**3
    inertia = 0.4 * mass * r**2
    youngs_star = float(effective_youngs_modulus(m["youngs_modulus"], m["poisson_ratio"], np.inf, 0.0))
    shear_star = float(effective_shear_modulus(m["youngs_modulus"], m["poisson_ratio"], np.inf, 0.0))
    cap_per_overlap = friction * youngs_star / (6.0 * shear_star)

    def rhs(_, y):
        overlap, overlap_rate, displacement, velocity, spin = y
        overlap = max(overlap, 0.0)
        root = math.sqrt(r * overlap)
        lever = r - overlap
        slip_velocity = velocity - lever * spin          # particle contact point along x (spin about +y)
        cap = cap_per_overlap * overlap
        if displacement > 0 and displacement >= cap:
            displacement_rate = min(slip_velocity, cap_per_overlap * overlap_rate)
        elif displacement < 0 and -displacement >= cap:
            displacement_rate = max(slip_velocity, -cap_per_overlap * overlap_rate)
        else:
            displacement_rate = slip_velocity
        tangential_force = -8.0 * shear_star * root * min(max(displacement, -cap), cap)
        normal_force = 4.0 / 3.0 * youngs_star * root * overlap
        return [overlap_rate, -normal_force / mass, displacement_rate, tangential_force / mass,
                -lever * tangential_force / inertia]

    def separated(_, y):
        return y[0]
    separated.terminal = True
    separated.direction = -1
    duration = hertz_contact_time(mass, r, youngs_star, normal_speed)
    y0 = [1e-12 * r, normal_speed, 0.0, tangential_speed, 0.0]
    solution = solve_ivp(rhs, (0, 3 * duration), y0, events=separated, rtol=1e-10, atol=1e-14,
                         max_step=duration / 200)
    final = solution.y[:, -1]
    return tangential_speed - final[3], final[4] * r


def run(output_dir, quick=False) -> FamilyReport:
    """Run the impact family; write the error-vs-time-step plot into ``output_dir``."""
    output_dir = Path(output_dir)
    output_dir.mkdir(parents=True, exist_ok=True)
    report = FamilyReport(
        name="D-impacts", title="Single impacts: Hertz–Mindlin contacts (Chung & Ooi 2011 tests 1–4)",
        reference="Hertz impact theory (t_c, F_max), restitution e, rigid-body oblique impact "
                  "theory in gross sliding; scipy RK45 of the same contact law in the sticking regime",
        inputs={name: dict(values) for name, values in MATERIALS.items()})
    fine = 500 if quick else 2000
    tolerance = 0.01
    # test 1: two identical spheres
    for material, speed in (("glass", 10.0), ("limestone", 10.0)):
        with stopwatch() as elapsed:
            duration, peak, rebound, (theory_duration, theory_peak) = normal_sphere_impact(material, speed, fine)
        seconds = elapsed()
        case = f"test 1: two {material} spheres, v = {speed} m/s"
        report.rows += [
            Row(case, "contact duration", duration, theory_duration, seconds, tolerance, "s",
                "Hertz t_c = 2.868 (m*²/(r* E*² v))^1/5", size=fine),
            Row(case, "peak normal force", peak, theory_peak, seconds, tolerance, "N",
                "Hertz F_max = 4/3 E* √r* δ_max^3/2", size=fine),
            Row(case, "rebound velocity ratio", rebound, 1.0, seconds, tolerance, "",
                "elastic impact, e = 1", size=fine)]
    # test 2: sphere on a rigid plane, elastic and with restitution
    for material, speed in (("aluminium alloy", 0.2), ("magnesium alloy", 0.2)):
        with stopwatch() as elapsed:
            result = wall_impact(material, speed, steps_per_contact=fine)
        seconds = elapsed()
        case = f"test 2: {material} sphere on rigid plane, v = {speed} m/s"
        report.rows += [
            Row(case, "contact duration", result["duration"], result["theory_duration"], seconds, tolerance, "s",
                "Hertz t_c (wall r → ∞, m* = m)", size=fine),
            Row(case, "peak normal force", result["peak_force"], result["theory_peak_force"], seconds, tolerance,
                "N", "Hertz F_max", size=fine)]
    for restitution in ((0.5, 0.9) if quick else (0.1, 0.3, 0.5, 0.7, 0.9)):
        with stopwatch() as elapsed:
            result = wall_impact("aluminium alloy", 0.2, restitution=restitution, steps_per_contact=fine)
        report.rows.append(Row(f"test 2: aluminium alloy on plane, e = {restitution}", "rebound velocity ratio",
                               result["rebound"], restitution, elapsed(), tolerance, "", "input e (SPEC 3.4)",
                               size=fine))
    # tests 3 and 4: oblique impacts
    oblique = []
    angles = (10.0, 30.0, 60.0) if quick else (5.0, 10.0, 20.0, 30.0, 45.0, 60.0, 75.0)
    speed = 3.9
    for angle in angles:
        normal_speed = speed * math.cos(math.radians(angle))
        tangential_speed = speed * math.sin(math.radians(angle))
        oblique.append((f"test 3: aluminium oxide, μ = 0.092, {angle:g}° incidence, |v| = 3.9 m/s",
                        "aluminium oxide", normal_speed, tangential_speed, 0.092))
    for tangential_speed in ((1.0, 10.0) if quick else (0.5, 1.0, 2.0, 5.0, 10.0, 20.0)):
        for material, friction in (("aluminium alloy", 0.4), ("nylon", 0.4)):
            oblique.append((f"test 4: {material}, μ = {friction}, v_n = 5 m/s, v_t = {tangential_speed} m/s",
                            material, 5.0, tangential_speed, friction))
    for case, material, normal_speed, tangential_speed, friction in oblique:
        with stopwatch() as elapsed:
            result = wall_impact(material, normal_speed, tangential_speed, 1.0, friction, fine)
        seconds = elapsed()
        change, spin_speed, sliding = sliding_impulse_theory(normal_speed, tangential_speed, friction, 1.0)
        ode_change, ode_spin_speed = oblique_wall_reference(material, normal_speed, tangential_speed, friction)
        ode = "scipy RK45 of the Hertz–Mindlin sphere–plane equations"
        regime = "gross sliding" if sliding else "rigid-body criterion: sticking"
        report.rows += [
            Row(case, "rebound spin ω r", result["spin_speed"], ode_spin_speed, seconds, tolerance, "m/s", ode,
                regime, size=fine),
            Row(case, "tangential velocity change Δv_t", result["tangential_change"], ode_change, seconds,
                tolerance, "m/s", ode, regime, size=fine)]
        if sliding:
            report.rows += [
                Row(case, "tangential velocity change Δv_t", result["tangential_change"], change, seconds, tolerance,
                    "m/s", "rigid-body impulse theory Δv_t = μ(1+e) v_n0", regime, size=fine),
                Row(case, "rebound spin ω r", result["spin_speed"], spin_speed, seconds, None, "m/s",
                    "rigid-body impulse theory ω r = 5/2 μ(1+e) v_n0",
                    "reported only: the code's lever arm is r − δ, the theory's r", size=fine)]
    report.figures.append(_time_step_study(output_dir, quick))
    report.remarks += [
        "Integrated by dynamics.engine.Engine (velocity Verlet) with its kinetic-energy blow-up check off: "
        "a head-on impact brings the kinetic energy to ~0 and back, which that check mistakes for a blow-up.",
        "Restitution converges at first order in Δt (the damping force sees the half-step velocity); "
        "t_c and F_max at second order (figure).",
        "In the sticking regime the rigid-body value Δv_t = 2/7 v_t0 is not a reference: tangential elasticity "
        "(Mindlin stiffness) makes the contact point spring back; the ODE of the same law is used instead.",
        "Oblique cases use e = 1; rigid-body theory neglects the lever arm r − δ used by the code (~δ/r).",
        "Material data in MATERIALS are the benchmark's inputs as recalled, not re-checked against the paper; "
        "the references are closed forms (and an ODE of the same law), not the paper's published curves.",
    ]
    return report


def _time_step_study(output_dir, quick):
    """Relative error of t_c, F_max and e (glass spheres / plane) against Δt/t_c; returns the PNG path."""
    import matplotlib
    import matplotlib.ticker

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    resolutions = (25, 50, 100, 200) if quick else (25, 50, 100, 200, 400, 800)
    errors = {"contact duration": [], "peak force": [], "restitution e = 0.5": []}
    for steps in resolutions:
        duration, peak, _, (theory_duration, theory_peak) = normal_sphere_impact("glass", 10.0, steps)
        errors["contact duration"].append(abs(duration / theory_duration - 1))
        errors["peak force"].append(abs(peak / theory_peak - 1))
        errors["restitution e = 0.5"].append(
            abs(wall_impact("glass", 1.0, restitution=0.5, steps_per_contact=steps)["rebound"] / 0.5 - 1))
    figure, axes = plt.subplots(figsize=(5, 3.6))
    ratios = 1.0 / np.array(resolutions)
    for label, values in errors.items():
        axes.loglog(ratios, np.maximum(values, 1e-16), "o-", label=label)
    anchor = errors["peak force"][-1]
    axes.loglog(ratios, anchor * (ratios / ratios[-1]) ** 2, "k:", label="∝ Δt²")
    axes.loglog(ratios, errors["restitution e = 0.5"][-1] * ratios / ratios[-1], "k--", label="∝ Δt")
    axes.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
    axes.set_xlabel("Δt / t_c")
    axes.set_ylabel("relative error")
    axes.set_title("D-impacts: error against time step")
    axes.legend(fontsize=8)
    figure.tight_layout()
    path = output_dir / "D-impacts_error_vs_time_step.png"
    figure.savefig(path, dpi=120)
    plt.close(figure)
    return path
