"""The ``Frame`` model: nodes, bonds, sections, supports and loads as arrays (SPEC 2).

A scene is described by arrays; ``Frame.solve`` turns them into the global
stiffness matrix (``assembly``), solves it (``linear_solvers``) and returns a
``StaticResult`` (``results``). Physics lives in ``element`` and ``section``.
"""
from __future__ import annotations

import time
import warnings

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components

from . import element as el
from .assembly import assemble_node_blocks
from .dofs import DOF_NAMES, GRID_DOFS, MODE_NAMES, PLANAR_DOFS, PLANE_NAMES, describe, parse_dofs, rigid_body_modes
from .linear_solvers import (DIRECT_SOLVER_LIMIT, DirectSolver, IterativeSolver, SingularStiffnessError, jacobi_scaling,
                             scale_symmetrically)
from .section import circular_section, resolve_shear_factor
from .validation import one_value_per_item
from .section import shear_modulus as isotropic_shear_modulus

DEFAULT_CASE = "default"


class MechanismError(ValueError):
    """The structure can move without deforming: supports or connectivity are missing."""


class ConditioningWarning(UserWarning):
    """The condition number threatens the digits asked for."""


def _checked_ids(ids, count, item):
    """An id, an id array or a boolean mask → int64 ids; a missing item is named."""
    ids = np.atleast_1d(np.asarray(ids))
    if ids.dtype == bool:
        ids = np.flatnonzero(ids)
    ids = ids.astype(np.int64).ravel()
    bad = ids[(ids < 0) | (ids >= count)]
    if bad.size:
        raise ValueError(f"{item} {bad[0]} does not exist (there are {count} {item}s)")
    return ids


def _per_bond(name, value, m, positive=True):
    return one_value_per_item(name, value, m, "bond", positive)


