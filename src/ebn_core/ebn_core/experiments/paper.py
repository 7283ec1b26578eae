"""Experiments 1-4 (PROTOCOL.md): the paper's world's experiment suite.

Their behaviours (:data:`VARIANTS`), training sizes and test conditions, and a job: the behaviour
built from the teacher's demonstrations (:mod:`ebn_core.experiments.behaviours`) run on every test
situation of every condition (:func:`ebn_core.experiments.trials.evaluate`).

Every episode of these experiments, the training sets' and the test episodes', reads its percepts
as the executor reads the sim node's: what the world perceives each step
(:meth:`~ebn_core.worlds.paper.PaperWorld.perceive`, ``/ball`` and ``/obstacles`` in base_link)
through the paper's shipped skill file (:func:`ebn_core.skills.paper.paper_skill`,
:class:`PerceivedPercepts`); :func:`run_episode` and :func:`record_demonstrations` are the
experiments' episode runner and recorder.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from functools import cache
from typing import TYPE_CHECKING, Any, Final

import numpy as np

from ebn_core.experiments.plan import Condition, Job, Settings, Variant
from ebn_core.experiments.suites import ExperimentSuite
from ebn_core.experiments.trials import JobResult, TestSet, evaluate
from ebn_core.worlds.demonstration import Demonstration, Situation
from ebn_core.worlds.protocol import (
    EXP1_DEMONSTRATION_COUNTS,
    EXP1_TABLE_COUNTS,
    EXP2_TRAIN_DEMONSTRATIONS,
    EXP3_OBSTACLE_COUNTS,
    EXP3_SITUATIONS,
    NOISE_RATIOS,
)

if TYPE_CHECKING:
    from ebn_core.skills.model import Skill
    from ebn_core.worlds.actions import Command
    from ebn_core.worlds.registry import Perceived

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


# ----- the episodes: the world's percepts through the paper's skill files ------------------------

BALL_TOPIC: Final = "/ball"
OBSTACLES_TOPIC: Final = "/obstacles"
_POINT_STAMPED: Final = "geometry_msgs/msg/PointStamped"
_POSE_ARRAY: Final = "geometry_msgs/msg/PoseArray"


class _Header:
    __slots__ = ("frame_id",)

    def __init__(self, frame_id: str) -> None:
        self.frame_id = frame_id


class _Point:
    """A geometry_msgs Point, and a Pose whose position is itself (the extractors read
    ``pose.position.x``; one object per obstacle instead of two)."""

    __slots__ = ("position", "x", "y", "z")

    def __init__(self, x: float, y: float) -> None:
        self.x = x
        self.y = y
        self.z = 0.0
        self.position = self


class _PointStamped:
    __slots__ = ("header", "point")

    def __init__(self, header: _Header, point: _Point) -> None:
        self.header = header
        self.point = point


class _PoseArray:
    __slots__ = ("header", "poses")

    def __init__(self, header: _Header, poses: list[_Point]) -> None:
        self.header = header
        self.poses = poses


class PerceivedPercepts:
    """A skill's percepts of what a world perceives in a step, as the executor reads the sim's.

    The reference reading (:meth:`by_messages`) lays each step's
    :class:`~ebn_core.worlds.registry.Perceived` out as the sim node publishes it (``/ball`` a
    PointStamped, ``/obstacles`` a PoseArray, both in base_link; a world's own points, ``extra``,
    PointStampeds in their frames), as plain objects with the messages' fields, and reads them with
    the skill's :class:`~ebn_core.skills.steps.PerceptReader`: the skill file's extractors, frames,
    absent values and plausible ranges, the reader of the bag reader and the executor.

    :meth:`values`, what the episodes call, is the same reading compiled once over the world's plain
    positions (no message objects per step: the reference costs ~5x the world's own percept
    function at 10 obstacles, docs/paper_percept_cost.py): each percept's declared extractor, units,
    parameters, absent value and plausible range, then the skill's derived percepts by the reader.
    tests/core/experiments/test_paper_percepts.py checks it against :meth:`by_messages` bit for bit.
    A skill with an extractor the compilation does not know is read by :meth:`by_messages`.

    Raises:
        ValueError: The skill reads a topic the world does not publish as the type it declares, or
            declares another frame than the one the world publishes /ball or /obstacles in.
    """

    def __init__(self, skill: Skill, extra_topics: Sequence[str] = ()) -> None:
        from ebn_core.skills.steps import PerceptReader

        published = {BALL_TOPIC: _POINT_STAMPED, OBSTACLES_TOPIC: _POSE_ARRAY}
        published.update((topic, _POINT_STAMPED) for topic in extra_topics)
        for topic, message_type in skill.topics.items():
            if published.get(topic) != message_type:
                found = published.get(topic, "nothing")
                raise ValueError(
                    f"skill {skill.source}: reads {topic} as {message_type}; "
                    f"the world publishes {found} there"
                )
        for percept in skill.percepts:
            if percept.topic in (BALL_TOPIC, OBSTACLES_TOPIC) and percept.frame not in (None, "base_link"):
                raise ValueError(
                    f"skill {skill.source}: percepts.{percept.name} declares frame {percept.frame!r}; "
                    f"the world publishes {percept.topic} in 'base_link'"
                )
        self.skill = skill
        self.names = skill.percept_names
        self._reader = PerceptReader(skill)
        self._base_link = _Header("base_link")
        self._frames: dict[str, _Header] = {}
        compiled = [_compile(percept) for percept in skill.percepts]
        known = [c for c in compiled if c is not None]
        self._compiled: list[_Compiled] | None = known if len(known) == len(compiled) else None
        self._nearest = any(p.extractor.startswith("nearest_") for p in skill.percepts)
        self._derive = self._reader.derive if skill.derived else None

    def values(self, perceived: Perceived) -> list[float]:
        """The skill's percept vector (its order) of one step, as plain floats."""
        if self._compiled is None:
            return self.by_messages(perceived)
        nearest = _nearest_of(perceived.obstacles) if self._nearest else None
        out: list[float] = []
        for read, absent, low, high in self._compiled:
            value = read(perceived, nearest)
            if value is None:
                out.append(absent)
            elif low <= value <= high or not math.isfinite(value):
                out.append(value)  # NaN (missing) and inf as they are: their callers refuse both
            else:  # outside its plausible range: a fault, the percept missing
                out.append(math.nan)
        return out if self._derive is None else self._derive(out)

    def by_messages(self, perceived: Perceived) -> list[float]:
        """:meth:`values` read from the sim's messages (plain objects) by the skill's reader."""
        header = self._base_link
        (bx, by) = perceived.ball
        messages: dict[str, Any] = {
            BALL_TOPIC: _PointStamped(header, _Point(bx, by)),
            OBSTACLES_TOPIC: _PoseArray(header, [_Point(x, y) for x, y in perceived.obstacles]),
        }
        for topic, ((x, y), frame) in perceived.extra.items():
            own = self._frames.get(frame)
            if own is None:
                own = self._frames[frame] = _Header(frame)
            messages[topic] = _PointStamped(own, _Point(x, y))
        return self._reader.row(messages)


