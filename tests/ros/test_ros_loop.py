"""The loop over ROS: sim + executor in lockstep equal the same run in one process; the executor
stops the robot when percepts stop or turn NaN, and resumes when they return."""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import pytest

from ebn_core.ebn.network_file import load_network
from ebn_core.ebn.policy import NetworkPolicy
from ebn_core.worlds.episode import run_episode
from ebn_core.worlds.scenarios import situations
from ebn_testing import REPO
from ebn_testing.networks import copy_network
from ebn_testing.ros import VENV_BIN, Nodes, RosProbe, require_workspace, wait_until, workspace_environment

if TYPE_CHECKING:
    from rclpy.publisher import Publisher

pytestmark = [pytest.mark.ros, pytest.mark.timeout(120)]


def test_seeded_lockstep_run_over_ros_equals_the_run_in_one_process(
    nodes: Nodes,
    tmp_path: Path,
) -> None:
    require_workspace()
    network_path = copy_network("go_to_ball_hand_made", tmp_path / "net.yaml")
    results = tmp_path / "results.jsonl"
    count = 6
    nodes.start("ebn_exec_node", "executor", params={"network_files": [str(network_path)]}, label="executor")
    simulator = nodes.start(
        "ebn_sim_node",
        "sim",
        params={
            "experiment": "exp1",
            "split": "test",
            "episodes": count,
            "exit_when_done": True,
            "results_file": str(results),
        },
        label="sim",
    )
    assert simulator.wait(timeout=60) == 0, simulator.output()
    episodes = [json.loads(line) for line in results.read_text().splitlines()]
    assert len(episodes) == count

    network = load_network(network_path)
    for record, situation in zip(episodes, situations("exp1", "test", count=count), strict=True):
        reference = run_episode(situation, NetworkPolicy(network))
        assert record["situation"] == situation.name
        assert record["outcome"] == reference.outcome
        assert record["commands"] == [command.label for command in reference.commands]
        assert np.array_equal(np.array(record["poses"]), reference.poses)
        assert np.array_equal(np.array(record["percepts"]), reference.percepts)


def _percepts(probe: RosProbe) -> tuple[Publisher, Publisher, list[tuple[float, Any]]]:
    from geometry_msgs.msg import PointStamped, PoseArray, TwistStamped

    ball = probe.publisher(PointStamped, "/ball")
    obstacles = probe.publisher(PoseArray, "/obstacles")
    commands = probe.record(TwistStamped, "/cmd_vel")
    return ball, obstacles, commands


def _send(
    ball_publisher: Publisher, obstacles_publisher: Publisher, stamp_ns: int, x: float, y: float
) -> None:
    from geometry_msgs.msg import PointStamped, PoseArray

    sec, nanosec = divmod(stamp_ns, 1_000_000_000)
    ball = PointStamped()
    ball.header.stamp.sec, ball.header.stamp.nanosec = sec, nanosec
    ball.header.frame_id = "base_link"
    ball.point.x, ball.point.y = x, y
    obstacles = PoseArray()
    obstacles.header = ball.header
    obstacles_publisher.publish(obstacles)
    ball_publisher.publish(ball)


def _stamp(message: Any) -> int:  # a stamped message (the generated classes are untyped)
    header = message.header
    return int(header.stamp.sec) * 1_000_000_000 + int(header.stamp.nanosec)


def _moving(message: Any) -> bool:  # a TwistStamped
    twist = message.twist
    return twist.linear.x != 0.0 or twist.angular.z != 0.0


