"""The report's tables: one markdown table builder, the columns of a table of result points, and
the formatting of rates and numbers."""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from typing import Any

from ebn_core.experiments.points import ResultPoint


def markdown_table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> list[str]:
    """A markdown table's lines (and a blank line after it)."""
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    lines.extend("| " + " | ".join(row) + " |" for row in rows)
    return [*lines, ""]


@dataclass(frozen=True)
class PointRow:
    """One row of a table of result points: the point, and what it is compared with (if anything)."""

    point: ResultPoint
    versus: tuple[str, ...] = ()  # comparison texts, in the order of the table's versus columns


@dataclass(frozen=True)
class Column:
    """One column of a table of result points: its header and how a row fills its cell."""

    header: str
    cell: Callable[[PointRow], str]


def point_table(rows: Iterable[ResultPoint | PointRow], columns: Sequence[Column]) -> list[str]:
    """A markdown table with one row per point: every per-behaviour table of the report."""
    filled = []
    for row in rows:
        row_ = row if isinstance(row, PointRow) else PointRow(row)
        filled.append([column.cell(row_) for column in columns])
    return markdown_table([column.header for column in columns], filled)


def rate_text(point: ResultPoint | None, *, interval: bool = True) -> str:
    """``97.0 % [95.1–98.2] (96–98)``: pooled rate, Wilson interval, per-seed range."""
    if point is None:
        return "–"
    text = f"{100 * point.rate:.1f} %"
    if interval:
        text += f" [{100 * point.wilson_low:.1f}–{100 * point.wilson_high:.1f}]"
        if len(point.seeds) > 1:
            text += f" ({100 * point.rate_min:.0f}–{100 * point.rate_max:.0f})"
    return text


def failure_text(point: ResultPoint) -> str:
    """``collision 3, timeout stuck 12`` (the non-zero failure classes of a point)."""
    parts = [f"{name} {count}" for name, count in point.failures.items() if count]
    return ", ".join(parts) or "none"


def number(value: Any, digits: int = 0) -> str:
    """A number with ``digits`` decimals; ``–`` for none or a non-finite value."""
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "–"
    return f"{value:.{digits}f}"


def paper_percent(value: float) -> str:
    """A rate of the paper, as it printed them: ``85 %``."""
    return f"{100 * value:.0f} %"


def versus(header: str, index: int = 0) -> Column:
    """The column of a row's ``index``-th comparison (``–`` where the row has none)."""
    return Column(header, lambda row: row.versus[index] if index < len(row.versus) else "–")


def _of_point(header: str, cell: Callable[[ResultPoint], str]) -> Column:
    return Column(header, lambda row: cell(row.point))


EXPERIMENT = _of_point("experiment", lambda p: p.experiment)
BEHAVIOUR = _of_point("behaviour", lambda p: p.label)
DEMONSTRATIONS = _of_point("demos", lambda p: str(p.training_size) if p.training_size else "–")
SUCCESS = _of_point("success", rate_text)
STEPS = _of_point("steps (successes)", lambda p: number(p.mean_steps_success, 1))
MODULES = _of_point("modules", lambda p: number(p.modules, 1))
PROPOSITIONS = _of_point("propositions", lambda p: number(p.propositions, 0))
LINKS = _of_point("links", lambda p: number(p.links, 0))
LEARN_SECONDS = _of_point("learn s", lambda p: number(p.learn_time_s, 2))
DECISION_MICROSECONDS = _of_point("decision µs", lambda p: number(p.decision_time_us, 0))
FAILURES = _of_point("failures", failure_text)
