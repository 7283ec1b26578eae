"""The nodes on a skill file's bad input, and the executor's latest-at-rate steps with max ages.

Each mistake of the issue's "Bad input" list that a node meets is one line naming the file, the
entry and the reason, before the node publishes a command: a skill file the teach node cannot
use (an unknown extractor, a derived percept naming an unknown percept or forming a cycle, an
action needing an undeclared resource), a skill topic published with another type (teach node
and executor), a frame other than the declared one (teach node: it stops; executor: a zero
command), a Joy with fewer axes than the gamepad mapping uses (ignored, one line).
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

import pytest
import yaml

from ebn_core.skills.skill_file import resolve_skill_path
from ebn_testing import REPO
from ebn_testing.networks import copy_network
from ebn_testing.ros import Nodes, RosProbe, require_workspace, wait_until

pytestmark = [pytest.mark.ros, pytest.mark.timeout(120)]

KEEP_CLEAR = REPO / "tests" / "data" / "skills" / "keep_clear.yaml"


def _skill_file(tmp_path: Path, name: str, change: Any) -> Path:
    document = yaml.safe_load(KEEP_CLEAR.read_text())
    change(document)
    path = tmp_path / f"{name}.yaml"
    path.write_text(yaml.safe_dump(document, sort_keys=False))
    return path


def _set(section: str, key: str, value: Any) -> Any:
    def change(document: dict[str, Any]) -> None:
        document.setdefault(section, {})[key] = value

    return change


BAD_SKILLS = [
    ("extractor", _set("percepts", "front.range", {"topic": "/scan", "type": "sensor_msgs/msg/LaserScan",
     "extractor": "median_range", "units": "m"}), "percepts.front.range.extractor"),
    ("unknown", _set("derived", "gap", {"operation": "difference", "of": ["clearance", "wall"]}),
     "derived.gap.of: unknown percept 'wall'"),
    ("cycle", lambda d: d.update(derived={"a": {"operation": "absolute", "of": ["b"]},
                                           "b": {"operation": "absolute", "of": ["a"]}}), "forms a cycle"),
    ("resource", _set("actions", "spin", {"twist": {"angular.z": 1.0}, "resources": ["wheels"]}),
     "needs undeclared resource 'wheels'"),
]  # fmt: skip


def test_the_teach_node_refuses_a_bad_skill_file_in_one_line(nodes: Nodes, tmp_path: Path) -> None:
    require_workspace()
    started = []
    for name, change, words in BAD_SKILLS:
        path = _skill_file(tmp_path, name, change)
        started.append((nodes.start("ebn_teach_node", "teach", params={"skill": str(path)}), path, words))
    for teach, path, words in started:
        assert teach.wait(timeout=60) == 2, teach.output()
        (line,) = _one_line(teach.stderr())
        assert line.startswith(f"teach: parameter skill: {path}: ") and words in line, line


def _one_line(text: str) -> list[str]:
    """The lines of stderr that are not the node's log (rclpy logs there too): the one error line."""
    lines = [line for line in text.strip().splitlines() if not line.startswith("[")]
    assert len(lines) == 1, text
    return lines


def _publish_as(probe: RosProbe, message_type: type, topic: str, count: int = 20) -> None:
    publisher = probe.publisher(message_type, topic)
    for _ in range(count):
        publisher.publish(message_type())
        time.sleep(0.05)


def test_a_skill_topic_of_another_type_stops_the_teach_node_and_the_executor(
    nodes: Nodes, probe: RosProbe, tmp_path: Path
) -> None:
    from geometry_msgs.msg import TwistStamped
    from std_msgs.msg import Float32

    require_workspace()
    scan = probe.publisher(Float32, "/scan")  # a /scan that is no LaserScan
    marker = probe.publisher(Float32, "/marker")
    commands = probe.record(TwistStamped, "/cmd_vel")
    teach = nodes.start("ebn_teach_node", "teach", params={"skill": str(KEEP_CLEAR), "record": False})
    executor = nodes.start(
        "ebn_exec_node", "executor", params={"network_files": [str(_marker_network(tmp_path))]}
    )
    for _ in range(100):
        scan.publish(Float32())
        marker.publish(Float32())
        if teach.poll() is not None and executor.poll() is not None:
            break
        time.sleep(0.1)
    assert teach.wait(timeout=20) == 2 and executor.wait(timeout=20) == 2, teach.output() + executor.output()
    (line,) = _one_line(teach.stderr())
    assert line == (
        f"teach: {KEEP_CLEAR}: percepts.front.range: topic /scan has type std_msgs/msg/Float32, "
        "the skill declares sensor_msgs/msg/LaserScan"
    )
    (line,) = _one_line(executor.stderr())
    assert line.startswith("executor: parameter network_files: ") and line.endswith(
        ": skill: percepts.ball.distance: topic /marker has type std_msgs/msg/Float32, "
        "the skill declares geometry_msgs/msg/PointStamped"
    ), line
    assert [m for _, m in commands if m.twist.linear.x or m.twist.linear.y or m.twist.angular.z] == []


