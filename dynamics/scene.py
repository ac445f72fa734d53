"""The specimen vocabulary: scene parameters, presets, moulds, and the bonded specimen built from them.

One home for what a specimen is (SPEC 4.2, 4.5). ``SceneParameters`` holds every parameter
of SPEC 4.2 with the reference values as defaults (SI units in the names); presets change a
few of them (``PRESETS``, the only preset table); a scene file (JSON or TOML, flat
``key = value``, optional ``preset``) changes any of them and unknown keys are rejected by
name. A preset or scene file that chooses a bond law takes the law's ``bond_defaults`` for the
keys none of its layers sets (``with_law_defaults``: ``bond_law = "softening"`` brings the
softening concrete's bonds, ``dynamics.laws.softening.CONCRETE``). ``mould`` is the specimen's
geometry (the packing container); the shape each laboratory test needs is the test's own (``dynamics.labtests.registry.check_specimen_for``). ``build_specimen`` turns a packing into a ``State``:

- particles: m = ρ 4/3 π r³ (times ``mass_scaling``), I_p = 2/5 m r² (SPEC 2);
- bonds: every pair with |P_B − P_A| ≤ η (r_A + r_B), r_b = λ min(r_A, r_B) (SPEC 3.6);
- strengths: σ = S (1 + ζ N), one truncated normal draw per bond (SPEC 1), seeded.

Mass scaling (default 1, i.e. off) multiplies every particle mass and rotary inertia
by s: the stable Δt grows by √s and a test at loading rate ε̇ with masses s m has the
inertia effects of one at ε̇ √s with the true masses. Only the tests use it, and say so.
"""
from __future__ import annotations

import difflib
import json
from dataclasses import dataclass, field, fields, replace
from functools import wraps
from pathlib import Path

import numpy as np

from bondframe import toml_files
from bondframe.modal import sphere_mass_and_inertia
from bondframe.section import SOURCE_SHEAR_FACTOR

from .bonds import attach_bonds
from .fabric import bond_statistics, create_bonds
from .materials import Materials, check_pairs_defined, materials_from_tables
from .packing import PACKING_VERSION, Box, Cylinder, Packing, UniformRadii, pack
from .laws import LAW_KEYS, LAWS, BondLaw, LawParameters, resolve
from .state import State, poisson_ratio_outside
from .strengths import bond_strengths
from .timestep import AUTOMATIC, time_step_policy

SHAPES = ("cylinder", "prism", "disc", "beam")
#: A beam (shape ``beam``) after RILEM TC 50-FMC, scaled with its depth D: span S = 4 D between the
#: supports, length 4.5 D (an overhang of D/4 beyond each support).
BEAM_SPAN_RATIO = 4.0
BEAM_LENGTH_RATIO = 4.5
#: the bond laws a scene can choose (``bond_law``; ``dynamics.laws``)
BOND_LAWS = tuple(LAWS)
#: Radii of the reference specimen, uniform on [1.28, 3.02] mm (SPEC 4.2): r_av = 2.15 mm.
REFERENCE_RADII = UniformRadii(1.28e-3, 3.02e-3)
#: Dispersion factor d_f = (r_max − r_min)/r_av, kept by the coarse and fine variants (SPEC 4.2).
REFERENCE_DISPERSION = 0.81


