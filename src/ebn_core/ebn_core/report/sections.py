"""The report's sections, one per experiment (the paper's figures and tables beside ours), the
baselines on the same paired situations, and why episodes fail."""

from __future__ import annotations

from collections import defaultdict
from pathlib import Path

from ebn_core.experiments.failures import EVERY_FAILURE_CLASS, failure_classes
from ebn_core.experiments.plan import DEFAULT_DISCRETIZATION
from ebn_core.report.comparisons import compare, comparisons_over_sizes
from ebn_core.report.figures import figure_exp1, figure_exp2, figure_exp3, figure_exp4
from ebn_core.report.results import ExperimentResults
from ebn_core.report.tables import (
    BEHAVIOUR,
    DECISION_MICROSECONDS,
    DEMONSTRATIONS,
    EXPERIMENT,
    FAILURES,
    LEARN_SECONDS,
    LINKS,
    MODULES,
    PROPOSITIONS,
    STEPS,
    SUCCESS,
    Column,
    PointRow,
    markdown_table,
    number,
    paper_percent,
    point_table,
    rate_text,
    versus,
)
from ebn_core.worlds.protocol import (
    EXP1_TABLE_COUNTS,
    PAPER_EXP1_COMPETENCES,
    PAPER_EXP1_SUCCESS_EXPERT,
    PAPER_EXP1_SUCCESS_FAYYAD_IRANI,
    PAPER_EXP3_SUCCESS,
)


def section_exp1(exp1: ExperimentResults, figures: Path, relative: str) -> list[str]:
    """Figure 2 and table 1 beside the paper's, every variant at every size, the paired comparisons."""
    figure_exp1(exp1, figures / "exp1_success.png")
    lines = [
        "## Experiment 1: go to ball (figure 2, table 1)",
        "",
        f"![Experiment 1]({relative}/exp1_success.png)",
        "",
    ]
    lines += ["Table 1, ours beside the paper's (EBN with one resource; modules: mean over seeds):", ""]
    lines += _table_1(exp1)
    lines += [
        "Every variant at every size (success pooled over seeds [95 % Wilson] (per-seed range); modules, "
        "propositions and links of the network, mean over seeds; learn time per network; decision time per "
        "step):",
        "",
    ]
    network = [MODULES, PROPOSITIONS, LINKS, LEARN_SECONDS, DECISION_MICROSECONDS]
    lines += point_table(exp1.each_point(), [BEHAVIOUR, DEMONSTRATIONS, SUCCESS, STEPS, *network])
    lines += comparisons_over_sizes(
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


def _table_1(exp1: ExperimentResults) -> list[str]:
    """The paper's table 1 (modules and success per demonstration count) with ours beside it."""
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
                f"{number(mdlp and mdlp.modules, 1)} ({paper_modules[0]})",
                f"{number(expert and expert.modules, 1)} ({paper_modules[1]})",
                f"{rate_text(mdlp, interval=False)} ({rate_text(tree_mdlp, interval=False)})",
                f"{paper_percent(paper_fi[0])} ({paper_percent(paper_fi[1])})" if paper_fi else "–",
                f"{rate_text(expert, interval=False)} ({rate_text(tree_expert, interval=False)})",
                f"{paper_percent(paper_expert[0])} ({paper_percent(paper_expert[1])})"
                if paper_expert
                else "–",
            ]
        )
    return markdown_table(header, rows)


def section_baselines(found: dict[str, ExperimentResults]) -> list[str]:
    """The network beside the teacher, its tree, the trivial network and the cloning baselines."""
    lines = ["## Baselines on the same paired situations", ""]
    rows: list[PointRow] = []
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
            if main_point is None:
                continue
            rows.append(PointRow(main_point))
            for other in size_variants:
                other_size = 0 if other == "teacher" else size
                point = results.point(other, other_size)
                if point is None:
                    continue
                comparison = compare(results, (main, size), (other, other_size))
                rows.append(PointRow(point, (comparison.text() if comparison else "–",)))
    if not rows:
        return []
    versus_ebn = versus("EBN vs it: only EBN vs only it")
    return lines + point_table(rows, [EXPERIMENT, BEHAVIOUR, DEMONSTRATIONS, SUCCESS, MODULES, versus_ebn])


def section_exp2(exp2: ExperimentResults, figures: Path, relative: str) -> list[str]:
    """Figure 3, every variant at every size, the paired comparisons."""
    figure_exp2(exp2, figures / "exp2_success.png")
    lines = [
        "## Experiment 2: avoid obstacle (figure 3)",
        "",
        f"![Experiment 2]({relative}/exp2_success.png)",
        "",
    ]
    lines += point_table(
        exp2.each_point(),
        [BEHAVIOUR, DEMONSTRATIONS, SUCCESS, STEPS, MODULES, LINKS, LEARN_SECONDS, DECISION_MICROSECONDS],
    )
    lines += comparisons_over_sizes(exp2, [("ebn-1", "tree"), ("ebn-2", "ebn-1")])
    return lines


