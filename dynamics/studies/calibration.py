"""Calibration to a target concrete (SPEC 5): bond E_b and S_T for a target f_c′ and E_c(0.4).

With the packing (one seed), η = 1.1, λ = 1 and the non-bond parameters fixed
(``SPEC5_FIXED``), ν_b = 0.2, S_C = 5 S_T, S_S = S_T, ζ_C = 0 and ζ_T = ζ_S = 0.8, only E_b and
S_T remain:

1. E_b runs over a range → the linear fit through the origin E_b ≈ c₁ E_c(0.4);
2. S_T runs over a range at two E_b values E₁ < E₂ → quadratic fits f_c′ ≈ q_k(S_T);
3. inversion: E_b* = c₁ E_c,target; at E_b* the strength curve is interpolated linearly
   between the two, q(S_T) = (1 − w) q₁(S_T) + w q₂(S_T), w = (E_b* − E₁)/(E₂ − E₁), and
   S_T* is the root of q(S_T) = f_c′,target on the rising branch (in the fitted range when it
   has one there);
4. verification: a run at (E_b*, S_T*). When f_c′ or E_c(0.4) misses its target by more than
   the tolerance (default 2 %), both parameters are corrected by a secant (Broyden) step on the
   two-parameter map (E_b, S_T) → (E_c(0.4), f_c′): the first Jacobian is that of the fitted
   model at the inverted point, each verification run then updates it; at most
   ``max_iterations`` verification runs in all. Every iteration is reported.

The fit runs are ordinary study runs (``runs``), cached by their inputs: a second calibration
with the same cache and fit ranges costs only its verification runs.
"""
from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from .. import eurocode
from ..scene import SceneParameters, check_parameters

#: The parameters SPEC 5 fixes for a calibration (besides the packing and the ties of the strengths).
SPEC5_FIXED = {"contact_radius_multiplier": 1.1, "bond_radius_multiplier": 1.0,
               "particle_youngs_modulus_pa": 70e9, "particle_poisson_ratio": 0.25,
               "particle_sliding_friction": 0.5, "platen_sliding_friction": 1.0,
               "particle_restitution": 0.5, "platen_restitution": 1e-4, "bond_poisson_ratio": 0.2,
               "bond_compressive_variation": 0.0, "bond_tensile_variation": 0.8, "bond_shear_variation": 0.8}
#: S_C = 5 S_T, S_S = S_T.
COMPRESSIVE_TO_TENSILE, SHEAR_TO_TENSILE = 5.0, 1.0
#: Fit ranges of ``bondframe calibrate``: on the reference cylinder with the SPEC 5 fixed values they
#: span E_c(0.4) ≈ 19–49 GPa and f_c′ ≈ 1–125 MPa (docs/studies/reference_calibration/).
DEFAULT_MODULI = "30e9,75e9"
DEFAULT_STRENGTHS = "10e6,60e6,120e6,180e6,250e6"


def calibration_parameters(base: SceneParameters, bond_modulus_pa, tensile_strength_pa) -> SceneParameters:
    """``base`` with the SPEC 5 fixed values, E_b, S_T and the strengths tied to S_T."""
    for name, value in (("bond_youngs_modulus_pa", bond_modulus_pa), ("bond_tensile_strength_pa", tensile_strength_pa)):
        if isinstance(value, bool) or not isinstance(value, (int, float, np.floating)) or not math.isfinite(value) \
                or value <= 0:
            raise ValueError(f"{name} = {value!r} must be a positive number [Pa]")
    p = replace(base, **SPEC5_FIXED, bond_youngs_modulus_pa=float(bond_modulus_pa),
                bond_tensile_strength_pa=float(tensile_strength_pa),
                bond_compressive_strength_pa=COMPRESSIVE_TO_TENSILE * float(tensile_strength_pa),
                bond_shear_strength_pa=SHEAR_TO_TENSILE * float(tensile_strength_pa))
    check_parameters(p)
    return p


#: What the calibration chooses itself: E_b and S_T (fitted) and the strengths tied to S_T.
CHOSEN = ("bond_youngs_modulus_pa", "bond_tensile_strength_pa", "bond_compressive_strength_pa",
          "bond_shear_strength_pa")


