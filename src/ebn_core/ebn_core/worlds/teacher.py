"""The scripted, human-like teacher of the protocol (``PROTOCOL.md``, "The teacher").

A person with a joystick is not consistent, so the teacher reads the exact world and errs:

- per episode (:meth:`Teacher.reset`) it draws a heading tolerance t ~ U(9, 20) degrees;
- per step, with probability 0.15 it repeats the action it sent last (late reaction; there is
  nothing to repeat on an episode's first step), else with probability 0.05 it sends a uniformly
  random *other* command of its repertoire (slip), else its intention;
- intention, go to ball: |ball.bearing| > t -> turn toward the ball, else walk; with two resources
  walk and that turn together while t < |ball.bearing| < 60;
- intention, avoid obstacle: while obstacle.distance <= 500 and |obstacle.bearing| < 70 -> turn
  away from the obstacle, toward the side of the ball when the obstacle is dead ahead
  (|obstacle.bearing| < 3), else walk;
- both goals (experiment 3): avoidance first, then go to ball.

The repertoire is walk, turn left and turn right; with two resources also walk + turn left and
walk + turn right (a slip picks uniformly among the repertoire without the intended command).
The teacher stops when its goal is reached: the world ends the episode there.
"""

from __future__ import annotations

import random
from collections.abc import Sequence
from typing import Final

import numpy as np

from ebn_core.worlds.actions import Command
from ebn_core.worlds.demonstration import AVOID_OBSTACLE, BOTH, GO_TO_BALL, SKILLS, Situation
from ebn_core.worlds.percepts import PerceptVector
from ebn_core.worlds.protocol import (
    TEACHER_AVOID_BEARING_DEG,
    TEACHER_AVOID_DISTANCE_MM,
    TEACHER_COMBINE_MAX_BEARING_DEG,
    TEACHER_DEAD_AHEAD_DEG,
    TEACHER_LATE_REACTION_PROBABILITY,
    TEACHER_SLIP_PROBABILITY,
    TEACHER_TOLERANCE_DEG,
)

WALK: Final = Command(walk=True)
LEFT: Final = Command(turn=1)
RIGHT: Final = Command(turn=-1)
WALK_LEFT: Final = Command(walk=True, turn=1)
WALK_RIGHT: Final = Command(walk=True, turn=-1)

INTENTION: Final = "intention"
LATE_REACTION: Final = "late_reaction"
SLIP: Final = "slip"


class TeacherError(ValueError):
    """A teacher configured with values outside the protocol."""


def teacher_seed(base_seed: int, index: int) -> int:
    """The seed of demonstration ``index`` of a recording with ``base_seed``.

    Derived through numpy's SeedSequence, so demonstration i is reproducible alone and the seeds of
    neighbouring indices or base seeds are unrelated streams.
    """
    return int(np.random.SeedSequence([int(base_seed), int(index)]).generate_state(1)[0])


def go_to_ball_intention(percepts: PerceptVector, tolerance: float, resources: int = 1) -> Command:
    """What the teacher means to do to reach the ball (no errors)."""
    bearing = float(percepts[1])
    magnitude = abs(bearing)
    if magnitude <= tolerance:
        return WALK
    toward = LEFT if bearing > 0.0 else RIGHT
    if resources == 2 and magnitude < TEACHER_COMBINE_MAX_BEARING_DEG:
        return WALK_LEFT if toward is LEFT else WALK_RIGHT
    return toward


def avoid_obstacle_intention(percepts: PerceptVector) -> Command | None:
    """The avoiding turn when an obstacle is close and in front, else None (no errors)."""
    gap, bearing = float(percepts[2]), float(percepts[3])
    if gap > TEACHER_AVOID_DISTANCE_MM or abs(bearing) >= TEACHER_AVOID_BEARING_DEG:
        return None
    if abs(bearing) < TEACHER_DEAD_AHEAD_DEG:
        return LEFT if float(percepts[1]) >= 0.0 else RIGHT
    return RIGHT if bearing > 0.0 else LEFT


class Teacher:
    """The scripted teacher: exact percepts in, the command of a step out.

    Args:
        seed: Seed of all of its random choices (tolerance, late reactions, slips).
        skill: ``go_to_ball``, ``avoid_obstacle`` or ``both`` (avoidance first).
        resources: 1, or 2 to send walk together with a turn.

    Attributes:
        tolerance: The heading tolerance of the current episode (degrees).
        last_choice: How the last command came about: ``intention``, ``late_reaction`` or ``slip``.
    """

    uses_exact_percepts: Final = True  # the teacher reads the exact world; learners get perceived percepts

    def __init__(self, *, seed: int, skill: str, resources: int = 1) -> None:
        if skill not in SKILLS:
            raise TeacherError(f"unknown skill {skill!r}; expected one of {', '.join(SKILLS)}")
        if resources not in (1, 2):
            raise TeacherError(f"resources must be 1 or 2, not {resources!r}")
        self.seed: Final = int(seed)
        self.skill: Final = skill
        self.resources: Final = resources
        self.repertoire: Final = (
            (WALK, LEFT, RIGHT) if resources == 1 else (WALK, LEFT, RIGHT, WALK_LEFT, WALK_RIGHT)
        )
        self._random = random.Random(self.seed)
        self.tolerance: float | None = None
        self.last_choice: str | None = None
        self._previous: Command | None = None

    def reset(self, situation: Situation | None = None) -> None:
        """Start an episode: draw the heading tolerance and forget the previous action."""
        del situation  # the rules depend only on the percepts
        low, high = TEACHER_TOLERANCE_DEG
        self.tolerance = self._random.uniform(low, high)
        self._previous = None
        self.last_choice = None

    def intention(self, percepts: PerceptVector) -> Command:
        """The command the teacher means to send (its rules without errors)."""
        if self.tolerance is None:
            self.reset()
        assert self.tolerance is not None
        if self.skill in (AVOID_OBSTACLE, BOTH):
            avoid = avoid_obstacle_intention(percepts)
            if avoid is not None:
                return avoid
            if self.skill == AVOID_OBSTACLE:
                return WALK
        assert self.skill in (GO_TO_BALL, BOTH)
        return go_to_ball_intention(percepts, self.tolerance, self.resources)

    def __call__(self, percepts: PerceptVector) -> Command:
        """The command of one step for the exact percepts (PERCEPT_NAMES order)."""
        command, self.last_choice = human_errors(
            self.intention(percepts), self._previous, self.repertoire, self._random
        )
        self._previous = command
        return command


def human_errors(
    intended: Command, previous: Command | None, repertoire: Sequence[Command], draw: random.Random
) -> tuple[Command, str]:
    """PROTOCOL.md's errors of a person on one step: the command given and which choice it was.

    A late reaction (the previous command again) with probability 0.15, else a slip (a uniformly
    random other command of the repertoire) with probability 0.05, else the intention. Both worlds'
    teachers draw through this one rule, in this order, so a seed gives the same errors in each.
    """
    if previous is not None and draw.random() < TEACHER_LATE_REACTION_PROBABILITY:
        return previous, LATE_REACTION
    if draw.random() < TEACHER_SLIP_PROBABILITY:
        return draw.choice([c for c in repertoire if c != intended]), SLIP
    return intended, INTENTION
