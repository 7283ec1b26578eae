"""The report's headline: each experiment's goal, met or not, and the claims checked on paired episodes."""

from __future__ import annotations

import math
from typing import Final

from ebn_core.experiments.plan import DEFAULT_DISCRETIZATION
from ebn_core.experiments.points import ResultPoint
from ebn_core.report.comparisons import claim_over
from ebn_core.report.results import ExperimentResults
from ebn_core.report.tables import markdown_table, paper_percent, rate_text
from ebn_core.worlds.protocol import (
    PAPER_EXP1_SUCCESS_EXPERT,
    PAPER_EXP3_SUCCESS,
    PAPER_EXP4_EBN_AT_15_PERCENT,
)

GOALS: Final = {
    "exp1 at 90": 0.95,
    "exp1 at 360": 0.98,
    "exp2": 0.97,
    "exp3 at 10 obstacles": 0.85,
    "exp4 at 15 % noise": 0.90,
}
# The network the headline reports for experiment 1 (the discretization experiments 2-4 reuse).
BEST_EXP1: Final = f"ebn-{DEFAULT_DISCRETIZATION}-1"


def section_headline(found: dict[str, ExperimentResults]) -> list[str]:
    """The goals of each experiment, met or not, beside the paper and the teacher; then the claims."""
    lines = ["## Headline", ""]
    rows = []

    def goal_row(what: str, point: ResultPoint | None, goal: float, paper: str, teacher: str) -> None:
        met = "–" if point is None else ("yes" if point.rate >= goal else "**no**")
        rows.append([what, rate_text(point), f"≥ {100 * goal:.0f} %", met, paper, teacher])

    exp1 = found.get("exp1")
    if exp1 is not None:
        teacher = rate_text(exp1.point("teacher", 0), interval=False)
        best = BEST_EXP1
        for count, goal in ((90, GOALS["exp1 at 90"]), (360, GOALS["exp1 at 360"])):
            paper = PAPER_EXP1_SUCCESS_EXPERT.get(count, (math.nan, math.nan))[0]
            point = exp1.point(best, count)
            goal_row(
                f"Exp. 1, go to ball, {count} demonstrations ({point.label if point else best})",
                point,
                goal,
                paper_percent(paper) if math.isfinite(paper) else "–",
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
                f"Exp. 3, both goals, 10 obstacles ({point.label if point else variant})",
                point,
                GOALS["exp3 at 10 obstacles"],
                paper_percent(PAPER_EXP3_SUCCESS[10][1]),
                rate_text(exp3.point("teacher", 0, "10 obstacles"), interval=False),
            )
    exp4 = found.get("exp4")
    if exp4 is not None:
        goal_row(
            "Exp. 4, go to ball, 15 % noise (EBN)",
            exp4.point("ebn", None, "noise 0.15"),
            GOALS["exp4 at 15 % noise"],
            f"> {paper_percent(PAPER_EXP4_EBN_AT_15_PERCENT)}",
            "–",
        )
    from ebn_core.report.striker import striker_goal_rows

    rows += striker_goal_rows(found)
    lines += markdown_table(
        ["result", "ours: success [95 % Wilson] (seed range)", "goal", "met", "paper", "teacher"], rows
    )
    lines += _claims(found)
    return lines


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
                    *claim_over(exp1, ebn, tree, sizes),
                ]
            )
        ebn = BEST_EXP1
        top = max(exp1.sizes(ebn), default=0)
        rows.append(
            [
                f"exp1: {exp1.label(ebn)} ({top} demos) ≥ teacher",
                *claim_over(exp1, ebn, "teacher", [(top, 0, "")]),
            ]
        )
    exp2 = found.get("exp2")
    if exp2 is not None:
        top = max(exp2.sizes("ebn-1"), default=0)
        rows.append(
            [
                f"exp2: {exp2.label('ebn-1')} ({top} demos) ≥ teacher",
                *claim_over(exp2, "ebn-1", "teacher", [(top, 0, "")]),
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
                        *claim_over(exp3, variant, "exp1-network", keys),
                    ]
                )
    exp4 = found.get("exp4")
    if exp4 is not None:
        keys = [(None, None, condition) for condition in exp4.conditions()]
        rows.append(
            ["exp4: EBN ≥ decision tree at every noise level", *claim_over(exp4, "ebn", "tree", keys)]
        )
    from ebn_core.report.striker import striker_claim_rows

    rows += striker_claim_rows(found)
    if not rows:
        return []
    return [
        "Claims, checked on the paired episodes (McNemar mid-p < 0.05 for 'significantly'):",
        "",
        *markdown_table(["claim", "holds (rates)", "paired test"], rows),
    ]
