"""Three-point bending of a notched beam (RILEM TC 50-FMC, scaled): load, deflection, CMOD, G_F.

The beam (shape ``beam``, ``scene.beam_geometry``: depth D along z, width b along y, length
4.5 D along x, a notch of depth a₀ = ``notch_depth_ratio`` D at mid-span, no bond across it)
lies on two rigid rollers (``walls.RollerWall``, radius ``ROLLER_RADIUS_RATIO`` D, axes along y)
at x = ±S/2, S = 4 D, and a third roller, the loading pin, presses on the top face at x = 0,
moving down at v = ε̇ D (``strain_rate_per_s`` ε̇). All three start just touching the beam.
Every sample (``travel_per_sample`` D of pin travel) the series records

- the load P: the vertical force of the beam on the pin, and the sum of the support reactions;
- the mid-span deflection δ: pin travel relative to the supports less the largest overlap at
  the pin and the mean of those at the supports (as the platen strain, SPEC 4.3), and the
  yoke deflection: the mean vertical displacement of the particles at mid-depth within r_max
  of x = 0 relative to the mean of those above the two supports (no contact indentation);
- the CMOD: the mean x of the bottom-face particles (lowest surface within 2 r_max of z = 0)
  within 2 r_max right of the notch less that of those left of it, less its initial value;
- broken bonds by mode, intact bonds, kinetic energy;
- the quasi-static indicator q = E_k/W (``rate.ActuatorWork``), W the work of the loading pin,
  the trapezoid of P over the pin travel summed over the samples (the supports stand still);

and the test stops on the descending branch when P ≤ ``stop_stress_fraction`` P_max, at the
CMOD limit (option), or when the pin has travelled ``max_strain`` D. The summary
(``dynamics.fracture``) holds P_max, σ_N = 3 P_max S/(2 b D²), the net-section value,
W₀ = ∫ P dδ, G_F = W₀/(b (D − a₀)) with and without the tail P_e δ_e, ℓ_ch = E G_F/f_t² when E
and f_t are given, and, without a notch, the flexural strength f_ct,fl = σ_N. Self-weight is
neglected (gravity only when the scene sets it; it is then not corrected for).
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from .. import fracture
from ..arguments import number, number_list
from ..integrate import kinetic_energy
from ..output import read_series
from ..scene import beam_geometry
from ..walls import RollerWall
from .measures import peak_record
from .rate import ActuatorWork
from .rigs import platen_material
from .runner import LabTest
from .stops import rig_parts_history, set_rig_parts_history

#: Radius of the rollers (the two supports and the loading pin) over the beam depth D.
ROLLER_RADIUS_RATIO = 0.15
#: A beam narrower than this many mean particle diameters is a thin beam (said in the summary).
MIN_WIDTH_DIAMETERS = 5.0
SERIES_COLUMNS = ("pin_travel_m", "deflection_m", "yoke_deflection_m", "load_n", "support_force_n", "cmod_m",
                  "broken_tension", "broken_compression", "broken_shear", "intact_bonds", "kinetic_energy_j",
                  "quasi_static_indicator")


def roller_height(positions, radii, x_axis, radius, above) -> float:
    """Height z of a roller axis (along y, at ``x_axis``) just touching the particles from above
    (``above``: the pin) or from below (a support): max/min of z_i ± √((R + r_i)² − (x_i − x)²)."""
    reach = (radius + radii) ** 2 - (positions[:, 0] - x_axis) ** 2
    near = reach > 0
    if not np.any(near):
        raise ValueError(f"no particle lies under or over a roller at x = {x_axis:g} m")
    rise = np.sqrt(reach[near])
    return float(np.max(positions[near, 2] + rise) if above else np.min(positions[near, 2] - rise))


def bending_layout(state, p) -> dict:
    """The rollers' axes and the particle sets of the deflection and CMOD measures (JSON)."""
    beam = beam_geometry(p)
    positions, radii = state.positions, state.radii
    depth, half_span = beam["depth_m"], 0.5 * beam["span_m"]
    radius = ROLLER_RADIUS_RATIO * depth
    r_max = float(radii.max())
    x, z = positions[:, 0], positions[:, 2]
    bottom = z - radii <= float(np.min(z - radii)) + 2.0 * r_max
    mid_depth = np.abs(z - 0.5 * depth) <= r_max

    def near(x0, width):
        return np.abs(x - x0) <= width

    sets = {"cmod_left": bottom & (x < 0) & (x >= -2.0 * r_max), "cmod_right": bottom & (x >= 0) & (x <= 2.0 * r_max),
            "yoke_mid": mid_depth & near(0.0, r_max), "yoke_left": mid_depth & near(-half_span, r_max),
            "yoke_right": mid_depth & near(half_span, r_max)}
    for name, members in sets.items():
        if not np.any(members):
            raise ValueError(f"the beam has no particle for the {name} measure; use smaller particles or a larger beam")
    return {**beam, "roller_radius_m": radius,
            "left_axis": [-half_span, 0.0, roller_height(positions, radii, -half_span, radius, False)],
            "right_axis": [half_span, 0.0, roller_height(positions, radii, half_span, radius, False)],
            "pin_axis": [0.0, 0.0, roller_height(positions, radii, 0.0, radius, True)],
            **{name: np.flatnonzero(members).tolist() for name, members in sets.items()}}


