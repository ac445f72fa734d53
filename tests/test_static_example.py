"""examples/two_storey_frame.py runs, and its numbers obey statics and the envelope's definition."""
import importlib.util
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("matplotlib")
PATH = Path(__file__).resolve().parents[1] / "examples" / "two_storey_frame.py"


def load_example():
    spec = importlib.util.spec_from_file_location("two_storey_frame", PATH)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_two_storey_frame_example(tmp_path):
    example = load_example()
    frame, results, uls, picture = example.main(str(tmp_path / "frame.png"))
    assert Path(picture).stat().st_size > 10_000
    # statics by hand: base reactions balance the factored loads of each combination
    lengths = frame.lengths
    weight = example.DENSITY * frame.area[0] * 9.81 * lengths.sum()
    dead = weight - 2 * example.BAY * (example.FLOOR_DEAD + example.ROOF_DEAD)
    live = -2 * example.BAY * (example.FLOOR_LIVE + example.ROOF_LIVE) - example.EQUIPMENT[0]
    wind = sum(example.WIND_NODES.values()) + example.WIND_COLUMN * 2 * example.STOREY
    for name, factors in example.COMBINATIONS.items():
        base = results[name].reactions[:3].sum(axis=0)
        vertical = factors.get("dead", 0) * dead + factors.get("live", 0) * live
        assert base[1] == pytest.approx(vertical, rel=1e-12), name
        assert -base[0] == pytest.approx(factors.get("wind", 0) * wind, rel=1e-12), name
    # the envelope is the max/min over the ULS combinations and names the governing one
    uls_names = [n for n in results if n.startswith("ULS")]
    moments = np.stack([results[n].diagrams(points=41).moment_z for n in uls_names])
    assert np.array_equal(uls.maximum["moment_z"], moments.max(axis=0))
    governing = uls.governing("moment_z", "max")
    for b, k in [(6, 40), (7, 0), (2, 40)]:
        assert moments[uls_names.index(governing[b, k]), b, k] == moments[:, b, k].max()
