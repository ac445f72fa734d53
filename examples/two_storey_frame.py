"""A two-storey, two-bay steel frame under dead, live and wind loads, ULS/SLS combinations, envelope.

Member loads (self-weight, floor loads, a point load on a beam, wind on a column) stay on
the members: one bond per member is exact, and the diagrams are exact between the nodes.
The combinations are solved from one factorisation; the envelope gives, at every diagram
point, the extreme bending moment and the combination that governs it.

    python examples/two_storey_frame.py [output.png]
"""
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import bondframe as bf  # noqa: E402
from bondframe.envelopes import envelope  # noqa: E402

BAY, STOREY = 6.0, 3.5                 # m
RADIUS, E, NU, DENSITY = 0.15, 210e9, 0.3, 7850.0   # m, Pa, –, kg/m³
GRAVITY = (0.0, -9.81, 0.0)            # m/s², the frame stands in the XY plane

#: kN/m on the floor and roof beams, dead and live
FLOOR_DEAD, ROOF_DEAD, FLOOR_LIVE, ROOF_LIVE = -25e3, -15e3, -15e3, -5e3
EQUIPMENT = (-40e3, 0.3)               # N on the first floor beam of bay 2 at a/L = 0.3 (live)
WIND_NODES = {3: 20e3, 6: 12e3}        # N along +X at the windward floor and roof nodes
WIND_COLUMN = 3e3                      # N/m along +X on the windward columns

COMBINATIONS = {
    "ULS1 1.35D+1.5L+0.9W": {"dead": 1.35, "live": 1.5, "wind": 0.9},
    "ULS2 1.35D+1.05L+1.5W": {"dead": 1.35, "live": 1.05, "wind": 1.5},
    "ULS3 1.0D+1.5W": {"dead": 1.0, "wind": 1.5},
    "SLS1 D+L+0.6W": {"dead": 1.0, "live": 1.0, "wind": 0.6},
    "SLS2 D+0.7L+W": {"dead": 1.0, "live": 0.7, "wind": 1.0},
}


def build():
    """Nodes on a 3 × 3 grid (0–2 ground, 3–5 first floor, 6–8 roof); one bond per member."""
    x, y = np.meshgrid(np.arange(3) * BAY, np.arange(3) * STOREY)
    nodes = np.column_stack([x.ravel(), y.ravel(), np.zeros(9)])
    columns = [[0, 3], [1, 4], [2, 5], [3, 6], [4, 7], [5, 8]]
    beams = [[3, 4], [4, 5], [6, 7], [7, 8]]
    frame = bf.Frame(nodes, columns + beams, RADIUS, E, NU)
    frame.fix([0, 1, 2], "all")
    floor, roof = [6, 7], [8, 9]                      # bond ids of the beams
    frame.self_weight(DENSITY, GRAVITY, case="dead")
    frame.distributed_load(floor, (0, FLOOR_DEAD, 0), case="dead")
    frame.distributed_load(roof, (0, ROOF_DEAD, 0), case="dead")
    frame.distributed_load(floor, (0, FLOOR_LIVE, 0), case="live")
    frame.distributed_load(roof, (0, ROOF_LIVE, 0), case="live")
    frame.point_load_on_bond(7, EQUIPMENT[1], force=(0, EQUIPMENT[0], 0), case="live")
    for node, force in WIND_NODES.items():
        frame.load(node, force=(force, 0, 0), case="wind")
    frame.distributed_load([0, 3], (WIND_COLUMN, 0, 0), case="wind")
    return frame


def draw(ax, frame, env, scale):
    """Members in grey, the ULS moment envelope (max and min) drawn across each member."""
    gamma = frame.frames()
    for b, (i, j) in enumerate(frame.bonds):
        start, end = frame.nodes[i, :2], frame.nodes[j, :2]
        ax.plot(*np.column_stack([start, end]), color="0.4", linewidth=2)
        along = start + env.s[:, None] * (end - start)
        normal = gamma[b, 1, :2]
        for key, colour in (("maximum", "tab:red"), ("minimum", "tab:blue")):
            curve = along - scale * getattr(env, key)["moment_z"][b][:, None] * normal
            ax.plot(*curve.T, color=colour, linewidth=1)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")


def main(picture="two_storey_frame.png"):
    """Solve, combine, envelope; save the figure. Returns (frame, {name: result}, ULS envelope, path)."""
    frame = build()
    results = frame.combine(COMBINATIONS)
    uls = envelope({k: v for k, v in results.items() if k.startswith("ULS")}, points=41)
    sls = {k: v for k, v in results.items() if k.startswith("SLS")}
    figure, (left, right) = plt.subplots(1, 2, figsize=(13, 5))
    peak = uls.absolute("moment_z").max()
    draw(left, frame, uls, 0.8 / peak)
    left.set_title(f"ULS envelope of M_z (red max, blue min), |M| ≤ {peak / 1e3:.0f} kN·m", fontsize=10)
    sway = {name: r.displacements[6:, 0].max() for name, r in sls.items()}
    governing = max(sway, key=sway.get)
    shape = sls[governing].diagrams(points=21).positions
    magnification = 0.1 * BAY / np.abs(sls[governing].displacements).max()
    for b, (i, j) in enumerate(frame.bonds):
        right.plot(*frame.nodes[[i, j], :2].T, color="0.8", linewidth=1)
        base = frame.nodes[i] + np.linspace(0, 1, 21)[:, None] * (frame.nodes[j] - frame.nodes[i])
        deformed = base + magnification * (shape[b] - base)
        right.plot(deformed[:, 0], deformed[:, 1], color="tab:green")
    right.set_aspect("equal")
    right.set_title(f"{governing}: roof sway {sway[governing] * 1e3:.2f} mm (× {magnification:.0f})", fontsize=10)
    right.set_xlabel("x [m]")
    figure.tight_layout()
    figure.savefig(picture, dpi=120)
    plt.close(figure)
    return frame, results, uls, picture


if __name__ == "__main__":
    frame, results, uls, path = main(*sys.argv[1:2])
    for name, result in results.items():
        print(f"{name:24s} roof sway {result.displacements[6:, 0].max() * 1e3:7.2f} mm, "
              f"base shear {-result.reactions[:3, 0].sum() / 1e3:8.2f} kN, "
              f"base vertical {result.reactions[:3, 1].sum() / 1e3:8.2f} kN")
    magnitude = uls.absolute("moment_z")
    for b in range(frame.n_bonds):
        k = int(np.argmax(magnitude[b]))
        which = "max" if uls.maximum["moment_z"][b, k] >= -uls.minimum["moment_z"][b, k] else "min"
        print(f"bond {b}: |M_z| ≤ {magnitude[b, k] / 1e3:7.2f} kN·m at s = {uls.s[k]:.3f}, "
              f"governed by {uls.governing('moment_z', which)[b, k]}")
    print(f"picture: {path}")
