"""The protocol's 2D world: a robot disk walking and turning on an open plane among obstacles.

Units of the protocol (mm, degrees) at the interface; inside, the world keeps its state in the
units of ``/odom`` (metres and a yaw quaternion z, w with w >= 0), so that the ground truth a bag
stores reads back bit-for-bit (:func:`ebn_core.io.wire.pose_from_odometry`). Every step it computes
the exact Cartesian state in the robot frame (ball and obstacle centres in base_link, metres), the
percepts from it with :func:`ebn_core.worlds.percepts.percepts_from_positions`, and the outcome from the
exact percepts. Only what the robot perceives (:meth:`Field.observe`, :meth:`Field.percepts`) is
noisy; the draws are taken eagerly each step so a run's noise does not depend on who looked.

Plain ``math`` per step (no numpy): the step with ten obstacles takes a few microseconds.
"""

from __future__ import annotations

import math
from typing import Final

import numpy as np
import numpy.typing as npt

from ebn_core.worlds.actions import Command
from ebn_core.worlds.demonstration import AVOID_OBSTACLE, COLLISION, SKILLS, SUCCESS, TIMEOUT, Pose, Situation
from ebn_core.worlds.geometry import pose_from_odometry, yaw_quaternion
from ebn_core.worlds.percepts import (
    Percepts,
    Point,
    noise_draw_count,
    noisy_positions,
    percepts_from_positions,
)
from ebn_core.worlds.protocol import (
    AVOID_OBSTACLE_DISTANCE_MM,
    GO_TO_BALL_BEARING_DEG,
    GO_TO_BALL_DISTANCE_MM,
    STEP_PERIOD_S,
    TURN_STEP_DEG,
    WALK_STEP_MM,
)

_WALK_M: Final = WALK_STEP_MM / 1000.0
_TURN_COS: Final = math.cos(math.radians(TURN_STEP_DEG) / 2.0)
_TURN_SIN: Final = math.sin(math.radians(TURN_STEP_DEG) / 2.0)


class WorldError(ValueError):
    """A command or situation the world cannot run (the message says why)."""


def goal_reached(skill: str, percepts: Percepts) -> bool:
    """Whether the exact percepts satisfy the success condition of ``skill`` (collisions aside).

    go to ball: ball.distance <= 300 and |ball.bearing| <= 20; avoid obstacle: obstacle.distance >
    500; both: the go-to-ball goal (the collision check is the world's).
    """
    if skill == AVOID_OBSTACLE:
        return percepts[2] > AVOID_OBSTACLE_DISTANCE_MM
    return percepts[0] <= GO_TO_BALL_DISTANCE_MM and abs(percepts[1]) <= GO_TO_BALL_BEARING_DEG


