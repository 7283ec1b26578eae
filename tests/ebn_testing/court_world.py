"""A third world, defined and registered outside the core: the proof that a world is one module.

The court: a robot that walks 250 mm and turns 30 degrees a step goes to a ball on an open court
(no obstacles). Its one experiment ``court1`` learns the paper's go-to-ball goals from its own
scripted teacher and runs the network and the teacher on its test situations. Nothing in the core
names it: in-process tests register it (:func:`registered_court`), a separate process finds it
through ``EBN_WORLDS=ebn_testing.court_world:COURT_WORLD`` (``ebn record``, ``ebn experiment``) or
the sim node's ``world:=ebn_testing.court_world:COURT_WORLD``, with ``tests/`` on PYTHONPATH.

What it implements is what every world implements (:class:`ebn_core.worlds.registry.World`): its
situation sets, an episode stepped by one command, what the robot perceives (the sim node's
/ball and /obstacles), a scripted teacher, an episode run in one process; and its experiment
suite (:class:`ebn_core.experiments.suites.ExperimentSuite`): behaviours, sizes, conditions, a job.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any, Final

import numpy as np

from ebn_core.experiments.plan import Condition, Job, Settings, Variant, variant
from ebn_core.experiments.suites import ExperimentSuite
from ebn_core.experiments.trials import JobResult
from ebn_core.worlds.actions import Command
from ebn_core.worlds.demonstration import GO_TO_BALL, SUCCESS, TIMEOUT, Demonstration, Pose, Situation
from ebn_core.worlds.geometry import pose_from_odometry, yaw_quaternion
from ebn_core.worlds.percepts import percepts_from_positions
from ebn_core.worlds.registry import (
    SCRIPTED,
    TEST,
    TRAIN,
    Perceived,
    SituationSet,
    World,
    WorldEpisode,
    register,
    unregister,
)

NAME: Final = "court"
EXPERIMENT: Final = "court1"
SPEC: Final = "ebn_testing.court_world:COURT_WORLD"  # for EBN_WORLDS and the sim's world:=
WALK_M: Final = 0.25
TURN_DEG: Final = 30.0
STEP_LIMIT: Final = 80
SUCCESS_DISTANCE_MM: Final = 400.0
SUCCESS_BEARING_DEG: Final = 25.0
SEEDS: Final = {TRAIN: 7000, TEST: 7001}
TRAINING: Final = 60
SLIP: Final = 0.05  # the teacher's chance of a random other action


class CourtEpisode:
    """One episode: state in /odom's units (metres, yaw quaternion), so bags read back bit for bit."""

    def __init__(self, situation: Situation, resources: int = 1) -> None:
        if situation.obstacles:
            raise ValueError(f"situation {situation.name}: the court has no obstacles")
        self._situation = situation
        self.resources = resources
        self._x, self._y = situation.robot.x / 1000.0, situation.robot.y / 1000.0
        self._z, self._w = yaw_quaternion(situation.robot.heading)
        self._ball = (situation.ball[0] / 1000.0, situation.ball[1] / 1000.0)
        self._steps = 0
        self._outcome: str | None = None
        self._update()

    @property
    def situation(self) -> Situation:
        return self._situation

    @property
    def steps(self) -> int:
        return self._steps

    @property
    def done(self) -> bool:
        return self._outcome is not None

    @property
    def outcome(self) -> str | None:
        return self._outcome

    @property
    def pose(self) -> Pose:
        return pose_from_odometry(self._x, self._y, self._z, self._w)

    def odometry(self) -> tuple[float, float, float, float]:
        return (self._x, self._y, self._z, self._w)

    def world_positions(self) -> tuple[tuple[float, float], tuple[tuple[float, float], ...]]:
        return self._ball, ()

    def percept_values(self) -> tuple[float, ...]:
        return self._percepts

    def local_ball(self) -> tuple[float, float]:
        """The ball's centre in base_link (metres)."""
        return self._local

    def step(self, command: Command) -> str | None:
        if self._outcome is not None:
            raise ValueError(f"situation {self._situation.name}: the episode has ended")
        if command.turn:
            heading = math.degrees(2.0 * math.atan2(self._z, self._w)) + TURN_DEG * command.turn
            self._z, self._w = yaw_quaternion(heading)
        if command.walk:
            cos, sin = self._w * self._w - self._z * self._z, 2.0 * self._w * self._z
            self._x += WALK_M * cos
            self._y += WALK_M * sin
        self._steps += 1
        self._update()
        return self._outcome

    def _update(self) -> None:
        cos, sin = self._w * self._w - self._z * self._z, 2.0 * self._w * self._z
        dx, dy = self._ball[0] - self._x, self._ball[1] - self._y
        self._local = (cos * dx + sin * dy, cos * dy - sin * dx)
        self._percepts = percepts_from_positions(self._local, ())
        distance, bearing = self._percepts[0], self._percepts[1]
        if distance <= SUCCESS_DISTANCE_MM and abs(bearing) <= SUCCESS_BEARING_DEG:
            self._outcome = SUCCESS
        elif self._steps >= self._situation.step_limit:
            self._outcome = TIMEOUT


class CourtTeacher:
    """Turns toward the ball while it is more than 15 degrees off, else walks; slips now and then."""

    def __init__(self, seed: int, resources: int = 1) -> None:
        self.seed = seed
        self.resources = resources
        self._rng = np.random.default_rng(seed)

    def __call__(self, percepts: Any) -> Command:
        bearing = float(percepts[1])
        if abs(bearing) > 15.0:
            command = Command(turn=1 if bearing > 0 else -1, walk=self.resources == 2 and abs(bearing) < 45)
        else:
            command = Command(walk=True)
        if self._rng.random() < SLIP:
            others = [c for c in (Command(walk=True), Command(turn=1), Command(turn=-1)) if c != command]
            command = others[int(self._rng.integers(len(others)))]
        return command


