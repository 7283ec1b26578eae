"""The executor runs a network's skill: it subscribes to the topics the skill declares and publishes
the Twist of the declared actions; a message in another frame is answered with a zero command."""

from __future__ import annotations

import time
from pathlib import Path

import pytest
import yaml

from ebn_core.skills.skill_file import resolve_skill_path
from ebn_testing.networks import copy_network
from ebn_testing.ros import Nodes, RosProbe, require_workspace, wait_until

pytestmark = [pytest.mark.ros, pytest.mark.timeout(120)]


def _skill_network(tmp_path: Path) -> Path:
    """The hand-made go-to-ball network with a skill reading /marker and walking at 0.25 m/s."""
    path = copy_network("go_to_ball_hand_made", tmp_path / "net.yaml")
    skill = yaml.safe_load(resolve_skill_path("go_to_ball").read_text())
    for name in ("ball.distance", "ball.bearing"):
        skill["percepts"][name]["topic"] = "/marker"
    skill["actions"]["walk"]["twist"] = {"linear.x": 0.25}
    document = yaml.safe_load(path.read_text())
    document["skill"] = skill
    path.write_text(yaml.safe_dump(document, sort_keys=False))
    return path


def _send(marker: object, obstacles: object, stamp_ns: int, x: float, frame: str = "base_link") -> None:
    from geometry_msgs.msg import PointStamped, PoseArray

    sec, nanosec = divmod(stamp_ns, 1_000_000_000)
    point = PointStamped()
    point.header.stamp.sec, point.header.stamp.nanosec = sec, nanosec
    point.header.frame_id = frame
    point.point.x = x
    empty = PoseArray()
    empty.header.stamp = point.header.stamp
    empty.header.frame_id = "base_link"
    obstacles.publish(empty)  # type: ignore[attr-defined]
    marker.publish(point)  # type: ignore[attr-defined]


def _stamp(message: object) -> int:
    header = message.header  # type: ignore[attr-defined]
    return int(header.stamp.sec) * 1_000_000_000 + int(header.stamp.nanosec)


def test_the_executor_reads_the_skills_topics_and_publishes_its_twists(
    nodes: Nodes, probe: RosProbe, tmp_path: Path
) -> None:
    from geometry_msgs.msg import PointStamped, PoseArray, TwistStamped

    require_workspace()
    executor = nodes.start(
        "ebn_exec_node", "executor", params={"network_files": [str(_skill_network(tmp_path))]}
    )
    marker = probe.publisher(PointStamped, "/marker")
    obstacles = probe.publisher(PoseArray, "/obstacles")
    commands = probe.record(TwistStamped, "/cmd_vel")
    assert wait_until(lambda: marker.get_subscription_count() > 0, 20), executor.output()
    assert probe.node.count_subscribers("/ball") == 0
    time.sleep(0.5)
    stamp, step = 1_000_000_000, 100_000_000
    for _ in range(3):
        _send(marker, obstacles, stamp, 2.0)
        stamp += step
        time.sleep(0.05)
    assert wait_until(lambda: sum(_stamp(m) % step == 0 for _, m in commands) >= 3, 5), executor.output()
    answers = [m for _, m in commands if _stamp(m) % step == 0]
    assert [m.twist.linear.x for m in answers] == [0.25, 0.25, 0.25]  # the skill's walk, ball ahead

    _send(marker, obstacles, stamp, 2.0, frame="map")
    assert wait_until(lambda: any(_stamp(m) == stamp for _, m in commands), 5)
    answer = next(m for _, m in commands if _stamp(m) == stamp)
    assert answer.twist.linear.x == 0.0 and answer.twist.angular.z == 0.0
    assert wait_until(lambda: "frame 'map'" in executor.output(), 3), executor.output()