class Field:
    """One episode of the protocol's world, from a situation to its outcome.

    Args:
        situation: Where robot, ball and obstacles start, the skill and the step limit.
        noise_ratio: The perception noise ratio r; None takes the situation's.
        noise_seed: Seed of the perception noise (only used when r > 0).
        resources: 1 (a step holds at most one action) or 2 (a turn and walk in one step: turn
            first, then walk along the new heading).
    """

    def __init__(
        self,
        situation: Situation,
        *,
        noise_ratio: float | None = None,
        noise_seed: int = 0,
        resources: int = 1,
    ) -> None:
        if resources not in (1, 2):
            raise WorldError(f"resources must be 1 or 2, not {resources!r}")
        if situation.skill not in SKILLS:
            raise WorldError(f"situation {situation.name}: unknown skill {situation.skill!r}")
        if situation.step_limit < 1:
            raise WorldError(f"situation {situation.name}: step_limit must be >= 1")
        ratio = situation.noise_ratio if noise_ratio is None else float(noise_ratio)
        if not (ratio >= 0.0 and math.isfinite(ratio)):
            raise WorldError(f"noise_ratio must be a finite number >= 0, not {ratio!r}")
        self.situation: Final = situation
        self.resources: Final = resources
        self.noise_ratio: Final = ratio
        self.noise_seed: Final = noise_seed
        self._rng = np.random.default_rng(noise_seed) if ratio > 0.0 else None
        self._x = situation.robot.x / 1000.0
        self._y = situation.robot.y / 1000.0
        self._qz, self._qw = yaw_quaternion(situation.robot.heading)
        self._ball = (situation.ball[0] / 1000.0, situation.ball[1] / 1000.0)
        self._obstacles = tuple((x / 1000.0, y / 1000.0) for x, y in situation.obstacles)
        self._steps = 0
        self._outcome: str | None = None
        self._update()

    @property
    def steps(self) -> int:
        """Steps taken so far."""
        return self._steps

    @property
    def outcome(self) -> str | None:
        """None while running, else ``success``, ``collision`` or ``timeout``."""
        return self._outcome

    @property
    def done(self) -> bool:
        """True once the episode has ended."""
        return self._outcome is not None

    @property
    def pose(self) -> Pose:
        """The ground-truth pose (mm, degrees), as /odom carries it."""
        return pose_from_odometry(self._x, self._y, self._qz, self._qw)

    def odometry(self) -> tuple[float, float, float, float]:
        """The ground-truth pose in /odom's terms: (x m, y m, quaternion z, quaternion w)."""
        return (self._x, self._y, self._qz, self._qw)

    def world_positions(self) -> tuple[Point, tuple[Point, ...]]:
        """The ball and obstacle centres in the odom frame, metres (for markers and pictures)."""
        return self._ball, self._obstacles

    def observe(self) -> tuple[Point, tuple[Point, ...]]:
        """What the robot perceives: (ball, obstacles) centres in base_link, metres (noisy if r > 0)."""
        return self._perceived_ball, self._perceived_obstacles

    def exact_state(self) -> tuple[Point, tuple[Point, ...]]:
        """The exact (ball, obstacles) centres in base_link, metres."""
        return self._exact_ball, self._exact_obstacles

    def percept_values(self) -> Percepts:
        """The perceived percepts as a tuple (PERCEPT_NAMES order)."""
        return self._perceived_percepts

    def exact_percept_values(self) -> Percepts:
        """The exact percepts as a tuple (PERCEPT_NAMES order)."""
        return self._exact_percepts

    def percepts(self) -> npt.NDArray[np.float64]:
        """The perceived percepts, float64 array of shape (4,)."""
        return np.array(self._perceived_percepts, dtype=np.float64)

    def exact_percepts(self) -> npt.NDArray[np.float64]:
        """The exact percepts, float64 array of shape (4,)."""
        return np.array(self._exact_percepts, dtype=np.float64)

    def step(self, command: Command) -> str | None:
        """Apply one step's command and return the outcome (None while the episode runs).

        Raises:
            WorldError: The episode has ended, or a one-resource world got walk and a turn at once.
        """
        if self._outcome is not None:
            raise WorldError(f"situation {self.situation.name}: the episode has ended ({self._outcome})")
        turn = command.turn
        if command.walk and turn and self.resources == 1:
            raise WorldError(f"command {command.label} combines two actions, but the world has one resource")
        if turn:
            s = _TURN_SIN * turn
            z, w = self._qz, self._qw
            z, w = z * _TURN_COS + w * s, w * _TURN_COS - z * s
            self._qz, self._qw = (-z, -w) if w < 0.0 else (z, w)
        if command.walk:
            z, w = self._qz, self._qw
            self._x += _WALK_M * (w * w - z * z)
            self._y += _WALK_M * (2.0 * w * z)
        self._steps += 1
        self._update()
        return self._outcome

    def step_twist(self, linear_x: float, linear_y: float, angular_z: float) -> str | None:
        """Apply one step of a velocity held for the step period (m/s, rad/s in base_link; any Twist
        a skill's actions declare: strafing, backing up) and return the outcome.

        The robot turns by ``angular_z`` x period first, then moves ``(linear_x, linear_y)`` x period
        along its new heading, as a command's turn comes before its walk. Non-finite values count
        as zero.

        Raises:
            WorldError: The episode has ended.
        """
        if self._outcome is not None:
            raise WorldError(f"situation {self.situation.name}: the episode has ended ({self._outcome})")
        values = [v if math.isfinite(v) else 0.0 for v in (linear_x, linear_y, angular_z)]
        forward, left, turn = (v * STEP_PERIOD_S for v in values)
        if turn:
            c, s = math.cos(turn / 2.0), math.sin(turn / 2.0)
            z, w = self._qz, self._qw
            z, w = z * c + w * s, w * c - z * s
            self._qz, self._qw = (-z, -w) if w < 0.0 else (z, w)
        if forward or left:
            z, w = self._qz, self._qw
            cos, sin = w * w - z * z, 2.0 * w * z
            self._x += forward * cos - left * sin
            self._y += forward * sin + left * cos
        self._steps += 1
        self._update()
        return self._outcome

    def _update(self) -> None:
        z, w = self._qz, self._qw
        cos, sin = w * w - z * z, 2.0 * w * z
        x, y = self._x, self._y
        dx, dy = self._ball[0] - x, self._ball[1] - y
        ball = (cos * dx + sin * dy, cos * dy - sin * dx)
        obstacles = tuple(
            (cos * (ox - x) + sin * (oy - y), cos * (oy - y) - sin * (ox - x)) for ox, oy in self._obstacles
        )
        exact = percepts_from_positions(ball, obstacles)
        self._exact_ball, self._exact_obstacles, self._exact_percepts = ball, obstacles, exact
        if self._rng is None:
            self._perceived_ball, self._perceived_obstacles = ball, obstacles
            self._perceived_percepts = exact
        else:
            normals = self._rng.standard_normal(noise_draw_count(len(obstacles))).tolist()
            self._perceived_ball, self._perceived_obstacles = noisy_positions(
                ball, obstacles, self.noise_ratio, normals
            )
            self._perceived_percepts = percepts_from_positions(
                self._perceived_ball, self._perceived_obstacles
            )
        if obstacles and exact[2] <= 0.0:
            self._outcome = COLLISION
        elif goal_reached(self.situation.skill, exact):
            self._outcome = SUCCESS
        elif self._steps >= self.situation.step_limit:
            self._outcome = TIMEOUT
