"""The softening bond law (``bond_law = "softening"``): damage before and after the strength.

Scene keys: ``bond_softening_onset`` φ ∈ (0, 1], ``bond_fracture_energy_j_m2`` G_f ≥ 0 and
``bond_removal_damage`` D_max ∈ (0, 1]. Per-bond state: ``bond_softening`` (φ, G_f),
``bond_damage`` D and ``bond_dissipated_energy`` [J] (in the VTU snapshots; the energy also in
``breakage.csv`` at removal). Kernel: ``verdict`` (below) run by the batch chain of
``dynamics.bond_batches``. A preset or scene file choosing the law also takes the bonds of its
softening concrete (``CONCRETE``: E_b, S_T, S_S) unless it sets them.

The bond keeps the brittle law's incremental update (``dynamics.bond_law``, SPEC 3.3 steps
1–5) for its *effective* forces F̄ — the forces of the undamaged bond — and carries
F = (1 − D) F̄: its stiffness terms scaled by (1 − D), so unloading and reloading follow the
damaged secant. D ∈ [0, 1] is irreversible and is the only state the law adds per bond.

Equivalent measure: the brittle failure ratios of F̄ (SPEC 1, outer fibre),
η = max(σ̄_T/σ_T, τ̄/τ, 0) — tension with bending, and shear with torsion. Axial
compression does not enter η (a compressed bond does not soften through the tensile
branch); it breaks a bond, as in the brittle law, when the carried stress (1 − D) σ̄_C
exceeds σ_C.

Normalised stress s(κ) = (1 − D(κ)) κ at the measure κ (onset fraction φ ∈ (0, 1]):
- κ ≤ φ: s = κ (elastic, D = 0);
- φ < κ ≤ κ_p = 2 − φ: s = 1 − (κ_p − κ)² / (4 (1 − φ)) (slope 1 at φ, peak s = 1 at κ_p);
- κ > κ_p: s = 1 − (κ − κ_p) / (κ_f − κ_p), linear softening to zero at κ_f.
D = 1 − s(η)/η, kept if larger than the bond's D.

Fracture energy G_f [J/m²] per unit bond area A = π r_b²: along a fixed loading direction the
bond's strain energy grows as ψ = ψ₁ κ² (ψ₁ = ψ̄/η², the energy at the strength), and the work to
removal is 2 ψ₁ ∫₀^κ_f s dκ. Setting it to G_f A gives the area S = G_f A / (2 ψ₁) under s(κ),
and κ_f = κ_p + 2 (S − S_pre), S_pre = φ²/2 + 2 (1 − φ) − ⅔ (1 − φ)² the area up to the peak
(κ_f = κ_p when G_f is too small for S_pre: the bond breaks at its peak). In tension
ψ₁ = L σ_T² A/(2 E), so S = G_f E/(σ_T² L): the energy a crack dissipates per unit area does
not depend on the bond length, hence not on the particle size. S is evaluated for the current
direction of F̄ each step, so tension, bending, shear and torsion all dissipate G_f A.

Dissipation: ΔW = ½ (ψ̄_old + ψ̄_new) ΔD (ψ = (1 − D) ψ̄, so the release rate is ψ̄); at
removal (D ≥ D_max, ``removal_damage``) the remaining (1 − D) ψ̄ is released too, so a
removed bond has dissipated all the work done on it. ψ̄ = ½ F̄_αᵀ K_αα⁻¹ F̄_α (``bond_energy``).

Brittle limit: φ = 1 and G_f = 0 give D = 0 until η > 1 and removal there, with the brittle
law's mode: the same bits as ``bond_law = "brittle"`` (a test compares).
"""
from __future__ import annotations

import numpy as np
from numba import njit

from .brittle import dominant_mode, failure_ratios
from .law import BondLaw

#: damage at which a softening bond is removed (logged as broken), unless the scene says otherwise
REMOVAL_DAMAGE = 0.999

_FAST = dict(cache=True, error_model="numpy", inline="always", fastmath={"contract", "arcp"})


@njit(**_FAST)
def peak_measure(onset):
    """κ_p = 2 − φ: the measure at which s(κ) reaches the strength."""
    return 2.0 - onset


@njit(**_FAST)
def prepeak_area(onset):
    """S_pre = ∫₀^κ_p s dκ = φ²/2 + 2 (1 − φ) − ⅔ (1 − φ)²."""
    w = 1.0 - onset
    return 0.5 * onset * onset + 2.0 * w - (2.0 / 3.0) * w * w


