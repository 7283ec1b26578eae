"""The experiments' report: ``docs/results.md`` with its tables and figures, from a results folder.

Reads what :mod:`ebn_core.experiments.runner` wrote (``<results>/<experiment>/summary.json``,
``results.csv``, ``examples/*.json``) and writes the report in the shape the paper used: figure 2
and table 1 (experiment 1), figure 3 (experiment 2), table 2 (experiment 3), figure 4
(experiment 4), plus the baselines, paired McNemar tests where the report claims that one
behaviour beats another, the failure taxonomy with a rendered example of each class, and the
paper's numbers beside ours. Every rate is pooled over the training seeds with its 95 % Wilson
interval, followed by the range of the per-seed rates.
"""

from __future__ import annotations

import csv
import json
import math
from collections import defaultdict
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Final

from ebn_core.analysis.statistics import mcnemar_exact, mcnemar_mid_p
from ebn_core.experiments.failures import FAILURE_CLASSES
from ebn_core.experiments.plan import DEFAULT_DISCRETIZATION, EXPERIMENTS
from ebn_core.experiments.runner import (
    EXAMPLES_FOLDER,
    RESULTS_FILE,
    SUMMARY_FILE,
    demonstration_from_json,
)
from ebn_core.worlds.protocol import (
    EXP1_TABLE_COUNTS,
    EXP3_SITUATIONS,
    PAPER_EXP1_COMPETENCES,
    PAPER_EXP1_SUCCESS_EXPERT,
    PAPER_EXP1_SUCCESS_FAYYAD_IRANI,
    PAPER_EXP3_SUCCESS,
    PAPER_EXP4_EBN_AT_15_PERCENT,
)

SIGNIFICANCE: Final = 0.05
GOALS: Final = {
    "exp1 at 90": 0.95,
    "exp1 at 360": 0.98,
    "exp2": 0.97,
    "exp3 at 10 obstacles": 0.85,
    "exp4 at 15 % noise": 0.90,
}


class ReportError(ValueError):
    """A results folder that cannot be reported (missing or malformed files)."""


@dataclass
class ExperimentResults:
    """One experiment's summary points, episode rows and failure examples."""

    name: str
    summary: dict[str, Any]
    rows: list[dict[str, str]]
    examples: dict[str, dict[str, Any]] = field(default_factory=dict)

    def point(self, variant: str, size: int | None = None, condition: str = "") -> dict[str, Any] | None:
        """The summary point of a variant (its largest training size when ``size`` is None)."""
        matches = [
            p
            for p in self.summary["points"]
            if p["variant"] == variant
            and p["condition"] == condition
            and (size is None or p["training_size"] == size)
        ]
        if not matches:
            return None
        return max(matches, key=lambda p: p["training_size"])

    def label(self, variant: str) -> str:
        """A variant's readable name."""
        return next((str(p["label"]) for p in self.summary["points"] if p["variant"] == variant), variant)

    def sizes(self, variant: str) -> list[int]:
        """The training sizes a variant was run at."""
        return sorted({p["training_size"] for p in self.summary["points"] if p["variant"] == variant})

    def conditions(self) -> list[str]:
        """The test conditions in the order they were run."""
        return list(dict.fromkeys(p["condition"] for p in self.summary["points"]))

    def variants(self) -> list[str]:
        """The variants, in the order of the summary."""
        return list(dict.fromkeys(p["variant"] for p in self.summary["points"]))


def load_results(folder: Path) -> dict[str, ExperimentResults]:
    """Every experiment found in a results folder, by name."""
    if not folder.is_dir():
        raise ReportError(f"{folder}: no such results folder (run 'ebn experiment ... --out {folder}' first)")
    found: dict[str, ExperimentResults] = {}
    for name in EXPERIMENTS:
        summary_path = folder / name / SUMMARY_FILE
        if not summary_path.exists():
            continue
        try:
            summary = json.loads(summary_path.read_text())
            with (folder / name / RESULTS_FILE).open(newline="") as stream:
                rows = list(csv.DictReader(stream))
        except (OSError, ValueError) as error:
            raise ReportError(f"{summary_path.parent}: unreadable results: {error}") from error
        if "points" not in summary:
            raise ReportError(f"{summary_path}: no 'points' entry")
        examples = {}
        for path in sorted((folder / name / EXAMPLES_FOLDER).glob("*.json")):
            data = json.loads(path.read_text())
            examples[data["failure"]] = data
        found[name] = ExperimentResults(name, summary, rows, examples)
    if not found:
        raise ReportError(f"{folder}: no experiment results (expected {folder}/exp1/{SUMMARY_FILE}, ...)")
    return found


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
        """``+12 / −3, p = 0.02 (mid-p 0.01)``."""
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