class BendingRig:
    """The two supports and the loading pin, with the load, deflection and CMOD measures and the
    work the pin did (``work``, ``rate.ActuatorWork``)."""

    def __init__(self, state, p, layout, initial_positions):
        self.state, self.parameters, self.layout = state, p, layout
        # the left support and the pin hold the beam (friction); the right support turns freely (no
        # friction), so the supports do not restrain the beam's extension (no arch action)
        material, free = platen_material(p), {**platen_material(p), "sliding_friction": 0.0}
        radius, axis = layout["roller_radius_m"], (0.0, 1.0, 0.0)
        self.speed = p.strain_rate_per_s * layout["depth_m"]
        self.left = RollerWall(layout["left_axis"], axis, radius, name="left_support", **material)
        self.right = RollerWall(layout["right_axis"], axis, radius, name="right_support", **free)
        self.pin = RollerWall(layout["pin_axis"], axis, radius, velocity=(0.0, 0.0, -self.speed), name="loading_pin",
                              **material)
        self.walls = (self.left, self.right, self.pin)
        self.contacts = None
        initial = np.asarray(initial_positions, float)
        self.sets = {name: np.asarray(layout[name], np.int64) for name in
                     ("cmod_left", "cmod_right", "yoke_mid", "yoke_left", "yoke_right")}
        self.start = {name: initial[members].mean(axis=0) for name, members in self.sets.items()}
        self.work = ActuatorWork((lambda: (self.load(), self.travel()),))

    def _shift(self, name, k):
        """Mean displacement of the particle set ``name`` along axis ``k`` [m]."""
        return float(self.state.positions[self.sets[name], k].mean() - self.start[name][k])

    def travel(self) -> float:
        """Pin travel relative to the (fixed) supports [m]."""
        return float(self.layout["pin_axis"][2] - self.pin.axis_point[2])

    def deflection(self) -> float:
        """δ = travel − δ_pin − ½ (δ_left + δ_right), the δ the largest overlaps [m]."""
        return self.travel() - self.pin.max_overlap - 0.5 * (self.left.max_overlap + self.right.max_overlap)

    def yoke_deflection(self) -> float:
        """Mid-depth deflection at mid-span relative to mid-depth over the supports [m] (down positive)."""
        return 0.5 * (self._shift("yoke_left", 2) + self._shift("yoke_right", 2)) - self._shift("yoke_mid", 2)

    def load(self) -> float:
        """P: the vertical force of the beam on the pin [N] (≥ 0 when pressed)."""
        return float(self.pin.force[2])

    def support_force(self) -> float:
        return float(-(self.left.force[2] + self.right.force[2]))

    def cmod(self) -> float:
        """Crack mouth opening: x̄ right − x̄ left of the notch, less its initial value [m]."""
        return self._shift("cmod_right", 0) - self._shift("cmod_left", 0)

    def quantities(self, labels=None) -> dict:
        state = self.state

        def broken(mode):
            return lambda engine: int(np.count_nonzero(state.bond_break_mode == mode))

        return {"pin_travel_m": lambda e: self.travel(), "deflection_m": lambda e: self.deflection(),
                "yoke_deflection_m": lambda e: self.yoke_deflection(), "load_n": lambda e: self.load(),
                "support_force_n": lambda e: self.support_force(), "cmod_m": lambda e: self.cmod(),
                "broken_tension": broken(1), "broken_compression": broken(2), "broken_shear": broken(3),
                "intact_bonds": lambda e: int(np.count_nonzero(state.bond_intact)),
                "kinetic_energy_j": lambda e: kinetic_energy(state),
                "quasi_static_indicator": lambda e: self.work.indicator(state)}


