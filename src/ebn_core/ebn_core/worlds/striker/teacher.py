"""The striker's scripted, human-like teacher (``PROTOCOL_STRIKER.md``, "The scripted teacher").

Rules, as a person plays (all from the percepts, in the robot frame; goal = the goal's centre):

- **approach**: go to P = ball - 0.35 m (goal - ball)/|goal - ball|, steering as the paper's
  teacher does (turn toward the target while its bearing exceeds the episode's tolerance t, else
  walk; with two resources walk and turn together while t < |bearing| < 60 deg). When the ball
  lies between the robot and P (within 0.30 m of the straight path), the target is a waypoint
  0.45 m beside the ball on the path's side away from it, so the robot passes beside the ball;
- **align**: at P (within 0.15 m, the robot's radius), turn to face the goal through the ball
  (until the ball's bearing is within t);
- **push**: walk into the ball, keeping it ahead (turn toward it when its bearing exceeds t).
  The push line is the ball-to-goal line when the push starts; when the ball drifts more than
  0.25 m off it, or gets more than 0.6 m away (ours: it was kicked away), approach P again.

The teacher remembers the push line in field coordinates, as a person does; it reads the robot's
pose (odometry) for that alone. Errors as PROTOCOL.md: tolerance t ~ U(9, 20) deg per episode,
15 % of steps late (the previous command again), 5 % slips (a random other command).

The person teacher of this world (:func:`make_striker_teacher` ``person``) is this teacher answering
the percepts and pose of d steps before, d from {2, 3} (PROTOCOL.md, "The person teacher").

Avoidance (the avoidance skill, and experiment 6's "both rules, avoidance first"): while the
nearest obstacle's gap is below 0.2 m and it lies within +-60 deg ahead, turn away from it
(toward the ball's side when it is dead ahead, within 3 deg, as PROTOCOL.md's teacher); with two
resources walk while turning once it is more than 30 deg off ahead. The avoidance skill alone
walks otherwise.
"""

from __future__ import annotations

import math
import random
from typing import Final

from ebn_core.worlds.actions import Command
from ebn_core.worlds.demonstration import Pose, Situation
from ebn_core.worlds.percepts import PerceptVector, bearing_degrees
from ebn_core.worlds.striker.protocol import (
    APPROACH_OFFSET_M,
    ARRIVAL_RADIUS_M,
    DRIFT_LIMIT_M,
    GOAL_CENTRE_M,
    PASS_CLEARANCE_M,
    PASS_OFFSET_M,
    PERSON_REACTION_STEPS,
    STRIKER,
    STRIKER_AVOID,
    STRIKER_BOTH,
    STRIKER_SKILLS,
    TEACHER_AVOID_BEARING_DEG,
    TEACHER_AVOID_GAP_M,
    TEACHER_AVOID_WALK_BEARING_DEG,
    TEACHER_COMBINE_MAX_BEARING_DEG,
    TEACHER_TOLERANCE_DEG,
)
from ebn_core.worlds.teacher import (
    INTENTION,
    LEFT,
    PERSON_TEACHER,
    RIGHT,
    SCRIPTED_TEACHER,
    TEACHER_KINDS,
    WALK,
    WALK_LEFT,
    WALK_RIGHT,
    PersonTeacher,
    human_errors,
)

APPROACH: Final = "approach"
ALIGN: Final = "align"
PUSH: Final = "push"
LOST_BALL_M: Final = 0.6  # (ours) push -> approach when the ball is this far from the robot's centre
_DEAD_AHEAD_DEG: Final = 3.0
_MM: Final = 1000.0
PoseValues = tuple[float, float, float]  # x mm, y mm, heading deg (odometry)
PoseLike = Pose | PoseValues


class StrikerTeacherError(ValueError):
    """A teacher configured with values outside the protocol."""


def _point(distance_mm: float, bearing_deg: float) -> tuple[float, float]:
    angle = math.radians(bearing_deg)
    return (distance_mm / _MM * math.cos(angle), distance_mm / _MM * math.sin(angle))


def steer(bearing: float, tolerance: float, resources: int) -> Command:
    """Head for a target at ``bearing`` degrees: turn toward it beyond the tolerance, else walk."""
    magnitude = abs(bearing)
    if magnitude <= tolerance:
        return WALK
    if resources == 2 and magnitude < TEACHER_COMBINE_MAX_BEARING_DEG:
        return WALK_LEFT if bearing > 0.0 else WALK_RIGHT
    return LEFT if bearing > 0.0 else RIGHT


