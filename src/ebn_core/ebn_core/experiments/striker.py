"""Experiments 5-7 (PROTOCOL_STRIKER.md): the striker in the MuJoCo world, in process.

Jobs, rows, summaries and files are the paper's (:mod:`ebn_core.experiments.runner`); what
differs is the world (:mod:`ebn_core.worlds.striker`), the training sets (the striker's teacher on
its 1000 training situations, the avoidance skill's on its own), the skills (shipped skill files
``striker``, ``striker_obstacles``, ``striker_avoid``: their percepts, derived percepts and goals)
and the test sets (the first 100 test situations per learning-curve point, all 300 at the
headline size of 240 demonstrations and in experiment 6).

A learned behaviour reads its percepts by name: :class:`ByName` picks (and derives) the columns it
was learned on from the world's percepts, so a network learned without obstacles runs among them.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import replace
from functools import partial
from typing import TYPE_CHECKING, Any, Final

import numpy as np
import numpy.typing as npt

from ebn_core.experiments.behaviours import TEST_TEACHER_BASE, Behaviour, same_policy
from ebn_core.experiments.plan import Condition, Job, Settings, Variant, variant
from ebn_core.experiments.suites import ExperimentSuite
from ebn_core.experiments.trials import JobResult, TestSet, evaluate, quiet_worker
from ebn_core.worlds.demonstration import Demonstration, Situation
from ebn_core.worlds.striker.protocol import (
    CURVE_TEST_SITUATIONS,
    EXP5_DEMONSTRATION_COUNTS,
    EXP5_HEADLINE_COUNT,
    NOISE_RATIOS,
    OBSTACLE_COUNTS,
    STRIKER,
    STRIKER_AVOID,
    TEST_SITUATIONS,
)

if TYPE_CHECKING:
    from ebn_core.ebn.network import Network
    from ebn_core.skills.filters import PerceptFilters
    from ebn_core.skills.model import Skill
    from ebn_core.worlds.actions import Command

# Exp. 7 runs on noisy percepts: its skill filters the ball's and the goal's point over the steps;
# exp. 5 and 6 (no noise) read them as they are (the filter lags and costs there: docs/striker.md).
SKILL_OF: Final = {"exp5": "striker", "exp6": "striker", "exp7": "striker_filtered"}
AVOID_SKILL: Final = "striker_avoid"
EXPERT_FILE: Final = "striker_expert"
COMBINED_IMPORTANCE: Final = {"avoid_obstacle": 1.0, "score": 0.6}  # as the paper's experiment 3
# data/combine/exp6.yaml (one resource) and exp6_2.yaml (two), as ebn combine --tuning exp6
COMBINED_TUNING: Final = {1: "exp6", 2: "exp6_2"}

VARIANTS: Final[dict[str, tuple[Variant, ...]]] = {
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
        Variant("ebn-mdlp-1", "ebn", "EBN, F&I, 1 resource", discretization="mdlp"),
        Variant("ebn-mdlp-2", "ebn", "EBN, F&I, 2 resources", discretization="mdlp", resources=2),
        Variant("tree-mdlp", "tree", "decision tree, F&I", discretization="mdlp"),
        Variant("ebn-expert-1", "ebn", "EBN, expert, 1 resource", discretization="expert"),
        Variant("ebn-expert-2", "ebn", "EBN, expert, 2 resources", discretization="expert", resources=2),
        Variant("tree-expert", "tree", "decision tree, expert", discretization="expert"),
        Variant("knn", "knn", "kNN cloning", sizes="headline"),
        Variant("mlp", "mlp", "MLP cloning", sizes="headline"),
        Variant("trivial", "trivial", "trivial network, F&I", discretization="mdlp", sizes="smallest"),
        Variant("teacher", "teacher", "teacher, 1 resource"),
        Variant("teacher-2", "teacher", "teacher, 2 resources", resources=2),
    ),
    # Exp. 6 with one and with two resources: with one, turning away leaves the gap as it is (the
    # combination turns away only from an obstacle at hand, data/combine/exp6.yaml); with two it
    # walks round (the calibration's teacher reached 80 % at 5 obstacles only so; the striker's
    # goals let go while its straight walk would hit an obstacle, exp6_2.yaml; docs/striker.md).
    "exp6": (
        Variant("striker-alone", "ebn", "striker network alone", discretization="mdlp"),
        Variant("combined", "combined", "striker + avoidance (ebn combine)", discretization="mdlp"),
        Variant("striker-alone-2", "ebn", "striker alone, 2 resources", discretization="mdlp", resources=2),
        Variant(
            "combined-2", "combined", "striker + avoidance, 2 resources", discretization="mdlp", resources=2
        ),
        Variant("teacher", "teacher", "teacher (both rules, avoidance first)"),
        Variant("teacher-2", "teacher", "teacher, 2 resources (walks round)", resources=2),
    ),
    "exp7": (
        Variant("ebn", "ebn", "EBN, F&I", discretization="mdlp"),
        Variant("tree", "tree", "decision tree, F&I", discretization="mdlp"),
        Variant("knn", "knn", "kNN cloning"),
        Variant("mlp", "mlp", "MLP cloning"),
        Variant("teacher", "teacher", "teacher on noisy percepts"),
    ),
}

_SKILLS: dict[str, Any] = {}
_DEMONSTRATIONS: dict[tuple[str, int, int, str], list[Demonstration]] = {}
_LEARNED: dict[tuple[Any, ...], Any] = {}
# Who teaches and the learner's reaction option in this process (the run's Settings: the scripted
# teacher and reaction 0 unless the run is the person teacher's, PERSON_PLAN); set by use_teaching
# before the training sets are recorded and the networks learned, and part of the caches' keys.
_TEACHING: dict[str, str] = {"teacher": "scripted", "reaction": "0"}


def use_teaching(settings: Settings) -> None:
    """Record and learn as the run's settings say (teacher, reaction) in this process."""
    _TEACHING["teacher"] = settings.teacher
    _TEACHING["reaction"] = settings.reaction


