"""The sign of influence of an input on an output, judged against the seed-to-seed scatter.

The rule (one input x, one output y, the runs where only x and the seed change):

1. s, the seed-to-seed scatter: the pooled standard deviation of y over the seeds of each
   point (runs with identical inputs but for the seed), with ν = Σ (n_point − 1) degrees of
   freedom;
2. the least-squares slope b of the mean of y at each value of x against x (each mean weighted
   by its number of runs m_j), with the standard error it has from that scatter alone,
   SE(b) = s / √(Σ m_j (x_j − x̄)²);
3. "↑" when b > 0 and |b| > t SE(b), "↓" when b < 0 and |b| > t SE(b), where t is Student's
   0.975 quantile with ν degrees of freedom (a two-sided 5 % test that the slope is zero); "×"
   otherwise: the change of y over the range of x is not larger than the seeds alone make it.
   "?" when there is no scatter to judge by (one seed, ν = 0) or fewer than two values of x.

With two values of x this is the t-test of the difference of the two means, so a pure-noise
input is marked "×" in 95 % of studies. The rule sees monotonic trends; a change that goes up
and comes back within the range can be "×" — the figures show every point.
"""
from __future__ import annotations

import numpy as np

SYMBOLS = {"up": "↑", "down": "↓", "none": "×", "unknown": "?"}
#: Two-sided level of the test.
LEVEL = 0.05


def seed_scatter(values, cells):
    """(pooled seed-to-seed standard deviation, degrees of freedom) of ``values`` grouped by ``cells``."""
    values, cells = np.asarray(values, float), np.asarray(cells)
    squares, dof = 0.0, 0
    for cell in np.unique(cells):
        group = values[cells == cell]
        if len(group) > 1:
            squares += float(np.sum((group - group.mean()) ** 2))
            dof += len(group) - 1
    return (np.sqrt(squares / dof) if dof else float("nan")), dof


def sign_of_influence(x, y, cells) -> dict:
    """The sign of the influence of ``x`` on ``y`` (one entry per run; ``cells``: a point id per run,
    equal for runs that differ only by their seed). Runs with a NaN ``y`` are left out.

    Returns {"symbol", "slope", "standard_error", "t", "threshold", "dof", "scatter", "change",
    "runs", "reason"}; ``change`` is the fitted change of y over the range of x.
    """
    from scipy import stats

    x, y, cells = np.asarray(x, float), np.asarray(y, float), np.asarray(cells)
    keep = np.isfinite(y) & np.isfinite(x)
    x, y, cells = x[keep], y[keep], cells[keep]
    result = {"symbol": SYMBOLS["unknown"], "slope": float("nan"), "standard_error": float("nan"),
              "t": float("nan"), "threshold": float("nan"), "dof": 0, "scatter": float("nan"),
              "change": float("nan"), "runs": int(len(y)), "reason": ""}
    levels = np.unique(x)
    if len(levels) < 2:
        result["reason"] = "fewer than two values of the input finished"
        return result
    scatter, dof = seed_scatter(y, cells)
    means = np.array([y[x == level].mean() for level in levels])
    counts = np.array([np.count_nonzero(x == level) for level in levels], float)
    centre = np.sum(counts * levels) / counts.sum()
    sxx = float(np.sum(counts * (levels - centre) ** 2))
    slope = float(np.sum(counts * (levels - centre) * means) / sxx)
    result.update(slope=slope, dof=int(dof), scatter=float(scatter), change=slope * float(levels[-1] - levels[0]))
    if dof == 0:
        result["reason"] = "no seed-to-seed scatter to judge by (one seed per point)"
        return result
    standard_error = scatter / np.sqrt(sxx)
    threshold = float(stats.t.ppf(1.0 - LEVEL / 2.0, dof))
    if standard_error == 0.0:   # outputs that do not vary with the seed at all
        t = float("inf") if slope != 0.0 else 0.0
    else:
        t = abs(slope) / standard_error
    result.update(standard_error=float(standard_error), t=float(t), threshold=threshold)
    if t > threshold:
        result["symbol"] = SYMBOLS["up"] if slope > 0 else SYMBOLS["down"]
        result["reason"] = f"|slope| = {t:.3g} standard errors > t = {threshold:.3g}"
    else:
        result["symbol"] = SYMBOLS["none"]
        result["reason"] = f"|slope| = {t:.3g} standard errors ≤ t = {threshold:.3g}: within the seed scatter"
    return result


__all__ = ["sign_of_influence", "seed_scatter", "SYMBOLS", "LEVEL"]
