"""The bond element (SPEC 1): the gap mutation testing found in ``bondframe.element``.

The default shear form factor is f_s = 10/9, for which Φ = 12 E I f_s/(G A L²) becomes
20 r²(1 + ν)/(3 L²) on a circular section (SPEC 1): both stiffness constructors, called
without a shear factor, must give the Timoshenko entries of that Φ.
"""
import numpy as np
import pytest

from bondframe.element import bond_local_stiffness, circular_bond_stiffness

E, NU = 35e9, 0.2
G = E / (2 * (1 + NU))


@pytest.mark.parametrize("radius, length", [(0.5e-3, 2.0e-3), (1.5e-3, 1.0e-3)])   # slender, stubby
def test_default_shear_factor_is_ten_ninths(radius, length):
    area, inertia = np.pi * radius**2, np.pi * radius**4 / 4
    phi = 20 * radius**2 * (1 + NU) / (3 * length**2)
    c = E * inertia / (1 + phi)
    for K in (bond_local_stiffness(length, area, inertia, inertia, 2 * inertia, E, G)[0],
              circular_bond_stiffness(length, radius, E, NU)[0]):
        for i, j, value in ((1, 1, 12 * c / length**3), (2, 2, 12 * c / length**3), (1, 5, 6 * c / length**2),
                            (5, 5, (4 + phi) * c / length), (5, 11, (2 - phi) * c / length),
                            (4, 4, (4 + phi) * c / length), (4, 10, (2 - phi) * c / length)):
            assert K[i, j] == pytest.approx(value, rel=1e-12), (i, j)
    # and it is not the Euler–Bernoulli beam: f_s = 0 gives Φ = 0
    euler = circular_bond_stiffness(length, radius, E, NU, shear_factor=0.0)[0]
    assert euler[1, 1] == pytest.approx(12 * E * inertia / length**3, rel=1e-12)
    assert euler[1, 1] > circular_bond_stiffness(length, radius, E, NU)[0][1, 1] * (1 + 0.5 * phi)


@pytest.mark.parametrize("larger_end", ["alpha", "beta"])
def test_bond_stresses_take_the_larger_end_moment_and_add_shear_and_torsion(larger_end):
    """SPEC 1: σ_T = F_βx/A + r max_i |M_i|/I, σ_C = −(F_βx/A − r max_i |M_i|/I),
    τ = |M_αx| r/(2I) + 4 |V|/(3A), with unequal end moments (a bond carrying shear)."""
    from bondframe.element import bond_stresses
    from bondframe.section import circular_section

    r = 0.01
    area, inertia, _ = circular_section(r)
    f = np.zeros(12)
    f[1], f[2] = 30.0, -40.0                          # shear force V = 50 N at α
    f[3], f[9] = -6.0, 6.0                            # torsion 6 N m
    f[6] = 2e3                                        # F_βx: 2 kN tension
    small, large = np.array([3.0, -4.0]), np.array([-12.0, 5.0])      # |M| = 5 and 13 N m
    f[4:6], f[10:12] = (large, small) if larger_end == "alpha" else (small, large)
    s = bond_stresses(f[None], r)
    bending = r * 13.0 / inertia
    assert s.tensile[0] == pytest.approx(2e3 / area + bending, rel=1e-12)
    assert s.compressive[0] == pytest.approx(-(2e3 / area - bending), rel=1e-12)
    assert s.shear[0] == pytest.approx(6.0 * r / (2 * inertia) + 4 * 50.0 / (3 * area), rel=1e-12)
    # the section may be given instead of derived from r: doubling A and I halves each stress part
    twice = bond_stresses(f[None], r, area=2 * area, second_moment=2 * inertia)
    np.testing.assert_allclose([twice.tensile[0], twice.shear[0]], [s.tensile[0] / 2, s.shear[0] / 2], rtol=1e-12)


def test_bond_stresses_use_a_given_area_or_second_moment_alone():
    """Given only A (or only I), the other comes from the circle; the given one is not dropped."""
    from bondframe.element import bond_stresses
    from bondframe.section import circular_section

    r = 0.01
    area, inertia, _ = circular_section(r)
    f = np.zeros(12)
    f[6], f[5], f[11] = 1e3, -8.0, 8.0                          # tension and uniform bending
    only_area = bond_stresses(f[None], r, area=2 * area)
    assert only_area.tensile[0] == pytest.approx(1e3 / (2 * area) + 8.0 * r / inertia, rel=1e-12)
    only_moment = bond_stresses(f[None], r, second_moment=2 * inertia)
    assert only_moment.tensile[0] == pytest.approx(1e3 / area + 8.0 * r / (2 * inertia), rel=1e-12)


def test_oriented_frames_roll_only_the_bonds_given_a_roll():
    from bondframe.element import bond_frames, oriented_bond_frames

    start = np.zeros((3, 3))
    end = np.array([[1.0, 0.2, 0.1], [0.0, 1.0, 0.5], [0.3, -0.2, 1.0]])
    plain = bond_frames(start, end)
    beta = np.array([0.0, 0.7, -1.1])
    rolled = oriented_bond_frames(start, end, roll=beta)
    np.testing.assert_array_equal(rolled[0], plain[0])
    for k in (1, 2):
        c, s = np.cos(beta[k]), np.sin(beta[k])
        np.testing.assert_allclose(rolled[k, 0], plain[k, 0], rtol=0, atol=1e-15)
        np.testing.assert_allclose(rolled[k, 1], c * plain[k, 1] + s * plain[k, 2], rtol=0, atol=1e-15)
        np.testing.assert_allclose(rolled[k, 2], -s * plain[k, 1] + c * plain[k, 2], rtol=0, atol=1e-15)


def test_oriented_frames_take_a_reference_as_a_list_with_gaps():
    from bondframe.element import bond_frames, oriented_bond_frames

    start = np.zeros((2, 3))
    end = np.array([[1.0, 0.2, 0.1], [0.0, 1.0, 0.5]])
    reference = [[0.0, 0.0, 1.0], [np.nan, np.nan, np.nan]]            # second bond: the default rule
    frames = oriented_bond_frames(start, end, reference=reference)
    np.testing.assert_array_equal(frames[1], bond_frames(start, end)[1])
    x_hat = end[0] / np.linalg.norm(end[0])
    z_hat = np.cross(x_hat, [0.0, 0.0, 1.0])
    z_hat /= np.linalg.norm(z_hat)
    np.testing.assert_allclose(frames[0], [x_hat, np.cross(z_hat, x_hat), z_hat], rtol=0, atol=1e-15)
    assert frames[0, 1] @ [0.0, 0.0, 1.0] > 0                               # ŷ on the reference's side
