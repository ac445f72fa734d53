"""Benchmark: what carries the platen force on the descending branch of the uniaxial test → JSON.

Usage: python benchmarks/softening_plateau.py [--preset small] [--seed 0]
           [--configs softening brittle softening_smooth_platens softening_weaker_compression
                      softening_short_tail]
           [--factor 3.2] [--out DIR] [--output JSON]

For each configuration the uniaxial test of ``--preset`` with the automatic time step, run past the
peak to ``--factor`` × ε_c with no end on the stress (``PlateauTest``):

- ``softening``: ``bond_law = "softening"`` on the preset — the law's own concrete
  (``dynamics.laws.softening``: φ, G_f and the bonds' E_b, S_T, S_S, as ``examples/softening_concrete.toml``);
- ``brittle``: the preset (the brittle reference bonds);
- ``softening_smooth_platens``: the softening concrete between frictionless platens
  (``platen_sliding_friction = 0``): how much of what is left after the peak the platens' friction holds;
- ``softening_weaker_compression``: the softening concrete with S_C = 200 MPa instead of 500 MPa
  (compression does not enter the law's damage measure; a compressed bond is removed only when its
  carried compressive stress exceeds σ_C): whether the bonds' compressive strength holds the plateau;
- ``softening_short_tail``: the softening concrete with G_f = 600 J/m² instead of 2500 J/m² (a bond's
  softening tail about five times shorter): what a steeper post-peak of the bonds does to the plateau.

At every row of the series the axial force across three horizontal planes (¼, ½ and ¾ of the way
from the bottom platen to the top one) is split by what transmits it from the part above the plane
to the part below, compression positive, as a stress over the loaded area: the intact bonds that
cross the plane (their carried forces, (1 − D) × the effective ones) and the particle–particle
contacts across it (Hertz–Mindlin, normal and tangential), the contacts also split into pairs whose
bond has broken and pairs that were never bonded. Their sum is the platen stress up to the inertia of
the part below the plane (``closure``). Alongside: the share of the initial bonds still intact, the
mean damage D of the intact bonds (all of them and those crossing the mid plane), and the share of
intact bonds with D ≥ 0.5 and ≥ 0.9; the parts of the bonds' force carried by bonds past their own peak
(D > 1 − 1/κ_p), by undamaged bonds (D = 0) and by compressed bonds, and the force-weighted mean D of
the bonds crossing the mid plane and their carried compressive stress over S_C (weighted alike, and
the largest); and, per configuration, the quartiles over the bonds of κ_p and of the tension
softening end κ_f (``dynamics.laws.softening``): how long a bond's own tail is. The diagnostic is computed here, from the state and the contact
component's arrays of the last step; the kernels do nothing extra.

Reported per configuration: the summary (f_c′, ε_c), the curve against Eurocode 2's at the simulated
f_c′ (RMS up to the peak and from the peak to ε_cu1), the split at the peak and at 1.5, 2, 2.5 and
3 × ε_c (the nearest series row at or after each strain), and the whole record every
``--curve-every`` rows.
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

from dynamics import eurocode
from dynamics.bonds import carried_fraction, local_frames, utilisation
from dynamics.labtests.platen import PlatenTest
from dynamics.labtests.runner import run_test
from dynamics.labtests.stops import DescendingBranchStop
from dynamics.laws.softening import peak_measure, softening_end
from dynamics.scene import build_specimen, make_packing, preset

#: the configurations: scene overrides over ``--preset`` (the automatic time step for all)
CONFIGS = {"softening": {"bond_law": "softening"},
           "brittle": {},
           "softening_smooth_platens": {"bond_law": "softening", "platen_sliding_friction": 0.0},
           "softening_weaker_compression": {"bond_law": "softening", "bond_compressive_strength_pa": 200e6},
           "softening_short_tail": {"bond_law": "softening", "bond_fracture_energy_j_m2": 600.0}}
#: the planes, as fractions of the way from the bottom platen to the top one
PLANES = (0.25, 0.5, 0.75)
#: strains (× ε_c) at which the split is reported
AT = (1.0, 1.5, 2.0, 2.5, 3.0)


def weighted(values, weights) -> float:
    """Σ values × weights / Σ weights (0 without weight)."""
    total = float(np.sum(weights))
    return float(np.sum(values * weights) / total) if total != 0.0 else 0.0


def past_own_peak(state, bonds, damage):
    """Which of ``bonds`` (their damage ``damage``) are past their own peak s = 1 at κ_p: D > 1 − 1/κ_p
    (never for a brittle bond, whose D stays 0)."""
    if len(state.bond_softening) != state.n_bonds:
        return np.zeros(len(bonds), bool)
    return (damage > 0.0) & (damage > 1.0 - 1.0 / peak_measure(state.bond_softening[bonds, 0]))


def tension_softening_ends(state) -> dict:
    """Quartiles of κ_p and of κ_f in pure tension over the bonds (S = G_f E/(σ_T² L), ``softening_end``):
    how far past its peak κ_p a bond still carries s = 1 − (κ − κ_p)/(κ_f − κ_p) of its strength."""
    if len(state.bond_softening) != state.n_bonds or not np.any(state.bond_softening[:, 1] > 0):
        return {}
    onset, energy = state.bond_softening[:, 0], state.bond_softening[:, 1]
    area = energy * state.bond_youngs_modulus / (state.bond_strengths[:, 0] ** 2 * state.bond_lengths)
    ends = np.array([softening_end(float(f), float(s)) for f, s in zip(onset, area)])
    return {"peak_measure_quartiles": np.quantile(peak_measure(onset), [0.25, 0.5, 0.75]).tolist(),
            "softening_end_quartiles": np.quantile(ends, [0.25, 0.5, 0.75]).tolist()}


def plane_split(state, snapshot, z0, utilisation_c) -> dict:
    """Axial force [N] across the plane z = ``z0``, compression positive, from the upper part onto
    the lower part: {'bonds', 'contacts_broken_bonds', 'contacts_never_bonded', 'bonds_crossing',
    'mean_damage_crossing', 'bonds_past_own_peak' (the part of 'bonds' carried by bonds past their own
    peak, ``past_own_peak``), 'bonds_undamaged' (D = 0), 'bonds_compressed' (the bond pushes its ends
    apart), 'mean_damage_crossing_by_force' (D weighted by each bond's part of 'bonds'),
    'compressive_utilisation_by_force' and '_max' (the carried compressive stress over S_C, weighted
    likewise; ``utilisation_c``: that of every bond, ``dynamics.bonds.utilisation``)}. ``snapshot``: the contact component's ``ContactSnapshot``."""
    below = state.positions[:, 2] < z0
    intact = np.flatnonzero(state.bond_intact)
    alpha, beta = state.bonds[intact, 0], state.bonds[intact, 1]
    crossing = intact[below[alpha] != below[beta]]
    carried = state.bond_alpha_forces[crossing, :3] * carried_fraction(state)[crossing, None]
    on_alpha = -np.einsum("ki,kij->kj", carried, local_frames(state)[crossing])   # −Tᵀ F: the load on α
    on_lower = np.where(below[state.bonds[crossing, 0]], 1.0, -1.0) * on_alpha[:, 2]
    bonds = -float(np.sum(on_lower))
    damage = state.bond_damage[crossing] if len(state.bond_damage) == state.n_bonds else np.zeros(len(crossing))
    past_peak = past_own_peak(state, crossing, damage)
    apart = state.positions[state.bonds[crossing, 0]] - state.positions[state.bonds[crossing, 1]]
    pushed = np.einsum("kj,kj->k", on_alpha, apart) > 0.0         # the bond pushes its ends apart: compressed
    pairs = snapshot.pairs
    a, b = pairs[:, 0], pairs[:, 1]
    across = below[a] != below[b]
    gap = state.positions[b[across]] - state.positions[a[across]]
    normal = gap / np.linalg.norm(gap, axis=1)[:, None]
    on_b = snapshot.normal_forces[across, None] * normal + snapshot.tangential_forces[across]
    on_lower_contacts = np.where(below[b[across]], 1.0, -1.0) * on_b[:, 2]
    n = len(state.radii)
    bonded = np.isin(a[across] * n + b[across], np.sort(state.bonds[:, 0] * n + state.bonds[:, 1]))
    return {"bonds": bonds, "bonds_past_own_peak": -float(np.sum(on_lower[past_peak])),
            "bonds_undamaged": -float(np.sum(on_lower[damage == 0.0])),
            "bonds_compressed": -float(np.sum(on_lower[pushed])),
            "mean_damage_crossing_by_force": weighted(damage, on_lower),
            "compressive_utilisation_by_force": weighted(utilisation_c[crossing], on_lower),
            "compressive_utilisation_max": float(utilisation_c[crossing].max()) if len(crossing) else 0.0,
            "contacts_broken_bonds": -float(np.sum(on_lower_contacts[bonded])),
            "contacts_never_bonded": -float(np.sum(on_lower_contacts[~bonded])),
            "bonds_crossing": int(len(crossing)), "contacts_crossing": int(np.count_nonzero(across)),
            "mean_damage_crossing": float(damage.mean()) if len(damage) else 0.0}


def record(state, rig) -> dict:
    """One row of the diagnostic (module docstring) at the rig's current strain."""
    snapshot = rig.contacts.snapshot()
    bottom, top = rig.bottom.point[2], rig.top.point[2]
    row = {"strain": rig.strain(), "platen_stress_pa": rig.stress()}
    utilisation_c = utilisation(state)[:, 1]
    for fraction in PLANES:
        split = plane_split(state, snapshot, bottom + fraction * (top - bottom), utilisation_c)
        for key in ("bonds", "bonds_past_own_peak", "bonds_undamaged", "bonds_compressed", "contacts_broken_bonds",
                    "contacts_never_bonded"):
            split[key + "_pa"] = split.pop(key) / rig.area
        row[f"plane_{fraction:g}"] = split
    intact = state.bond_intact
    damage = state.bond_damage[intact] if len(state.bond_damage) == state.n_bonds else np.zeros(int(intact.sum()))
    row.update(intact_share=float(intact.mean()), mean_damage_intact=float(damage.mean()) if len(damage) else 0.0,
               intact_damage_at_least_0_5=float(np.mean(damage >= 0.5)) if len(damage) else 0.0,
               intact_damage_at_least_0_9=float(np.mean(damage >= 0.9)) if len(damage) else 0.0)
    return row


class PlateauStop(DescendingBranchStop):
    """The descending-branch stop (no end on the stress) that also keeps ``record`` at every sample."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.records = []

    def __call__(self, engine) -> bool:
        done = super().__call__(engine)
        if engine.state.step % self.every == 0:
            self.records.append(record(engine.state, self.rig))
        return done


class PlateauTest(PlatenTest):
    """The uniaxial test to ``factor`` × ε_c (``options['factor']``), recording ``PlateauStop``'s rows."""

    def stop(self, rig, every, bar, options, out):
        self.last_stop = PlateauStop(rig, every, bar, fraction=float("-inf"), factor=options["factor"])
        return self.last_stop


TEST = PlateauTest("uniaxial_plateau", "a cylinder (shape 'cylinder', axis z)", lambda p: p.shape == "cylinder")


def shares(row) -> dict:
    """The mid plane's split of ``row`` as shares of the plane's force, with the closure on the platen stress."""
    mid = row["plane_0.5"]
    bonds, broken, never = mid["bonds_pa"], mid["contacts_broken_bonds_pa"], mid["contacts_never_bonded_pa"]
    total = bonds + broken + never
    return {"strain": row["strain"], "platen_stress_pa": row["platen_stress_pa"], "plane_stress_pa": total,
            "closure": total / row["platen_stress_pa"] if row["platen_stress_pa"] else None,
            "bond_share": bonds / total if total else None,
            "bond_share_past_own_peak": mid["bonds_past_own_peak_pa"] / total if total else None,
            "bond_share_undamaged": mid["bonds_undamaged_pa"] / total if total else None,
            "bond_share_compressed": mid["bonds_compressed_pa"] / total if total else None,
            "mean_damage_crossing_mid_by_force": mid["mean_damage_crossing_by_force"],
            "compressive_utilisation_mid_by_force": mid["compressive_utilisation_by_force"],
            "compressive_utilisation_mid_max": mid["compressive_utilisation_max"],
            "contact_share": (broken + never) / total if total else None,
            "contact_share_broken_bonds": broken / total if total else None,
            "contact_share_never_bonded": never / total if total else None,
            "bond_share_quarter_planes": [row[f"plane_{f:g}"]["bonds_pa"] / sum(
                row[f"plane_{f:g}"][k] for k in ("bonds_pa", "contacts_broken_bonds_pa", "contacts_never_bonded_pa"))
                for f in (PLANES[0], PLANES[-1])],
            "intact_share": row["intact_share"], "mean_damage_intact": row["mean_damage_intact"],
            "mean_damage_intact_crossing_mid": mid["mean_damage_crossing"],
            "intact_damage_at_least_0_5": row["intact_damage_at_least_0_5"],
            "intact_damage_at_least_0_9": row["intact_damage_at_least_0_9"]}


def eurocode_comparison(strains, stresses, peak) -> dict:
    """The curve against Eurocode 2's at the simulated f_c′ (``dynamics.eurocode``): the RMS of
    (σ − σ_EC2)/f_c′ up to the peak and from the peak to ε_cu1, and both curves at a few strains."""
    f_c = float(stresses[peak])
    f_cm = f_c / 1e6
    eps_c1, eps_cu1 = float(eurocode.strain_at_peak(f_cm)), float(eurocode.ultimate_strain(f_cm))
    reference = 1e6 * eurocode.stress_strain_curve(strains, f_cm)
    rising, falling = strains <= strains[peak], (strains >= strains[peak]) & (strains <= eps_cu1)

    def rms(mask):
        return float(np.sqrt(np.mean(((stresses[mask] - reference[mask]) / f_c) ** 2))) if mask.any() else None

    at = np.linspace(strains[peak], eps_cu1, 6)
    return {"strain_at_peak_ec2": eps_c1, "ultimate_strain_ec2": eps_cu1, "ascending_rms_over_fc": rms(rising),
            "descending_rms_over_fc_to_ultimate_strain": rms(falling),
            "points": [{"strain": float(e), "stress_over_fc": float(np.interp(e, strains, stresses) / f_c)
                        if e <= strains[-1] else None,                       # past the test's end
                        "eurocode_over_fc": float(eurocode.stress_strain_curve(e, f_cm) / f_cm)} for e in at]}


def run_config(name, args, packings, out) -> dict:
    p = preset(args.preset, seed=args.seed, time_step_s="auto", **CONFIGS[name])
    specimen = build_specimen(p, make_packing(p, cache_path=packings))
    start = time.perf_counter()
    summary = run_test(TEST, out / name, specimen, options={"strain_per_sample": args.strain_per_sample,
                                                           "snapshot_strains": [], "factor": args.factor},
                       checkpoint_every=None, progress=False)
    seconds = time.perf_counter() - start
    rows = TEST.last_stop.records
    strains = np.array([row["strain"] for row in rows])
    stresses = np.array([row["platen_stress_pa"] for row in rows])
    peak = int(np.argmax(stresses))
    eps_c, f_c = float(strains[peak]), float(stresses[peak])
    at = {}
    for factor in AT:
        later = np.flatnonzero(strains >= factor * eps_c) if factor > 1.0 else np.array([peak])
        if later.size:
            row = rows[int(later[0])]
            at[f"{factor:g}"] = {"stress_over_fc": row["platen_stress_pa"] / f_c, **shares(row)}
        else:
            at[f"{factor:g}"] = None                    # not reached before the test's end
    return {"config": name, "overrides": CONFIGS[name],
            "bonds": {key: p.as_dict()[key] for key in ("bond_law", "bond_youngs_modulus_pa", "bond_tensile_strength_pa",
                                                          "bond_shear_strength_pa", "bond_softening_onset",
                                                          "bond_fracture_energy_j_m2", "platen_sliding_friction")},
            "bond_curve_in_tension": tension_softening_ends(specimen.state),
            "eurocode": eurocode_comparison(strains, stresses, peak),
            "compressive_strength_mpa": f_c / 1e6, "strain_at_peak": eps_c,
            "summary_strain_at_peak": summary["strain_at_peak"], "end": summary["stop_reason"],
            "steps": summary["steps"], "time_step_s": summary["time_step_s"], "seconds": seconds, "at_eps_c_multiples": at,
            "curve": [shares(row) for row in rows[::args.curve_every]]}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--preset", default="small")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--configs", nargs="+", default=list(CONFIGS), choices=list(CONFIGS))
    parser.add_argument("--factor", type=float, default=3.2, help="end at this × ε_c")
    parser.add_argument("--strain-per-sample", type=float, default=1e-5)
    parser.add_argument("--curve-every", type=int, default=20, help="keep every N-th row in the JSON's curve")
    parser.add_argument("--out", default="benchmark_plateau")
    parser.add_argument("--output", default=None, help="also write the JSON here")
    args = parser.parse_args(argv)
    out = Path(args.out)
    result = {"benchmark": "softening_plateau", "invocation": " ".join(sys.argv), "preset": args.preset,
              "seed": args.seed, "factor": args.factor, "planes": list(PLANES),
              "machine": {"platform": platform.platform(), "cpus": os.cpu_count(),
                          "numba_threads": os.environ.get("NUMBA_NUM_THREADS")},
              "configs": {}}
    for name in args.configs:
        result["configs"][name] = run_config(name, args, out / "packings", out)
        brief = {k: v for k, v in result["configs"][name].items() if k != "curve"}
        print(json.dumps(brief), file=sys.stderr, flush=True)
        if args.output:
            Path(args.output).write_text(json.dumps(result, indent=1))
    print(json.dumps(result, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
