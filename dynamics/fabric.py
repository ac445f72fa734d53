"""Bond fabric: bonds between nearby particles and the statistics of their network (SPEC 3.6).

A bond joins every pair A, B with |P_B − P_A| ≤ η (r_A + r_B) (η: contact radius
multiplier, no nearest-neighbour limit), optionally only between given particle
types; its radius is λ min(r_A, r_B) (λ: bond radius multiplier).
"""
from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

#: The three planes of the rose diagrams: (name, first axis, second axis).
ROSE_PLANES = (("XY", 0, 1), ("XZ", 0, 2), ("YZ", 1, 2))


def validate_particles(positions, radii):
    """Positions (n, 3) and radii (n,) as float arrays; a clear error names the first bad item."""
    positions = np.asarray(positions, float)
    radii = np.asarray(radii, float)
    if positions.ndim != 2 or positions.shape[1] != 3:
        raise ValueError(f"positions must have shape (n, 3), got {positions.shape}")
    if radii.shape != (positions.shape[0],):
        raise ValueError(f"radii must have shape ({positions.shape[0]},), got {radii.shape}")
    bad = np.flatnonzero(~np.all(np.isfinite(positions), axis=1))
    if bad.size:
        raise ValueError(f"positions[{bad[0]}] = {positions[bad[0]]} is not finite")
    bad = np.flatnonzero(~(np.isfinite(radii) & (radii > 0)))
    if bad.size:
        raise ValueError(f"radii[{bad[0]}] = {radii[bad[0]]!r} must be a positive finite radius [m]")
    return positions, radii


def _allowed_by_type(bonds, type_id, allowed_type_pairs, n):
    type_id = np.asarray(type_id)
    if type_id.shape != (n,) or not np.issubdtype(type_id.dtype, np.integer):
        raise ValueError(f"type_id must be an integer array of shape ({n},), got {type_id.dtype} {type_id.shape}")
    allowed = set()
    for pair in allowed_type_pairs:
        if len(pair) != 2:
            raise ValueError(f"allowed_type_pairs entry {pair!r} must be a pair of particle types")
        a, b = (int(v) for v in pair)
        allowed.add((min(a, b), max(a, b)))
    type_a, type_b = type_id[bonds[:, 0]], type_id[bonds[:, 1]]
    low, high = np.minimum(type_a, type_b), np.maximum(type_a, type_b)
    keep = np.zeros(bonds.shape[0], bool)
    for a, b in allowed:
        keep |= (low == a) & (high == b)
    return keep


def create_bonds(positions, radii, contact_radius_multiplier=1.2, bond_radius_multiplier=1.0,
                 type_id=None, allowed_type_pairs=None):
    """Bonds (m, 2) int64 (i < j, sorted, unique) between all pairs with
    |P_B − P_A| ≤ η (r_A + r_B), and their radii λ min(r_A, r_B) (m,) [m] (SPEC 3.6).

    With ``type_id`` (n,) and ``allowed_type_pairs`` (e.g. ``[(0, 0), (0, 1)]``, unordered)
    only pairs of those types are bonded.
    """
    positions, radii = validate_particles(positions, radii)
    eta, lam = float(contact_radius_multiplier), float(bond_radius_multiplier)
    if not np.isfinite(eta) or eta <= 0:
        raise ValueError(f"contact_radius_multiplier = {contact_radius_multiplier!r} must be positive")
    if not np.isfinite(lam) or lam <= 0:
        raise ValueError(f"bond_radius_multiplier = {bond_radius_multiplier!r} must be positive")
    if allowed_type_pairs is not None and type_id is None:
        raise ValueError("allowed_type_pairs needs type_id (one particle type per particle)")
    n = radii.shape[0]
    if n < 2:
        return np.zeros((0, 2), np.int64), np.zeros(0)
    candidates = cKDTree(positions).query_pairs(2.0 * eta * radii.max(), output_type="ndarray")
    candidates = candidates.astype(np.int64).reshape(-1, 2)
    distance = np.linalg.norm(positions[candidates[:, 1]] - positions[candidates[:, 0]], axis=1)
    keep = distance <= eta * (radii[candidates[:, 0]] + radii[candidates[:, 1]])
    if type_id is not None and allowed_type_pairs is not None:
        keep &= _allowed_by_type(candidates, type_id, allowed_type_pairs, n)
    bonds = candidates[keep]
    bonds = bonds[np.lexsort((bonds[:, 1], bonds[:, 0]))]
    return bonds, lam * np.minimum(radii[bonds[:, 0]], radii[bonds[:, 1]])