@dataclass(frozen=True)
class SceneParameters:
    """Every input of a bonded-specimen test; defaults are the SPEC 4.2 reference case.

    Shapes: ``cylinder`` (diameter × height, axis z, loaded along z), ``prism`` (square
    section diameter_m × diameter_m, height along z; a cube when both are equal) and
    ``disc`` (diameter_m, thickness height_m along y, loaded across the diameter along z),
    ``beam`` (depth diameter_m along z, width height_m along y, length 4.5 × depth along x, a
    notch of depth ``notch_depth_ratio`` × depth at mid-span from the bottom face; ``beam_geometry``).
    """

    # specimen and packing (SPEC 4.1, 4.2)
    shape: str = "cylinder"
    diameter_m: float = 0.100
    height_m: float = 0.200
    radius_min_m: float = REFERENCE_RADII.minimum
    radius_max_m: float = REFERENCE_RADII.maximum
    density_kg_m3: float = 2700.0
    notch_depth_ratio: float = 0.3                  #: a₀/D of a beam's mid-span notch (shape 'beam'; 0: none)
    # bond fabric (SPEC 3.6)
    contact_radius_multiplier: float = 1.2          #: η
    bond_radius_multiplier: float = 1.0             #: λ
    # bonds (SPEC 1)
    bond_youngs_modulus_pa: float = 35e9            #: E_b
    bond_poisson_ratio: float = 0.2                 #: ν_b
    bond_shear_factor: float = SOURCE_SHEAR_FACTOR  #: f_s = 10/9
    bond_compressive_strength_pa: float = 500e6     #: S_C
    bond_tensile_strength_pa: float = 60e6          #: S_T
    bond_shear_strength_pa: float = 60e6            #: S_S
    bond_compressive_variation: float = 0.8         #: ζ_C
    bond_tensile_variation: float = 0.8             #: ζ_T
    bond_shear_variation: float = 0.8               #: ζ_S
    bond_law: str = "brittle"                       #: "brittle" (SPEC 1) or "softening" (dynamics.laws.softening)
    #: the bond laws' own keys (``dynamics.laws.LAW_KEYS``, declared by each law with its defaults
    #: and ranges, e.g. the softening law's ``bond_softening_onset``): given and read by their names
    #: like the other keys (``SceneParameters(bond_softening_onset=0.1)``, ``p.bond_softening_onset``)
    bond_law_parameters: LawParameters = LawParameters()
    strength_distribution: str = "resample"         #: "resample" (truncated) or "clip"
    # particles, Hertz–Mindlin (SPEC 3.4)
    particle_youngs_modulus_pa: float = 40e9        #: E_p
    particle_poisson_ratio: float = 0.25            #: ν_p
    particle_restitution: float = 0.5               #: e
    particle_sliding_friction: float = 1.0          #: μ_s
    particle_rolling_friction: float = 0.0
    # platens
    platen_youngs_modulus_pa: float = 200e9
    platen_poisson_ratio: float = 0.3
    platen_restitution: float = 1e-4
    platen_sliding_friction: float = 1.0
    # numerics
    time_step_s: float | None = 1e-7                #: [s]; None: automatic ("auto" in scene files), ``time_step``
    strain_rate_per_s: float = 1.0                  #: platens close at ε̇ h₀ (each at ε̇ h₀ / 2)
    adaptive_rate_factor: float = 1.0               #: platens at up to this × ε̇ while quasi-static; 1 = constant
    quasi_static_tolerance: float = 2e-3            #: the E_k / W the adaptive rate holds (``labtests.rate``)
    global_damping: float = 0.0                     #: Cundall ι_d (SPEC 3.5)
    gravity_m_s2: float = 0.0                       #: downwards along z; 0 = no gravity kernel
    mass_scaling: float = 1.0                       #: s (see the module docstring); 1 = true masses
    # end of a compression test (descending branch)
    stop_stress_fraction: float = 0.5               #: stop when σ ≤ this × f_c′ after the peak …
    stop_strain_factor: float = 2.5                 #: … or when ε ≥ this × ε_c, whichever first
    max_strain: float = 0.05                        #: hard limit on ε
    # randomness: packing and strengths
    seed: int = 0

    def __post_init__(self):
        if isinstance(self.time_step_s, str) and self.time_step_s == AUTOMATIC:   # the scene files' word for None
            object.__setattr__(self, "time_step_s", None)
        check_parameters(self)

    def __getattr__(self, name):
        """A bond law's key (``bond_law_parameters``) read by its name."""
        law_parameters = self.__dict__.get("bond_law_parameters")
        if law_parameters is not None and name in law_parameters:
            return law_parameters[name]
        raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")

    def as_dict(self) -> dict:
        """{key: value} of every scene key (``SCENE_KEYS``) as a scene file writes it: the laws' keys by
        their names, in place, and an automatic time step as ``time_step_s = "auto"``."""
        values = {}
        for item in fields(self):
            if item.name == "bond_law_parameters":
                values.update(self.bond_law_parameters)
            else:
                values[item.name] = getattr(self, item.name)
        if values["time_step_s"] is None:
            values["time_step_s"] = AUTOMATIC
        return values

    @property
    def time_step(self):
        """The time step policy of ``time_step_s`` (``timestep.FixedTimeStep`` or ``AutomaticTimeStep``)."""
        return time_step_policy(self.time_step_s)