def test_executor_stops_the_robot_within_one_control_period_when_percepts_stop_or_turn_nan(
    nodes: Nodes,
    probe: RosProbe,
    tmp_path: Path,
) -> None:
    require_workspace()
    rate, timeout = 20.0, 0.2
    network_path = copy_network("go_to_ball_hand_made", tmp_path / "net.yaml")
    executor = nodes.start(
        "ebn_exec_node",
        "executor",
        params={"network_files": [str(network_path)], "rate": rate, "timeout": timeout},
    )
    ball, obstacles, commands = _percepts(probe)
    assert wait_until(
        lambda: ball.get_subscription_count() > 0 and obstacles.get_subscription_count() > 0, 20
    )
    assert wait_until(lambda: probe.node.count_publishers("/cmd_vel") > 0, 20)
    time.sleep(0.5)  # let discovery settle both ways

    # Good percepts: the ball far ahead, the network walks, one answer per percept set.
    step_ns = 100_000_000
    stamp = 1_000_000_000
    for _ in range(5):
        _send(ball, obstacles, stamp, 2.0, 0.0)
        stamp += step_ns
        time.sleep(0.05)
    assert wait_until(lambda: len(commands) >= 5, 5), executor.output()
    answers = [m for _, m in commands if _stamp(m) % step_ns == 0]
    assert [_stamp(m) for m in answers] == [1_000_000_000 + k * step_ns for k in range(5)]
    assert all(_moving(m) for m in answers)

    # Percepts stop: a zero command within the timeout plus one control period.
    last_sent = time.monotonic()
    assert wait_until(lambda: not _moving(commands[-1][1]), 3), "the robot was never stopped"
    first_zero = next(t for t, m in commands if t > last_sent and not _moving(m))
    assert first_zero - last_sent <= timeout + 1.0 / rate + 0.1, first_zero - last_sent
    assert "no percepts" in executor.output() or wait_until(lambda: "no percepts" in executor.output(), 2)

    # Good percepts again: it moves again without a restart.
    before = len(commands)
    _send(ball, obstacles, stamp, 2.0, 0.0)
    assert wait_until(lambda: any(_stamp(m) == stamp and _moving(m) for _, m in commands[before:]), 5)
    stamp += step_ns

    # NaN percepts: answered at once with a zero command carrying their stamp, and a warning.
    _send(ball, obstacles, stamp, math.nan, 0.0)
    assert wait_until(lambda: any(_stamp(m) == stamp for _, m in commands), 5)
    answer = next(m for _, m in commands if _stamp(m) == stamp)
    assert not _moving(answer)
    assert wait_until(lambda: "invalid percepts" in executor.output(), 3), executor.output()
    stamp += step_ns
    # absurd values (a ball 1e9 m away is fine; a negative distance cannot happen: use inf)
    _send(ball, obstacles, stamp, math.inf, 1.0)
    assert wait_until(lambda: any(_stamp(m) == stamp for _, m in commands), 5)
    assert not _moving(next(m for _, m in commands if _stamp(m) == stamp))
    stamp += step_ns
    _send(ball, obstacles, stamp, 2.0, 0.0)
    assert wait_until(lambda: any(_stamp(m) == stamp and _moving(m) for _, m in commands), 5)


def test_executor_publishes_status_with_a_e_h_per_module(
    nodes: Nodes,
    probe: RosProbe,
    tmp_path: Path,
) -> None:
    require_workspace()
    from diagnostic_msgs.msg import DiagnosticArray

    network_path = copy_network("go_to_ball_hand_made", tmp_path / "net.yaml")
    nodes.start("ebn_exec_node", "executor", params={"network_files": [str(network_path)]})
    ball, obstacles, _commands = _percepts(probe)
    statuses = probe.record(DiagnosticArray, "/ebn/status")
    assert wait_until(lambda: ball.get_subscription_count() > 0, 20)
    assert wait_until(lambda: probe.node.count_publishers("/ebn/status") > 0, 20)
    time.sleep(0.3)
    # ball to the left: turn left (sent again, one step later, until the probe hears the answer)
    for step in range(50):
        _send(ball, obstacles, 1_000_000_000 + step * 100_000_000, 1.0, 1.0)
        if wait_until(lambda: len(statuses) >= 1, 0.2):
            break
    assert statuses, "no /ebn/status"
    array = statuses[0][1]
    names = [status.name for status in array.status]
    assert names[0] == "ebn/executor"
    assert set(names[1:]) == {
        "ebn/module/turn_left_to_ball",
        "ebn/module/turn_right_to_ball",
        "ebn/module/walk_to_ball",
    }
    summary = {kv.key: kv.value for kv in array.status[0].values}
    assert summary["ran"] == "turn_left_to_ball" and summary["command"] == "turn_left"
    for status in array.status[1:]:
        values = {kv.key: kv.value for kv in status.values}
        assert {"a", "e", "h", "ran"} <= set(values)
        assert float(values["h"]) == pytest.approx(
            float(values["a"]) * float(values["e"]), rel=1e-4, abs=1e-6
        )


def _ebn(args: list[str]) -> subprocess.Popen[str]:
    return subprocess.Popen(
        [str(VENV_BIN / "python"), "-m", "ebn_core.cli", *args],
        env=workspace_environment(),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )


