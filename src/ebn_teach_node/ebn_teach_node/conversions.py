"""rclpy messages <-> ebn_core values for the teaching nodes (pure functions, no node state).

Topic names, frames, velocities and the episode key-values come from :mod:`ebn_core.io.wire`; this
module only moves those plain values in and out of messages.
"""

from __future__ import annotations

from collections.abc import Sequence

from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticStatus
from geometry_msgs.msg import Twist, TwistStamped
from nav_msgs.msg import Odometry
from sensor_msgs.msg import Joy

from ebn_core.io.wire import (
    BASE_FRAME,
    stamp_from_sec_nanosec,
    stamp_to_sec_nanosec,
    twist_from_command,
)
from ebn_core.worlds.actions import Command
from ebn_core.worlds.demonstration import Pose, Situation
from ebn_core.worlds.geometry import pose_from_odometry


def time_message(stamp_ns: int) -> Time:
    """builtin_interfaces/Time of a stamp in nanoseconds."""
    sec, nanosec = stamp_to_sec_nanosec(stamp_ns)
    return Time(sec=sec, nanosec=nanosec)


def stamp_ns(stamp: Time) -> int:
    """Nanoseconds of a builtin_interfaces/Time."""
    return stamp_from_sec_nanosec(stamp.sec, stamp.nanosec)


def cmd_vel_message(command: Command, stamp: int, *, stamped: bool = True) -> TwistStamped | Twist:
    """The /cmd_vel message of a command answering the percepts stamped ``stamp`` (ns).

    ``stamped=False`` gives a plain Twist (teleop_twist_joy's ``publish_stamped_twist: false``).
    """
    linear_x, angular_z = twist_from_command(command)
    twist = Twist()
    twist.linear.x = linear_x
    twist.angular.z = angular_z
    if not stamped:
        return twist
    message = TwistStamped()
    message.header.stamp = time_message(stamp)
    message.header.frame_id = BASE_FRAME
    message.twist = twist
    return message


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


def key_values(message: DiagnosticStatus) -> dict[str, str]:
    """A DiagnosticStatus's key-values as a dict."""
    return {item.key: item.value for item in message.values}


def base_link_points(points: Sequence[tuple[float, float, float]]) -> list[tuple[float, float]]:
    """(x, y) of points in base_link (metres)."""
    return [(float(x), float(y)) for x, y, _ in points]


def exact_positions(
    situation: Situation, odometry: tuple[float, float, float, float]
) -> tuple[tuple[float, float], tuple[tuple[float, float], ...]]:
    """The exact ball and obstacle centres in base_link (metres) of a situation seen from a pose.

    ``odometry`` is /odom's (x m, y m, quaternion z, w). The arithmetic is the world's own, term for
    term (:class:`ebn_core.worlds.field.World`), so the scripted teacher computes bit-identical percepts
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