def _marker_network(tmp_path: Path) -> Path:
    """The hand-made go-to-ball network with a skill reading the ball from /marker."""
    path = copy_network("go_to_ball_hand_made", tmp_path / "net.yaml")
    skill = yaml.safe_load(resolve_skill_path("go_to_ball").read_text())
    for name in ("ball.distance", "ball.bearing"):
        skill["percepts"][name]["topic"] = "/marker"
    document = yaml.safe_load(path.read_text())
    document["skill"] = skill
    path.write_text(yaml.safe_dump(document, sort_keys=False))
    return path


def _scan(frame: str = "base_link") -> Any:
    from sensor_msgs.msg import LaserScan

    message = LaserScan()
    message.header.stamp.sec = 1
    message.header.frame_id = frame
    message.angle_min, message.angle_increment = -0.1, 0.1
    message.range_min, message.range_max = 0.05, 5.0
    message.ranges = [0.4, 0.3, 0.5]
    return message


def test_the_teach_node_stops_on_a_scan_in_another_frame_without_answering(
    nodes: Nodes, probe: RosProbe
) -> None:
    from geometry_msgs.msg import TwistStamped
    from sensor_msgs.msg import Joy, LaserScan

    require_workspace()
    scan = probe.publisher(LaserScan, "/scan")
    joy = probe.publisher(Joy, "/joy")
    commands = probe.record(TwistStamped, "/cmd_vel")
    teach = nodes.start("ebn_teach_node", "teach", params={"skill": str(KEEP_CLEAR), "record": False})
    assert wait_until(lambda: scan.get_subscription_count() > 0, 30), teach.output()
    held = Joy(axes=[0.0, -1.0, 0.0, 0.0, 0.0, 0.0], buttons=[1] + [0] * 10)
    held.header.stamp.sec = 2
    joy.publish(held)
    scan.publish(_scan("laser"))
    assert teach.wait(timeout=20) == 2, teach.output()
    (line,) = _one_line(teach.stderr())
    assert line == f"teach: /scan: frame 'laser', but {KEEP_CLEAR}: percepts.front.range declares 'base_link'"
    time.sleep(0.3)
    assert commands == []


def test_the_teach_node_drives_with_the_skills_mapping_and_names_a_missing_axis(
    nodes: Nodes, probe: RosProbe
) -> None:
    from geometry_msgs.msg import TwistStamped
    from sensor_msgs.msg import Joy, LaserScan

    require_workspace()
    scan = probe.publisher(LaserScan, "/scan")
    joy = probe.publisher(Joy, "/joy")
    commands = probe.record(TwistStamped, "/cmd_vel")
    teach = nodes.start("ebn_teach_node", "teach", params={"skill": str(KEEP_CLEAR), "record": False})
    assert wait_until(lambda: scan.get_subscription_count() > 0 and joy.get_subscription_count() > 0, 30)
    short = Joy(axes=[1.0], buttons=[1])  # one axis: the mapping's linear.x is axis 1
    short.header.stamp.sec = 5
    joy.publish(short)
    assert wait_until(lambda: "ignoring /joy" in teach.output(), 10), teach.output()
    (line,) = [x for x in teach.output().splitlines() if "ignoring /joy" in x]
    assert f"Joy has 1 axes, {KEEP_CLEAR}: gamepad.axis_linear.x is axis 1" in line
    for stamp, axes in ((1, [0.0, -1.0]), (2, [1.0, 0.0]), (3, [-0.9, 0.2])):
        message = Joy(axes=[*axes, 0.0, 0.0, 0.0, 0.0], buttons=[1] + [0] * 10)
        message.header.stamp.sec = stamp + 10
        joy.publish(message)
        step = _scan()
        step.header.stamp.sec = stamp
        time.sleep(0.2)
        scan.publish(step)

        def answered(stamp: int = stamp) -> bool:
            return any(m.header.stamp.sec == stamp for _, m in commands)

        assert wait_until(answered, 10)
    twists = {
        m.header.stamp.sec: (m.twist.linear.x, m.twist.linear.y, m.twist.angular.z) for _, m in commands
    }
    # stick pulled back: back_up; pushed left: strafe_left; right: strafe_right
    assert twists == {1: (-1.0, 0.0, 0.0), 2: (0.0, 1.0, 0.0), 3: (0.0, -1.0, 0.0)}


