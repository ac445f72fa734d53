"""Kirchhoff plate reference: scikit-fem Morley element on a rectangle (SPEC 2.1 S5).

The continuum reference of the beam-grid plates. The plate's bending energy is

    U = ½ ∫ [D11 w,xx² + D22 w,yy² + 2 D12 w,xx w,yy + 4 D66 w,xy²] dA

with, for an isotropic plate of rigidity D = E t³/(12(1−ν²)) [N·m],
D11 = D22 = D, D12 = ν D, D66 = (1−ν) D / 2, i.e. D[(1−ν) ε:ε + ν tr ε tr ε]
with ε = ∇∇w. An orthotropic set of rigidities (the effective plate of a beam
lattice, see ``bondframe.plates.lattice_rigidities``) is accepted too.

Meshes are scikit-fem's symmetric square mesh (``MeshTri.init_sqsymmetric``)
refined and stretched to a × b, so the plate centre is a mesh vertex: a central
point load acts on its vertex DOF, whose value is the point deflection.
Clamped edges fix every boundary DOF (w and ∂w/∂n); simply supported edges fix
the vertex deflections only.
"""
from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

EDGE_CONDITIONS = ("clamped", "simply supported")
LOADS = ("point", "uniform")


def plate_rigidity(youngs_modulus, thickness, poisson_ratio):
    """Flexural rigidity D = E t³ / (12 (1 − ν²))  [N·m]."""
    nu = np.asarray(poisson_ratio, float)
    return np.asarray(youngs_modulus, float) * np.asarray(thickness, float) ** 3 / (12.0 * (1.0 - nu**2))


def isotropic_rigidities(rigidity, poisson_ratio):
    """(D11, D22, D12, D66) = (D, D, ν D, (1−ν) D/2) of an isotropic plate [N·m]."""
    return (rigidity, rigidity, poisson_ratio * rigidity, 0.5 * (1.0 - poisson_ratio) * rigidity)


@dataclass
class KirchhoffResult:
    """Centre deflection of one Morley solve."""

    centre_deflection: float    #: w at the plate centre [m] (along the load)
    cells: int                  #: mesh divisions along each side (h = side / cells)
    n_dofs: int
    seconds: float
    mesh: object = None
    solution: np.ndarray = None


def _check_choice(name, value, allowed):
    if value not in allowed:
        raise ValueError(f"{name} must be one of {allowed}, got {value!r}")


def solve_morley_plate(width, height, rigidities, edges, load, magnitude, refinements):
    """Centre deflection of a rectangular Kirchhoff plate, all edges alike (Morley element).

    width, height : a, b [m]; rigidities : (D11, D22, D12, D66) [N·m];
    edges : ``"clamped"`` or ``"simply supported"``; load : ``"point"`` (central force
    ``magnitude`` [N]) or ``"uniform"`` (pressure ``magnitude`` [Pa]);
    refinements : k ≥ 0, giving 2^(k+1) mesh divisions along each side.
    """
    from skfem import Basis, BilinearForm, ElementTriMorley, LinearForm, MeshTri, asm, condense, solve

    _check_choice("edges", edges, EDGE_CONDITIONS)
    _check_choice("load", load, LOADS)
    if not (np.isfinite(width) and np.isfinite(height) and width > 0 and height > 0):
        raise ValueError(f"plate sides must be finite and > 0, got width={width!r}, height={height!r}")
    if int(refinements) != refinements or refinements < 0:
        raise ValueError(f"refinements must be an integer >= 0, got {refinements!r}")
    D11, D22, D12, D66 = (float(v) for v in rigidities)
    if not (D11 > 0 and D22 > 0 and D66 > 0 and D12**2 < D11 * D22):
        raise ValueError(f"rigidities (D11, D22, D12, D66) = {rigidities} are not positive definite")

    start = time.perf_counter()
    mesh = MeshTri.init_sqsymmetric().refined(int(refinements))
    mesh = MeshTri(mesh.p * np.array([[width], [height]]), mesh.t)
    basis = Basis(mesh, ElementTriMorley())

    @BilinearForm
    def bending(u, v, _):
        U, V = u.hess, v.hess
        return (D11 * U[0, 0] * V[0, 0] + D22 * U[1, 1] * V[1, 1]
                + D12 * (U[0, 0] * V[1, 1] + U[1, 1] * V[0, 0]) + 4.0 * D66 * U[0, 1] * V[0, 1])

    K = asm(bending, basis)
    centre = int(np.argmin(np.sum((mesh.p - np.array([[width / 2], [height / 2]])) ** 2, axis=0)))
    centre_dof = basis.nodal_dofs[0, centre]
    if load == "point":
        f = np.zeros(basis.N)
        f[centre_dof] = magnitude
    else:
        f = asm(LinearForm(lambda v, _: magnitude * v), basis)
    boundary = basis.get_dofs()
    fixed = boundary.all() if edges == "clamped" else boundary.all("u")
    w = solve(*condense(K, f, D=fixed))
    return KirchhoffResult(centre_deflection=float(w[centre_dof]), cells=2 ** (int(refinements) + 1),
                           n_dofs=int(basis.N), seconds=time.perf_counter() - start,
                           mesh=mesh, solution=w)