def rate_text(point: dict[str, Any] | None, *, interval: bool = True) -> str:
    """``97.0 % [95.1–98.2] (96–98)``: pooled rate, Wilson interval, per-seed range."""
    if point is None:
        return "–"
    text = f"{100 * point['rate']:.1f} %"
    if interval:
        text += f" [{100 * point['wilson_low']:.1f}–{100 * point['wilson_high']:.1f}]"
        if len(point["seeds"]) > 1:
            text += f" ({100 * point['rate_min']:.0f}–{100 * point['rate_max']:.0f})"
    return text


def _failure_text(point: dict[str, Any]) -> str:
    """``collision 3, timeout stuck 12`` (the non-zero failure classes of a point)."""
    parts = [f"{name} {count}" for name, count in point.get("failures", {}).items() if count]
    return ", ".join(parts) or "none"


def _number(value: Any, digits: int = 0) -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "–"
    return f"{value:.{digits}f}"


def _paper_percent(value: float) -> str:
    return f"{100 * value:.0f} %"


def _table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> list[str]:
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    lines.extend("| " + " | ".join(row) + " |" for row in rows)
    return [*lines, ""]


# ---------------------------------------------------------------------------------------------
# Figures


def _pyplot() -> Any:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


_STYLE: Final = {
    "ebn-mdlp-1": ("tab:blue", "-", "o"),
    "ebn-mdlp-2": ("tab:cyan", "--", "s"),
    "tree-mdlp": ("tab:red", ":", "^"),
    "ebn-expert-1": ("tab:blue", "-", "o"),
    "ebn-expert-2": ("tab:cyan", "--", "s"),
    "tree-expert": ("tab:red", ":", "^"),
    "ebn-1": ("tab:blue", "-", "o"),
    "ebn-2": ("tab:cyan", "--", "s"),
    "tree": ("tab:red", ":", "^"),
    "ebn": ("tab:blue", "-", "o"),
    "knn": ("tab:green", "-.", "D"),
    "mlp": ("tab:purple", "-.", "v"),
    "teacher": ("black", "-", ""),
    "trivial": ("tab:orange", "-.", "x"),
}


def _curve(
    axis: Any, results: ExperimentResults, variant: str, *, condition: str = "", x_of: Any = None
) -> None:
    points = [
        p
        for p in results.summary["points"]
        if p["variant"] == variant and (condition is None or p["condition"] == condition)
    ]
    if not points:
        return
    color, line, marker = _STYLE.get(variant, ("gray", "-", "."))
    xs = [x_of(p) if x_of else p["training_size"] for p in points]
    order = sorted(range(len(xs)), key=lambda i: xs[i])
    xs = [xs[i] for i in order]
    points = [points[i] for i in order]
    rates = [100 * p["rate"] for p in points]
    hollow = variant.startswith("tree")  # the tree often lies on the network's curve: keep both visible
    axis.plot(
        xs,
        rates,
        line,
        color=color,
        marker=marker,
        label=points[0]["label"],
        linewidth=2.6 if hollow else 1.6,
        markersize=8 if hollow else 5,
        markerfacecolor="none" if hollow else color,
        zorder=2 if hollow else 3,
    )
    axis.fill_between(
        xs,
        [100 * p["rate_min"] for p in points],
        [100 * p["rate_max"] for p in points],
        color=color,
        alpha=0.12,
        linewidth=0,
    )


def _teacher_line(axis: Any, results: ExperimentResults) -> None:
    teacher = results.point("teacher", 0)
    if teacher is not None:
        axis.axhline(
            100 * teacher["rate"],
            color="black",
            linewidth=1,
            linestyle="-",
            alpha=0.6,
            label=f"teacher ({100 * teacher['rate']:.0f} %)",
        )


