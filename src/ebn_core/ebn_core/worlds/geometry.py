"""Plane geometry shared by the worlds and the wire format: headings as yaw quaternions.

The world keeps poses in the protocol's units (mm, degrees); a ROS message carries metres and a
yaw quaternion. These conversions are exact inverses where the world relies on it (a pose read
back from a bag's /odom is bit-for-bit the pose the world recorded).
"""

from __future__ import annotations

import math

from ebn_core.worlds.demonstration import Pose
from ebn_core.worlds.percepts import wrap_degrees


def yaw_quaternion(heading_deg: float) -> tuple[float, float]:
    """The (z, w) of the yaw quaternion of a heading, with w >= 0 (the canonical sign)."""
    half = math.radians(heading_deg) / 2.0
    z, w = math.sin(half), math.cos(half)
    return (-z, -w) if w < 0.0 else (z, w)


def heading_from_quaternion(z: float, w: float) -> float:
    """The heading in degrees, (-180, 180], of a yaw quaternion (z, w)."""
    if w < 0.0:
        z, w = -z, -w
    return wrap_degrees(math.degrees(2.0 * math.atan2(z, w)))


def pose_from_odometry(x_m: float, y_m: float, z: float, w: float) -> Pose:
    """The protocol pose (mm, degrees) of an odometry pose (metres, yaw quaternion).

    The world keeps its state in these units, so a pose read back from a bag's /odom is bit-for-bit
    the pose the world recorded.
    """
    return Pose(x_m * 1000.0, y_m * 1000.0, heading_from_quaternion(z, w))