def approach_point(ball: tuple[float, float], goal: tuple[float, float]) -> tuple[float, float]:
    """P = ball - 0.35 m (goal - ball)/|goal - ball| (any frame; metres)."""
    dx, dy = goal[0] - ball[0], goal[1] - ball[1]
    norm = math.hypot(dx, dy) or 1.0
    return (ball[0] - APPROACH_OFFSET_M * dx / norm, ball[1] - APPROACH_OFFSET_M * dy / norm)


def approach_target(ball: tuple[float, float], point: tuple[float, float]) -> tuple[float, float]:
    """Where to walk to reach ``point`` without touching the ball (robot frame, robot at 0).

    The point itself, unless the ball lies within 0.30 m of the straight path to it (and before
    it): then a waypoint 0.45 m beside the ball, on the side of the path away from the ball.
    """
    length = math.hypot(*point)
    if length < 1e-9:
        return point
    ux, uy = point[0] / length, point[1] / length
    along = ball[0] * ux + ball[1] * uy
    across = ball[1] * ux - ball[0] * uy  # > 0: the ball lies left of the path
    if not (0.0 < along < length and abs(across) < PASS_CLEARANCE_M):
        return point
    side = -1.0 if across > 0.0 else 1.0  # pass on the other side
    return (ball[0] - side * PASS_OFFSET_M * uy, ball[1] + side * PASS_OFFSET_M * ux)


def avoidance(percepts: PerceptVector, target_bearing: float, resources: int) -> Command | None:
    """The avoiding command while the nearest obstacle is close and ahead, else None."""
    if len(percepts) < 6:
        return None
    gap, bearing = float(percepts[4]) / _MM, float(percepts[5])
    if gap >= TEACHER_AVOID_GAP_M or abs(bearing) >= TEACHER_AVOID_BEARING_DEG:
        return None
    away_left = target_bearing >= 0.0 if abs(bearing) < _DEAD_AHEAD_DEG else bearing < 0.0
    walk = resources == 2 and abs(bearing) > TEACHER_AVOID_WALK_BEARING_DEG
    if away_left:
        return WALK_LEFT if walk else LEFT
    return WALK_RIGHT if walk else RIGHT