def section_exp3(exp3: ExperimentResults, figures: Path, relative: str) -> list[str]:
    """Table 2 beside the paper's, the tuning one change at a time, the combined network's size."""
    figure_exp3(exp3, figures / "exp3_success.png")
    lines = [
        "## Experiment 3: both goals among obstacles (table 2)",
        "",
        f"![Experiment 3]({relative}/exp3_success.png)",
        "",
    ]
    lines += _table_2(exp3)
    lines += [
        "The tuning, one change at a time (each within the paper's framework: a goal's relevance "
        "condition and the inertia β of Π), on the same paired situations:",
        "",
    ]
    lines += _tuning_table(exp3)
    combined_any = exp3.point("combined-tuned", None, exp3.conditions()[0]) or exp3.point(
        "combined", None, exp3.conditions()[0]
    )
    if combined_any is not None:
        lines += [
            f"Combined network: {number(combined_any.modules, 1)} modules, "
            f"{number(combined_any.propositions, 0)} propositions, {number(combined_any.links, 0)} "
            f"links; decision time {number(combined_any.decision_time_us, 0)} µs per step.",
            "",
        ]
    return lines


def _table_2(exp3: ExperimentResults) -> list[str]:
    """The paper's table 2 (success per obstacle count, without and with avoidance) with ours."""
    rows = []
    for condition in exp3.conditions():
        count = int(condition.split()[0])
        paper = PAPER_EXP3_SUCCESS.get(count)
        rows.append(
            [
                str(count),
                rate_text(exp3.point("exp1-network", None, condition)),
                paper_percent(paper[0]) if paper else "–",
                rate_text(exp3.point("combined", None, condition)),
                paper_percent(paper[1]) if paper else "–",
                rate_text(exp3.point("combined-tuned", None, condition)),
                rate_text(exp3.point("chaser", 0, condition), interval=False),
                rate_text(exp3.point("teacher", 0, condition), interval=False),
            ]
        )
    return markdown_table(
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


def _tuning_table(exp3: ExperimentResults) -> list[str]:
    """Each tuning of the combined network per obstacle count, against exp. 1's network alone and
    against the paper's combination."""
    rows: list[PointRow] = []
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
            texts = tuple(versus_.text() if versus_ else "–" for versus_ in (versus_alone, versus_paper))
            rows.append(PointRow(point, texts))
    obstacles = Column("obstacles", lambda row: row.point.condition)
    versus_columns = [versus("vs exp. 1's alone"), versus("vs paper's combination", 1)]
    return point_table(rows, [BEHAVIOUR, obstacles, SUCCESS, FAILURES, *versus_columns])


def section_exp4(exp4: ExperimentResults, figures: Path, relative: str) -> list[str]:
    """Figure 4 and the success per noise level, EBN against the tree (McNemar)."""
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
    lines += markdown_table(["noise", "EBN", "decision tree", "kNN", "MLP", "EBN vs tree (McNemar)"], rows)
    return lines


def section_failures(found: dict[str, ExperimentResults], figures: Path, relative: str) -> list[str]:
    """The failure classes, how many episodes of each behaviour fell in each, one rendered example each."""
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
    lines += ["Failed episodes by class (all sizes, seeds and conditions of each behaviour):", ""]
    lines += _failure_counts(found)
    return lines + _failure_examples(found, figures, relative)


def _outcomes(experiment: str) -> tuple[str, ...]:
    """The outcomes beyond success, collision and timeout of the experiment's world."""
    from ebn_core.worlds.registry import WorldRegistryError, world_of

    try:
        return world_of(experiment).outcomes
    except WorldRegistryError:
        return ()


def _failure_counts(found: dict[str, ExperimentResults]) -> list[str]:
    """Failed episodes per class of each behaviour that failed at all."""
    # a world whose episodes end in more outcomes (the striker's: ball out, own goal, invalid
    # physics) adds their classes in front
    classes = failure_classes(tuple(dict.fromkeys(o for name in found for o in _outcomes(name))))
    counts: dict[tuple[str, str], dict[str, int]] = defaultdict(lambda: dict.fromkeys(classes, 0))
    totals: dict[tuple[str, str], int] = defaultdict(int)
    for name, results in found.items():
        for row in results.rows:
            key = (name, row["variant"])
            totals[key] += 1
            if row["failure"]:
                counts[key][row["failure"]] = counts[key].get(row["failure"], 0) + 1
    rows = []
    for (name, variant), by_class in sorted(counts.items()):
        if not any(by_class.values()):
            continue
        rows.append(
            [name, variant, str(totals[(name, variant)]), *(str(by_class.get(c, 0)) for c in classes)]
        )
    return markdown_table(["experiment", "behaviour", "episodes", *classes], rows)


def _failure_examples(found: dict[str, ExperimentResults], figures: Path, relative: str) -> list[str]:
    """One rendered episode of each failure class (experiment 3's first, where they are most telling)."""
    from ebn_core.analysis.render import render_demonstration
    from ebn_core.worlds.demonstration import demonstration_from_json

    lines: list[str] = []
    shown = 0
    preferred = ("exp3", "exp1", "exp4", "exp2", "exp6", "exp5", "exp7")
    for failure in EVERY_FAILURE_CLASS:
        for name in (*preferred, *(name for name in found if name not in preferred)):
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
