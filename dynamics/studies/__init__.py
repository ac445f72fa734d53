"""Studies: many independent laboratory runs as data (parametric sweeps, calibration).

- ``runs``: a run is (test, scene parameters, run options) → a folder named by a hash of
  exactly those inputs; finished runs are reused, partial ones resumed, nothing mixed.
- ``executors``: run a list of runs serially or on a Dask cluster, streaming results back.
- ``sweep``: one-at-a-time and factorial designs, the results table.
- ``influence``: the sign-of-influence matrix (↑ ↓ ×) and its rule.
- ``calibration``: E_b and S_T fits, inversion for a target concrete, secant iterations.
- ``plots``: figures (presentation only); ``cli``: ``bondframe sweep`` and ``bondframe calibrate``.
"""
