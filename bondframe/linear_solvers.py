"""Sparse symmetric positive-definite solvers used by the static branch.

Drivers, not physics: factor once, solve many right-hand sides, estimate the
condition number, and report the relative residual ‖K u − f‖/‖f‖.
Both solvers work on the symmetrically (Jacobi) scaled matrix
S = D^{-1/2} K D^{-1/2}, D = diag K, so translations and rotations are
measured on the same scale.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

#: Above this many equations ``solver="auto"`` switches from the direct to the iterative solver.
DIRECT_SOLVER_LIMIT = 60_000


class SingularStiffnessError(RuntimeError):
    """The stiffness matrix could not be factored: the structure is a mechanism."""

    def __init__(self, message, equations=()):
        super().__init__(message)
        self.equations = np.asarray(equations, int)


@dataclass
class LinearSolution:
    """Solution of S x = b for one or several right-hand sides, with diagnostics."""

    x: np.ndarray
    solver: str
    condition_estimate: float = float("nan")
    iterations: int = 0
    seconds: dict = field(default_factory=dict)


def jacobi_scaling(matrix):
    """D^{-1/2} for D = diag(K); a zero or negative diagonal names its equations."""
    diagonal = matrix.diagonal()
    bad = np.flatnonzero(~(diagonal > 0))
    if bad.size:
        raise SingularStiffnessError(
            f"{bad.size} equation(s) have no stiffness (zero diagonal)", equations=bad
        )
    return 1.0 / np.sqrt(diagonal)


class DirectSolver:
    """SuperLU factorisation (symmetric mode, minimum-degree ordering on Kᵀ+K), reused for every load case."""

    name = "direct (SuperLU)"

    def __init__(self, scaled_matrix):
        start = time.perf_counter()
        csc = sp.csc_matrix(scaled_matrix)
        self.matrix = csc
        try:
            self.factor = spla.splu(
                csc, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0,
                options=dict(SymmetricMode=True),
            )
        except RuntimeError as error:  # "Factor is exactly singular"
            raise SingularStiffnessError(f"stiffness matrix is singular ({error})") from None
        self.seconds = {"factorisation": time.perf_counter() - start}
        pivots = np.abs(self.factor.U.diagonal())
        # for a scaled SPD matrix the pivots lie in (0, 1]; a tiny one is a mechanism
        tiny = np.flatnonzero(pivots < 1e3 * np.finfo(float).eps)
        if tiny.size:
            raise SingularStiffnessError(
                f"stiffness matrix is singular to working precision ({tiny.size} pivot(s) < 2e-13)",
                equations=np.argsort(self.factor.perm_c)[tiny],  # U column j is A column perm_c⁻¹[j]
            )

    def solve(self, rhs):
        start = time.perf_counter()
        x = self.factor.solve(np.asarray(rhs, float))
        self.seconds["solve"] = self.seconds.get("solve", 0.0) + time.perf_counter() - start
        return x

    def condition_estimate(self):
        """1-norm condition estimate ‖S‖₁ ‖S⁻¹‖₁ (Higham–Tisseur, ``onenormest``)."""
        n = self.matrix.shape[0]
        if n == 0:
            return 1.0
        inverse = spla.LinearOperator(
            (n, n), matvec=self.factor.solve, rmatvec=self.factor.solve, dtype=float
        )
        norm = spla.onenormest(self.matrix) if n > 4 else np.abs(self.matrix.toarray()).sum(0).max()
        inverse_norm = spla.onenormest(inverse) if n > 4 else np.abs(
            self.factor.solve(np.eye(n))).sum(0).max()
        return float(norm * inverse_norm)


class IterativeSolver:
    """Preconditioned conjugate gradients with smoothed-aggregation AMG (pyamg).

    The near-null space handed to the AMG setup is the set of rigid-body modes
    of the free DOFs, so aggregation keeps beams' bending modes coarse.
    """

    name = "iterative (PCG + smoothed-aggregation AMG)"

    def __init__(self, scaled_matrix, near_null_space=None, rtol=1e-10, max_iterations=5000):
        import pyamg

        start = time.perf_counter()
        self.matrix = sp.csr_matrix(scaled_matrix)
        self.rtol = rtol
        self.max_iterations = max_iterations
        B = near_null_space if near_null_space is not None else np.ones((self.matrix.shape[0], 1))
        self.hierarchy = pyamg.smoothed_aggregation_solver(
            self.matrix, B=B, symmetry="symmetric", strength=("symmetric", {"theta": 0.0}),
            smooth=("jacobi", {"omega": 4.0 / 3.0}), max_coarse=2000,
        )
        self.preconditioner = self.hierarchy.aspreconditioner(cycle="V")
        self.seconds = {"setup": time.perf_counter() - start}
        self.iterations = 0
        self.extreme_ritz_values = (np.nan, np.nan)

    def solve(self, rhs):
        start = time.perf_counter()
        rhs = np.asarray(rhs, float)
        columns = rhs.reshape(rhs.shape[0], -1)
        out = np.empty_like(columns)
        for j in range(columns.shape[1]):
            out[:, j] = self._cg(columns[:, j])
        self.seconds["solve"] = self.seconds.get("solve", 0.0) + time.perf_counter() - start
        return out.reshape(rhs.shape)

    def _cg(self, b):
        """Plain PCG, recording the Lanczos coefficients for a condition estimate."""
        A, M = self.matrix, self.preconditioner
        x = np.zeros_like(b)
        r = b.copy()
        b_norm = np.linalg.norm(b)
        if b_norm == 0:
            return x
        z = M @ r
        p = z.copy()
        rz = r @ z
        alphas, betas = [], []
        for k in range(1, self.max_iterations + 1):
            Ap = A @ p
            alpha = rz / (p @ Ap)
            x += alpha * p
            r -= alpha * Ap
            alphas.append(alpha)
            if np.linalg.norm(r) <= self.rtol * b_norm:
                break
            z = M @ r
            rz_new = r @ z
            beta = rz_new / rz
            betas.append(beta)
            rz = rz_new
            p = z + beta * p
        else:
            raise RuntimeError(
                f"PCG did not reach rtol {self.rtol:g} in {self.max_iterations} iterations "
                f"(relative residual {np.linalg.norm(r) / b_norm:.2e})"
            )
        self.iterations = max(self.iterations, k)
        self.extreme_ritz_values = _lanczos_extremes(alphas, betas)
        return x

    def condition_estimate(self):
        """κ(M⁻¹S) from the Lanczos tridiagonal of the last PCG run (a lower bound of κ(S))."""
        low, high = self.extreme_ritz_values
        return float(high / low) if low > 0 else float("nan")


def _lanczos_extremes(alphas, betas):
    n = len(alphas)
    if n == 0:
        return (np.nan, np.nan)
    alphas = np.asarray(alphas)
    betas = np.asarray(betas[: n - 1])
    diagonal = 1.0 / alphas
    diagonal[1:] += betas / alphas[:-1]
    off = np.sqrt(betas) / alphas[:-1]
    from scipy.linalg import eigvalsh_tridiagonal

    values = eigvalsh_tridiagonal(diagonal, off)
    return values[0], values[-1]
