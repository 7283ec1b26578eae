"""Discretization of percepts into intervals: Fayyad–Irani MDLP, or an expert's file.

Fayyad and Irani (1993), "Multi-interval discretization of continuous-valued attributes for
classification learning": a segment of the sorted values is split at the cut that minimises the
class-information entropy of the two parts, and the split is kept only when its information gain
passes the minimum-description-length test

    Gain(A, T; S) > log2(N - 1) / N + Delta(A, T; S) / N,
    Delta = log2(3^k - 2) - [k Ent(S) - k1 Ent(S1) - k2 Ent(S2)],

where k, k1, k2 count the classes *present* in S, S1, S2. The parts are split again recursively.
This is the project's own implementation (DESIGN.md's learner notes say why): candidate cuts lie
only between distinct values (a cut inside a run of tied values cannot be realised by a
threshold), and every candidate of a segment is scored at once from cumulative class counts over
the distinct values, so one level of the recursion costs O(distinct values x classes).

The expert's discretization is a YAML file with cut points and interval names per percept (see
``data/discretization/expert.yaml``).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any, Final

import numpy as np
import numpy.typing as npt

from ebn_core.io.yaml_files import read_yaml
from ebn_core.worlds.protocol import PERCEPT_NAMES

EXPERT: Final = "expert"
MDLP: Final = "mdlp"


class DiscretizationError(ValueError):
    """A discretization that cannot be computed or a discretization file that is malformed."""


@dataclass(frozen=True)
class PerceptIntervals:
    """The cut points of one percept (ascending) and the names of its ``len(cuts) + 1`` intervals.

    ``overlap`` optionally fixes the soft-edge width of this percept's memberships (in the
    percept's unit), overriding the learner's relative overlap; ``None`` leaves it to the learner.
    """

    percept: str
    cuts: tuple[float, ...]
    names: tuple[str, ...] = ()
    overlap: float | None = None

    def __post_init__(self) -> None:
        if any(b <= a for a, b in zip(self.cuts, self.cuts[1:], strict=False)):
            raise DiscretizationError(
                f"{self.percept}: cut points must be strictly ascending, got {self.cuts}"
            )
        if self.names and len(self.names) != len(self.cuts) + 1:
            raise DiscretizationError(
                f"{self.percept}: {len(self.cuts)} cut points need {len(self.cuts) + 1} interval names, "
                f"got {len(self.names)}"
            )

    @property
    def intervals(self) -> int:
        """The number of intervals (one more than the cuts; 1 means the percept is not split)."""
        return len(self.cuts) + 1

    def bins(self, values: npt.ArrayLike) -> npt.NDArray[np.int64]:
        """The crisp interval index of each value: interval i holds cuts[i-1] < x <= cuts[i]."""
        return np.searchsorted(
            np.asarray(self.cuts, dtype=np.float64), np.asarray(values), side="left"
        ).astype(np.int64)


@dataclass(frozen=True)
class Discretization:
    """The intervals of every percept, in the protocol's percept order; ``method`` says how they came."""

    percepts: tuple[PerceptIntervals, ...]
    method: str = MDLP
    source: str = ""
    details: Mapping[str, Any] = field(default_factory=dict)

    def for_percept(self, percept: str) -> PerceptIntervals:
        """The intervals of one percept (no cut when the percept is not listed)."""
        for intervals in self.percepts:
            if intervals.percept == percept:
                return intervals
        return PerceptIntervals(percept, ())

    def bins(
        self, percepts: npt.NDArray[np.float64], percept_names: Sequence[str] = PERCEPT_NAMES
    ) -> npt.NDArray[np.int64]:
        """Crisp interval indices of a percept matrix (N, P) -> (N, P), columns ``percept_names``."""
        matrix = np.asarray(percepts, dtype=np.float64)
        columns = [self.for_percept(name).bins(matrix[:, index]) for index, name in enumerate(percept_names)]
        return np.stack(columns, axis=1) if columns else np.zeros((len(matrix), 0), dtype=np.int64)


