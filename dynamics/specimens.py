"""Specimen presets: mould shape and particle size distribution (SPEC 4.2, 4.5).

Each preset returns a :class:`Specimen`; ``Specimen.pack(seed)`` generates the packing.
The reference radii are uniform on [1.28, 3.02] mm (r_av = 2.15 mm, d_f = 0.81); the
coarse and fine variants keep d_f = 0.81 with r_av = 2.70 mm and 1.92 mm. Lengths in metres.
"""
from __future__ import annotations

from dataclasses import dataclass

from .packing import Box, Cylinder, UniformRadii, pack

#: Radii of the reference specimen, uniform on [1.28, 3.02] mm (SPEC 4.2).
REFERENCE_RADII = UniformRadii(1.28e-3, 3.02e-3)
#: Dispersion factor d_f = (r_max − r_min)/r_av kept by the variants (SPEC 4.2).
REFERENCE_DISPERSION = 0.81


@dataclass(frozen=True)
class Specimen:
    """A mould and a radius distribution, ready to be packed."""

    name: str
    container: Cylinder | Box
    radii: UniformRadii

    def expected_particles(self, porosity=0.37):
        """Particle count at a porosity n: N = (1 − n) V / E[(4/3) π r³]."""
        return (1.0 - porosity) * self.container.volume() / self.radii.mean_volume()

    def pack(self, seed=0, **options):
        """Generate the packing (:func:`dynamics.packing.pack`, options passed on)."""
        return pack(self.container, self.radii, seed=seed, **options)


def reference(radii=REFERENCE_RADII):
    """Reference cylinder D = 100 mm, h₀ = 200 mm (≈ 20,500 particles at porosity 0.37)."""
    return Specimen("reference", Cylinder(0.05, 0.2), radii)


def small(radii=REFERENCE_RADII):
    """Cylinder D = 50 mm, h = 100 mm with the reference radii (≈ 2,600 particles), for tests."""
    return Specimen("small", Cylinder(0.025, 0.1), radii)


def coarse():
    """Reference cylinder with r_av = 2.70 mm, d_f = 0.81 (≈ 10,200 particles)."""
    return Specimen("coarse", Cylinder(0.05, 0.2), UniformRadii.from_mean(2.70e-3, REFERENCE_DISPERSION))


def fine():
    """Reference cylinder with r_av = 1.92 mm, d_f = 0.81 (≈ 29,000 particles)."""
    return Specimen("fine", Cylinder(0.05, 0.2), UniformRadii.from_mean(1.92e-3, REFERENCE_DISPERSION))


def brazilian_disc(diameter=0.1, thickness=0.05, radii=REFERENCE_RADII):
    """Brazilian (splitting) disc, axis along y so that platens at ±z load a diameter;
    thickness/diameter = 0.5 by default, smaller for thin discs."""
    return Specimen("brazilian_disc", Cylinder(diameter / 2.0, thickness, axis="y"), radii)


def cube(edge=0.1, radii=REFERENCE_RADII):
    """Cube of the given edge (100 mm by default) for cube compression."""
    return Specimen("cube", Box((edge, edge, edge)), radii)


def thin_slice(width=0.1, height=0.2, thickness=None, radii=REFERENCE_RADII):
    """Pseudo-2D slice width × thickness × height (x, y, z); the thickness defaults to the
    largest particle diameter, a single layer of particles."""
    thickness = 2.0 * radii.maximum if thickness is None else thickness
    return Specimen("thin_slice", Box((width, thickness, height)), radii)


#: Presets by name.
PRESETS = {
    "reference": reference, "small": small, "coarse": coarse, "fine": fine,
    "brazilian_disc": brazilian_disc, "cube": cube, "thin_slice": thin_slice,
}


def specimen(name, **options):
    """The preset called ``name`` (one of :data:`PRESETS`)."""
    if name not in PRESETS:
        raise ValueError(f"unknown specimen {name!r}: choose one of {sorted(PRESETS)}")
    return PRESETS[name](**options)