def replaced_by_calibration(base: SceneParameters, given) -> list[dict]:
    """The values among ``given`` (the keys the user set: scene file, ``--set``) that the
    calibration replaces: each a dict of key, the user's value and the calibration's (None for
    the parameters it chooses, ``CHOSEN``); a fixed value equal to the user's is not listed."""
    replaced = []
    for key in sorted(set(given) & (set(SPEC5_FIXED) | set(CHOSEN))):
        user = getattr(base, key)
        if key in SPEC5_FIXED and user == SPEC5_FIXED[key]:
            continue
        replaced.append({"key": key, "user_value": user, "calibration_value": SPEC5_FIXED.get(key)})
    return replaced


def replacement_note(item) -> str:
    """One entry of ``replaced_by_calibration`` in words."""
    how = (f"the calibration fixes it at {item['calibration_value']!r}" if item["calibration_value"] is not None
           else "the calibration chooses it")
    return f"{item['key']} = {item['user_value']!r} is not used: {how}"


def fixed_parameters_text() -> str:
    """The fixed set and the ties, for ``--help`` and the output."""
    fixed = ", ".join(f"{key} = {value:g}" for key, value in SPEC5_FIXED.items())
    return (f"{fixed}; S_C = {COMPRESSIVE_TO_TENSILE:g} S_T, S_S = {SHEAR_TO_TENSILE:g} S_T; "
            "E_b and S_T are fitted")


# ----------------------------------------------------------------------------- fits and inversion
def fit_modulus(bond_moduli, secant_moduli) -> float:
    """c₁ of the least-squares line through the origin E_b = c₁ E_c(0.4)."""
    eb, ec = np.asarray(bond_moduli, float), np.asarray(secant_moduli, float)
    keep = np.isfinite(eb) & np.isfinite(ec)
    if np.count_nonzero(keep) < 2:
        raise ValueError("the E_b fit needs at least two finished runs with an E_c(0.4)")
    return float(np.sum(eb[keep] * ec[keep]) / np.sum(ec[keep] ** 2))


def fit_strength(tensile_strengths, compressive_strengths) -> np.ndarray:
    """Coefficients (highest power first) of the least-squares quadratic f_c′ = q(S_T)."""
    st, fc = np.asarray(tensile_strengths, float), np.asarray(compressive_strengths, float)
    keep = np.isfinite(st) & np.isfinite(fc)
    if np.count_nonzero(keep) < 3:
        raise ValueError("a quadratic f_c′(S_T) fit needs at least three finished runs")
    return np.polyfit(st[keep], fc[keep], 2)


def interpolated_curve(fits: dict, bond_modulus_pa) -> tuple[np.ndarray, float]:
    """(coefficients of q at E_b, weight w); w outside [0, 1] is an extrapolation."""
    (c1, c2) = fits["strength_curves"]
    e1, e2 = c1["bond_youngs_modulus_pa"], c2["bond_youngs_modulus_pa"]
    w = (float(bond_modulus_pa) - e1) / (e2 - e1)
    return (1.0 - w) * np.asarray(c1["coefficients"]) + w * np.asarray(c2["coefficients"]), w


def predict(fits: dict, bond_modulus_pa, tensile_strength_pa) -> tuple[float, float]:
    """The fitted model: (E_c(0.4), f_c′) at (E_b, S_T)."""
    curve, _ = interpolated_curve(fits, bond_modulus_pa)
    return float(bond_modulus_pa) / fits["c1"], float(np.polyval(curve, tensile_strength_pa))


def invert(fits: dict, target_strength_pa, target_modulus_pa) -> dict:
    """(E_b, S_T) of the fitted model for the targets: {"bond_youngs_modulus_pa",
    "bond_tensile_strength_pa", "weight", "extrapolated"}; ValueError when no S_T reaches the target."""
    eb = fits["c1"] * float(target_modulus_pa)
    curve, w = interpolated_curve(fits, eb)
    shifted = curve - np.array([0.0, 0.0, float(target_strength_pa)])
    roots = np.roots(shifted)
    slope = np.polyder(curve)
    rising = [float(r.real) for r in roots if abs(r.imag) <= 1e-9 * max(1.0, abs(r.real))
              and r.real > 0 and np.polyval(slope, r.real) > 0]
    if not rising:
        raise ValueError(f"the fitted f_c′(S_T) at E_b = {eb:.4g} Pa never reaches {target_strength_pa:.4g} Pa on a "
                         "rising branch; widen --strengths")
    low, high = fits["strength_range_pa"]
    inside = [r for r in rising if low <= r <= high]
    st = min(inside) if inside else min(rising, key=lambda r: min(abs(r - low), abs(r - high)))
    return {"bond_youngs_modulus_pa": eb, "bond_tensile_strength_pa": st, "weight": float(w),
            "extrapolated": bool(not inside or not 0.0 <= w <= 1.0)}


