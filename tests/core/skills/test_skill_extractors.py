"""The extractors are pure functions of message fields: rosbags messages and plain objects alike."""

from __future__ import annotations

import math
from types import SimpleNamespace as NS  # noqa: N814 (short: the tests build many)
from typing import Any

import numpy as np
import pytest

from ebn_core.io.bags import typestore
from ebn_core.skills.extractors import EXTRACTORS, ExtractorError, build_extractor, is_stamped
from ebn_core.worlds.percepts import bearing_degrees


def _types() -> Any:
    return typestore().types


def _header(frame: str = "base_link") -> Any:
    t = _types()
    return t["std_msgs/msg/Header"](stamp=t["builtin_interfaces/msg/Time"](sec=1, nanosec=5), frame_id=frame)


def _point(x: float, y: float) -> Any:
    return _types()["geometry_msgs/msg/Point"](x=x, y=y, z=0.0)


def _pose(x: float, y: float, yaw: float = 0.0) -> Any:
    t = _types()
    q = t["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=math.sin(yaw / 2), w=math.cos(yaw / 2))
    return t["geometry_msgs/msg/Pose"](position=_point(x, y), orientation=q)


def test_point_distance_and_bearing_equal_the_protocol_functions_on_rosbags_and_plain_messages() -> None:
    rosbags_message = _types()["geometry_msgs/msg/PointStamped"](header=_header(), point=_point(1.25, -0.4))
    plain = NS(header=NS(frame_id="base_link"), point=NS(x=1.25, y=-0.4, z=0.0))
    for message in (rosbags_message, plain):
        distance = build_extractor("geometry_msgs/msg/PointStamped", "distance", "mm", {})(message)
        assert distance == math.hypot(1.25, -0.4) * 1000.0
        assert build_extractor("geometry_msgs/msg/PointStamped", "bearing", "deg", {})(
            message
        ) == bearing_degrees(1.25, -0.4)
        assert build_extractor("geometry_msgs/msg/PointStamped", "bearing", "rad", {})(message) == math.atan2(
            -0.4, 1.25
        )
        assert build_extractor("geometry_msgs/msg/PointStamped", "y", "cm", {})(message) == -0.4 * 100.0


def test_a_bearing_straight_behind_is_180_not_minus_180() -> None:
    message = NS(point=NS(x=-1.0, y=-0.0))
    assert build_extractor("geometry_msgs/msg/PointStamped", "bearing", "deg", {})(message) == 180.0
    assert build_extractor("geometry_msgs/msg/PointStamped", "bearing", "rad", {})(message) == math.pi


def test_pose_stamped_gives_position_and_yaw() -> None:
    message = _types()["geometry_msgs/msg/PoseStamped"](header=_header("map"), pose=_pose(3.0, 4.0, 0.5))
    assert build_extractor("geometry_msgs/msg/PoseStamped", "distance", "m", {})(message) == 5.0
    assert build_extractor("geometry_msgs/msg/PoseStamped", "yaw", "rad", {})(message) == pytest.approx(0.5)
    assert build_extractor("geometry_msgs/msg/PoseStamped", "yaw", "deg", {})(message) == pytest.approx(
        math.degrees(0.5)
    )


def test_pose_array_nearest_gap_bearing_count_and_nothing_when_empty() -> None:
    kind = "geometry_msgs/msg/PoseArray"
    poses = [_pose(2.0, 0.0), _pose(0.0, -1.0), _pose(1.0, 0.0)]  # two at 1 m: the first wins
    message = _types()[kind](header=_header(), poses=poses)
    assert build_extractor(kind, "nearest_distance", "m", {})(message) == 1.0
    assert build_extractor(kind, "nearest_gap", "mm", {"clearance": 300})(message) == 700.0
    assert build_extractor(kind, "nearest_bearing", "deg", {})(message) == -90.0
    assert build_extractor(kind, "count_within", "1", {"radius_m": 1.5})(message) == 2.0
    empty = _types()[kind](header=_header(), poses=[])
    assert build_extractor(kind, "nearest_gap", "mm", {"clearance": 300})(empty) is None
    assert build_extractor(kind, "nearest_bearing", "deg", {})(empty) is None
    assert build_extractor(kind, "count_within", "1", {"radius_m": 1.5})(empty) == 0.0


def _scan(ranges: list[float]) -> Any:
    return _types()["sensor_msgs/msg/LaserScan"](
        header=_header("laser"),
        angle_min=-math.pi / 2,
        angle_max=math.pi / 2,
        angle_increment=math.pi / 4,
        time_increment=0.0,
        scan_time=0.1,
        range_min=0.1,
        range_max=10.0,
        ranges=np.array(ranges, dtype=np.float32),
        intensities=np.array([], dtype=np.float32),
    )


def test_laser_scan_minimum_within_a_sector_skips_invalid_ranges() -> None:
    kind = "sensor_msgs/msg/LaserScan"
    # beams at -90, -45, 0, 45, 90 degrees
    scan = _scan([0.5, 0.05, float("inf"), 2.0, float("nan")])
    assert build_extractor(kind, "min_range", "m", {})(scan) == 0.5
    assert build_extractor(kind, "min_range_bearing", "deg", {})(scan) == pytest.approx(-90.0)
    front = {"sector_deg": [-50, 50]}
    assert build_extractor(kind, "min_range", "mm", front)(scan) == 2000.0
    assert build_extractor(kind, "min_range_bearing", "deg", front)(scan) == pytest.approx(45.0)
    assert build_extractor(kind, "min_range", "m", {"sector_deg": [-10, 10]})(scan) is None


def test_range_odometry_numbers_bool_and_joint_state() -> None:
    t = _types()
    sonar = t["sensor_msgs/msg/Range"](
        header=_header(),
        radiation_type=0,
        field_of_view=0.3,
        min_range=0.02,
        max_range=4.0,
        range=1.5,
        variance=0.0,
    )
    assert build_extractor("sensor_msgs/msg/Range", "range", "mm", {})(sonar) == 1500.0
    sonar.range = math.inf
    assert build_extractor("sensor_msgs/msg/Range", "range", "mm", {})(sonar) is None
    odom = NS(
        header=NS(frame_id="odom"),
        pose=NS(pose=NS(position=NS(x=1.0, y=2.0), orientation=NS(x=0.0, y=0.0, z=0.0, w=1.0))),
        twist=NS(twist=NS(linear=NS(x=0.3, y=0.4), angular=NS(z=-0.25))),
    )
    assert build_extractor("nav_msgs/msg/Odometry", "speed", "m/s", {})(odom) == pytest.approx(0.5)
    assert build_extractor("nav_msgs/msg/Odometry", "yaw_rate", "deg/s", {})(odom) == math.degrees(-0.25)
    assert build_extractor("std_msgs/msg/Float64", "data", "V", {})(NS(data=12.5)) == 12.5
    assert build_extractor("std_msgs/msg/Bool", "data", "1", {})(t["std_msgs/msg/Bool"](data=True)) == 1.0
    joints = t["sensor_msgs/msg/JointState"](
        header=_header(),
        name=["pan", "tilt"],
        position=np.array([0.1, 0.2]),
        velocity=np.array([]),
        effort=np.array([]),
    )
    assert build_extractor("sensor_msgs/msg/JointState", "position", "rad", {"joint": "tilt"})(joints) == 0.2
    assert (
        build_extractor("sensor_msgs/msg/JointState", "velocity", "rad/s", {"joint": "tilt"})(joints) is None
    )
    assert build_extractor("sensor_msgs/msg/JointState", "position", "rad", {"joint": "roll"})(joints) is None


def test_every_extractor_builds_and_bad_requests_say_which_entry() -> None:
    assert not is_stamped("std_msgs/msg/Float32") and is_stamped("sensor_msgs/msg/LaserScan")
    with pytest.raises(ExtractorError) as caught:
        build_extractor("geometry_msgs/msg/PoseArray", "nearest_gap", "mm", {})
    assert caught.value.entry == "parameters" and "clearance" in str(caught.value)
    with pytest.raises(ExtractorError) as caught:
        build_extractor("geometry_msgs/msg/PointStamped", "distance", "deg", {})
    assert caught.value.entry == "units"
    with pytest.raises(ExtractorError) as caught:
        build_extractor("sensor_msgs/msg/Image", "mean", "1", {})
    assert caught.value.entry == "type"
    assert len(EXTRACTORS) >= 16