# A compiled percept: (read(perceived, nearest obstacle) -> value or None, absent value, low, high).
_Compiled = tuple[Callable[["Perceived", Any], "float | None"], float, float, float]


def _nearest_of(obstacles: Sequence[tuple[float, float]]) -> tuple[float, float, float] | None:
    """(centre distance m, x, y) of the nearest obstacle, as the PoseArray extractors find it: ties
    to the first, NaN for a position that is not finite, None for none."""
    nearest = math.inf
    nx = ny = 0.0
    for x, y in obstacles:
        distance = math.hypot(x, y)
        if distance < nearest:
            nearest, nx, ny = distance, x, y
        elif not distance < math.inf:
            return (math.nan, math.nan, math.nan)
    return None if nearest == math.inf else (nearest, nx, ny)


def _bearing(degrees: bool) -> Callable[[float, float], float]:
    from ebn_core.worlds.percepts import bearing_degrees

    if degrees:
        return bearing_degrees

    def radians(x: float, y: float) -> float:
        angle = math.atan2(y, x)
        return math.pi if angle == -math.pi else angle

    return radians


def _compile(percept: Any) -> _Compiled | None:
    """One percept of the skill as a function of the world's positions (None: not compiled)."""
    from ebn_core.skills.extractors import ANGLE, EXTRACTORS, UNITS

    spec = EXTRACTORS[percept.message_type][percept.extractor]
    scale = UNITS[spec.quantity][percept.units] if spec.quantity in UNITS else 1.0
    bearing = _bearing(spec.quantity == ANGLE and scale == UNITS[ANGLE]["deg"])
    absent = math.nan if percept.absent is None else float(percept.absent)
    kind, topic = percept.extractor, percept.topic
    read: Callable[[Perceived, Any], float | None] | None = None
    if percept.message_type == _POINT_STAMPED and topic == BALL_TOPIC:
        # the ball is always perceived: read its point straight (the hot path of every step)
        if kind == "distance":
            read = lambda p, _: math.hypot(*p.ball) * scale  # noqa: E731
        elif kind == "bearing":
            read = lambda p, _: bearing(*p.ball)  # noqa: E731
        elif kind in ("x", "y"):
            axis = 0 if kind == "x" else 1
            read = lambda p, _: float(p.ball[axis]) * scale  # noqa: E731
    elif percept.message_type == _POINT_STAMPED:
        point = _point_reader(topic, percept.frame, percept.name)
        if kind == "distance":
            read = lambda p, _: math.hypot(*xy) * scale if (xy := point(p)) else None  # noqa: E731
        elif kind == "bearing":
            read = lambda p, _: bearing(*xy) if (xy := point(p)) else None  # noqa: E731
        elif kind in ("x", "y"):
            axis = 0 if kind == "x" else 1
            read = lambda p, _: float(xy[axis]) * scale if (xy := point(p)) else None  # noqa: E731
    elif percept.message_type == _POSE_ARRAY:
        if kind == "nearest_distance":
            read = lambda _, n: None if n is None else n[0] * scale  # noqa: E731
        elif kind == "nearest_gap":
            clearance = float(percept.parameters["clearance"])
            # (distance * scale) - clearance, in that order: the paper's gap, bit for bit
            read = lambda _, n: None if n is None else n[0] * scale - clearance  # noqa: E731
        elif kind == "nearest_bearing":
            read = lambda _, n: None if n is None else bearing(n[1], n[2])  # noqa: E731
        elif kind == "count_within":
            radius = float(percept.parameters["radius_m"])
            read = lambda p, _: float(sum(1 for x, y in p.obstacles if math.hypot(x, y) <= radius))  # noqa: E731
    return None if read is None else (read, absent, percept.low, percept.high)


