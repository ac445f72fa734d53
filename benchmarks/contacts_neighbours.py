"""Timing of the DEM contact list and the Hertz–Mindlin kernels on the reference specimen size.

Scene: ≈ 20,500 spheres, radii uniform on [1.28, 3.02] mm, on a jittered cubic lattice at
the reference solid fraction (1 − 0.37) inside a D = 100 mm, h = 200 mm cylinder (timing
only: a lattice, not a packing), plus a cylinder wall and two platens. Prints JSON.

    python benchmarks/contacts_neighbours.py [--particles 20500] [--repeats 5]
"""
from __future__ import annotations

import argparse
import json
import platform
import time

import numpy as np
from scipy.spatial import cKDTree

from dynamics.contacts import ContactParameters, HertzMindlinContacts
from dynamics.neighbours import NeighbourList, candidate_pairs
from dynamics.state import State
from dynamics.walls import CylinderWall, PlaneWall


def lattice_specimen(particles, seed=0, diameter=0.1, height=0.2, r_min=1.28e-3, r_max=3.02e-3, porosity=0.37):
    """About ``particles`` spheres on a jittered cubic lattice filling the cylinder (m)."""
    rng = np.random.default_rng(seed)
    mean_cube = (r_max**4 - r_min**4) / (4 * (r_max - r_min))
    volume = np.pi * diameter**2 / 4 * height
    spacing = (np.pi * (diameter / 2 - r_max) ** 2 * height / particles) ** (1 / 3)
    axis = np.arange(-diameter / 2, diameter / 2, spacing) + spacing / 2
    x, y, z = np.meshgrid(axis, axis, np.arange(0, height, spacing) + spacing / 2, indexing="ij")
    points = np.column_stack([x.ravel(), y.ravel(), z.ravel()])
    points = points[np.hypot(points[:, 0], points[:, 1]) < diameter / 2 - r_max]
    radii = rng.uniform(r_min, r_max, len(points))
    # scale radii so that the solid fraction is the reference one, then jitter the centres
    radii *= ((1 - porosity) * volume / (4 / 3 * np.pi * mean_cube * len(points))) ** (1 / 3)
    points += rng.uniform(-0.1, 0.1, points.shape) * spacing
    return points, radii


def best_of(repeats, function):
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return min(times)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--particles", type=int, default=20500)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    positions, radii = lattice_specimen(args.particles)
    skin = 0.2 * radii.min()
    state = State.from_particles(positions, radii, 2700.0, 40e9, 0.25)
    bonds = candidate_pairs(positions, radii * 1.2, 0.0)          # η = 1.2 bond fabric (SPEC 4.2)
    state.bonds = bonds
    state.bond_intact = np.ones(len(bonds), bool)
    state.bond_intact[::10] = False                               # some broken bonds
    candidate_pairs(positions[:10], radii[:10], skin)             # numba compile outside the timings

    build = best_of(args.repeats, lambda: candidate_pairs(positions, radii, skin))
    tree = cKDTree(positions)
    reach = 2 * radii.max() + skin

    def kd_tree_pairs():
        pairs = tree.query_pairs(reach, output_type="ndarray")
        gap = np.linalg.norm(positions[pairs[:, 1]] - positions[pairs[:, 0]], axis=1)
        return pairs[gap < radii[pairs[:, 0]] + radii[pairs[:, 1]] + skin]

    kd_build = best_of(args.repeats, kd_tree_pairs)
    neighbours = NeighbourList(skin)
    neighbours.update(positions, radii, bonds)
    check = best_of(args.repeats, lambda: neighbours.update(positions, radii, bonds))

    contacts = HertzMindlinContacts(ContactParameters(restitution=0.5, sliding_friction=1.0), skin=skin)
    walls = [CylinderWall([0, 0, 0], [0, 0, 1], 0.05, 200e9, 0.3, 0.0001, 1.0, name="mould"),
             PlaneWall([0, 0, 0], [0, 0, 1], (0, 0, 0.1), 200e9, 0.3, 0.0001, 1.0, name="bottom"),
             PlaneWall([0, 0, 0.2], [0, 0, -1], (0, 0, -0.1), 200e9, 0.3, 0.0001, 1.0, name="top")]
    forces = np.zeros_like(positions)
    moments = np.zeros_like(positions)
    contacts.add_forces(state, 1e-7, forces, moments)              # compile + first build
    step = best_of(args.repeats, lambda: contacts.add_forces(state, 1e-7, forces, moments))
    for wall in walls:
        wall.add_forces(state, 1e-7, forces, moments)
    wall_step = best_of(args.repeats, lambda: [w.add_forces(state, 1e-7, forces, moments) for w in walls])
    print(json.dumps({
        "benchmark": "contacts_neighbours", "machine": platform.processor() or platform.machine(),
        "particles": len(positions), "bonds": len(bonds), "candidate_pairs": len(neighbours.pairs),
        "active_contacts": contacts.active_contacts, "skin_m": skin,
        "seconds": {"cell_list_build": build, "scipy_ckdtree_build": kd_build,
                    "rebuild_check_no_rebuild": check, "contact_step_no_rebuild": step,
                    "three_walls_step": wall_step},
        "repeats": args.repeats, "timing": "best of repeats, wall clock",
    }, indent=2))


if __name__ == "__main__":
    main()
