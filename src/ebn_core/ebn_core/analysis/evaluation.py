"""How well a network did against the sim: success with its Wilson interval, written beside it.

The sim appends one JSON line per finished episode to its ``results_file`` (``situation``,
``outcome``, ``steps``, ...); :func:`evaluate_results` reads such a file and
:class:`Evaluation` says it in one line (what the sim prints when its last situation is done and
what ``ebn evaluate`` prints) and as a small JSON file beside the network
(``networks/go_to_ball.yaml`` -> ``networks/go_to_ball.evaluation.json``).
"""

from __future__ import annotations

import json
from collections import Counter
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Final

from ebn_core.analysis.statistics import wilson_interval
from ebn_core.worlds.demonstration import OUTCOMES, SUCCESS

EVALUATION_SUFFIX: Final = ".evaluation.json"


class EvaluationError(ValueError):
    """A results file that cannot be read; the message names the file and line."""


@dataclass(frozen=True)
class Evaluation:
    """Outcomes of a run of episodes."""

    outcomes: dict[str, int]
    mean_steps: float
    situations: str = ""  # e.g. "exp1 test"
    source: dict[str, str] = field(default_factory=dict)

    @classmethod
    def of(cls, records: Iterable[Mapping[str, Any]], **source: str) -> Evaluation:
        """From episode records with ``outcome`` and ``steps`` (and optionally experiment/split)."""
        counts: Counter[str] = Counter()
        steps: list[int] = []
        sets: set[str] = set()
        for record in records:
            counts[str(record["outcome"])] += 1
            steps.append(int(record.get("steps", 0)))
            if "experiment" in record and "split" in record:
                sets.add(f"{record['experiment']} {record['split']}")
        outcomes = {outcome: counts.get(outcome, 0) for outcome in OUTCOMES}
        mean = sum(steps) / len(steps) if steps else 0.0
        return cls(outcomes, mean, ", ".join(sorted(sets)), dict(source))

    @property
    def episodes(self) -> int:
        """How many episodes ended."""
        return sum(self.outcomes.values())

    @property
    def successes(self) -> int:
        """How many reached the goal."""
        return self.outcomes.get(SUCCESS, 0)

    @property
    def interval(self) -> tuple[float, float]:
        """The 95 % Wilson interval of the success rate."""
        return wilson_interval(self.successes, self.episodes)

    def text(self) -> str:
        """One line, e.g. ``exp1 test: success 97/100 = 97.0 % [91.5-99.0 %, 95 % Wilson] (...)``."""
        low, high = self.interval
        rate = 100.0 * self.successes / self.episodes if self.episodes else 0.0
        others = ", ".join(
            f"{outcome} {count}" for outcome, count in self.outcomes.items() if outcome != SUCCESS and count
        )
        where = f"{self.situations}: " if self.situations else ""
        return (
            f"{where}success {self.successes}/{self.episodes} = {rate:.1f} % "
            f"[{100 * low:.1f}-{100 * high:.1f} %, 95 % Wilson] ({others or 'no failure'}; "
            f"mean {self.mean_steps:.1f} steps)"
        )

    def to_dict(self) -> dict[str, Any]:
        """As plain data (the JSON file)."""
        low, high = self.interval
        return {
            "situations": self.situations,
            "episodes": self.episodes,
            "successes": self.successes,
            "success_rate": self.successes / self.episodes if self.episodes else 0.0,
            "wilson_95": [low, high],
            "outcomes": self.outcomes,
            "mean_steps": self.mean_steps,
            **({"source": self.source} if self.source else {}),
        }


def evaluate_results(path: str | Path) -> Evaluation:
    """The evaluation of a sim ``results_file`` (one JSON object per line)."""
    path = Path(path)
    try:
        lines = path.read_text().splitlines()
    except OSError as error:
        raise EvaluationError(f"{path}: {error.strerror or error}") from None
    records = []
    for number, line in enumerate(lines, start=1):
        if not line.strip():
            continue
        try:
            record = json.loads(line)
        except json.JSONDecodeError as error:
            raise EvaluationError(f"{path}:{number}: not a JSON line ({error.msg})") from None
        if not isinstance(record, dict) or record.get("outcome") not in OUTCOMES:
            raise EvaluationError(f"{path}:{number}: no outcome (one of {', '.join(OUTCOMES)})")
        records.append(record)
    if not records:
        raise EvaluationError(f"{path}: no finished episode in it")
    return Evaluation.of(records, results=str(path))


def evaluation_path(network_path: str | Path) -> Path:
    """Where the evaluation of a network file goes: beside it, ``<stem>.evaluation.json``."""
    network_path = Path(network_path)
    stem = network_path.name.removesuffix(network_path.suffix) if network_path.suffix else network_path.name
    return network_path.with_name(stem + EVALUATION_SUFFIX)


def write_evaluation(evaluation: Evaluation, network_path: str | Path) -> Path:
    """Write the evaluation beside the network; returns the file written."""
    target = evaluation_path(network_path)
    data = {**evaluation.to_dict(), "network": str(network_path)}
    target.write_text(json.dumps(data, indent=2) + "\n")
    return target
