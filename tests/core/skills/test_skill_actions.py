"""Actions no code knows, through the whole chain: skill file -> bags -> learner -> network file ->
policy -> Twist, and the world moving by that Twist.

The skill (tests/data/skills/keep_clear.yaml) backs up (negative linear.x) and strafes (linear.y)
away from an obstacle it sees on a laser scan; none of its names is the paper's. Its
demonstrations are bags of what the teach node records for a skill (/scan, /cmd_vel as the
teacher's Twists, /sim/episode, /odom), written here from the world with a scripted teacher.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from ebn_core.cli import main
from ebn_core.ebn.network_file import load_network
from ebn_core.ebn.policy import NetworkPolicy
from ebn_core.io.bags import BagError, episode_message, header_message, odometry_message, typestore
from ebn_core.io.wire import episode_end_values, episode_start_values, step_stamp_ns
from ebn_core.skills.action_twists import twist_of
from ebn_core.skills.bag_source import demonstration_reader, write_bag
from ebn_core.skills.skill_file import load_skill, skill_from_dict
from ebn_core.skills.steps import PerceptReader
from ebn_core.worlds.actions import Command
from ebn_core.worlds.field import Field
from ebn_core.worlds.scan import ScanLayout, scan_ranges
from ebn_core.worlds.scenarios import situations
from ebn_testing import REPO

SKILL = REPO / "tests" / "data" / "skills" / "keep_clear.yaml"
LAYOUT = ScanLayout(beams=90)  # 4 degrees a beam: enough here, and quick


def scan_message(stamp: int, obstacles: Any) -> Any:
    """/scan as the sim publishes it, as a rosbags message."""
    ranges = np.array(scan_ranges(obstacles, LAYOUT), dtype=np.float32)
    return typestore().types["sensor_msgs/msg/LaserScan"](
        header=header_message(stamp, "base_link"),
        angle_min=LAYOUT.angle_min,
        angle_max=LAYOUT.angle_max,
        angle_increment=LAYOUT.angle_increment,
        time_increment=0.0,
        scan_time=0.0,
        range_min=0.05,
        range_max=LAYOUT.range_max,
        ranges=ranges,
        intensities=np.zeros(0, dtype=np.float32),
    )


def twist_message(stamp: int, twist: dict[str, float]) -> Any:
    types = typestore().types
    vector = types["geometry_msgs/msg/Vector3"]
    body = types["geometry_msgs/msg/Twist"](
        linear=vector(x=twist["linear.x"], y=twist["linear.y"], z=0.0),
        angular=vector(x=0.0, y=0.0, z=twist["angular.z"]),
    )
    return types["geometry_msgs/msg/TwistStamped"](header=header_message(stamp, "base_link"), twist=body)


def teacher(reader: PerceptReader, message: Any, tolerance: float) -> tuple[str, ...]:
    """Back up when the obstacle is about straight ahead, else strafe away from it."""
    front, bearing, _ = reader.vector({"/scan": message})
    if front >= 5.0:
        return ()
    if abs(bearing) <= tolerance:
        return ("back_up",)
    return ("strafe_right",) if bearing > 0 else ("strafe_left",)


def record(folder: Path, count: int) -> int:
    """``count`` demonstrations of keep_clear as bags; how many the teacher brought to success."""
    skill = load_skill(SKILL)
    reader = PerceptReader(skill)
    successes = 0
    for situation in situations("exp2", "train", count=count):
        world = Field(situation)
        tolerance = 10.0 + 20.0 * ((situation.index * 7919) % 101) / 100.0
        messages: list[tuple[str, str, int, Any]] = []
        start = list(episode_start_values(situation))
        messages.append(
            ("/sim/episode", "diagnostic_msgs/msg/DiagnosticStatus", step_stamp_ns(0), episode_message(start))
        )
        while True:
            stamp = step_stamp_ns(world.steps)
            _, obstacles = world.observe()
            scan = scan_message(stamp, obstacles)
            messages.append(("/scan", "sensor_msgs/msg/LaserScan", stamp, scan))
            messages.append(
                ("/odom", "nav_msgs/msg/Odometry", stamp, odometry_message(stamp, world.odometry()))
            )
            if world.done:
                break
            twist = twist_of(skill, teacher(reader, scan, tolerance))
            messages.append(
                ("/cmd_vel", "geometry_msgs/msg/TwistStamped", stamp, twist_message(stamp, twist))
            )
            world.step_twist(twist["linear.x"], twist["linear.y"], twist["angular.z"])
        assert world.outcome is not None
        end = list(episode_end_values(situation, world.outcome, world.steps))
        messages.append(("/sim/episode", "diagnostic_msgs/msg/DiagnosticStatus", stamp, episode_message(end)))
        write_bag(folder / f"keep-{situation.index:03d}", messages)
        successes += world.outcome == "success"
    return successes


def test_the_world_moves_by_any_twist() -> None:
    situation = situations("exp2", "train", count=1)[0]
    world = Field(situation)
    x, y, _ = world.pose.x, world.pose.y, world.pose.heading
    heading = math.radians(world.pose.heading)
    world.step_twist(0.0, 1.0, 0.0)  # strafe left: 100 mm to the robot's left
    assert world.pose.x == pytest.approx(x - 100 * math.sin(heading))
    assert world.pose.y == pytest.approx(y + 100 * math.cos(heading))
    world.step_twist(-1.0, 0.0, 0.0)  # back up: 100 mm backwards
    assert world.pose.x == pytest.approx(x - 100 * math.sin(heading) - 100 * math.cos(heading))


def test_scan_ranges_see_the_obstacle_surface() -> None:
    ranges = scan_ranges([(1.0, 0.0)], ScanLayout(beams=4))  # beams at -180, -90, 0, 90 degrees
    assert ranges[2] == pytest.approx(0.85) and math.isinf(ranges[0]) and math.isinf(ranges[1])


def test_strafe_and_back_up_go_from_the_skill_file_to_the_executors_twist(tmp_path: Path) -> None:
    bags = tmp_path / "bags"
    assert record(bags, 40) == 40
    demonstrations = [demonstration_reader(load_skill(SKILL))(path) for path in sorted(bags.iterdir())]
    labels = {command.label for d in demonstrations for command in d.commands}
    assert labels == {"back_up", "strafe_left", "strafe_right"}
    assert demonstrations[0].percept_names == ("front.range", "front.bearing", "clearance")
    assert not np.isnan(demonstrations[0].poses).any()

    network_file = tmp_path / "keep_clear.net.yaml"
    assert main(["learn", str(bags), "--skill", str(SKILL), "-o", str(network_file), "--quiet"]) == 0
    network = load_network(network_file)
    assert network.action_names == ("back_up", "strafe_left", "strafe_right")
    assert [r.name for r in network.resources] == ["legs"]
    assert {m.action for m in network.modules} == {"back_up", "strafe_left", "strafe_right"}
    assert all(m.resources == {"legs": 1} for m in network.modules)

    # run it as the executor does: scan -> extractors -> network -> the declared actions' Twist
    skill = skill_from_dict(network.skill, "net")
    reader, policy = PerceptReader(skill), NetworkPolicy(network)
    successes, twists = 0, set()
    tests = situations("exp2", "test", count=20)
    for situation in tests:
        world = Field(situation)
        policy.reset()
        while not world.done:
            _, obstacles = world.observe()
            command = policy(reader.vector({"/scan": scan_message(step_stamp_ns(world.steps), obstacles)}))
            assert command == Command.from_actions(policy.actions())
            twist = twist_of(skill, policy.actions())
            twists.add(tuple(twist.values()))
            world.step_twist(twist["linear.x"], twist["linear.y"], twist["angular.z"])
        successes += world.outcome == "success"
    assert (-1.0, 0.0, 0.0) in twists and ({(0.0, 1.0, 0.0), (0.0, -1.0, 0.0)} & twists)
    assert successes >= 16, successes


def test_a_bag_without_the_episode_is_one_line(tmp_path: Path) -> None:
    bags = tmp_path / "bags"
    record(bags, 1)
    path = next(bags.iterdir())
    broken = tmp_path / "broken"
    from ebn_core.skills.bag_source import decoded_messages

    messages = [
        (topic, ty, time, message)
        for (topic, time, message), ty in (
            (
                item,
                {"/scan": "sensor_msgs/msg/LaserScan", "/cmd_vel": "geometry_msgs/msg/TwistStamped"}[item[0]],
            )
            for item in decoded_messages(
                path, {"/scan": "sensor_msgs/msg/LaserScan", "/cmd_vel": "geometry_msgs/msg/TwistStamped"}
            )
        )
    ]
    write_bag(broken, messages)
    with pytest.raises(BagError, match=r"broken: no topic /sim/episode"):
        demonstration_reader(load_skill(SKILL))(broken)


def test_a_latest_matching_skills_bag_gives_each_tick_the_command_received_before_the_next(
    tmp_path: Path,
) -> None:
    import yaml

    document = yaml.safe_load(SKILL.read_text())
    document["step"] = {"match": "latest", "rate_hz": 10, "max_age_s": {"default": 0.5}}
    skill = skill_from_dict(document, "latest.yaml")
    situation = situations("exp2", "train", count=1)[0]
    world = Field(situation)
    _, obstacles = world.observe()
    start = step_stamp_ns(0)
    messages: list[tuple[str, str, int, Any]] = [
        ("/sim/episode", "diagnostic_msgs/msg/DiagnosticStatus", start,
         episode_message(list(episode_start_values(situation)))),
    ]  # fmt: skip
    plan = ["back_up", "strafe_left", "strafe_right", "back_up"]
    for k, action in enumerate([*plan, None]):
        stamp = start + k * 100_000_000
        messages.append(("/scan", "sensor_msgs/msg/LaserScan", stamp, scan_message(stamp, obstacles)))
        if action is not None:  # the command comes 30 ms after the scan it answers
            twist = twist_message(stamp + 30_000_000, twist_of(skill, (action,)))
            messages.append(("/cmd_vel", "geometry_msgs/msg/TwistStamped", stamp + 30_000_000, twist))
    end = list(episode_end_values(situation, "timeout", len(plan)))
    messages.append(("/sim/episode", "diagnostic_msgs/msg/DiagnosticStatus", stamp, episode_message(end)))
    write_bag(tmp_path / "latest", messages)
    demonstration = demonstration_reader(skill)(tmp_path / "latest")
    assert [command.label for command in demonstration.commands] == plan
    assert np.isnan(demonstration.poses).all()  # no /odom recorded: no ground truth
