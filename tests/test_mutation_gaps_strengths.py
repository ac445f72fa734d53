"""Bond strengths (SPEC 1): the gaps mutation testing found in ``dynamics.strengths``.

σ = S (1 + ζ N) with one N per bond and every value in [0, 2 S]; "resample" redraws N until
|N| ≤ 1/max ζ, "clip" clips each value into [0, 2 S]. No value here is a stored result: each
check is the formula, the bound, or a binomial count against the normal distribution.
"""
import math

import numpy as np
import pytest
from scipy import stats

from dynamics.strengths import BondStrengths, bond_strengths, truncated_normal_draws

MEANS = (2.0e6, 9.0e6, 3.0e6)       # S_T, S_C, S_S [Pa], all different so that columns cannot swap unseen


def shared_draws(strengths, zetas):
    """N per bond recovered from each column with ζ > 0, (count, columns)."""
    columns = [(values / mean - 1.0) / zeta for values, mean, zeta in zip(strengths, MEANS, zetas) if zeta > 0]
    return np.stack(columns, axis=1)


@pytest.mark.parametrize("name", ["variation_tensile", "variation_compressive", "variation_shear"])
@pytest.mark.parametrize("bad", [-0.1, np.inf, -np.inf, np.nan])
def test_negative_infinite_or_nan_variation_is_rejected_by_name(name, bad):
    with pytest.raises(ValueError, match=name):
        bond_strengths(10, *MEANS, **{name: bad})


@pytest.mark.parametrize("method", ["resample", "clip"])
def test_zero_variation_is_accepted_and_gives_the_means(method):
    s = bond_strengths(10, *MEANS, 0.0, 0.0, 0.0, method=method)
    for values, mean in zip(s, MEANS):
        np.testing.assert_array_equal(values, np.full(10, mean))


def test_default_variation_is_zero_the_deterministic_strengths():
    s = bond_strengths(25, *MEANS)
    for values, mean in zip(s, MEANS):
        np.testing.assert_array_equal(values, np.full(25, mean))


@pytest.mark.parametrize("name, position", [("mean_tensile", 0), ("mean_compressive", 1), ("mean_shear", 2)])
@pytest.mark.parametrize("bad", [0.0, -1.0, np.nan])
def test_non_positive_means_are_rejected_by_name(name, position, bad):
    means = list(MEANS)
    means[position] = bad
    with pytest.raises(ValueError, match=name):
        bond_strengths(10, *means)


def test_unknown_method_is_rejected_by_name():
    with pytest.raises(ValueError, match="'truncate'"):
        bond_strengths(10, *MEANS, 0.3, 0.3, 0.3, method="truncate")


def test_unequal_variations_resample_within_one_over_the_largest():
    zetas = (0.2, 0.5, 0.1)
    s = bond_strengths(20000, *MEANS, *zetas, seed=4)
    for values, mean in zip(s, MEANS):
        assert values.min() >= 0.0 and values.max() <= 2.0 * mean
    draws = shared_draws(s, zetas)
    np.testing.assert_allclose(draws, draws[:, [0]] * np.ones(3), rtol=0, atol=1e-9)   # one N per bond
    n = draws[:, 0]
    limit = 1.0 / max(zetas)                        # = 2: the compressive value may reach 0 and 2 S_C
    assert np.abs(n).max() <= limit * (1 + 1e-12)
    # the draw is N truncated at ±2, not at a smaller bound: P(|N| > 1.9 | |N| ≤ 2) = 3.9 %
    assert np.abs(n).max() > 1.95
    assert stats.kstest(n, stats.truncnorm(-limit, limit).cdf).pvalue > 1e-3


def test_a_zero_variation_does_not_set_the_bound():
    zetas = (0.4, 0.0, 0.0)
    s = bond_strengths(20000, *MEANS, *zetas, seed=5)
    np.testing.assert_array_equal(s.compressive, np.full(20000, MEANS[1]))
    np.testing.assert_array_equal(s.shear, np.full(20000, MEANS[2]))
    n = (s.tensile / MEANS[0] - 1.0) / 0.4
    assert np.abs(n).max() <= 2.5 * (1 + 1e-12) and np.abs(n).max() > 2.3
    assert stats.kstest(n, stats.truncnorm(-2.5, 2.5).cdf).pvalue > 1e-3


def binomial_bound(count, probability, sigmas=5.0):
    return sigmas * math.sqrt(count * probability * (1 - probability))


