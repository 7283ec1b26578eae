"""The messages only the teaching nodes build or read: /joy, /odom poses, exact positions.

What they share with the other nodes (stamps, /cmd_vel, key-values) is :mod:`ebn_ros.conversions`'.
"""

from __future__ import annotations

from collections.abc import Sequence

from nav_msgs.msg import Odometry
from sensor_msgs.msg import Joy

from ebn_core.worlds.demonstration import Pose, Situation
from ebn_core.worlds.geometry import pose_from_odometry
from ebn_ros.conversions import time_message


def joy_message(axes: Sequence[float], buttons: Sequence[int], stamp: int) -> Joy:
    """A sensor_msgs/Joy as a gamepad driver publishes it."""
    message = Joy()
    message.header.stamp = time_message(stamp)
    message.header.frame_id = "joy"
    message.axes = [float(value) for value in axes]
    message.buttons = [int(value) for value in buttons]
    return message


def pose_from_odometry_message(message: Odometry) -> Pose:
    """The protocol pose (mm, degrees) of an Odometry message (exact: see ebn_core.io.wire)."""
    position = message.pose.pose.position
    orientation = message.pose.pose.orientation
    return pose_from_odometry(position.x, position.y, orientation.z, orientation.w)


def base_link_points(points: Sequence[tuple[float, float, float]]) -> list[tuple[float, float]]:
    """(x, y) of points in base_link (metres)."""
    return [(float(x), float(y)) for x, y, _ in points]


def exact_positions(
    situation: Situation, odometry: tuple[float, float, float, float]
) -> tuple[tuple[float, float], tuple[tuple[float, float], ...]]:
    """The exact ball and obstacle centres in base_link (metres) of a situation seen from a pose.

    ``odometry`` is /odom's (x m, y m, quaternion z, w). The arithmetic is the world's own, term for
    term (:class:`ebn_core.worlds.field.Field`), so the scripted teacher computes bit-identical percepts
    from /odom in another process (a test checks it).
    """
    x, y, z, w = odometry
    cos, sin = w * w - z * z, 2.0 * w * z
    ball_x, ball_y = situation.ball[0] / 1000.0, situation.ball[1] / 1000.0
    dx, dy = ball_x - x, ball_y - y
    ball = (cos * dx + sin * dy, cos * dy - sin * dx)
    obstacles = tuple(
        (cos * (ox - x) + sin * (oy - y), cos * (oy - y) - sin * (ox - x))
        for ox, oy in ((px / 1000.0, py / 1000.0) for px, py in situation.obstacles)
    )
    return ball, obstacles
