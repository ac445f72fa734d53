"""Local axes under the user's control (issue 14 §3): reference vectors and roll angles."""
import numpy as np
import pytest

import bondframe as bf
from bondframe.meshio_io import write_result_vtu

E, NU, R = 200e9, 0.3, 0.1
A, I, J = bf.circular_section(R)


def rotation(seed=5):
    q, _ = np.linalg.qr(np.random.default_rng(seed).normal(size=(3, 3)))
    return q * np.sign(np.linalg.det(q))


def knee(turn=np.eye(3), orientation="default"):
    """A beam along X with a one-sided hinge about its local z, on a column along Z; both clamped.

    Unequal I_y, I_z and a local distributed load make every local axis matter. With ``turn`` the
    scene is rotated by that matrix: ``orientation`` = "reference" sets the turned default axes by
    reference vectors (the images of Y for both bonds), "roll" by other reference vectors (Z for the
    beam, X for the column) and the roll angles (−90°, +90°) that bring ŷ back to the image of Y.
    """
    nodes = np.array([[0, 0, 0], [3.0, 0, 0], [3.0, 0, 2.0]]) @ turn.T
    frame = bf.Frame(nodes, [[0, 1], [1, 2]], R, E, NU, second_moment_y=[I, 0.4 * I],
                     second_moment_z=[0.25 * I, 2 * I])
    if orientation == "reference":
        frame.orient([0, 1], reference=turn @ np.array([0.0, 1.0, 0.0]))
    elif orientation == "roll":
        frame.orient([0, 1], reference=np.array([[0.0, 0, 1], [1, 0, 0]]) @ turn.T, roll=[-np.pi / 2, np.pi / 2])
    frame.release(0, "b", "rz")
    frame.fix([0, 2], "all")
    frame.distributed_load(0, (2e3, -10e3, 4e3), (0, -2e3, 1e3), axes="local")
    frame.point_load_on_bond(1, 0.3, force=(1e3, 3e3, 0), moment=(0, 0, 2e2), axes="local")
    frame.load(1, force=turn @ np.array([5e3, 0, -2e3]))
    return frame


@pytest.mark.parametrize("orientation", ["reference", "roll"])
def test_skew_member_with_a_one_sided_release_agrees_with_the_rotated_global_model(orientation):
    turn = rotation()
    plain = knee().solve(dofs="3d")
    skew = knee(turn, orientation).solve()
    assert np.allclose(skew.local_axes, plain.local_axes @ turn.T, rtol=0, atol=1e-14)
    scale = np.abs(plain.displacements).max()
    assert np.abs(skew.displacements - plain.displacements @ turn.T).max() <= 1e-10 * scale
    assert np.abs(skew.bond_forces - plain.bond_forces).max() <= 1e-10 * np.abs(plain.bond_forces).max()
    assert abs(skew.bond_forces[0, 11]) <= 1e-9 * np.abs(plain.bond_forces).max()   # the hinge, about local z
    a, b = skew.diagrams(points=7), plain.diagrams(points=7)
    for name in ("moment_y", "moment_z", "shear_y", "torsion", "deflection"):
        x, y = getattr(a, name), getattr(b, name)
        assert np.abs(x - y).max() <= 1e-10 * np.abs(y).max(), name


def test_without_orientation_the_skew_model_differs():
    """The test above can fail: turned without reference vectors, the default rule picks other axes."""
    turn = rotation()
    plain = knee().solve(dofs="3d")
    unoriented = knee(turn, "default").solve()
    assert np.abs(unoriented.bond_forces - plain.bond_forces).max() > 1e-3 * np.abs(plain.bond_forces).max()


def test_reference_vector_rule_and_roll():
    frame = bf.Frame([[0, 0, 0], [1, 1, 0]], [[0, 1]], R, E, NU)
    frame.orient(0, reference=(0, 0, 5.0))
    gamma = frame.frames()[0]
    x = np.array([1, 1, 0]) / np.sqrt(2)
    assert np.allclose(gamma, [x, [0, 0, 1], np.cross(x, [0, 0, 1])], atol=1e-15)
    frame.orient(0, roll=np.pi / 2)
    turned = frame.frames()[0]
    assert np.allclose(turned, [x, gamma[2], -gamma[1]], atol=1e-15)
    assert np.allclose(turned @ turned.T, np.eye(3), atol=1e-15)


def test_local_axes_are_written_to_vtu(tmp_path):
    meshio = pytest.importorskip("meshio")
    result = knee(rotation(), "reference").solve()
    path = write_result_vtu(result, tmp_path / "knee.vtu")
    mesh = meshio.read(path)
    assert np.allclose(mesh.cell_data["local y axis"][0], result.local_axes[:, 1])
    assert np.allclose(mesh.cell_data["local z axis"][0], result.local_axes[:, 2])