def _set_key(skill_name: str, seed: int, resources: int) -> tuple[str, int, int, str]:
    return (skill_name, seed, resources, _TEACHING["teacher"])


def use_skill(name: str, replacement: Skill | None) -> None:
    """Learn ``name`` from ``replacement`` in this process from now on (a variant of the shipped
    file: other goals, say), or from the shipped file again with None; the fits learned so far are
    forgotten (they are the other skill's)."""
    _SKILLS.pop(name, None)
    if replacement is not None:
        _SKILLS[name] = replacement
    _LEARNED.clear()


def clear_caches() -> None:
    """Forget this process's training sets and fits (the next run records and learns afresh)."""
    _DEMONSTRATIONS.clear()
    _LEARNED.clear()


def skill(name: str) -> Skill:
    """A shipped striker skill file (cached per process)."""
    if name not in _SKILLS:
        from ebn_core.skills.skill_file import load_skill

        _SKILLS[name] = load_skill(name)
    found: Skill = _SKILLS[name]
    return found


def _operation(name: str, angles: str, by: float) -> Callable[[list[float]], float]:
    # The skill files' fixed operations, as the skill reader computes them.
    from ebn_core.skills.steps import derived_operation

    return derived_operation(name, angles, by)


class Columns:
    """From a world's percept vector (its names) to a skill's (its read and derived percepts).

    The derived percepts are computed by the skill files' operations in their order; the two of
    one beyond point (``beyond_distance`` and ``beyond_bearing`` of the same inputs and ``by``)
    share one :func:`~ebn_core.skills.steps.beyond_point` call, which gives both (the same
    numbers as one call each; tests/core/experiments checks against the operations one by one).
    """

    def __init__(self, world_names: Sequence[str], target: Skill) -> None:
        from ebn_core.skills.steps import beyond_point

        self.names = target.percept_names
        read = [p.name for p in target.percepts]
        absent: dict[str, float | None] = {p.name: p.absent for p in target.percepts}
        self._picks: list[tuple[int, float]] = []
        for name in read:
            if name in world_names:
                self._picks.append((list(world_names).index(name), math.nan))
            elif (fill := absent[name]) is not None:
                self._picks.append((-1, float(fill)))  # e.g. no obstacle: 5000 mm, 0 deg
            else:
                raise ValueError(f"skill {target.name}: the world has no percept {name!r}")
        self._ranges = [(k, p.low, p.high) for k, p in enumerate(target.percepts)]
        index = {name: k for k, name in enumerate(self.names)}
        self._derived = [
            (_operation(d.operation, d.angles, d.by), [index[i] for i in d.inputs]) for d in target.derived
        ]
        # (operation, inputs, None) or (None, inputs, (point, part)): a point's two parts are
        # computed once per row, by beyond_point(inputs, by, degrees)
        points: dict[tuple[Any, ...], int] = {}
        self._steps: list[tuple[Any, list[int], tuple[int, int] | None]] = []
        self._points: list[tuple[float, bool]] = []
        for d, (operation, inputs) in zip(target.derived, self._derived, strict=True):
            if d.operation in ("beyond_distance", "beyond_bearing"):
                key = (tuple(inputs), d.by, d.degrees)
                if key not in points:
                    points[key] = len(self._points)
                    self._points.append((d.by, d.degrees))
                part = 0 if d.operation == "beyond_distance" else 1
                self._steps.append((None, inputs, (points[key], part)))
            else:
                self._steps.append((operation, inputs, None))
        self._beyond_point = beyond_point
        # the skill's temporal filters (skills.filters): state over an episode, fed step by step
        self.filters: PerceptFilters | None = None
        if target.filters:
            from ebn_core.skills.filters import PerceptFilters

            self.filters = PerceptFilters(target, self.names)

    def reset(self) -> None:
        """The next row starts an episode (the filters forget)."""
        if self.filters is not None:
            self.filters.reset()

    def command(self, command: Command) -> None:
        """What the robot was sent after the last row (moves the filters' points)."""
        if self.filters is not None:
            self.filters.command(command)

    def state(self) -> bytes:
        """The filters' state (b"" without filters)."""
        return b"" if self.filters is None else self.filters.state()

    def values(self, values: Sequence[float]) -> list[float]:
        """One vector in the skill's order, from the world's as plain floats (a tuple or list; the
        next step of an episode, with filters)."""
        out = [values[k] if k >= 0 else fill for k, fill in self._picks]
        for k, low, high in self._ranges:  # an implausible value is missing (skills.steps' reader)
            if not low <= out[k] <= high and math.isfinite(out[k]):
                out[k] = math.nan
        if self.filters is not None:
            self.filters.apply(out)
        found: list[tuple[float, float] | None] = [None] * len(self._points)
        for operation, inputs, point in self._steps:
            if point is None:
                out.append(operation([out[i] for i in inputs]))
                continue
            which, part = point
            pair = found[which]
            if pair is None:
                by, degrees = self._points[which]
                pair = found[which] = self._beyond_point([out[i] for i in inputs], by, degrees)
            out.append(pair[part])
        return out

    def row(self, values: npt.NDArray[np.float64] | Sequence[float]) -> npt.NDArray[np.float64]:
        """One vector in the skill's order (from an array or a tuple of the world's percepts; the
        next step of an episode, with filters)."""
        plain = values.tolist() if isinstance(values, np.ndarray) else values
        return np.array(self.values(plain), dtype=np.float64)

    def row_by_operation(self, values: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
        """:meth:`row` with every derived percept by its own operation (the reference for tests)."""
        out = [float(values[k]) if k >= 0 else fill for k, fill in self._picks]
        if self.filters is not None:
            self.filters.apply(out)
        for operation, inputs in self._derived:
            out.append(operation([out[i] for i in inputs]))
        return np.array(out, dtype=np.float64)

    def demonstration(self, demonstration: Demonstration) -> Demonstration:
        """A demonstration with the skill's percept columns (filtered along it with its commands)."""
        self.reset()
        rows = []
        for t, values in enumerate(demonstration.percepts.tolist()):
            if t > 0 and self.filters is not None:
                self.command(demonstration.commands[t - 1])
            rows.append(self.values(values))
        self.reset()
        percepts = np.array(rows, dtype=np.float64).reshape(len(demonstration.percepts), len(self.names))
        return replace(demonstration, percepts=percepts, percept_names=self.names)


class ByName:
    """A learned policy fed the columns it was learned on.

    ``stateless``: the policy is a pure function of its percepts (a tree, kNN, an MLP), so its
    settled state is empty; otherwise it is the policy's own ``settled_state()`` (or none).
    It takes the world's percepts as an array or, in the striker's episodes, as the world's tuple
    (``takes_tuples``: no array per step before the skill's own is built).
    """

    takes_tuples = True

    def __init__(self, policy: Any, columns: Columns, *, stateless: bool = False) -> None:
        self.policy = policy
        self.columns = columns
        self.stateless = stateless

    def settled_state(self) -> bytes | None:
        """What decides the policy's next command besides its percepts (b"" for none; None: unknown):
        the policy's own state and the skill's filters'."""
        if self.stateless:
            return self.columns.state()
        state = getattr(self.policy, "settled_state", None)
        if state is None:
            return None
        own: bytes | None = state()
        return None if own is None else own + self.columns.state()

    def reset(self, situation: Situation | None = None) -> None:
        self.columns.reset()
        reset = getattr(self.policy, "reset", None)
        if reset is not None:
            reset(situation)

    def __call__(self, percepts: npt.NDArray[np.float64] | Sequence[float]) -> Any:
        command = self.policy(self.columns.row(percepts))
        if self.columns.filters is not None:
            self.columns.command(command)
        return command


def training_sizes(experiment: str, settings: Settings) -> tuple[int, ...]:
    """Exp. 5: the protocol's curve (30-480); exp. 6 and 7: the headline 240."""
    if experiment == "exp5":
        return (30, 60) if settings.quick else EXP5_DEMONSTRATION_COUNTS
    return (60,) if settings.quick else (EXP5_HEADLINE_COUNT,)


def test_count(experiment: str, size: int, settings: Settings) -> int:
    """100 test situations per learning-curve point, 300 at the headline size and in exp. 6."""
    if settings.quick:
        return settings.tests
    if experiment == "exp6" or (experiment == "exp5" and size in (0, EXP5_HEADLINE_COUNT)):
        return TEST_SITUATIONS
    return CURVE_TEST_SITUATIONS


def recorded_as(skill_name: str) -> str:
    """The training set a skill learns from: its teacher's (the striker's skills share one)."""
    return AVOID_SKILL if skill_name == AVOID_SKILL else "striker"


def demonstrations(skill_name: str, count: int, seed: int, resources: int) -> list[Demonstration]:
    """The first ``count`` teacher demonstrations of a skill's training set (cached per process)."""
    from ebn_core.worlds.striker.episode import record_striker_demonstrations

    key = _set_key(recorded_as(skill_name), seed, resources)
    cached = _DEMONSTRATIONS.get(key, [])
    if len(cached) < count:
        world_skill = STRIKER_AVOID if skill_name == AVOID_SKILL else STRIKER
        more = record_striker_demonstrations(
            count, seed, resources, skill=world_skill, start=len(cached), teacher=_TEACHING["teacher"]
        )
        cached = [*cached, *more]
        _DEMONSTRATIONS[key] = cached
    return cached[:count]


CLONING: Final = ("knn", "mlp")  # behaviour cloning on the striker's four raw percepts


def learn_fit(skill_name: str, method: str, discretization: str, resources: int, size: int, seed: int) -> Any:
    """(learned result, seconds it took, None) of one fit (cached per process).

    ``method`` ``tree`` or ``trivial`` learns a network (a :class:`~ebn_core.learning.learner.Learner`
    result); ``knn`` or ``mlp`` a cloning policy (seeded by ``seed``), fitted once for every job
    and condition that runs it (an MLP at 240 demonstrations takes ~25 CPU s; experiment 7 runs
    it under five noise levels, experiment 5 at the same size and seed).
    """
    key = (skill_name, method, discretization, resources, size, seed)
    if _fit_key(key) in _LEARNED:
        return _LEARNED[_fit_key(key)]
    if method in CLONING:
        return _fit_cloning(key)
    from ebn_core.learning.discretize import load_discretization
    from ebn_core.learning.learner import Learner
    from ebn_core.worlds.striker.percepts import percept_names

    target = skill(skill_name)
    world_names = percept_names(skill_name == AVOID_SKILL)
    columns = Columns(world_names, target)
    training = [columns.demonstration(d) for d in demonstrations(skill_name, size, seed, resources)]
    chosen: Any = discretization
    if discretization == "expert":
        # one file for all three skills: it also cuts the obstacle's percepts, which only the
        # avoidance skill reads
        every = skill(AVOID_SKILL).percept_names
        found = load_discretization(striker_expert_path(), percept_names=every)
        kept = tuple(entry for entry in found.percepts if entry.percept in target.percept_names)
        chosen = replace(found, percepts=kept)
    from ebn_core.experiments.behaviours import reaction_info, reaction_option

    start = time.perf_counter()
    result = Learner(
        goals=target.goals,
        discretization=chosen,
        method=method,
        resources=resources,
        seed=seed,
        skill=target,
        **reaction_option(_TEACHING["reaction"]),
    ).fit(training)
    _LEARNED[_fit_key(key)] = (result, time.perf_counter() - start, reaction_info(result, training))
    return _LEARNED[_fit_key(key)]


def _fit_key(key: tuple[Any, ...]) -> tuple[Any, ...]:
    """A fit's cache key: its :data:`FitKey` and who taught it, with which reaction option."""
    return (*key, _TEACHING["teacher"], _TEACHING["reaction"])


def _fit_cloning(key: tuple[str, str, str, int, int, int]) -> Any:
    from ebn_core.learning.baselines import fit_knn, fit_mlp
    from ebn_core.worlds.striker.protocol import STRIKER_PERCEPTS

    skill_name, method, _, resources, size, seed = key
    base = Columns(STRIKER_PERCEPTS, skill(skill_name))
    training = [base.demonstration(d) for d in demonstrations(skill_name, size, seed, resources)]
    start = time.perf_counter()
    policy = fit_knn(training) if method == "knn" else fit_mlp(training, seed=seed)
    _LEARNED[_fit_key(key)] = (policy, time.perf_counter() - start, None)
    return _LEARNED[_fit_key(key)]


# ----- preparation: the training sets and the fits, done once per run before the test episodes

RECORDING_CHUNK: Final = 40  # demonstrations per recording task (each is independent and seeded)
FitKey = tuple[str, str, str, int, int, int]  # skill, method, discretization, resources, size, seed


def fits_of(job: Job) -> list[FitKey]:
    """The networks (and trees) and cloning policies a striker job learns, as keys of :func:`_learn`."""
    spec = variant(job.experiment, job.variant)
    size, seed = job.training_size, job.training_seed
    if spec.kind == "teacher":
        return []
    learner_skill = SKILL_OF[job.experiment]
    if spec.kind in CLONING:
        return [(learner_skill, spec.kind, "", 1, size, seed)]
    if spec.kind == "combined":
        from ebn_core.worlds.striker.protocol import AVOID_TRAIN_DEMONSTRATIONS

        avoid_count = 60 if size < EXP5_HEADLINE_COUNT else AVOID_TRAIN_DEMONSTRATIONS
        return [
            (learner_skill, "tree", spec.discretization, spec.resources, size, seed),
            (AVOID_SKILL, "tree", spec.discretization, spec.resources, avoid_count, seed),
        ]
    method = "trivial" if spec.kind == "trivial" else "tree"
    return [(learner_skill, method, spec.discretization, spec.resources, size, seed)]


def recordings_of(job: Job) -> list[tuple[str, int, int, int]]:
    """The training sets a striker job reads: (skill, teacher seed, resources, how many)."""
    return [
        (recorded_as(skill_name), seed, resources, size)
        for skill_name, _, _, resources, size, seed in fits_of(job)
    ]


def recording_tasks(planned: Sequence[Job]) -> list[tuple[str, int, int, int, int]]:
    """Every training set the striker jobs read, in chunks: (skill, seed, resources, start, stop)."""
    largest: dict[tuple[str, int, int], int] = {}
    for job in planned:
        if job.experiment in VARIANTS:
            for skill_name, seed, resources, count in recordings_of(job):
                key = (skill_name, seed, resources)
                largest[key] = max(largest.get(key, 0), count)
    tasks = []
    for (skill_name, seed, resources), count in sorted(largest.items()):
        for start in range(0, count, RECORDING_CHUNK):
            tasks.append((skill_name, seed, resources, start, min(start + RECORDING_CHUNK, count)))
    return tasks


def record_task(
    task: tuple[str, int, int, int, int],
) -> tuple[tuple[str, int, int, int, int], list[Demonstration]]:
    """Record one chunk of a training set (in a worker): demonstrations start .. stop - 1."""
    from ebn_core.worlds.striker.episode import record_striker_demonstrations

    skill_name, seed, resources, start, stop = task
    world_skill = STRIKER_AVOID if skill_name == AVOID_SKILL else STRIKER
    recorded = record_striker_demonstrations(
        stop, seed, resources, skill=world_skill, start=start, teacher=_TEACHING["teacher"]
    )
    return task, recorded


def install_recordings(
    chunks: Sequence[tuple[tuple[str, int, int, int, int], list[Demonstration]]],
) -> None:
    """Put recorded chunks into this process's cache of training sets (they are prefixes)."""
    by_set: dict[tuple[str, int, int, str], list[tuple[int, list[Demonstration]]]] = {}
    for (skill_name, seed, resources, start, _), recorded in chunks:
        by_set.setdefault(_set_key(skill_name, seed, resources), []).append((start, recorded))
    for key, parts in by_set.items():
        ordered = [d for _, recorded in sorted(parts, key=lambda part: part[0]) for d in recorded]
        if len(ordered) > len(_DEMONSTRATIONS.get(key, [])):
            _DEMONSTRATIONS[key] = ordered


def fit_tasks(planned: Sequence[Job]) -> list[FitKey]:
    """Every fit the striker jobs need, each once."""
    keys = (key for job in planned if job.experiment in VARIANTS for key in fits_of(job))
    return list(dict.fromkeys(keys))


def fit_task(key: FitKey) -> tuple[FitKey, Any]:
    """Learn one fit (in a worker whose cache holds the training sets)."""
    return key, learn_fit(*key)


def install_fits(fits: Sequence[tuple[FitKey, Any]]) -> None:
    """Put learned fits into this process's cache."""
    for key, value in fits:
        _LEARNED.setdefault(_fit_key(key), value)


def striker_expert_path() -> str:
    """The striker's expert discretization file (shipped with ebn_core)."""
    from importlib import resources

    return str(resources.files("ebn_core") / "data" / "discretization" / f"{EXPERT_FILE}.yaml")


def build_behaviour(job: Job, settings: Settings, world_names: Sequence[str]) -> Behaviour:
    """The behaviour of a striker job (learned from its training set where it learns)."""
    from ebn_core.ebn.policy import NetworkPolicy
    from ebn_core.experiments.behaviours import network_info

    spec = variant(job.experiment, job.variant)
    if spec.kind == "teacher":
        from ebn_core.worlds.striker.teacher import make_striker_teacher
        from ebn_core.worlds.teacher import teacher_seed

        def make_teacher(situation: Situation) -> Any:
            return make_striker_teacher(
                settings.teacher,
                seed=teacher_seed(TEST_TEACHER_BASE + job.training_seed, situation.index),
                skill=situation.skill,
                resources=spec.resources,
            )

        return Behaviour(make_teacher, spec.resources)
    striker = skill(SKILL_OF[job.experiment])
    if spec.kind in CLONING:
        policy, elapsed, _ = learn_fit(
            SKILL_OF[job.experiment], spec.kind, "", 1, job.training_size, job.training_seed
        )
        columns = Columns(world_names, striker)
        return Behaviour(same_policy(ByName(policy, columns, stateless=True)), info={"learn_time_s": elapsed})
    if spec.kind == "combined":
        return _combined(job, world_names)
    method = "trivial" if spec.kind == "trivial" else "tree"
    result, elapsed, reaction = learn_fit(
        SKILL_OF[job.experiment],
        method,
        spec.discretization,
        spec.resources,
        job.training_size,
        job.training_seed,
    )
    columns = Columns(world_names, striker)
    if spec.kind == "tree":
        from ebn_core.learning.tree import TreePolicy

        info = {"learn_time_s": elapsed, "modules": float(len(result.network.modules)), **reaction}
        return Behaviour(same_policy(ByName(TreePolicy(result.tree), columns, stateless=True)), 1, info)
    info = {**network_info(result.network), "learn_time_s": elapsed, **reaction}
    return Behaviour(same_policy(ByName(NetworkPolicy(result.network), columns)), spec.resources, info)


def combined_network(striker: Network, avoid: Network) -> Network:
    """The striker's and its avoidance skill's networks joined (experiment 6, ``ebn combine``).

    The striker first: a combined network runs with its first part's Pi, and the striker's goals
    file sets delta 0.1, theta 0.2 (with the avoidance network's, the paper's, the striker's
    modules stayed below threshold and the robot stood still: 0 of 10, docs/striker.md); the
    avoidance network has three modules and needs no Pi of its own. Then the shipped tuning of
    the striker's resources: ``data/combine/exp6.yaml`` with one (beta 0.8, the avoidance goal
    relevant once an obstacle is at hand), ``exp6_2.yaml`` with two (beta 0.8, the striker's goals
    relevant while its straight walk is clear). ``ebn combine STRIKER AVOID --importance
    avoid_obstacle=1.0,score=0.6 --tuning exp6`` (or ``exp6_2``) writes the same network.
    """
    from importlib import resources

    from ebn_core.ebn.combine import CombineError, combine_networks, tune_network
    from ebn_core.io.yaml_files import read_yaml

    network = combine_networks(striker, avoid, importance=COMBINED_IMPORTANCE)
    name = COMBINED_TUNING[2 if len(striker.resources) == 2 else 1]
    tuning = resources.files("ebn_core") / "data" / "combine" / f"{name}.yaml"
    network = tune_network(network, read_yaml(str(tuning), CombineError), str(tuning))
    # its percepts are the avoidance skill's (the striker's and the obstacle's), in that skill's order
    return replace(network, percept_names=skill(AVOID_SKILL).percept_names)


def combined_policy(network: Network, world_names: Sequence[str]) -> ByName:
    """A combined network (:func:`combined_network`) fed from a world's percepts."""
    from ebn_core.ebn.policy import NetworkPolicy

    return ByName(NetworkPolicy(network), Columns(world_names, skill(AVOID_SKILL)))


def _combined(job: Job, world_names: Sequence[str]) -> Behaviour:
    from ebn_core.experiments.behaviours import network_info
    from ebn_core.worlds.striker.protocol import AVOID_TRAIN_DEMONSTRATIONS

    spec = variant(job.experiment, job.variant)
    striker_result, striker_time, _ = learn_fit(
        SKILL_OF[job.experiment],
        "tree",
        spec.discretization,
        spec.resources,
        job.training_size,
        job.training_seed,
    )
    avoid_count = 60 if job.training_size < EXP5_HEADLINE_COUNT else AVOID_TRAIN_DEMONSTRATIONS
    avoid_result, avoid_time, _ = learn_fit(
        AVOID_SKILL, "tree", spec.discretization, spec.resources, avoid_count, job.training_seed
    )
    network = combined_network(striker_result.network, avoid_result.network)
    info = {**network_info(network), "learn_time_s": striker_time + avoid_time}
    return Behaviour(same_policy(combined_policy(network, world_names)), spec.resources, info)


def test_situations(experiment: str, size: int, settings: Settings, obstacles: int) -> list[Situation]:
    """The test situations of a striker job (obstacles: exp. 6's count)."""
    from ebn_core.worlds.striker.scenarios import TEST, striker_situations

    count = test_count(experiment, size, settings)
    return striker_situations(TEST, count=count, obstacles=obstacles, experiment=experiment)


def shared_key(job: Job, settings: Settings) -> tuple[Any, ...] | None:
    """What an exp. 5 job and an exp. 7 job of one behaviour share; None for every other job.

    Exp. 7's noise-free condition runs the behaviour of exp. 5 at exp. 7's training size (the same
    fit, or the same teacher seeds) on the first test situations of exp. 5's set (the same draws;
    only the label differs), with the noise off: the same episodes. The runner puts the two jobs
    in one task (exp. 5's first) and exp. 7's finds exp. 5's episodes instead of running them.
    """
    if job.experiment not in ("exp5", "exp7"):
        return None
    spec = variant(job.experiment, job.variant)
    behaviour = (spec.kind, spec.discretization, spec.resources, spec.tuning)
    in_exp7 = {(v.kind, v.discretization, v.resources, v.tuning) for v in VARIANTS["exp7"]}
    size = training_sizes("exp7", settings)[0] if spec.learns else 0
    if behaviour not in in_exp7 or job.training_size != size:
        return None
    if spec.learns and SKILL_OF["exp5"] != SKILL_OF["exp7"]:
        return None  # exp. 7 learns on its own skill (filtered percepts): other fits, other episodes
    return ("noise-free striker episodes", *behaviour, job.training_size, job.training_seed)


def _shared_episodes(
    job: Job,
    settings: Settings,
    shared: dict[Any, Any] | None,
    episode: Callable[..., Demonstration],
) -> Callable[..., Demonstration]:
    """``episode``, reading and writing the noise-free episodes of a shared task (see
    :func:`shared_key`): exp. 5's first ones are kept, exp. 7's are found there, with their
    decisions and decision time added to the policy's (so the job counts the same decisions)."""
    key = shared_key(job, settings)
    if shared is None or key is None:
        return episode
    keep = job.experiment == "exp5"
    kept = test_count("exp7", job.training_size, settings)

    def run(situation: Situation, policy: Any, **options: Any) -> Demonstration:
        if options.get("noise_ratio"):
            return episode(situation, policy, **options)
        where = (key, replace(situation, experiment=""), tuple(sorted(options.items())))
        if not keep and where in shared:
            record, calls, nanoseconds = shared.pop(where)
            policy.calls += calls
            policy.nanoseconds += nanoseconds
            return replace(record, situation=situation)
        record = episode(situation, policy, **options)
        if keep and situation.index < kept:
            shared[where] = (record, policy.calls, policy.nanoseconds)
        return record

    return run


def run_striker_job(job: Job, settings: Settings, shared: dict[Any, Any] | None = None) -> JobResult:
    """Learn a striker job's behaviour and run it on every test situation of every condition.

    ``shared``: the noise-free episodes of the task's jobs (:func:`shared_key`), or None.
    """
    from ebn_core.worlds.striker.episode import run_striker_episode
    from ebn_core.worlds.striker.percepts import percept_names

    use_teaching(settings)
    trials = []
    for label, noise_ratio, obstacles in STRIKER_SUITE.conditions(job.experiment, settings):
        # a behaviour reads the percepts of its condition's world (with or without obstacles)
        behaviour = build_behaviour(job, settings, percept_names(obstacles > 0))
        situations = test_situations(job.experiment, job.training_size, settings, obstacles)
        trials.append(TestSet(label, noise_ratio, situations, behaviour))
    # a settled episode (nothing moves, the policy's state is fixed) is completed without running it
    episode = partial(run_striker_episode, teacher_sees_noise=True, stop_when_settled=True)
    return evaluate(job, trials, _shared_episodes(job, settings, shared, episode))


def conditions(experiment: str, settings: Settings) -> tuple[Condition, ...]:
    """Exp. 6: 3 and 5 obstacles; exp. 7: the noise ratios; exp. 5: one plain condition."""
    if experiment == "exp6":
        return tuple((f"{count} obstacles", 0.0, count) for count in OBSTACLE_COUNTS)
    if experiment == "exp7":
        levels: tuple[float, ...] = (0.0, 0.15) if settings.quick else NOISE_RATIOS
        return tuple((f"noise {ratio:g}", ratio, 0) for ratio in levels)
    return (("", 0.0, 0),)


def _prepared(function: Callable[[Any], Any], task: Any) -> Any:
    from ebn_core.experiments.trials import ExperimentError

    try:
        return function(task)
    except Exception as error:  # name the task in the parent process
        raise ExperimentError(f"preparing {task}: {type(error).__name__}: {error}") from error


def prepare(planned: Sequence[Job], processes: int, on_phase: Callable[[str], None] | None) -> None:
    """Record the striker's training sets, then learn its fits, each once and in parallel, into this
    process's caches, before the job pool forks from it (and inherits them).

    Without this every task records and learns what it needs in its own process, so a training set
    or a fit that several tasks share would be made once per process that runs one. Either way the
    demonstrations and networks are the same (seeded); only the time differs.
    """
    import multiprocessing

    recordings = recording_tasks(planned)
    if not recordings:
        return
    context = multiprocessing.get_context("fork")
    if on_phase is not None:
        on_phase(f"recording the striker's training sets ({len(recordings)} tasks)")
    with context.Pool(min(processes, len(recordings)), initializer=quiet_worker) as pool:
        chunks = list(pool.imap_unordered(partial(_prepared, record_task), recordings, chunksize=1))
    install_recordings(chunks)
    # the largest training sets first: they take longest
    fits = sorted(fit_tasks(planned), key=lambda key: (-key[4], key))
    if on_phase is not None:
        on_phase(f"learning the striker's networks ({len(fits)} fits)")
    if fits:
        with context.Pool(min(processes, len(fits)), initializer=quiet_worker) as pool:
            install_fits(list(pool.imap_unordered(partial(_prepared, fit_task), fits, chunksize=1)))


# a striker episode: ~350 steps of 20 physics steps each, ~30 paper episodes' worth of time
_COST_PER_CONDITION: Final = {"exp5": 30.0, "exp6": 60.0, "exp7": 30.0}


class StrikerSuite(ExperimentSuite):
    """Experiments 5-7 of the striker world (PROTOCOL_STRIKER.md)."""

    world = "striker"
    variants = VARIANTS

    def training_sizes(self, experiment: str, settings: Settings) -> tuple[int, ...]:
        """Exp. 5: the protocol's curve (30-480); exp. 6 and 7: the headline 240."""
        return training_sizes(experiment, settings)

    def sizes_of(self, variant: Variant, experiment: str, settings: Settings) -> tuple[int, ...]:
        """Besides the defaults: ``headline``, exp. 5's 240 (the largest size in quick mode)."""
        if variant.learns and variant.sizes == "headline":
            sizes = self.training_sizes(experiment, settings)
            return (sizes[-1],) if settings.quick else (EXP5_HEADLINE_COUNT,)
        return super().sizes_of(variant, experiment, settings)

    def conditions(self, experiment: str, settings: Settings) -> tuple[Condition, ...]:
        """Exp. 6: 3 and 5 obstacles; exp. 7: the noise ratios; exp. 5: one plain condition."""
        return conditions(experiment, settings)

    def run_job(self, job: Job, settings: Settings, shared: dict[Any, Any] | None = None) -> JobResult:
        """:func:`run_striker_job`."""
        return run_striker_job(job, settings, shared)

    def bundle_key(self, job: Job, settings: Settings) -> tuple[object, ...]:
        """A job alone (its training sets and fits are prepared before the jobs run, so a job alone
        shares them all the same), but exp. 5's headline job and exp. 7's of the same behaviour
        together, so that exp. 7's noise-free condition reuses exp. 5's episodes (:func:`shared_key`)."""
        return shared_key(job, settings) or (job,)

    def cost(self, job: Job, settings: Settings) -> float:
        """~30 paper episodes per striker episode (60 among obstacles), per 100 test situations."""
        per_condition = (
            _COST_PER_CONDITION[job.experiment]
            * test_count(job.experiment, job.training_size, settings)
            / 100.0
        )
        return per_condition * len(self.conditions(job.experiment, settings)) + job.training_size / 200.0

    def use_settings(self, settings: Settings) -> None:
        """:func:`use_teaching`: the run's teacher and reaction option key the caches."""
        use_teaching(settings)

    def prepare(self, planned: Sequence[Job], processes: int, on_phase: Callable[[str], None] | None) -> None:
        """:func:`prepare`: the training sets and fits, once, before the pool forks."""
        prepare(planned, processes, on_phase)


STRIKER_SUITE: Final = StrikerSuite()
