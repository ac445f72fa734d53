"""Envelopes over load combinations: the extreme value of every result and the combination that gives it.

What a design check reads: for each node, bond and diagram point, max and min over the
combinations of displacements, rotations, reactions, end forces and section forces, and
which combination governs each.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: StaticResult arrays enveloped as they are: (n, 3), (n, 3), (n, 6), (m, 12)
RESULT_QUANTITIES = ("displacements", "rotations", "reactions", "bond_forces")
#: BondDiagrams arrays enveloped point by point: (m, p) or (m, p, 3)
DIAGRAM_QUANTITIES = ("axial", "shear_y", "shear_z", "torsion", "moment_y", "moment_z", "deflection")


@dataclass
class Envelope:
    """max/min over combinations (``names``) of each quantity, with the index of the governing one."""

    names: list            #: the combinations, in the order given
    s: np.ndarray          #: (p,) diagram positions along the bonds (fractions of L)
    bond_ids: np.ndarray   #: bonds of the diagram quantities
    maximum: dict          #: quantity → array of the result's shape
    minimum: dict
    argmax: dict           #: quantity → int array: index into ``names`` of the governing combination
    argmin: dict

    def governing(self, quantity, extreme="max"):
        """Names (array of str, the quantity's shape) of the combination that gives the max or min."""
        if extreme not in ("max", "min"):
            raise ValueError(f"extreme must be 'max' or 'min', got {extreme!r}")
        if quantity not in self.maximum:
            raise ValueError(f"unknown quantity {quantity!r}: use one of {', '.join(self.maximum)}")
        index = (self.argmax if extreme == "max" else self.argmin)[quantity]
        return np.asarray(self.names, dtype=object)[index]

    def absolute(self, quantity):
        """max(|max|, |min|): the design magnitude."""
        return np.maximum(np.abs(self.maximum[quantity]), np.abs(self.minimum[quantity]))


def envelope(results, bond_ids=None, points=21):
    """Envelope of ``{name: StaticResult}`` (e.g. what ``Frame.combine`` returns for several combinations).

    Diagrams (with ``points`` per bond, of ``bond_ids`` or all bonds) are exact between the
    nodes, member loads included, so the max/min of a section force along a bond is found to
    the resolution of the points.
    """
    if not isinstance(results, dict) or not results:
        raise ValueError("envelope needs a non-empty {name: StaticResult} dictionary")
    names = list(results)
    frames = {id(r.frame) for r in results.values()}
    if len(frames) != 1:
        raise ValueError(f"the results of {', '.join(map(repr, names))} come from different frames")
    first = results[names[0]]
    ids = np.arange(first.frame.n_bonds) if bond_ids is None else np.atleast_1d(bond_ids)
    diagrams = [results[name].diagrams(ids, points) for name in names]
    stacks = {q: np.stack([getattr(results[name], q) for name in names]) for q in RESULT_QUANTITIES}
    stacks.update({q: np.stack([getattr(d, q) for d in diagrams]) for q in DIAGRAM_QUANTITIES})
    return Envelope(names=names, s=diagrams[0].s, bond_ids=np.asarray(ids),
                    maximum={q: a.max(axis=0) for q, a in stacks.items()},
                    minimum={q: a.min(axis=0) for q, a in stacks.items()},
                    argmax={q: a.argmax(axis=0) for q, a in stacks.items()},
                    argmin={q: a.argmin(axis=0) for q, a in stacks.items()})