def test_the_executor_steps_latest_at_rate_and_a_source_past_its_max_age_is_missing(
    nodes: Nodes, probe: RosProbe, tmp_path: Path
) -> None:
    from geometry_msgs.msg import PoseArray, TwistStamped
    from std_msgs.msg import Float32, Float64

    require_workspace()
    path = copy_network("go_to_ball_hand_made", tmp_path / "net.yaml")
    skill = yaml.safe_load(resolve_skill_path("go_to_ball").read_text())
    # unsynchronised sources of other types: the ball's distance and bearing as plain numbers
    skill["percepts"]["ball.distance"] = {
        "topic": "/ball_range",
        "type": "std_msgs/msg/Float64",
        "extractor": "data",
        "units": "mm",
        "range": [0, 100_000],  # a raw number has no default range: the file gives it
    }
    skill["percepts"]["ball.bearing"] = {
        "topic": "/ball_bearing",
        "type": "std_msgs/msg/Float32",
        "extractor": "data",
        "units": "deg",
    }
    skill["step"] = {"match": "latest", "rate_hz": 20, "max_age_s": {"default": 0.3, "/ball_range": 1.0}}
    document = yaml.safe_load(path.read_text())
    document["skill"] = skill
    path.write_text(yaml.safe_dump(document, sort_keys=False))  # fmt: skip
    commands = probe.record(TwistStamped, "/cmd_vel")
    distance, bearing = probe.publisher(Float64, "/ball_range"), probe.publisher(Float32, "/ball_bearing")
    obstacles = probe.publisher(PoseArray, "/obstacles")
    executor = nodes.start("ebn_exec_node", "executor", params={"network_files": [str(path)]})
    assert wait_until(lambda: distance.get_subscription_count() > 0, 30), executor.output()

    def walking() -> bool:
        return any(m.twist.linear.x > 0 for _, m in commands[-3:])

    empty = PoseArray()
    empty.header.frame_id = "base_link"
    for _ in range(20):  # the ball 2 m straight ahead: walk
        distance.publish(Float64(data=2000.0))
        bearing.publish(Float32(data=0.0))
        obstacles.publish(empty)
        time.sleep(0.05)
    assert walking(), executor.output()
    for _ in range(12):  # the bearing falls silent: older than 0.3 s, it is missing
        distance.publish(Float64(data=2000.0))
        obstacles.publish(empty)
        time.sleep(0.05)
    assert not walking()
    assert wait_until(lambda: "missing percepts ball.bearing" in executor.output(), 5), executor.output()
    # the ball 1e302 mm away: absurd, the robot stands and the executor says why (its warning is
    # throttled to one in 2 s: the steps go on until it comes)
    absurd = "missing percepts ball.distance (read 1e+302 mm, outside its plausible range 0..100000)"
    for _ in range(100):
        distance.publish(Float64(data=1.0e302))
        bearing.publish(Float32(data=0.0))
        obstacles.publish(empty)
        time.sleep(0.05)
        if absurd in executor.output():
            break
    assert absurd in executor.output(), executor.output()
    assert not walking()


def test_skill_check_live_names_a_topic_of_another_type_and_a_silent_one(probe: RosProbe) -> None:
    import os
    import subprocess
    import sys
    import threading

    from std_msgs.msg import Float32

    require_workspace()
    skill = REPO / "tests" / "data" / "skills" / "keep_distance.yaml"  # reads /marker and /scan
    scan = probe.publisher(Float32, "/scan")
    running = [True]

    def publish() -> None:
        while running[0]:
            scan.publish(Float32())
            time.sleep(0.05)

    thread = threading.Thread(target=publish, daemon=True)
    thread.start()
    try:
        done = subprocess.run(
            [str(Path(sys.executable).parent / "ebn"), "skill", "check", str(skill), "--live", "1"],
            capture_output=True, text=True, timeout=60, env=dict(os.environ),
        )  # fmt: skip
    finally:
        running[0] = False
        thread.join(timeout=2)
    assert done.returncode == 1, done.stdout + done.stderr
    problems = done.stderr.strip().splitlines()
    assert problems == [
        f"ebn skill check: {skill}: percepts.wall.range: topic /scan has type std_msgs/msg/Float32, "
        "the skill declares sensor_msgs/msg/LaserScan",
        f"ebn skill check: {skill}: percepts.marker.distance: nobody publishes /marker "
        "(geometry_msgs/msg/PointStamped)",
    ], done.stderr
    assert "live topics (1 s): 0 steps" in done.stdout


