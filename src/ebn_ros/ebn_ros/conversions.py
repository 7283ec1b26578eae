"""rclpy messages <-> ebn_core values that several nodes share (pure functions, no node state).

Topic names, frames, velocities, stamps and the episode key-values are :mod:`ebn_core.io.wire`'s;
this module only moves those plain values in and out of messages. What one node alone builds (the
sim's markers and odometry, the executor's status, the teach nodes' /joy) stays in that node's
package.
"""

from __future__ import annotations

import re

from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticStatus
from geometry_msgs.msg import PointStamped, PoseArray, Twist, TwistStamped

from ebn_core.io.wire import (
    BASE_FRAME,
    command_from_twist,
    stamp_from_sec_nanosec,
    stamp_to_sec_nanosec,
    twist_from_command,
)
from ebn_core.worlds.actions import Command

Point2 = tuple[float, float]

_EPISODE_TEXT = re.compile(r"episode (\d+)(?:\s|$)")


def time_message(stamp: int) -> Time:
    """builtin_interfaces/Time of a stamp in nanoseconds."""
    sec, nanosec = stamp_to_sec_nanosec(stamp)
    return Time(sec=sec, nanosec=nanosec)


def stamp_ns(stamp: Time) -> int:
    """Nanoseconds of a builtin_interfaces/Time."""
    return stamp_from_sec_nanosec(stamp.sec, stamp.nanosec)


def header_stamp_ns(message: PointStamped | PoseArray | TwistStamped) -> int:
    """Nanoseconds of a stamped message's ``header.stamp``."""
    return stamp_ns(message.header.stamp)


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


def command_from_cmd_vel(message: TwistStamped, resources: int) -> Command:
    """The discrete command of a /cmd_vel message (decoded by sign, see ebn_core.io.wire)."""
    return command_from_twist(message.twist.linear.x, message.twist.angular.z, resources=resources)


def ball_position(message: PointStamped) -> Point2:
    """The ball centre of /ball in base_link (metres)."""
    return (float(message.point.x), float(message.point.y))


def obstacle_positions(message: PoseArray) -> tuple[Point2, ...]:
    """The obstacle centres of /obstacles in base_link (metres)."""
    return tuple((float(pose.position.x), float(pose.position.y)) for pose in message.poses)


def key_values(message: DiagnosticStatus) -> dict[str, str]:
    """A DiagnosticStatus's key-values as a dict."""
    return {item.key: item.value for item in message.values}


def episode_number(message: DiagnosticStatus) -> int | None:
    """The ROS episode number an /sim/episode message names ("episode 3 start"), None if none."""
    match = _EPISODE_TEXT.match(message.message)
    return int(match.group(1)) if match else None
