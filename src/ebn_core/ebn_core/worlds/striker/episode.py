"""A striker episode in one process: any policy runs a situation to its end; the one record of it.

A policy maps the percepts (float64, the world's percept-name order) to a
:class:`~ebn_core.worlds.actions.Command`, with an optional ``reset(situation)``. A policy whose
``uses_exact_percepts`` is true (the scripted teacher) gets the exact percepts unless
``teacher_sees_noise``; one whose ``uses_pose`` is true also gets the robot's pose (odometry) as
a ``pose`` keyword, an (x mm, y mm, heading deg) tuple; one whose ``takes_tuples`` is true gets
the percepts as a tuple of floats instead of an array (the scripted teacher: no array per step).
The record is the project's :class:`~ebn_core.worlds.demonstration.Demonstration`
with the world's percept names and the ball's ground truth.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from ebn_core.worlds.actions import Command
from ebn_core.worlds.demonstration import Demonstration, Situation
from ebn_core.worlds.striker.protocol import STRIKER
from ebn_core.worlds.striker.scenarios import TRAIN, avoid_situation, striker_situation
from ebn_core.worlds.striker.teacher import make_striker_teacher
from ebn_core.worlds.striker.world import StrikerWorld
from ebn_core.worlds.teacher import SCRIPTED_TEACHER, policy_metadata, teacher_seed


def run_striker_episode(
    situation: Situation,
    policy: Callable[..., Command],
    *,
    seed: int = 0,
    noise_ratio: float | None = None,
    resources: int = 1,
    record_exact: bool = False,
    teacher_sees_noise: bool = False,
    with_obstacle_percepts: bool | None = None,
    stop_when_settled: bool = False,
) -> Demonstration:
    """Run ``policy`` on a striker ``situation`` until its outcome.

    Args:
        situation: The start of the episode.
        policy: Percepts -> Command (see the module docstring for its optional attributes).
        seed: The perception noise seed; the record's seed unless the policy has an int ``seed``.
        noise_ratio: The noise ratio; None takes the situation's.
        resources: 1 or 2.
        record_exact: Record the exact percepts instead of the perceived ones.
        teacher_sees_noise: Give even an exact-percept policy the perceived percepts (exp. 7's
            teacher "following its rules on noisy percepts").
        with_obstacle_percepts: Passed to the world (default: when the situation has obstacles).
        stop_when_settled: End the episode as soon as its remainder is known to repeat the last
            step: the world :meth:`~StrikerWorld.at_rest` at the same positions as one step
            before, the same percepts and command, and the policy's ``settled_state()`` (a
            policy without one never settles) unchanged by its last call. The record is then
            completed with copies of that step up to the step limit (a timeout), exactly as the
            full run would have written it; only the policy is called fewer times.

    Returns:
        The episode; an ``invalid`` one carries ``metadata["invalid"]`` naming the step.
    """
    world = StrikerWorld(
        situation,
        noise_ratio=noise_ratio,
        noise_seed=seed,
        resources=resources,
        with_obstacle_percepts=with_obstacle_percepts,
    )
    reset = getattr(policy, "reset", None)
    if callable(reset):
        reset(situation)
    give_exact = bool(getattr(policy, "uses_exact_percepts", False)) and not teacher_sees_noise
    give_pose = bool(getattr(policy, "uses_pose", False))
    give_tuple = bool(getattr(policy, "takes_tuples", False))
    percept_rows: list[tuple[float, ...]] = []
    pose_rows: list[tuple[float, float, float]] = []
    ball_rows: list[tuple[float, float]] = []
    commands: list[Command] = []
    step = world.step
    settled_state = getattr(policy, "settled_state", None) if stop_when_settled else None
    last_rest: tuple[float, ...] | None = None
    last_key: bytes | None = None
    # One step of the loop is a few attribute reads and appends beside MuJoCo's 20 physics steps:
    # the record's rows stay tuples until the end (one np.array each), the pose a plain tuple.
    while True:
        perceived = world.percept_values()
        exact = world.exact_percept_values()
        percept_rows.append(exact if record_exact else perceived)
        pose = world.pose_values
        pose_rows.append(pose)
        ball_rows.append(world.ball)
        if world.done:
            break
        shown = exact if give_exact else perceived
        values = shown if give_tuple else np.array(shown, dtype=np.float64)
        command = policy(values, pose=pose) if give_pose else policy(values)
        commands.append(command)
        step(command)
        if settled_state is not None and not world.done:
            # the policy's state is read only where the world is at rest: a settled step needs
            # both, and the one before it too (its rest equal, so not None, and its key read)
            rest = world.at_rest()
            key = settled_state() if rest is not None else None
            if (
                rest is not None
                and key is not None
                and rest == last_rest
                and key == last_key
                and len(commands) > 1
                and command == commands[-2]
                and world.percept_values() == percept_rows[-1]
            ):
                _repeat_to_the_limit(world, percept_rows, pose_rows, ball_rows, commands, record_exact)
                break
            last_rest, last_key = rest, key
    assert world.outcome is not None
    metadata = policy_metadata(policy)
    if world.invalid_reason:
        metadata["invalid"] = world.invalid_reason
    if world.clamped_commands:
        metadata["clamped_commands"] = str(world.clamped_commands)
    return Demonstration(
        situation=situation,
        skill=situation.skill,
        seed=_policy_seed(policy, seed),
        percepts=np.array(percept_rows, dtype=np.float64),
        commands=tuple(commands),
        poses=np.array(pose_rows, dtype=np.float64),
        outcome=world.outcome,
        resources=resources,
        metadata=metadata,
        percept_names=world.percept_names,
        balls=np.array(ball_rows, dtype=np.float64),
    )


def _repeat_to_the_limit(
    world: StrikerWorld,
    percept_rows: list[tuple[float, ...]],
    pose_rows: list[tuple[float, float, float]],
    ball_rows: list[tuple[float, float]],
    commands: list[Command],
    record_exact: bool,
) -> None:
    """Complete a settled episode's record as the full run would: the current step's rows up to
    the step limit, the last command repeated, the outcome a timeout."""
    remaining = world.situation.step_limit - world.steps
    percepts = world.exact_percept_values() if record_exact else world.percept_values()
    percept_rows.extend([percepts] * (remaining + 1))
    pose_rows.extend([world.pose_values] * (remaining + 1))
    ball_rows.extend([world.ball] * (remaining + 1))
    commands.extend([commands[-1]] * remaining)
    world.end_as_timeout()


def _policy_seed(policy: Any, default: int) -> int:
    value = getattr(policy, "seed", None)
    return value if isinstance(value, int) and not isinstance(value, bool) else default


def record_striker_demonstrations(
    n: int,
    seed: int,
    resources: int = 1,
    *,
    skill: str = STRIKER,
    start: int = 0,
    teacher: str = SCRIPTED_TEACHER,
) -> list[Demonstration]:
    """The teacher's demonstrations ``start .. n - 1`` on the striker's (or the avoidance skill's)
    training set; demonstration i is the teacher seeded ``teacher_seed(seed, i)`` (``teacher``:
    ``scripted``, or ``person``: that teacher answering d steps late, d in the metadata)."""
    result = []
    for index in range(start, n):
        situation = striker_situation(TRAIN, index) if skill == STRIKER else avoid_situation(TRAIN, index)
        policy = make_striker_teacher(
            teacher, seed=teacher_seed(seed, index), skill=situation.skill, resources=resources
        )
        result.append(run_striker_episode(situation, policy, resources=resources))
    return result
