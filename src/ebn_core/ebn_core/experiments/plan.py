"""What each experiment runs: its behaviours (variants), training sizes, seeds and test conditions.

A :class:`Job` is the unit of work and of parallelism: one behaviour, learned from one training
set (a training size and a teacher seed), executed on every test situation of its experiment under
every test condition (obstacle count, noise ratio). A job is self-contained and seeded, so the
results do not depend on how many processes run the jobs or in which order.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Final

from ebn_core.worlds.protocol import (
    EXP1_DEMONSTRATION_COUNTS,
    EXP1_TABLE_COUNTS,
    EXP2_TRAIN_DEMONSTRATIONS,
    EXP3_OBSTACLE_COUNTS,
    EXP3_SITUATIONS,
    NOISE_RATIOS,
)

# The experiments' names live with their situations; the plan adds what each one runs.
from ebn_core.worlds.scenarios import EXPERIMENTS as PAPER_EXPERIMENTS
from ebn_core.worlds.striker.protocol import EXP5_DEMONSTRATION_COUNTS, EXP5_HEADLINE_COUNT
from ebn_core.worlds.striker.protocol import NOISE_RATIOS as STRIKER_NOISE_RATIOS
from ebn_core.worlds.striker.protocol import OBSTACLE_COUNTS as STRIKER_OBSTACLE_COUNTS
from ebn_core.worlds.teacher import SCRIPTED_TEACHER

# Experiments 5-7: the striker in the MuJoCo world (PROTOCOL_STRIKER.md, experiments/striker.py).
STRIKER_EXPERIMENTS: Final = ("exp5", "exp6", "exp7")
EXPERIMENTS: Final = (*PAPER_EXPERIMENTS, *STRIKER_EXPERIMENTS)

EXP2_DEMONSTRATION_COUNTS: Final = tuple(range(50, EXP2_TRAIN_DEMONSTRATIONS + 1, 50))
# The discretization of the networks that experiments 2-4 reuse (experiment 1 runs both).
DEFAULT_DISCRETIZATION: Final = "expert"


class PlanError(ValueError):
    """An experiment name or setting that the plan does not know."""


@dataclass(frozen=True)
class Variant:
    """One behaviour of an experiment.

    ``kind``: ``ebn`` (the learned network), ``tree`` (its decision tree as a behaviour),
    ``trivial`` (the paper's one-module-per-state/action network), ``knn`` / ``mlp`` (behaviour
    cloning), ``teacher`` (the scripted teacher itself), ``chaser`` (the error-free straight
    walker), ``combined`` (experiment 3: the networks of experiments 1 and 2 joined).
    ``tuning`` (experiment 3's combined network only): ``relevance`` makes go to ball relevant
    only while no obstacle is near, ``inertia`` raises beta; see
    :func:`ebn_core.experiments.behaviours.tune_combination`.
    ``sizes``: which training sizes the variant runs at (``all``, ``table`` = the paper's table
    rows, ``ends`` = the first and last table rows, ``largest``, ``headline`` = exp. 5's 240,
    ``smallest`` = the first two sizes, the first alone in quick mode), ignored by behaviours that
    learn nothing.
    """

    name: str
    kind: str
    label: str
    discretization: str = DEFAULT_DISCRETIZATION
    resources: int = 1
    sizes: str = "all"
    tuning: tuple[str, ...] = ()

    @property
    def learns(self) -> bool:
        """False for the behaviours that need no demonstrations (teacher, chaser)."""
        return self.kind not in ("teacher", "chaser")


@dataclass(frozen=True, order=True)
class Job:
    """One behaviour learned from one training set, to be run on all its test conditions."""

    experiment: str
    variant: str
    training_size: int
    training_seed: int


@dataclass(frozen=True)
class Settings:
    """How large a run is: training seeds, test situations per set, quick mode; who teaches.

    ``teacher``: ``scripted`` (the protocol's) or ``person`` (PROTOCOL.md's person teacher, the
    scripted teacher answering d steps late); ``reaction``: the learner's ``reaction`` option
    (``0``: each command paired with its own step, as before; ``auto``: estimated). Either one
    other than the default runs :data:`PERSON_PLAN` only (the person teacher's rows beside the
    scripted teacher's, on the same situations and seeds); so does ``plan`` ``person``, for the
    scripted teacher's own rows at reaction 0.
    """

    seeds: int = 3
    tests: int = 100
    quick: bool = False
    teacher: str = SCRIPTED_TEACHER
    reaction: str = "0"
    plan: str = "protocol"  # or "person": PERSON_PLAN even for the scripted teacher at reaction 0

    @property
    def person_plan(self) -> bool:
        """True when the run is one of the person teacher's comparison (:data:`PERSON_PLAN`)."""
        return self.plan == "person" or self.teacher != SCRIPTED_TEACHER or self.reaction != "0"

    def training_seeds(self) -> tuple[int, ...]:
        """Teacher seeds 1..seeds (a training seed never equals a test seed: see scenarios)."""
        return tuple(range(1, self.seeds + 1))


def _v(name: str, kind: str, label: str, **options: object) -> Variant:
    return Variant(name, kind, label, **options)  # type: ignore[arg-type]


VARIANTS: Final[dict[str, tuple[Variant, ...]]] = {
    "exp1": (
        _v("ebn-mdlp-1", "ebn", "EBN, F&I, 1 resource", discretization="mdlp"),
        _v("ebn-mdlp-2", "ebn", "EBN, F&I, 2 resources", discretization="mdlp", resources=2),
        _v("tree-mdlp", "tree", "decision tree, F&I", discretization="mdlp"),
        _v("ebn-expert-1", "ebn", "EBN, expert, 1 resource", discretization="expert"),
        _v("ebn-expert-2", "ebn", "EBN, expert, 2 resources", discretization="expert", resources=2),
        _v("tree-expert", "tree", "decision tree, expert", discretization="expert"),
        _v("trivial", "trivial", "trivial network", sizes="ends"),
        _v("knn", "knn", "kNN cloning", sizes="table"),
        _v("mlp", "mlp", "MLP cloning", sizes="table"),
        _v("teacher", "teacher", "teacher"),
    ),
    "exp2": (
        _v("ebn-1", "ebn", "EBN, 1 resource"),
        _v("ebn-2", "ebn", "EBN, 2 resources", resources=2),
        _v("tree", "tree", "decision tree"),
        _v("trivial", "trivial", "trivial network", sizes="largest"),
        _v("knn", "knn", "kNN cloning", sizes="largest"),
        _v("mlp", "mlp", "MLP cloning", sizes="largest"),
        _v("teacher", "teacher", "teacher"),
    ),
    "exp3": (
        _v("exp1-network", "ebn", "exp. 1's network alone"),
        _v("combined", "combined", "combined network (paper: avoid 1.0, go to ball 0.6)"),
        _v(
            "combined-relevance",
            "combined",
            "combined + go to ball relevant when no obstacle near",
            tuning=("relevance",),
        ),
        _v("combined-inertia", "combined", "combined + inertia beta 0.8", tuning=("inertia",)),
        _v(
            "combined-tuned",
            "combined",
            "combined + relevance + beta 0.8 (ours)",
            tuning=("relevance", "inertia"),
        ),
        _v("chaser", "chaser", "straight walker (no avoidance)"),
        _v("teacher", "teacher", "teacher (both rules, avoidance first)"),
    ),
    "exp4": (
        _v("ebn", "ebn", "EBN"),
        _v("tree", "tree", "decision tree"),
        _v("knn", "knn", "kNN cloning"),
        _v("mlp", "mlp", "MLP cloning"),
    ),
    # The striker (PROTOCOL_STRIKER.md). The cloning baselines at the headline size only (240
    # demonstrations; every episode of a failing behaviour runs 600 steps). The trivial network
    # (the protocol does not name it; the issue does) at the two smallest sizes, 30 and 60, on the
    # first 100 test situations (as every learning-curve point): it grows with the demonstrations
    # (seed 1: 2,926 / 5,557 modules and 3.5 / 11 million links at 30 / 60; before the point
    # filters 15,309 / 33,183 modules and 61 / 249 million links at 120 / 240), and it stands
    # still (0 of 100 on seed 1 at 30 and 60): no module's state is the situation's, so no module
    # is executable; episodes settle after 7-22 decisions. 30 and 60 cost ~46 CPU s in all
    # (docs/striker_cost.py --only exp5:trivial), 120 would add ~75 CPU s and 240 ~400 with 1.3 GB
    # per fit, against a run within 30 minutes (docs/striker.md, "The trivial network (exp. 5)").
    "exp5": (
        _v("ebn-mdlp-1", "ebn", "EBN, F&I, 1 resource", discretization="mdlp"),
        _v("ebn-mdlp-2", "ebn", "EBN, F&I, 2 resources", discretization="mdlp", resources=2),
        _v("tree-mdlp", "tree", "decision tree, F&I", discretization="mdlp"),
        _v("ebn-expert-1", "ebn", "EBN, expert, 1 resource", discretization="expert"),
        _v("ebn-expert-2", "ebn", "EBN, expert, 2 resources", discretization="expert", resources=2),
        _v("tree-expert", "tree", "decision tree, expert", discretization="expert"),
        _v("knn", "knn", "kNN cloning", sizes="headline"),
        _v("mlp", "mlp", "MLP cloning", sizes="headline"),
        _v("trivial", "trivial", "trivial network, F&I", discretization="mdlp", sizes="smallest"),
        _v("teacher", "teacher", "teacher, 1 resource"),
        _v("teacher-2", "teacher", "teacher, 2 resources", resources=2),
    ),
    # Exp. 6 with one and with two resources: with one, turning away leaves the gap as it is (the
    # combination turns away only from an obstacle at hand, data/combine/exp6.yaml); with two it
    # walks round (the calibration's teacher reached 80 % at 5 obstacles only so; the striker's
    # goals let go while its straight walk would hit an obstacle, exp6_2.yaml; docs/striker.md).
    "exp6": (
        _v("striker-alone", "ebn", "striker network alone", discretization="mdlp"),
        _v("combined", "combined", "striker + avoidance (ebn combine)", discretization="mdlp"),
        _v("striker-alone-2", "ebn", "striker alone, 2 resources", discretization="mdlp", resources=2),
        _v("combined-2", "combined", "striker + avoidance, 2 resources", discretization="mdlp", resources=2),
        _v("teacher", "teacher", "teacher (both rules, avoidance first)"),
        _v("teacher-2", "teacher", "teacher, 2 resources (walks round)", resources=2),
    ),
    "exp7": (
        _v("ebn", "ebn", "EBN, F&I", discretization="mdlp"),
        _v("tree", "tree", "decision tree, F&I", discretization="mdlp"),
        _v("knn", "knn", "kNN cloning"),
        _v("mlp", "mlp", "MLP cloning"),
        _v("teacher", "teacher", "teacher on noisy percepts"),
    ),
}


# What runs with the person teacher (issue 21), beside the scripted teacher's rows of the same
# variants, sizes, situations and seeds: exp. 1 at 90 and 360 demonstrations, exp. 3's combined
# network (ours) among 6 / 8 / 10 obstacles, exp. 5 at 240. The teacher itself runs as a reference
# (as the person teacher when it teaches).
PERSON_PLAN: Final[dict[str, tuple[tuple[str, ...], tuple[int, ...]]]] = {
    "exp1": (
        ("ebn-expert-1", "ebn-mdlp-1", "tree-expert", "teacher"),
        (EXP1_TABLE_COUNTS[0], EXP1_TABLE_COUNTS[-1]),
    ),
    "exp3": (("combined-tuned",), (EXP1_DEMONSTRATION_COUNTS[-1],)),
    "exp5": (("ebn-mdlp-1",), (EXP5_HEADLINE_COUNT,)),
}


def variant(experiment: str, name: str) -> Variant:
    """The variant of an experiment by name."""
    for candidate in VARIANTS[experiment]:
        if candidate.name == name:
            return candidate
    raise PlanError(f"{experiment} has no variant {name!r}")


def training_sizes(experiment: str, settings: Settings) -> tuple[int, ...]:
    """The training sizes of an experiment's learning curve (the largest alone for exp3/exp4)."""
    if experiment == "exp1":
        return (30, 90) if settings.quick else tuple(EXP1_DEMONSTRATION_COUNTS)
    if experiment == "exp2":
        return (20, 40) if settings.quick else EXP2_DEMONSTRATION_COUNTS
    if experiment in ("exp3", "exp4"):
        return (90,) if settings.quick else (EXP1_DEMONSTRATION_COUNTS[-1],)
    if experiment == "exp5":
        return (30, 60) if settings.quick else EXP5_DEMONSTRATION_COUNTS
    if experiment in ("exp6", "exp7"):
        return (60,) if settings.quick else (EXP5_HEADLINE_COUNT,)
    raise PlanError(f"unknown experiment {experiment!r}; expected one of {', '.join(EXPERIMENTS)}")


def exp2_size_for_combination(settings: Settings) -> int:
    """How many avoidance demonstrations the network of experiment 3 learns from."""
    return 40 if settings.quick else EXP2_TRAIN_DEMONSTRATIONS


def _sizes_of(variant_: Variant, experiment: str, settings: Settings) -> tuple[int, ...]:
    sizes = training_sizes(experiment, settings)
    if not variant_.learns:
        return (0,)
    if variant_.sizes == "largest":
        return (sizes[-1],)
    if variant_.sizes == "smallest":
        return sizes[:1] if settings.quick else sizes[:2]
    if variant_.sizes == "headline":
        return (sizes[-1],) if settings.quick else (EXP5_HEADLINE_COUNT,)
    if variant_.sizes == "table" and experiment == "exp1" and not settings.quick:
        return tuple(EXP1_TABLE_COUNTS)
    if variant_.sizes == "ends" and experiment == "exp1" and not settings.quick:
        return (EXP1_TABLE_COUNTS[0], EXP1_TABLE_COUNTS[-1])
    return sizes


def jobs(experiment: str, settings: Settings) -> list[Job]:
    """Every job of one experiment, in a fixed order."""
    if experiment not in VARIANTS:
        raise PlanError(f"unknown experiment {experiment!r}; expected one of {', '.join(EXPERIMENTS)}")
    planned = []
    person: tuple[tuple[str, ...], tuple[int, ...]] | None = None
    if settings.person_plan:
        if experiment not in PERSON_PLAN:
            raise PlanError(
                f"{experiment} has no person-teacher runs (--teacher person and --reaction run "
                f"{', '.join(PERSON_PLAN)})"
            )
        person = PERSON_PLAN[experiment]
    for variant_ in VARIANTS[experiment]:
        if person is not None and variant_.name not in person[0]:
            continue
        for size in _sizes_of(variant_, experiment, settings):
            if person is not None and variant_.learns and size not in person[1] and not settings.quick:
                continue
            for seed in settings.training_seeds():
                planned.append(Job(experiment, variant_.name, size, seed))
    return planned


def conditions(experiment: str, settings: Settings) -> tuple[tuple[str, float, int], ...]:
    """The test conditions of an experiment as (label, noise ratio, obstacle count)."""
    if experiment == "exp3":
        counts = (6, 10) if settings.quick else EXP3_OBSTACLE_COUNTS
        return tuple((f"{count} obstacles", 0.0, count) for count in counts)
    if experiment == "exp4":
        ratios = (0.0, 0.15) if settings.quick else NOISE_RATIOS
        return tuple((f"noise {ratio:g}", ratio, 0) for ratio in ratios)
    if experiment == "exp6":
        return tuple((f"{count} obstacles", 0.0, count) for count in STRIKER_OBSTACLE_COUNTS)
    if experiment == "exp7":
        levels: tuple[float, ...] = (0.0, 0.15) if settings.quick else STRIKER_NOISE_RATIOS
        return tuple((f"noise {ratio:g}", ratio, 0) for ratio in levels)
    return (("", 0.0, 0),)


def test_count(experiment: str, settings: Settings) -> int:
    """Test situations per set: the paper's 100 (or the extended 500); experiment 3 has 300."""
    if experiment == "exp3" and not settings.quick:
        return EXP3_SITUATIONS
    return settings.tests
