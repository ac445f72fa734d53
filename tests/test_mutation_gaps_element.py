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