def test_skill_check_live_takes_the_rate_from_arrivals_not_stamps(probe: RosProbe) -> None:
    import os
    import re
    import subprocess
    import sys
    import threading

    from geometry_msgs.msg import PointStamped

    require_workspace()
    skill = REPO / "tests" / "data" / "skills" / "keep_distance.yaml"  # reads /marker and /scan
    marker = probe.publisher(PointStamped, "/marker")
    running = [True]

    def publish() -> None:  # a simulator at half speed: 0.1 s of sim time per step, 5 steps a second
        k = 0
        while running[0]:
            message = PointStamped()
            message.header.frame_id = "base_link"
            message.header.stamp.sec, message.header.stamp.nanosec = divmod(k, 10)
            message.header.stamp.nanosec *= 100_000_000
            message.point.x = 1.0
            marker.publish(message)
            k += 1
            time.sleep(0.2)

    thread = threading.Thread(target=publish, daemon=True)
    thread.start()
    try:
        done = subprocess.run(
            [str(Path(sys.executable).parent / "ebn"), "skill", "check", str(skill), "--live", "2"],
            capture_output=True, text=True, timeout=60, env=dict(os.environ),
        )  # fmt: skip
    finally:
        running[0] = False
        thread.join(timeout=2)
    found = re.search(r"/marker: (\d+) messages, ([0-9.]+) Hz", done.stdout)
    assert found is not None, done.stdout + done.stderr
    assert int(found.group(1)) >= 5 and 4.0 < float(found.group(2)) < 6.5, done.stdout


def test_the_teach_node_with_the_shipped_skill_records_what_the_paper_world_records(
    nodes: Nodes, tmp_path: Path
) -> None:
    import signal

    from ebn_core.skills.bag_source import read_demonstration_bag
    from ebn_core.worlds.episode import record_demonstrations

    require_workspace()
    seed, count = 5, 4
    teach = nodes.start(
        "ebn_teach_node", "teach", params={"bag_dir": str(tmp_path / "bags"), "teacher_seed": seed,
                                           "skill": "go_to_ball"},
    )  # fmt: skip
    nodes.start("ebn_teach_node", "teacher", params={"seed": seed})
    simulator = nodes.start(
        "ebn_sim_node", "sim", params={"experiment": "exp1", "split": "train", "episodes": count,
                                       "markers": False, "exit_when_done": True},
    )  # fmt: skip
    assert simulator.wait(timeout=60) == 0, simulator.output()
    folder = tmp_path / "bags" / "go_to_ball"
    assert wait_until(lambda: len(list(folder.glob("*/metadata.yaml"))) == count, 10), teach.output()
    teach.send(signal.SIGINT)
    assert teach.wait(timeout=10) == 0, teach.output()
    expected = record_demonstrations("exp1", count, seed=seed)
    bags = sorted(folder.iterdir())
    assert [bag.name for bag in bags] == [f"{d.situation.name}-t{d.seed}" for d in expected]
    for bag, reference in zip(bags, expected, strict=True):
        assert read_demonstration_bag(bag).same_as(reference), bag.name


def test_the_teach_node_answers_a_latest_matching_skill_at_its_first_sources_pace(
    nodes: Nodes, probe: RosProbe, tmp_path: Path
) -> None:
    from geometry_msgs.msg import PointStamped, TwistStamped
    from sensor_msgs.msg import Joy, LaserScan

    require_workspace()

    def latest(document: dict[str, Any]) -> None:
        document["step"] = {"match": "latest", "rate_hz": 10, "max_age_s": {"default": 0.5}}
        document["percepts"]["marker.x"] = {
            "topic": "/marker",
            "type": "geometry_msgs/msg/PointStamped",
            "extractor": "x",
            "units": "m",
            "absent": 0.0,
        }

    path = _skill_file(tmp_path, "latest", latest)
    scan, joy = probe.publisher(LaserScan, "/scan"), probe.publisher(Joy, "/joy")
    marker = probe.publisher(PointStamped, "/marker")
    commands = probe.record(TwistStamped, "/cmd_vel")
    teach = nodes.start("ebn_teach_node", "teach", params={"skill": str(path), "record": False})
    assert wait_until(lambda: scan.get_subscription_count() > 0 and marker.get_subscription_count() > 0, 30)
    held = Joy(axes=[0.0, -1.0, 0.0, 0.0, 0.0, 0.0], buttons=[1] + [0] * 10)
    held.header.stamp.sec = 100
    joy.publish(held)
    time.sleep(0.2)
    for second in (1, 2, 3):  # /marker never comes: each scan is a step all the same
        step = _scan()
        step.header.stamp.sec = second
        scan.publish(step)
        time.sleep(0.1)
    assert wait_until(lambda: len(commands) >= 3, 10), teach.output()
    assert [(m.header.stamp.sec, m.twist.linear.x) for _, m in commands[:3]] == [
        (1, -1.0),
        (2, -1.0),
        (3, -1.0),
    ]
