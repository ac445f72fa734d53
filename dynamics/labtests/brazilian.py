"""Brazilian (tensile splitting) test of a disc between two platens (SPEC 4.5).

The disc (axis y, diameter D, thickness t) is compressed across its diameter along z by the
platen rig of ``labtests.uniaxial``; with P the mean force of the two platens, the tensile
splitting strength is f_ct,sp = 2 P_max/(π D t). The crack pattern picture shows every
broken bond projected on the disc face (XZ), coloured by break mode.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from ..output import load_checkpoint, read_series
from .uniaxial import run_platen_test


def splitting_strength(force_n, diameter_m, thickness_m):
    """f_ct,sp = 2 P/(π D t) [Pa] for the platen force P [N] on a disc of diameter D and thickness t [m]."""
    return 2.0 * np.asarray(force_n, float) / (np.pi * diameter_m * thickness_m)


def splitting_summary(out_dir) -> dict:
    """Add P_max and 2 P_max/(π D t) to ``summary.json`` in ``out_dir``; returns the summary."""
    out = Path(out_dir)
    summary = json.loads((out / "summary.json").read_text())
    p = summary["inputs"]
    if p["shape"] != "disc":
        raise ValueError(f"the Brazilian test needs a disc specimen, got shape {p['shape']!r}")
    series = read_series(out)
    force = 0.5 * (series["top_force_n"] + series["bottom_force_n"])
    peak = int(np.argmax(force))
    summary["peak_force_n"] = float(force[peak])
    summary["splitting_strength_pa"] = float(splitting_strength(force[peak], p["diameter_m"], p["height_m"]))
    summary["platen_travel_at_peak"] = float(series["axial_strain"][peak])
    (out / "summary.json").write_text(json.dumps(summary, indent=1))
    return summary


def run_brazilian(specimen, out_dir, **options) -> dict:
    """Run the splitting test on a disc ``specimen``; ``options`` go to ``run_platen_test``."""
    if specimen is not None and specimen.parameters.shape != "disc":
        raise ValueError(f"the Brazilian test needs a disc specimen, got shape {specimen.parameters.shape!r}")
    run_platen_test(specimen, out_dir, label="brazilian", **options)
    return splitting_summary(out_dir)


def crack_pattern_plot(out_dir, path=None):
    """Picture: broken bonds of the final state projected on the disc face (XZ), by mode."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from ..plots import broken_bond_view, save_figure

    out = Path(out_dir)
    state, _, _ = load_checkpoint(out / "checkpoint.npz")
    summary = json.loads((out / "summary.json").read_text())
    figure, ax = plt.subplots(figsize=(6.2, 6.2))
    strength = summary.get("splitting_strength_pa", float("nan"))
    broken_bond_view(ax, state.positions, state.bonds, state.bond_break_mode, (0, 2),
                     f"Brazilian test: broken bonds, f_ct,sp = {strength / 1e6:.2f} MPa")
    ax.set_ylabel("z [mm] (loading direction)")
    return save_figure(figure, out / "crack_pattern.png" if path is None else path)
