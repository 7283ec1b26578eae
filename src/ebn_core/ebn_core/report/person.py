"""The report's section of the person teacher (issue 21): its rows beside the scripted teacher's.

``ebn experiment ... --plan person`` runs :data:`~ebn_core.experiments.plan.PERSON_PLAN` four ways,
each into its own folder of one parent folder (``ebn report --person PARENT``):

- ``scripted-reaction0``: the scripted teacher, each command paired with its own step (today's);
- ``scripted-auto``: the scripted teacher, the reaction estimated (it must find 0 and change nothing);
- ``person-reaction0``: PROTOCOL.md's person teacher (d steps late), paired as recorded;
- ``person-auto``: the person teacher, the reaction estimated per demonstration.

All four run the same jobs on the same situations and seeds, so every episode pairs across them:
the section's table gives each behaviour's success four ways and McNemar of the person teacher
with the estimate against the scripted teacher as recorded; it counts the scripted rows that the
estimate changed, and the demonstrations whose estimate is the true d (``reactions.csv``).
"""

from __future__ import annotations

import csv
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Final

from ebn_core.analysis.statistics import mcnemar_exact, mcnemar_mid_p
from ebn_core.experiments.plan import PERSON_PLAN
from ebn_core.experiments.runner import REACTIONS_FILE
from ebn_core.report.results import ExperimentResults, ReportError, load_results
from ebn_core.report.tables import markdown_table, rate_text

SCRIPTED_AS_RECORDED: Final = "scripted-reaction0"
SCRIPTED_ESTIMATED: Final = "scripted-auto"
PERSON_AS_RECORDED: Final = "person-reaction0"
PERSON_ESTIMATED: Final = "person-auto"
PERSON_RUNS: Final = {
    SCRIPTED_AS_RECORDED: "scripted, as recorded",
    SCRIPTED_ESTIMATED: "scripted, estimate",
    PERSON_AS_RECORDED: "person, as recorded",
    PERSON_ESTIMATED: "person, estimate",
}
# Issue 21's goals for the person teacher with the estimate: (experiment, variant, size, condition).
PERSON_GOALS: Final = (
    ("exp1", "ebn-expert-1", 90, "", 0.95),
    ("exp1", "ebn-mdlp-1", 90, "", 0.95),
    ("exp3", "combined-tuned", None, "10 obstacles", 0.85),
    ("exp5", "ebn-mdlp-1", 240, "", 0.90),
)
ESTIMATE_GOAL_PERSON: Final = 0.90  # the per-demonstration estimate is the true d
ESTIMATE_GOAL_SCRIPTED: Final = 0.99  # ... and 0 for the scripted teacher
_SETS: Final = {"exp3": ": exp. 1's 360 and exp. 2's 400 per seed"}
_KEY: Final = ("variant", "training_size", "training_seed", "condition", "situation")


@dataclass(frozen=True)
class PersonRuns:
    """The four runs' results (run -> experiment -> results) and their estimates (reactions.csv)."""

    results: dict[str, dict[str, ExperimentResults]]
    reactions: dict[str, dict[str, list[dict[str, str]]]]

    def experiments(self) -> list[str]:
        """The experiments that every run holds, in the plan's order."""
        return [e for e in PERSON_PLAN if all(e in found for found in self.results.values())]


def load_person_runs(folder: Path) -> PersonRuns:
    """The four runs under ``folder`` (see the module docstring).

    Raises:
        ReportError: A run folder missing or unreadable (named).
    """
    results: dict[str, dict[str, ExperimentResults]] = {}
    reactions: dict[str, dict[str, list[dict[str, str]]]] = {}
    for run in PERSON_RUNS:
        if not (folder / run).is_dir():
            raise ReportError(
                f"{folder / run}: missing (the person teacher's runs: {', '.join(PERSON_RUNS)}; "
                f"'ebn experiment all --plan person --teacher T --reaction R --out {folder}/RUN')"
            )
    for run in PERSON_RUNS:
        results[run] = load_results(folder / run)
        reactions[run] = {}
        for name in results[run]:
            path = folder / run / name / REACTIONS_FILE
            if path.exists():
                with path.open(newline="") as stream:
                    reactions[run][name] = list(csv.DictReader(stream))
    return PersonRuns(results, reactions)


