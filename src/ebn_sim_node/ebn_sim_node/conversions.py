"""The messages only the simulator builds: /clock, /ball, /obstacles, /odom, /scan, /sim/episode, markers.

Topic names, frames, stamps and the episode key-values are :mod:`ebn_core.io.wire`'s; what the nodes
share (stamps, /cmd_vel) is :mod:`ebn_ros.conversions`'. How a ROS run lays its episodes on sim time
is :func:`ebn_core.io.wire.episode_start_ns`'s, and only the sim and the recorder use it.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence

from diagnostic_msgs.msg import DiagnosticStatus, KeyValue
from geometry_msgs.msg import Point, PointStamped, Pose, PoseArray
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import LaserScan
from visualization_msgs.msg import Marker, MarkerArray

from ebn_core.io.wire import (
    BASE_FRAME,
    EPISODE_HARDWARE_ID,
    EPISODE_STATUS_NAME,
    ODOM_FRAME,
)
from ebn_core.worlds.protocol import (
    BALL_RADIUS_MM,
    GO_TO_BALL_DISTANCE_MM,
    OBSTACLE_RADIUS_MM,
    ROBOT_RADIUS_MM,
)
from ebn_core.worlds.scan import RANGE_MIN_M, ScanLayout
from ebn_ros.conversions import time_message

Point2 = tuple[float, float]


def clock_message(stamp: int) -> Clock:
    """rosgraph_msgs/Clock at ``stamp``."""
    return Clock(clock=time_message(stamp))


def ball_message(ball: Point2, stamp: int, *, frame: str = BASE_FRAME) -> PointStamped:
    """/ball: the perceived ball centre in base_link (metres); any point in ``frame`` (/goal, the
    striker's /sim/ball_truth in odom)."""
    message = PointStamped()
    message.header.stamp = time_message(stamp)
    message.header.frame_id = frame
    message.point = Point(x=float(ball[0]), y=float(ball[1]), z=0.0)
    return message


def obstacles_message(obstacles: Sequence[Point2], stamp: int) -> PoseArray:
    """/obstacles: the perceived obstacle centres in base_link (metres, identity orientation)."""
    message = PoseArray()
    message.header.stamp = time_message(stamp)
    message.header.frame_id = BASE_FRAME
    poses = []
    for x, y in obstacles:
        pose = Pose()
        pose.position = Point(x=float(x), y=float(y), z=0.0)
        pose.orientation.w = 1.0
        poses.append(pose)
    message.poses = poses
    return message


def odometry_message(odometry: tuple[float, float, float, float], stamp: int) -> Odometry:
    """/odom: the ground-truth pose (x m, y m, yaw quaternion z, w), frame odom, child base_link."""
    x, y, z, w = odometry
    message = Odometry()
    message.header.stamp = time_message(stamp)
    message.header.frame_id = ODOM_FRAME
    message.child_frame_id = BASE_FRAME
    message.pose.pose.position = Point(x=float(x), y=float(y), z=0.0)
    message.pose.pose.orientation.z = float(z)
    message.pose.pose.orientation.w = float(w)
    return message


def episode_message(values: Iterable[tuple[str, str]], episode: int) -> DiagnosticStatus:
    """/sim/episode with the key-values of :mod:`ebn_core.io.wire`; the text names the ROS episode."""
    values = list(values)
    event = dict(values).get("event", "")
    return DiagnosticStatus(
        level=DiagnosticStatus.OK,
        name=EPISODE_STATUS_NAME,
        message=f"episode {episode} {event}".strip(),
        hardware_id=EPISODE_HARDWARE_ID,
        values=[KeyValue(key=key, value=value) for key, value in values],
    )


def _marker(marker_id: int, namespace: str, stamp: int) -> Marker:
    marker = Marker()
    marker.header.stamp = time_message(stamp)
    marker.header.frame_id = ODOM_FRAME
    marker.ns = namespace
    marker.id = marker_id
    marker.action = Marker.ADD
    marker.pose.orientation.w = 1.0
    marker.color.a = 1.0
    return marker


def _disk(
    marker_id: int,
    namespace: str,
    stamp: int,
    center: Point2,
    radius_mm: float,
    color: tuple[float, float, float],
    height: float = 0.05,
) -> Marker:
    marker = _marker(marker_id, namespace, stamp)
    marker.type = Marker.CYLINDER
    marker.pose.position = Point(x=float(center[0]), y=float(center[1]), z=height / 2.0)
    marker.scale.x = marker.scale.y = 2.0 * radius_mm / 1000.0
    marker.scale.z = height
    marker.color.r, marker.color.g, marker.color.b = color
    return marker


def markers_message(
    odometry: tuple[float, float, float, float],
    ball: Point2,
    obstacles: Sequence[Point2],
    stamp: int,
) -> MarkerArray:
    """/sim/markers: robot (with a heading arrow), ball, its goal radius and obstacles (odom frame)."""
    x, y, z, w = odometry
    markers = [
        _disk(0, "robot", stamp, (x, y), ROBOT_RADIUS_MM, (0.16, 0.43, 0.9), 0.2),
        _disk(0, "ball", stamp, ball, BALL_RADIUS_MM, (1.0, 0.55, 0.08), 0.1),
    ]
    goal = _disk(0, "goal_radius", stamp, ball, GO_TO_BALL_DISTANCE_MM, (1.0, 0.86, 0.35), 0.01)
    goal.color.a = 0.35
    markers.append(goal)
    arrow = _marker(0, "heading", stamp)
    arrow.type = Marker.ARROW
    arrow.pose.position = Point(x=float(x), y=float(y), z=0.2)
    arrow.pose.orientation.z, arrow.pose.orientation.w = float(z), float(w)
    arrow.scale.x, arrow.scale.y, arrow.scale.z = 0.3, 0.05, 0.05
    arrow.color.r = arrow.color.g = arrow.color.b = 1.0
    markers.append(arrow)
    for k, obstacle in enumerate(obstacles):
        markers.append(_disk(k, "obstacles", stamp, obstacle, OBSTACLE_RADIUS_MM, (0.8, 0.16, 0.16), 0.3))
    return MarkerArray(markers=markers)


def _box(
    marker_id: int,
    namespace: str,
    stamp: int,
    center: Point2,
    size: tuple[float, float, float],
    color: tuple[float, float, float, float],
) -> Marker:
    marker = _marker(marker_id, namespace, stamp)
    marker.type = Marker.CUBE
    marker.pose.position = Point(x=float(center[0]), y=float(center[1]), z=size[2] / 2.0)
    marker.scale.x, marker.scale.y, marker.scale.z = size
    marker.color.r, marker.color.g, marker.color.b, marker.color.a = color
    return marker


def striker_markers_message(
    odometry: tuple[float, float, float, float],
    ball: Point2,
    obstacles: Sequence[Point2],
    stamp: int,
) -> MarkerArray:
    """/sim/markers of the striker world (odom frame): the field's outline, both goals (posts, back
    and side walls), the goal centre the percepts aim at, robot with heading, ball, obstacles."""
    from ebn_core.worlds.striker.protocol import (
        BALL_RADIUS_M,
        FIELD_HALF_LENGTH_M,
        FIELD_HALF_WIDTH_M,
        GOAL_CENTRE_M,
        GOAL_DEPTH_M,
        GOAL_POST_RADIUS_M,
        GOAL_POST_Y_M,
        OBSTACLE_RADIUS_M,
        ROBOT_RADIUS_M,
    )

    x, y, z, w = odometry
    outline = _marker(0, "field", stamp)
    outline.type = Marker.LINE_STRIP
    outline.scale.x = 0.03
    outline.color.r = outline.color.g = outline.color.b = 1.0
    hx, hy = FIELD_HALF_LENGTH_M, FIELD_HALF_WIDTH_M
    outline.points = [
        Point(x=px, y=py, z=0.0) for px, py in ((-hx, -hy), (hx, -hy), (hx, hy), (-hx, hy), (-hx, -hy))
    ]
    markers = [outline]
    white = (0.95, 0.95, 0.95, 1.0)
    k = 0
    for side, color in ((1.0, white), (-1.0, (0.7, 0.7, 0.7, 1.0))):
        mouth = side * FIELD_HALF_LENGTH_M
        for post_y in (GOAL_POST_Y_M, -GOAL_POST_Y_M):
            markers.append(
                _disk(k, "goal_posts", stamp, (mouth, post_y), GOAL_POST_RADIUS_M * 1000.0, color[:3], 0.5)
            )
            k += 1
        depth = GOAL_DEPTH_M
        markers.append(
            _box(
                k,
                "goal_walls",
                stamp,
                (mouth + side * depth, 0.0),
                (0.04, 2 * GOAL_POST_Y_M + 0.04, 0.5),
                color,
            )
        )
        for wall_y in (GOAL_POST_Y_M + 0.02, -GOAL_POST_Y_M - 0.02):
            markers.append(
                _box(
                    k + 1,
                    "goal_walls",
                    stamp,
                    (mouth + side * depth / 2.0, wall_y),
                    (depth, 0.04, 0.5),
                    color,
                )
            )
            k += 1
        k += 1
    aim = _disk(0, "goal_centre", stamp, GOAL_CENTRE_M, 60.0, (1.0, 0.86, 0.35), 0.01)
    aim.color.a = 0.6
    markers.append(aim)
    markers.append(_disk(0, "robot", stamp, (x, y), ROBOT_RADIUS_M * 1000.0, (0.16, 0.43, 0.9), 0.3))
    markers.append(_disk(0, "ball", stamp, ball, BALL_RADIUS_M * 1000.0, (1.0, 0.55, 0.08), 0.1))
    arrow = _marker(0, "heading", stamp)
    arrow.type = Marker.ARROW
    arrow.pose.position = Point(x=float(x), y=float(y), z=0.3)
    arrow.pose.orientation.z, arrow.pose.orientation.w = float(z), float(w)
    arrow.scale.x, arrow.scale.y, arrow.scale.z = 0.3, 0.05, 0.05
    arrow.color.r = arrow.color.g = arrow.color.b = 1.0
    markers.append(arrow)
    for index, obstacle in enumerate(obstacles):
        markers.append(
            _disk(index, "obstacles", stamp, obstacle, OBSTACLE_RADIUS_M * 1000.0, (0.2, 0.2, 0.8), 0.3)
        )
    return MarkerArray(markers=markers)


def scan_message(ranges: Sequence[float], layout: ScanLayout, stamp: int) -> LaserScan:
    """/scan: the laser scanner's ranges in base_link (:mod:`ebn_core.worlds.scan`)."""
    message = LaserScan()
    message.header.stamp = time_message(stamp)
    message.header.frame_id = BASE_FRAME
    message.angle_min = float(layout.angle_min)
    message.angle_max = float(layout.angle_max)
    message.angle_increment = float(layout.angle_increment)
    message.range_min = float(RANGE_MIN_M)
    message.range_max = float(layout.range_max)
    message.ranges = [float(value) for value in ranges]
    return message
