"""Experiments 1-4 (PROTOCOL.md): the paper's world's experiment suite.

Their behaviours (:data:`VARIANTS`), training sizes and test conditions, and a job: the behaviour
built from the teacher's demonstrations (:mod:`ebn_core.experiments.behaviours`) run on every test
situation of every condition (:func:`ebn_core.experiments.trials.evaluate`).
"""

from __future__ import annotations

from typing import Any, Final

import numpy as np

from ebn_core.experiments.plan import Condition, Job, Settings, Variant
from ebn_core.experiments.suites import ExperimentSuite
from ebn_core.experiments.trials import JobResult, TestSet, evaluate
from ebn_core.worlds.demonstration import Situation
from ebn_core.worlds.protocol import (
    EXP1_DEMONSTRATION_COUNTS,
    EXP1_TABLE_COUNTS,
    EXP2_TRAIN_DEMONSTRATIONS,
    EXP3_OBSTACLE_COUNTS,
    EXP3_SITUATIONS,
    NOISE_RATIOS,
)

EXP2_DEMONSTRATION_COUNTS: Final = tuple(range(50, EXP2_TRAIN_DEMONSTRATIONS + 1, 50))
_WARM_UP_PERCEPTS: Final = np.array([1000.0, 30.0, 5000.0, 0.0])

VARIANTS: Final[dict[str, tuple[Variant, ...]]] = {
    "exp1": (
        Variant("ebn-mdlp-1", "ebn", "EBN, F&I, 1 resource", discretization="mdlp"),
        Variant("ebn-mdlp-2", "ebn", "EBN, F&I, 2 resources", discretization="mdlp", resources=2),
        Variant("tree-mdlp", "tree", "decision tree, F&I", discretization="mdlp"),
        Variant("ebn-expert-1", "ebn", "EBN, expert, 1 resource", discretization="expert"),
        Variant("ebn-expert-2", "ebn", "EBN, expert, 2 resources", discretization="expert", resources=2),
        Variant("tree-expert", "tree", "decision tree, expert", discretization="expert"),
        Variant("trivial", "trivial", "trivial network", sizes="ends"),
        Variant("knn", "knn", "kNN cloning", sizes="table"),
        Variant("mlp", "mlp", "MLP cloning", sizes="table"),
        Variant("teacher", "teacher", "teacher"),
    ),
    "exp2": (
        Variant("ebn-1", "ebn", "EBN, 1 resource"),
        Variant("ebn-2", "ebn", "EBN, 2 resources", resources=2),
        Variant("tree", "tree", "decision tree"),
        Variant("trivial", "trivial", "trivial network", sizes="largest"),
        Variant("knn", "knn", "kNN cloning", sizes="largest"),
        Variant("mlp", "mlp", "MLP cloning", sizes="largest"),
        Variant("teacher", "teacher", "teacher"),
    ),
    "exp3": (
        Variant("exp1-network", "ebn", "exp. 1's network alone"),
        Variant("combined", "combined", "combined network (paper: avoid 1.0, go to ball 0.6)"),
        Variant(
            "combined-relevance",
            "combined",
            "combined + go to ball relevant when no obstacle near",
            tuning=("relevance",),
        ),
        Variant("combined-inertia", "combined", "combined + inertia beta 0.8", tuning=("inertia",)),
        Variant(
            "combined-tuned",
            "combined",
            "combined + relevance + beta 0.8 (ours)",
            tuning=("relevance", "inertia"),
        ),
        Variant("chaser", "chaser", "straight walker (no avoidance)"),
        Variant("teacher", "teacher", "teacher (both rules, avoidance first)"),
    ),
    "exp4": (
        Variant("ebn", "ebn", "EBN"),
        Variant("tree", "tree", "decision tree"),
        Variant("knn", "knn", "kNN cloning"),
        Variant("mlp", "mlp", "MLP cloning"),
    ),
}


def test_count(experiment: str, settings: Settings) -> int:
    """Test situations per set: the paper's 100 (or the extended 500); experiment 3 has 300."""
    if experiment == "exp3" and not settings.quick:
        return EXP3_SITUATIONS
    return settings.tests


