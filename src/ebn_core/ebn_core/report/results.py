"""A results folder as the report reads it: each experiment's points, episode rows and examples."""

from __future__ import annotations

import csv
import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ebn_core.experiments.plan import experiment_names
from ebn_core.experiments.points import ResultPoint
from ebn_core.experiments.runner import EXAMPLES_FOLDER, RESULTS_FILE, SUMMARY_FILE


class ReportError(ValueError):
    """A results folder that cannot be reported (missing or malformed files)."""


@dataclass
class ExperimentResults:
    """One experiment's summary (its points and run metadata), episode rows and failure examples."""

    name: str
    summary: dict[str, Any]
    rows: list[dict[str, str]]
    examples: dict[str, dict[str, Any]] = field(default_factory=dict)
    points: list[ResultPoint] = field(init=False)

    def __post_init__(self) -> None:
        self.points = [ResultPoint.from_json(point) for point in self.summary["points"]]

    def point(self, variant: str, size: int | None = None, condition: str = "") -> ResultPoint | None:
        """The point of a variant (its largest training size when ``size`` is None)."""
        matches = [
            p
            for p in self.points
            if p.variant == variant and p.condition == condition and (size is None or p.training_size == size)
        ]
        if not matches:
            return None
        return max(matches, key=lambda p: p.training_size)

    def each_point(self, condition: str = "") -> list[ResultPoint]:
        """Every variant at every training size under ``condition``: variants in summary order,
        sizes ascending."""
        found = (self.point(v, size, condition) for v in self.variants() for size in self.sizes(v))
        return [point for point in found if point is not None]

    def label(self, variant: str) -> str:
        """A variant's readable name."""
        return next((p.label for p in self.points if p.variant == variant), variant)

    def sizes(self, variant: str) -> list[int]:
        """The training sizes a variant was run at."""
        return sorted({p.training_size for p in self.points if p.variant == variant})

    def conditions(self) -> list[str]:
        """The test conditions in the order they were run."""
        return list(dict.fromkeys(p.condition for p in self.points))

    def variants(self) -> list[str]:
        """The variants, in the order of the summary."""
        return list(dict.fromkeys(p.variant for p in self.points))


def load_results(folder: Path) -> dict[str, ExperimentResults]:
    """Every experiment found in a results folder, by name.

    Raises:
        ReportError: No such folder, no experiment in it, or a file that cannot be read (named).
    """
    if not folder.is_dir():
        raise ReportError(f"{folder}: no such results folder (run 'ebn experiment ... --out {folder}' first)")
    found: dict[str, ExperimentResults] = {}
    for name in experiment_names():
        summary_path = folder / name / SUMMARY_FILE
        if not summary_path.exists():
            continue
        try:
            summary = json.loads(summary_path.read_text())
            with (folder / name / RESULTS_FILE).open(newline="") as stream:
                rows = list(csv.DictReader(stream))
        except (OSError, ValueError) as error:
            raise ReportError(f"{summary_path.parent}: unreadable results: {error}") from error
        if not isinstance(summary, dict) or "points" not in summary:
            raise ReportError(f"{summary_path}: no 'points' entry")
        examples = {}
        for path in sorted((folder / name / EXAMPLES_FOLDER).glob("*.json")):
            data = json.loads(path.read_text())
            examples[data["failure"]] = data
        try:
            found[name] = ExperimentResults(name, summary, rows, examples)
        except ValueError as error:
            raise ReportError(f"{summary_path}: {error}") from error
    if not found:
        raise ReportError(f"{folder}: no experiment results (expected {folder}/exp1/{SUMMARY_FILE}, ...)")
    return found
