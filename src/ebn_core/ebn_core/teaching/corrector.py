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
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass
from typing import Final

from ebn_core.worlds.actions import Command
from ebn_core.worlds.demonstration import Situation
from ebn_core.worlds.percepts import PerceptVector
from ebn_core.worlds.teacher import Teacher, avoid_obstacle_intention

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

    def __post_init__(self) -> None:
        if self.stall_steps < 1 or self.hold_steps < 1:
            raise ValueError("stall_steps and hold_steps must be >= 1")
        if self.max_hold_steps < self.hold_steps:
            raise ValueError("max_hold_steps must be >= hold_steps")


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

    def __init__(self, teacher: Teacher, rule: CorrectionRule = CorrectionRule()) -> None:
        self.teacher = teacher
        self.rule = rule
        self.holding = False
        self.reason: str | None = None
        self._held_for = 0
        self._distances: deque[float] = deque(maxlen=rule.stall_steps)

    def reset(self, situation: Situation | None = None) -> None:
        """Start an episode: nothing held, no history."""
        self.teacher.reset(situation)
        self.holding = False
        self.reason = None
        self._held_for = 0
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

    def step(self, percepts: PerceptVector, network_command: Command) -> Command | None:
        """The corrector's command while it holds the deadman this step, else None."""
        trouble = self.trouble(percepts, network_command)
        self._distances.append(float(percepts[0]))
        if not self.holding and trouble is not None:
            self.holding, self.reason, self._held_for = True, trouble, 0
        elif self.holding and (
            self._held_for >= self.rule.max_hold_steps
            or (self._held_for >= self.rule.hold_steps and self._settled(percepts))
        ):
            self.holding = False
            self._distances.clear()  # judge the network afresh after handing back
        if not self.holding:
            return None
        self._held_for += 1
        return self.teacher(percepts)

    def _settled(self, percepts: PerceptVector) -> bool:
        tolerance = self.teacher.tolerance if self.teacher.tolerance is not None else 20.0
        return avoid_obstacle_intention(percepts) is None and abs(float(percepts[1])) <= tolerance