def make_fits(modulus_runs, strength_runs) -> dict:
    """The fits from run rows: {"c1", "strength_curves": [{bond_youngs_modulus_pa, coefficients}] × 2,
    "strength_range_pa"}. Rows: dicts with the inputs and the summary outputs."""
    c1 = fit_modulus([r["bond_youngs_modulus_pa"] for r in modulus_runs],
                     [r["secant_modulus_0.4_pa"] for r in modulus_runs])
    moduli = sorted({r["bond_youngs_modulus_pa"] for r in strength_runs})
    if len(moduli) != 2:
        raise ValueError(f"the S_T runs must be at exactly two E_b values, got {len(moduli)}")
    curves = []
    for eb in moduli:
        rows = [r for r in strength_runs if r["bond_youngs_modulus_pa"] == eb]
        curves.append({"bond_youngs_modulus_pa": eb,
                       "coefficients": fit_strength([r["bond_tensile_strength_pa"] for r in rows],
                                                    [r["compressive_strength_pa"] for r in rows]).tolist()})
    strengths = [r["bond_tensile_strength_pa"] for r in strength_runs]
    return {"c1": c1, "strength_curves": curves, "strength_range_pa": [min(strengths), max(strengths)]}


def model_jacobian(fits, eb, st) -> np.ndarray:
    """d(E_c, f_c′)/d(E_b, S_T) of the fitted model (central differences, 1e-4 relative)."""
    jac = np.zeros((2, 2))
    for j, (point, h) in enumerate((((eb, st), 1e-4 * eb), ((eb, st), 1e-4 * st))):
        plus, minus = list(point), list(point)
        plus[j] += h
        minus[j] -= h
        jac[:, j] = (np.array(predict(fits, *plus)) - np.array(predict(fits, *minus))) / (2 * h)
    return jac


# ----------------------------------------------------------------------------- driver
def _row(p: SceneParameters, summary) -> dict:
    row = {"bond_youngs_modulus_pa": p.bond_youngs_modulus_pa, "bond_tensile_strength_pa": p.bond_tensile_strength_pa}
    for key in ("compressive_strength_pa", "secant_modulus_0.4_pa", "strain_at_peak", "poisson_ratio_0.4",
                "poisson_ratio_0.4_fit"):
        row[key] = float(summary[key]) if summary is not None and summary.get(key) is not None else float("nan")
    return row


