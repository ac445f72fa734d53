"""Solving a verification scene while noting the solver's conditioning warning (SPEC 2).

A ``ConditioningWarning`` says the condition estimate κ threatens the digits asked for
(κ·ε > rtol). Verification rows record it instead of letting it escape, and check a
result against max(tolerance, κ·ε) — what a backward-stable solve can promise.
"""
from __future__ import annotations

import warnings

import numpy as np

from ..model import ConditioningWarning


def attainable_tolerance(tolerance, condition_estimate):
    """max(tolerance, κ·ε): the relative accuracy a backward-stable solve can promise at condition κ."""
    return max(tolerance, condition_estimate * np.finfo(float).eps)


def solve_cases_noting_conditioning(frame, **options):
    """``frame.solve_cases(**options)`` → (results, text of any ConditioningWarning, '' if none)."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", ConditioningWarning)
        results = frame.solve_cases(**options)
    text = "; ".join(str(w.message) for w in caught if issubclass(w.category, ConditioningWarning))
    return results, text
