"""From what the robot perceives (positions in its own frame) to the four percepts of the protocol.

The canonical perceived state of a step is Cartesian, in the robot frame ``base_link`` (REP 103:
metres, x forward, y left), float64: the ball's position and each perceived obstacle's position.
:func:`percepts_from_positions` is the ONE function that turns it into the percepts, in
:data:`~ebn_core.worlds.protocol.PERCEPT_NAMES` order:

- ``ball.distance`` = hypot(x, y) * 1000 (mm, centre to centre);
- ``ball.bearing`` = degrees(atan2(y, x)), in (-180, 180];
- ``obstacle.distance`` = (nearest obstacle's centre distance) * 1000 - 300 (the gap, mm);
- ``obstacle.bearing`` = that obstacle's bearing; with no obstacle 5000 and 0.

The simulator, the bag reader and the ROS executor all call it on the same float64 positions (the
bag stores the positions, not the percepts), so the same bits come out in every process.

Noise (experiment 4, ratio r) is applied in polar terms, exactly as the protocol states it, and then
converted back to the Cartesian perceived positions, which are what the robot "sees":

- ball: distance' = max(0, distance * (1 + r N(0,1))), bearing' = wrap(bearing + r * 90 * N(0,1));
- each obstacle independently, in the situation's order: gap' = max(0, gap * (1 + r N(0,1))),
  bearing' = wrap(bearing + r * 90 * N(0,1)); its perceived centre lies at (gap' + 300) mm;
- the draws of one step are taken in the fixed order ball distance, ball bearing, then (gap,
  bearing) of obstacle 0, 1, ... (:func:`noise_draw_count` of them);
- the no-obstacle values (5000, 0) are not noised: with no obstacle there is nothing to perceive.

Because the noised obstacles are perceived separately, the nearest *perceived* obstacle may differ
from the nearest true one, as it would for a robot.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Final

import numpy as np
import numpy.typing as npt

from ebn_core.worlds.protocol import (
    NO_OBSTACLE_BEARING_DEG,
    NO_OBSTACLE_DISTANCE_MM,
    NOISE_BEARING_SCALE_DEG,
    OBSTACLE_CLEARANCE_MM,
    PERCEPT_NAMES,
)

Point = tuple[float, float]
Percepts = tuple[float, float, float, float]
# what policies and validators accept: a tuple, a list or a float64 array of the four percepts
PerceptVector = Sequence[float] | npt.NDArray[np.float64]

_MM_PER_M: Final = 1000.0


def wrap_degrees(angle: float) -> float:
    """The angle in (-180, 180] degrees."""
    angle = math.fmod(angle, 360.0)
    if angle <= -180.0:
        angle += 360.0
    elif angle > 180.0:
        angle -= 360.0
    return angle


def bearing_degrees(x: float, y: float) -> float:
    """The bearing of a point in the robot frame, degrees in (-180, 180] (left positive)."""
    bearing = math.degrees(math.atan2(y, x))
    # atan2 gives -pi for (x < 0, y = -0.0); the protocol's interval is open at -180.
    return 180.0 if bearing == -180.0 else bearing


def percepts_from_positions(ball: Point, obstacles: Sequence[Point]) -> Percepts:
    """The four percepts of a perceived state (positions in base_link, metres).

    Args:
        ball: The ball's centre (x, y) in the robot frame, metres.
        obstacles: Each perceived obstacle's centre (x, y) in the robot frame, metres.

    Returns:
        (ball.distance mm, ball.bearing deg, obstacle.distance mm, obstacle.bearing deg).
    """
    bx, by = ball
    ball_distance = math.hypot(bx, by) * _MM_PER_M
    ball_bearing = bearing_degrees(bx, by)
    if not obstacles:
        return (ball_distance, ball_bearing, NO_OBSTACLE_DISTANCE_MM, NO_OBSTACLE_BEARING_DEG)
    nearest = math.inf
    nx = ny = 0.0
    for ox, oy in obstacles:
        distance = math.hypot(ox, oy)
        # strict '<': ties go to the first obstacle in order, the same in every process
        if distance < nearest:
            nearest, nx, ny = distance, ox, oy
    return (ball_distance, ball_bearing, nearest * _MM_PER_M - OBSTACLE_CLEARANCE_MM, bearing_degrees(nx, ny))


def percept_array(ball: Point, obstacles: Sequence[Point]) -> npt.NDArray[np.float64]:
    """:func:`percepts_from_positions` as a float64 array of shape (4,)."""
    return np.array(percepts_from_positions(ball, obstacles), dtype=np.float64)


def noise_draw_count(obstacle_count: int) -> int:
    """How many N(0, 1) draws one noisy step takes: 2 for the ball, 2 per obstacle."""
    return 2 + 2 * obstacle_count


def _polar_to_point(distance_m: float, bearing_deg: float) -> Point:
    angle = math.radians(bearing_deg)
    return (distance_m * math.cos(angle), distance_m * math.sin(angle))


def noisy_positions(
    ball: Point, obstacles: Sequence[Point], ratio: float, normals: Sequence[float]
) -> tuple[Point, tuple[Point, ...]]:
    """The perceived positions of an exact state under the protocol's noise at ``ratio``.

    Args:
        ball: The exact ball position in base_link, metres.
        obstacles: The exact obstacle positions in base_link, metres.
        ratio: The noise ratio r (0.05 is 5 %).
        normals: Standard normal draws, :func:`noise_draw_count` of them, in the documented order.

    Returns:
        (ball, obstacles): the perceived positions, metres.
    """
    needed = noise_draw_count(len(obstacles))
    if len(normals) < needed:
        raise ValueError(f"noisy_positions needs {needed} normal draws, got {len(normals)}")
    bearing_scale = ratio * NOISE_BEARING_SCALE_DEG
    bx, by = ball
    distance = max(0.0, math.hypot(bx, by) * _MM_PER_M * (1.0 + ratio * normals[0]))
    bearing = wrap_degrees(bearing_degrees(bx, by) + bearing_scale * normals[1])
    noisy_ball = _polar_to_point(distance / _MM_PER_M, bearing)
    noisy_obstacles = []
    for k, (ox, oy) in enumerate(obstacles):
        gap = math.hypot(ox, oy) * _MM_PER_M - OBSTACLE_CLEARANCE_MM
        gap = max(0.0, gap * (1.0 + ratio * normals[2 + 2 * k]))
        obstacle_bearing = wrap_degrees(bearing_degrees(ox, oy) + bearing_scale * normals[3 + 2 * k])
        noisy_obstacles.append(_polar_to_point((gap + OBSTACLE_CLEARANCE_MM) / _MM_PER_M, obstacle_bearing))
    return noisy_ball, tuple(noisy_obstacles)


def validate_percepts(percepts: PerceptVector) -> str | None:
    """Why a percept vector cannot be acted on, or None when it is valid.

    Rejects a wrong length, NaN or infinite values, a negative ball distance, an obstacle gap below
    -300 (a centre distance below 0: the gap itself is negative during a collision) and bearings
    outside [-180, 180].
    """
    if len(percepts) != len(PERCEPT_NAMES):
        return f"expected {len(PERCEPT_NAMES)} percepts, got {len(percepts)}"
    for name, value in zip(PERCEPT_NAMES, percepts, strict=True):
        value = float(value)
        if math.isnan(value):
            return f"{name} is NaN"
        if math.isinf(value):
            return f"{name} is infinite"
    ball_distance, ball_bearing, obstacle_distance, obstacle_bearing = (float(v) for v in percepts)
    if ball_distance < 0.0:
        return f"ball.distance {ball_distance:g} is negative"
    if obstacle_distance < -OBSTACLE_CLEARANCE_MM:
        return f"obstacle.distance {obstacle_distance:g} is below -{OBSTACLE_CLEARANCE_MM:g}"
    for name, bearing in (("ball.bearing", ball_bearing), ("obstacle.bearing", obstacle_bearing)):
        if not -180.0 <= bearing <= 180.0:
            return f"{name} {bearing:g} is outside [-180, 180]"
    return None


def validate_positions(ball: Point, obstacles: Sequence[Point]) -> str | None:
    """Why a perceived state (base_link positions) cannot be acted on, or None when it is valid."""
    for label, (x, y) in [("ball", ball), *((f"obstacle {k}", p) for k, p in enumerate(obstacles))]:
        if not (math.isfinite(x) and math.isfinite(y)):
            return f"{label} position ({x}, {y}) is not finite"
    return validate_percepts(percepts_from_positions(ball, obstacles))