def calibrate(base: SceneParameters, target_strength_pa, target_modulus_pa, evaluate, *, moduli, strength_moduli,
              strengths, tolerance=0.02, max_iterations=4, log=None) -> dict:
    """Calibrate E_b and S_T of ``base`` (see the module docstring).

    ``evaluate(list of SceneParameters) → list of summaries`` (None for a failed run) makes the
    runs; ``moduli``: E_b values of the linear fit (at the base S_T); ``strength_moduli``: the
    two E_b of the S_T runs; ``strengths``: the S_T values. Returns the calibration record
    (fits, runs, iterations, best parameters, converged flag).
    """
    log = log or (lambda message: None)
    for name, value in (("--target-strength", target_strength_pa), ("--target-modulus", target_modulus_pa)):
        if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
            raise ValueError(f"{name} {value!r} must be a positive number [Pa]")
    if not (0 < tolerance < 1):
        raise ValueError(f"--tolerance {tolerance!r} must lie in (0, 1)")
    if max_iterations < 1:
        raise ValueError(f"--max-iterations {max_iterations!r} must be >= 1")
    if len(set(strength_moduli)) != 2:
        raise ValueError("--strength-moduli needs two different E_b values")
    if len(moduli) < 2 or len(strengths) < 3:
        raise ValueError("the fits need at least two --moduli and three --strengths values")
    st_base = base.bond_tensile_strength_pa
    fit_points = [(eb, st_base) for eb in moduli] + [(eb, st) for eb in strength_moduli for st in strengths]
    unique = list(dict.fromkeys(fit_points))
    for eb, st in unique:                               # all valid before any run
        calibration_parameters(base, eb, st)
    log(f"calibration: {len(unique)} fit runs ({len(moduli)} E_b values, {len(strengths)} S_T values at "
        f"E_b = {', '.join(f'{e:g}' for e in strength_moduli)} Pa)")
    summaries = dict(zip(unique, evaluate([calibration_parameters(base, eb, st) for eb, st in unique])))
    modulus_runs = [_row(calibration_parameters(base, eb, st_base), summaries[(eb, st_base)]) for eb in moduli]
    strength_runs = [_row(calibration_parameters(base, eb, st), summaries[(eb, st)])
                     for eb in strength_moduli for st in strengths]
    fits = make_fits(modulus_runs, strength_runs)
    first = invert(fits, target_strength_pa, target_modulus_pa)
    log(f"fits: E_b = {fits['c1']:.4f} E_c(0.4); inverted E_b = {first['bond_youngs_modulus_pa']:.4g} Pa, "
        f"S_T = {first['bond_tensile_strength_pa']:.4g} Pa{' (extrapolated)' if first['extrapolated'] else ''}")
    target = np.array([target_modulus_pa, target_strength_pa], float)
    u = np.array([first["bond_youngs_modulus_pa"], first["bond_tensile_strength_pa"]])
    scale_u, scale_f = u.copy(), target.copy()
    jac = model_jacobian(fits, *u) * scale_u[None, :] / scale_f[:, None]    # normalised: d(F/target)/d(u/u0)
    iterations, previous = [], None
    for k in range(max_iterations):
        p = calibration_parameters(base, *u)
        (summary,) = evaluate([p])
        row = _row(p, summary)
        observed = np.array([row["secant_modulus_0.4_pa"], row["compressive_strength_pa"]])
        errors = observed / target - 1.0
        row.update(iteration=k + 1, modulus_error=float(errors[0]), strength_error=float(errors[1]),
                   predicted=dict(zip(("secant_modulus_0.4_pa", "compressive_strength_pa"), predict(fits, *u))))
        iterations.append(row)
        log(f"iteration {k + 1}: E_b = {u[0]:.5g} Pa, S_T = {u[1]:.5g} Pa → E_c(0.4) = {observed[0]:.5g} Pa "
            f"({100 * errors[0]:+.2f} %), f_c′ = {observed[1]:.5g} Pa ({100 * errors[1]:+.2f} %)")
        if not np.all(np.isfinite(errors)):
            log("the verification run failed; stopping")
            break
        if np.max(np.abs(errors)) <= tolerance:
            break
        x, fx = u / scale_u, observed / scale_f
        if previous is not None:                                   # Broyden's secant update
            dx, df = x - previous[0], fx - previous[1]
            if np.dot(dx, dx) > 0:
                jac = jac + np.outer(df - jac @ dx, dx) / np.dot(dx, dx)
        previous = (x, fx)
        try:
            step = np.linalg.solve(jac, 1.0 - fx)
        except np.linalg.LinAlgError:
            log("the secant Jacobian is singular; stopping")
            break
        step = np.clip(step, -0.5, 0.5)                  # at most ±50 % of the first guess per step
        u = np.maximum((x + step) * scale_u, 1e-3 * scale_u)
    finished = [it for it in iterations if np.isfinite(it["modulus_error"]) and np.isfinite(it["strength_error"])]
    best = min(finished, key=lambda it: max(abs(it["modulus_error"]), abs(it["strength_error"])), default=None)
    converged = best is not None and max(abs(best["modulus_error"]), abs(best["strength_error"])) <= tolerance
    return {"target": {"compressive_strength_pa": float(target_strength_pa), "secant_modulus_0.4_pa": float(target_modulus_pa)},
            "tolerance": tolerance, "fits": fits, "inversion": first, "modulus_runs": modulus_runs,
            "strength_runs": strength_runs, "iterations": iterations, "best": best, "converged": bool(converged),
            "parameters": (calibration_parameters(base, best["bond_youngs_modulus_pa"], best["bond_tensile_strength_pa"])
                           .as_dict() if best else None)}


def eurocode_targets(target_strength_pa, exponent=0.3) -> dict:
    """E_cm (exponent 0.3, or the source's 1/3) and ε_c1 of EC2 at f_cm = the target [SI]."""
    f_mpa = float(target_strength_pa) / 1e6
    return {"secant_modulus_0.4_pa": float(eurocode.secant_modulus_gpa(f_mpa, exponent)) * 1e9,
            "strain_at_peak": float(eurocode.strain_at_peak(f_mpa))}


#: Targets a calibration accepts [Pa]: concrete from lean to ultra-high-performance. Outside them a
#: target is a slip of units or of a power of ten, refused before any run.
PLAUSIBLE_STRENGTH_PA = (1e6, 250e6)
PLAUSIBLE_MODULUS_PA = (1e9, 100e9)


