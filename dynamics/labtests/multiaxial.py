"""Multiaxial compression of a cube between walls: one run of the triaxial or biaxial test, and a
series of runs (one per lateral pressure or stress ratio) in sub-folders.

The cube (a ``prism`` with diameter_m = height_m) is loaded along z by two platens closing at
the strain rate (each at ε̇ h₀/2). The other faces are
- *triaxial*: four servo walls (``dynamics.servo.ServoWall``) holding the lateral pressure σ_lat.
  First the pressure is put on all six faces (the platens servo too), rising at the stress rate
  E_b ε̇ to σ_lat and then held (``confinement_times``); then the platens close at ε̇ while the
  four lateral walls keep σ_lat;
- *biaxial* at σ₂/σ₁ = r: the two x faces follow σ_x = r σ_z — servo walls whose target is r
  times the platen stress of the same step (r ≥ 0), or, for r < 0, an outward traction −r σ_z on
  the particles of the two x face layers (``servo.FaceTraction``: walls cannot pull); the y faces
  are free.
All walls share the friction ``wall_friction`` (default 0: brush platens, which do not confine
the faces they load). Compression is positive for every stress and strain. The axial strain is the
platen test's, ε_z = (h₀ − h)/h₀ with h the platen gap plus the largest overlap at each platen;
the lateral strains ε_x, ε_y are minus the least-squares stretch of the particles of the two face
layers of that axis that still hold a bond (``measurements.axis_stretch``; as strain gauges on the
faces — a wall's travel would follow only the outermost particle, and a particle broken loose
moves without straining anything), with walls or without. ε_v = ε_x + ε_y + ε_z. The series'
quasi-static indicator q = E_k/W (``rate.ActuatorWork``) counts the work of every wall (its normal
force over the travel of its plane, the confinement included) and of the tractions since the start.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from ..arguments import number
from ..integrate import kinetic_energy
from ..materials import Materials
from ..measurements import axial_strain, axis_stretch, bulk_properties, platen_stress
from ..output import read_series, run_provenance, run_status, saved_series, write_json_atomic
from ..scene import build_specimen, make_packing, parameters_from_mapping
from ..servo import FaceTraction, ServoWall
from ..walls import PlaneWall
from .cube import is_cube
from .measures import broken_by_pair
from .platen import TYPICAL_PEAK_STRAIN, sample_interval, step_budget
from .rate import ActuatorWork, traction_actuator, wall_actuator
from .rigs import platen_material
from .runner import LabTest, read_result, run_test
from .stops import DescendingBranchStop

AXES = "xyz"
#: The confinement is held for at least this many transit times L/c of a compression wave across the cube.
HOLD_TRANSITS = 20.0
#: The confinement is held for at least this fraction of its rise time.
HOLD_FRACTION = 0.25
#: A servo wall may strain the cube by this much per transit time L/c (its speed limit, at least ε̇ L).
STRAIN_PER_TRANSIT = 1e-4
#: Default friction of the walls: brush platens, which do not confine the faces they load.
WALL_FRICTION = 0.0
SERIES_COLUMNS = ("axial_strain", "axial_stress_pa", "strain_x", "strain_y", "stress_x_pa", "stress_y_pa",
                  "volumetric_strain", "broken_tension", "broken_compression", "broken_shear", "intact_bonds",
                  "load_carrying_contacts", "kinetic_energy_j", "quasi_static_indicator")


#: Richart, Brandtzaeg & Brown (1928): f_cc = f_c + 4.1 σ_lat.
RICHART_SLOPE = 4.1
#: Kupfer, Hilsdorf & Rüsch (1969), biaxial compression: σ₂/σ₁ → σ₁,peak / f_c.
KUPFER_POINTS = {0.0: 1.0, 0.5: 1.25, 1.0: 1.16}


def kupfer_gerstle_envelope(ratio):
    """σ₁,peak/f_c = (1 + 3.65 α)/(1 + α)² at α = σ₂/σ₁ in [0, 1] (Kupfer & Gerstle 1973, the fit to the 1969 tests)."""
    alpha = np.asarray(ratio, float)
    return (1.0 + 3.65 * alpha) / (1.0 + alpha) ** 2


def confinement_times(p, pressure_pa, lengths_m) -> tuple:
    """(rise, hold) [s] of the confining pressure: it rises at the stress rate E_b ε̇ and is held
    for max(``HOLD_FRACTION`` × rise, ``HOLD_TRANSITS`` × L/c), c = √(E_b/ρ), L the longest edge;
    (0, 0) without pressure."""
    if pressure_pa == 0:
        return 0.0, 0.0
    rise = pressure_pa / (p.bond_youngs_modulus_pa * p.strain_rate_per_s)
    transit = max(lengths_m) / wave_speed(p)
    return float(rise), float(max(HOLD_FRACTION * rise, HOLD_TRANSITS * transit))


def wave_speed(p) -> float:
    """c = √(E_b/ρ) [m/s]: the speed of a compression wave along the bonds."""
    return float(np.sqrt(p.bond_youngs_modulus_pa / p.density_kg_m3))


def servo_speed_limit(p, length_m) -> float:
    """The largest servo speed [m/s] along an edge of ``length_m``: max(ε̇ L, ``STRAIN_PER_TRANSIT`` c),
    fast enough to follow the loading and to seat the wall on the face within a few transit times."""
    return max(p.strain_rate_per_s * length_m, STRAIN_PER_TRANSIT * wave_speed(p))


def cube_layout(state, p, options) -> dict:
    """The rig's geometry (JSON): the bounding box of the particle surfaces, the face layers
    (particles whose surface lies within a largest diameter of a face) and the loading start."""
    x, r = state.positions, state.radii
    lower, upper = np.min(x - r[:, None], axis=0), np.max(x + r[:, None], axis=0)
    depth = 2.0 * float(r.max())
    faces = {axis: np.flatnonzero((x[:, k] + r >= upper[k] - depth) | (x[:, k] - r <= lower[k] + depth)).tolist()
             for k, axis in enumerate(AXES)}
    high = {axis: np.flatnonzero(x[:, k] + r >= upper[k] - depth).tolist() for k, axis in enumerate(AXES)}
    low = {axis: np.flatnonzero(x[:, k] - r <= lower[k] + depth).tolist() for k, axis in enumerate(AXES)}
    lengths = (upper - lower).tolist()
    start = sum(confinement_times(p, options["lateral_pressure_pa"], lengths)) if options["kind"] == "triaxial" else 0.0
    return {"lower_m": lower.tolist(), "upper_m": upper.tolist(), "lengths_m": lengths, "faces": faces,
            "high_faces": high, "low_faces": low, "loading_starts_s": start}


class MultiaxialRig:
    """The platens, servo walls or tractions of one multiaxial run and the measurements of its series,
    with the work they did (``work``, ``rate.ActuatorWork``)."""

    def __init__(self, state, p, layout, options, initial_positions):
        self.state, self.parameters, self.options = state, p, options
        lower, upper = np.asarray(layout["lower_m"]), np.asarray(layout["upper_m"])
        self.lengths = np.asarray(layout["lengths_m"])
        self.areas = [float(self.lengths[1] * self.lengths[2]), float(self.lengths[0] * self.lengths[2]),
                      float(self.lengths[0] * self.lengths[1])]
        self.faces = {axis: np.asarray(layout["faces"][axis], np.int64) for axis in AXES}
        self.face_positions = {axis: np.asarray(initial_positions, float)[self.faces[axis]] for axis in AXES}
        self.loading_starts_s = float(layout["loading_starts_s"])
        self.height = float(self.lengths[2])
        material = dict(platen_material(p), sliding_friction=options["wall_friction"])
        centre = 0.5 * (lower + upper)
        speed = 0.5 * p.strain_rate_per_s * self.height
        self.pairs, self.tractions = {}, ()

        def face_point(k, side):
            point = centre.copy()
            point[k] = (lower if side < 0 else upper)[k]
            return point

        def unit(k, sign):
            vector = np.zeros(3)
            vector[k] = sign
            return vector

        def servo_pair(k, target, until=np.inf, closing_speed=0.0):
            limit = servo_speed_limit(p, self.lengths[k])
            return tuple(ServoWall(face_point(k, side), unit(k, -side), self.areas[k], target, limit, until,
                                   unit(k, -side) * closing_speed, name=f"{AXES[k]}_{'low' if side < 0 else 'high'}",
                                   **material) for side in (-1, 1))

        if options["kind"] == "triaxial":
            pressure, start = options["lateral_pressure_pa"], self.loading_starts_s
            rise, _ = confinement_times(p, pressure, self.lengths.tolist())

            def confinement(state):
                return pressure if rise <= 0 else pressure * min(1.0, state.time / rise)

            self.bottom, self.top = servo_pair(2, confinement, start, speed)
            self.pairs = {"x": servo_pair(0, confinement), "y": servo_pair(1, confinement)}
        else:
            self.bottom, self.top = (PlaneWall(face_point(2, side), unit(2, -side), unit(2, -side) * speed,
                                               name=f"{'bottom' if side < 0 else 'top'}_platen", **material)
                                     for side in (-1, 1))
            ratio = options["stress_ratio"]
            if ratio >= 0:
                self.pairs = {"x": servo_pair(0, lambda state: ratio * self.stress())}
            else:
                self.tractions = tuple(
                    FaceTraction(layout[f"{side}_faces"]["x"], unit(0, sign), self.areas[0],
                                 lambda state: -ratio * self.stress(), state.radii, name=f"x_{side}_traction")
                    for side, sign in (("low", -1.0), ("high", 1.0)))
        planes = (self.bottom, self.top, *[wall for pair in self.pairs.values() for wall in pair])
        self.walls = (*planes, *self.tractions)
        self.work = ActuatorWork([wall_actuator(wall) for wall in planes]
                                 + [traction_actuator(traction, state) for traction in self.tractions])
        self.contacts = None                    # set by the runner once the engine is built

    # -- measurements -----------------------------------------------------------------------
    def strain(self) -> float:
        """ε_z = (h₀ − h)/h₀ between the platens (compression positive)."""
        return float(axial_strain(self.height, self.top.point[2], self.bottom.point[2],
                                  self.top.max_overlap, self.bottom.max_overlap))

    def stress(self) -> float:
        """σ_z = (F_top + F_bottom)/(2 A_z) [Pa] (compression positive)."""
        return platen_stress(self.top.normal_force, self.bottom.normal_force, self.areas[2])

    def strain_along(self, axis) -> float:
        """ε along ``axis`` ('x' or 'y'), compression positive: minus the stretch of the particles of its
        two face layers that still hold a bond (a particle broken loose moves with no strain)."""
        k, state = AXES.index(axis), self.state
        bonded = np.zeros(state.n_particles, bool)
        bonded[state.bonds[state.bond_intact].ravel()] = True
        kept = bonded[self.faces[axis]]
        return -axis_stretch(self.face_positions[axis][kept], state.positions[self.faces[axis][kept]], k)

    def stress_along(self, axis) -> float:
        """σ along ``axis`` [Pa], compression positive: the mean of its two walls, or minus the traction."""
        k = AXES.index(axis)
        if axis in self.pairs:
            low, high = self.pairs[axis]
            return platen_stress(high.normal_force, low.normal_force, self.areas[k])
        if axis == "x" and self.tractions:
            return -sum(traction.force for traction in self.tractions) / (2.0 * self.areas[k])
        return 0.0

    def quantities(self, labels=None) -> dict:
        """Series columns → f(engine) for ``RunOutput`` (``SERIES_COLUMNS``)."""
        state = self.state

        def broken(mode):
            return lambda engine: int(np.count_nonzero(state.bond_break_mode == mode))

        return {"axial_strain": lambda engine: self.strain(), "axial_stress_pa": lambda engine: self.stress(),
                "strain_x": lambda engine: self.strain_along("x"), "strain_y": lambda engine: self.strain_along("y"),
                "stress_x_pa": lambda engine: self.stress_along("x"),
                "stress_y_pa": lambda engine: self.stress_along("y"),
                "volumetric_strain": lambda engine: self.strain() + self.strain_along("x") + self.strain_along("y"),
                "broken_tension": broken(1), "broken_compression": broken(2), "broken_shear": broken(3),
                "intact_bonds": lambda engine: int(np.count_nonzero(state.bond_intact)),
                "load_carrying_contacts": lambda engine: int(self.contacts.load_carrying_contacts),
                "kinetic_energy_j": lambda engine: kinetic_energy(state),
                "quasi_static_indicator": lambda engine: self.work.indicator(state)}


class LoadingStop(DescendingBranchStop):
    """The platen test's stop rule on σ_z, ε_z, from the start of the axial loading on (the
    confinement before it neither counts as a peak nor ends the run)."""

    def __init__(self, rig, every, progress=None):
        super().__init__(rig, every, progress)
        self.starts_s = rig.loading_starts_s

    def __call__(self, engine) -> bool:
        if engine.state.time < self.starts_s:
            return False
        return super().__call__(engine)


def run_values(series, kind, value) -> dict:
    """The values of one run at its peak axial stress (series columns of ``MultiaxialRig``)."""
    stress, strain = series["axial_stress_pa"], series["axial_strain"]
    peak = int(np.argmax(stress))
    values = {"peak_axial_stress_pa": float(stress[peak]), "axial_strain_at_peak": float(strain[peak]),
              "stress_x_at_peak_pa": float(series["stress_x_pa"][peak]),
              "stress_y_at_peak_pa": float(series["stress_y_pa"][peak]),
              "strain_x_at_peak": float(series["strain_x"][peak]), "strain_y_at_peak": float(series["strain_y"][peak]),
              "volumetric_strain_at_peak": float(series["volumetric_strain"][peak]),
              "broken_at_peak": int(series["broken_tension"][peak] + series["broken_compression"][peak]
                                    + series["broken_shear"][peak])}
    if value == 0:              # no lateral stress: the Poisson ratio at 0.4 of the peak
        lateral = -0.5 * (series["strain_x"] + series["strain_y"]) if kind == "triaxial" else -series["strain_y"]
        values["poisson_ratio_0.4"] = bulk_properties(strain, stress, lateral).poisson_ratio
    return values


class MultiaxialRun(LabTest):
    """One run: options ``kind`` ('triaxial' or 'biaxial'), ``lateral_pressure_pa`` or
    ``stress_ratio``, ``wall_friction``, ``strain_per_sample``."""

    keeps_peak_state = False

    def __init__(self, name):
        self.name = name

    needs = "a cube (shape 'prism' with diameter_m = height_m)"

    def fits(self, p):
        return is_cube(p)

    def set_up(self, specimen, options):
        return specimen.state, cube_layout(specimen.state, specimen.parameters, options)

    def rig(self, state, p, layout, options, initial_positions):
        return MultiaxialRig(state, p, layout, options, initial_positions)

    def sample_every(self, p, options, time_step_s):
        return sample_interval(p, options["strain_per_sample"], time_step_s)

    def _confinement_steps(self, p, options, time_step_s):
        if options["kind"] != "triaxial":
            return 0
        lengths = [p.diameter_m, p.diameter_m, p.height_m]
        return int(np.ceil(sum(confinement_times(p, options["lateral_pressure_pa"], lengths)) / time_step_s))

    def step_budget(self, p, options, time_step_s):
        return self._confinement_steps(p, options, time_step_s) + step_budget(p, time_step_s)

    def expected_steps(self, p, options, time_step_s):
        planned = int(np.ceil(p.stop_strain_factor * TYPICAL_PEAK_STRAIN / (p.strain_rate_per_s * time_step_s)))
        return self._confinement_steps(p, options, time_step_s) + min(planned, step_budget(p, time_step_s))

    def stop(self, rig, every, bar, options, out):
        return LoadingStop(rig, every, bar)

    def summarise(self, run):
        series = read_series(run.out)
        value = run.options["lateral_pressure_pa" if run.options["kind"] == "triaxial" else "stress_ratio"]
        summary = {"test": self.name, **run.options, **run_values(series, run.options["kind"], value),
                   "loading_starts_s": run.layout["loading_starts_s"], "bonds": int(run.state.n_bonds),
                   "broken_bonds_by_pair": broken_by_pair(run.state, run.labels), "stop_reason": run.reason,
                   "steps": int(run.state.step), "time_step_s": run.engine.time_step, "run_seconds": run.seconds}
        return summary


def fit_confinement_slope(lateral_pa, peak_pa) -> dict:
    """Least-squares line f_cc = f_c + k σ_lat through the (σ_lat, f_cc) pairs: {slope k, intercept f_c [Pa]}.

    ValueError with fewer than two distinct lateral pressures."""
    x, y = np.asarray(lateral_pa, float), np.asarray(peak_pa, float)
    if x.shape != y.shape or np.unique(x).size < 2:
        raise ValueError(f"the slope of f_cc = f_c + k σ_lat needs at least two distinct lateral pressures; "
                         f"got {x.tolist()}")
    slope, intercept = np.polyfit(x, y, 1)
    return {"slope_k": float(slope), "intercept_pa": float(intercept)}


class MultiaxialSeries(LabTest):
    """A series of ``MultiaxialRun`` on copies of one cube (same packing and strengths), one run
    per value of the option ``values_key``, each in ``<folder_prefix>_<value>/``; ``summary.json``
    (rewritten after every run) holds one row per run and what the test draws from them."""

    kind = "triaxial"
    values_key = "lateral_pressures_pa"
    run_key = "lateral_pressure_pa"
    folder_prefix = "pressure"
    default_values = ()
    needs = MultiaxialRun.needs
    results_line = "results in {out}/ (summary.json, one folder per run with its series.csv, breakage.csv, *.vtu; *.png)"

    def fits(self, p):
        return is_cube(p)

    def __init__(self):
        self.single = MultiaxialRun(f"{self.name}-run")

    def folder(self, out, value) -> Path:
        return Path(out) / f"{self.folder_prefix}_{value:g}"

    def run_options(self, options, value) -> dict:
        return {"kind": self.kind, self.run_key: float(value), "wall_friction": float(options["wall_friction"]),
                "strain_per_sample": float(options["strain_per_sample"])}

    def check_options(self, options):
        """ValueError naming a bad option value."""

    def study_options(self, strain_per_sample):
        return {self.values_key: list(self.default_values), "wall_friction": WALL_FRICTION,
                "strain_per_sample": float(strain_per_sample)}

    def combine(self, rows, p, options) -> dict:
        """What the test draws from its runs (added to the summary)."""
        return {}

    def execute(self, p, out, options=None, materials=None, *, resume=False, announce=None, packing=None,
                progress=False, parallel=None, checkpoint_every="auto"):
        out = Path(out)
        out.mkdir(parents=True, exist_ok=True)
        run_file = out / "run.json"
        if resume:
            saved = saved_series(out)
            if saved["finished"]:
                return read_result(out, self)
            p, options = parameters_from_mapping(saved["parameters"]), saved["options"]
            materials = Materials.from_dict(saved["materials"]) if saved.get("materials") else None
        else:
            self.check_specimen(p)
            options = dict(self.study_options(1e-5), **(options or {}))
            self.check_options(options)
            saved = {"label": self.name, "parameters": p.as_dict(), "options": options, "finished": False,
                     "materials": None if materials is None or materials.single else materials.as_dict(),
                     "provenance": run_provenance()}
            write_json_atomic(run_file, saved)
        packing = make_packing(p, out / "packing.npz") if packing is None else packing
        rows = []
        for value in options[self.values_key]:
            folder = self.folder(out, value)
            common = dict(progress=progress, parallel=parallel, checkpoint_every=checkpoint_every)
            if resume and run_status(folder) != "absent":
                row = run_test(self.single, folder, None, resume=True, **common)
            else:
                specimen = build_specimen(p, packing, materials=materials)
                if announce is not None:
                    announce(f"{self.name} {self.run_key} = {value:g}: " + self.describe(specimen))
                row = run_test(self.single, folder, specimen, options=self.run_options(options, value), **common)
            rows.append(row)
            fabric = json.loads((self.folder(out, options[self.values_key][0]) / "run.json").read_text())["fabric"]
            summary = {"test": self.name, "inputs": p.as_dict(), "seed": p.seed, "options": options, "runs": rows,
                       "run_seconds": sum(r["run_seconds"] for r in rows), "specimen": fabric}
            write_json_atomic(out / self.summary_file, summary)
        summary.update(self.combine(rows, p, options))
        summary["provenance"] = run_provenance()
        write_json_atomic(out / self.summary_file, summary)
        saved["finished"] = True
        write_json_atomic(run_file, saved)
        return summary

    def finished_message(self, out, result):
        return f"{self.name}: the run in {out} already finished ({len(result['runs'])} runs); nothing to do"

    def add_options(self, parser):
        parser.add_argument("--strain-per-sample", type=number(float, 0.0), default=1e-5,
                            help="platen travel / h₀ between two rows of each series.csv")
        parser.add_argument("--wall-friction", type=number(float, 0.0, strict=False), default=WALL_FRICTION,
                            help="sliding friction of every wall and platen (default 0: brush platens)")

    def options_from_args(self, args, p):
        options = {self.values_key: list(getattr(args, self.values_key)), "wall_friction": args.wall_friction,
                   "strain_per_sample": args.strain_per_sample}
        self.check_options(options)
        return options


def check_common_options(options):
    """The options every series shares: a positive sampling, a friction ≥ 0, at least one value."""
    if not (np.isfinite(options["strain_per_sample"]) and options["strain_per_sample"] > 0):
        raise ValueError(f"--strain-per-sample {options['strain_per_sample']!r} must be a number > 0")
    if not (np.isfinite(options["wall_friction"]) and options["wall_friction"] >= 0):
        raise ValueError(f"--wall-friction {options['wall_friction']!r} must be a finite number >= 0")