def _taking_law_keys(init):
    """``SceneParameters.__init__`` that also takes the bond laws' keys by name (into ``bond_law_parameters``),
    so that scenes, presets and ``dataclasses.replace`` set them like any other key."""
    @wraps(init)
    def __init__(self, **values):
        law_values = {key: values.pop(key) for key in list(values) if key in LAW_KEYS}
        if law_values:
            values["bond_law_parameters"] = values.get("bond_law_parameters", LawParameters()).replace(**law_values)
        init(self, **values)
    return __init__


SceneParameters.__init__ = _taking_law_keys(SceneParameters.__init__)

#: every scene key, in order: the fields of ``SceneParameters`` with the bond laws' keys in place of
#: ``bond_law_parameters``
SCENE_KEYS = tuple(key for item in fields(SceneParameters)
                   for key in (LAW_KEYS if item.name == "bond_law_parameters" else (item.name,)))


def scene_default(key):
    """The reference value of scene key ``key`` (KeyError for an unknown key)."""
    return LAW_KEYS[key] if key in LAW_KEYS else SceneParameters.__dataclass_fields__[key].default


def check_parameters(p: SceneParameters):
    """Raise ValueError naming the first parameter out of its range."""
    if p.shape not in SHAPES:
        raise ValueError(f"shape = {p.shape!r} must be one of {SHAPES}")
    resolve(p.bond_law)
    if not isinstance(p.bond_law_parameters, LawParameters):   # the laws' keys are checked by LawParameters
        raise ValueError(f"bond_law_parameters = {p.bond_law_parameters!r} must be a dynamics.laws.LawParameters")
    if p.strength_distribution not in ("resample", "clip"):
        raise ValueError(f"strength_distribution = {p.strength_distribution!r} must be 'resample' or 'clip'")
    positive = ("diameter_m", "height_m", "radius_min_m", "radius_max_m", "density_kg_m3",
                "contact_radius_multiplier", "bond_radius_multiplier", "bond_youngs_modulus_pa",
                "bond_compressive_strength_pa", "bond_tensile_strength_pa", "bond_shear_strength_pa",
                "particle_youngs_modulus_pa", "platen_youngs_modulus_pa", "strain_rate_per_s",
                "mass_scaling", "stop_strain_factor", "max_strain")
    time_step_policy(p.time_step_s)
    for name in positive:
        value = getattr(p, name)
        if not (isinstance(value, (int, float)) and value > 0 and (np.isfinite(value) or "strength" in name)):
            raise ValueError(f"{name} = {value!r} must be a positive number")
    for name in ("bond_compressive_variation", "bond_tensile_variation", "bond_shear_variation",
                 "particle_sliding_friction", "particle_rolling_friction", "platen_sliding_friction",
                 "gravity_m_s2", "bond_shear_factor"):
        value = getattr(p, name)
        if not (isinstance(value, (int, float)) and np.isfinite(value) and value >= 0):
            raise ValueError(f"{name} = {value!r} must be a finite number >= 0")
    for name in ("bond_poisson_ratio", "particle_poisson_ratio", "platen_poisson_ratio"):
        if poisson_ratio_outside(getattr(p, name)).size:
            raise ValueError(f"{name} = {getattr(p, name)!r} must lie in (-1, 0.5)")
    for name in ("particle_restitution", "platen_restitution"):
        if not 0.0 < getattr(p, name) <= 1.0:
            raise ValueError(f"{name} = {getattr(p, name)!r} must lie in (0, 1]")
    if not (isinstance(p.adaptive_rate_factor, (int, float)) and np.isfinite(p.adaptive_rate_factor)
            and p.adaptive_rate_factor >= 1.0):
        raise ValueError(f"adaptive_rate_factor = {p.adaptive_rate_factor!r} must be a finite number >= 1")
    if not (isinstance(p.quasi_static_tolerance, (int, float)) and np.isfinite(p.quasi_static_tolerance)
            and p.quasi_static_tolerance > 0.0):
        raise ValueError(f"quasi_static_tolerance = {p.quasi_static_tolerance!r} must be a finite number > 0")
    if not 0.0 <= p.global_damping < 1.0:
        raise ValueError(f"global_damping = {p.global_damping!r} must lie in [0, 1)")
    if not 0.0 < p.stop_stress_fraction < 1.0:
        raise ValueError(f"stop_stress_fraction = {p.stop_stress_fraction!r} must lie in (0, 1)")
    if not 0.0 <= p.notch_depth_ratio < 1.0:
        raise ValueError(f"notch_depth_ratio = {p.notch_depth_ratio!r} must lie in [0, 1)")
    if p.radius_min_m > p.radius_max_m:
        raise ValueError(f"radius_min_m = {p.radius_min_m!r} exceeds radius_max_m = {p.radius_max_m!r}")
    if not isinstance(p.seed, (int, np.integer)) or isinstance(p.seed, bool) or p.seed < 0:
        raise ValueError(f"seed = {p.seed!r} must be an integer >= 0")