def test_ebn_play_drives_the_executor_from_recorded_bags(
    nodes: Nodes,
    probe: RosProbe,
    tmp_path: Path,
) -> None:
    require_workspace()
    from geometry_msgs.msg import TwistStamped

    from ebn_core.skills.bag_source import read_demonstration_bag

    sample = sorted(p for p in (REPO / "bags" / "sample").iterdir() if p.is_dir())[:2]
    if len(sample) < 2:
        pytest.skip("bags/sample is missing")
    network_path = copy_network("go_to_ball_hand_made", tmp_path / "net.yaml")
    nodes.start("ebn_exec_node", "executor", params={"network_files": [str(network_path)], "timeout": 5.0})
    commands = probe.record(TwistStamped, "/cmd_vel")
    assert wait_until(lambda: probe.node.count_publishers("/cmd_vel") > 0, 20)
    time.sleep(0.5)  # the probe's subscription matched before the first answer
    player = _ebn(["play", *map(str, sample), "--rate", "0", "--quiet"])
    try:
        _, errors = player.communicate(timeout=60)
    finally:
        if player.poll() is None:
            os.killpg(player.pid, signal.SIGKILL)
    assert player.returncode == 0, errors
    answers = [m for _, m in commands if _stamp(m) % 100_000_000 == 0]
    # the network's answers, step by step, reset at each bag (as the executor does when time goes back)
    policy = NetworkPolicy(load_network(network_path))
    expected = []
    for bag in sample:
        policy.reset()
        expected += [policy(row) for row in read_demonstration_bag(bag).percepts]
    from ebn_core.io.wire import command_from_twist

    got = [command_from_twist(m.twist.linear.x, m.twist.angular.z) for m in answers]
    assert got == expected


def test_ebn_demo_records_learns_executes_and_reports(tmp_path: Path, ros_domain: int) -> None:
    require_workspace()
    out = tmp_path / "demo"
    demo = _ebn(
        [
            *("demo", "--demonstrations", "9", "--tests", "4", "--no-gif", "--json", "--quiet"),
            *("--domain", str(ros_domain), "--out", str(out)),
        ]
    )
    try:
        output, errors = demo.communicate(timeout=120)
    finally:
        if demo.poll() is None:
            os.killpg(demo.pid, signal.SIGKILL)
    assert demo.returncode == 0, errors
    summary = json.loads(output)
    assert summary["tests"] == 4 and 0.0 <= summary["success"] <= 1.0
    assert summary["teacher_success"] == 1.0
    assert len(list((out / "bags" / "go_to_ball").glob("*/metadata.yaml"))) == 9
    assert Path(summary["plot"]).stat().st_size > 1000
    assert Path(summary["episode_png"]).exists()
    assert not _processes_in_domain(ros_domain), "ebn demo left processes behind"


def _processes_in_domain(domain: int) -> list[int]:
    """Processes of this user whose environment has ROS_DOMAIN_ID=domain (the demo's nodes)."""
    found = []
    needle = f"ROS_DOMAIN_ID={domain}".encode()
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit() or int(entry.name) == os.getpid():
            continue
        try:
            environ = (entry / "environ").read_bytes()
            status = (entry / "stat").read_text().rsplit(")", 1)[1].split()[0]
        except OSError:
            continue
        if status != "Z" and needle in environ.split(b"\0"):
            found.append(int(entry.name))
    return found


def test_ebn_demo_stops_every_node_it_started_on_ctrl_c(tmp_path: Path, ros_domain: int) -> None:
    require_workspace()
    out = tmp_path / "demo"
    demo = _ebn(["demo", "--demonstrations", "300", "--domain", str(ros_domain), "--out", str(out)])
    try:
        logs = out / "logs"
        assert wait_until(lambda: (logs / "sim-record.err").exists(), 30)  # its stderr file
        assert wait_until(lambda: len(_processes_in_domain(ros_domain)) >= 3, 30)
        time.sleep(1.0)
        demo.send_signal(signal.SIGINT)
        _, errors = demo.communicate(timeout=30)
    finally:
        if demo.poll() is None:
            os.killpg(demo.pid, signal.SIGKILL)
    assert demo.returncode == 130, errors
    assert "interrupted" in errors
    assert wait_until(lambda: not _processes_in_domain(ros_domain), 5), _processes_in_domain(ros_domain)


@pytest.mark.ros
def test_executor_combines_several_network_files(nodes: Nodes, tmp_path: Path) -> None:
    require_workspace()
    files = [
        str(copy_network("go_to_ball_hand_made", tmp_path / "ball.yaml")),
        str(copy_network("avoid_obstacle_hand_made", tmp_path / "avoid.yaml")),
    ]
    executor = nodes.start(
        "ebn_exec_node",
        "executor",
        params={"network_files": files, "importance": ["avoid_obstacle=1.0", "go_to_ball=0.6"]},
    )
    assert wait_until(lambda: "running 4 modules" in executor.output(), 20), executor.output()
