"""Modal analysis (closed-form chain frequencies, explicit stability limit) and meshio round trips."""
import numpy as np
import pytest

import bondframe as bf
from bondframe.meshio_io import frame_from_mesh, mesh_edges, write_result_vtu
from bondframe.modal import critical_time_step, modal_analysis, sphere_mass_and_inertia

E, NU, R = 200e9, 0.3, 0.01


def axial_chain(n_masses, spacing=0.1):
    """Fixed–free chain of n equal masses along X, only ux free."""
    nodes = np.arange(n_masses + 1)[:, None] * np.array([spacing, 0, 0])
    bonds = np.column_stack([np.arange(n_masses), np.arange(1, n_masses + 1)])
    frame = bf.Frame(nodes, bonds, R, E, NU).fix(0, "all")
    frame.fix(np.arange(1, n_masses + 1), "uy uz rx ry rz")
    return frame


def test_chain_frequencies_match_closed_form():
    n, mass = 8, 2.0
    frame = axial_chain(n)
    k = E * np.pi * R**2 / 0.1
    modes = modal_analysis(frame, mass, 1.0, n_modes=n)
    j = np.arange(1, n + 1)
    exact = 2 * np.sqrt(k / mass) * np.sin((2 * j - 1) * np.pi / (2 * (2 * n + 1)))
    assert np.allclose(modes.angular_frequencies, exact, rtol=1e-10)
    assert modes.highest_angular_frequency == pytest.approx(exact[-1], rel=1e-10)
    # M-orthonormal mode shapes
    shapes = modes.mode_shapes[:, :, 0]
    assert np.allclose(mass * shapes @ shapes.T, np.eye(n), atol=1e-10)


def test_critical_time_step_is_the_central_difference_stability_limit():
    """Central difference on the free network: bounded just below 2/ω_max, blows up just above."""
    rng = np.random.default_rng(3)
    nodes = rng.uniform(0, 0.05, size=(6, 3))
    bonds = np.array([[0, 1], [1, 2], [2, 3], [3, 4], [4, 5], [0, 2], [1, 4]])
    frame = bf.Frame(nodes, bonds, 0.003, 35e9, 0.2)
    mass, inertia = sphere_mass_and_inertia(np.full(6, 0.004), 2700.0)
    dt_crit = critical_time_step(frame, mass, inertia)
    K = frame.stiffness_matrix()[0].toarray()
    m = np.repeat(np.column_stack([mass] * 3 + [inertia] * 3), 1, 0).ravel()
    growth = {}
    for factor in (0.98, 1.02):
        dt = factor * dt_crit
        u = rng.normal(size=K.shape[0]) * 1e-9
        v = np.zeros_like(u)
        start = np.abs(u).max()
        for _ in range(3000):
            v += dt * (-(K @ u) / m)
            u += dt * v
            growth[factor] = np.abs(u).max() / start
            if growth[factor] > 1e8:
                break
    assert growth[0.98] < 1e3
    assert growth[1.02] > 1e6


def test_mesh_edges_of_a_hexahedron_and_a_triangle():
    import meshio

    points = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1],
                       [2, 0, 0]], float)
    mesh = meshio.Mesh(points, [("hexahedron", [[0, 1, 2, 3, 4, 5, 6, 7]]), ("triangle", [[1, 8, 2]])])
    edges = mesh_edges(mesh)
    assert len(edges) == 12 + 2  # triangle shares edge 1–2 with the cube
    with pytest.raises(ValueError, match="cell type 'polygon'"):
        mesh_edges(meshio.Mesh(points, [("polygon", [[0, 1, 2, 3, 4]])]))


def test_frame_from_mesh_solves_and_writes_vtu(tmp_path):
    import meshio

    # a two-bay truss-like plane frame as a triangle mesh, written and read back as a file
    points = np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0], [0.5, 0.8, 0], [1.5, 0.8, 0]], float)
    triangles = np.array([[0, 1, 3], [1, 4, 3], [1, 2, 4]])
    source = tmp_path / "truss.vtu"
    meshio.write(source, meshio.Mesh(points, [("triangle", triangles)]))
    frame = frame_from_mesh(source, 0.01, E, NU)
    assert frame.n_bonds == 7
    frame.fix(0).fix(2, "uy uz").load(3, force=(0, -1e3, 0)).load(4, force=(0, -1e3, 0))
    result = frame.solve()
    assert np.allclose(result.reactions[:, :3].sum(0), [0, 2e3, 0], atol=1e-8)
    out = write_result_vtu(result, tmp_path / "result.vtu")
    back = meshio.read(out)
    assert np.allclose(back.point_data["displacement [m]"], result.displacements)
    assert np.allclose(back.cell_data["tensile stress [Pa]"][0], result.bond_stresses.tensile)


def test_the_lanczos_estimate_of_the_highest_frequency_does_not_depend_on_earlier_solves(monkeypatch):
    """Above DENSE_LIMIT equations ω_max comes from ARPACK: the same network gives the same bits
    again after other eigenvalue solves in the process (each would otherwise advance ARPACK's own
    random start), so an automatic time step is reproducible run after run."""
    from bondframe.modal import DENSE_LIMIT, highest_angular_frequency

    rng = np.random.default_rng(5)
    count = DENSE_LIMIT // 6 + 60
    nodes = np.cumsum(rng.uniform(0.008, 0.012, size=(count, 3)) * [1, 0.1, 0.1], axis=0)
    bonds = np.column_stack([np.arange(count - 1), np.arange(1, count)])
    bonds = np.vstack([bonds, np.column_stack([np.arange(count - 2), np.arange(2, count)])])
    frame = bf.Frame(nodes, bonds, 0.003, 35e9, 0.2)
    mass, inertia = sphere_mass_and_inertia(np.full(count, 0.004), 2700.0)
    assert 6 * count > DENSE_LIMIT
    first = highest_angular_frequency(frame, mass, inertia, tolerance=1e-6)
    for scale in (1.5, 2.0):                          # other solves in between
        highest_angular_frequency(frame, scale * mass, inertia, tolerance=1e-6)
    assert highest_angular_frequency(frame, mass, inertia, tolerance=1e-6) == first
    monkeypatch.setattr("bondframe.modal.DENSE_LIMIT", 6 * count)      # the same network by LAPACK
    assert first == pytest.approx(highest_angular_frequency(frame, mass, inertia), rel=1e-5)
