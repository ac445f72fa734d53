"""Member loads (issue 14 §2): exact equivalent loads, end forces and diagrams of Timoshenko bonds."""
import numpy as np
import pytest

import bondframe as bf
from bondframe.member_loads import LocalLoads, equivalent_nodal_loads
from bondframe.verify import member_loads as s7

E, NU, R = 200e9, 0.3, 0.1
A, I, J = bf.circular_section(R)
G = bf.shear_modulus(E, NU)


def test_verify_family_s7_meets_the_closed_forms():
    report = s7.run(output_dir=__import__("tempfile").mkdtemp(), quick=True)
    assert len(report.rows) == 80 and report.passed
    assert max(abs(row.relative_error) for row in report.rows) <= 1e-9


@pytest.mark.parametrize("phi", [0.0, 0.3, 2.0])
def test_uniform_load_has_the_textbook_equivalent_loads_for_any_shear_parameter(phi):
    L, q = 2.0, np.array([3.0, -5.0, 7.0])
    loads = LocalLoads(np.tile(q, (1, 2, 1)), np.zeros(0, int), np.zeros(0), np.zeros((0, 3)), np.zeros((0, 3)))
    P = equivalent_nodal_loads(loads, [L], [phi], [phi])[0]
    expected = np.array([q[0] * L / 2, q[1] * L / 2, q[2] * L / 2, 0, -q[2] * L**2 / 12, q[1] * L**2 / 12,
                         q[0] * L / 2, q[1] * L / 2, q[2] * L / 2, 0, q[2] * L**2 / 12, -q[1] * L**2 / 12])
    assert np.allclose(P, expected, rtol=1e-14, atol=1e-14 * np.abs(expected).max())


def skew_frame(split=None):
    """A 3D two-bond frame with a skew bond 1 (oriented by a reference vector, one-sided hinge).

    With ``split`` = s, bond 1 is cut at s into two bonds meeting at a new node 3.
    """
    nodes = np.array([[0, 0, 0], [0, 0, 3.0], [2.0, 1.5, 3.5]])
    bonds = [[0, 1], [1, 2]]
    if split is not None:
        nodes = np.vstack([nodes, nodes[1] + split * (nodes[2] - nodes[1])])
        bonds = [[0, 1], [1, 3], [3, 2]]
    frame = bf.Frame(nodes, bonds, R, E, NU)
    skew = [1] if split is None else [1, 2]
    frame.orient(skew, reference=(0.3, -1.0, 0.4))
    frame.release(1, "a", "rz")      # hinge about the member's own local z at its first end
    return frame.fix(0, "all").fix(2, "ux uy uz")


@pytest.mark.parametrize("axes", ["local", "global"])
@pytest.mark.parametrize("s", [0.0, 0.4, 1.0])
def test_point_load_on_a_bond_equals_a_nodal_load_on_the_split_bond(axes, s):
    """Timoshenko bonds are exact for nodal loads: a bond split at the load point is an independent reference."""
    force, moment = np.array([1e3, -4e3, 2.5e3]), np.array([300.0, -200.0, 500.0])
    if s == 0.0:   # at the hinged end a moment on the member is not a moment on the node: forces only
        moment = np.zeros(3)
    whole = skew_frame().point_load_on_bond(1, s, force=force, moment=moment, axes=axes).solve()
    gamma = whole.local_axes[1]
    to_global = (lambda v: gamma.T @ v) if axes == "local" else (lambda v: v)
    if s in (0.0, 1.0):   # at an end: the nodal load on that node of the unsplit frame
        reference = skew_frame().load(1 if s == 0 else 2, force=to_global(force), moment=to_global(moment)).solve()
    else:
        reference = skew_frame(split=s).load(3, force=to_global(force), moment=to_global(moment)).solve()
    u = np.concatenate([whole.displacements, whole.rotations], axis=1)
    u_ref = np.concatenate([reference.displacements, reference.rotations], axis=1)[:3]
    assert np.abs(u - u_ref).max() <= 1e-12 * np.abs(u_ref).max()
    assert np.abs(whole.reactions - reference.reactions[:3]).max() <= 1e-10 * np.abs(reference.reactions).max()
    if 0 < s < 1:   # diagrams of the loaded bond against the two pieces
        d = whole.diagrams([1], points=11)
        left, right = reference.diagrams([1], points=5), reference.diagrams([2], points=7)
        k = 4   # s = 0.4 is point 4 of 11; its value is the left limit, the piece's end
        for name in ("axial", "shear_y", "shear_z", "torsion", "moment_y", "moment_z", "deflection"):
            a, b, c = getattr(d, name)[0], getattr(left, name)[0], getattr(right, name)[0]
            scale = np.abs(a).max()
            assert np.abs(a[:k + 1] - b).max() <= 1e-9 * scale, name
            assert np.abs(a[k + 1:] - c[1:]).max() <= 1e-9 * scale, name