def figure_exp1(results: ExperimentResults, path: Path) -> None:
    """Figure 2: success vs demonstrations, one panel per discretization, with the paper's points."""
    plt = _pyplot()
    figure, axes = plt.subplots(1, 2, figsize=(12, 5.4), sharey=True)
    panels = (
        ("mdlp", "Fayyad–Irani discretization", PAPER_EXP1_SUCCESS_FAYYAD_IRANI),
        ("expert", "expert discretization", PAPER_EXP1_SUCCESS_EXPERT),
    )
    for axis, (key, title, paper) in zip(axes, panels, strict=True):
        for variant in (f"ebn-{key}-1", f"ebn-{key}-2", f"tree-{key}"):
            _curve(axis, results, variant)
        _teacher_line(axis, results)
        counts = sorted(paper)
        axis.plot(
            counts,
            [100 * paper[c][0] for c in counts],
            "o:",
            color="tab:blue",
            markerfacecolor="none",
            markersize=9,
            linewidth=0.8,
            label="paper: EBN",
        )
        axis.plot(
            counts,
            [100 * paper[c][1] for c in counts],
            "^:",
            color="tab:red",
            markerfacecolor="none",
            markersize=9,
            linewidth=0.8,
            label="paper: tree",
        )
        axis.set_title(f"Experiment 1 (go to ball), {title}")
        axis.set_xlabel("demonstrations")
        axis.set_xlim(0, 375)
        axis.set_ylim(0, 105)
        axis.grid(alpha=0.3)
        axis.legend(loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=3, fontsize=8, frameon=False)
    axes[0].set_ylabel("success (%), mean over seeds; band = seed range")
    figure.tight_layout()
    figure.savefig(path, dpi=110)
    plt.close(figure)


def figure_exp2(results: ExperimentResults, path: Path) -> None:
    """Figure 3: success vs demonstrations of the avoidance skill."""
    plt = _pyplot()
    figure, axis = plt.subplots(figsize=(7.5, 5.4))
    for variant in ("ebn-1", "ebn-2", "tree"):
        _curve(axis, results, variant)
    for variant in ("trivial", "knn", "mlp"):
        point = results.point(variant)
        if point is not None:
            color, _, marker = _STYLE[variant]
            axis.plot(
                [point["training_size"]],
                [100 * point["rate"]],
                marker,
                color=color,
                markersize=8,
                label=point["label"],
            )
    _teacher_line(axis, results)
    axis.set_title("Experiment 2 (avoid obstacle)")
    axis.set_xlabel("demonstrations")
    axis.set_ylabel("success (%), mean over seeds; band = seed range")
    axis.set_ylim(0, 105)
    axis.grid(alpha=0.3)
    axis.legend(loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=3, fontsize=8, frameon=False)
    figure.tight_layout()
    figure.savefig(path, dpi=110)
    plt.close(figure)


def _noise_of(point: dict[str, Any]) -> float:
    return 100 * float(point["condition"].split()[-1])


def figure_exp4(results: ExperimentResults, path: Path) -> None:
    """Figure 4: success vs noise ratio, EBN against the decision tree (and the cloning baselines)."""
    plt = _pyplot()
    figure, axis = plt.subplots(figsize=(7.5, 5.4))
    for variant in ("ebn", "tree", "knn", "mlp"):
        _curve(axis, results, variant, condition=None, x_of=_noise_of)  # type: ignore[arg-type]
    axis.plot(
        [15],
        [100 * PAPER_EXP4_EBN_AT_15_PERCENT],
        "o",
        color="tab:blue",
        markerfacecolor="none",
        markersize=10,
        label="paper: EBN 'above 70 %' at 15 %",
    )
    axis.set_title("Experiment 4 (go to ball with noisy percepts)")
    axis.set_xlabel("noise ratio (%)")
    axis.set_ylabel("success (%), mean over seeds; band = seed range")
    axis.set_ylim(0, 105)
    axis.grid(alpha=0.3)
    axis.legend(loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=3, fontsize=8, frameon=False)
    figure.tight_layout()
    figure.savefig(path, dpi=110)
    plt.close(figure)