class Frame:
    """A network of circular Timoshenko bonds between nodes.

    Parameters
    ----------
    nodes : (n, 3) array, m
    bonds : (m, 2) int array of node indices
    radius, youngs_modulus, poisson_ratio : scalar or (m,) — bond radius r_b [m], E [Pa], ν
    shear_factor : f_s: number, per-bond array, ``"source"`` (10/9), ``"hutchinson"`` or
        ``"euler-bernoulli"`` (0).
    area, second_moment_y, second_moment_z, torsion_constant : optional per-bond section
        overrides [m², m⁴] (default: the circle of radius r_b). ``radius`` is still the
        outer-fibre distance used for the stresses.
    shear_modulus : optional override of G [Pa] (default E/(2(1+ν))).
    """

    def __init__(self, nodes, bonds, radius, youngs_modulus, poisson_ratio, shear_factor=10.0 / 9.0, *,
                 area=None, second_moment_y=None, second_moment_z=None, torsion_constant=None,
                 shear_modulus=None):
        nodes = np.array(nodes, dtype=float)
        if nodes.ndim != 2 or nodes.shape[1] != 3:
            raise ValueError(f"nodes must have shape (n, 3), got {nodes.shape}")
        bad = np.flatnonzero(~np.isfinite(nodes).all(axis=1))
        if bad.size:
            raise ValueError(f"node {bad[0]} has a non-finite coordinate {nodes[bad[0]].tolist()}")
        bonds = np.array(bonds)
        if bonds.size == 0:
            bonds = bonds.reshape(0, 2)
        if bonds.ndim != 2 or bonds.shape[1] != 2:
            raise ValueError(f"bonds must have shape (m, 2), got {bonds.shape}")
        if not np.issubdtype(bonds.dtype, np.integer):
            if not np.all(np.equal(np.mod(bonds, 1), 0)):
                raise ValueError("bonds must hold integer node indices")
            bonds = bonds.astype(np.int64)
        bonds = bonds.astype(np.int64)
        n, m = nodes.shape[0], bonds.shape[0]
        outside = np.flatnonzero((bonds < 0).any(axis=1) | (bonds >= n).any(axis=1))
        if outside.size:
            raise ValueError(f"bond {outside[0]} {bonds[outside[0]].tolist()} refers to a missing node (there are {n} nodes)")
        selfs = np.flatnonzero(bonds[:, 0] == bonds[:, 1])
        if selfs.size:
            raise ValueError(f"bond {selfs[0]} joins node {bonds[selfs[0], 0]} to itself")
        pair = np.sort(bonds, axis=1)
        key = pair[:, 0] * n + pair[:, 1]
        order = np.argsort(key, kind="stable")
        same = np.flatnonzero(key[order][1:] == key[order][:-1])
        if same.size:
            first, second = order[same[0]], order[same[0] + 1]
            raise ValueError(f"bonds {first} and {second} both join nodes {pair[first].tolist()} (duplicate bond)")
        lengths = np.linalg.norm(nodes[bonds[:, 1]] - nodes[bonds[:, 0]], axis=1)
        scale = max(np.ptp(nodes, axis=0).max() if n else 0.0, 1e-300)
        short = np.flatnonzero(lengths <= 1e-12 * scale)
        if short.size:
            raise ValueError(f"bond {short[0]} between nodes {bonds[short[0]].tolist()} has zero length")

        self.nodes, self.bonds, self.lengths = nodes, bonds, lengths
        self.radius = _per_bond("radius", radius, m)
        self.youngs_modulus = _per_bond("youngs_modulus", youngs_modulus, m)
        self.poisson_ratio = _per_bond("poisson_ratio", poisson_ratio, m, positive=False)
        bad = np.flatnonzero((self.poisson_ratio <= -1) | (self.poisson_ratio >= 0.5))
        if bad.size:
            raise ValueError(f"poisson_ratio of bond {bad[0]} is {self.poisson_ratio[bad[0]]}: it must lie in (-1, 0.5)")
        self.shear_factor = np.broadcast_to(resolve_shear_factor(shear_factor, self.poisson_ratio), (m,)).copy()
        A, I, J = circular_section(self.radius)
        self.area = A if area is None else _per_bond("area", area, m)
        self.second_moment_y = I if second_moment_y is None else _per_bond("second_moment_y", second_moment_y, m)
        self.second_moment_z = I if second_moment_z is None else _per_bond("second_moment_z", second_moment_z, m)
        self.torsion_constant = J if torsion_constant is None else _per_bond("torsion_constant", torsion_constant, m)
        self.shear_modulus = (isotropic_shear_modulus(self.youngs_modulus, self.poisson_ratio)
                              if shear_modulus is None else _per_bond("shear_modulus", shear_modulus, m))

        self.fixed = np.zeros((n, 6), bool)
        self.prescribed = np.zeros((n, 6))
        self.springs = np.zeros((n, 6))
        self.releases = np.zeros((m, 12), bool)
        self.loads = {}

    # ------------------------------------------------------------------ scene
    @property
    def n_nodes(self):
        return self.nodes.shape[0]

    @property
    def n_bonds(self):
        return self.bonds.shape[0]

    def _node_ids(self, node_ids):
        return _checked_ids(node_ids, self.n_nodes, "node")

    def _bond_ids(self, bond_ids):
        return _checked_ids(bond_ids, self.n_bonds, "bond")

    def bond_stresses(self, bond_forces):
        """SPEC 1 outer-fibre stresses of local end forces (m, 12) of this frame's bonds."""
        return el.bond_stresses(bond_forces, self.radius, self.area,
                                np.sqrt(self.second_moment_y * self.second_moment_z))

    def fix(self, node_ids, dofs="all"):
        """Fix the given DOFs (subset of ``"ux uy uz rx ry rz"`` or ``"all"``) at zero."""
        return self.prescribe(node_ids, dofs, 0.0)

    def prescribe(self, node_ids, dofs, values):
        """Prescribe displacements [m] / rotations [rad] on DOFs; ``values`` broadcast to (nodes, dofs)."""
        ids, cols = self._node_ids(node_ids), list(parse_dofs(dofs))
        values = np.broadcast_to(np.asarray(values, float), (ids.size, len(cols)))
        if not np.isfinite(values).all():
            raise ValueError("prescribed values must be finite")
        previous = self.prescribed[np.ix_(ids, cols)]
        clash = self.fixed[np.ix_(ids, cols)] & ~np.isclose(previous, values, rtol=1e-14, atol=0.0)
        if clash.any():
            i, j = np.argwhere(clash)[0]
            raise ValueError(
                f"contradictory supports: {DOF_NAMES[cols[j]]} of node {ids[i]} is already prescribed "
                f"to {previous[i, j]!r}, now {values[i, j]!r}"
            )
        self.fixed[np.ix_(ids, cols)] = True
        self.prescribed[np.ix_(ids, cols)] = values
        return self

    def spring(self, node_ids, dofs, stiffness):
        """Elastic supports: grounded springs [N/m or N·m/rad] on the given DOFs (they add up)."""
        ids, cols = self._node_ids(node_ids), list(parse_dofs(dofs))
        k = np.broadcast_to(np.asarray(stiffness, float), (ids.size, len(cols)))
        if not (np.isfinite(k).all() and (k >= 0).all()):
            raise ValueError("spring stiffness must be finite and >= 0")
        np.add.at(self.springs, (ids[:, None], np.array(cols)[None, :]), k)
        return self

    def release(self, bond_ids, end="both", dofs="ry rz"):
        """End releases (hinges): the named local DOFs of the bond end carry no force.

        ``end`` is ``"a"`` (α, first node), ``"b"`` (β) or ``"both"``; ``dofs`` are local
        (``"rx ry rz"`` moments by default ``"ry rz"`` — a bending hinge; translations too).
        """
        ids, cols = self._bond_ids(bond_ids), np.array(parse_dofs(dofs))
        ends = {"a": [0], "b": [6], "both": [0, 6]}.get(str(end).lower())
        if ends is None:
            raise ValueError(f"end must be 'a', 'b' or 'both', got {end!r}")
        for offset in ends:
            self.releases[np.ix_(ids, cols + offset)] = True
        return self

    def load(self, node_ids, force=(0.0, 0.0, 0.0), moment=(0.0, 0.0, 0.0), case=DEFAULT_CASE):
        """Add nodal forces [N] and moments [N·m] (global axes) in a load case; loads accumulate."""
        ids = self._node_ids(node_ids)
        values = np.concatenate(
            [np.broadcast_to(np.asarray(force, float), (ids.size, 3)),
             np.broadcast_to(np.asarray(moment, float), (ids.size, 3))], axis=1)
        if not np.isfinite(values).all():
            raise ValueError("loads must be finite")
        array = self.loads.setdefault(case, np.zeros((self.n_nodes, 6)))
        np.add.at(array, ids, values)
        return self

    # --------------------------------------------------------------- matrices
    def local_stiffness(self):
        """Local element matrices (m, 12, 12) with end releases condensed out."""
        K = el.bond_local_stiffness(self.lengths, self.area, self.second_moment_y, self.second_moment_z,
                                    self.torsion_constant, self.youngs_modulus, self.shear_modulus,
                                    self.shear_factor)
        if self.releases.any():
            K = condense_releases(K, self.releases)
        return K

    def frames(self):
        """Local axes γ (m, 3, 3) of every bond (SPEC 1 rule)."""
        return el.bond_frames(self.nodes[self.bonds[:, 0]], self.nodes[self.bonds[:, 1]])

    def choose_dofs(self, dofs="auto"):
        """The DOFs per node the scene needs: ``(indices, description)`` (SPEC 2.3)."""
        if not isinstance(dofs, str) or dofs not in ("auto", "3d", "planar", "grid"):
            raise ValueError(f"unknown dofs option {dofs!r}: use 'auto', '3d', 'planar' or 'grid'")
        if dofs == "3d":
            return tuple(range(6)), "3D frame (6 DOFs per node: ux uy uz rx ry rz)"
        flat = [axis for axis in (2, 1, 0) if np.ptp(self.nodes[:, axis]) <= 1e-12 * max(np.ptp(self.nodes), 1e-300)]
        if not flat:
            if dofs != "auto":
                raise ValueError(f"dofs={dofs!r} needs all nodes in one coordinate plane; they are not")
            return tuple(range(6)), "3D frame (6 DOFs per node: ux uy uz rx ry rz)"
        normal = flat[0]
        actions = np.abs(sum(self.loads.values(), np.zeros((self.n_nodes, 6))))
        actions = actions + np.abs(self.prescribed)
        planar, grid = PLANAR_DOFS[normal], GRID_DOFS[normal]
        uses_planar = actions[:, list(planar)].any()
        uses_grid = actions[:, list(grid)].any()
        plane = PLANE_NAMES[normal]
        if dofs == "planar" or (dofs == "auto" and uses_planar and not uses_grid):
            if uses_grid:
                raise ValueError(f"dofs='planar' but the scene is loaded out of its {plane} plane")
            return planar, f"planar frame in {plane} (3 DOFs per node: {describe(planar)})"
        if dofs == "grid" or (dofs == "auto" and uses_grid and not uses_planar):
            if uses_planar:
                raise ValueError(f"dofs='grid' but the scene is loaded in its {plane} plane")
            return grid, f"grid normal to {plane} (3 bending DOFs per node: {describe(grid)})"
        return tuple(range(6)), "3D frame (6 DOFs per node: ux uy uz rx ry rz)"

    def stiffness_matrix(self, active_dofs=tuple(range(6))):
        """Global stiffness (BSR, node-major, len(active_dofs) DOFs per node) and the element data."""
        K_local = self.local_stiffness()
        gamma = self.frames()
        K_global = el.rotate_to_global(K_local, gamma)
        keep = list(active_dofs) + [6 + i for i in active_dofs]
        if len(active_dofs) < 6:
            K_global = K_global[:, keep][:, :, keep]
        return assemble_node_blocks(K_global, self.bonds, self.n_nodes), K_local, gamma

    # ------------------------------------------------------------------ solve
    def solve(self, case=DEFAULT_CASE, dofs="auto", solver="auto", rtol=1e-9):
        """Solve one load case; see ``solve_cases`` for the options."""
        if case not in self.loads and case != DEFAULT_CASE:
            raise ValueError(f"unknown load case {case!r}; defined: {sorted(self.loads) or 'none'}")
        return self.solve_cases(cases=[case], dofs=dofs, solver=solver, rtol=rtol)[case]

    def solve_cases(self, cases=None, dofs="auto", solver="auto", rtol=1e-9, refinement="auto"):
        """Solve every load case from one factorisation → ``{case: StaticResult}``.

        dofs   : ``"auto"`` (planar/grid scenes use 3 DOFs per node), ``"3d"``, ``"planar"``, ``"grid"``.
        solver : ``"auto"``, ``"direct"`` (SuperLU) or ``"iterative"`` (PCG + AMG).
        rtol   : relative accuracy asked for; a condition estimate κ with κ·ε > rtol warns.
        refinement : steps of mixed-precision iterative refinement u += K⁻¹(f − K u), the residual
            evaluated in extended (long double) precision; ``"auto"`` = 3 steps when κ ε > rtol, else 0.
        """
        from .results import StaticResult

        if solver not in ("auto", "direct", "iterative"):
            raise ValueError(f"unknown solver {solver!r}: use 'auto', 'direct' or 'iterative'")
        cases = list(self.loads) if cases is None else list(cases)
        if not cases:
            cases = [DEFAULT_CASE]
        seconds = {}
        start = time.perf_counter()
        active, description = self.choose_dofs(dofs)
        k = len(active)
        K, K_local, gamma = self.stiffness_matrix(active)
        seconds["assembly"] = time.perf_counter() - start

        n = self.n_nodes
        fixed = self.fixed[:, active].ravel()
        springs = self.springs[:, active].ravel()
        prescribed = self.prescribed[:, active].ravel()
        loads = np.stack([self.loads.get(c, np.zeros((n, 6)))[:, active].ravel() for c in cases], axis=1)
        self._check_mechanisms(active, fixed, springs)

        free = np.flatnonzero(~fixed)
        constrained = np.flatnonzero(fixed)
        K_csr = K.tocsr()
        K_total = K_csr + sp.diags(springs) if springs.any() else K_csr
        free_rows = K_total[free]
        K_ff = free_rows[:, free]
        rhs = loads[free] - (free_rows[:, constrained] @ prescribed[constrained])[:, None]
        del free_rows

        start = time.perf_counter()
        try:
            scale = jacobi_scaling(K_ff)
        except SingularStiffnessError as error:
            raise MechanismError(self._name_equations(error, free, active, "have no stiffness")) from None
        method = solver
        if method == "auto":
            method = "direct" if free.size <= DIRECT_SOLVER_LIMIT else "iterative"
        try:
            if method == "direct":
                linear = DirectSolver(scale_symmetrically(K_ff, scale))
            else:  # scales K_ff while embedding it in node blocks: one matrix copy fewer
                near_null = rigid_body_modes(self.nodes, active)[free] / scale[:, None]
                linear = IterativeSolver(K_ff, near_null_space=near_null, rtol=min(rtol, 1e-9) * 1e-1,
                                         free=free, n_dofs=n * k, dofs_per_node=k, scale=scale)
        except SingularStiffnessError as error:
            raise MechanismError(self._name_equations(error, free, active, "are not restrained")) from None
        seconds["factorisation"] = time.perf_counter() - start
        start = time.perf_counter()
        solution = scale[:, None] * linear.solve(scale[:, None] * rhs)
        seconds["solve"] = time.perf_counter() - start
        start = time.perf_counter()
        condition = linear.condition_estimate()
        seconds["condition estimate"] = time.perf_counter() - start
        eps = np.finfo(float).eps
        steps = (3 if condition * eps > rtol else 0) if refinement == "auto" else int(refinement)
        if steps:
            start = time.perf_counter()
            solution = refine_in_extended_precision(K_ff, rhs, solution, scale, linear, steps)
            seconds["refinement"] = time.perf_counter() - start
        if condition * eps > rtol:
            warnings.warn(
                f"condition estimate {condition:.2e} of the scaled stiffness matrix: about "
                f"{np.log10(condition):.0f} of 16 digits may be lost, more than rtol={rtol:g} allows",
                ConditioningWarning, stacklevel=2)

        K_ff = sp.csr_matrix(K_ff)
        row_sums = np.add.reduceat(np.abs(K_ff.data), K_ff.indptr[:-1]) if K_ff.nnz else np.zeros(1)
        matrix_norm = float(row_sums.max()) if K_ff.shape[0] else 0.0  # ‖K‖∞ (no rows are empty)
        results = {}
        for j, case in enumerate(cases):
            start = time.perf_counter()
            u = prescribed.copy()
            u[free] = solution[:, j]
            residual_vector = K_ff @ solution[:, j] - rhs[:, j]
            reference = np.linalg.norm(rhs[:, j])
            residual = float(np.linalg.norm(residual_vector) / reference) if reference > 0 else 0.0
            scale_of_terms = matrix_norm * np.abs(solution[:, j]).max(initial=0.0) + np.abs(rhs[:, j]).max(initial=0.0)
            backward_error = float(np.abs(residual_vector).max(initial=0.0) / scale_of_terms) if scale_of_terms > 0 else 0.0
            reactions_active = K_csr @ u - loads[:, j]
            reactions_active[~fixed & (springs == 0)] = 0.0
            full_u = np.zeros((n, 6))
            full_u[:, active] = u.reshape(n, k)
            reactions = np.zeros((n, 6))
            reactions[:, active] = reactions_active.reshape(n, k)
            u_elements = np.concatenate([full_u[self.bonds[:, 0]], full_u[self.bonds[:, 1]]], axis=1)
            forces = np.einsum("mij,mj->mi", K_local, el.to_local(u_elements, gamma))
            case_seconds = dict(seconds, recovery=time.perf_counter() - start)
            results[case] = StaticResult(
                frame=self, case=case, displacements=full_u[:, :3], rotations=full_u[:, 3:],
                reactions=reactions, bond_forces=forces,
                bond_stresses=self.bond_stresses(forces),
                residual=residual, backward_error=backward_error, condition_estimate=condition, active_dofs=description,
                solver=linear.name, n_equations=int(free.size), iterations=int(getattr(linear, "iterations", 0)),
                seconds=case_seconds)
        return results

    def combine(self, factors, **options):
        """Load combination Σ factor·case (linear superposition) from one factorisation."""
        results = self.solve_cases(cases=list(factors), **options)
        return sum_results(results, factors)

    # --------------------------------------------------------- diagnostics
    def _check_mechanisms(self, active, fixed, springs):
        """Name unsupported rigid-body motions of every connected part (before solving)."""
        n, k = self.n_nodes, len(active)
        restrained = (fixed | (springs > 0)).reshape(n, k)
        graph = sp.coo_matrix((np.ones(self.n_bonds), (self.bonds[:, 0], self.bonds[:, 1])), shape=(n, n))
        count, labels = connected_components(graph, directed=False)
        for part in range(count):
            members = np.flatnonzero(labels == part)
            modes = rigid_body_modes(self.nodes[members], active)
            mask = restrained[members].ravel()
            at_supports = modes[mask]
            # rigid modes relevant in the reduced DOF set
            relevant = np.flatnonzero(np.abs(modes).max(axis=0) > 0)
            norm = np.linalg.norm(modes[:, relevant], axis=0)
            at_supports = at_supports[:, relevant] / norm
            # rank of the rigid modes as seen by the supports
            if at_supports.shape[0] == 0:
                free_modes = np.eye(len(relevant))
            else:
                # the full V is needed only when there are fewer support rows than modes
                _, s, vt = np.linalg.svd(at_supports, full_matrices=at_supports.shape[0] < at_supports.shape[1])
                rank = int(np.sum(s > 1e-9 * max(s.max(), 1e-300)))
                free_modes = vt[rank:]
            if free_modes.shape[0] == 0:
                continue
            names = []
            for vector in free_modes:
                dominant = relevant[np.argmax(np.abs(vector))]
                names.append(MODE_NAMES[dominant])
            listed = members[:10].tolist()
            more = f" and {members.size - 10} more" if members.size > 10 else ""
            what = "node" if members.size == 1 else "part with nodes"
            raise MechanismError(
                f"mechanism: the {what} {listed}{more} is not supported against "
                f"{', '.join(sorted(set(names)))} ({free_modes.shape[0]} free rigid-body mode(s) among "
                f"DOFs {describe(active)}); fix or spring-support more DOFs"
            )

    def _name_equations(self, error, free, active, what):
        k = len(active)
        equations = free[error.equations] if error.equations.size else np.array([], int)
        items = [f"node {e // k} {DOF_NAMES[active[e % k]]}" for e in equations[:10]]
        more = f" and {equations.size - 10} more" if equations.size > 10 else ""
        detail = f": {', '.join(items)}{more}" if items else ""
        return (f"mechanism: {error}; these DOFs {what}{detail} "
                "(check end releases, loose nodes and supports)")


