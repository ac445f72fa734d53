"""Degree-of-freedom names and the reduced DOF sets of planar scenes (SPEC 2.3)."""
from __future__ import annotations

import numpy as np

DOF_NAMES = ("ux", "uy", "uz", "rx", "ry", "rz")

#: For each coordinate plane (normal axis 0, 1, 2): in-plane DOFs of a planar frame
#: loaded in its plane, and the bending DOFs of a grid loaded normal to it.
PLANAR_DOFS = {2: (0, 1, 5), 1: (0, 2, 4), 0: (1, 2, 3)}
GRID_DOFS = {2: (2, 3, 4), 1: (1, 3, 5), 0: (0, 4, 5)}
PLANE_NAMES = {2: "XY", 1: "XZ", 0: "YZ"}


def parse_dofs(dofs):
    """``"all"``, ``"ux uy rz"``, ``["ux", "rz"]`` or indices → sorted tuple of DOF indices 0…5."""
    if isinstance(dofs, str):
        if dofs.strip().lower() == "all":
            return tuple(range(6))
        items = dofs.replace(",", " ").split()
    else:
        items = list(np.atleast_1d(dofs))
    out = set()
    for item in items:
        if isinstance(item, str):
            key = item.strip().lower()
            if key not in DOF_NAMES:
                raise ValueError(f"unknown DOF {item!r}: use a subset of {' '.join(DOF_NAMES)} or 'all'")
            out.add(DOF_NAMES.index(key))
        else:
            value = item.item() if isinstance(item, np.generic) else item
            if isinstance(value, bool) or not isinstance(value, (int, float)) or value != int(value):
                raise ValueError(f"DOF {value!r} is neither a name ({' '.join(DOF_NAMES)}) nor an integer index 0…5")
            index = int(value)
            if not 0 <= index < 6:
                raise ValueError(f"DOF index {value} out of range 0…5")
            out.add(index)
    if not out:
        raise ValueError("no DOF given")
    return tuple(sorted(out))


def describe(dof_indices):
    return " ".join(DOF_NAMES[i] for i in dof_indices)


def rigid_body_modes(nodes, active_dofs):
    """The six rigid-body motions of a node set, restricted to the active DOFs: (n·k, 6).

    Columns: translations along X, Y, Z, then rotations about X, Y, Z through
    the centroid (u = e × (x − c), θ = e).
    """
    nodes = np.asarray(nodes, float)
    n = nodes.shape[0]
    relative = nodes - nodes.mean(axis=0)
    modes = np.zeros((n, 6, 6))
    for axis in range(3):
        modes[:, axis, axis] = 1.0
        e = np.zeros(3)
        e[axis] = 1.0
        modes[:, :3, 3 + axis] = np.cross(e, relative)
        modes[:, 3 + axis, 3 + axis] = 1.0
    return modes[:, list(active_dofs), :].reshape(n * len(active_dofs), 6)


MODE_NAMES = ("translation along X", "translation along Y", "translation along Z",
              "rotation about X", "rotation about Y", "rotation about Z")