def figure_exp3(results: ExperimentResults, path: Path) -> None:
    """Table 2 as bars: success per obstacle count for each behaviour, with the paper's values."""
    plt = _pyplot()
    figure, axis = plt.subplots(figsize=(11, 5.8))
    conditions = results.conditions()
    variants = results.variants()
    width = 0.8 / (len(variants) + 2)
    colors = {
        "exp1-network": "tab:orange",
        "combined": "lightsteelblue",
        "combined-relevance": "cornflowerblue",
        "combined-inertia": "royalblue",
        "combined-tuned": "navy",
        "chaser": "tab:gray",
        "teacher": "black",
    }
    for index, variant in enumerate(variants):
        points = [results.point(variant, None, condition) for condition in conditions]
        xs = [i + (index - len(variants) / 2) * width for i in range(len(conditions))]
        heights = [100 * p["rate"] if p else 0.0 for p in points]
        errors = [
            [100 * (p["rate"] - p["wilson_low"]) if p else 0 for p in points],
            [100 * (p["wilson_high"] - p["rate"]) if p else 0 for p in points],
        ]
        axis.bar(
            xs,
            heights,
            width,
            yerr=errors,
            capsize=2,
            color=colors.get(variant, "tab:green"),
            label=points[0]["label"] if points[0] else variant,
        )
    paper_counts = [int(c.split()[0]) for c in conditions]
    for offset, column, label, hatch in (
        (len(variants) / 2, 0, "paper: without avoidance", "//"),
        (len(variants) / 2 + 1, 1, "paper: with avoidance", "xx"),
    ):
        xs = [i + offset * width for i in range(len(conditions))]
        heights = [
            100 * PAPER_EXP3_SUCCESS[c][column] if c in PAPER_EXP3_SUCCESS else 0 for c in paper_counts
        ]
        axis.bar(xs, heights, width, color="white", edgecolor="gray", hatch=hatch, label=label)
    axis.set_xticks(range(len(conditions)), conditions)
    axis.set_ylabel("success (%), 95 % Wilson interval")
    axis.set_ylim(0, 105)
    axis.set_title("Experiment 3 (both goals among obstacles)")
    axis.grid(alpha=0.3, axis="y")
    axis.legend(loc="upper center", bbox_to_anchor=(0.5, -0.08), ncol=3, fontsize=8, frameon=False)
    figure.tight_layout()
    figure.savefig(path, dpi=110)
    plt.close(figure)


# ---------------------------------------------------------------------------------------------
# Sections


def _best_ebn_exp1(exp1: ExperimentResults) -> str:
    return f"ebn-{DEFAULT_DISCRETIZATION}-1"


def _section_headline(found: dict[str, ExperimentResults]) -> list[str]:
    lines = ["## Headline", ""]
    rows = []

    def goal_row(what: str, point: dict[str, Any] | None, goal: float, paper: str, teacher: str) -> None:
        met = "–" if point is None else ("yes" if point["rate"] >= goal else "**no**")
        rows.append([what, rate_text(point), f"≥ {100 * goal:.0f} %", met, paper, teacher])

    exp1 = found.get("exp1")
    if exp1 is not None:
        teacher = rate_text(exp1.point("teacher", 0), interval=False)
        best = _best_ebn_exp1(exp1)
        for count, goal in ((90, GOALS["exp1 at 90"]), (360, GOALS["exp1 at 360"])):
            paper = PAPER_EXP1_SUCCESS_EXPERT.get(count, (math.nan, math.nan))[0]
            point = exp1.point(best, count)
            goal_row(
                f"Exp. 1, go to ball, {count} demonstrations ({point['label'] if point else best})",
                point,
                goal,
                _paper_percent(paper) if math.isfinite(paper) else "–",
                teacher,
            )
    exp2 = found.get("exp2")
    if exp2 is not None:
        goal_row(
            "Exp. 2, avoid obstacle, 400 demonstrations (EBN, 1 resource)",
            exp2.point("ebn-1"),
            GOALS["exp2"],
            "figure 3",
            rate_text(exp2.point("teacher", 0), interval=False),
        )
    exp3 = found.get("exp3")
    if exp3 is not None:
        for variant in ("combined-tuned", "combined"):
            point = exp3.point(variant, None, "10 obstacles")
            goal_row(
                f"Exp. 3, both goals, 10 obstacles ({point['label'] if point else variant})",
                point,
                GOALS["exp3 at 10 obstacles"],
                _paper_percent(PAPER_EXP3_SUCCESS[10][1]),
                rate_text(exp3.point("teacher", 0, "10 obstacles"), interval=False),
            )
    exp4 = found.get("exp4")
    if exp4 is not None:
        goal_row(
            "Exp. 4, go to ball, 15 % noise (EBN)",
            exp4.point("ebn", None, "noise 0.15"),
            GOALS["exp4 at 15 % noise"],
            f"> {_paper_percent(PAPER_EXP4_EBN_AT_15_PERCENT)}",
            "–",
        )
    lines += _table(
        ["result", "ours: success [95 % Wilson] (seed range)", "goal", "met", "paper", "teacher"], rows
    )
    lines += _claims(found)
    return lines