def _outcomes(results: ExperimentResults) -> dict[tuple[str, ...], bool]:
    return {tuple(row[k] for k in _KEY): row["success"] == "1" for row in results.rows}


def paired(a: ExperimentResults, b: ExperimentResults, variant: str, size: int, condition: str) -> str:
    """McNemar of a point in run a against the same point in run b (the same episodes)."""
    left, right = _outcomes(a), _outcomes(b)
    keys = [k for k in left if k[0] == variant and k[1] == str(size) and k[3] == condition and k in right]
    only_a = sum(left[k] and not right[k] for k in keys)
    only_b = sum(right[k] and not left[k] for k in keys)
    if not keys:
        return "–"
    exact, mid = mcnemar_exact(only_a, only_b), mcnemar_mid_p(only_a, only_b)

    def p(value: float) -> str:
        return "< 0.001" if value < 0.001 else f"= {value:.3f}"

    return f"{only_a} vs {only_b} of {len(keys)}, p {p(exact)} (mid-p {p(mid)})"


def changed_rows(a: ExperimentResults, b: ExperimentResults) -> tuple[int, int]:
    """(rows of a that differ from b's row of the same episode or are missing there, rows of a)."""

    def full(results: ExperimentResults) -> dict[tuple[str, ...], tuple[str, ...]]:
        return {tuple(row[k] for k in _KEY): tuple(row.values()) for row in results.rows}

    left, right = full(a), full(b)
    return sum(right.get(k) != v for k, v in left.items()), len(left)


def estimate_counts(rows: Sequence[dict[str, str]]) -> tuple[int, int]:
    """(demonstrations whose estimate is the truth, demonstrations), each training set once.

    The variants of one experiment, size and seed learn from one training set: it counts once.
    """
    seen: dict[tuple[str, str], tuple[int, int]] = {}
    for row in rows:
        key = (row["training_size"], row["training_seed"])
        seen.setdefault(key, (int(row["reaction_correct"]), int(row["reaction_demonstrations"])))
    return sum(c for c, _ in seen.values()), sum(n for _, n in seen.values())


def _short(results: ExperimentResults, variant: str, size: int, condition: str) -> str:
    label = results.label(variant)
    where = f", {condition}" if condition else ""
    demos = f", {size}" if size else ""
    return f"{results.name} {label}{demos}{where}"


def section_person(
    runs: PersonRuns, experiments: Sequence[str], figures: Path, relative: str, *, figure: str
) -> list[str]:
    """The section: the four ways side by side, the goals, the estimate, the scripted rows kept."""
    names = [e for e in runs.experiments() if e in experiments]
    if not names:
        return []
    lines = [
        "## The person teacher: a reaction time (issue 21)",
        "",
        "PROTOCOL.md's person teacher is the scripted teacher deciding on the percepts of d steps before, d "
        "drawn once per demonstration (paper world {1, 2}, striker world {2, 3}); the learner either pairs "
        "each command with its own step (as recorded, `--reaction 0`) or estimates d per demonstration and "
        "learns the decision from what the teacher saw and the effects from what the robot did "
        "(`--reaction auto`). Same jobs, test situations and seeds in all four columns; the runs:",
        "",
        *(f"- {label}: {_command(runs, run, names[0])}" for run, label in PERSON_RUNS.items()),
        "",
        f"![The person teacher]({relative}/{figure})",
        "",
    ]
    table = []
    bars: list[tuple[str, list[float]]] = []
    for name in names:
        reference = runs.results[PERSON_ESTIMATED][name]
        for point in (p for condition in reference.conditions() for p in reference.each_point(condition)):
            row = [_short(reference, point.variant, point.training_size, point.condition)]
            rates = []
            for run in PERSON_RUNS:
                found = runs.results[run][name].point(point.variant, point.training_size, point.condition)
                row.append(rate_text(found))
                rates.append(100 * found.rate if found is not None else float("nan"))
            row.append(
                paired(
                    reference,
                    runs.results[SCRIPTED_AS_RECORDED][name],
                    point.variant,
                    point.training_size,
                    point.condition,
                )
            )
            table.append(row)
            if point.variant != "teacher":
                bars.append((_short(reference, point.variant, point.training_size, point.condition), rates))
    lines += markdown_table(
        ["behaviour", *PERSON_RUNS.values(), "person, estimate vs scripted, as recorded (McNemar)"], table
    )
    lines += _goals(runs, names)
    _figure(bars, figures / figure)
    return lines


