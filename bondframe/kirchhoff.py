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
Edges are named ``x0`` (x = 0), ``x1`` (x = a), ``y0`` (y = 0) and ``y1`` (y = b), each
``clamped`` (every DOF on it fixed: the vertex w and the mid-side ∂w/∂n), ``simply_supported``
(the vertex w only) or ``free`` (no essential condition; M_n = 0 and the Kirchhoff shear
V_n = 0 are natural conditions of the energy). ``levy_deflection`` is the closed form (Lévy's
single series) for plates simply supported on x0 and x1.
"""
from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

EDGE_CONDITIONS = ("clamped", "simply supported")   #: the uniform (all four edges alike) choices
EDGE_NAMES = ("x0", "x1", "y0", "y1")               #: x = 0, x = a, y = 0, y = b
SUPPORT_KINDS = ("clamped", "simply_supported", "free")
LOADS = ("point", "uniform")


def resolve_edges(edges):
    """Per-edge supports {"x0": kind, "x1": …, "y0": …, "y1": …} from ``edges``.

    ``edges`` is ``"clamped"`` or ``"simply supported"`` (all four edges alike) or a mapping of
    every edge name in ``EDGE_NAMES`` to a kind in ``SUPPORT_KINDS`` (``"simply supported"``
    is accepted for ``"simply_supported"``). An unknown or missing edge name, an unknown kind, or
    four free edges is an error naming it.
    """
    if isinstance(edges, str):
        if edges not in EDGE_CONDITIONS and edges != "simply_supported":
            raise ValueError(f"edges must be one of {EDGE_CONDITIONS} (all four edges alike) or a mapping of "
                             f"each edge {EDGE_NAMES} to one of {SUPPORT_KINDS}, got {edges!r}")
        edges = dict.fromkeys(EDGE_NAMES, edges)
    if not hasattr(edges, "items"):
        raise ValueError(f"edges must be a support name or a mapping of each edge {EDGE_NAMES} to one of "
                         f"{SUPPORT_KINDS}, got {edges!r}")
    resolved = {}
    for name, kind in edges.items():
        if name not in EDGE_NAMES:
            raise ValueError(f"unknown plate edge {name!r}: edges are {EDGE_NAMES} "
                             "(x0: x = 0, x1: x = a, y0: y = 0, y1: y = b)")
        kind = "simply_supported" if kind == "simply supported" else kind
        if kind not in SUPPORT_KINDS:
            raise ValueError(f"unknown support {kind!r} on edge {name!r}: supports are {SUPPORT_KINDS}")
        resolved[name] = kind
    missing = [name for name in EDGE_NAMES if name not in resolved]
    if missing:
        raise ValueError(f"edges gives no support for edge(s) {missing}: name all of {EDGE_NAMES} "
                         "(use 'free' for an unsupported edge)")
    if all(kind == "free" for kind in resolved.values()):
        raise ValueError("all four plate edges are free: the plate is unsupported")
    return {name: resolved[name] for name in EDGE_NAMES}


def describe_edges(edges):
    """Short text of per-edge supports, e.g. ``x0 SS, x1 SS, y0 C, y1 F``."""
    short = {"clamped": "C", "simply_supported": "SS", "free": "F"}
    return ", ".join(f"{name} {short[kind]}" for name, kind in resolve_edges(edges).items())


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
    basis: object = None

    def deflection_at(self, x, y):
        """w at the mesh vertex (x, y) [m]; a point that is not a vertex is an error naming it."""
        distance = np.hypot(self.mesh.p[0] - x, self.mesh.p[1] - y)
        vertex = int(np.argmin(distance))
        if distance[vertex] > 1e-9 * np.ptp(self.mesh.p):
            raise ValueError(f"point ({x}, {y}) is not a vertex of the {self.cells}-division mesh")
        return float(self.solution[self.basis.nodal_dofs[0, vertex]])


def _check_choice(name, value, allowed):
    if value not in allowed:
        raise ValueError(f"{name} must be one of {allowed}, got {value!r}")


def solve_morley_plate(width, height, rigidities, edges, load, magnitude, refinements):
    """Centre deflection of a rectangular Kirchhoff plate (Morley element).

    width, height : a, b [m]; rigidities : (D11, D22, D12, D66) [N·m];
    edges : ``"clamped"`` or ``"simply supported"`` (all four alike), or per edge
    ``{"x0": kind, "x1": kind, "y0": kind, "y1": kind}`` with kinds ``"clamped"``,
    ``"simply_supported"``, ``"free"`` (see ``resolve_edges``); load : ``"point"`` (central force
    ``magnitude`` [N]) or ``"uniform"`` (pressure ``magnitude`` [Pa]);
    refinements : k ≥ 0, giving 2^(k+1) mesh divisions along each side.
    """
    from skfem import Basis, BilinearForm, ElementTriMorley, LinearForm, MeshTri, asm, condense, solve

    supports = resolve_edges(edges)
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
    lines = {"x0": (0, 0.0), "x1": (0, width), "y0": (1, 0.0), "y1": (1, height)}
    fixed = []
    for name, kind in supports.items():
        if kind == "free":
            continue
        axis, value = lines[name]
        dofs = basis.get_dofs(mesh.facets_satisfying(
            lambda x, axis=axis, value=value: np.abs(x[axis] - value) <= 1e-12 * max(width, height)))
        fixed.append(dofs.all() if kind == "clamped" else dofs.all("u"))
    w = solve(*condense(K, f, D=np.unique(np.concatenate(fixed))))
    return KirchhoffResult(centre_deflection=float(w[centre_dof]), cells=2 ** (int(refinements) + 1),
                           n_dofs=int(basis.N), seconds=time.perf_counter() - start,
                           mesh=mesh, solution=w, basis=basis)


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


def _levy_basis(t, T):
    """Homogeneous solutions of F'''' − 2F'' + F = 0 in t = α y, bounded on [0, T]: (…, 4 basis, 4 derivatives).

    e^{−t}, t e^{−t}, e^{−(T−t)}, (T−t) e^{−(T−t)} and their first three t-derivatives.
    """
    t = np.asarray(t, float)
    s = T - t
    a, b = np.exp(-t), np.exp(-s)
    return np.stack([
        np.stack([a, -a, a, -a], axis=-1),
        np.stack([t * a, (1 - t) * a, (t - 2) * a, (3 - t) * a], axis=-1),
        np.stack([b, b, b, b], axis=-1),
        np.stack([s * b, -(1 - s) * b, (s - 2) * b, -(3 - s) * b], axis=-1),
    ], axis=-2)


def _levy_conditions(kind, derivatives, nu):
    """The two edge conditions of ``kind`` applied to F, F', F'', F''' (…, 4) → (…, 2)."""
    F, F1, F2, F3 = np.moveaxis(derivatives, -1, 0)
    if kind == "simply_supported":       # w = 0, M = 0 (w,xx = 0 along the edge)
        return np.stack([F, F2], axis=-1)
    if kind == "clamped":                # w = 0, ∂w/∂n = 0
        return np.stack([F, F1], axis=-1)
    # free: M_y ∝ w,yy + ν w,xx = 0, V_y ∝ w,yyy + (2 − ν) w,xxy = 0, with ∂²/∂x² → −α²
    return np.stack([F2 - nu * F, F3 - (2.0 - nu) * F1], axis=-1)


def levy_deflection(width, height, rigidity, poisson_ratio, edges, load, magnitude, x, y, terms=20001):
    """Deflection w(x, y) [m] of an isotropic rectangle simply supported on x0 and x1 (Lévy's series).

    w = Σ_m f_m(y) sin(α_m x), α_m = m π/a over odd m ≤ ``terms``; f_m solves
    D (f'''' − 2α² f'' + α⁴ f) = p_m(y) with the conditions of y0 and y1 (each ``clamped``,
    ``simply_supported`` or ``free``; Timoshenko & Woinowsky-Krieger §29 – §47). Uniform q:
    p_m = 4 q/(m π), one span in y. Central P: p_m = (2P/a) sin(α a/2) δ(y − b/2), two spans
    joined with f, f', f'' continuous and a jump of f''' of p_m/D. Each f_m is written in the
    bounded solutions e^{−αy}, y e^{−αy}, e^{−α(b−y)}, (b−y) e^{−α(b−y)}, so every term is well
    conditioned. Truncation: terms fall as m⁻⁵ (uniform) or m⁻³ (point; error ~ 1/terms²).
    """
    _check_choice("load", load, LOADS)
    supports = resolve_edges(edges)
    if supports["x0"] != "simply_supported" or supports["x1"] != "simply_supported":
        raise ValueError(f"the Lévy series needs x0 and x1 simply supported, got x0 {supports['x0']!r}, "
                         f"x1 {supports['x1']!r}")
    if not (0 <= x <= width and 0 <= y <= height):
        raise ValueError(f"point ({x}, {y}) is outside the {width} × {height} plate")
    a, b, D, nu = float(width), float(height), float(rigidity), float(poisson_ratio)
    m = np.arange(1, int(terms) + 1, 2, dtype=float)
    alpha = m * np.pi / a
    T = alpha * b
    bottom = _levy_conditions(supports["y0"], _levy_basis(np.zeros_like(T), T), nu)   # (M, 4 basis, 2)
    top = _levy_conditions(supports["y1"], _levy_basis(T, T), nu)
    bottom, top = np.swapaxes(bottom, 1, 2), np.swapaxes(top, 1, 2)                   # (M, 2 rows, 4)
    at = _levy_basis(alpha * y, T)[:, :, 0]                                             # (M, 4) values at y
    if load == "uniform":
        particular = 4.0 * magnitude / (m * np.pi * D * alpha**4)
        shift = {"free": -nu}.get(supports["y0"], 1.0), {"free": -nu}.get(supports["y1"], 1.0)
        rhs = np.zeros((m.size, 4))
        rhs[:, 0], rhs[:, 2] = -shift[0] * particular, -shift[1] * particular
        coefficients = np.linalg.solve(np.concatenate([bottom, top], axis=1), rhs[..., None])[..., 0]
        f = particular + np.einsum("mk,mk->m", coefficients, at)
    else:
        # two spans of length b/2, each in its own bounded basis (local t from the span's start)
        jump = 2.0 * magnitude * np.sin(alpha * a / 2) / (a * D * alpha**3)
        half = T / 2
        zero = np.zeros_like(half)
        bottom = np.swapaxes(_levy_conditions(supports["y0"], _levy_basis(zero, half), nu), 1, 2)
        top = np.swapaxes(_levy_conditions(supports["y1"], _levy_basis(half, half), nu), 1, 2)
        end_of_first = np.swapaxes(_levy_basis(half, half), 1, 2)      # (M, 4 orders, 4 basis)
        start_of_second = np.swapaxes(_levy_basis(zero, half), 1, 2)
        system = np.zeros((m.size, 8, 8))
        system[:, 0:2, 0:4] = bottom
        system[:, 2:4, 4:8] = top
        system[:, 4:8, 0:4] = -end_of_first
        system[:, 4:8, 4:8] = start_of_second
        rhs = np.zeros((m.size, 8))
        rhs[:, 7] = jump
        coefficients = np.linalg.solve(system, rhs[..., None])[..., 0]
        if y <= b / 2:
            part, at = coefficients[:, :4], _levy_basis(alpha * y, half)[:, :, 0]
        else:
            part, at = coefficients[:, 4:], _levy_basis(alpha * (y - b / 2), half)[:, :, 0]
        f = np.einsum("mk,mk->m", part, at)
    return float(np.sum(f * np.sin(alpha * x)))