def _claim_over(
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
        at_least &= point_a["rate"] >= point_b["rate"]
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


def _claims(found: dict[str, ExperimentResults]) -> list[str]:
    rows = []
    exp1 = found.get("exp1")
    if exp1 is not None:
        for key in ("mdlp", "expert"):
            ebn, tree = f"ebn-{key}-1", f"tree-{key}"
            sizes = [(size, size, "") for size in exp1.sizes(ebn)]
            rows.append(
                [
                    f"exp1: {exp1.label(ebn)} ≥ {exp1.label(tree)} at every size",
                    *_claim_over(exp1, ebn, tree, sizes),
                ]
            )
        ebn = _best_ebn_exp1(exp1)
        top = max(exp1.sizes(ebn), default=0)
        rows.append(
            [
                f"exp1: {exp1.label(ebn)} ({top} demos) ≥ teacher",
                *_claim_over(exp1, ebn, "teacher", [(top, 0, "")]),
            ]
        )
    exp2 = found.get("exp2")
    if exp2 is not None:
        top = max(exp2.sizes("ebn-1"), default=0)
        rows.append(
            [
                f"exp2: {exp2.label('ebn-1')} ({top} demos) ≥ teacher",
                *_claim_over(exp2, "ebn-1", "teacher", [(top, 0, "")]),
            ]
        )
    exp3 = found.get("exp3")
    if exp3 is not None:
        keys = [(None, None, condition) for condition in exp3.conditions()]
        for variant in ("combined-tuned", "combined"):
            if exp3.point(variant, None, exp3.conditions()[0]) is not None:
                rows.append(
                    [
                        f"exp3: {exp3.label(variant)} ≥ exp. 1's network alone at every count",
                        *_claim_over(exp3, variant, "exp1-network", keys),
                    ]
                )
    exp4 = found.get("exp4")
    if exp4 is not None:
        keys = [(None, None, condition) for condition in exp4.conditions()]
        rows.append(
            ["exp4: EBN ≥ decision tree at every noise level", *_claim_over(exp4, "ebn", "tree", keys)]
        )
    if not rows:
        return []
    return [
        "Claims, checked on the paired episodes (McNemar mid-p < 0.05 for 'significantly'):",
        "",
        *_table(["claim", "holds (rates)", "paired test"], rows),
    ]


def _section_exp1(exp1: ExperimentResults, figures: Path, relative: str) -> list[str]:
    figure_exp1(exp1, figures / "exp1_success.png")
    lines = [
        "## Experiment 1: go to ball (figure 2, table 1)",
        "",
        f"![Experiment 1]({relative}/exp1_success.png)",
        "",
    ]
    header = [
        "demonstrations",
        "modules F&I (paper)",
        "modules expert (paper)",
        "success F&I: EBN (tree)",
        "paper F&I",
        "success expert: EBN (tree)",
        "paper expert",
    ]
    rows = []
    for count in EXP1_TABLE_COUNTS:
        mdlp, expert = exp1.point("ebn-mdlp-1", count), exp1.point("ebn-expert-1", count)
        tree_mdlp, tree_expert = exp1.point("tree-mdlp", count), exp1.point("tree-expert", count)
        if mdlp is None and expert is None:
            continue
        paper_modules = PAPER_EXP1_COMPETENCES.get(count, ("–", "–"))
        paper_fi = PAPER_EXP1_SUCCESS_FAYYAD_IRANI.get(count)
        paper_expert = PAPER_EXP1_SUCCESS_EXPERT.get(count)
        rows.append(
            [
                str(count),
                f"{_number(mdlp and mdlp['modules'], 1)} ({paper_modules[0]})",
                f"{_number(expert and expert['modules'], 1)} ({paper_modules[1]})",
                f"{rate_text(mdlp, interval=False)} ({rate_text(tree_mdlp, interval=False)})",
                f"{_paper_percent(paper_fi[0])} ({_paper_percent(paper_fi[1])})" if paper_fi else "–",
                f"{rate_text(expert, interval=False)} ({rate_text(tree_expert, interval=False)})",
                f"{_paper_percent(paper_expert[0])} ({_paper_percent(paper_expert[1])})"
                if paper_expert
                else "–",
            ]
        )
    lines += ["Table 1, ours beside the paper's (EBN with one resource; modules: mean over seeds):", ""]
    lines += _table(header, rows)
    lines += [
        "Every variant at every size (success pooled over seeds [95 % Wilson] (per-seed range); modules, "
        "propositions and links of the network, mean over seeds; learn time per network; decision time per "
        "step):",
        "",
    ]
    rows = []
    for variant in exp1.variants():
        for size in exp1.sizes(variant):
            point = exp1.point(variant, size)
            assert point is not None
            rows.append(
                [
                    point["label"],
                    str(size) if size else "–",
                    rate_text(point),
                    _number(point["mean_steps_success"], 1),
                    _number(point["modules"], 1),
                    _number(point["propositions"], 0),
                    _number(point["links"], 0),
                    _number(point["learn_time_s"], 2),
                    _number(point["decision_time_us"], 0),
                ]
            )
    lines += _table(
        [
            "behaviour",
            "demos",
            "success",
            "steps (successes)",
            "modules",
            "propositions",
            "links",
            "learn s",
            "decision µs",
        ],
        rows,
    )
    lines += _comparisons_over_sizes(
        exp1,
        [
            ("ebn-mdlp-1", "tree-mdlp"),
            ("ebn-expert-1", "tree-expert"),
            ("ebn-mdlp-2", "tree-mdlp"),
            ("ebn-expert-2", "tree-expert"),
            ("ebn-expert-2", "ebn-expert-1"),
        ],
    )
    return lines


def _comparisons_over_sizes(results: ExperimentResults, pairs: Sequence[tuple[str, str]]) -> list[str]:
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
        *_table(["a", "b", "demos", "only a vs only b", "verdict"], rows),
    ]


