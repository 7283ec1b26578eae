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

The **person teacher** (PROTOCOL.md, "The person teacher"; :class:`PersonTeacher`) is this
teacher, or the striker's, deciding on the percepts of d steps before (the first step's while
fewer exist), d drawn once per demonstration (at each reset) from the world's
``PERSON_REACTION_STEPS`` by a stream of its own seeded from the teacher's seed: the wrapped
teacher draws exactly what it draws alone. d goes into the demonstration's metadata
(``reaction_steps``): the truth a lag estimate is checked against, never read by the learner.
"""

from __future__ import annotations

import random
from collections import deque
from collections.abc import Sequence
from typing import Any, Final

import numpy as np

from ebn_core.worlds.actions import Command
from ebn_core.worlds.demonstration import AVOID_OBSTACLE, BOTH, GO_TO_BALL, SKILLS, Situation
from ebn_core.worlds.percepts import PerceptVector
from ebn_core.worlds.protocol import (
    PERSON_REACTION_STEPS,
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

SCRIPTED_TEACHER: Final = "scripted"  # answers the very state it is shown
PERSON_TEACHER: Final = "person"  # the scripted teacher answering d steps late
TEACHER_KINDS: Final = (SCRIPTED_TEACHER, PERSON_TEACHER)
REACTION_STEPS_KEY: Final = "reaction_steps"  # the person teacher's d in a demonstration's metadata
# The index of the reaction's stream in teacher_seed(seed, .): no demonstration index reaches it.
_REACTION_STREAM: Final = 2**40 + 21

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


class ReactionDelay:
    """What a person who reacts d steps late sees: each step's view goes in, the view of step
    max(0, t - d) comes out (the first step's while fewer exist). The person teacher answers
    through it, and a corrector watching a network drive (teaching.corrector) sees through it too.
    """

    def __init__(self, steps: int = 0) -> None:
        self.steps: Final = int(steps)
        self._views: deque[Any] = deque(maxlen=self.steps + 1)

    def see(self, view: Any) -> Any:
        """Take this step's view; the one the person acts on now."""
        self._views.append(view)
        return self._views[0]


class PersonTeacher:
    """A scripted teacher (either world's) answering the percepts of d steps before.

    Step t is decided on the percepts (and, for a teacher that reads it, the pose) of step
    max(0, t - d): what a person saw d steps ago; the wrapped teacher's tolerance, late reactions
    and slips are its own, drawn from its own seed. Everything else (``tolerance``, ``phase``,
    ``last_choice``, ``skill``, ...) is the wrapped teacher's.

    Args:
        teacher: The scripted teacher (:class:`Teacher` or the striker's ``StrikerTeacher``).
        choices: The d to draw from, once per demonstration (at each :meth:`reset`), uniformly.
        reaction: A fixed d instead of a draw (the protocol's calibration at d = 0, 1, 2, ...).

    Attributes:
        reaction_steps: This demonstration's d (None before the first reset).
    """

    def __init__(
        self,
        teacher: Any,
        *,
        choices: Sequence[int] = PERSON_REACTION_STEPS,
        reaction: int | None = None,
    ) -> None:
        if reaction is not None and (isinstance(reaction, bool) or int(reaction) != reaction or reaction < 0):
            raise TeacherError(f"reaction must be a number of steps >= 0, not {reaction!r}")
        if reaction is None and (not choices or any(int(d) != d or d < 0 for d in choices)):
            raise TeacherError(f"reaction choices must be numbers of steps >= 0, not {tuple(choices)!r}")
        self.teacher: Final = teacher
        self.seed: Final = int(teacher.seed)
        self.uses_exact_percepts: Final = bool(getattr(teacher, "uses_exact_percepts", False))
        self.uses_pose: Final = bool(getattr(teacher, "uses_pose", False))
        self.takes_tuples: Final = bool(getattr(teacher, "takes_tuples", False))
        self.choices: Final = tuple(int(d) for d in choices)
        self.fixed_reaction: Final = None if reaction is None else int(reaction)
        # its own stream: the wrapped teacher's draws (tolerance, errors) stay what they are alone
        self._draw = random.Random(teacher_seed(self.seed, _REACTION_STREAM))
        self.reaction_steps: int | None = None
        self._delay = ReactionDelay(0)

    def reset(self, situation: Situation | None = None) -> None:
        """Start a demonstration: the wrapped teacher's reset, this demonstration's d drawn."""
        self.teacher.reset(situation)
        drawn = self._draw.choice(self.choices) if self.choices else 0
        self.reaction_steps = self.fixed_reaction if self.fixed_reaction is not None else drawn
        self._delay = ReactionDelay(self.reaction_steps)

    def __call__(self, percepts: Any, pose: Any = None) -> Command:
        """The command of this step: the wrapped teacher's answer to the percepts of d steps before."""
        if self.reaction_steps is None:
            self.reset()
        # a copy: a caller may reuse its percept array
        if self.takes_tuples:
            seen: Any = tuple(float(v) for v in percepts)
        else:
            seen = np.array(percepts, dtype=np.float64)
        old_percepts, old_pose = self._delay.see((seen, pose))  # step max(0, t - d)
        if self.uses_pose:
            return self.teacher(old_percepts, pose=old_pose)
        return self.teacher(old_percepts)

    def demonstration_metadata(self) -> dict[str, str]:
        """What a demonstration's record carries of this teacher: its d (``reaction_steps``)."""
        return {REACTION_STEPS_KEY: str(self.reaction_steps)}

    def __getattr__(self, name: str) -> Any:
        # the wrapped teacher's state (tolerance, phase, last_choice, skill, ...)
        if name.startswith("__") or name == "teacher":
            raise AttributeError(name)
        return getattr(self.teacher, name)


def policy_metadata(policy: Any) -> dict[str, str]:
    """The record's metadata a policy gives (``demonstration_metadata()``; the person teacher's d)."""
    given = getattr(policy, "demonstration_metadata", None)
    return {str(k): str(v) for k, v in given().items()} if callable(given) else {}


def make_teacher(
    kind: str, *, seed: int, skill: str, resources: int = 1, reaction: int | None = None
) -> Teacher | PersonTeacher:
    """The paper world's teacher of ``kind`` (``scripted`` or ``person``) for one demonstration.

    ``reaction`` fixes the person teacher's d (default: drawn from ``PERSON_REACTION_STEPS``).
    """
    scripted = Teacher(seed=seed, skill=skill, resources=resources)
    if kind == SCRIPTED_TEACHER:
        return scripted
    if kind == PERSON_TEACHER:
        return PersonTeacher(scripted, choices=PERSON_REACTION_STEPS, reaction=reaction)
    raise TeacherError(f"unknown teacher {kind!r}; expected one of {', '.join(TEACHER_KINDS)}")