def test_situations(experiment: str, settings: Settings, obstacles: int) -> list[Situation]:
    """The test situations of an experiment (experiment 4's are experiment 1's, noise apart)."""
    from ebn_core.worlds.scenarios import situations

    count = test_count(experiment, settings)
    if experiment == "exp3":
        return list(situations(experiment, "test", count=count, obstacles=obstacles))
    return list(situations(experiment, "test", count=count))


class PaperSuite(ExperimentSuite):
    """Experiments 1-4 of the paper's world."""

    world = "paper"
    variants = VARIANTS

    def training_sizes(self, experiment: str, settings: Settings) -> tuple[int, ...]:
        """exp1: 30-360 (quick 30, 90); exp2: 50-400 (20, 40); exp3 and exp4: exp1's largest."""
        if experiment == "exp1":
            return (30, 90) if settings.quick else tuple(EXP1_DEMONSTRATION_COUNTS)
        if experiment == "exp2":
            return (20, 40) if settings.quick else EXP2_DEMONSTRATION_COUNTS
        return (90,) if settings.quick else (EXP1_DEMONSTRATION_COUNTS[-1],)

    def sizes_of(self, variant: Variant, experiment: str, settings: Settings) -> tuple[int, ...]:
        """Besides the defaults: exp1's table rows (``table``) and its first and last (``ends``)."""
        if variant.learns and experiment == "exp1" and not settings.quick:
            if variant.sizes == "table":
                return tuple(EXP1_TABLE_COUNTS)
            if variant.sizes == "ends":
                return (EXP1_TABLE_COUNTS[0], EXP1_TABLE_COUNTS[-1])
        return super().sizes_of(variant, experiment, settings)

    def conditions(self, experiment: str, settings: Settings) -> tuple[Condition, ...]:
        """exp3: the obstacle counts; exp4: the noise ratios; else one plain condition."""
        if experiment == "exp3":
            counts = (6, 10) if settings.quick else EXP3_OBSTACLE_COUNTS
            return tuple((f"{count} obstacles", 0.0, count) for count in counts)
        if experiment == "exp4":
            ratios = (0.0, 0.15) if settings.quick else NOISE_RATIOS
            return tuple((f"noise {ratio:g}", ratio, 0) for ratio in ratios)
        return (("", 0.0, 0),)

    def run_job(self, job: Job, settings: Settings, shared: dict[Any, Any] | None = None) -> JobResult:
        """The job's behaviour on every test situation of every condition."""
        del shared
        from ebn_core.experiments.behaviours import build_behaviour
        from ebn_core.worlds.episode import run_episode

        behaviour = build_behaviour(job, settings)
        all_conditions = self.conditions(job.experiment, settings)
        test_sets = [
            test_situations(job.experiment, settings, obstacles) for _, _, obstacles in all_conditions
        ]
        # One decision before timing: the first call in a process pays the engine's JIT (or cache load).
        behaviour.make_policy(test_sets[0][0])(_WARM_UP_PERCEPTS)
        trials = [
            TestSet(label, noise_ratio, situations, behaviour)
            for (label, noise_ratio, _), situations in zip(all_conditions, test_sets, strict=True)
        ]
        return evaluate(job, trials, run_episode)

    def bundle_key(self, job: Job, settings: Settings) -> tuple[object, ...]:
        """Jobs that share a training set run in one task, so they share its recording and
        learning (the network and its decision tree come from one fit; the cloning baselines
        reuse the recording). Experiment 3's jobs are the longest and run alone, to spread them
        over the cores."""
        if job.experiment == "exp3":
            return (job,)
        return super().bundle_key(job, settings)

    def cost(self, job: Job, settings: Settings) -> float:
        """exp3's episodes are the longest (~12 of exp1's), exp2's the shortest."""
        per_condition = {"exp1": 1.0, "exp2": 0.3, "exp3": 12.0, "exp4": 1.0}[job.experiment]
        return per_condition * len(self.conditions(job.experiment, settings)) + job.training_size / 200.0


PAPER_SUITE: Final = PaperSuite()