def _command(runs: PersonRuns, run: str, experiment: str) -> str:
    metadata = runs.results[run][experiment].summary.get("metadata", {})
    command = metadata.get("command") or f"(no command recorded in {run})"
    finished = f", finished {metadata['finished']}" if metadata.get("finished") else ""
    return f"`{command}`{finished}"


def _goals(runs: PersonRuns, names: Sequence[str]) -> list[str]:
    rows = []
    for experiment, variant, size, condition, goal in PERSON_GOALS:
        if experiment not in names:
            continue
        point = runs.results[PERSON_ESTIMATED][experiment].point(variant, size, condition)
        met = point is not None and point.rate >= goal
        label = runs.results[PERSON_ESTIMATED][experiment].label(variant)
        what = f"{experiment} {label}{f', {size}' if size else ''}{f', {condition}' if condition else ''}"
        rows.append(
            [f"person teacher, estimate: {what}", rate_text(point), f"≥ {100 * goal:.0f} %", _yes(met)]
        )
    for run, goal, text in (
        (PERSON_ESTIMATED, ESTIMATE_GOAL_PERSON, "person teacher: the estimate is the true d"),
        (SCRIPTED_ESTIMATED, ESTIMATE_GOAL_SCRIPTED, "scripted teacher: the estimate is 0"),
    ):
        for experiment in names:
            correct, total = estimate_counts(runs.reactions[run].get(experiment, []))
            share = correct / total if total else float("nan")
            rows.append(
                [
                    f"{text} ({experiment}'s training sets{_SETS.get(experiment, '')})",
                    f"{correct} of {total} demonstrations ({100 * share:.1f} %)" if total else "–",
                    f"≥ {100 * goal:.0f} %",
                    _yes(bool(total) and share >= goal),
                ]
            )
    for experiment in names:
        changed, total = changed_rows(
            runs.results[SCRIPTED_ESTIMATED][experiment], runs.results[SCRIPTED_AS_RECORDED][experiment]
        )
        rows.append(
            [
                f"scripted teacher: {experiment}'s rows with the estimate = as recorded",
                f"{changed} of {total} rows differ",
                "0",
                _yes(changed == 0),
            ]
        )
    return ["Goals (issue 21):", "", *markdown_table(["result", "ours", "goal", "met"], rows)]


def _yes(met: bool) -> str:
    return "yes" if met else "**no**"


def _figure(bars: Sequence[tuple[str, Sequence[float]]], path: Path) -> None:
    """Grouped bars: each behaviour's success four ways."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figure: Any
    figure, axis = plt.subplots(figsize=(max(6.0, 1.3 * len(bars) + 2.0), 4.2))
    width = 0.2
    colours = ("tab:gray", "silver", "tab:red", "tab:blue")
    for k, (run, colour) in enumerate(zip(PERSON_RUNS.values(), colours, strict=True)):
        xs = [i + (k - 1.5) * width for i in range(len(bars))]
        axis.bar(xs, [rates[k] for _, rates in bars], width, label=run, color=colour)
    axis.set_xticks(range(len(bars)))
    axis.set_xticklabels([label for label, _ in bars], rotation=20, ha="right", fontsize=7)
    axis.set_ylabel("success (%)")
    axis.set_ylim(0, 122)
    axis.set_yticks(range(0, 101, 20))
    axis.legend(fontsize=7, loc="upper center", ncol=4, frameon=False)
    axis.set_title("Scripted vs person teacher, as recorded and with the reaction estimated", fontsize=9)
    figure.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(path, dpi=110)
    plt.close(figure)