def test_clip_mode_clips_each_value_into_zero_to_twice_the_mean():
    count, zetas = 20000, (0.8, 0.4, 0.0)
    s = bond_strengths(count, *MEANS, *zetas, seed=6, method="clip")
    np.testing.assert_array_equal(s.shear, np.full(count, MEANS[2]))
    for values, mean, zeta in zip(s[:2], MEANS, zetas):
        assert values.min() == 0.0 and values.max() == 2.0 * mean
        tail = stats.norm.sf(1.0 / zeta)            # P(S(1 + ζN) > 2S) = P(S(1 + ζN) < 0)
        for clipped in (values == 0.0, values == 2.0 * mean):
            assert abs(clipped.sum() - count * tail) < binomial_bound(count, tail)
    # the unclipped values come from one N per bond, and that N is standard normal (not truncated)
    inside = (s.tensile > 0) & (s.tensile < 2 * MEANS[0])
    n_t = (s.tensile[inside] / MEANS[0] - 1) / 0.8
    n_c = (s.compressive[inside] / MEANS[1] - 1) / 0.4
    np.testing.assert_allclose(n_c, n_t, rtol=0, atol=1e-9)
    clipped_t = s.tensile == 0
    assert clipped_t.any() and np.all(s.compressive[clipped_t] < MEANS[1] * 0.5)   # N < −1.25: σ_C < S_C/2


def test_clip_and_resample_agree_on_the_bonds_whose_first_draw_is_inside_the_bound():
    # both methods take one standard normal per bond from the seeded generator; resampling only
    # redraws those outside ±1/ζ, which clipping would clip: everywhere else they are equal
    count, zeta = 4000, 0.8
    resampled = bond_strengths(count, *MEANS, zeta, zeta, zeta, seed=7)
    clipped = bond_strengths(count, *MEANS, zeta, zeta, zeta, seed=7, method="clip")
    for r, c, mean in zip(resampled, clipped, MEANS):
        inside = (c > 0) & (c < 2 * mean)
        assert inside.mean() > 0.7
        np.testing.assert_array_equal(r[inside], c[inside])
        assert not np.array_equal(r[~inside], c[~inside])


def test_infinite_mean_gives_an_unbreakable_criterion_and_leaves_the_others():
    s = bond_strengths(500, 2.0e6, np.inf, 3.0e6, 0.5, 0.5, 0.5, seed=8)
    assert np.all(np.isinf(s.compressive))
    assert np.all(np.isfinite(s.tensile)) and np.all(np.isfinite(s.shear))
    np.testing.assert_allclose((s.tensile / 2.0e6 - 1) / 0.5, (s.shear / 3.0e6 - 1) / 0.5, rtol=0, atol=1e-9)


def test_as_columns_orders_tensile_compressive_shear():
    s = BondStrengths(np.array([1.0, 2.0]), np.array([3.0, 4.0]), np.array([5.0, 6.0]))
    np.testing.assert_array_equal(s.as_columns(), [[1.0, 3.0, 5.0], [2.0, 4.0, 6.0]])


def test_truncated_normal_draws_respect_the_limit_and_keep_the_count():
    rng = np.random.default_rng(9)
    draws = truncated_normal_draws(5000, 0.5, rng)
    assert draws.shape == (5000,) and np.abs(draws).max() <= 0.5 and np.abs(draws).max() > 0.49
    assert stats.kstest(draws, stats.truncnorm(-0.5, 0.5).cdf).pvalue > 1e-3
    unbounded = truncated_normal_draws(5000, np.inf, np.random.default_rng(9))
    np.testing.assert_array_equal(unbounded, np.random.default_rng(9).standard_normal(5000))


def test_the_default_seed_is_zero():
    # scenes that do not pass a seed rely on the documented default for reproducible strengths
    np.testing.assert_array_equal(bond_strengths(50, *MEANS, 0.5, 0.5, 0.5).as_columns(),
                                  bond_strengths(50, *MEANS, 0.5, 0.5, 0.5, seed=0).as_columns())
    assert not np.array_equal(bond_strengths(50, *MEANS, 0.5, 0.5, 0.5).tensile,
                              bond_strengths(50, *MEANS, 0.5, 0.5, 0.5, seed=1).tensile)


@pytest.mark.parametrize("count", [-1, 2.5, [3]])
def test_a_bad_count_is_rejected_by_name(count):
    with pytest.raises(ValueError, match="count"):
        bond_strengths(count, *MEANS)


def test_zero_bonds_give_empty_columns():
    s = bond_strengths(0, *MEANS, 0.5, 0.5, 0.5)
    assert s.as_columns().shape == (0, 3)


def test_an_infinite_mean_stays_unbreakable_in_clip_mode():
    # S = inf with zeta > 0: S (1 + zeta N) would be -inf -> clipped to 0 where N < -1/zeta
    s = bond_strengths(2000, 2.0e6, np.inf, 3.0e6, 0.8, 0.8, 0.8, seed=8, method="clip")
    assert np.all(np.isinf(s.compressive)) and np.all(s.compressive > 0)
    assert s.tensile.min() == 0.0                         # the finite ones are clipped as usual