def _section_baselines(found: dict[str, ExperimentResults]) -> list[str]:
    lines = ["## Baselines on the same paired situations", ""]
    rows = []
    for name, main, size_variants in (
        (
            "exp1",
            f"ebn-{DEFAULT_DISCRETIZATION}-1",
            ("teacher", f"tree-{DEFAULT_DISCRETIZATION}", "trivial", "knn", "mlp"),
        ),
        ("exp2", "ebn-1", ("teacher", "tree", "trivial", "knn", "mlp")),
    ):
        results = found.get(name)
        if results is None:
            continue
        sizes = [s for s in results.sizes(main) if s in (90, 360, 400) or s == max(results.sizes(main))]
        for size in dict.fromkeys(sizes):
            main_point = results.point(main, size)
            rows.append(
                [
                    name,
                    main_point["label"] if main_point else main,
                    str(size),
                    rate_text(main_point),
                    _number(main_point and main_point["modules"], 1),
                    "–",
                ]
            )
            for other in size_variants:
                other_size = 0 if other == "teacher" else size
                point = results.point(other, other_size)
                if point is None:
                    continue
                comparison = compare(results, (main, size), (other, other_size))
                rows.append(
                    [
                        name,
                        point["label"],
                        str(size) if other_size else "–",
                        rate_text(point),
                        _number(point["modules"], 1),
                        comparison.text() if comparison else "–",
                    ]
                )
    if not rows:
        return []
    lines += _table(
        ["experiment", "behaviour", "demos", "success", "modules", "EBN vs it: only EBN vs only it"], rows
    )
    return lines


def _section_exp2(exp2: ExperimentResults, figures: Path, relative: str) -> list[str]:
    figure_exp2(exp2, figures / "exp2_success.png")
    lines = [
        "## Experiment 2: avoid obstacle (figure 3)",
        "",
        f"![Experiment 2]({relative}/exp2_success.png)",
        "",
    ]
    rows = []
    for variant in exp2.variants():
        for size in exp2.sizes(variant):
            point = exp2.point(variant, size)
            assert point is not None
            rows.append(
                [
                    point["label"],
                    str(size) if size else "–",
                    rate_text(point),
                    _number(point["mean_steps_success"], 1),
                    _number(point["modules"], 1),
                    _number(point["links"], 0),
                    _number(point["learn_time_s"], 2),
                    _number(point["decision_time_us"], 0),
                ]
            )
    lines += _table(
        ["behaviour", "demos", "success", "steps (successes)", "modules", "links", "learn s", "decision µs"],
        rows,
    )
    lines += _comparisons_over_sizes(exp2, [("ebn-1", "tree"), ("ebn-2", "ebn-1")])
    return lines