def refine_in_extended_precision(matrix, rhs, solution, scale, linear, steps):
    """Iterative refinement with the residual f − K u in long double (Wilkinson/Moler).

    With the residual in higher precision the forward error falls to about ε as long as
    κ ε < 1, instead of stalling at κ ε; the matrix itself keeps its double rounding.
    """
    wide = np.longdouble
    K = sp.csr_matrix(matrix)
    K_wide = sp.csr_matrix((K.data.astype(wide), K.indices, K.indptr), shape=K.shape)
    u = solution.astype(wide)
    f = rhs.astype(wide)
    for _ in range(steps):
        residual = f - K_wide @ u
        u += (scale[:, None] * linear.solve(scale[:, None] * residual.astype(float))).astype(wide)
    return u.astype(float)


def condense_releases(K, releases):
    """Static condensation of released end DOFs: K_kk − K_kr K_rr⁻¹ K_rk, zero rows/cols for r."""
    K = K.copy()
    patterns, inverse = np.unique(releases, axis=0, return_inverse=True)
    for p, pattern in enumerate(patterns):
        if not pattern.any():
            continue
        which = np.flatnonzero(inverse.ravel() == p)
        r = np.flatnonzero(pattern)
        kept = np.flatnonzero(~pattern)
        Kb = K[which]
        Krr = Kb[:, r][:, :, r]
        Krk = Kb[:, r][:, :, kept]
        Kkr = Kb[:, kept][:, :, r]
        try:
            correction = Kkr @ np.linalg.solve(Krr, Krk)
        except np.linalg.LinAlgError:
            raise ValueError(f"end releases {describe(r % 6)} of bond {which[0]} leave it unstable") from None
        Kc = np.zeros_like(Kb)
        Kc[np.ix_(np.arange(which.size), kept, kept)] = Kb[:, kept][:, :, kept] - correction
        K[which] = Kc
    return K


def sum_results(results, factors):
    """Σ factor · result for linear results of the same frame."""
    from .results import StaticResult

    items = [(results[c], f) for c, f in factors.items()]
    first = items[0][0]
    total = {name: sum(f * getattr(r, name) for r, f in items)
             for name in ("displacements", "rotations", "reactions", "bond_forces")}
    frame = first.frame
    return StaticResult(
        frame=frame, case=" + ".join(f"{f:g}·{c}" for c, f in factors.items()),
        bond_stresses=frame.bond_stresses(total["bond_forces"]),
        residual=max(r.residual for r, _ in items), backward_error=max(r.backward_error for r, _ in items),
        condition_estimate=first.condition_estimate,
        active_dofs=first.active_dofs, solver=first.solver, n_equations=first.n_equations,
        iterations=first.iterations, seconds=first.seconds, **total)
