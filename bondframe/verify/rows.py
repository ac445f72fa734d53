"""One row of the verification report and one family's report (SPEC 2.2)."""
from __future__ import annotations

import math
import time
from contextlib import contextmanager
from dataclasses import asdict, dataclass, field


@dataclass
class Row:
    """case, quantity, computed, reference, relative error, seconds (+ tolerance and remarks)."""

    case: str
    quantity: str
    computed: float
    reference: float
    seconds: float
    tolerance: float | None = None   #: relative tolerance; None = reported, not checked
    unit: str = ""
    reference_source: str = ""       #: e.g. "closed form P L/(E A)", "Roark table 9.2", "scikit-fem Morley 128×128"
    remark: str = ""
    size: float | None = None        #: discretisation measure (particles, cells, 1/ξ …) for convergence plots

    @property
    def relative_error(self) -> float:
        if self.reference == 0:
            return abs(self.computed)
        return (self.computed - self.reference) / abs(self.reference)

    @property
    def passed(self) -> bool:
        if self.tolerance is None:
            return True
        error = self.relative_error
        return math.isfinite(error) and abs(error) <= self.tolerance

    def as_dict(self):
        out = asdict(self)
        out["relative_error"] = self.relative_error
        out["passed"] = self.passed
        return out


@dataclass
class FamilyReport:
    """What one verification family returns: rows plus the text of its manual page."""

    name: str                       #: short id, e.g. "S2"
    title: str                      #: e.g. "Simply supported Timoshenko beam"
    reference: str                  #: the reference solution and its source
    inputs: dict = field(default_factory=dict)
    rows: list = field(default_factory=list)
    figures: list = field(default_factory=list)   #: paths of PNG files written
    remarks: list = field(default_factory=list)   #: honest notes (coarse grids, known gaps)

    @property
    def passed(self) -> bool:
        return all(row.passed for row in self.rows)

    def as_dict(self):
        return {"name": self.name, "title": self.title, "reference": self.reference,
                "inputs": self.inputs, "passed": self.passed, "figures": [str(f) for f in self.figures],
                "remarks": self.remarks, "rows": [row.as_dict() for row in self.rows]}


@contextmanager
def stopwatch():
    """``with stopwatch() as elapsed: ...; elapsed()`` → seconds since entry (wall clock)."""
    start = time.perf_counter()
    yield lambda: time.perf_counter() - start