@njit(**_FAST)
def softening_end(onset, area):
    """κ_f = κ_p + 2 max(S − S_pre, 0): where s(κ) reaches zero for the area S under it."""
    return peak_measure(onset) + 2.0 * max(area - prepeak_area(onset), 0.0)


@njit(**_FAST)
def stress_ratio(kappa, onset, end):
    """s(κ): the carried stress over the strength at the measure κ (module docstring)."""
    peak = 2.0 - onset
    w = peak - kappa
    hardening = 1.0 - w * w / (4.0 * (1.0 - onset)) if onset < 1.0 else 1.0
    softening = max(1.0 - (kappa - peak) / (end - peak), 0.0) if end > peak else 0.0
    return kappa if kappa <= onset else (hardening if kappa <= peak else softening)


@njit(**_FAST)
def damage_at(kappa, onset, end):
    """D(κ) = 1 − s(κ)/κ (0 up to the onset)."""
    return 1.0 - stress_ratio(kappa, onset, end) / kappa if kappa > onset else 0.0


@njit(**_FAST)
def bond_energy(f0, f1, f2, f3, f4, f5, t0, t1, t2, t3, t4, t5):
    """ψ = ½ F_αᵀ K_αα⁻¹ F_α [J] of α-end forces F₀…F₅ for the six stiffness terms (β held):
    axial F₀²/t₀, torsion F₃²/t₁, and per bending plane the inverse of [[t₂, ±t₃], [±t₃, t₄]]."""
    det = t2 * t4 - t3 * t3
    bending = t4 * (f1 * f1 + f2 * f2) + t2 * (f4 * f4 + f5 * f5) + 2.0 * t3 * (f2 * f4 - f1 * f5)
    return 0.5 * (f0 * f0 / t0 + f3 * f3 / t1 + bending / det)


@njit(**_FAST)
def soften(f0, f1, f2, f3, f4, f5, f6, f10, f11, old, terms, coefficients, onset, energy_area, damage,
           removal_damage):
    """One step of the law for one bond: effective α-end forces F̄₀…F̄₅ (new), their β-end F̄₆,
    F̄₁₀, F̄₁₁, the previous effective forces ``old``, the six ``terms``, the four failure
    ``coefficients``, φ = ``onset``, G_f A = ``energy_area`` [J] and the bond's damage D.

    Returns (1 − D_new, D_new, energy dissipated this step [J], mode): mode 0 while the bond
    holds, else 1 tension / 2 compression / 3 shear as the brittle law names them."""
    ratio_t, ratio_c, ratio_s = failure_ratios(f1, f2, f3, f4, f5, f6, f10, f11, coefficients)
    eta = max(max(ratio_t, ratio_s), 0.0)
    psi = bond_energy(f0, f1, f2, f3, f4, f5, terms[0], terms[1], terms[2], terms[3], terms[4], terms[5])
    psi_old = bond_energy(old[0], old[1], old[2], old[3], old[4], old[5],
                          terms[0], terms[1], terms[2], terms[3], terms[4], terms[5])
    area = energy_area * eta * eta / (2.0 * psi) if psi > 0.0 else 0.0
    new = max(damage, damage_at(eta, onset, softening_end(onset, area)))
    dissipated = 0.5 * (psi_old + psi) * (new - damage)
    scale = 1.0 - new
    crushed = scale * ratio_c > 1.0
    removed = (new >= removal_damage) | crushed
    mode = 2 if crushed & (new < removal_damage) else dominant_mode(ratio_t, ratio_c, ratio_s)
    return scale, new, dissipated + (scale * psi if removed else 0.0), (mode if removed else 0)


@njit(**_FAST)
def verdict(f0, f1, f2, f3, f4, f5, f6, f10, f11, old, terms, coefficients, constants, damage, breakable,
            removal_damage):
    """The law's step for one bond (the interface of every law, ``dynamics.laws.law``): ``soften``
    with φ, G_f A = ``constants``, as (mode, 1 − D, D, energy dissipated [J])."""
    scale, new, dissipated, mode = soften(f0, f1, f2, f3, f4, f5, f6, f10, f11, old, terms, coefficients,
                                          constants[0], constants[1], damage, removal_damage)
    return mode, scale, new, dissipated


