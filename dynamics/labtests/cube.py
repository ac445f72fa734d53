"""Cube compression between platens (SPEC 4.5): the uniaxial driver on a ``prism`` specimen
whose section edge equals its height (presets ``cube``, 100 mm, and ``cube_small``, 50 mm).

σ = (F_top + F_bottom)/(2 a²); the other measurements are those of ``labtests.uniaxial``.
Cube strengths exceed cylinder strengths (platen friction confines the shorter specimen;
EN 206 tabulates f_ck,cube ≈ 1.2–1.25 f_ck,cyl), a check users can make with both presets.
"""
from __future__ import annotations

from ..scene import check_specimen_for
from .uniaxial import run_platen_test


def run_cube(specimen, out_dir, **options) -> dict:
    """Run the compression test on a cube (prism with edge = height); ``options`` go to ``run_platen_test``."""
    if specimen is not None:
        check_specimen_for("cube", specimen.parameters)
    return run_platen_test(specimen, out_dir, label="cube", **options)