def _point_reader(
    topic: str, frame: str | None, name: str
) -> Callable[[Perceived], tuple[float, float] | None]:
    """The point a PointStamped percept of a world's own topic reads (its frame checked as the
    reader checks a message's; None when the world does not publish it this step)."""

    def extra(perceived: Perceived) -> tuple[float, float] | None:
        found = perceived.extra.get(topic)
        if found is None:
            return None
        point, where = found
        if frame is not None and where != frame:
            from ebn_core.skills.model import SkillError

            raise SkillError(f"{topic}: frame {where!r}, but percepts.{name} declares {frame!r}")
        return point

    return extra


@cache
def paper_percepts(skill_name: str) -> PerceivedPercepts:
    """The reader of a situation's skill's shipped file (``go_to_ball``, ``avoid_obstacle``; the
    combined task of experiment 3, ``both``, reads go_to_ball's: both perceive alike), once per
    process."""
    from ebn_core.skills.paper import PAPER_SKILL, PAPER_SKILLS, paper_skill

    return PerceivedPercepts(paper_skill(skill_name if skill_name in PAPER_SKILLS else PAPER_SKILL))


def _policy_seed(policy: Any, default: int) -> int:
    value = getattr(policy, "seed", None)
    return value if isinstance(value, int) and not isinstance(value, bool) else default


def run_episode(
    situation: Situation,
    policy: Callable[..., Command],
    *,
    seed: int = 0,
    noise_ratio: float | None = None,
    resources: int = 1,
) -> Demonstration:
    """Run ``policy`` on ``situation`` in the paper's world until success, collision or the step
    limit; the record of the episode.

    Each step's percepts are the paper's skill file's reading of what the robot perceives
    (:class:`PerceivedPercepts`), as the executor reads the sim node's messages; a policy whose
    ``uses_exact_percepts`` is true (the scripted teacher) decides on the same reading of the
    exact state (:meth:`~ebn_core.worlds.paper.PaperWorld.perceive_exact`; they differ only under
    experiment 4's noise). The record holds what the robot perceived. As
    :func:`ebn_core.worlds.episode.run_episode` otherwise: ``reset(situation)`` first, ``seed`` the
    noise's seed and the record's unless the policy has an int ``seed`` (a teacher's), its
    ``demonstration_metadata()`` in the record.
    """
    from ebn_core.worlds import episode as field_episode
    from ebn_core.worlds.paper import PAPER_WORLD

    read = paper_percepts(situation.skill).values
    return field_episode.run_episode(
        situation,
        policy,
        seed=seed,
        noise_ratio=noise_ratio,
        resources=resources,
        read=lambda field: read(PAPER_WORLD.perceive(field)),
        read_exact=lambda field: read(PAPER_WORLD.perceive_exact(field)),
    )


def record_demonstrations(
    experiment: str, n: int, seed: int, resources: int = 1, *, teacher: str = "scripted"
) -> list[Demonstration]:
    """The teacher's demonstrations 0 .. n - 1 on an experiment's training set, each episode read
    through the paper's skill (:func:`run_episode`).

    Demonstration i is the teacher (``scripted`` or ``person``) seeded with ``teacher_seed(seed,
    i)`` on training situation i, as :func:`ebn_core.worlds.episode.record_demonstrations` records
    it (the same records, bit for bit: tests/core/experiments).
    """
    from ebn_core.worlds.paper import PAPER_WORLD
    from ebn_core.worlds.registry import TRAIN
    from ebn_core.worlds.teacher import make_teacher, teacher_seed

    result = []
    for situation in PAPER_WORLD.situations(experiment, TRAIN, count=n):
        policy = make_teacher(
            teacher, seed=teacher_seed(seed, situation.index), skill=situation.skill, resources=resources
        )
        result.append(run_episode(situation, policy, resources=resources))
    return result
