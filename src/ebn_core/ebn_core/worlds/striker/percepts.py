"""The striker's percepts: ball, goal and nearest obstacle in base_link, with the protocol's noise.

As in the paper's world (:mod:`ebn_core.worlds.percepts`) the percepts come from positions in the
robot frame (metres, x forward, y left) by one function, :func:`striker_percepts`:

- ``ball.distance`` / ``ball.bearing``: centre to centre, mm and degrees in (-180, 180];
- ``goal.distance`` / ``goal.bearing``: to the goal's centre (4.75, 0), 0.25 m behind the mouth;
- with obstacles: ``obstacle.distance`` (the gap: centre distance - 0.30 m, mm) and
  ``obstacle.bearing`` of the nearest one; no obstacle at all: 5000 mm and 0 degrees.

Noise at ratio r (PROTOCOL.md): each distance d' = max(0, d (1 + r N)), each bearing
b' = wrap(b + r 90 N), every object independently; the draws of one step are, in order, ball
distance, ball bearing, goal distance, goal bearing, then (gap, bearing) of obstacle 0, 1, ...
The nearest obstacle is chosen among the perceived ones.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Final

from ebn_core.worlds.percepts import Point, bearing_degrees, wrap_degrees
from ebn_core.worlds.striker.protocol import (
    GOAL_CENTRE_M,
    NO_OBSTACLE_BEARING_DEG,
    NO_OBSTACLE_DISTANCE_MM,
    NOISE_BEARING_SCALE_DEG,
    OBSTACLE_CLEARANCE_M,
    OBSTACLE_PERCEPTS,
    STRIKER_OBSTACLE_PERCEPTS,
    STRIKER_PERCEPTS,
)

_MM: Final = 1000.0
_CLEARANCE_MM: Final = OBSTACLE_CLEARANCE_M * _MM


def percept_names(with_obstacles: bool) -> tuple[str, ...]:
    """The percept names of a striker episode (obstacle percepts only where obstacles exist)."""
    return STRIKER_OBSTACLE_PERCEPTS if with_obstacles else STRIKER_PERCEPTS


def noise_draw_count(obstacle_count: int) -> int:
    """How many N(0, 1) draws one noisy step takes: 2 each for ball and goal, 2 per obstacle."""
    return 4 + 2 * obstacle_count


def _polar(x: float, y: float) -> tuple[float, float]:
    return math.hypot(x, y) * _MM, bearing_degrees(x, y)


def _noised(
    distance: float, bearing: float, ratio: float, n_distance: float, n_bearing: float
) -> tuple[float, float]:
    return (
        max(0.0, distance * (1.0 + ratio * n_distance)),
        wrap_degrees(bearing + ratio * NOISE_BEARING_SCALE_DEG * n_bearing),
    )


def striker_percepts(
    ball: Point,
    goal: Point,
    obstacles: Sequence[Point],
    *,
    with_obstacles: bool,
    ratio: float = 0.0,
    normals: Sequence[float] = (),
) -> tuple[float, ...]:
    """The percepts of one step from positions in base_link (metres).

    Args:
        ball: The ball's centre in the robot frame.
        goal: The goal's centre (4.75, 0) in the robot frame.
        obstacles: Each obstacle's centre in the robot frame.
        with_obstacles: Whether the obstacle percepts are part of the episode's percepts.
        ratio: The noise ratio r (0: exact).
        normals: ``noise_draw_count(len(obstacles))`` standard normal draws when r > 0.

    Returns:
        The values in :func:`percept_names` order.
    """
    noisy = ratio > 0.0
    if noisy and len(normals) < noise_draw_count(len(obstacles)):
        raise ValueError(
            f"striker_percepts needs {noise_draw_count(len(obstacles))} normal draws, got {len(normals)}"
        )
    ball_d, ball_b = _polar(*ball)
    goal_d, goal_b = _polar(*goal)
    if noisy:
        ball_d, ball_b = _noised(ball_d, ball_b, ratio, normals[0], normals[1])
        goal_d, goal_b = _noised(goal_d, goal_b, ratio, normals[2], normals[3])
    if not with_obstacles:
        return (ball_d, ball_b, goal_d, goal_b)
    gap, gap_bearing = NO_OBSTACLE_DISTANCE_MM, NO_OBSTACLE_BEARING_DEG
    nearest = math.inf
    for k, (ox, oy) in enumerate(obstacles):
        distance, bearing = _polar(ox, oy)
        distance -= _CLEARANCE_MM
        if noisy:
            distance, bearing = _noised(distance, bearing, ratio, normals[4 + 2 * k], normals[5 + 2 * k])
        if distance < nearest:  # strict: ties go to the first obstacle, the same in every process
            nearest, gap, gap_bearing = distance, distance, bearing
    return (ball_d, ball_b, goal_d, goal_b, gap, gap_bearing)


def percepts_from_ground_truth(
    odometry: tuple[float, float, float, float],
    ball: Point,
    obstacles: Sequence[Point],
    *,
    with_obstacles: bool,
) -> tuple[tuple[float, ...], tuple[float, float, float]]:
    """The exact percepts and the pose (mm, mm, deg) from ground truth as the sim node sends it.

    Args:
        odometry: /odom's (x m, y m, yaw quaternion z, w).
        ball: /sim/ball_truth's centre (odom frame, metres).
        obstacles: The obstacles' centres (odom frame, metres; they stand still).
        with_obstacles: Whether the percepts include the obstacle's.

    The arithmetic is the world's (:class:`~ebn_core.worlds.striker.world.StrikerWorld`), from the
    yaw the quaternion gives back (``2 atan2(z, w)``: the world's own yaw, or one a few 1e-16 rad
    from it), so the scripted teacher over ROS decides as it does in one process.
    """
    x, y, z, w = odometry
    yaw = 2.0 * math.atan2(z, w)
    cos, sin = math.cos(yaw), math.sin(yaw)

    def local(px: float, py: float) -> Point:
        dx, dy = px - x, py - y
        return (cos * dx + sin * dy, cos * dy - sin * dx)

    goal = local(*GOAL_CENTRE_M)
    values = striker_percepts(
        local(*ball), goal, [local(ox, oy) for ox, oy in obstacles], with_obstacles=with_obstacles
    )
    return values, (x * _MM, y * _MM, wrap_degrees(math.degrees(yaw)))


__all__ = [
    "OBSTACLE_PERCEPTS",
    "noise_draw_count",
    "percept_names",
    "percepts_from_ground_truth",
    "striker_percepts",
]