class LoadDropStop:
    """Ends a bending test on the descending branch: P ≤ ``fraction`` P_max once P has fallen
    below the peak and a bond has broken (a crack, not the beam bouncing off the first contact);
    CMOD ≥ ``cmod_limit``; or pin travel ≥ ``max_travel``. Keeps the peak, and the pin's work
    (``rig.work``) in the checkpoint."""

    def __init__(self, rig, every, progress, fraction, cmod_limit, max_travel):
        self.rig, self.every, self.progress = rig, max(1, int(every)), progress
        self.fraction, self.cmod_limit, self.max_travel = fraction, cmod_limit, max_travel
        self.peak_load, self.peak_deflection, self.peak_state = 0.0, 0.0, None
        self.reason = None

    def get_history(self) -> dict:
        history = {"peak_load_n": np.array(self.peak_load), "peak_deflection_m": np.array(self.peak_deflection),
                   "reason": np.array(self.reason or "")}
        history.update({f"peak_state/{key}": value for key, value in (self.peak_state or {}).items()})
        history.update(rig_parts_history(self.rig))
        return history

    def set_history(self, history: dict):
        from ..output import histories_of

        self.peak_load, self.peak_deflection = float(history["peak_load_n"]), float(history["peak_deflection_m"])
        self.reason = str(history["reason"]) or None
        self.peak_state = {key: np.array(value) for key, value in histories_of(history, "peak_state").items()} or None
        set_rig_parts_history(self.rig, history)

    def peak_values(self) -> dict:
        return {"peak_load_n": self.peak_load, "peak_deflection_m": self.peak_deflection}

    def __call__(self, engine) -> bool:
        if engine.state.step % self.every:
            return False
        load, deflection, travel = self.rig.load(), self.rig.deflection(), self.rig.travel()
        if load > self.peak_load:
            self.peak_load, self.peak_deflection = load, deflection
            self.peak_state = peak_record(engine.state, self.rig.contacts)
        if self.progress is not None:
            self.progress.n = min(travel, self.progress.total)
            self.progress.set_postfix_str(f"P={load:.1f} N  broken={int(np.count_nonzero(~engine.state.bond_intact))}",
                                          refresh=False)
            self.progress.refresh()
        cracked = not np.all(engine.state.bond_intact)
        descending = load < self.peak_load and deflection > self.peak_deflection and cracked
        if descending and load <= self.fraction * self.peak_load:
            self.reason = f"load fell to {self.fraction:g} of the peak"
        elif self.cmod_limit is not None and self.rig.cmod() >= self.cmod_limit:
            self.reason = f"CMOD reached {self.cmod_limit:g} m"
        elif travel >= self.max_travel:
            self.reason = f"pin travel reached max_strain D = {self.max_travel:g} m"
        return self.reason is not None


