"""Benchmark: generate the reference specimen (SPEC 4.2) once and print its statistics as JSON.

    python benchmarks/packing_reference.py [out/reference_packing.npz] [--seed 0] [--specimen reference]

Reports particles, porosity (whole mould and bulk, 2 d_max away from the walls), radii,
d_f, largest overlap ratios, contact-fabric eigenvalues, bonds per particle at
η = 1.0, 1.1, 1.2, 1.4 (fabric eigenvalues at 1.2), seconds (numba compilation apart),
the load average, and one neighbour-list build timed against scipy's cKDTree.
Progress goes to stderr, the JSON to stdout.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import time

import numpy as np
from scipy.spatial import cKDTree

from dynamics import packing as packing_module
from dynamics.fabric import bond_statistics, create_bonds
from dynamics.neighbours import candidate_pairs
from dynamics.packing import Cylinder
from dynamics.scene import PRESETS, expected_particles, mould, preset
from dynamics.packing import UniformRadii, pack


def bulk_porosity(packing, margin):
    """Porosity of the spheres whose centres lie ≥ ``margin`` from every wall (cylinder along z)."""
    x, r = packing.positions, packing.radii
    c = packing.container
    inner = (np.hypot(x[:, 0], x[:, 1]) <= c.radius - margin) & (x[:, 2] >= margin) & (x[:, 2] <= c.height - margin)
    volume = np.pi * (c.radius - margin) ** 2 * (c.height - 2 * margin)
    return float(1.0 - np.sum(4.0 / 3.0 * np.pi * r[inner] ** 3) / volume)


def time_neighbour_search(packing, skin_ratio=0.2, repeats=5):
    """Seconds per build of the Verlet list (cutoff r_i + r_j + skin): ``neighbours.candidate_pairs``
    (the search of the packing and the DEM contacts) vs cKDTree."""
    x = np.ascontiguousarray(packing.positions)
    r = packing.radii
    skin = skin_ratio * r.max()
    candidate_pairs(x, r, skin)  # compiled / loaded
    start = time.perf_counter()
    for _ in range(repeats):
        first = candidate_pairs(x, r, skin)
    cell_list = (time.perf_counter() - start) / repeats
    start = time.perf_counter()
    for _ in range(repeats):
        pairs = cKDTree(x).query_pairs(2.0 * r.max() + skin, output_type="ndarray")
        distance = np.linalg.norm(x[pairs[:, 1]] - x[pairs[:, 0]], axis=1)
        pairs = pairs[distance < r[pairs[:, 0]] + r[pairs[:, 1]] + skin]
    kd_tree = (time.perf_counter() - start) / repeats
    return {"pairs": int(first.shape[0]), "pairs_ckdtree": int(pairs.shape[0]),
            "cell_list_numba_s": cell_list, "ckdtree_s": kd_tree}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("output", nargs="?", default="out/reference_packing.npz")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--specimen", default="reference", choices=sorted(PRESETS))
    args = parser.parse_args(argv)

    start = time.perf_counter()
    small = preset("small")
    pack(mould(small), UniformRadii(small.radius_min_m, small.radius_max_m), seed=0, removal_stages=2,
         max_rounds=50)  # compile the kernels (or load the cache)
    compile_seconds = time.perf_counter() - start
    p = preset(args.specimen, seed=args.seed)
    load_before = os.getloadavg()
    start = time.perf_counter()
    packing = pack(mould(p), UniformRadii(p.radius_min_m, p.radius_max_m), seed=args.seed,
                   progress=lambda info: print(json.dumps(info), file=sys.stderr))
    seconds = time.perf_counter() - start
    load_after = os.getloadavg()
    packing.save(args.output)

    bonds_per_particle = {}
    fabric_at_1_2 = None
    for eta in (1.0, 1.1, 1.2, 1.4):
        bonds, _ = create_bonds(packing.positions, packing.radii, contact_radius_multiplier=eta)
        stats = bond_statistics(packing.positions, bonds)
        bonds_per_particle[f"{eta:.1f}"] = stats["bonds_per_particle_mean"]
        if eta == 1.2:
            fabric_at_1_2 = stats["fabric_eigenvalues"]
    result = {
        "specimen": args.specimen,
        "container": packing_module.container_to_dict(packing.container),
        "seed": args.seed,
        **packing.stats,
        "expected_particles_at_porosity_0.37": expected_particles(p, 0.37),
        "bonds_per_particle_mean": bonds_per_particle,
        "bond_fabric_eigenvalues_eta_1.2": fabric_at_1_2,
        "seconds": seconds,
        "compile_or_cache_seconds": compile_seconds,
        "load_average_1min_before_after": [load_before[0], load_after[0]],
        "cpu_count": os.cpu_count(),
        "neighbour_list_build": time_neighbour_search(packing),
        "saved_to": str(args.output),
    }
    if isinstance(packing.container, Cylinder) and packing.container.axis == "z":
        result["bulk_porosity_2dmax_from_walls"] = bulk_porosity(packing, 4.0 * packing.radii.max())
    print(json.dumps(result, indent=2))
    return result


if __name__ == "__main__":
    main()