def law_constants(onset, fracture_energy, radii):
    """(m, 2) per-bond constants of the law: φ and G_f A = G_f π r_b² [J]."""
    onset = np.broadcast_to(np.asarray(onset, float), np.shape(radii))
    return np.column_stack([onset, np.asarray(fracture_energy, float) * np.pi * np.asarray(radii, float) ** 2])


def check_law_parameters(onset, fracture_energy, removal_damage=REMOVAL_DAMAGE, what="softening law",
                         names=("the onset fraction", "the fracture energy", "the removal damage D_max")):
    """ValueError naming the parameter (``names``: how the message calls φ, G_f and D_max) unless
    0 < φ ≤ 1, G_f ≥ 0 finite and 0 < D_max ≤ 1; φ and G_f may be per bond."""
    onset, fracture_energy = np.asarray(onset, float), np.asarray(fracture_energy, float)
    bad = np.flatnonzero(~((onset > 0) & (onset <= 1)).reshape(-1))
    if bad.size:
        raise ValueError(f"{what}: {names[0]} must lie in (0, 1]; got {float(onset.reshape(-1)[bad[0]])!r}"
                         + (f" for bond {bad[0]}" if onset.ndim else ""))
    bad = np.flatnonzero(~(np.isfinite(fracture_energy) & (fracture_energy >= 0)).reshape(-1))
    if bad.size:
        raise ValueError(f"{what}: {names[1]} must be a finite value >= 0 in J/m^2; got "
                         f"{float(fracture_energy.reshape(-1)[bad[0]])!r}"
                         + (f" for bond {bad[0]}" if fracture_energy.ndim else ""))
    if not 0.0 < float(removal_damage) <= 1.0:
        raise ValueError(f"{what}: {names[2]} must lie in (0, 1]; got {removal_damage!r}")


#: The law's scene keys and their defaults: with ``CONCRETE`` the softening concrete chosen for the
#: reference cylinder (configuration K of benchmarks/results/softening_choice.json, measured on five
#: seeds in benchmarks/results/softening_reference.json).
SCENE_KEYS = {"bond_softening_onset": 0.05, "bond_fracture_energy_j_m2": 2500.0,
              "bond_removal_damage": REMOVAL_DAMAGE}

#: The bonds of the softening concrete, which a preset or scene file choosing ``bond_law = "softening"``
#: takes unless it sets them (``BondLaw.bond_defaults``): E_b [Pa], S_T and S_S [Pa]. Under this law
#: the brittle reference's bonds (``dynamics.scene.SceneParameters``) give a concrete far stronger
#: than normal that peaks far too late.
CONCRETE = {"bond_youngs_modulus_pa": 47.5e9, "bond_tensile_strength_pa": 30e6, "bond_shear_strength_pa": 30e6}


def check_scene_keys(values):
    """ValueError naming the scene key: 0 < φ ≤ 1, G_f ≥ 0 finite, 0 < D_max ≤ 1 (``values``: a
    ``dynamics.laws.LawParameters``)."""
    check_law_parameters(values.bond_softening_onset, values.bond_fracture_energy_j_m2, values.bond_removal_damage,
                         "scene", tuple(SCENE_KEYS))


def constants(state):
    """(m, 2) φ and G_f π r_b² [J] of every bond."""
    return law_constants(state.bond_softening[:, 0], state.bond_softening[:, 1], state.bond_radii)


def parameters(p, columns=None):
    """(φ, G_f) of ``attach_bonds``: the scene's (``p.bond_law_parameters``), or per bond from the
    materials' bond ``columns``."""
    if columns is not None:
        return columns["softening_onset"], columns["fracture_energy_j_m2"]
    values = p.bond_law_parameters
    return values.bond_softening_onset, values.bond_fracture_energy_j_m2


LAW = BondLaw("softening", verdict=verdict, constant_rows=2, scene_keys=SCENE_KEYS,
              bond_state=("bond_softening", "bond_damage", "bond_dissipated_energy"),
              breakage_columns={"dissipated_energy_j": "bond_dissipated_energy"},
              vtu_fields={"damage": "bond_damage", "dissipated_energy": "bond_dissipated_energy"},
              check=check_scene_keys, constants=constants, parameters=parameters, bond_defaults=CONCRETE)

__all__ = ["CONCRETE", "LAW", "SCENE_KEYS"]