def _section_exp3(exp3: ExperimentResults, figures: Path, relative: str) -> list[str]:
    figure_exp3(exp3, figures / "exp3_success.png")
    lines = [
        "## Experiment 3: both goals among obstacles (table 2)",
        "",
        f"![Experiment 3]({relative}/exp3_success.png)",
        "",
    ]
    rows = []
    for condition in exp3.conditions():
        count = int(condition.split()[0])
        paper = PAPER_EXP3_SUCCESS.get(count)
        rows.append(
            [
                str(count),
                rate_text(exp3.point("exp1-network", None, condition)),
                _paper_percent(paper[0]) if paper else "–",
                rate_text(exp3.point("combined", None, condition)),
                _paper_percent(paper[1]) if paper else "–",
                rate_text(exp3.point("combined-tuned", None, condition)),
                rate_text(exp3.point("chaser", 0, condition), interval=False),
                rate_text(exp3.point("teacher", 0, condition), interval=False),
            ]
        )
    lines += _table(
        [
            "obstacles",
            "exp. 1's network alone",
            "paper",
            "combined network (paper's method)",
            "paper",
            "combined, tuned (ours)",
            "straight walker",
            "teacher (both rules)",
        ],
        rows,
    )
    lines += [
        "The tuning, one change at a time (each within the paper's framework: a goal's relevance "
        "condition and the inertia β of Π), on the same paired situations:",
        "",
    ]
    rows = []
    for variant in ("combined", "combined-relevance", "combined-inertia", "combined-tuned"):
        for condition in exp3.conditions():
            point = exp3.point(variant, None, condition)
            if point is None:
                continue
            versus_alone = compare(exp3, (variant, None), ("exp1-network", None), condition)
            versus_paper = (
                compare(exp3, (variant, None), ("combined", None), condition)
                if variant != "combined"
                else None
            )
            rows.append(
                [
                    point["label"],
                    condition,
                    rate_text(point),
                    _failure_text(point),
                    versus_alone.text() if versus_alone else "–",
                    versus_paper.text() if versus_paper else "–",
                ]
            )
    lines += _table(
        ["behaviour", "obstacles", "success", "failures", "vs exp. 1's alone", "vs paper's combination"], rows
    )
    combined_any = exp3.point("combined-tuned", None, exp3.conditions()[0]) or exp3.point(
        "combined", None, exp3.conditions()[0]
    )
    if combined_any is not None:
        lines += [
            f"Combined network: {_number(combined_any['modules'], 1)} modules, "
            f"{_number(combined_any['propositions'], 0)} propositions, {_number(combined_any['links'], 0)} "
            f"links; decision time {_number(combined_any['decision_time_us'], 0)} µs per step.",
            "",
        ]
    return lines


def _section_exp4(exp4: ExperimentResults, figures: Path, relative: str) -> list[str]:
    figure_exp4(exp4, figures / "exp4_noise.png")
    lines = ["## Experiment 4: noise (figure 4)", "", f"![Experiment 4]({relative}/exp4_noise.png)", ""]
    rows = []
    for condition in exp4.conditions():
        ebn, tree = exp4.point("ebn", None, condition), exp4.point("tree", None, condition)
        comparison = compare(exp4, ("ebn", None), ("tree", None), condition)
        rows.append(
            [
                f"{100 * float(condition.split()[-1]):g} %",
                rate_text(ebn),
                rate_text(tree),
                rate_text(exp4.point("knn", None, condition), interval=False),
                rate_text(exp4.point("mlp", None, condition), interval=False),
                comparison.text() if comparison else "–",
            ]
        )
    lines += _table(["noise", "EBN", "decision tree", "kNN", "MLP", "EBN vs tree (McNemar)"], rows)
    return lines


