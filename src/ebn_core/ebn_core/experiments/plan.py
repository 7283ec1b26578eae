"""What each experiment runs: its behaviours (variants), training sizes, seeds and test conditions.

A :class:`Job` is the unit of work and of parallelism: one behaviour, learned from one training
set (a training size and a teacher seed), executed on every test situation of its experiment under
every test condition (obstacle count, noise ratio). A job is self-contained and seeded, so the
results do not depend on how many processes run the jobs or in which order.

The experiments are their worlds' (:func:`ebn_core.worlds.registry.experiments`); what each runs
is its world's experiment suite (:mod:`ebn_core.experiments.suites`: the paper's in
:mod:`ebn_core.experiments.paper`, the striker's in :mod:`ebn_core.experiments.striker`). The
functions here answer for any experiment by asking its suite.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Final

from ebn_core.worlds.protocol import EXP1_DEMONSTRATION_COUNTS, EXP1_TABLE_COUNTS
from ebn_core.worlds.striker.protocol import EXP5_HEADLINE_COUNT
from ebn_core.worlds.teacher import SCRIPTED_TEACHER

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


Condition = tuple[str, float, int]  # (label, noise ratio, obstacle count)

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


def experiment_names() -> tuple[str, ...]:
    """Every experiment of every registered world, in order (exp1 .. exp7 first)."""
    from ebn_core.worlds.registry import experiments

    return experiments()


def variants(experiment: str) -> tuple[Variant, ...]:
    """The behaviours of an experiment, in the plan's order."""
    from ebn_core.experiments.suites import suite_of

    return suite_of(experiment).variants[experiment]


def variant(experiment: str, name: str) -> Variant:
    """The variant of an experiment by name."""
    for candidate in variants(experiment):
        if candidate.name == name:
            return candidate
    raise PlanError(f"{experiment} has no variant {name!r}")


def training_sizes(experiment: str, settings: Settings) -> tuple[int, ...]:
    """The training sizes of an experiment's learning curve (the largest alone for exp3/exp4)."""
    from ebn_core.experiments.suites import suite_of

    return suite_of(experiment).training_sizes(experiment, settings)


def conditions(experiment: str, settings: Settings) -> tuple[Condition, ...]:
    """The test conditions of an experiment as (label, noise ratio, obstacle count)."""
    from ebn_core.experiments.suites import suite_of

    return suite_of(experiment).conditions(experiment, settings)


def jobs(experiment: str, settings: Settings) -> list[Job]:
    """Every job of one experiment, in a fixed order (only :data:`PERSON_PLAN`'s in a person run)."""
    from ebn_core.experiments.suites import suite_of

    planned = suite_of(experiment).jobs(experiment, settings)
    if not settings.person_plan:
        return planned
    if experiment not in PERSON_PLAN:
        raise PlanError(
            f"{experiment} has no person-teacher runs (--teacher person and --reaction run "
            f"{', '.join(PERSON_PLAN)})"
        )
    names, sizes = PERSON_PLAN[experiment]
    return [
        job
        for job in planned
        if job.variant in names
        and (not variant(experiment, job.variant).learns or job.training_size in sizes or settings.quick)
    ]