def radii_for_mean(mean_radius_m, dispersion_factor=REFERENCE_DISPERSION):
    """{radius_min_m, radius_max_m} of the uniform distribution with r_av and d_f (``UniformRadii.from_mean``)."""
    radii = UniformRadii.from_mean(mean_radius_m, dispersion_factor)
    return {"radius_min_m": radii.minimum, "radius_max_m": radii.maximum}


#: Named starting points (overrides of the SPEC 4.2 reference values).
PRESETS = {
    "reference": {},                                                   # 100 × 200 mm, ≈ 20,500 particles
    "small": {"diameter_m": 0.050, "height_m": 0.100},                 # ≈ 2,500 particles
    "tiny": {"diameter_m": 0.025, "height_m": 0.050},                  # ≈ 300 particles (tests)
    "coarse": radii_for_mean(2.70e-3),                                 # SPEC 4.2 variant, ≈ 10,200 particles
    "fine": radii_for_mean(1.92e-3),                                   # SPEC 4.2 variant, ≈ 29,000 particles
    "cube": {"shape": "prism", "diameter_m": 0.100, "height_m": 0.100},
    "cube_small": {"shape": "prism", "diameter_m": 0.050, "height_m": 0.050},
    "cube_tiny": {"shape": "prism", "diameter_m": 0.025, "height_m": 0.025},   # ≈ 200 particles (tests)
    "disc": {"shape": "disc", "diameter_m": 0.100, "height_m": 0.050},  # Brazilian, t = D/2
    "disc_small": {"shape": "disc", "diameter_m": 0.050, "height_m": 0.025},
    "impact_disc": {"diameter_m": 0.080, "height_m": 0.020},           # flat disc (axis z) for the impact test
    # notched beams (three-point bending): depth D × width b, span 4 D; the load falls to 0.1 of the peak
    "beam": {"shape": "beam", "diameter_m": 0.040, "height_m": 0.022, "stop_stress_fraction": 0.1,
             "max_strain": 0.03},                                              # ≈ 2,000 particles
    "beam_tiny": {"shape": "beam", "diameter_m": 0.020, "height_m": 0.010, "stop_stress_fraction": 0.1,
                  "max_strain": 0.03},                                         # ≈ 200 particles (tests)
}