@dataclass
class Extrapolation:
    """Richardson extrapolation of a sequence refined by halving h."""

    value: float           #: extrapolated limit
    rate: float            #: observed order p (error ∝ h^p)
    error_estimate: float  #: |limit − finest value| / |limit|: the finest solve's own error
    spread: float = float("nan")  #: |limit − limit of the previous three| / |limit| (needs four values)


def _extrapolate(w1, w2, w3, ratio):
    d1, d2 = w2 - w1, w3 - w2
    if d1 == 0 or d2 == 0 or d1 * d2 < 0:
        raise ValueError(f"refinements {[w1, w2, w3]} do not converge monotonically")
    rate = float(np.log(d1 / d2) / np.log(ratio))
    return float(w3 + d2 / (ratio**rate - 1.0)), rate


def richardson(values, ratio=2.0):
    """Extrapolate the last three of ``values`` (h, h/r, h/r²).

    p = log_r(Δ₁/Δ₂), w∞ = w₃ + Δ₂/(r^p − 1), with Δ₁ = w₂ − w₁, Δ₂ = w₃ − w₂.
    """
    values = np.asarray(values, float)
    if values.size < 3:
        raise ValueError(f"Richardson extrapolation needs three refinements, got {values.size}")
    limit, rate = _extrapolate(*values[-3:], ratio)
    spread = float("nan")
    if values.size >= 4:
        spread = abs(limit - _extrapolate(*values[-4:-1], ratio)[0]) / abs(limit)
    return Extrapolation(value=limit, rate=rate, error_estimate=abs(limit - values[-1]) / abs(limit),
                         spread=spread)

def navier_centre_deflection(width, height, rigidities, load, magnitude, terms=4001):
    """Centre deflection of a simply supported rectangle by Navier's double sine series [m].

    w = Σ p_mn sin(mπ/2) sin(nπ/2) / (π⁴ [D11 (m/a)⁴ + 2 (D12 + 2 D66)(m/a)²(n/b)² + D22 (n/b)⁴])
    over odd m, n ≤ ``terms``, with p_mn = 16 q/(π² m n) (uniform q) or 4 P/(a b) sin(mπ/2) sin(nπ/2)
    (central P) (Timoshenko & Woinowsky-Krieger §28, §34; orthotropic: §86). ``rigidities`` is
    D [N·m] (isotropic) or (D11, D22, D12, D66). The truncated tail is below 1e-7 relative for
    the default ``terms`` (it falls as 1/terms²).
    """
    _check_choice("load", load, LOADS)
    if np.ndim(rigidities) == 0:
        rigidities = (rigidities, rigidities, 0.0, 0.5 * rigidities)   # D12 + 2 D66 = D
    D11, D22, D12, D66 = (float(v) for v in rigidities)
    odd = np.arange(1, int(terms) + 1, 2, dtype=float)
    m, n = odd[:, None] / width, odd[None, :] / height
    stiffness = np.pi**4 * (D11 * m**4 + 2.0 * (D12 + 2.0 * D66) * m**2 * n**2 + D22 * n**4)
    sign = (-1.0) ** ((odd - 1) / 2)   # sin(mπ/2) for odd m
    if load == "uniform":
        pressure = 16.0 * magnitude / (np.pi**2 * np.outer(odd * sign, odd * sign))
    else:
        pressure = np.full(stiffness.shape, 4.0 * magnitude / (width * height))
    return float(np.sum(pressure / stiffness))
