"""Results of a static solve: nodal displacements, reactions, bond forces, diagrams."""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from . import element as el


class BondDiagrams(NamedTuple):
    """Section forces and deflections along bonds, at ``x`` = s·L from end α (local axes).

    Section forces act on the +x face of the part [0, x] (tension, SPEC sign):
    N = −F_αx, V_y = −F_αy, V_z = −F_αz, T = −M_αx,
    M_y(x) = −M_αy − x F_αz, M_z(x) = −M_αz + x F_αy.
    Deflections integrate θ_z' = M_z/(E I_z), v' = θ_z + f_s V_y/(G A) and
    θ_y' = M_y/(E I_y), w' = −θ_y + f_s V_z/(G A): exact for unloaded spans,
    shear deformation included.
    """

    s: np.ndarray             #: (p,) positions along the bond, 0 = α … 1 = β
    axial: np.ndarray         #: (m, p) N [N]
    shear_y: np.ndarray       #: (m, p) V_y [N]
    shear_z: np.ndarray       #: (m, p) V_z [N]
    torsion: np.ndarray       #: (m, p) T [N·m]
    moment_y: np.ndarray      #: (m, p) M_y [N·m]
    moment_z: np.ndarray      #: (m, p) M_z [N·m]
    deflection: np.ndarray    #: (m, p, 3) local displacement (u, v, w) of the centre line [m]
    positions: np.ndarray     #: (m, p, 3) deformed centre line in global axes [m] (unscaled)


@dataclass
class StaticResult:
    """What ``Frame.solve`` returns (SI units, global axes unless named local)."""

    frame: object
    case: str
    displacements: np.ndarray   #: (n, 3) m
    rotations: np.ndarray       #: (n, 3) rad
    reactions: np.ndarray       #: (n, 6) support forces [N] and moments [N·m] on the structure
    bond_forces: np.ndarray     #: (m, 12) local end forces K_e T_e u_e, SPEC order
    bond_stresses: el.BondStresses  #: tensile, compressive, shear (m,) [Pa]
    residual: float             #: ‖K u − f‖/‖f‖ on the free DOFs
    backward_error: float       #: ‖K u − f‖∞/(‖K‖∞‖u‖∞ + ‖f‖∞): ≈ 1e-16 for a stable solve
    condition_estimate: float   #: of the Jacobi-scaled stiffness matrix
    active_dofs: str            #: which DOFs per node were solved (SPEC 2.3)
    solver: str
    n_equations: int
    iterations: int = 0
    seconds: dict = field(default_factory=dict)

    def utilisation(self, tensile_strength, compressive_strength, shear_strength):
        """max(σ_T/σ_T,allow, σ_C/σ_C,allow, τ/τ_allow) per bond (≥ 1 means failure)."""
        s = self.bond_stresses
        return np.maximum.reduce([s.tensile / np.asarray(tensile_strength, float),
                                  s.compressive / np.asarray(compressive_strength, float),
                                  s.shear / np.asarray(shear_strength, float)])

    def local_end_displacements(self):
        """Local end displacements/rotations T_e u_e (m, 12)."""
        f = self.frame
        u = np.concatenate([self.displacements, self.rotations], axis=1)
        return el.to_local(np.concatenate([u[f.bonds[:, 0]], u[f.bonds[:, 1]]], axis=1), f.frames())

    def diagrams(self, bond_ids=None, points=21):
        """Axial, shear, torsion and bending diagrams and the deflected shape of bonds."""
        f = self.frame
        ids = np.arange(f.n_bonds) if bond_ids is None else np.atleast_1d(bond_ids).astype(int)
        s = np.linspace(0.0, 1.0, points)
        L = f.lengths[ids][:, None]
        x = s[None, :] * L
        F = self.bond_forces[ids]
        d = self.local_end_displacements()[ids]
        E, G, A = f.youngs_modulus[ids, None], f.shear_modulus[ids, None], f.area[ids, None]
        Iy, Iz = f.second_moment_y[ids, None], f.second_moment_z[ids, None]
        fs = f.shear_factor[ids, None]
        ones = np.ones_like(x)
        axial, shear_y, shear_z, torsion = (-F[:, [c]] * ones for c in (0, 1, 2, 3))
        moment_y = -F[:, [4]] - x * F[:, [2]]
        moment_z = -F[:, [5]] + x * F[:, [1]]

        def bending(theta_alpha, alpha_value, integral, shear_strain, sign):
            # value(x) = alpha + sign·(θ_α x + ∫∫ M/EI) + γ x; θ_α from the β end when released
            return alpha_value + sign * (theta_alpha * x + integral) + shear_strain * x

        released = f.releases[ids]
        # x–y plane: θ_z' = M_z/EI_z
        int_z = (-F[:, [5]] * x**2 / 2 + F[:, [1]] * x**3 / 6) / (E * Iz)
        gamma_y = fs * shear_y / (G * A)
        theta_az = d[:, [5]].copy()
        rel = released[:, 5] | released[:, 11]
        theta_az[rel] = ((d[rel, 7:8] - d[rel, 1:2] - int_z[rel, -1:] - gamma_y[rel, -1:] * L[rel]) / L[rel])
        v = bending(theta_az, d[:, [1]], int_z, gamma_y, 1.0)
        # x–z plane: θ_y' = M_y/EI_y, w' = −θ_y + γ
        int_y = (-F[:, [4]] * x**2 / 2 - F[:, [2]] * x**3 / 6) / (E * Iy)
        gamma_z = fs * shear_z / (G * A)
        theta_ay = d[:, [4]].copy()
        rel = released[:, 4] | released[:, 10]
        theta_ay[rel] = -((d[rel, 8:9] - d[rel, 2:3] + int_y[rel, -1:] - gamma_z[rel, -1:] * L[rel]) / L[rel])
        w = bending(theta_ay, d[:, [2]], int_y, gamma_z, -1.0)
        u = d[:, [0]] + axial * x / (E * A)
        deflection = np.stack([u, v, w], axis=2)
        gamma = f.frames()[ids]
        start = f.nodes[f.bonds[ids, 0]]
        axis = gamma[:, 0, :]
        positions = (start[:, None, :] + x[:, :, None] * axis[:, None, :]
                     + np.einsum("mji,mpj->mpi", gamma, deflection))
        return BondDiagrams(s, axial, shear_y, shear_z, torsion, moment_y, moment_z, deflection, positions)

    def summary(self):
        """A few lines for the terminal: what was solved and how well."""
        u = np.linalg.norm(self.displacements, axis=1)
        return (f"case {self.case!r}: {self.active_dofs}; {self.n_equations} equations, solver {self.solver}"
                f"{f', {self.iterations} iterations' if self.iterations else ''}\n"
                f"  max |u| = {u.max() if u.size else 0:.6g} m, residual {self.residual:.2e}, "
                f"backward error {self.backward_error:.1e}, "
                f"condition estimate {self.condition_estimate:.2e}\n"
                f"  seconds: " + ", ".join(f"{k} {v:.3g}" for k, v in self.seconds.items()))
