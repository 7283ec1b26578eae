"""Paired comparisons of two behaviours on the same test episodes (McNemar), and the claims and
tables built from them."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Final

from ebn_core.analysis.statistics import mcnemar_exact, mcnemar_mid_p
from ebn_core.report.results import ExperimentResults
from ebn_core.report.tables import markdown_table

SIGNIFICANCE: Final = 0.05


@dataclass(frozen=True)
class Comparison:
    """A paired comparison of two behaviours on the same test episodes (McNemar)."""

    a: str
    b: str
    only_a: int  # episodes that a solved and b did not
    only_b: int
    pairs: int
    p_exact: float
    p_mid: float

    @property
    def a_better(self) -> bool:
        """True when a solved significantly more of the paired episodes than b (mid-p < 0.05)."""
        return self.only_a > self.only_b and self.p_mid < SIGNIFICANCE

    @property
    def b_better(self) -> bool:
        """True when b solved significantly more of the paired episodes than a (mid-p < 0.05)."""
        return self.only_b > self.only_a and self.p_mid < SIGNIFICANCE

    def verdict(self) -> str:
        """``a better``, ``b better`` or ``no significant difference`` (mid-p at 5 %)."""
        if self.a_better:
            return "a better"
        return "b better" if self.b_better else "no significant difference"

    def text(self) -> str:
        """``12 vs 3 of 100, p = 0.020 (mid-p = 0.012)``."""
        return (
            f"{self.only_a} vs {self.only_b} of {self.pairs}, p {_p(self.p_exact)} (mid-p {_p(self.p_mid)})"
        )


def _p(value: float) -> str:
    return "< 0.001" if value < 0.001 else f"= {value:.3f}"


def compare(
    results: ExperimentResults, a: tuple[str, int | None], b: tuple[str, int | None], condition: str = ""
) -> Comparison | None:
    """McNemar on the episodes both behaviours ran: same training seed, condition and situation.

    A size of None takes the variant's largest training size.
    """

    def outcomes(variant: str, size: int | None) -> dict[tuple[str, str], bool]:
        chosen = size if size is not None else max(results.sizes(variant), default=0)
        return {
            (row["training_seed"], row["situation"]): row["success"] == "1"
            for row in results.rows
            if row["variant"] == variant
            and int(row["training_size"]) == chosen
            and row["condition"] == condition
        }

    first, second = outcomes(*a), outcomes(*b)
    keys = first.keys() & second.keys()
    if not keys:
        return None
    only_a = sum(first[key] and not second[key] for key in keys)
    only_b = sum(second[key] and not first[key] for key in keys)
    return Comparison(
        a[0], b[0], only_a, only_b, len(keys), mcnemar_exact(only_a, only_b), mcnemar_mid_p(only_a, only_b)
    )


def claim_over(
    results: ExperimentResults,
    a: str,
    b: str,
    keys: Sequence[tuple[int | None, int | None, str]],
) -> tuple[str, str]:
    """Whether a's rate is at least b's at every point, and where McNemar finds a difference."""
    at_least = True
    significant_a: list[str] = []
    significant_b: list[str] = []
    for size_a, size_b, condition in keys:
        point_a, point_b = results.point(a, size_a, condition), results.point(b, size_b, condition)
        if point_a is None or point_b is None:
            continue
        at_least &= point_a.rate >= point_b.rate
        comparison = compare(results, (a, size_a), (b, size_b), condition)
        where = condition or str(size_a)
        if comparison is not None and comparison.a_better:
            significant_a.append(where)
        if comparison is not None and comparison.b_better:
            significant_b.append(where)
    detail = []
    if significant_a:
        detail.append(f"significantly better at {', '.join(significant_a)}")
    if significant_b:
        detail.append(f"significantly worse at {', '.join(significant_b)}")
    return ("yes" if at_least else "**no**"), ("; ".join(detail) or "no significant difference anywhere")


def comparisons_over_sizes(results: ExperimentResults, pairs: Sequence[tuple[str, str]]) -> list[str]:
    """A table of McNemar's verdict for each pair of variants at each training size both ran."""
    rows = []
    for a, b in pairs:
        for size in results.sizes(a):
            if size not in results.sizes(b):
                continue
            comparison = compare(results, (a, size), (b, size))
            if comparison is None:
                continue
            verdict = comparison.verdict()
            rows.append([results.label(a), results.label(b), str(size), comparison.text(), verdict])
    if not rows:
        return []
    return [
        "Paired comparisons (McNemar on the same test situations and training seeds: episodes only a solved "
        "vs only b solved; exact two-sided p and mid-p; 'better' means mid-p < 0.05):",
        "",
        *markdown_table(["a", "b", "demos", "only a vs only b", "verdict"], rows),
    ]