def describe_specimen(p: SceneParameters) -> str:
    """E.g. "a cylinder 50 × 100 mm" (diameter × height), "a prism 50 × 50 × 100 mm", "a disc 50 × 25 mm"."""
    d, h = 1e3 * p.diameter_m, 1e3 * p.height_m
    if p.shape == "beam":
        beam = beam_geometry(p)
        return (f"a beam {d:g} × {h:g} × {1e3 * beam['length_m']:g} mm (depth × width × length), "
                f"notch {1e3 * beam['notch_depth_m']:g} mm")
    if p.shape == "prism":
        return f"a prism {d:g} × {d:g} × {h:g} mm"
    return f"a {p.shape} {d:g} × {h:g} mm"


def preset_values(name: str) -> dict:
    """The overrides of preset ``name`` (``PRESETS``); ValueError naming the known ones."""
    if name not in PRESETS:
        raise ValueError(f"unknown preset {name!r}; available: {', '.join(PRESETS)}")
    return PRESETS[name]


def with_law_defaults(values: dict) -> dict:
    """``values`` (a scene's layers merged: preset, scene file, overrides) over the ``bond_defaults`` of
    the bond law they choose (``BondLaw.bond_defaults``, e.g. the softening law's concrete): a key no
    layer sets takes the law's value; the brittle law has none, so its scenes are unchanged."""
    name = values.get("bond_law", scene_default("bond_law"))
    law = LAWS.get(name) if isinstance(name, str) else None   # a bad name is refused by parameters_from_mapping
    return {**law.bond_defaults, **values} if law is not None else dict(values)


def preset(name: str, **overrides) -> SceneParameters:
    """The parameters of a named preset, with ``overrides`` (unknown names rejected), over the
    defaults of the bond law they choose (``with_law_defaults``)."""
    return parameters_from_mapping(with_law_defaults({**preset_values(name), **overrides}), source=f"preset {name!r}")