def test_end_forces_balance_the_member_loads_and_diagrams_meet_the_nodes():
    frame = skew_frame()
    frame.distributed_load(1, (0, -8e3, 2e3), (1e3, -2e3, 0), axes="local")
    frame.distributed_load(0, (5e2, 0, 0), axes="global")
    frame.point_load_on_bond(1, 0.25, force=(0, 0, -3e3), moment=(0, 1e2, 0), axes="global")
    result = frame.solve()
    # global equilibrium: reactions balance the applied loads (forces and moments about the origin)
    gamma = result.local_axes
    L = frame.lengths
    q_total = [0.5 * L[1] * gamma[1].T @ (np.array([0, -8e3, 2e3]) + np.array([1e3, -2e3, 0])),
               L[0] * np.array([5e2, 0, 0])]
    x, weights = np.array([0.0, 0.5, 1.0]), np.array([1.0, 4.0, 1.0]) / 6   # Simpson: exact for r × q(x)
    along = frame.nodes[1] + x[:, None] * (frame.nodes[2] - frame.nodes[1])
    q_local = np.outer(1 - x, [0, -8e3, 2e3]) + np.outer(x, [1e3, -2e3, 0])
    q_global = q_local @ gamma[1]
    force = q_total[0] + q_total[1] + np.array([0, 0, -3e3])
    assert np.allclose(result.reactions[:, :3].sum(axis=0), -force, rtol=1e-10, atol=1e-9 * np.abs(force).max())
    point = frame.nodes[1] + 0.25 * (frame.nodes[2] - frame.nodes[1])
    column = frame.nodes[0] + x[:, None] * (frame.nodes[1] - frame.nodes[0])
    moment = (L[1] * (weights[:, None] * np.cross(along, q_global)).sum(axis=0)
              + L[0] * (weights[:, None] * np.cross(column, np.array([5e2, 0, 0]))).sum(axis=0)
              + np.cross(point, [0, 0, -3e3]) + np.array([0, 1e2, 0]))
    reaction_moment = (np.cross(frame.nodes, result.reactions[:, :3]) + result.reactions[:, 3:]).sum(axis=0)
    assert np.allclose(reaction_moment, -moment, rtol=1e-10, atol=1e-10 * np.abs(moment).max())
    # diagrams end at the end forces and at the β node's displacement, member loads included
    d = result.diagrams(points=9)
    F = result.bond_forces
    assert np.allclose(d.moment_z[:, -1], F[:, 11], rtol=1e-10, atol=1e-8 * np.abs(F).max())
    assert np.allclose(d.moment_y[:, -1], F[:, 10], rtol=1e-10, atol=1e-8 * np.abs(F).max())
    assert np.allclose(d.shear_y[:, -1], F[:, 7], rtol=1e-10, atol=1e-8 * np.abs(F).max())
    assert np.allclose(d.axial[:, -1], F[:, 6], rtol=1e-10, atol=1e-8 * np.abs(F).max())
    end = result.local_end_displacements()[:, 6:9]
    assert np.abs(d.deflection[:, -1] - end).max() <= 1e-10 * np.abs(end).max()
    assert abs(F[1, 5]) <= 1e-9 * np.abs(F).max()   # the hinge carries no moment


def test_self_weight_is_rho_a_g_per_length():
    gravity = np.array([0.0, 0.0, -9.81])
    frame = skew_frame().self_weight(7850.0, gravity)
    by_hand = skew_frame().distributed_load([0, 1], 7850.0 * A * gravity)
    a, b = frame.solve(), by_hand.solve()
    assert np.array_equal(a.displacements, b.displacements)
    assert a.reactions[:, 2].sum() == pytest.approx(7850.0 * A * 9.81 * frame.lengths.sum(), rel=1e-12)


def test_member_loads_combine_linearly_and_their_diagrams_too():
    frame = skew_frame()
    frame.distributed_load(1, (0, -1e3, 0), axes="local", case="D")
    frame.point_load_on_bond(1, 0.6, force=(0, 0, -2e3), case="L")
    combined = frame.combine({"D": 1.35, "L": 1.5})
    cases = frame.solve_cases()
    for name in ("moment_y", "moment_z", "shear_z", "deflection"):
        expected = 1.35 * getattr(cases["D"].diagrams(points=11), name) + 1.5 * getattr(cases["L"].diagrams(points=11), name)
        got = getattr(combined.diagrams(points=11), name)
        assert np.abs(got - expected).max() <= 1e-12 * np.abs(expected).max(), name


def test_a_planar_frame_under_distributed_load_is_solved_with_three_dofs():
    frame = bf.Frame([[0, 0, 0], [0, 3, 0], [4, 3, 0]], [[0, 1], [1, 2]], R, E, NU).fix([0, 2], "all")
    frame.distributed_load(1, (0, -10e3, 0))
    assert "planar frame in XY" in frame.solve().active_dofs


@pytest.mark.parametrize("shear_factor", [10 / 9, 0.0])
def test_released_ends_under_member_loads_match_closed_forms(shear_factor):
    """Releases condense the member loads too: one clamped bond with end hinges is a simply
    supported beam, with one hinge a propped cantilever, M_A = −(qL²/8)/(1 + Φ/4)."""
    L, q = 1.0, 10e3
    alpha, beta, phi = s7.flexibilities(L, R, E, NU, shear_factor)

    def beam(ends):
        frame = bf.Frame([[0, 0, 0], [L, 0, 0]], [[0, 1]], R, E, NU, shear_factor).fix([0, 1], "all")
        frame.release(0, ends, "rz").distributed_load(0, (0, -q, 0))
        return frame.solve().diagrams(points=3)

    simple = beam("both")
    assert simple.moment_z[0, 1] == pytest.approx(q * L**2 / 8, rel=1e-12)
    assert -simple.deflection[0, 1, 1] == pytest.approx(5 * q * L**4 / 384 * beta + alpha * q * L**2 / 8, rel=1e-12)
    assert abs(simple.moment_z[0, 0]) < 1e-9 * q * L**2
    propped = beam("b")
    m_a = -(q * L**2 / 8) / (1 + phi / 4)
    assert propped.moment_z[0, 0] == pytest.approx(m_a, rel=1e-12)
    assert propped.shear_y[0, 0] == pytest.approx(-(q * L / 2 - m_a / L), rel=1e-12)
