"""The scripted corrector: the scripted teacher taking over from a running network by a stated rule.

It stands in for a person watching the robot with a thumb on the deadman (HG-DAgger's gate):

- **about to collide**: an obstacle's gap is at most :attr:`CorrectionRule.danger_gap_mm` within
  :attr:`CorrectionRule.danger_bearing_deg` of straight ahead and the network walks;
- **no progress**: over the last :attr:`CorrectionRule.stall_steps` steps the ball came less than
  :attr:`CorrectionRule.stall_progress_mm` nearer (the robot dithers, circles or walks away).

Then it holds the deadman, driving with the scripted teacher (its rules and its human-like errors,
seeded), for at least :attr:`CorrectionRule.hold_steps` steps and until the trouble is over: no
obstacle in the teacher's avoidance zone and the ball within the teacher's heading tolerance;
then it lets go and the network drives again. It hands back after
:attr:`CorrectionRule.max_hold_steps` at the latest, as a person does who has shown the way out:
the scripted teacher itself dithers among experiment 3's obstacles (19.9 % success alone), and a
corrector that waited for it to settle would record whole episodes of its dithering. Each step it
reports whether it holds the deadman and its command; the arbitration
(:class:`~ebn_core.teaching.arbitration.TwistMux`) decides.

:class:`StrikerCorrector` is the same person in the striker world (PROTOCOL_STRIKER.md), with the
striker's teacher and a rule of its own (:class:`StrikerCorrectionRule`): it takes over when the
robot makes **no progress** toward scoring, that is when over the last ``stall_steps`` steps the
ball came less than ``stall_progress_mm`` nearer the goal and the robot less than that nearer
the teacher's approach point P behind the ball; it hands back once its teacher is pushing the ball
with the ball ahead (within its heading tolerance), after ``hold_steps`` at least and
``max_hold_steps`` at most.

Either corrector takes the **person teacher** (PROTOCOL.md, "The person teacher";
:class:`~ebn_core.worlds.teacher.PersonTeacher`) as its teacher: then the whole person sees late.
The person teacher's d (drawn at each :meth:`ScriptedCorrector.reset`, one per corrected episode)
delays everything the corrector perceives, every step, while the network drives too: its rule
(when to take over, when to hand back) reads the percepts, the network's command and the pose of
d steps before, and its commands are the scripted teacher's answers to them (the person watched
all along, so at a takeover it answers what it saw d steps ago, not the first held step). With the
scripted teacher (d = 0) it is the corrector it always was, step for step.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass
from typing import Any, Final

import numpy as np

from ebn_core.worlds.actions import Command
from ebn_core.worlds.demonstration import Pose, Situation
from ebn_core.worlds.percepts import PerceptVector
from ebn_core.worlds.teacher import PersonTeacher, ReactionDelay, avoid_obstacle_intention

DANGER: Final = "about to collide"
STALL: Final = "no progress"


@dataclass(frozen=True)
class CorrectionRule:
    """When the corrector takes over and how long it holds on."""

    danger_gap_mm: float = 250.0
    danger_bearing_deg: float = 40.0
    stall_steps: int = 25
    stall_progress_mm: float = 200.0
    hold_steps: int = 6
    max_hold_steps: int = 20
    settle_walks: int = 0  # hand back only after this many walks in a row (the way on, shown)

    def __post_init__(self) -> None:
        if self.stall_steps < 1 or self.hold_steps < 1:
            raise ValueError("stall_steps and hold_steps must be >= 1")
        if self.max_hold_steps < self.hold_steps:
            raise ValueError("max_hold_steps must be >= hold_steps")
        if self.settle_walks < 0:
            raise ValueError("settle_walks must be >= 0")


class ScriptedCorrector:
    """The scripted teacher as a person who takes over when the network's episode goes wrong.

    Args:
        teacher: The scripted teacher that drives while the corrector holds the deadman.
        rule: When to take over.

    Attributes:
        holding: True while it holds the deadman.
        reason: Why it took over last (``about to collide`` / ``no progress``), or None.
    """

    uses_exact_percepts: Final = True  # a person watching sees the world as it is

    def __init__(self, teacher: Any, rule: Any = CorrectionRule()) -> None:
        self.teacher = teacher
        self.rule = rule
        self.holding = False
        self.reason: str | None = None
        self._held_for = 0
        self._walks = 0  # walks in a row while holding
        self._distances: deque[float] = deque(maxlen=rule.stall_steps)
        # what the person saw: (percepts, network command, pose) reaction_steps steps ago
        self._delay = ReactionDelay(0)

    @property
    def reaction_steps(self) -> int:
        """How many steps late the corrector sees (the person teacher's d; 0 for the scripted)."""
        return int(getattr(self.teacher, "reaction_steps", None) or 0)

    def reset(self, situation: Situation | None = None) -> None:
        """Start an episode: nothing held, no history (the person teacher draws its d here)."""
        self.teacher.reset(situation)
        self._delay = ReactionDelay(self.reaction_steps)
        self.holding = False
        self.reason = None
        self._held_for = 0
        self._walks = 0
        self._distances.clear()

    def trouble(self, percepts: PerceptVector, network_command: Command) -> str | None:
        """Why the network's episode is going wrong at this step, or None."""
        gap, bearing = float(percepts[2]), float(percepts[3])
        if (
            network_command.walk
            and gap <= self.rule.danger_gap_mm
            and abs(bearing) < self.rule.danger_bearing_deg
        ):
            return DANGER
        if len(self._distances) == self.rule.stall_steps:  # [0]: stall_steps steps ago
            progress = self._distances[0] - float(percepts[0])
            if progress < self.rule.stall_progress_mm:
                return STALL
        return None

    def progress_measure(self, percepts: PerceptVector) -> float:
        """What must shrink for the episode to go well (here the distance to the ball, mm)."""
        return float(percepts[0])

    def step(
        self, percepts: PerceptVector, network_command: Command, pose: Pose | None = None
    ) -> Command | None:
        """The corrector's command while it holds the deadman this step, else None.

        ``pose``: the robot's pose, for a teacher that reads it (the striker's push line). With the
        person teacher the step is decided on what was given ``reaction_steps`` steps before (the
        first step's while fewer exist).
        """
        # a copy: the caller may reuse its percept array while the person still "sees" it
        percepts, network_command, pose = self._delay.see(
            (np.array(percepts, dtype=np.float64), network_command, pose)
        )
        trouble = self.trouble(percepts, network_command)
        self._distances.append(self.progress_measure(percepts))
        if not self.holding and trouble is not None:
            self.holding, self.reason, self._held_for, self._walks = True, trouble, 0, 0
        elif self.holding and (
            self._held_for >= self.rule.max_hold_steps
            or (
                self._held_for >= self.rule.hold_steps
                and self._walks >= getattr(self.rule, "settle_walks", 0)
                and self._settled(percepts)
            )
        ):
            self.holding = False
            self._distances.clear()  # judge the network afresh after handing back
        if not self.holding:
            return None
        self._held_for += 1
        # the person teacher's scripted teacher, answering the (already late) percepts: the
        # PersonTeacher's own delay line saw only the held steps, not what the person watched
        teacher = self.teacher.teacher if isinstance(self.teacher, PersonTeacher) else self.teacher
        if getattr(teacher, "uses_pose", False):
            command: Command = teacher(percepts, pose=pose)
        else:
            command = teacher(percepts)
        self._walks = self._walks + 1 if command.walk else 0
        return command

    def _settled(self, percepts: PerceptVector) -> bool:
        tolerance = self.teacher.tolerance if self.teacher.tolerance is not None else 20.0
        return avoid_obstacle_intention(percepts) is None and abs(float(percepts[1])) <= tolerance


@dataclass(frozen=True)
class StrikerCorrectionRule:
    """When the striker's corrector takes over and how long it holds on (0.1 s steps)."""

    stall_steps: int = 40
    stall_progress_mm: float = 300.0
    hold_steps: int = 10
    max_hold_steps: int = 80
    settle_walks: int = 0  # hand back only after this many walks in a row (pushing, shown)

    def __post_init__(self) -> None:
        if self.stall_steps < 1 or self.hold_steps < 1:
            raise ValueError("stall_steps and hold_steps must be >= 1")
        if self.max_hold_steps < self.hold_steps:
            raise ValueError("max_hold_steps must be >= hold_steps")
        if self.settle_walks < 0:
            raise ValueError("settle_walks must be >= 0")


class StrikerCorrector(ScriptedCorrector):
    """The striker's teacher as a person taking over when the robot makes no progress.

    Args:
        teacher: A :class:`~ebn_core.worlds.striker.teacher.StrikerTeacher` (it reads the pose).
        rule: When to take over.
    """

    def __init__(self, teacher: Any, rule: StrikerCorrectionRule = StrikerCorrectionRule()) -> None:
        super().__init__(teacher, rule)
        self._ball_goal: deque[float] = deque(maxlen=rule.stall_steps)

    def reset(self, situation: Situation | None = None) -> None:
        """Start an episode: nothing held, no history."""
        super().reset(situation)
        self._ball_goal.clear()

    def progress_measure(self, percepts: PerceptVector) -> float:
        """The robot's distance to the approach point P behind the ball (mm)."""
        from ebn_core.worlds.striker.teacher import approach_point

        ball, goal = _striker_points(percepts)
        point = approach_point(ball, goal)
        return math.hypot(*point) * 1000.0

    def trouble(self, percepts: PerceptVector, network_command: Command) -> str | None:
        """``no progress``: neither the ball nearer the goal nor the robot nearer P over the window."""
        ball, goal = _striker_points(percepts)
        ball_goal = math.hypot(goal[0] - ball[0], goal[1] - ball[1]) * 1000.0
        full = len(self._ball_goal) == self.rule.stall_steps
        stalled = (
            full
            and len(self._distances) == self.rule.stall_steps
            and self._ball_goal[0] - ball_goal < self.rule.stall_progress_mm
            and self._distances[0] - self.progress_measure(percepts) < self.rule.stall_progress_mm
        )
        self._ball_goal.append(ball_goal)
        return STALL if stalled else None

    def step(
        self, percepts: PerceptVector, network_command: Command, pose: Pose | None = None
    ) -> Command | None:
        """As :meth:`ScriptedCorrector.step`; after handing back the window starts afresh."""
        was_holding = self.holding
        command = super().step(percepts, network_command, pose)
        if was_holding and not self.holding:
            self._ball_goal.clear()
        return command

    def _settled(self, percepts: PerceptVector) -> bool:
        from ebn_core.worlds.striker.teacher import PUSH

        return self.teacher.phase == PUSH and abs(float(percepts[1])) <= self.teacher.tolerance


def _striker_points(percepts: PerceptVector) -> tuple[tuple[float, float], tuple[float, float]]:
    """Ball and goal centre in the robot frame (metres) from the striker's percepts."""

    def point(distance_mm: float, bearing_deg: float) -> tuple[float, float]:
        angle = math.radians(bearing_deg)
        return (distance_mm / 1000.0 * math.cos(angle), distance_mm / 1000.0 * math.sin(angle))

    return point(float(percepts[0]), float(percepts[1])), point(float(percepts[2]), float(percepts[3]))
