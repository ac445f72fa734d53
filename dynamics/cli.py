"""``bondframe uniaxial | cube | brazilian | impact``: the laboratory tests from the command line.

Hooked into ``bondframe/cli.py`` through ``add_commands(subparsers)``. Every SPEC 4.2
parameter can be set: ``--preset`` picks a starting point, ``--scene FILE`` (JSON/TOML)
and ``--set KEY=VALUE`` change any parameter of ``dynamics.scene.SceneParameters``.
Ctrl-C leaves a checkpoint in ``--out``; the same command with ``--resume`` continues.
"""
from __future__ import annotations

import json
import sys
from pathlib import Path

from .scene import PRESETS, load_scene_file, parameters_from_mapping, preset


def _common(parser, default_preset):
    parser.add_argument("--preset", default=default_preset, choices=sorted(PRESETS),
                        help=f"starting parameter set (default: {default_preset})")
    parser.add_argument("--scene", help="JSON or TOML scene file: any SceneParameters keys (and 'preset')")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                        help="override one parameter, e.g. --set bond_tensile_strength_pa=4e7 (repeatable)")
    parser.add_argument("--seed", type=int, help="random seed of the packing and the bond strengths")
    parser.add_argument("--out", required=True, help="output folder")
    parser.add_argument("--resume", action="store_true", help="continue the interrupted run in --out")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    parser.add_argument("--no-plots", action="store_true", help="skip the figures")
    parser.add_argument("--serial", action="store_true", help="single-threaded bond kernel")


def add_commands(subparsers):
    """Add the ``uniaxial``, ``cube``, ``brazilian`` and ``impact`` sub-commands."""
    for name, default, help_text, handler in (
            ("uniaxial", "small", "uniaxial compression of a cylinder (SPEC 4.3)", uniaxial_command),
            ("cube", "cube_small", "compression of a cube between platens (SPEC 4.5)", cube_command),
            ("brazilian", "disc_small", "Brazilian splitting of a disc, 2P/(π D t) (SPEC 4.5)", brazilian_command)):
        parser = subparsers.add_parser(name, help=help_text, description=help_text)
        _common(parser, default)
        _platen_options(parser)
        parser.set_defaults(handler=handler)
    parser = subparsers.add_parser("impact", help="steel sphere on a concrete disc at several speeds (SPEC 4.5)")
    _common(parser, "impact_disc")
    parser.add_argument("--speeds", type=float, nargs="+", default=[5.0, 10.0, 20.0, 40.0],
                        help="impact speeds [m/s]")
    parser.add_argument("--sphere-radius", type=float, default=0.010, help="steel sphere radius [m]")
    parser.add_argument("--duration", type=float, default=None, help="simulated time per impact [s]")
    parser.set_defaults(handler=impact_command)


def _platen_options(parser):
    parser.add_argument("--strain-per-sample", type=float, default=1e-5,
                        help="platen travel / h₀ between two rows of series.csv (default 1e-5)")
    parser.add_argument("--checkpoint-every", type=int, default=20000, help="steps between checkpoints")
    parser.add_argument("--snapshot-strains", type=float, nargs="*", default=[],
                        help="axial strains at which to write extra VTU snapshots")


def _parse_value(text):
    try:
        return json.loads(text)
    except json.JSONDecodeError:
        return text


def parameters_from_args(args):
    """SceneParameters from --preset / --scene / --set / --seed (later ones win)."""
    overrides = {}
    for item in args.set:
        if "=" not in item:
            raise ValueError(f"--set {item!r}: expected KEY=VALUE")
        key, value = item.split("=", 1)
        overrides[key.strip()] = _parse_value(value.strip())
    if args.seed is not None:
        overrides["seed"] = args.seed
    if args.scene:
        return load_scene_file(args.scene, **overrides)
    return preset(args.preset, **overrides)


