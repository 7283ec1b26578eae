"""Intervals of percepts -> fuzzy propositions with soft-edged trapezoidal memberships.

Each interval of a percept becomes a proposition whose membership is 1 inside the interval and
falls linearly to 0 across a soft edge centred on each of its cut points; the neighbour's
membership rises across the same edge, so the memberships of one percept sum to 1 everywhere.
The state l_t of a step (paper eq. 6) is the conjunction of the best-matching proposition of each
percept; :meth:`FuzzyVocabulary.state` gives it as interval indices.

The soft-edge width is relative by default: around a cut it spans ``overlap`` times the narrower
of the two intervals the cut separates (outer intervals are measured to the end of the data), so
one number suits millimetres and degrees alike. A percept whose discretization fixes an absolute
``overlap`` (the expert's file may) uses that, clipped so that edges never cross.
A percept without cut points yields no proposition: it cannot tell situations apart.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Final

import numpy as np
import numpy.typing as npt

from ebn_core.ebn.logic import trapezoid_membership
from ebn_core.ebn.network import Proposition, Trapezoid
from ebn_core.learning.discretize import Discretization, PerceptIntervals
from ebn_core.worlds.protocol import PERCEPT_NAMES

DEFAULT_OVERLAP: Final = 0.2
_MIN_HALF_WIDTH: Final = 1e-6  # a crisp edge still needs a > b - 0 so a value on the cut splits 1/2 : 1/2


class FuzzyError(ValueError):
    """An overlap or interval range that cannot give memberships."""


def format_number(value: float, decimals: int = 1) -> str:
    """A cut point as it appears in proposition names: at most one decimal, no trailing zero."""
    rounded = round(value, decimals)
    if rounded == 0:
        rounded = 0.0  # no "-0"
    text = f"{rounded:.{decimals}f}".rstrip("0").rstrip(".")
    return text


@functools.lru_cache(maxsize=1024)
def _cut_texts(cuts: tuple[float, ...]) -> tuple[str, ...]:
    # One decimal, unless two cuts of the percept would read the same (MDLP can place cuts a few
    # hundredths apart on a derived angle): then as many decimals as tell them apart. Cached: a
    # trivial network names tens of thousands of ranges over the same cuts.
    for decimals in range(1, 7):
        texts = tuple(format_number(cut, decimals) for cut in cuts)
        if len(set(texts)) == len(texts):
            return texts
    return tuple(repr(float(cut)) for cut in cuts)


@dataclass(frozen=True)
class FuzzyPercept:
    """The fuzzy intervals of one percept: its cut points and the soft-edge half-width at each."""

    intervals: PerceptIntervals
    half_widths: tuple[float, ...]

    @property
    def percept(self) -> str:
        """The percept's name."""
        return self.intervals.percept

    @property
    def count(self) -> int:
        """The number of intervals."""
        return self.intervals.intervals

    def range_name(self, first: int, last: int) -> str:
        """The proposition name of the union of intervals ``first..last`` (inclusive)."""
        names = self.intervals.names
        if names:
            return names[first] if first == last else f"{names[first]}..{names[last]}"
        texts = _cut_texts(self.intervals.cuts)
        low = "" if first == 0 else texts[first - 1]
        high = "" if last == self.count - 1 else texts[last]
        return f"{self.percept}:{low}..{high}"

    def range_trapezoid(self, first: int, last: int) -> Trapezoid:
        """The membership of the union of intervals ``first..last``: soft at its two outer cuts."""
        if not 0 <= first <= last < self.count:
            raise FuzzyError(f"{self.percept}: no interval range {first}..{last} of {self.count}")
        cuts, widths = self.intervals.cuts, self.half_widths
        if first == 0:
            a = b = -math.inf
        else:
            a, b = cuts[first - 1] - widths[first - 1], cuts[first - 1] + widths[first - 1]
        if last == self.count - 1:
            c = d = math.inf
        else:
            c, d = cuts[last] - widths[last], cuts[last] + widths[last]
        return Trapezoid(self.percept, a, b, c, d)

    def range_proposition(self, first: int, last: int) -> Proposition:
        """The proposition "percept lies in intervals first..last" (one interval when equal)."""
        cuts = self.intervals.cuts
        low = "-inf" if first == 0 else format_number(cuts[first - 1])
        high = "inf" if last == self.count - 1 else format_number(cuts[last])
        return Proposition(
            self.range_name(first, last),
            self.range_trapezoid(first, last),
            f"{self.percept} in ({low}, {high}]",
        )

    @property
    def propositions(self) -> tuple[Proposition, ...]:
        """One proposition per interval, ascending."""
        return tuple(self.range_proposition(index, index) for index in range(self.count))

    def memberships(self, values: npt.ArrayLike) -> npt.NDArray[np.float64]:
        """Membership of each interval, shape (N, intervals); rows sum to 1."""
        x = np.asarray(values, dtype=np.float64)
        return np.stack(
            [trapezoid_membership(self.range_trapezoid(index, index), x) for index in range(self.count)],
            axis=1,
        )


