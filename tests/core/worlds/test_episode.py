"""The episode runner runs any policy to the end and records the episode as a Demonstration."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from ebn_core.worlds.actions import Command
from ebn_core.worlds.demonstration import Situation
from ebn_core.worlds.episode import record_demonstrations, run_episode
from ebn_core.worlds.field import Field
from ebn_core.worlds.scenarios import situation, situations
from ebn_core.worlds.teacher import Teacher, teacher_seed


class Recorder:
    """A policy that walks and remembers what it was given."""

    def __init__(self, *, exact: bool = False) -> None:
        self.uses_exact_percepts = exact
        self.seen: list[npt.NDArray[np.float64]] = []
        self.reset_with: Situation | None = None

    def reset(self, start: Situation) -> None:
        self.reset_with = start

    def __call__(self, percepts: npt.NDArray[np.float64]) -> Command:
        self.seen.append(percepts.copy())
        return Command(walk=True)


def test_teacher_episode_is_recorded_with_its_percepts_poses_and_seed() -> None:
    start = situation("exp1", "train", 4)
    teacher = Teacher(seed=teacher_seed(1, 4), skill=start.skill)
    demonstration = run_episode(start, teacher)
    assert demonstration.succeeded and demonstration.seed == teacher_seed(1, 4)
    assert demonstration.percepts.shape == (demonstration.steps + 1, 4)
    world = Field(start)
    assert np.array_equal(demonstration.percepts[0], world.percepts())
    assert tuple(demonstration.poses[0]) == (world.pose.x, world.pose.y, world.pose.heading)
    for command in demonstration.commands:
        world.step(command)
    assert np.array_equal(demonstration.percepts[-1], world.percepts())
    assert world.outcome == demonstration.outcome


def test_any_callable_is_a_policy_and_runs_to_the_step_limit() -> None:
    start = situation("exp2", "test", 0)
    demonstration = run_episode(start, lambda percepts: Command(turn=1))
    assert demonstration.outcome == "timeout" and demonstration.steps == start.step_limit
    assert demonstration.seed == 0


def test_reset_is_called_and_perceived_percepts_are_given_by_default() -> None:
    start = situation("exp4", "test", 0, noise_ratio=0.2)
    noisy = Recorder()
    exact = Recorder(exact=True)
    first = run_episode(start, noisy, seed=5)
    second = run_episode(start, exact, seed=5)
    assert noisy.reset_with == start
    world = Field(start, noise_seed=5)
    assert np.array_equal(noisy.seen[0], world.percepts())
    assert np.array_equal(exact.seen[0], world.exact_percepts())
    assert not np.array_equal(noisy.seen[0], exact.seen[0])
    assert np.array_equal(first.percepts, second.percepts)  # the record holds what was perceived
    exact_record = run_episode(start, Recorder(), seed=5, record_exact=True)
    assert np.array_equal(exact_record.percepts[0], world.exact_percepts())


def test_noise_seed_reproduces_an_episode() -> None:
    start = situation("exp4", "test", 3, noise_ratio=0.1)
    a = run_episode(start, Recorder(), seed=9)
    b = run_episode(start, Recorder(), seed=9)
    c = run_episode(start, Recorder(), seed=10)
    assert a.same_as(b) and not a.same_as(c)


def test_demonstration_i_is_reproducible_alone() -> None:
    batch = record_demonstrations("exp1", 10, seed=3)
    alone = record_demonstrations("exp1", 8, seed=3, start=7)
    assert len(alone) == 1 and alone[0].same_as(batch[7])
    assert [d.situation.index for d in batch] == list(range(10))
    assert [d.seed for d in batch] == [teacher_seed(3, i) for i in range(10)]


def test_two_resource_recording_keeps_the_resources() -> None:
    demonstrations = record_demonstrations("exp1", 6, seed=1, resources=2)
    assert all(d.resources == 2 for d in demonstrations)
    assert any(c.walk and c.turn for d in demonstrations for c in d.commands)


def test_teacher_reaches_the_ball_on_experiment_one_in_about_forty_steps() -> None:
    tests = situations("exp1", "test")
    episodes = [run_episode(s, Teacher(seed=teacher_seed(1, s.index), skill=s.skill)) for s in tests]
    assert sum(d.succeeded for d in episodes) >= 98
    assert 25.0 <= np.mean([d.steps for d in episodes]) <= 45.0


def test_teacher_avoids_the_obstacle_on_experiment_two() -> None:
    episodes = [
        run_episode(s, Teacher(seed=teacher_seed(1, s.index), skill=s.skill))
        for s in situations("exp2", "test")
    ]
    assert sum(d.succeeded for d in episodes) >= 95
    assert all(d.outcome != "collision" for d in episodes)