def _xlogx(counts: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    """c log2 c elementwise for counts c >= 0 (0 for c = 0 and c = 1)."""
    return np.asarray(counts * np.log2(np.maximum(counts, 1.0)), dtype=np.float64)


def _entropy_rows(counts: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    """Shannon entropy (bits) of each row of class counts; 0 log 0 = 0, empty rows give 0.

    From n Ent = n log n - sum_c c log c: no division per class, no masks.
    """
    totals = counts.sum(axis=1)
    scaled = _xlogx(totals) - _xlogx(counts).sum(axis=1)
    return np.asarray(
        np.divide(scaled, totals, out=np.zeros_like(totals), where=totals > 0), dtype=np.float64
    )


def best_cut(cumulative: npt.NDArray[np.float64], lo: int, hi: int) -> tuple[int, bool]:
    """The best cut of distinct values lo..hi-1 and whether MDL accepts it.

    ``cumulative[i]`` holds the class counts of distinct values 0..i-1, so a cut before distinct
    value i (lo < i < hi) leaves ``cumulative[i] - cumulative[lo]`` on its left.
    """
    total = cumulative[hi] - cumulative[lo]
    n = float(total.sum())
    left = cumulative[lo + 1 : hi] - cumulative[lo]
    right = total[np.newaxis, :] - left
    n_left = left.sum(axis=1)
    n_right = n - n_left
    # n_left Ent(S1) + n_right Ent(S2), without dividing each row by its size.
    weighted = (_xlogx(n_left) - _xlogx(left).sum(axis=1) + _xlogx(n_right) - _xlogx(right).sum(axis=1)) / n
    # argmin takes the first minimum: ties go to the lowest cut, which keeps the result deterministic.
    best = int(np.argmin(weighted))
    entropy_left = _entropy_rows(left[best : best + 1])
    entropy_right = _entropy_rows(right[best : best + 1])
    entropy = float(_entropy_rows(total[np.newaxis, :])[0])
    gain = entropy - float(weighted[best])
    k = int(np.count_nonzero(total))
    k1 = int(np.count_nonzero(left[best]))
    k2 = int(np.count_nonzero(right[best]))
    delta = math.log2(3.0**k - 2.0) - (
        k * entropy - k1 * float(entropy_left[0]) - k2 * float(entropy_right[0])
    )
    threshold = (math.log2(n - 1.0) + delta) / n
    # A tiny tolerance keeps round-off from accepting a cut whose gain is exactly the threshold.
    return lo + 1 + best, gain > threshold + 1e-12


def mdlp_cuts(values: npt.ArrayLike, labels: npt.ArrayLike, *, max_depth: int = 16) -> tuple[float, ...]:
    """Fayyad–Irani MDLP cut points of one feature for class labels (ascending).

    Each cut is the midpoint between two neighbouring distinct values, so it never falls inside a
    run of tied values. ``max_depth`` bounds the recursion (2^16 intervals is far beyond any use).

    Args:
        values: the feature, shape (N,); NaN rows are ignored.
        labels: a class per row (any hashable labels, e.g. action names), shape (N,).
        max_depth: the deepest recursion level.

    Returns:
        The accepted cut points; empty when no split passes the MDL test.
    """
    x = np.asarray(values, dtype=np.float64)
    y = np.asarray(labels)
    if x.shape != y.shape or x.ndim != 1:
        raise DiscretizationError(f"values and labels must be 1-D of one length, got {x.shape} and {y.shape}")
    keep = ~np.isnan(x)
    x, y = x[keep], y[keep]
    if len(x) < 2:
        return ()
    _classes, codes = np.unique(y, return_inverse=True)
    distinct, value_codes = np.unique(x, return_inverse=True)
    if len(distinct) < 2:
        return ()
    n_classes = int(codes.max()) + 1
    # Class counts per distinct value, flattened bincount: one pass over the rows.
    per_value = np.bincount(value_codes * n_classes + codes, minlength=len(distinct) * n_classes)
    per_value = per_value.reshape(len(distinct), n_classes).astype(np.float64)
    cumulative = np.zeros((len(distinct) + 1, n_classes), dtype=np.float64)
    np.cumsum(per_value, axis=0, out=cumulative[1:])
    cut_positions: list[int] = []
    stack: list[tuple[int, int, int]] = [(0, len(distinct), 0)]
    while stack:
        lo, hi, depth = stack.pop()
        if hi - lo < 2 or depth >= max_depth:
            continue
        segment = cumulative[hi] - cumulative[lo]
        if np.count_nonzero(segment) < 2:
            continue  # a pure segment has no information to gain
        position, accepted = best_cut(cumulative, lo, hi)
        if not accepted:
            continue
        cut_positions.append(position)
        stack.append((lo, position, depth + 1))
        stack.append((position, hi, depth + 1))
    cut_positions.sort()
    return tuple(_cut_between(float(distinct[i - 1]), float(distinct[i])) for i in cut_positions)


def _cut_between(below: float, above: float) -> float:
    """The midpoint of two neighbouring distinct values, kept below ``above``.

    A value equal to a cut belongs to the interval below it (``searchsorted(side="left")``), so a
    cut must satisfy ``below <= cut < above``. For two values one or two floats apart the midpoint
    can round up onto ``above`` (e.g. 350.0 and 350.0000000000001), which would put ``above`` in
    the lower interval and could make two cuts equal; then ``below`` itself is the cut.
    """
    middle = (below + above) / 2.0
    return middle if middle < above else below


def mdlp_discretization(
    percepts: npt.NDArray[np.float64],
    labels: Sequence[str] | npt.NDArray[Any],
    *,
    percept_names: Sequence[str] = PERCEPT_NAMES,
) -> Discretization:
    """Fayyad–Irani MDLP on each percept column (``percept_names`` order) against the step labels."""
    matrix = np.asarray(percepts, dtype=np.float64)
    if matrix.ndim != 2 or matrix.shape[1] != len(percept_names):
        raise DiscretizationError(f"percepts must have shape (N, {len(percept_names)}), got {matrix.shape}")
    label_array = np.asarray(labels)
    return Discretization(
        tuple(
            PerceptIntervals(name, mdlp_cuts(matrix[:, index], label_array))
            for index, name in enumerate(percept_names)
        ),
        method=MDLP,
    )


def expert_path() -> Path:
    """The packaged expert discretization file."""
    return Path(str(resources.files("ebn_core") / "data" / "discretization" / "expert.yaml"))


def load_discretization(path: str | Path, *, percept_names: Sequence[str] = PERCEPT_NAMES) -> Discretization:
    """Read a discretization file (``expert`` names the packaged one).

    Format: ``percepts: {<percept>: {cuts: [...], names: [...], overlap: W}}``; percepts not
    listed are not split. Errors name the file and the field.
    """
    file = expert_path() if str(path) == EXPERT else Path(path)
    if not file.exists():  # most often a misspelled method name: say what would have been valid
        raise DiscretizationError(
            f"{path}: no such discretization file; expected '{MDLP}' (Fayyad-Irani), '{EXPERT}' "
            "or the path of a discretization file"
        )
    document = read_yaml(file, DiscretizationError)
    if not isinstance(document, dict) or not isinstance(document.get("percepts"), dict):
        raise DiscretizationError(f"{file}: needs a mapping 'percepts' of percept name -> cuts and names")
    entries: list[PerceptIntervals] = []
    for percept, entry in document["percepts"].items():
        where = f"{file}: percepts.{percept}"
        if percept not in percept_names:
            raise DiscretizationError(f"{where}: unknown percept; expected one of {', '.join(percept_names)}")
        if not isinstance(entry, dict):
            raise DiscretizationError(f"{where}: needs 'cuts' and 'names'")
        try:
            cuts = tuple(float(value) for value in entry.get("cuts", []))
            names = tuple(str(name) for name in entry.get("names", []))
            overlap = None if entry.get("overlap") is None else float(entry["overlap"])
            entries.append(PerceptIntervals(str(percept), cuts, names, overlap))
        except (TypeError, ValueError) as error:
            raise DiscretizationError(f"{where}: {error}") from error
        if overlap is not None and overlap < 0:
            raise DiscretizationError(f"{where}.overlap: must be >= 0, got {overlap}")
    listed = {entry.percept for entry in entries}
    order = list(percept_names)
    ordered = [entry for name in order for entry in entries if entry.percept == name]
    ordered += [PerceptIntervals(name, ()) for name in order if name not in listed]
    ordered.sort(key=lambda entry: order.index(entry.percept))
    return Discretization(tuple(ordered), method=EXPERT, source=str(file))
