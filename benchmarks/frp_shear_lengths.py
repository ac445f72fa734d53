"""P_u of the FRP-to-concrete single-shear test against bonded length, with Chen & Teng (2001).

The concrete of preset ``small`` (f_c′ = 36.0 MPa from a uniaxial run with seed 0), a prism
100 × 50 × 30 mm (≈ 1,850 concrete particles), a 24 mm wide, 3 mm thick strip (8 spheres across) with
E_f t_f = 9,600 N/mm so that L_e = √(E_f t_f/√f_c′) = 40 mm, unbonded zone 9 mm, pulled at
``--speed``. The same packing serves every length (only the strip changes). For each bonded
length it records P_u, the Chen & Teng value, their ratio, the slip at P_u and where the failure
runs (share of the broken bonds that are concrete–concrete within 2 mean particle diameters of
the interface); then whether P_u rises with L and levels off near L_e and whether it lies within
30 % of the model for L ≥ L_e. A second series (``--factor-length``, seed of ``--seeds[0]``)
changes the strength of the FRP–concrete bonds (``--factors`` × the concrete bond strengths)
to show what governs P_u, and a third (``--rate-speeds``) repeats that length at other pull
speeds to show that the default one is slow enough.

    python benchmarks/frp_shear_lengths.py                       # 12 ... 81 mm, seeds 0 1 2
    python benchmarks/frp_shear_lengths.py --lengths 0.021 0.06 --seeds 0 --out /tmp/frp
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import time
from pathlib import Path

import numpy as np

from dynamics.labtests.frp_shear import (SMALL_PRESET_STRENGTH_PA, FrpShearGeometry, build_frp_specimen,
                                         concrete_packing, run_frp_shear)
from dynamics.scene import preset

RESULTS = Path(__file__).parent / "results" / "frp_shear_lengths.json"


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--lengths", type=float, nargs="+", default=[0.012, 0.021, 0.030, 0.042, 0.060, 0.081],
                        help="bonded lengths [m] (whole numbers of 3 mm rows)")
    parser.add_argument("--speed", type=float, default=0.5, help="pull speed [m/s]")
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    parser.add_argument("--factors", type=float, nargs="*", default=[1.0, 2.0, 3.0, 4.0],
                        help="interface strength factors of the second series (none: skip it)")
    parser.add_argument("--factor-length", type=float, default=0.060, help="bonded length of that series [m]")
    parser.add_argument("--rate-speeds", type=float, nargs="*", default=[0.2],
                        help="pull speeds [m/s] of the third series (at --factor-length; none: skip it)")
    parser.add_argument("--out", default="/tmp/frp_shear_lengths", help="folder of the runs")
    parser.add_argument("--json", default=str(RESULTS), help="where to write the table")
    args = parser.parse_args(argv)
    f_c = SMALL_PRESET_STRENGTH_PA
    rows, factor_rows, rate_rows = [], [], []
    cases = [(seed, length, None, args.speed, rows) for seed in args.seeds for length in args.lengths]
    cases += [(args.seeds[0], args.factor_length, factor, args.speed, factor_rows) for factor in args.factors]
    cases += [(args.seeds[0], args.factor_length, None, speed, rate_rows) for speed in args.rate_speeds]
    for seed, length, factor, speed, collection in cases:
        p = preset("small", seed=seed)
        g = FrpShearGeometry(bonded_length_m=length, pull_speed_m_s=speed,
                             **({} if factor is None else {"interface_strength_factor": factor}))
        name = f"L_{1e3 * length:.0f}mm" + ("" if factor is None else f"_interface_{factor:g}") + \
            ("" if speed == args.speed else f"_speed_{speed:g}")
        out = Path(args.out) / f"seed_{seed}" / name
        out.mkdir(parents=True, exist_ok=True)
        for name in ("run.json", "checkpoint.npz"):
            (out / name).unlink(missing_ok=True)
        start = time.perf_counter()
        specimen = build_frp_specimen(p, g, concrete_packing(p, g, Path(args.out) / f"seed_{seed}" / "packing.npz"))
        summary = run_frp_shear(p, g, out, f_c_pa=f_c, pull_per_sample_m=5e-6, progress=False, parallel=False,
                                specimen=specimen)
        failure = summary["failure"]
        row = {"seed": seed, "pull_speed_m_s": speed, "interface_strength_factor": g.interface_strength_factor, "bonded_length_m": summary["strip"]["bonded_length_m"],
               "ultimate_load_n": summary["ultimate_load_n"],
               "chen_teng_n": summary["chen_teng"]["ultimate_load_n"],
               "ratio": summary["ultimate_over_chen_teng"],
               "beta_l": summary["chen_teng"]["beta_l"],
               "slip_at_ultimate_m": summary["slip_at_ultimate_m"],
               "support_reaction_at_ultimate_n": summary["support_reaction_at_ultimate_n"],
               "free_strip_force_max_n": summary["free_strip_force_max_n"],
               "load_over_free_strip_force_median": summary["load_over_free_strip_force_median"],
               "broken_bonds": failure["broken_bonds"], "broken_bonds_by_pair": summary["broken_bonds_by_pair"],
               "concrete_within_2_diameters_fraction": failure["concrete_within_2_diameters_fraction"],
               "stop_reason": summary["stop_reason"], "steps": summary["steps"],
               "wall_seconds": time.perf_counter() - start}
        collection.append(row)
        print(f"seed {seed}, {speed:g} m/s, interface x{g.interface_strength_factor:g}, L = {1e3 * row['bonded_length_m']:5.1f} mm: P_u = {row['ultimate_load_n']:7.1f} N, Chen & Teng "
              f"{row['chen_teng_n']:7.1f} N, ratio {row['ratio']:.2f}, concrete within 2 d: "
              f"{row['concrete_within_2_diameters_fraction'] or 0:.2f}, {row['wall_seconds']:.0f} s", flush=True)
    effective = summary["chen_teng"]["effective_length_m"]
    table = []
    for length in sorted({r["bonded_length_m"] for r in rows}):
        these = [r for r in rows if r["bonded_length_m"] == length]
        values = np.array([r["ultimate_load_n"] for r in these])
        shares = [r["concrete_within_2_diameters_fraction"] for r in these]
        table.append({"bonded_length_m": length, "seeds": len(these), "ultimate_load_mean_n": float(values.mean()),
                      "ultimate_load_min_n": float(values.min()), "ultimate_load_max_n": float(values.max()),
                      "chen_teng_n": these[0]["chen_teng_n"], "ratio_of_mean": float(values.mean() / these[0]["chen_teng_n"]),
                      "free_strip_force_max_mean_n": float(np.mean([r["free_strip_force_max_n"] for r in these])),
                      "concrete_within_2_diameters_fraction_mean": float(np.mean([s or 0.0 for s in shares]))})
    lengths = np.array([r["bonded_length_m"] for r in table])
    loads = np.array([r["ultimate_load_mean_n"] for r in table])
    ratios = np.array([r["ratio_of_mean"] for r in table])
    short, long = lengths < effective, lengths >= effective
    checks = {
        "rises_below_effective_length": bool(np.all(np.diff(loads[short]) > 0)) if short.sum() > 1 else None,
        "long_over_short": float(loads[long].mean() / loads[short].mean()) if short.any() and long.any() else None,
        "spread_of_long_lengths": float((loads[long].max() - loads[long].min()) / loads[long].mean())
        if long.sum() > 1 else None,
        "within_30_percent_for_l_at_least_l_e": bool(np.all(np.abs(ratios[long] - 1) <= 0.30)) if long.any() else None,
        "every_seed_within_30_percent_for_l_at_least_l_e": bool(all(abs(r["ratio"] - 1) <= 0.30 for r in rows
                                                                    if r["bonded_length_m"] >= effective)),
    }
    result = {
        "what": "P_u of the near-end supported single-shear test against bonded length (bondframe frp-shear)",
        "scale": {"prism_m": [0.100, 0.050, 0.030], "strip_width_m": 0.024, "strip_thickness_m": 0.003,
                  "axial_rigidity_n_per_m": 9.6e6, "unbonded_length_m": 0.009, "effective_length_m": effective,
                  "particles": summary["specimen"]["particles"],
                  "concrete_particles": summary["specimen"]["concrete_particles"]},
        "concrete": "preset small (reference bond and particle parameters), f_c' = 36.0 MPa from a uniaxial run "
                    "of preset small with seed 0",
        "pull_speed_m_s": args.speed, "seeds": args.seeds, "time_step_s": summary["time_step_s"],
        "interface_strength_factor": FrpShearGeometry().interface_strength_factor,
        "table": table, "checks": checks, "runs": rows,
        "interface_strength_study": factor_rows, "pull_speed_study": rate_rows,
        "machine": f"{platform.machine()}, {os.cpu_count()} cores shared with other work, serial bond kernel",
    }
    Path(args.json).parent.mkdir(parents=True, exist_ok=True)
    Path(args.json).write_text(json.dumps(result, indent=1))
    for r in table:
        print(f"L = {1e3 * r['bonded_length_m']:4.0f} mm: P_u {r['ultimate_load_mean_n']:6.0f} N "
              f"[{r['ultimate_load_min_n']:.0f}, {r['ultimate_load_max_n']:.0f}], Chen & Teng {r['chen_teng_n']:6.0f} N, "
              f"ratio {r['ratio_of_mean']:.2f}, concrete within 2 d {r['concrete_within_2_diameters_fraction_mean']:.2f}")
    print(json.dumps(checks, indent=1))
    return result


if __name__ == "__main__":
    main()