def half_widths(
    intervals: PerceptIntervals, overlap: float, span: tuple[float, float] | None = None
) -> tuple[float, ...]:
    """The soft-edge half-width at each cut point of a percept.

    Relative (``intervals.overlap`` unset): ``overlap / 2`` times the narrower neighbouring
    interval, outer intervals measured to ``span`` (the data's range; without it, the inner
    neighbour alone). Absolute (``intervals.overlap`` set): half that width. Either way a
    half-width never exceeds half of a neighbouring interval, which keeps b <= c in every
    trapezoid and so the memberships summing to 1.
    """
    if not 0.0 <= overlap <= 1.0:
        raise FuzzyError(f"overlap must lie in [0, 1] (a fraction of the narrower interval), got {overlap}")
    cuts = intervals.cuts
    widths: list[float] = []
    for index, cut in enumerate(cuts):
        gaps: list[float] = []
        if index > 0:
            gaps.append(cut - cuts[index - 1])
        elif span is not None and span[0] < cut:
            gaps.append(cut - span[0])
        if index < len(cuts) - 1:
            gaps.append(cuts[index + 1] - cut)
        elif span is not None and span[1] > cut:
            gaps.append(span[1] - cut)
        # Edges may touch but never cross: at most half of each neighbouring interval.
        limit = min(gaps) / 2.0 if gaps else math.inf
        if intervals.overlap is not None:
            width = intervals.overlap / 2.0
        elif gaps:
            width = overlap * min(gaps) / 2.0
        else:
            width = 0.0
        inner = [cuts[k + 1] - cuts[k] for k in (index - 1, index) if 0 <= k < len(cuts) - 1]
        if inner and min(inner) < 2.0 * _MIN_HALF_WIDTH:
            # two cuts closer than two minimal half-widths (MDLP between two nearly equal values,
            # e.g. a ball resting at the same distance in two demonstrations): a quarter of that
            # interval, so that its edges cannot cross (the minimum would make b > c)
            widths.append(min(inner) / 4.0)
        else:
            widths.append(max(min(width, limit), _MIN_HALF_WIDTH))
    return tuple(widths)


@dataclass(frozen=True)
class FuzzyVocabulary:
    """The fuzzy propositions of every percept that has cut points (protocol order)."""

    percepts: tuple[FuzzyPercept, ...]
    overlap: float = DEFAULT_OVERLAP
    percept_names: tuple[str, ...] = PERCEPT_NAMES  # the columns of the percept matrices it reads

    def for_percept(self, percept: str) -> FuzzyPercept | None:
        """The fuzzy intervals of a percept, or ``None`` when it has no cut."""
        for fuzzy in self.percepts:
            if fuzzy.percept == percept:
                return fuzzy
        return None

    @property
    def propositions(self) -> tuple[Proposition, ...]:
        """All interval propositions, percept by percept."""
        return tuple(proposition for fuzzy in self.percepts for proposition in fuzzy.propositions)

    def state(self, percepts: npt.NDArray[np.float64]) -> npt.NDArray[np.int64]:
        """The state l_t of each row (paper eq. 6): the best-matching interval of each split percept.

        Returns shape (N, len(self.percepts)). Ties (a value exactly on a cut) go to the lower
        interval, the same side as the crisp :meth:`PerceptIntervals.bins`.
        """
        matrix = np.atleast_2d(np.asarray(percepts, dtype=np.float64))
        # The soft edges are centred on the cuts and never cross, so the best-matching interval
        # is the crisp interval of the value (ties on a cut go to the lower one): a binary search
        # instead of evaluating every membership.
        column = {name: index for index, name in enumerate(self.percept_names)}
        columns = [fuzzy.intervals.bins(matrix[:, column[fuzzy.percept]]) for fuzzy in self.percepts]
        if not columns:
            return np.zeros((len(matrix), 0), dtype=np.int64)
        return np.stack(columns, axis=1).astype(np.int64)

    def cut_points(self) -> dict[str, list[float]]:
        """Percept -> its cut points (for reports)."""
        return {fuzzy.percept: list(fuzzy.intervals.cuts) for fuzzy in self.percepts}


def fuzzify(
    discretization: Discretization,
    overlap: float = DEFAULT_OVERLAP,
    spans: Mapping[str, tuple[float, float]] | None = None,
    *,
    percept_names: Sequence[str] = PERCEPT_NAMES,
) -> FuzzyVocabulary:
    """The fuzzy vocabulary of a discretization; percepts without cut points are left out.

    Args:
        discretization: cut points (and names) per percept.
        overlap: the relative soft-edge width in [0, 1] (0: crisp).
        spans: per percept, the (min, max) of the data, to size the outer soft edges.
        percept_names: the columns of the percept matrices the vocabulary reads (a skill's).
    """
    spans = spans or {}
    fuzzies = []
    for intervals in discretization.percepts:
        if not intervals.cuts:
            continue
        fuzzies.append(FuzzyPercept(intervals, half_widths(intervals, overlap, spans.get(intervals.percept))))
    names = [proposition.name for fuzzy in fuzzies for proposition in fuzzy.propositions]
    duplicates = sorted({name for name in names if names.count(name) > 1})
    if duplicates:
        raise FuzzyError(f"interval names must be unique across percepts; repeated: {', '.join(duplicates)}")
    return FuzzyVocabulary(tuple(fuzzies), overlap, tuple(percept_names))
