"""Impact of a rigid-ish steel sphere on a concrete disc at a given speed (SPEC 4.5).

The disc (axis z, preset ``impact_disc``) rests on a fixed rigid plane; the sphere (type 1,
never bonded, Hertz–Mindlin contact with the concrete particles) starts just above the
centre of the top face moving down at v. After ``duration`` the driver counts broken bonds
by mode and the fragments: connected groups of ≥ 2 concrete particles joined by intact
bonds (single particles that lost all bonds are counted separately). ``impact_series``
repeats this over several speeds and writes ``impact.json`` after each one.

Default duration: gap/v + 2e-4 s, a few Hertz contact times t_c = 2.87 (m*²/(r* E*² v))^{1/5}
(≈ 70 μs for a 10 mm steel sphere at 10 m/s).

The series has no quasi-static indicator (``rate.quasi_static_indicator``, a column of every
quasi-static test): the impact is a dynamic test by design, the sphere's kinetic energy is its
load and no actuator does work on the disc, so E_k/W would measure nothing.
"""
from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from bondframe.modal import sphere_mass_and_inertia

from ..arguments import number
from ..output import run_provenance, run_status, saved_series, write_json_atomic
from ..scene import build_specimen, make_packing, parameters_from_mapping
from .rigs import support_plane
from .runner import LabTest, read_result, run_test

#: Impact speeds of the command and of a study [m/s].
DEFAULT_SPEEDS = (5.0, 10.0, 20.0, 40.0)
STEEL = {"density_kg_m3": 7850.0, "youngs_modulus_pa": 210e9, "poisson_ratio": 0.3}


def append_sphere(state, position, radius_m, velocity, density_kg_m3, youngs_modulus_pa, poisson_ratio, type_id=1):
    """A new State: ``state`` plus one unbonded sphere (mass ρ 4/3 π r³, I_p = 2/5 m r²); bonds unchanged."""
    mass, inertia = sphere_mass_and_inertia(radius_m, density_kg_m3)
    added = {"positions": np.asarray(position, float).reshape(1, 3),
             "velocities": np.asarray(velocity, float).reshape(1, 3), "angular_velocities": np.zeros((1, 3)),
             "radii": np.array([radius_m], float), "masses": np.array([mass], float),
             "rotary_inertias": np.array([inertia], float),
             "youngs_modulus": np.array([youngs_modulus_pa], float), "poisson_ratio": np.array([poisson_ratio], float),
             "type_id": np.array([type_id], np.int64), "fixed": np.zeros((1, 6), bool),
             "prescribed_velocity": np.zeros((1, 6)), "external_force": np.zeros((1, 6)),
             "accumulated_rotations": np.zeros((1, 3))}
    if not (np.isfinite(radius_m) and radius_m > 0):
        raise ValueError(f"sphere radius must be finite and > 0 m, got {radius_m!r}")
    return replace(state, **{name: np.concatenate([getattr(state, name), value]) for name, value in added.items()})


def fragments(bonds, intact, particles) -> dict:
    """Connected groups of ``particles`` (indices) joined by intact bonds: counts and largest share."""
    particles = np.asarray(particles, np.int64)
    n = int(particles.max()) + 1 if particles.size else 0
    kept = np.asarray(bonds)[np.asarray(intact)]
    graph = coo_matrix((np.ones(len(kept)), (kept[:, 0], kept[:, 1])), shape=(n, n))
    _, labels = connected_components(graph, directed=False)
    sizes = np.bincount(labels[particles])
    sizes = sizes[sizes > 0]
    return {"fragments": int(np.count_nonzero(sizes >= 2)), "single_particles": int(np.count_nonzero(sizes == 1)),
            "largest_fragment_share": float(sizes.max() / particles.size) if sizes.size else 0.0}