def bending_values(series, layout, options, fabric=None) -> dict:
    """The summary's measures of a bending series (``dynamics.fracture``)."""
    load, deflection = series["load_n"], series["deflection_m"]
    peak = int(np.argmax(load))
    span, width, depth, notch = (layout[k] for k in ("span_m", "width_m", "depth_m", "notch_depth_m"))
    ligament = depth - notch
    work = fracture.work_of_fracture(load, deflection)
    tail = fracture.tail_work(load[-1], deflection[-1])
    values = {"peak_load_n": float(load[peak]), "deflection_at_peak_m": float(deflection[peak]),
              "cmod_at_peak_m": float(series["cmod_m"][peak]),
              "nominal_strength_pa": float(fracture.nominal_strength(load[peak], span, width, depth)),
              "net_section_strength_pa": float(fracture.nominal_strength(load[peak], span, width, ligament)),
              "work_of_fracture_j": work, "tail_work_j": tail,
              "final_load_fraction": float(load[-1] / load[peak]) if load[peak] > 0 else float("nan"),
              "final_deflection_m": float(deflection[-1]), "final_cmod_m": float(series["cmod_m"][-1]),
              "geometry": {k: layout[k] for k in ("depth_m", "width_m", "length_m", "span_m", "notch_depth_m",
                                                  "roller_radius_m")}}
    if notch > 0:
        values["fracture_energy_j_m2"] = fracture.fracture_energy(work, width, ligament)
        values["fracture_energy_with_tail_j_m2"] = fracture.fracture_energy(work + tail, width, ligament)
        modulus, strength = options.get("youngs_modulus_pa"), options.get("tensile_strength_pa")
        if modulus and strength:
            values["characteristic_length_m"] = fracture.characteristic_length(
                modulus, values["fracture_energy_j_m2"], strength)
    else:
        values["flexural_strength_pa"] = values["nominal_strength_pa"]
    if options.get("tensile_strength_pa"):
        values["tensile_strength_pa"] = float(options["tensile_strength_pa"])
    if options.get("youngs_modulus_pa"):
        values["youngs_modulus_pa"] = float(options["youngs_modulus_pa"])
    if fabric is not None:
        diameters = width / (2.0 * fabric["radius_mean_m"])
        values["width_in_particle_diameters"] = float(diameters)
        values["thin_beam"] = bool(diameters < MIN_WIDTH_DIAMETERS)
    return values


def read_tension_summary(path) -> dict:
    """{tensile_strength_pa, youngs_modulus_pa} from a direct-tension run's summary.json (or its folder):
    f_t and E_t(0.4) (``tensile_modulus_0.4_pa``)."""
    path = Path(path)
    path = path / "summary.json" if path.is_dir() else path
    try:
        summary = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError) as error:
        raise ValueError(f"--tension-run {path}: cannot read a summary ({error})") from None
    if "tensile_strength_pa" not in summary:
        raise ValueError(f"--tension-run {path}: the summary has no tensile_strength_pa (not a tension run)")
    modulus = next((summary[k] for k in ("tensile_modulus_0.4_pa", "youngs_modulus_pa", "secant_modulus_0.4_pa")
                    if summary.get(k)), None)
    return {"tensile_strength_pa": float(summary["tensile_strength_pa"]),
            "youngs_modulus_pa": None if modulus is None else float(modulus)}