def bond_directions(positions, bonds):
    """Unit vectors n = (P_B − P_A)/|P_B − P_A| of the bonds (m, 3)."""
    positions = np.asarray(positions, float)
    bonds = np.asarray(bonds, np.int64).reshape(-1, 2)
    vectors = positions[bonds[:, 1]] - positions[bonds[:, 0]]
    return vectors / np.linalg.norm(vectors, axis=1, keepdims=True)


def bonds_per_particle(bonds, n_particles):
    """Number of bonds B of each particle (n,)."""
    return np.bincount(np.asarray(bonds, np.int64).ravel(), minlength=n_particles)


def fabric_tensor(directions):
    """Fabric tensor Φ = (1/m) Σ n ⊗ n of unit bond (or contact) normals (3, 3); trace 1,
    eigenvalues 1/3 each for an isotropic fabric."""
    directions = np.asarray(directions, float).reshape(-1, 3)
    if directions.shape[0] == 0:
        return np.full((3, 3), np.nan)
    return directions.T @ directions / directions.shape[0]


def rose_histogram(directions, plane="XY", bins=36):
    """Rose diagram of the bond orientations projected on a plane: bin edges on [0, 2π) [rad]
    and weights. Each bond adds its projected length √(n_a² + n_b²) at φ = atan2(n_b, n_a)
    and at φ + π (bonds are undirected), so bonds normal to the plane do not count and an
    isotropic fabric gives a circle."""
    names = {name: (a, b) for name, a, b in ROSE_PLANES}
    if plane not in names:
        raise ValueError(f"plane = {plane!r} must be one of {sorted(names)}")
    a, b = names[plane]
    directions = np.asarray(directions, float).reshape(-1, 3)
    angle = np.mod(np.arctan2(directions[:, b], directions[:, a]), np.pi)
    length = np.hypot(directions[:, a], directions[:, b])
    edges = np.linspace(0.0, 2.0 * np.pi, bins + 1)
    weights, _ = np.histogram(np.concatenate([angle, angle + np.pi]), bins=edges,
                              weights=np.concatenate([length, length]))
    return edges, weights


def bond_statistics(positions, bonds):
    """Number of bonds, bonds per particle (mean and histogram: particles with 0, 1, 2, …
    bonds), the fabric tensor and its eigenvalues (SPEC 3.6)."""
    positions = np.asarray(positions, float)
    per_particle = bonds_per_particle(bonds, positions.shape[0])
    tensor = fabric_tensor(bond_directions(positions, bonds))
    return {
        "bonds": int(np.asarray(bonds).reshape(-1, 2).shape[0]),
        "bonds_per_particle_mean": float(per_particle.mean()) if per_particle.size else 0.0,
        "bonds_per_particle_histogram": np.bincount(per_particle).tolist(),
        "fabric_tensor": tensor.tolist(),
        "fabric_eigenvalues": np.linalg.eigvalsh(tensor).tolist() if len(bonds) else [],
    }


def plot_rose_diagrams(directions, path, bins=36, title=None):
    """Presentation: write the rose diagrams of the XY, XZ and YZ planes to a PNG file."""
    from matplotlib.figure import Figure  # optional dependency, no pyplot state or backend change

    figure = Figure(figsize=(12, 4.3))
    axes = figure.subplots(1, 3, subplot_kw={"projection": "polar"})
    for ax, (name, _, _) in zip(axes, ROSE_PLANES):
        edges, counts = rose_histogram(directions, name, bins)
        ax.bar(edges[:-1], counts, width=np.diff(edges), align="edge", edgecolor="k", linewidth=0.4)
        ax.set_title(f"{name} plane")
        ax.set_yticklabels([])
    if title:
        figure.suptitle(title)
    figure.tight_layout()
    figure.savefig(path, dpi=120)
    return path