def _section_failures(found: dict[str, ExperimentResults], figures: Path, relative: str) -> list[str]:
    from ebn_core.experiments import failures

    lines = [
        "## Why episodes fail",
        "",
        "Each failed episode gets one class, from its record alone, tested in this order:",
        "",
        "- **collision**: the episode ended with the robot touching an obstacle (gap ≤ 0).",
        f"- **timeout stuck**: it ran out of steps and over its last {failures.WINDOW_STEPS} steps its "
        f"centre moved less than {100 * failures.STUCK_TRAVEL_FRACTION:.0f} % of what walking every step "
        "would cover: it turned on the spot or oscillated between turns (among obstacles: between "
        "turning away and back).",
        f"- **timeout circling**: it ran out of steps while walking, and over the same window its "
        f"heading turned by at least {failures.CIRCLING_TURN_DEG:.0f}° in one direction: it orbits "
        "without closing in.",
        f"- **lost the ball behind**: it ran out of steps with the ball behind it (|ball.bearing| > "
        f"{failures.BEHIND_BEARING_DEG:.0f}° in the last percepts): it walked past or away from the ball.",
        "- **timeout other**: any other timeout (e.g. still approaching when the step limit came).",
        "",
    ]
    counts: dict[tuple[str, str], dict[str, int]] = defaultdict(lambda: dict.fromkeys(FAILURE_CLASSES, 0))
    totals: dict[tuple[str, str], int] = defaultdict(int)
    for name, results in found.items():
        for row in results.rows:
            key = (name, row["variant"])
            totals[key] += 1
            if row["failure"]:
                counts[key][row["failure"]] += 1
    rows = []
    for (name, variant), by_class in sorted(counts.items()):
        if not any(by_class.values()):
            continue
        rows.append(
            [name, variant, str(totals[(name, variant)]), *(str(by_class[c]) for c in FAILURE_CLASSES)]
        )
    lines += ["Failed episodes by class (all sizes, seeds and conditions of each behaviour):", ""]
    lines += _table(["experiment", "behaviour", "episodes", *FAILURE_CLASSES], rows)
    from ebn_core.analysis.render import render_demonstration

    shown = 0
    for failure in FAILURE_CLASSES:
        for name in ("exp3", "exp1", "exp4", "exp2"):
            source = found.get(name)
            if source is None or failure not in source.examples:
                continue
            data = source.examples[failure]
            episode = demonstration_from_json(data)
            file_name = f"failure_{failure.replace(' ', '_')}.png"
            job = data["job"]
            title = (
                f"{failure}: {job['experiment']} {job['variant']} n={job['training_size']} "
                f"seed={job['training_seed']}, {episode.situation.name}"
            )
            render_demonstration(episode, figures / file_name, title=title)
            lines += [f"**{failure}** ({title}):", "", f"![{failure}]({relative}/{file_name})", ""]
            shown += 1
            break
    if not shown:
        lines += ["No failed episode to show.", ""]
    return lines


def write_report(results_folder: Path, output: Path, figures: Path) -> Path:
    """Write the report (markdown) and its figures; return the markdown's path."""
    found = load_results(results_folder)
    figures.mkdir(parents=True, exist_ok=True)
    output.parent.mkdir(parents=True, exist_ok=True)
    try:
        relative = str(figures.resolve().relative_to(output.parent.resolve()))
    except ValueError:
        relative = str(figures.resolve())
    lines = [
        "# Results",
        "",
        "Generated by `ebn report` from the results of `ebn experiment` (do not edit by hand).",
        "",
    ]
    for name, results in found.items():
        metadata = results.summary.get("metadata", {})
        settings = metadata.get("settings", {})
        quick = ", quick mode" if settings.get("quick") else ""
        tests = settings.get("tests", "?")
        if name == "exp3" and not settings.get("quick"):
            sets = f"{EXP3_SITUATIONS} test situations per obstacle count (the protocol's)"
        else:
            size = "the extended set" if settings.get("tests", 100) >= 500 else "the paper's size"
            sets = f"{tests} test situations per set ({size}{quick})"
        lines.append(
            f"- {name}: {settings.get('seeds', '?')} training seeds, {sets}; "
            f"run of {', '.join(metadata.get('experiments', []))}"
            f"{' (`' + metadata['command'] + '`)' if metadata.get('command') else ''}"
            f" took {_number(metadata.get('elapsed_s'), 0)} s on {metadata.get('processes', '?')} processes, "
            f"finished {metadata.get('finished', '?')}."
        )
    lines += [
        "",
        "Success is pooled over the training seeds, with its 95 % Wilson interval in brackets and the range "
        "of the per-seed rates in parentheses.",
        "",
    ]
    lines += _section_headline(found)
    if "exp1" in found:
        lines += _section_exp1(found["exp1"], figures, relative)
    lines += _section_baselines(found)
    if "exp2" in found:
        lines += _section_exp2(found["exp2"], figures, relative)
    if "exp3" in found:
        lines += _section_exp3(found["exp3"], figures, relative)
    if "exp4" in found:
        lines += _section_exp4(found["exp4"], figures, relative)
    lines += _section_failures(found, figures, relative)
    output.write_text("\n".join(lines).rstrip() + "\n")
    return output