class BendingTest(LabTest):
    """Three-point bending of a notched beam between two support rollers and a loading pin."""

    name = "bending"
    needs = "a beam (shape 'beam')"
    keeps_peak_state = True
    help = "three-point bending of a notched beam: P–CMOD, G_F, σ_N (--depths: the size effect)"
    description = """\
Three-point bending of a notched bonded-particle beam after RILEM TC 50-FMC, scaled with its
depth D: span S = 4 D, length 4.5 D, a notch of depth notch_depth_ratio x D (0.3 by default; set 0
for the unnotched beam and its flexural strength) at mid-span, two support rollers and a loading
pin (rigid cylinders of radius 0.15 D) moving down at strain_rate_per_s x D. The run ends when the
load has fallen to stop_stress_fraction of the peak on the descending branch, at --cmod-limit, or
after a pin travel of max_strain x D. Summary: the peak load, sigma_N = 1.5 P S/(b D^2) and its
net-section value, G_F = W0/(b (D - a0)) by the work of fracture (with and without the tail
estimate), l_ch = E G_F/f_t^2 when E and f_t are given (--youngs-modulus/--tensile-strength or
--tension-run). Default preset `beam` (40 x 22 x 180 mm, 1,909 particles, reference particle sizes):
about 78,000 steps, 20 min measured on 2 cores shared with other work (one thread, brittle law, seed 0).
--depths D1,D2,... runs geometrically similar beams
(same width and particles) on the studies machinery and fits Bazant's size-effect law."""

    study_outputs = {"peak_load_n": ("P_max [N]", "P_max"), "nominal_strength_pa": ("σ_N [Pa]", "σ_N"),
                     "fracture_energy_j_m2": ("G_F [J/m²]", "G_F"),
                     "flexural_strength_pa": ("f_ct,fl [Pa]", "f_ct,fl"),
                     "cmod_at_peak_m": ("CMOD at peak [m]", "CMOD_p")}

    def fits(self, p):
        return p.shape == "beam"

    def study_options(self, strain_per_sample):
        return {"travel_per_sample": float(strain_per_sample), "cmod_limit_m": None, "youngs_modulus_pa": None,
                "tensile_strength_pa": None}

    def set_up(self, specimen, options):
        return specimen.state, bending_layout(specimen.state, specimen.parameters)

    def rig(self, state, p, layout, options, initial_positions):
        return BendingRig(state, p, layout, initial_positions)

    def _steps(self, p, layout_depth, travel, time_step_s):
        return max(1, int(round(travel / (p.strain_rate_per_s * layout_depth * time_step_s))))

    def sample_every(self, p, options, time_step_s):
        return self._steps(p, p.diameter_m, options.get("travel_per_sample", 1e-5) * p.diameter_m, time_step_s)

    def step_budget(self, p, options, time_step_s):
        return int(np.ceil(1.2 * p.max_strain / (p.strain_rate_per_s * time_step_s)))

    def expected_steps(self, p, options, time_step_s):
        return max(1, self.step_budget(p, options, time_step_s) // 4)

    def progress_bar(self, p, options):
        from tqdm import tqdm

        return tqdm(total=p.max_strain * p.diameter_m, desc="bending δ [m]", unit="", mininterval=1.0,
                    bar_format="{desc} {n:.2e} {postfix} [{elapsed}]")

    def stop(self, rig, every, bar, options, out):
        p = rig.parameters
        return LoadDropStop(rig, every, bar, p.stop_stress_fraction, options.get("cmod_limit_m"),
                            p.max_strain * p.diameter_m)

    def summarise(self, run):
        state, engine = run.state, run.engine
        series = read_series(run.out)
        summary = {"test": self.name, **bending_values(series, run.layout, run.options, run.fabric)}
        modes = np.bincount(state.bond_break_mode, minlength=4)
        peak = int(np.argmax(series["load_n"]))
        summary.update({
            "broken_bonds_at_peak": {mode: int(series[f"broken_{mode}"][peak]) for mode in ("tension", "compression",
                                                                                          "shear")},
            "broken_bonds_at_end": {"tension": int(modes[1]), "compression": int(modes[2]), "shear": int(modes[3])},
            "bonds": int(state.n_bonds), "self_weight": "neglected" if not run.parameters.gravity_m_s2 else
            f"gravity {run.parameters.gravity_m_s2:g} m/s² acts and is not corrected for",
            "stop_reason": run.reason, "steps": int(state.step), "simulated_time_s": float(state.time),
            "time_step_s": engine.time_step, "run_seconds": run.seconds,
            "component_seconds": engine.report()["seconds"], "specimen": run.fabric, "seed": run.parameters.seed,
            "inputs": run.parameters.as_dict(), "options": run.options})
        if state.bond_dissipated_energy is not None and np.size(state.bond_dissipated_energy):
            summary["bond_dissipated_energy_j"] = float(np.sum(state.bond_dissipated_energy))
        return summary

    def add_options(self, parser):
        parser.add_argument("--travel-per-sample", type=number(float, 0.0), default=1e-5,
                            help="pin travel / D between two rows of series.csv")
        parser.add_argument("--cmod-limit", type=number(float, 0.0), default=None,
                            help="end the test when the CMOD reaches this [m]")
        parser.add_argument("--tensile-strength", type=number(float, 0.0), default=None,
                            help="f_t [Pa] for l_ch = E G_F/f_t^2 and the size-effect B")
        parser.add_argument("--youngs-modulus", type=number(float, 0.0), default=None, help="E [Pa] for l_ch")
        parser.add_argument("--tension-run", default=None,
                            help="folder (or summary.json) of a direct-tension run: f_t and E from it")
        parser.add_argument("--depths", type=number_list(float, 0.0), default=None, metavar="D1,D2,...",
                            help="beam depths [m]: a size-effect series on the studies machinery (same width "
                                 "and particles), fitted with Bazant's law")
        parser.add_argument("--seeds", type=number(int, 0), default=1, help="with --depths: seeds per depth")
        parser.add_argument("--workers", type=number(int, 0), default=None,
                            help="with --depths: Dask worker processes (default: one per core); 1 runs in this "
                                 "process")

    def options_from_args(self, args, p):
        options = {"travel_per_sample": args.travel_per_sample, "cmod_limit_m": args.cmod_limit,
                   "youngs_modulus_pa": args.youngs_modulus, "tensile_strength_pa": args.tensile_strength}
        if args.tension_run:
            measured = read_tension_summary(args.tension_run)
            options["tensile_strength_pa"] = options["tensile_strength_pa"] or measured["tensile_strength_pa"]
            options["youngs_modulus_pa"] = options["youngs_modulus_pa"] or measured["youngs_modulus_pa"]
        per_step = p.strain_rate_per_s * (p.time_step.seconds or 0.0)
        if options["travel_per_sample"] < per_step:
            raise ValueError(f"--travel-per-sample {options['travel_per_sample']:g} is less than the pin travel of "
                             f"one step over D, ε̇ Δt = {per_step:g}; give at least that")
        return options

    def finished_message(self, out, result):
        return f"bending: the run in {out} already finished ({result['steps']} steps, {result['stop_reason']})"

    def format_summary(self, result):
        lines = [f"  P_max = {result['peak_load_n']:.1f} N at δ = {1e6 * result['deflection_at_peak_m']:.1f} μm, "
                 f"CMOD = {1e6 * result['cmod_at_peak_m']:.1f} μm",
                 f"  σ_N = {result['nominal_strength_pa'] / 1e6:.2f} MPa, net section "
                 f"{result['net_section_strength_pa'] / 1e6:.2f} MPa"]
        if "fracture_energy_j_m2" in result:
            lines.append(f"  G_F = {result['fracture_energy_j_m2']:.1f} J/m² to the end of the test "
                         f"({100 * result['final_load_fraction']:.0f} % of P_max), "
                         f"{result['fracture_energy_with_tail_j_m2']:.1f} J/m² with the tail P_e δ_e")
        if "characteristic_length_m" in result:
            lines.append(f"  ℓ_ch = {1e3 * result['characteristic_length_m']:.1f} mm")
        if "flexural_strength_pa" in result:
            lines.append(f"  flexural strength f_ct,fl = {result['flexural_strength_pa'] / 1e6:.2f} MPa (no notch)")
        if result.get("thin_beam"):
            lines.append(f"  thin beam: width {result['width_in_particle_diameters']:.1f} particle diameters "
                         f"(< {MIN_WIDTH_DIAMETERS:g})")
        lines.append(f"  {result['steps']} steps, {result['run_seconds']:.1f} s ({result['stop_reason']})")
        return "\n".join(lines)

    def figures(self, out):
        return [bending_curves_plot(out), crack_face_plot(out)]

    results_line = "results in {out}/ (summary.json, series.csv, breakage.csv, *.vtu, bending_curves.png, crack_face.png)"


TEST = BendingTest()


def bending_curves_plot(out_dir, path=None):
    """Picture: load against CMOD and against the mid-span deflection (pin and yoke)."""
    from ..plots import pyplot, save_figure

    out = Path(out_dir)
    series = read_series(out)
    summary = json.loads((out / "summary.json").read_text())
    figure, (left, right) = pyplot().subplots(1, 2, figsize=(11, 4.4))
    load = series["load_n"] / 1e3
    left.plot(1e6 * series["cmod_m"], load, "k-")
    left.set_xlabel("CMOD [μm]")
    left.set_ylabel("load P [kN]")
    title = f"P_max = {summary['peak_load_n'] / 1e3:.3f} kN"
    if "fracture_energy_j_m2" in summary:
        title += f", G_F = {summary['fracture_energy_j_m2']:.0f} J/m²"
    left.set_title(title)
    right.plot(1e6 * series["deflection_m"], load, "k-", label="pin travel − contact overlaps")
    right.plot(1e6 * series["yoke_deflection_m"], load, "--", color="tab:blue", label="yoke (mid-depth)")
    right.set_xlabel("mid-span deflection δ [μm]")
    right.set_ylabel("load P [kN]")
    right.legend(fontsize=8)
    right.set_title(f"σ_N = {summary['nominal_strength_pa'] / 1e6:.2f} MPa")
    return save_figure(figure, out / "bending_curves.png" if path is None else path)


def crack_face_plot(out_dir, path=None):
    """Picture: where the bonds broke (``breakage.csv``: each bond's midpoint at its removal) on the beam
    face (XZ), by mode, with the beam's outline, the notch and the rollers. Needs no snapshot, so it
    also draws a study's run whose heavy files are gone."""
    import csv

    from ..plots import MODE_COLOURS, pyplot, save_figure

    out = Path(out_dir)
    summary = json.loads((out / "summary.json").read_text())
    g = {key: 1e3 * value for key, value in summary["geometry"].items()}
    with open(out / "breakage.csv", newline="") as handle:
        rows = list(csv.DictReader(handle))
    figure, ax = pyplot().subplots(figsize=(10, 3.2))
    half = 0.5 * g["length_m"]
    ax.plot([-half, half, half, -half, -half], [0, 0, g["depth_m"], g["depth_m"], 0], color="0.5", lw=1)
    if g["notch_depth_m"] > 0:
        ax.plot([0, 0], [0, g["notch_depth_m"]], color="tab:orange", lw=2, label="notch")
    radius = g["roller_radius_m"]
    for x0, z0 in ((-0.5 * g["span_m"], -radius), (0.5 * g["span_m"], -radius), (0.0, g["depth_m"] + radius)):
        ax.add_patch(pyplot().Circle((x0, z0), radius, color="0.75"))
    for name, colour in MODE_COLOURS.values():
        chosen = [row for row in rows if row["mode"] == name]
        ax.scatter([1e3 * float(row["x"]) for row in chosen], [1e3 * float(row["z"]) for row in chosen], s=6,
                   color=colour, label=f"broken, {name} ({len(chosen)})")
    ax.set_aspect("equal")
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("z [mm]")
    ax.set_title(f"three-point bending: broken bonds on the beam face ({summary['stop_reason']})")
    ax.legend(fontsize=8, loc="upper right")
    return save_figure(figure, out / "crack_face.png" if path is None else path)


__all__ = ["TEST", "BendingTest", "BendingRig", "LoadDropStop", "bending_layout", "bending_values",
           "roller_height", "read_tension_summary", "bending_curves_plot", "crack_face_plot"]
