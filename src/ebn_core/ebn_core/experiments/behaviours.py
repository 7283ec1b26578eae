"""The behaviours the experiments execute, built from the teacher's demonstrations.

Demonstrations are recorded in process (``paper.record_demonstrations``, no ROS: each step's
percepts the paper's skill file's reading of what the world perceives) once per
(experiment, teacher seed, resources) and process, at the experiment's largest training size;
a training size n uses the first n of them (the generators interleave the situations so that a
prefix is a fair subset). Learned networks are cached per process as well, since experiments 3
and 4 reuse experiment 1's.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, Final

from ebn_core.ebn.network import Literal, Network, Proposition, Trapezoid
from ebn_core.experiments.plan import Job, Settings, training_sizes, variant
from ebn_core.worlds.demonstration import Demonstration, Situation
from ebn_core.worlds.protocol import EXP2_TRAIN_DEMONSTRATIONS, EXP3_IMPORTANCE

# The scripted teacher acting as a test behaviour is seeded apart from the teachers that
# recorded the training sets: base seed TEST_TEACHER_BASE + training seed, then per situation.
TEST_TEACHER_BASE: Final = 10_000
GOALS_OF: Final = {"exp1": "go_to_ball", "exp2": "avoid_obstacle"}
# Experiment 3's tuning of the combined network (measured: see docs/results.md).
OBSTACLE_FAR: Final = "no_obstacle_near"  # not "obstacle_far": the expert file names an interval so
GO_TO_BALL_RELEVANT_GAP_MM: Final = (480.0, 580.0)
COMBINED_INERTIA: Final = 0.8


def exp2_size_for_combination(settings: Settings) -> int:
    """How many avoidance demonstrations the network of experiment 3 learns from."""
    return 40 if settings.quick else EXP2_TRAIN_DEMONSTRATIONS


@dataclass
class Behaviour:
    """A behaviour ready to run: a fresh or reset policy per test situation, and facts about it."""

    make_policy: Callable[[Situation], Any]
    resources: int = 1
    info: dict[str, float] = field(default_factory=dict)


_DEMONSTRATIONS: dict[tuple[str, int, int, str], list[Demonstration]] = {}
_LEARNED: dict[tuple[Any, ...], Any] = {}


def demonstrations(
    experiment: str, count: int, seed: int, resources: int, settings: Settings
) -> list[Demonstration]:
    """The first ``count`` demonstrations of the teacher with ``seed`` on a training set (the
    settings' teacher: the scripted one, or the person teacher)."""
    from ebn_core.experiments.paper import record_demonstrations

    key = (experiment, seed, resources, settings.teacher)
    cached = _DEMONSTRATIONS.get(key)
    if cached is None or len(cached) < count:
        largest = max(count, training_sizes(experiment, settings)[-1])
        if experiment == "exp2":
            largest = max(largest, exp2_size_for_combination(settings))
        cached = list(
            record_demonstrations(experiment, largest, seed, resources=resources, teacher=settings.teacher)
        )
        _DEMONSTRATIONS[key] = cached
    return cached[:count]


def same_policy(policy: Any) -> Callable[[Situation], Any]:
    """A policy factory that resets and reuses one policy object."""

    def make(situation: Situation) -> Any:
        reset = getattr(policy, "reset", None)
        if reset is not None:
            reset(situation)
        return policy

    return make


def network_info(network: Network) -> dict[str, float]:
    """Modules, propositions and links of a network."""
    from ebn_core.ebn.links import link_counts

    return {
        "modules": float(len(network.modules)),
        "propositions": float(len(network.propositions)),
        "links": float(sum(link_counts(network).values())),
    }


def learn(
    training_experiment: str,
    method: str,
    discretization: str,
    resources: int,
    size: int,
    seed: int,
    settings: Settings,
) -> Any:
    """Learn (or reuse) the result of the learner on a training set; cached per process.

    Returns (result, seconds, facts of the reaction estimate: :func:`reaction_info`).
    """
    key = (
        training_experiment,
        method,
        discretization,
        resources,
        size,
        seed,
        settings.quick,
        settings.teacher,
        settings.reaction,
    )
    if key in _LEARNED:
        return _LEARNED[key]
    from ebn_core.learning.learner import Learner

    training = demonstrations(training_experiment, size, seed, resources, settings)
    start = time.perf_counter()
    learner = Learner(
        goals=GOALS_OF[training_experiment],
        discretization=discretization,
        method=method,
        resources=resources,
        seed=seed,
        **reaction_option(settings.reaction),
    )
    result = learner.fit(training)
    elapsed = time.perf_counter() - start
    _LEARNED[key] = (result, elapsed, reaction_info(result, training))
    return _LEARNED[key]


def reaction_option(reaction: str) -> dict[str, Any]:
    """The learner's ``reaction`` keyword for a run's setting (none for ``0``: today's pairing)."""
    return {} if reaction == "0" else {"reaction": reaction}


def reaction_info(result: Any, training: list[Demonstration]) -> dict[str, float]:
    """How the learner's per-demonstration reaction estimate compares with the truth.

    The truth is the person teacher's d in each demonstration's metadata (``reaction_steps``),
    0 for the scripted teacher (it answers the very state it is shown). Empty when the learner
    estimated nothing (``reaction`` 0).
    """
    from ebn_core.worlds.teacher import REACTION_STEPS_KEY

    stats = getattr(result, "stats", None)
    reaction = stats.get("reaction") if isinstance(stats, dict) else None
    steps = getattr(reaction, "steps", None)
    if reaction is None or not getattr(reaction, "estimated", False) or steps is None:
        return {}
    truth = [int(d.metadata.get(REACTION_STEPS_KEY, "0")) for d in training]
    if len(steps) != len(truth):
        return {}
    return {
        "reaction_demonstrations": float(len(truth)),
        "reaction_correct": float(sum(int(e) == t for e, t in zip(steps, truth, strict=True))),
        "reaction_folder": float(getattr(reaction, "folder", float("nan"))),
    }


def add_reaction_info(*infos: dict[str, float]) -> dict[str, float]:
    """The reaction facts of the fits a behaviour joins (experiment 3: two), pooled."""
    pooled: dict[str, float] = {}
    for info in infos:
        for key in ("reaction_demonstrations", "reaction_correct"):
            if key in info:
                pooled[key] = pooled.get(key, 0.0) + info[key]
        if "reaction_folder" in info:
            pooled.setdefault("reaction_folder", info["reaction_folder"])
    return pooled


def _network_policy(network: Network) -> Any:
    from ebn_core.ebn.policy import NetworkPolicy

    return NetworkPolicy(network)


def _teacher_factory(seed: int, kind: str = "scripted") -> Callable[[Situation], Any]:
    from ebn_core.worlds.teacher import make_teacher, teacher_seed

    def make(situation: Situation) -> Any:
        return make_teacher(
            kind, seed=teacher_seed(TEST_TEACHER_BASE + seed, situation.index), skill=situation.skill
        )

    return make


def build_behaviour(job: Job, settings: Settings) -> Behaviour:
    """The behaviour of a job, learned from its training set."""
    spec = variant(job.experiment, job.variant)
    training_experiment = "exp2" if job.experiment == "exp2" else "exp1"
    if spec.kind == "teacher":
        return Behaviour(_teacher_factory(job.training_seed, settings.teacher))
    if spec.kind == "chaser":
        from ebn_core.learning.baselines import BallChaser

        return Behaviour(same_policy(BallChaser()))
    if spec.kind in ("knn", "mlp"):
        from ebn_core.learning.baselines import fit_knn, fit_mlp

        training = demonstrations(training_experiment, job.training_size, job.training_seed, 1, settings)
        start = time.perf_counter()
        policy = fit_knn(training) if spec.kind == "knn" else fit_mlp(training, seed=job.training_seed)
        return Behaviour(same_policy(policy), info={"learn_time_s": time.perf_counter() - start})
    if spec.kind == "combined":
        return _combined(job, settings)
    method = "trivial" if spec.kind == "trivial" else "tree"
    result, elapsed, reaction = learn(
        training_experiment,
        method,
        spec.discretization,
        spec.resources,
        job.training_size,
        job.training_seed,
        settings,
    )
    if spec.kind == "tree":
        from ebn_core.learning.tree import TreePolicy

        tree_policy = TreePolicy(result.tree)
        info = {"learn_time_s": elapsed, "modules": float(len(result.network.modules)), **reaction}
        return Behaviour(same_policy(tree_policy), resources=1, info=info)
    info = {**network_info(result.network), "learn_time_s": elapsed, **reaction}
    return Behaviour(same_policy(_network_policy(result.network)), resources=spec.resources, info=info)


def _combined(job: Job, settings: Settings) -> Behaviour:
    from ebn_core.ebn.combine import combine_networks

    spec = variant(job.experiment, job.variant)
    go_to_ball, first, first_reaction = learn(
        "exp1", "tree", spec.discretization, 1, job.training_size, job.training_seed, settings
    )
    avoid, second, second_reaction = learn(
        "exp2",
        "tree",
        spec.discretization,
        1,
        exp2_size_for_combination(settings),
        job.training_seed,
        settings,
    )
    start = time.perf_counter()
    network = combine_networks(go_to_ball.network, avoid.network, importance=dict(EXP3_IMPORTANCE))
    network = tune_combination(network, spec.tuning)
    elapsed = first + second + time.perf_counter() - start
    reaction = add_reaction_info(first_reaction, second_reaction)
    info = {**network_info(network), "learn_time_s": elapsed, **reaction}
    return Behaviour(same_policy(_network_policy(network)), info=info)


def tune_combination(network: Network, tuning: tuple[str, ...]) -> Network:
    """Experiment 3's changes to the combined network, within the paper's framework.

    - ``relevance``: the go-to-ball goal gets the relevance condition "no obstacle near"
      (obstacle gap at least :data:`GO_TO_BALL_RELEVANT_GAP_MM`, a soft edge from 480 to 580 mm,
      just above the band in which the avoidance goal fades out). Without it both goals pull at
      once while an obstacle is 400-500 mm away and the robot dithers between the two turns.
    - ``inertia``: beta (inertia of activation, a parameter of Pi) = :data:`COMBINED_INERTIA`,
      which gives the selection the hysteresis that a turn, which leaves the gap as it is, cannot.
    """
    unknown = set(tuning) - {"relevance", "inertia"}
    if unknown:
        raise ValueError(f"unknown tuning {sorted(unknown)}; expected relevance and/or inertia")
    if "relevance" in tuning:
        low, high = GO_TO_BALL_RELEVANT_GAP_MM
        far = Proposition(
            OBSTACLE_FAR,
            Trapezoid("obstacle.distance", low, high, math.inf, math.inf),
            f"no obstacle within {low:g}-{high:g} mm (gap): the go-to-ball goal is relevant",
        )
        goals = tuple(
            dataclasses.replace(goal, relevance=(*goal.relevance, Literal(OBSTACLE_FAR)))
            if goal.name == "go_to_ball"
            else goal
            for goal in network.goals
        )
        network = dataclasses.replace(network, propositions=(*network.propositions, far), goals=goals)
    if "inertia" in tuning:
        parameters = dataclasses.replace(network.parameters, beta=COMBINED_INERTIA)
        network = dataclasses.replace(network, parameters=parameters)
    return network


def clear_caches() -> None:
    """Forget the cached demonstrations and learned networks (tests)."""
    _DEMONSTRATIONS.clear()
    _LEARNED.clear()