def _episode(situation: Situation, policy: Any, resources: int) -> Demonstration:
    world = CourtEpisode(situation, resources)
    reset = getattr(policy, "reset", None)
    if callable(reset):
        reset(situation)
    percepts, poses, commands = [], [], []
    while True:
        percepts.append(world.percept_values())
        pose = world.pose
        poses.append((pose.x, pose.y, pose.heading))
        if world.done:
            break
        command = policy(np.array(world.percept_values(), dtype=np.float64))
        commands.append(command)
        world.step(command)
    assert world.outcome is not None
    seed = getattr(policy, "seed", 0)
    return Demonstration(
        situation=situation,
        skill=situation.skill,
        seed=seed if isinstance(seed, int) else 0,
        percepts=np.array(percepts, dtype=np.float64),
        commands=tuple(commands),
        poses=np.array(poses, dtype=np.float64),
        outcome=world.outcome,
        resources=resources,
    )


class CourtWorld(World):
    """The court behind the one world interface."""

    name = NAME
    description = "a test world: walk 250 mm, turn 30 degrees, to a ball on an open court"
    walk_step_mm = WALK_M * 1000.0
    situation_sets = (
        SituationSet(EXPERIMENT, "the court: success vs demonstrations", GO_TO_BALL, training_count=TRAINING),
    )
    experiment_suite: Any = None  # set below: the suite is this module's too

    def situations(
        self,
        name: str,
        split: str,
        *,
        count: int | None = None,
        start: int = 0,
        seed: int | None = None,
        obstacles: int | None = None,
        noise_ratio: float = 0.0,
    ) -> list[Situation]:
        self.situation_set(name)
        if split not in SEEDS:
            raise ValueError(f"the court has no split {split!r}")
        if obstacles:
            raise ValueError("the court has no obstacles")
        base = SEEDS[split] if seed is None else seed
        found = []
        for index in range(start, (TRAINING if split == TRAIN else 100) if count is None else count):
            rng = np.random.default_rng([base, index])
            robot = Pose(0.0, 0.0, float(rng.uniform(-90.0, 90.0)))
            ball = (float(rng.uniform(1000.0, 2500.0)), float(rng.uniform(-1500.0, 1500.0)))
            found.append(Situation(name, split, index, base, robot, ball, (), GO_TO_BALL, STEP_LIMIT))
        return found

    def start(
        self,
        situation: Situation,
        *,
        noise_ratio: float | None = None,
        noise_seed: int = 0,
        resources: int = 1,
    ) -> WorldEpisode:
        if noise_ratio:
            raise ValueError("the court has no perception noise")
        return CourtEpisode(situation, resources)

    def perceive(self, episode: WorldEpisode) -> Perceived:
        assert isinstance(episode, CourtEpisode)
        return Perceived(episode.local_ball(), ())

    def teacher(self, situation: Situation, *, seed: int, resources: int = 1, kind: str = SCRIPTED) -> Any:
        if kind != SCRIPTED:
            raise ValueError(f"the court has the scripted teacher only, not {kind!r}")
        return CourtTeacher(seed, resources)

    def run_episode(
        self,
        situation: Situation,
        policy: Any,
        *,
        seed: int = 0,
        noise_ratio: float | None = None,
        resources: int = 1,
    ) -> Demonstration:
        return _episode(situation, policy, resources)


VARIANTS: Final = {
    EXPERIMENT: (
        Variant("ebn", "ebn", "EBN, F&I", discretization="mdlp"),
        Variant("teacher", "teacher", "teacher"),
    )
}


class CourtSuite(ExperimentSuite):
    """court1: the network learned from the teacher (F&I) and the teacher itself."""

    world = NAME
    variants = VARIANTS

    def training_sizes(self, experiment: str, settings: Settings) -> tuple[int, ...]:
        return (30,) if settings.quick else (TRAINING,)

    def conditions(self, experiment: str, settings: Settings) -> tuple[Condition, ...]:
        return (("", 0.0, 0),)

    def run_job(self, job: Job, settings: Settings, shared: dict[Any, Any] | None = None) -> JobResult:
        from ebn_core.ebn.policy import NetworkPolicy
        from ebn_core.experiments.behaviours import Behaviour, network_info, same_policy
        from ebn_core.experiments.trials import TestSet, evaluate
        from ebn_core.learning.learner import Learner
        from ebn_core.worlds.teacher import teacher_seed

        tests = COURT_WORLD.situations(job.experiment, TEST, count=settings.tests)
        if variant(job.experiment, job.variant).kind == "teacher":

            def make(situation: Situation) -> Any:
                return CourtTeacher(teacher_seed(10_000 + job.training_seed, situation.index))

            behaviour = Behaviour(make)
        else:
            training = COURT_WORLD.record(job.experiment, job.training_size, job.training_seed)
            result = Learner(goals="go_to_ball", discretization="mdlp", seed=job.training_seed).fit(training)
            behaviour = Behaviour(
                same_policy(NetworkPolicy(result.network)), info=network_info(result.network)
            )
        return evaluate(job, [TestSet("", 0.0, tests, behaviour)], COURT_WORLD.run_episode)


COURT_WORLD: Final = CourtWorld()
COURT_WORLD.experiment_suite = CourtSuite()


@contextmanager
def registered_court() -> Iterator[CourtWorld]:
    """The court registered in this process while inside (the registry as it was after)."""
    register(COURT_WORLD)
    try:
        yield COURT_WORLD
    finally:
        unregister(NAME)
