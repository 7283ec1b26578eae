"""The report's figures: the paper's figures 2-4 and table 2 as bars, with the paper's points."""

from __future__ import annotations

from pathlib import Path
from typing import Any, Final

from ebn_core.experiments.points import ResultPoint
from ebn_core.report.results import ExperimentResults
from ebn_core.worlds.protocol import (
    PAPER_EXP1_SUCCESS_EXPERT,
    PAPER_EXP1_SUCCESS_FAYYAD_IRANI,
    PAPER_EXP3_SUCCESS,
    PAPER_EXP4_EBN_AT_15_PERCENT,
)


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
        p for p in results.points if p.variant == variant and (condition is None or p.condition == condition)
    ]
    if not points:
        return
    color, line, marker = _STYLE.get(variant, ("gray", "-", "."))
    xs = [x_of(p) if x_of else p.training_size for p in points]
    order = sorted(range(len(xs)), key=lambda i: xs[i])
    xs = [xs[i] for i in order]
    points = [points[i] for i in order]
    rates = [100 * p.rate for p in points]
    hollow = variant.startswith("tree")  # the tree often lies on the network's curve: keep both visible
    axis.plot(
        xs,
        rates,
        line,
        color=color,
        marker=marker,
        label=points[0].label,
        linewidth=2.6 if hollow else 1.6,
        markersize=8 if hollow else 5,
        markerfacecolor="none" if hollow else color,
        zorder=2 if hollow else 3,
    )
    axis.fill_between(
        xs,
        [100 * p.rate_min for p in points],
        [100 * p.rate_max for p in points],
        color=color,
        alpha=0.12,
        linewidth=0,
    )


def _teacher_line(axis: Any, results: ExperimentResults) -> None:
    teacher = results.point("teacher", 0)
    if teacher is not None:
        axis.axhline(
            100 * teacher.rate,
            color="black",
            linewidth=1,
            linestyle="-",
            alpha=0.6,
            label=f"teacher ({100 * teacher.rate:.0f} %)",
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
                [point.training_size],
                [100 * point.rate],
                marker,
                color=color,
                markersize=8,
                label=point.label,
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


def _noise_of(point: ResultPoint) -> float:
    return 100 * float(point.condition.split()[-1])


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
        heights = [100 * p.rate if p else 0.0 for p in points]
        errors = [
            [100 * (p.rate - p.wilson_low) if p else 0 for p in points],
            [100 * (p.wilson_high - p.rate) if p else 0 for p in points],
        ]
        axis.bar(
            xs,
            heights,
            width,
            yerr=errors,
            capsize=2,
            color=colors.get(variant, "tab:green"),
            label=points[0].label if points[0] else variant,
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