def parameters_from_mapping(values: dict, base: SceneParameters | None = None, source="scene") -> SceneParameters:
    """``base`` (default: reference) with the entries of ``values``; unknown keys raise by name."""
    known = SCENE_KEYS
    for key in values:
        if key not in known:
            close = difflib.get_close_matches(key, known, n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            raise ValueError(f"{source}: unknown parameter {key!r}{hint}")
    typed = {}
    for key, value in values.items():
        default = scene_default(key)
        if key == "time_step_s" and value == AUTOMATIC:
            typed[key] = None
        elif isinstance(default, str):
            if not isinstance(value, str):
                raise ValueError(f"{source}: parameter {key!r} must be a string, got {value!r}")
            typed[key] = value
        elif key == "seed":
            if isinstance(value, (bool, str)) or not isinstance(value, (int, float)) or not float(value).is_integer():
                raise ValueError(f"{source}: parameter 'seed' must be an integer, got {value!r}")
            typed[key] = int(value)
        else:
            if isinstance(value, (bool, str)) or not isinstance(value, (int, float)):
                raise ValueError(f"{source}: parameter {key!r} must be a number, got {value!r}")
            typed[key] = float(value)
    return replace(base or SceneParameters(), **typed)


MATERIAL_TABLES = ("materials", "bonds", "regions")


def load_scene_file(path, base_preset=None, **overrides) -> SceneParameters:
    """Parameters from a JSON (``.json``) or TOML (``.toml``) scene file: flat keys of
    ``SceneParameters``, optionally ``preset = "small"`` as the starting point (or
    ``base_preset``; naming a preset in both places is an error). A file with material tables
    needs ``load_scene``."""
    parameters, materials = load_scene(path, base_preset, **overrides)
    if not materials.single:
        raise ValueError(f"scene file {path} defines several materials: read it with load_scene")
    return parameters


def scene_file_keys(path) -> set:
    """The top-level keys a scene file sets (parameters, ``preset`` and material tables)."""
    return set(_read_scene_values(Path(path)))


def load_scene(path, base_preset=None, **overrides):
    """(``SceneParameters``, ``dynamics.materials.Materials``) of a scene file: the flat keys as in
    ``load_scene_file``, plus the optional ``materials``, ``bonds`` and ``regions`` tables."""
    path = Path(path)
    values = _read_scene_values(path)
    if "preset" in values and base_preset is not None:
        raise ValueError(f"scene file {path} names preset {values['preset']!r} and preset {base_preset!r} was "
                         "given too; name the preset in one place")
    name = values.pop("preset", base_preset)
    layers = dict(preset_values(name)) if name is not None else {}
    tables = {key: values.pop(key) for key in MATERIAL_TABLES if key in values}
    parameters = parameters_from_mapping(with_law_defaults({**layers, **values, **overrides}),
                                         source=f"scene file {path}")
    return parameters, materials_from_tables(parameters, source=f"scene file {path}", **tables)


def _read_scene_values(path: Path) -> dict:
    """The table of a JSON or TOML scene file, syntax and type errors naming the file."""
    try:
        text = path.read_text()
    except OSError as error:
        raise ValueError(f"scene file {path} cannot be read: {error.strerror or error}") from None
    if path.suffix.lower() == ".toml":
        try:
            values = toml_files.parse_toml(text)
        except toml_files.TOMLDecodeError as error:
            raise ValueError(f"scene file {path} is not valid TOML: {error}") from None
    elif path.suffix.lower() == ".json":
        try:
            values = json.loads(text)
        except json.JSONDecodeError as error:
            raise ValueError(f"scene file {path} is not valid JSON: {error}") from None
    else:
        raise ValueError(f"scene file {path} must end in .json or .toml")
    if not isinstance(values, dict):
        raise ValueError(f"scene file {path} must hold a table of parameters")
    return dict(values)


# ----------------------------------------------------------------------------- building
def beam_geometry(p: SceneParameters) -> dict:
    """A beam's depth D, width b, length 4.5 D, span S = 4 D and notch depth a₀ = ``notch_depth_ratio`` D [m].

    The beam spans x ∈ [−L/2, L/2] (supports at x = ±S/2), y ∈ [−b/2, b/2], z ∈ [0, D]; the notch
    is the plane x = 0 from the bottom face z = 0 up to z = a₀ (``notch_cut``)."""
    depth = p.diameter_m
    return {"depth_m": depth, "width_m": p.height_m, "length_m": BEAM_LENGTH_RATIO * depth,
            "span_m": BEAM_SPAN_RATIO * depth, "notch_depth_m": p.notch_depth_ratio * depth}


def notch_particles(positions, radii, p: SceneParameters) -> np.ndarray:
    """(n,) True for the particles a beam's notch removes: those whose centre lies below z = a₀ and
    whose sphere cuts the plane x = 0 (a slot about one particle wide), and then, of every pair that
    still touches across the notch (its segment crossing x = 0 below a₀, ``notch_cut``), the lower
    one, so that no unbonded pair starts overlapping (all False for other shapes or a₀ = 0)."""
    positions, radii = np.asarray(positions, float), np.asarray(radii, float)
    if p.shape != "beam" or p.notch_depth_ratio == 0.0:
        return np.zeros(len(radii), bool)
    removed = (np.abs(positions[:, 0]) < radii) & (positions[:, 2] < beam_geometry(p)["notch_depth_m"])
    kept = np.flatnonzero(~removed)
    touching, _ = create_bonds(positions[kept], radii[kept], 1.0)
    across = kept[touching[notch_cut(positions[kept], touching, p)]]
    lower = np.where(positions[across[:, 0], 2] <= positions[across[:, 1], 2], across[:, 0], across[:, 1])
    removed[lower] = True
    return removed


def specimen_particles(packing: Packing, p: SceneParameters):
    """(positions, radii) of the specimen: the packing's, less those of a beam's notch (``notch_particles``)."""
    positions, radii = np.asarray(packing.positions, float), np.asarray(packing.radii, float)
    kept = ~notch_particles(positions, radii, p)
    return positions[kept], radii[kept]


def notch_cut(positions, pairs, p: SceneParameters) -> np.ndarray:
    """(m,) True for the pairs whose centre-to-centre segment crosses a beam's notch: the plane x = 0
    below z = a₀ (no bond across the notch; all False for other shapes or a₀ = 0)."""
    pairs = np.asarray(pairs, np.int64).reshape(-1, 2)
    if p.shape != "beam" or p.notch_depth_ratio == 0.0 or not len(pairs):
        return np.zeros(len(pairs), bool)
    a, b = np.asarray(positions, float)[pairs[:, 0]], np.asarray(positions, float)[pairs[:, 1]]
    crosses = (a[:, 0] < 0.0) != (b[:, 0] < 0.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        height = a[:, 2] + (b[:, 2] - a[:, 2]) * (-a[:, 0]) / (b[:, 0] - a[:, 0])
    return crosses & (height < beam_geometry(p)["notch_depth_m"])


def mould(p: SceneParameters):
    """The packing container of the specimen shape (``dynamics.packing``)."""
    if p.shape == "beam":
        beam = beam_geometry(p)
        return Box((beam["length_m"], beam["width_m"], beam["depth_m"]))
    if p.shape == "cylinder":
        return Cylinder(0.5 * p.diameter_m, p.height_m, "z")
    if p.shape == "disc":
        return Cylinder(0.5 * p.diameter_m, p.height_m, "y")
    return Box((p.diameter_m, p.diameter_m, p.height_m))


def expected_particles(p: SceneParameters, porosity=0.37) -> float:
    """Particle count of the packed mould at a porosity n: N = (1 − n) V / E[(4/3) π r³]."""
    return (1.0 - porosity) * mould(p).volume() / UniformRadii(p.radius_min_m, p.radius_max_m).mean_volume()


def make_packing(p: SceneParameters, cache_path=None, container=None) -> Packing:
    """Collective-rearrangement packing of the specimen (SPEC 4.1), seeded by ``p.seed``, in
    ``container`` (default: the specimen's ``mould``).

    With ``cache_path`` an existing packing file made from the same mould, radii and seed by the
    same packing algorithm (``packing.PACKING_VERSION``) is loaded instead; otherwise — no file, a
    file of another scene, or one written by another version, whose packing of the seed differs —
    the packing is made anew and saved there, replacing the file.
    """
    container = mould(p) if container is None else container
    key = {"container": str(container), "radius_min_m": p.radius_min_m, "radius_max_m": p.radius_max_m,
           "seed": p.seed, "packing_version": PACKING_VERSION}
    if cache_path is not None and Path(cache_path).exists():
        cached = Packing.load(cache_path)
        if cached.stats.get("key") == key:
            return cached
    packing = pack(container, UniformRadii(p.radius_min_m, p.radius_max_m), seed=p.seed)
    packing.stats["key"] = key
    if cache_path is not None:
        packing.save(cache_path)
    return packing


@dataclass
class Specimen:
    """A bonded specimen: the DEM state, the packing it came from and its fabric statistics."""

    state: State
    packing: Packing
    parameters: SceneParameters
    fabric: dict = field(default_factory=dict)
    materials: Materials | None = None      #: the material types (None: the single material of ``parameters``)
    law: BondLaw | None = None              #: the bond law of ``parameters.bond_law``, resolved once


def build_specimen(p: SceneParameters, packing: Packing | None = None, type_id=0, materials=None) -> Specimen:
    """Particles of ``packing`` (made from ``p`` if None) with the bond fabric and strengths of ``p``,
    or of ``materials`` (``dynamics.materials.Materials``: types by region, parameters per type
    and per bonded pair of types)."""
    packing = make_packing(p) if packing is None else packing
    if materials is not None and not materials.single:
        return _build_multi_material(p, packing, materials)
    positions, radii = specimen_particles(packing, p)
    masses, inertias = sphere_mass_and_inertia(radii, p.mass_scaling * p.density_kg_m3)
    state = State.from_particles(positions, radii, p.density_kg_m3, p.particle_youngs_modulus_pa,
                                 p.particle_poisson_ratio, masses=masses, rotary_inertias=inertias, type_id=type_id)
    pairs, bond_radii = create_bonds(positions, radii, p.contact_radius_multiplier, p.bond_radius_multiplier)
    kept = ~notch_cut(positions, pairs, p)
    pairs, bond_radii = pairs[kept], bond_radii[kept]
    strengths = bond_strengths(len(pairs), p.bond_tensile_strength_pa, p.bond_compressive_strength_pa,
                               p.bond_shear_strength_pa, p.bond_tensile_variation, p.bond_compressive_variation,
                               p.bond_shear_variation, seed=p.seed, method=p.strength_distribution)
    law = resolve(p.bond_law)
    attach_bonds(state, pairs, p.bond_youngs_modulus_pa, p.bond_poisson_ratio, radius=bond_radii,
                 shear_factor=p.bond_shear_factor, strengths=strengths, softening=law.bond_parameters(p))
    return Specimen(state, packing, p, _fabric(positions, radii, pairs, packing), law=law)


def _fabric(positions, radii, pairs, packing) -> dict:
    fabric = bond_statistics(positions, pairs)
    fabric["particles"] = int(len(radii))
    fabric["porosity"] = packing.stats.get("porosity")
    fabric["radius_mean_m"] = float(radii.mean())
    fabric["dispersion_factor"] = float((radii.max() - radii.min()) / radii.mean())
    return fabric


def _build_multi_material(p: SceneParameters, packing: Packing, materials: Materials) -> Specimen:
    """``build_specimen`` with material types: each particle's type from the regions, its density,
    E and ν from its material; bonds of each defined pair with that pair's parameters and λ, the
    strengths of each pair drawn from its own stream of the seed (SeedSequence((seed, a, b)))."""
    positions, radii = specimen_particles(packing, p)
    type_id = materials.type_ids(positions)
    density = materials.per_particle("density_kg_m3", type_id)
    masses, inertias = sphere_mass_and_inertia(radii, p.mass_scaling * density)
    state = State.from_particles(positions, radii, density, materials.per_particle("youngs_modulus_pa", type_id),
                                 materials.per_particle("poisson_ratio", type_id), masses=masses,
                                 rotary_inertias=inertias, type_id=type_id)
    within, _ = create_bonds(positions, radii, p.contact_radius_multiplier)
    check_pairs_defined(materials, type_id[within])
    bonded = [pair for pair, values in materials.bond.items() if values is not None]
    pairs, base_radii = create_bonds(positions, radii, p.contact_radius_multiplier, 1.0, type_id, bonded)
    kept = ~notch_cut(positions, pairs, p)
    pairs, base_radii = pairs[kept], base_radii[kept]
    kinds = np.sort(type_id[pairs], axis=1)
    columns = {key: np.empty(len(pairs)) for key in ("youngs_modulus_pa", "poisson_ratio", "shear_factor",
                                                        "radius_multiplier", "softening_onset",
                                                        "fracture_energy_j_m2")}
    strengths = np.empty((len(pairs), 3))
    for a, b in bonded:
        these = np.flatnonzero((kinds[:, 0] == a) & (kinds[:, 1] == b))
        values = materials.bond[(a, b)]
        for key in columns:
            columns[key][these] = values[key]
        strengths[these] = bond_strengths(
            len(these), values["tensile_strength_pa"], values["compressive_strength_pa"], values["shear_strength_pa"],
            values["tensile_variation"], values["compressive_variation"], values["shear_variation"],
            seed=np.random.SeedSequence((p.seed, a, b)), method=p.strength_distribution).as_columns()
    law = resolve(p.bond_law)
    attach_bonds(state, pairs, columns["youngs_modulus_pa"], columns["poisson_ratio"],
                 radius=columns["radius_multiplier"] * base_radii, shear_factor=columns["shear_factor"],
                 strengths=strengths, softening=law.bond_parameters(p, columns))
    fabric = _fabric(positions, radii, pairs, packing)
    fabric["particles_by_material"] = {name: int(np.count_nonzero(type_id == t)) for t, name in enumerate(materials.names)}
    fabric["bonds_by_pair"] = {materials.pair_name(a, b): int(np.count_nonzero((kinds[:, 0] == a) & (kinds[:, 1] == b)))
                               for a, b in bonded}
    return Specimen(state, packing, p, fabric, materials, law)