class SingleImpact(LabTest):
    """One impact in its own folder: the sphere (options ``speed_m_s``, ``sphere_radius_m``,
    ``duration_s``, ``gap_m``) starts ``gap_m`` above the centre of the top face; the run lasts
    ``duration_s``. Its summary is ``row.json``: broken bonds, fragments, rebound speed."""

    name = "impact-speed"
    needs = "a flat cylinder (shape 'cylinder', axis z, height_m < diameter_m)"
    summary_file = "row.json"

    def fits(self, p):
        return p.shape == "cylinder" and p.height_m < p.diameter_m

    def set_up(self, specimen, options):
        state = specimen.state
        speed, radius, gap = options["speed_m_s"], options["sphere_radius_m"], options["gap_m"]
        if not (np.isfinite(speed) and speed > 0):
            raise ValueError(f"impact speed must be finite and > 0 m/s, got {float(speed)!r}")
        top = float(np.max(state.positions[:, 2] + state.radii))
        centre = state.positions[:, :2].mean(axis=0)
        state = append_sphere(state, (centre[0], centre[1], top + radius + gap), radius, (0.0, 0.0, -speed),
                              STEEL["density_kg_m3"], STEEL["youngs_modulus_pa"], STEEL["poisson_ratio"])
        return state, {"sphere": int(state.n_particles - 1)}

    def rig(self, state, p, layout, options, initial_positions):
        return ImpactRig(state, p, layout["sphere"])

    def labels(self, state, materials):
        return None

    def duration(self, options) -> float:
        """gap/v + 2e-4 s unless ``duration_s`` is given."""
        given = options["duration_s"]
        return options["gap_m"] / options["speed_m_s"] + 2e-4 if given is None else float(given)

    def step_budget(self, p, options, time_step_s):
        return int(np.ceil(self.duration(options) / time_step_s))

    def sample_every(self, p, options, time_step_s):
        return max(1, self.step_budget(p, options, time_step_s) // 400)

    def summarise(self, run):
        state, sphere = run.state, run.layout["sphere"]
        modes = np.bincount(state.bond_break_mode, minlength=4)
        np.savez_compressed(run.out / "final_bonds.npz", positions=state.positions[:sphere], bonds=state.bonds,
                            bond_break_mode=state.bond_break_mode)
        return {"speed_m_s": float(run.options["speed_m_s"]), "broken_bonds": int(modes[1:].sum()),
                "broken_fraction": float(modes[1:].sum() / max(state.n_bonds, 1)),
                "broken_by_mode": {"tension": int(modes[1]), "compression": int(modes[2]), "shear": int(modes[3])},
                **fragments(state.bonds, state.bond_intact, np.arange(sphere)),
                "rebound_velocity_m_s": float(state.velocities[sphere, 2]),
                "sphere_radius_m": run.options["sphere_radius_m"], "duration_s": self.duration(run.options),
                "steps": self.step_budget(run.parameters, run.options, run.engine.time_step),
                "run_seconds": run.seconds}


class ImpactRig:
    """The fixed support under the disc and the sphere's measurements."""

    def __init__(self, state, p, sphere):
        self.support = support_plane(state, p, np.arange(sphere))  # its position comes from a checkpoint on resume
        self.walls = (self.support,)
        self.sphere = sphere

    def quantities(self, labels=None) -> dict:
        sphere = self.sphere
        return {"sphere_z_m": lambda e: float(e.state.positions[sphere, 2]),
                "sphere_vz_m_s": lambda e: float(e.state.velocities[sphere, 2]),
                "broken_bonds": lambda e: int(np.count_nonzero(~e.state.bond_intact)),
                "support_force_n": lambda e: self.support.normal_force}


SINGLE_IMPACT = SingleImpact()


def run_impact(specimen, speed_m_s, out_dir, sphere_radius_m=0.010, duration_s=None, gap_m=1e-4,
               progress=False, parallel=None, resume=False, checkpoint_every="auto") -> dict:
    """One impact; writes series.csv, breakage.csv, checkpoints, VTU at start/end and, when it is
    done, ``row.json`` in ``out_dir``; returns the row. ``resume``: continue from the checkpoint
    in ``out_dir`` when there is one; a finished impact is read back."""
    options = {"speed_m_s": float(speed_m_s), "sphere_radius_m": float(sphere_radius_m),
               "duration_s": None if duration_s is None else float(duration_s), "gap_m": float(gap_m)}
    resume = resume and run_status(out_dir) != "absent"
    return run_test(SINGLE_IMPACT, out_dir, None if resume else specimen, options=options, progress=progress,
                    parallel=parallel, resume=resume, checkpoint_every=checkpoint_every)


class ImpactTest(LabTest):
    """A series of impacts on copies of one disc, one speed each (``run_impact`` in ``speed_<v>/``)."""

    name = "impact"
    uses_scene_packing = False
    needs = SingleImpact.needs
    summary_file = "impact.json"
    help = "steel sphere on a concrete disc at several speeds"
    description = """\
A steel sphere hits a bonded-particle concrete disc lying on a rigid support, once per
speed of --speeds, each time on a fresh copy of the same disc: broken bonds by mode, fragments and
the rebound speed against the impact speed. Default preset `impact_disc` (80 x 20 mm). Writes
impact.json (one row per speed) and a folder speed_<v>/ per speed with its series, VTU snapshots
and final_bonds.npz."""
    results_line = None
    fits = SingleImpact.fits
    #: a study runs the command's default speeds and reads each speed's broken fraction and fragments
    study_outputs = {f"{what}_at_{speed:g}_m_s": (f"{label} at {speed:g} m/s", f"{short} {speed:g}")
                     for speed in DEFAULT_SPEEDS
                     for what, label, short in (("broken_fraction", "broken bonds [-]", "broken"),
                                                ("fragments", "fragments", "frag."))}

    def study_options(self, strain_per_sample):
        return {"speeds": list(DEFAULT_SPEEDS), "sphere_radius_m": 0.010, "duration_s": None}

    def study_values(self, result):
        return {f"{what}_at_{row['speed_m_s']:g}_m_s": row[what] for row in result["runs"]
                for what in ("broken_fraction", "fragments")}

    def add_options(self, parser):
        parser.add_argument("--speeds", type=number(float, 0.0), nargs="+", default=list(DEFAULT_SPEEDS),
                            help="impact speeds [m/s] (> 0)")
        parser.add_argument("--sphere-radius", type=number(float, 0.0), default=0.010, help="steel sphere radius [m]")
        parser.add_argument("--duration", type=number(float, 0.0), default=None,
                            help="simulated time per impact [s] (default: the time to close the gap plus 0.2 ms)")

    def options_from_args(self, args, p):
        return {"speeds": args.speeds, "sphere_radius_m": args.sphere_radius, "duration_s": args.duration}

    def check_scene(self, p, materials):
        self.check_specimen(p)
        if materials is not None and not materials.single:
            raise ValueError("the impact test takes single-material scenes (its sphere is a type of its own)")

    def execute(self, p, out, options=None, materials=None, *, resume=False, announce=None, packing=None,
                progress=False, parallel=None, checkpoint_every="auto"):
        options = options or {}
        impact_series(p, options.get("speeds"), out, options.get("sphere_radius_m", 0.010), options.get("duration_s"),
                      progress=progress, parallel=parallel, resume=resume, checkpoint_every=checkpoint_every)
        return read_result(out, self)

    def finished_message(self, out, result):
        return f"impact: the run in {out} already finished ({len(result['runs'])} speeds); nothing to do"

    def format_summary(self, result):
        return "\n".join(f"  v = {row['speed_m_s']:5.1f} m/s: {row['broken_bonds']} broken bonds "
                         f"({100 * row['broken_fraction']:.1f} %), {row['fragments']} fragments"
                         for row in result["runs"])

    def figures(self, out):
        return [impact_figure(out)]


TEST = ImpactTest()


def impact_series(p, speeds, out_dir, sphere_radius_m=0.010, duration_s=None, progress=False, parallel=None,
                  resume=False, checkpoint_every="auto") -> list:
    """The same disc (seed ``p.seed``) hit at each speed; ``impact.json`` rewritten after every speed.

    ``run.json`` in ``out_dir`` holds the inputs; with ``resume`` they are read from it (``p``,
    ``speeds``, ``sphere_radius_m`` and ``duration_s`` may then be None), finished speeds are
    read back and an interrupted one continues from its checkpoint, giving the uninterrupted
    series' results.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    run_file = out / "run.json"
    if resume:
        saved = saved_series(out)
        p = parameters_from_mapping(saved["parameters"])
        speeds, sphere_radius_m, duration_s = saved["speeds"], saved["sphere_radius_m"], saved["duration_s"]
    else:
        TEST.check_specimen(p)
        speeds = [float(speed) for speed in speeds]
        bad = [speed for speed in speeds if not (np.isfinite(speed) and speed > 0)]
        if bad:
            raise ValueError(f"impact speed must be finite and > 0 m/s, got {bad[0]!r}")
        saved = {"label": "impact", "parameters": p.as_dict(), "speeds": speeds, "sphere_radius_m": sphere_radius_m,
                 "duration_s": duration_s, "finished": False, "provenance": run_provenance()}
        write_json_atomic(run_file, saved)
    packing = make_packing(p, out / "packing.npz")
    rows = []
    for speed in speeds:
        specimen = build_specimen(p, packing)
        rows.append(run_impact(specimen, float(speed), out / f"speed_{float(speed):g}", sphere_radius_m, duration_s,
                               progress=progress, parallel=parallel, resume=resume,
                               checkpoint_every=checkpoint_every))
        write_json_atomic(out / "impact.json", {"specimen": specimen.fabric, "inputs": p.as_dict(), "seed": p.seed,
                                                "runs": rows})
    saved["finished"] = True
    write_json_atomic(run_file, saved)
    return rows


def impact_figure(out_dir, path=None):
    """Picture: broken bonds and fragments against impact speed, and the broken bonds (top view) of the fastest."""
    from ..plots import broken_bond_view, pyplot, save_figure

    out = Path(out_dir)
    rows = json.loads((out / "impact.json").read_text())["runs"]
    speeds = [row["speed_m_s"] for row in rows]
    figure, (left, right) = pyplot().subplots(1, 2, figsize=(11, 4.8))
    left.plot(speeds, [100 * row["broken_fraction"] for row in rows], "ko-", label="broken bonds [%]")
    left.set_xlabel("impact speed [m/s]")
    left.set_ylabel("broken bonds [% of all bonds]")
    twin = left.twinx()
    twin.plot(speeds, [row["fragments"] for row in rows], "s--", color="tab:red", label="fragments (≥ 2 particles)")
    twin.set_ylabel("fragments", color="tab:red")
    left.set_title("impact of a steel sphere on a concrete disc")
    fastest = max(rows, key=lambda row: row["speed_m_s"])
    with np.load(out / f"speed_{fastest['speed_m_s']:g}" / "final_bonds.npz") as data:
        positions, bonds, mode = data["positions"], data["bonds"], data["bond_break_mode"]
    broken_bond_view(right, positions, bonds, mode, (0, 1),
                     f"broken bonds (top view) at {fastest['speed_m_s']:g} m/s")
    return save_figure(figure, out / "impact.png" if path is None else path)