class StrikerTeacher:
    """The striker's scripted teacher: percepts (and the pose, for the push line) in, a command out.

    Args:
        seed: Seed of all its random choices (tolerance, late reactions, slips).
        skill: ``striker``, ``striker_avoid`` or ``striker_both`` (avoidance first).
        resources: 1, or 2 to send walk together with a turn.
        errors: False for the error-free teacher (no late reactions or slips, tolerance still drawn).

    Attributes:
        tolerance: This episode's heading tolerance (degrees).
        phase: approach, align or push.
        last_choice: intention, late_reaction or slip.
    """

    uses_exact_percepts: Final = True
    uses_pose: Final = True  # a Pose or an (x mm, y mm, heading deg) tuple
    takes_tuples: Final = True  # percepts as any sequence of floats

    def __init__(self, *, seed: int, skill: str = STRIKER, resources: int = 1, errors: bool = True) -> None:
        if skill not in STRIKER_SKILLS:
            raise StrikerTeacherError(f"unknown skill {skill!r}; expected one of {', '.join(STRIKER_SKILLS)}")
        if resources not in (1, 2):
            raise StrikerTeacherError(f"resources must be 1 or 2, not {resources!r}")
        self.seed: Final = int(seed)
        self.skill: Final = skill
        self.resources: Final = resources
        self.errors: Final = errors
        self.repertoire: Final = (
            (WALK, LEFT, RIGHT) if resources == 1 else (WALK, LEFT, RIGHT, WALK_LEFT, WALK_RIGHT)
        )
        self._random = random.Random(self.seed)
        self.tolerance = 0.0
        self.phase = APPROACH
        self.last_choice: str | None = None
        self._previous: Command | None = None
        self._line: tuple[tuple[float, float], tuple[float, float]] | None = None
        self.reset()

    def reset(self, situation: Situation | None = None) -> None:
        """Start an episode: draw the tolerance, forget the previous command and the push line."""
        del situation
        low, high = TEACHER_TOLERANCE_DEG
        self.tolerance = self._random.uniform(low, high)
        self.phase = APPROACH
        self._previous = None
        self._line = None
        self.last_choice = None

    def intention(self, percepts: PerceptVector, pose: PoseLike | None = None) -> Command:
        """The command the teacher means to send (its rules, no errors)."""
        if isinstance(pose, Pose):
            pose = (pose.x, pose.y, pose.heading)
        ball = _point(float(percepts[0]), float(percepts[1]))
        goal = _point(float(percepts[2]), float(percepts[3]))
        if self.skill == STRIKER_AVOID:
            return avoidance(percepts, float(percepts[1]), self.resources) or WALK
        striker = self._striker(ball, goal, pose)
        if self.skill == STRIKER_BOTH:
            avoid = avoidance(percepts, float(percepts[1]), self.resources)
            if avoid is not None:
                return avoid
        return striker

    def _striker(
        self, ball: tuple[float, float], goal: tuple[float, float], pose: PoseValues | None
    ) -> Command:
        point = approach_point(ball, goal)
        ball_distance = math.hypot(*ball)
        if self.phase == PUSH and (ball_distance > LOST_BALL_M or self._drifted(ball, pose)):
            self.phase = APPROACH
        if self.phase == ALIGN and math.hypot(*point) > 2.0 * ARRIVAL_RADIUS_M:
            self.phase = APPROACH
        if self.phase == APPROACH and math.hypot(*point) <= ARRIVAL_RADIUS_M:
            self.phase = ALIGN
        ball_bearing = bearing_degrees(*ball)
        if self.phase == ALIGN:
            if abs(ball_bearing) > self.tolerance:
                return LEFT if ball_bearing > 0.0 else RIGHT
            self.phase = PUSH
            self._line = self._push_line(ball, pose)
        if self.phase == PUSH:
            return steer(ball_bearing, self.tolerance, self.resources)
        target = approach_target(ball, point)
        return steer(bearing_degrees(*target), self.tolerance, self.resources)

    def _push_line(
        self, ball: tuple[float, float], pose: PoseValues | None
    ) -> tuple[tuple[float, float], tuple[float, float]] | None:
        if pose is None:
            return None
        return (_to_field(ball, pose), GOAL_CENTRE_M)

    def _drifted(self, ball: tuple[float, float], pose: PoseValues | None) -> bool:
        if self._line is None or pose is None:
            return False
        (ax, ay), (gx, gy) = self._line
        bx, by = _to_field(ball, pose)
        dx, dy = gx - ax, gy - ay
        norm = math.hypot(dx, dy) or 1.0
        return abs((bx - ax) * dy - (by - ay) * dx) / norm > DRIFT_LIMIT_M

    def __call__(self, percepts: PerceptVector, pose: PoseLike | None = None) -> Command:
        """The command of one step (percepts in the episode's percept-name order; the pose is the
        odometry's, a Pose or an (x mm, y mm, heading deg) tuple)."""
        intended = self.intention(percepts, pose)
        if not self.errors:
            command, self.last_choice = intended, INTENTION
        else:
            command, self.last_choice = human_errors(intended, self._previous, self.repertoire, self._random)
        self._previous = command
        return command


def _to_field(point: tuple[float, float], pose: PoseValues) -> tuple[float, float]:
    x, y, heading_deg = pose
    heading = math.radians(heading_deg)
    cos, sin = math.cos(heading), math.sin(heading)
    return (x / _MM + cos * point[0] - sin * point[1], y / _MM + sin * point[0] + cos * point[1])


def make_striker_teacher(
    kind: str,
    *,
    seed: int,
    skill: str = STRIKER,
    resources: int = 1,
    errors: bool = True,
    reaction: int | None = None,
) -> StrikerTeacher | PersonTeacher:
    """The striker world's teacher of ``kind`` (``scripted`` or ``person``) for one demonstration.

    ``reaction`` fixes the person teacher's d (default: drawn from this world's
    ``PERSON_REACTION_STEPS``, {2, 3} at 10 Hz).
    """
    scripted = StrikerTeacher(seed=seed, skill=skill, resources=resources, errors=errors)
    if kind == SCRIPTED_TEACHER:
        return scripted
    if kind == PERSON_TEACHER:
        return PersonTeacher(scripted, choices=PERSON_REACTION_STEPS, reaction=reaction)
    raise StrikerTeacherError(f"unknown teacher {kind!r}; expected one of {', '.join(TEACHER_KINDS)}")
