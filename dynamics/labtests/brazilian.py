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

from ..output import load_checkpoint
from ..scene import check_specimen_for
from .uniaxial import run_platen_test


def splitting_strength(force_n, diameter_m, thickness_m):
    """f_ct,sp = 2 P/(π D t) [Pa] for the platen force P [N] on a disc of diameter D and thickness t [m]."""
    return 2.0 * np.asarray(force_n, float) / (np.pi * diameter_m * thickness_m)


def splitting_values(series, p) -> dict:
    """P_max (mean of the two platens), 2 P_max/(π D t) and the platen travel at P_max from a platen series."""
    force = 0.5 * (series["top_force_n"] + series["bottom_force_n"])
    peak = int(np.argmax(force))
    return {"peak_force_n": float(force[peak]),
            "splitting_strength_pa": float(splitting_strength(force[peak], p.diameter_m, p.height_m)),
            "platen_travel_at_peak": float(series["axial_strain"][peak])}


def splitting_summary(out_dir) -> dict:
    """The summary of a finished Brazilian test in ``out_dir`` (``run_platen_test`` adds the
    splitting values of a disc); raises if the run was not on a disc."""
    summary = json.loads((Path(out_dir) / "summary.json").read_text())
    if summary["inputs"]["shape"] != "disc" or "splitting_strength_pa" not in summary:
        raise ValueError(f"the Brazilian test needs a disc specimen, got shape {summary['inputs']['shape']!r}")
    return summary


def run_brazilian(specimen, out_dir, **options) -> dict:
    """Run the splitting test on a disc ``specimen``; ``options`` go to ``run_platen_test``."""
    if specimen is not None:
        check_specimen_for("brazilian", specimen.parameters)
    return run_platen_test(specimen, out_dir, label="brazilian", **options)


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