def example_arguments(description, default_out, default_preset, argv=None):
    """The command line of the example scripts: ``[OUT] [--seed N] [--preset NAME]``."""
    import argparse

    parser = argparse.ArgumentParser(description=description, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("out", nargs="?", default=default_out)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--preset", default=default_preset, choices=sorted(PRESETS))
    parser.add_argument("--speeds", type=float, nargs="+", default=[5.0, 10.0, 20.0, 40.0],
                        help="impact speeds [m/s] (impact example only)")
    return parser.parse_args(argv)


def _fail(message):
    print(f"error: {message}", file=sys.stderr)
    return 2


def _run_platen(args, label):
    from .labtests.uniaxial import run_platen_test
    from .scene import build_specimen, make_packing

    out = Path(args.out)
    try:
        if args.resume:
            specimen = None
        else:
            parameters = parameters_from_args(args)
            out.mkdir(parents=True, exist_ok=True)
            specimen = build_specimen(parameters, make_packing(parameters, out / "packing.npz"))
            print(f"{label}: {specimen.fabric['particles']} particles, {specimen.fabric['bonds']} bonds "
                  f"({specimen.fabric['bonds_per_particle_mean']:.2f} per particle), seed {parameters.seed}")
        summary = run_platen_test(specimen, out, strain_per_sample=args.strain_per_sample,
                                  checkpoint_every=args.checkpoint_every, snapshot_strains=args.snapshot_strains,
                                  progress=not args.no_progress, resume=args.resume, label=label,
                                  parallel=False if args.serial else None)
    except (ValueError, FileNotFoundError) as error:
        return _fail(error)
    except KeyboardInterrupt:
        print(f"\ninterrupted: checkpoint written in {out}; continue with the same command and --resume",
              file=sys.stderr)
        return 130
    if label == "brazilian":
        from .labtests.brazilian import splitting_summary
        summary = splitting_summary(out)
    if not args.no_plots:
        from .plots import platen_test_figures
        platen_test_figures(out)
        if label == "brazilian":
            from .labtests.brazilian import crack_pattern_plot
            crack_pattern_plot(out)
    print(format_summary(summary))
    print(f"results in {out}/ (summary.json, series.csv, breakage.csv, *.vtu, *.png)")
    return 0


def format_summary(summary) -> str:
    """A few lines of the main results."""
    lines = [f"  f_c′ = {summary['compressive_strength_pa'] / 1e6:.2f} MPa at ε_c = {summary['strain_at_peak']:.5f}",
             f"  E_c(0.4) = {summary['secant_modulus_0.4_pa'] / 1e9:.2f} GPa, ν_c(0.4) = {summary['poisson_ratio_0.4']:.3f}",
             f"  Eurocode 2 at f_cm = f_c′: E_cm = {summary['eurocode']['secant_modulus_gpa']:.1f} GPa, "
             f"ε_c1 = {summary['eurocode']['strain_at_peak']:.5f}",
             f"  broken bonds: {100 * summary['broken_fraction_at_peak']:.1f} % at the peak, "
             f"{100 * summary['broken_fraction_at_end']:.1f} % at the end ({summary['stop_reason']})",
             f"  {summary['steps']} steps, {summary['run_seconds']:.1f} s"]
    if "splitting_strength_pa" in summary:      # a disc: the cylinder quantities do not apply
        lines[:3] = [f"  splitting strength 2P/(π D t) = {summary['splitting_strength_pa'] / 1e6:.2f} MPa "
                     f"(P_max = {summary['peak_force_n'] / 1e3:.2f} kN)"]
    return "\n".join(lines)


def uniaxial_command(args):
    return _run_platen(args, "uniaxial")


def cube_command(args):
    return _run_platen(args, "cube")


def brazilian_command(args):
    return _run_platen(args, "brazilian")


def impact_command(args):
    from .labtests.impact import impact_series, impact_figure

    try:
        parameters = parameters_from_args(args)
        rows = impact_series(parameters, args.speeds, args.out, sphere_radius_m=args.sphere_radius,
                             duration_s=args.duration, progress=not args.no_progress,
                             parallel=False if args.serial else None)
    except ValueError as error:
        return _fail(error)
    except KeyboardInterrupt:
        print("\ninterrupted: the speeds finished so far are in impact.json", file=sys.stderr)
        return 130
    if not args.no_plots:
        impact_figure(args.out)
    for row in rows:
        print(f"  v = {row['speed_m_s']:5.1f} m/s: {row['broken_bonds']} broken bonds "
              f"({100 * row['broken_fraction']:.1f} %), {row['fragments']} fragments")
    return 0


__all__ = ["add_commands", "parameters_from_args", "parameters_from_mapping"]
