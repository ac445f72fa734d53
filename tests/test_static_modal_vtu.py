"""Modal results written to VTU (issue 14 §5): shapes and frequencies read back unchanged."""
import numpy as np
import pytest

import bondframe as bf
from bondframe.modal import modal_analysis, sphere_mass_and_inertia

meshio = pytest.importorskip("meshio")
from bondframe.meshio_io import write_modes_vtu  # noqa: E402


def test_mode_shapes_and_frequencies_round_trip(tmp_path):
    nodes = np.linspace(0, 2.0, 9)[:, None] * np.array([1.0, 0, 0])
    frame = bf.Frame(nodes, np.column_stack([np.arange(8), np.arange(1, 9)]), 0.02, 200e9, 0.3).fix(0, "all")
    mass, inertia = sphere_mass_and_inertia(np.full(9, 0.05), 7850.0)
    modes = modal_analysis(frame, mass, inertia, n_modes=4)
    path = write_modes_vtu(frame, modes, tmp_path / "modes.vtu")
    mesh = meshio.read(path)
    for k in range(4):
        name = next(n for n in mesh.point_data if n.startswith(f"mode {k} translation"))
        assert f"{modes.frequencies[k]:.6g} Hz" in name
        assert np.allclose(mesh.point_data[name], modes.mode_shapes[k, :, :3], rtol=1e-12, atol=0)
        rotation = next(n for n in mesh.point_data if n.startswith(f"mode {k} rotation"))
        assert np.allclose(mesh.point_data[rotation], modes.mode_shapes[k, :, 3:], rtol=1e-12, atol=0)
    with pytest.raises(ValueError, match="do not belong to a frame of 3 nodes"):
        write_modes_vtu(bf.Frame(nodes[:3], [[0, 1], [1, 2]], 0.02, 200e9, 0.3), modes, tmp_path / "x.vtu")
