"""The report's sections of experiments 5-7 (the striker, PROTOCOL_STRIKER.md), built generically.

Every striker experiment gets the same parts as the paper's: a figure (success over the training
sizes, over the noise levels, or per obstacle count: whichever axis the experiment varies), one
table of every behaviour at every size and condition (success pooled over the training seeds with
its 95 % Wilson interval and the per-seed range, failures by class, network size, decision time),
and paired McNemar comparisons of the pairs the protocol's goals name. What is compared and what
the goals are is data (:data:`STRIKER_SECTIONS`); the rest reads the results as they are.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any, Final

from ebn_core.experiments.plan import PlanError, variants
from ebn_core.experiments.points import ResultPoint
from ebn_core.report.comparisons import claim_over, compare
from ebn_core.report.results import ExperimentResults
from ebn_core.report.tables import (
    BEHAVIOUR,
    DECISION_MICROSECONDS,
    DEMONSTRATIONS,
    FAILURES,
    LEARN_SECONDS,
    MODULES,
    STEPS,
    SUCCESS,
    Column,
    markdown_table,
    point_table,
    rate_text,
)


@dataclass(frozen=True)
class Goal:
    """One of the protocol's goals: a variant's success at a size and condition, at least ``rate``."""

    text: str
    variant: str
    size: int | None
    condition: str
    rate: float


@dataclass(frozen=True)
class StrikerSection:
    """What the report says about one striker experiment."""

    title: str
    pairs: tuple[tuple[str, str], ...]  # (a, b): McNemar of a against b wherever both ran
    goals: tuple[Goal, ...] = ()
    claims: tuple[tuple[str, str], ...] = ()  # (a, b): "a >= b at every size/condition"


STRIKER_SECTIONS: Final = {
    "exp5": StrikerSection(
        "Experiment 5: the striker, success vs demonstrations",
        pairs=(
            ("ebn-mdlp-1", "tree-mdlp"),
            ("ebn-expert-1", "tree-expert"),
            ("ebn-mdlp-2", "ebn-mdlp-1"),
            ("ebn-mdlp-1", "teacher"),
            ("ebn-expert-1", "teacher"),
            ("mlp", "teacher"),
            ("ebn-mdlp-1", "trivial"),
        ),
        goals=(
            Goal("Exp. 5, striker, 240 demonstrations (EBN, F&I, 1 resource)", "ebn-mdlp-1", 240, "", 0.90),
        ),
        claims=(("ebn-mdlp-1", "teacher"), ("ebn-mdlp-1", "tree-mdlp")),
    ),
    "exp6": StrikerSection(
        "Experiment 6: the striker among standing robots",
        pairs=(
            ("combined", "striker-alone"),
            ("combined", "teacher"),
            ("striker-alone", "teacher"),
            ("combined-2", "striker-alone-2"),
            ("combined-2", "teacher-2"),
            ("combined-2", "combined"),
        ),
        goals=(
            Goal("Exp. 6, striker + avoidance, 5 obstacles", "combined", None, "5 obstacles", 0.80),
            Goal("Exp. 6, the same, 2 resources, 5 obstacles", "combined-2", None, "5 obstacles", 0.80),
        ),
        claims=(("combined", "striker-alone"), ("combined-2", "striker-alone-2")),
    ),
    "exp7": StrikerSection(
        "Experiment 7: the striker on noisy percepts",
        pairs=(("ebn", "tree"), ("ebn", "teacher"), ("tree", "teacher")),
        goals=(Goal("Exp. 7, striker, noise r = 0.15 (EBN)", "ebn", None, "noise 0.15", 0.80),),
        claims=(("ebn", "tree"),),
    ),
}

_COLORS: Final = {  # by name prefix, the longer first
    "ebn-expert": "tab:cyan",
    "tree-expert": "tab:pink",
    "ebn": "tab:blue",
    "tree": "tab:red",
    "knn": "tab:green",
    "mlp": "tab:purple",
    "teacher": "black",
    "combined": "navy",
    "striker": "tab:orange",
    "trivial": "tab:brown",
}


def _learns(experiment: str, variant: str) -> bool:
    try:
        known = variants(experiment)
    except PlanError:
        return True
    return next((v.learns for v in known if v.name == variant), True)


def _color(variant: str) -> str:
    return next((color for prefix, color in _COLORS.items() if variant.startswith(prefix)), "gray")


def striker_goal_rows(found: dict[str, ExperimentResults]) -> list[list[str]]:
    """The headline's rows of the striker's goals (same columns as the paper's goals)."""
    rows = []
    for name, section in STRIKER_SECTIONS.items():
        results = found.get(name)
        if results is None:
            continue
        for goal in section.goals:
            point = results.point(goal.variant, goal.size, goal.condition)
            met = "–" if point is None else ("yes" if point.rate >= goal.rate else "**no**")
            teacher = rate_text(results.point("teacher", 0, goal.condition), interval=False)
            rows.append([goal.text, rate_text(point), f"≥ {100 * goal.rate:.0f} %", met, "–", teacher])
    return rows


def striker_claim_rows(found: dict[str, ExperimentResults]) -> list[list[str]]:
    """The headline's claims of the striker: a ≥ b at every size and condition both ran."""
    rows = []
    for name, section in STRIKER_SECTIONS.items():
        results = found.get(name)
        if results is None:
            continue
        for a, b in section.claims:
            keys = _paired_keys(results, name, a, b)
            if keys:
                rows.append(
                    [f"{name}: {results.label(a)} ≥ {results.label(b)}", *claim_over(results, a, b, keys)]
                )
    return rows


def _paired_keys(
    results: ExperimentResults, name: str, a: str, b: str
) -> list[tuple[int | None, int | None, str]]:
    """(size of a, size of b, condition) for every point of a that b has a partner for."""
    keys: list[tuple[int | None, int | None, str]] = []
    for condition in results.conditions():
        for size in results.sizes(a):
            size_b = size if _learns(name, b) else 0
            if (
                results.point(a, size, condition) is not None
                and results.point(b, size_b, condition) is not None
            ):
                point_b = results.point(b, size_b, condition)
                if point_b is not None and point_b.training_size == size_b:
                    keys.append((size, size_b, condition))
    return keys


def section_experiment(name: str, results: ExperimentResults, figures: Path, relative: str) -> list[str]:
    """One experiment beyond the paper's four (the striker's, or any registered world's): its figure,
    every point, and the paired comparisons :data:`STRIKER_SECTIONS` names (none for another world's)."""
    section = STRIKER_SECTIONS.get(name, StrikerSection(name, ()))
    file_name = f"{name}_success.png"
    figure_striker(name, results, figures / file_name)
    lines = [
        f"## {section.title} ({name}, PROTOCOL_STRIKER.md)" if name in STRIKER_SECTIONS else _heading(name)
    ]
    lines += [
        "",
        f"![{name}]({relative}/{file_name})",
        "",
    ]
    lines += _sizes_text(results)
    conditions = results.conditions()
    condition_column = Column("condition", lambda row: row.point.condition or "–")
    columns = [BEHAVIOUR, DEMONSTRATIONS, *([condition_column] if conditions != [""] else [])]
    columns += [SUCCESS, STEPS, FAILURES, MODULES, LEARN_SECONDS, DECISION_MICROSECONDS]
    points = [p for condition in conditions for p in results.each_point(condition)]
    lines += point_table(points, columns)
    lines += paired_comparisons(name, results, section)
    return lines


def _heading(name: str) -> str:
    """Another world's experiment: its set's description and its world's."""
    from ebn_core.worlds.registry import WorldRegistryError, world_of

    try:
        world = world_of(name)
    except WorldRegistryError:
        return f"## {name}"
    return f"## {name}: {world.situation_set(name).description} ({world.name} world: {world.description})"


def _sizes_text(results: ExperimentResults) -> list[str]:
    """How large the run was (seeds, test situations per point), from its rows."""
    per_point: dict[tuple[str, str, str, str], int] = {}
    seeds: set[str] = set()
    for row in results.rows:
        key = (row["variant"], row["training_size"], row["condition"], row["training_seed"])
        per_point[key] = per_point.get(key, 0) + 1
        seeds.add(row["training_seed"])
    counts = sorted(set(per_point.values()))
    if not counts:
        return []
    tests = " or ".join(str(c) for c in counts)
    return [
        f"{len(seeds)} training seed(s); {tests} test situations per point and seed "
        f"({len(results.rows)} episodes in all).",
        "",
    ]


def paired_comparisons(name: str, results: ExperimentResults, section: StrikerSection) -> list[str]:
    """The section's McNemar pairs (``section.pairs``) of experiment ``name`` as report lines, each
    pair at the sizes and condition it shares on the same test situations."""
    rows = []
    for a, b in section.pairs:
        for size_a, size_b, condition in _paired_keys(results, name, a, b):
            comparison = compare(results, (a, size_a), (b, size_b), condition)
            if comparison is None:
                continue
            where = ", ".join(part for part in (str(size_a) if size_a else "", condition) if part) or "–"
            rows.append([results.label(a), results.label(b), where, comparison.text(), comparison.verdict()])
    if not rows:
        return []
    return [
        "Paired comparisons (McNemar on the same test situations and training seeds: episodes only a solved "
        "vs only b solved; exact two-sided p and mid-p; 'better' means mid-p < 0.05):",
        "",
        *markdown_table(["a", "b", "demos, condition", "only a vs only b", "verdict"], rows),
    ]


def _pyplot() -> Any:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def figure_striker(name: str, results: ExperimentResults, path: Path) -> None:
    """Success of every behaviour along the axis the experiment varies (bars with Wilson intervals
    for obstacle counts; curves with the seed range over noise levels or training sizes)."""
    plt = _pyplot()
    conditions = results.conditions()
    figure, axis = plt.subplots(figsize=(9, 5.4))
    if len(conditions) > 1 and not all(c.startswith("noise") for c in conditions):
        _bars(axis, results, conditions)
    else:
        noise = len(conditions) > 1
        for variant in results.variants():
            points = [p for p in results.points if p.variant == variant]
            if noise:
                xs = [100 * float(p.condition.split()[-1]) for p in points]
            else:
                xs = [float(p.training_size) for p in points]
            _curve(axis, variant, xs, points, teacher=not noise and not _learns(name, variant))
        axis.set_xlabel("noise ratio r (%)" if noise else "demonstrations")
    title = STRIKER_SECTIONS[name].title if name in STRIKER_SECTIONS else name
    axis.set_title(title)
    axis.set_ylabel("success (%), pooled over seeds")
    axis.set_ylim(0, 105)
    axis.grid(alpha=0.3)
    axis.legend(loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=3, fontsize=8, frameon=False)
    figure.tight_layout()
    figure.savefig(path, dpi=110)
    plt.close(figure)


def _curve(axis: Any, variant: str, xs: list[float], points: list[ResultPoint], *, teacher: bool) -> None:
    if not points:
        return
    label = points[0].label
    color = _color(variant)
    dashed = variant.endswith("-2") or "expert" in variant
    if teacher:  # no training size: a level line
        axis.axhline(
            100 * points[0].rate, color=color, linestyle="--" if dashed else "-", alpha=0.6, label=label
        )
        return
    order = sorted(range(len(xs)), key=lambda i: xs[i])
    xs = [xs[i] for i in order]
    points = [points[i] for i in order]
    style = "--" if dashed else "-"
    marker = "s" if "expert" in variant else "o"
    axis.plot(xs, [100 * p.rate for p in points], style, marker=marker, color=color, label=label)
    axis.fill_between(
        xs, [100 * p.rate_min for p in points], [100 * p.rate_max for p in points], color=color, alpha=0.12
    )


def _bars(axis: Any, results: ExperimentResults, conditions: list[str]) -> None:
    variants = results.variants()
    width = 0.8 / max(len(variants), 1)
    for index, variant in enumerate(variants):
        points = [results.point(variant, None, condition) for condition in conditions]
        xs = [i + (index - (len(variants) - 1) / 2) * width for i in range(len(conditions))]
        heights = [100 * p.rate if p else 0.0 for p in points]
        errors = [
            [100 * (p.rate - p.wilson_low) if p else 0.0 for p in points],
            [100 * (p.wilson_high - p.rate) if p else 0.0 for p in points],
        ]
        label = next((p.label for p in points if p is not None), variant)
        axis.bar(xs, heights, width, yerr=errors, capsize=2, color=_color(variant), alpha=0.85, label=label)
    axis.set_xticks(range(len(conditions)), conditions)
