"""What a bond law declares (``BondLaw``); one module per law declares one (``brittle``, ``softening``).

The kernel interface: a law's ``verdict`` is a numba function (``inline="always"``) of one bond
after the incremental update of SPEC 3.3 (``dynamics.bond_law``), called by the batch kernel
(``dynamics.bond_batches.law_kernels`` compiles the chain for the law) as

    verdict(F̄₀…F̄₅, F̄₆, F̄₁₀, F̄₁₁, old, terms, coefficients, constants, damage, breakable,
            removal_damage) → (mode, 1 − D, D, energy dissipated [J])

with F̄ the effective α-end forces (new), F̄₆, F̄₁₀, F̄₁₁ their β end, ``old`` the previous
effective α-end forces, ``terms`` the six stiffness terms, ``coefficients`` the four failure
coefficients (``brittle.failure_coefficients``), ``constants`` the bond's ``constant_rows`` law
constants (two numbers; ``BondLaw.constants``), ``damage`` the bond's D (0 for a law that keeps
none), ``breakable`` whether strengths are evaluated at all and ``removal_damage`` the scene's
D_max. mode 0: the bond holds; 1 tension, 2 compression, 3 shear: it is removed. A law that keeps
a damage (``keeps_damage``) has its loads scaled by 1 − D and its D and energy stored per bond
(``State.bond_damage``, ``State.bond_dissipated_energy``).
"""
from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(frozen=True)
class BondLaw:
    """A bond law as data: its scene keys, the per-bond state it adds, its step for one bond.

    ``verdict``: the law's numba step for one bond (module docstring); ``constant_rows``: how many
    per-bond constants it reads (at most ``bond_batches.LAW_CONSTANT_ROWS``), given by
    ``constants(state)`` (m, constant_rows); ``scene_keys``: {SceneParameters key: default};
    ``check(values)`` raises ValueError naming the key out of range (``values``: a mapping or an
    object with those attributes);
    ``bond_state``: the ``State`` arrays the law reads and writes besides the brittle ones
    (checkpointed with the state, written to VTU); ``breakage_columns``: {breakage.csv column:
    State array} logged when a bond is removed; ``vtu_fields``: {VTU cell field: State array} of
    the snapshots; ``bond_parameters(p)``: what ``attach_bonds`` takes as ``softening`` from the
    scene (or from the bond columns of a multi-material scene, ``columns``); ``bond_defaults``:
    {scene key: value} of scene keys that are not the law's own (the bonds' stiffness and
    strengths) which a preset or scene file choosing this law takes unless one of its layers (the
    preset, the scene file, the overrides) sets them (``dynamics.scene.with_law_defaults``): the
    law's documented concrete.
    """

    name: str
    verdict: object
    constant_rows: int = 0
    scene_keys: dict = field(default_factory=dict)
    bond_state: tuple = ()
    breakage_columns: dict = field(default_factory=dict)
    vtu_fields: dict = field(default_factory=dict)
    check: object = None
    constants: object = None
    parameters: object = None
    bond_defaults: dict = field(default_factory=dict)

    @property
    def softens(self) -> bool:
        """True if the law has per-bond constants of its own (the brittle law has none)."""
        return self.constants is not None

    @property
    def keeps_damage(self) -> bool:
        """True if the law keeps a per-bond damage D (and the energy dissipated)."""
        return "bond_damage" in self.bond_state

    def check_scene(self, values):
        """ValueError naming the first of this law's scene keys out of its range."""
        if self.check is not None:
            self.check(values)

    def law_constants(self, state):
        return None if self.constants is None else self.constants(state)

    def bond_parameters(self, p, columns=None):
        """``attach_bonds(softening=…)`` for a scene ``p`` (per-bond ``columns`` of a materials table)."""
        return None if self.parameters is None else self.parameters(p, columns)
