"""rclpy messages of the executor <-> ebn_core values (pure functions, no node state).

Percepts are computed from the base_link positions of /ball and /obstacles with the one function
of :mod:`ebn_core.worlds.percepts`, so the executor sees the same bits as the simulator and the bag
reader. Velocities and stamps come from :mod:`ebn_core.io.wire`.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Final

from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import PointStamped, PoseArray, TwistStamped

from ebn_core.io.wire import (
    BASE_FRAME,
    stamp_from_sec_nanosec,
    stamp_to_sec_nanosec,
    twist_from_command,
)
from ebn_core.worlds.actions import Command

STATUS_NAME: Final = "ebn/executor"

Point2 = tuple[float, float]


def time_message(stamp: int) -> Time:
    """builtin_interfaces/Time of a stamp in nanoseconds."""
    sec, nanosec = stamp_to_sec_nanosec(stamp)
    return Time(sec=sec, nanosec=nanosec)


def stamp_ns(stamp: Time) -> int:
    """Nanoseconds of a builtin_interfaces/Time."""
    return stamp_from_sec_nanosec(stamp.sec, stamp.nanosec)


def ball_position(message: PointStamped) -> Point2:
    """The ball centre of /ball in base_link (metres)."""
    return (float(message.point.x), float(message.point.y))


def obstacle_positions(message: PoseArray) -> tuple[Point2, ...]:
    """The obstacle centres of /obstacles in base_link (metres)."""
    return tuple((float(pose.position.x), float(pose.position.y)) for pose in message.poses)


def cmd_vel_message(command: Command, stamp: int) -> TwistStamped:
    """/cmd_vel answering the percepts stamped ``stamp`` (ns)."""
    linear_x, angular_z = twist_from_command(command)
    message = TwistStamped()
    message.header.stamp = time_message(stamp)
    message.header.frame_id = BASE_FRAME
    message.twist.linear.x = linear_x
    message.twist.angular.z = angular_z
    return message


def status_message(
    stamp: int,
    module_names: Sequence[str],
    actions: Sequence[str],
    activation: Sequence[float],
    executability: Sequence[float],
    execution_value: Sequence[float],
    ran: Sequence[str],
    command: Command,
    thresholds: dict[str, float],
    note: str = "",
) -> DiagnosticArray:
    """/ebn/status: a summary (what ran, the command, thresholds) and per module a, e, h."""
    array = DiagnosticArray()
    array.header.stamp = time_message(stamp)
    summary = DiagnosticStatus(
        level=DiagnosticStatus.OK if not note else DiagnosticStatus.WARN,
        name=STATUS_NAME,
        message=note or f"ran: {', '.join(ran) or 'nothing'}",
        hardware_id="ebn_exec_node",
        values=[
            KeyValue(key="ran", value=",".join(ran)),
            KeyValue(key="command", value=command.label),
            *(KeyValue(key=f"threshold.{name}", value=f"{value:.6g}") for name, value in thresholds.items()),
        ],
    )
    statuses = [summary]
    for k, name in enumerate(module_names):
        statuses.append(
            DiagnosticStatus(
                level=DiagnosticStatus.OK,
                name=f"ebn/module/{name}",
                message=actions[k],
                hardware_id="ebn_exec_node",
                values=[
                    KeyValue(key="a", value=f"{activation[k]:.6g}"),
                    KeyValue(key="e", value=f"{executability[k]:.6g}"),
                    KeyValue(key="h", value=f"{execution_value[k]:.6g}"),
                    KeyValue(key="ran", value="true" if name in ran else "false"),
                ],
            )
        )
    array.status = statuses
    return array