def check_targets(strength_pa, modulus_pa):
    """ValueError naming the option when a target f_c′ or E_c(0.4) lies outside the plausible range."""
    for option, value, (low, high), unit in (("--target-strength", strength_pa, PLAUSIBLE_STRENGTH_PA, "MPa"),
                                             ("--target-modulus", modulus_pa, PLAUSIBLE_MODULUS_PA, "GPa")):
        if value is not None and not low <= value <= high:
            scale = 1e6 if unit == "MPa" else 1e9
            raise ValueError(f"{option} {value:g} Pa = {value / scale:g} {unit} is no concrete's: give a value "
                             f"from {low / scale:g} to {high / scale:g} {unit}, in Pa (e.g. "
                             f"{'40e6' if unit == 'MPa' else '35e9'})")


#: Poisson's ratio EC2 3.1.3(4) allows for uncracked concrete: the reference for ν_c(0.4).
EUROCODE_POISSON = 0.2


def calibration_table(calibration, exponent=0.3) -> list[dict]:
    """Target vs the calibrated run: f_c′, E_c(0.4) (targets), ε_c, ν_c(0.4) (against EC2), % error."""
    best, target = calibration["best"], calibration["target"]
    if best is None:
        return []
    ec2 = eurocode_targets(target["compressive_strength_pa"], exponent)
    rows = [("f_c′ [Pa]", target["compressive_strength_pa"], best["compressive_strength_pa"], "target"),
            ("E_c(0.4) [Pa]", target["secant_modulus_0.4_pa"], best["secant_modulus_0.4_pa"], "target"),
            ("ε_c [-]", ec2["strain_at_peak"], best["strain_at_peak"], "EC2 ε_c1 at f_cm = target"),
            ("ν_c(0.4) [-]", EUROCODE_POISSON, best["poisson_ratio_0.4"], "EC2 3.1.3: 0.2, uncracked"),
            ("ν_c(0.4), surface fit [-]", EUROCODE_POISSON, best.get("poisson_ratio_0.4_fit", float("nan")),
             "EC2 3.1.3: 0.2, uncracked")]
    return [{"quantity": q, "reference": ref, "calibrated": got, "error_percent": 100 * (got / ref - 1), "reference_is": what}
            for q, ref, got, what in rows]


def calibration_markdown(calibration, exponent=0.3) -> str:
    lines = [f"# Calibration: f_c′ = {calibration['target']['compressive_strength_pa'] / 1e6:g} MPa, "
             f"E_c(0.4) = {calibration['target']['secant_modulus_0.4_pa'] / 1e9:.4g} GPa", "",
             f"Fits: E_b = {calibration['fits']['c1']:.4f} E_c(0.4); f_c′(S_T) quadratics at E_b = "
             + ", ".join(f"{c['bond_youngs_modulus_pa'] / 1e9:g} GPa" for c in calibration["fits"]["strength_curves"])
             + f". Converged within {100 * calibration['tolerance']:g} %: {'yes' if calibration['converged'] else 'NO'}.", "",
             f"Fixed by the procedure: {fixed_parameters_text()}.", ""]
    replaced = calibration.get("replaced_user_values") or []
    if replaced:
        lines += ["Values of the scene or --set: " + "; ".join(replacement_note(item) for item in replaced) + ".", ""]
    lines += ["| iteration | E_b [GPa] | S_T [MPa] | E_c(0.4) [GPa] (error) | f_c′ [MPa] (error) |", "|---|---|---|---|---|"]
    for it in calibration["iterations"]:
        lines.append(f"| {it['iteration']} | {it['bond_youngs_modulus_pa'] / 1e9:.4g} | {it['bond_tensile_strength_pa'] / 1e6:.4g} | "
                     f"{it['secant_modulus_0.4_pa'] / 1e9:.4g} ({100 * it['modulus_error']:+.2f} %) | "
                     f"{it['compressive_strength_pa'] / 1e6:.4g} ({100 * it['strength_error']:+.2f} %) |")
    lines += ["", "| quantity | reference | calibrated | error | reference is |", "|---|---|---|---|---|"]
    for row in calibration_table(calibration, exponent):
        lines.append(f"| {row['quantity']} | {row['reference']:.4g} | {row['calibrated']:.4g} | "
                     f"{row['error_percent']:+.2f} % | {row['reference_is']} |")
    return "\n".join(lines) + "\n"


__all__ = ["calibrate", "invert", "predict", "make_fits", "fit_modulus", "fit_strength", "calibration_parameters",
           "calibration_table", "eurocode_targets", "SPEC5_FIXED", "CHOSEN", "replaced_by_calibration",
           "replacement_note", "fixed_parameters_text"]
