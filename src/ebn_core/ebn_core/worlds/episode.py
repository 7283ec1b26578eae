"""The episode runner: any policy runs a situation to its end and returns the record of it.

A policy is a callable from percepts (a float64 array of shape (4,), PERCEPT_NAMES order) to a
:class:`~ebn_core.worlds.actions.Command`, with an optional ``reset(situation)`` called before the first
step. A policy whose ``uses_exact_percepts`` attribute is true (the scripted teacher) is given the
exact percepts; every other policy (a network, a decision tree, a baseline) the perceived ones,
noisy in experiment 4. The record (:class:`~ebn_core.worlds.demonstration.Demonstration`) holds what the
robot perceived either way (or the exact percepts, with ``record_exact``), and the metadata a
policy's ``demonstration_metadata()`` gives (the person teacher's d).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any, Protocol, runtime_checkable

import numpy as np
import numpy.typing as npt

from ebn_core.worlds.actions import Command
from ebn_core.worlds.demonstration import Demonstration, Situation
from ebn_core.worlds.field import Field
from ebn_core.worlds.scenarios import TRAIN, situations
from ebn_core.worlds.teacher import SCRIPTED_TEACHER, make_teacher, policy_metadata, teacher_seed


@runtime_checkable
class Policy(Protocol):
    """What the runner needs of a behaviour (``reset`` and ``uses_exact_percepts`` are optional)."""

    def __call__(self, percepts: npt.NDArray[np.float64]) -> Command:
        """The command of one step."""
        ...


def _policy_seed(policy: Any, default: int) -> int:
    value = getattr(policy, "seed", None)
    return value if isinstance(value, int) and not isinstance(value, bool) else default


def run_episode(
    situation: Situation,
    policy: Callable[[npt.NDArray[np.float64]], Command],
    *,
    seed: int = 0,
    noise_ratio: float | None = None,
    resources: int = 1,
    record_exact: bool = False,
    read: Callable[[Field], Sequence[float]] | None = None,
    read_exact: Callable[[Field], Sequence[float]] | None = None,
) -> Demonstration:
    """Run ``policy`` on ``situation`` until success, collision or the step limit.

    Args:
        situation: The start of the episode.
        policy: Percepts -> Command, optionally with ``reset(situation)`` and ``uses_exact_percepts``.
        seed: The perception noise seed; also the record's seed unless the policy has an int ``seed``
            attribute (the teacher's seed names a demonstration).
        noise_ratio: The noise ratio; None takes the situation's.
        resources: 1 or 2 (see :class:`~ebn_core.worlds.field.Field`).
        record_exact: Record the exact percepts instead of the perceived ones.
        read: A step's percepts from the field (default its own :meth:`Field.percept_values`); the
            experiments pass the paper's skill file's reading of what the field perceives, so the
            one loop serves both (:func:`ebn_core.experiments.paper.run_episode`).
        read_exact: The same for the exact state (default :meth:`Field.exact_percept_values`).

    Returns:
        The episode as a :class:`~ebn_core.worlds.demonstration.Demonstration`.
    """
    world = Field(situation, noise_ratio=noise_ratio, noise_seed=seed, resources=resources)
    reset = getattr(policy, "reset", None)
    if callable(reset):
        reset(situation)
    give_exact = bool(getattr(policy, "uses_exact_percepts", False))
    perceive = Field.percept_values if read is None else read
    perceive_exact = Field.exact_percept_values if read_exact is None else read_exact
    # without noise the exact state is the perceived one: one reading serves both
    exact_apart = (give_exact or record_exact) and world.noise_ratio > 0.0
    percept_rows = []
    pose_rows = []
    commands: list[Command] = []
    while True:
        perceived = perceive(world)
        exact = perceive_exact(world) if exact_apart else perceived
        percept_rows.append(exact if record_exact else perceived)
        pose = world.pose
        pose_rows.append((pose.x, pose.y, pose.heading))
        if world.done:
            break
        command = policy(np.array(exact if give_exact else perceived, dtype=np.float64))
        commands.append(command)
        world.step(command)
    assert world.outcome is not None
    return Demonstration(
        situation=situation,
        skill=situation.skill,
        seed=_policy_seed(policy, seed),
        percepts=np.array(percept_rows, dtype=np.float64),
        commands=tuple(commands),
        poses=np.array(pose_rows, dtype=np.float64),
        outcome=world.outcome,
        resources=resources,
        metadata=policy_metadata(policy),
    )


def record_demonstrations(
    experiment: str,
    n: int,
    seed: int,
    resources: int = 1,
    *,
    scenario_seed: int | None = None,
    start: int = 0,
    teacher: str = SCRIPTED_TEACHER,
) -> list[Demonstration]:
    """The teacher's demonstrations ``start .. n - 1`` on an experiment's training set.

    Demonstration i is the teacher seeded with ``teacher_seed(seed, i)`` on training situation i,
    so any one of them can be recorded again alone; the person teacher is that scripted teacher
    answering d steps late (d in the demonstration's metadata).

    Args:
        experiment: ``exp1`` or ``exp2``.
        n: The number of demonstrations (situations 0 .. n - 1 of the training set).
        seed: The recording's base teacher seed.
        resources: 1 or 2 (two: the teacher may walk and turn in one step).
        scenario_seed: The training set's generator seed (default: the protocol's fixed one).
        start: The first index (to record a range).
        teacher: ``scripted`` or ``person`` (PROTOCOL.md's person teacher).
    """
    result = []
    for situation in situations(experiment, TRAIN, count=n, seed=scenario_seed, start=start):
        policy = make_teacher(
            teacher, seed=teacher_seed(seed, situation.index), skill=situation.skill, resources=resources
        )
        result.append(run_episode(situation, policy, resources=resources))
    return result
