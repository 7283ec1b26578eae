"""The executor is ready before it subscribes: the very first percept set of a run is answered, none
is dropped at start-up; so is the sim: the answer to its first step is the first command it
applies; ``ebn bench ros --json`` carries the bare baseline and the ratios.

No timing is asserted here (the machine is shared): which sets were answered, not how fast.
"""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
from pathlib import Path

import pytest

from ebn_core.io.processes import NodeProcesses
from ebn_ros.answer_latency import EXECUTORS, PerceptFeeder, round_of, start_answerer
from ebn_ros.conversions import header_stamp_ns
from ebn_testing.networks import copy_network
from ebn_testing.ros import (
    INSTALL,
    VENV_BIN,
    Nodes,
    RosProbe,
    require_workspace,
    wait_until,
    workspace_environment,
)

pytestmark = pytest.mark.ros


@pytest.mark.parametrize("executor", EXECUTORS)
def test_the_executor_answers_the_very_first_percept_set_and_drops_none_at_start_up(
    tmp_path: Path, ros_domain: int, executor: str
) -> None:
    require_workspace()
    network = copy_network("go_to_ball_hand_made", tmp_path / "net.yaml")
    with NodeProcesses(INSTALL, tmp_path / "logs", domain=ros_domain) as processes:
        process = start_answerer(processes, "executor", executor, network, 50.0, "executor")
        with PerceptFeeder(ros_domain, seed=3) as source:
            source.wait_for(process)  # sends as soon as the executor subscribes, and a handshake
            sent, received = source.run(50.0, 2.0)
        assert process.poll() is None, process.tail()
    result = round_of(sent, received, 50.0, answerer="executor", executor=executor)
    first = min(sent)
    assert first in received, "the first percept set of the run was not answered"
    assert result.sets == 100 and result.unanswered == 0, result
    assert set(received) >= set(sent)


def test_ebn_bench_ros_json_has_the_bare_baseline_and_the_ratios(tmp_path: Path, ros_domain: int) -> None:
    require_workspace()
    network = copy_network("go_to_ball_hand_made", tmp_path / "net.yaml")
    arguments = ["bench", "ros", "--rates", "50", "--duration", "1", "--episodes", "2"]
    arguments += ["--executors", "events", "--network", str(network), "--domain", str(ros_domain), "--json"]
    bench = subprocess.Popen(
        [str(VENV_BIN / "ebn"), *arguments],
        env=workspace_environment(ROS_DOMAIN_ID=str(ros_domain)),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )
    try:
        output, errors = bench.communicate(timeout=180)
    finally:
        if bench.poll() is None:
            os.killpg(bench.pid, signal.SIGKILL)
    assert bench.returncode == 0, errors
    result = json.loads(output)
    assert result["lockstep"]["episodes"] == 2 and result["lockstep"]["steps_per_second"] > 0
    (row,) = result["answer"]
    assert row["rate_hz"] == 50 and row["rclpy_executor"] == "events"
    for answerer in ("bare", "executor"):
        cell = row[answerer]
        assert cell["sets"] == 50 and cell["rounds"] == 1
        assert 0 < cell["latency_median_ms"] <= cell["latency_p99_ms"] <= cell["latency_max_ms"]
        assert {"late", "unanswered", "first_answer_ms"} <= set(cell)
    ratios = row["ratios"]
    assert ratios["latency_p99_ms"] == pytest.approx(
        row["executor"]["latency_p99_ms"] / row["bare"]["latency_p99_ms"], rel=0.01
    )
    assert result["targets"]["p99_ratio"] == 1.5 and result["targets"]["p99_ratio_at_hz"] == [50.0, 200.0]
    assert [r["answerer"] for r in result["rounds"]] == ["bare", "executor"]  # side by side, bare first


def test_the_sim_applies_the_answer_to_its_very_first_step(nodes: Nodes, probe: RosProbe) -> None:
    """Ready before subscribed, the sim: it builds its situations (and with them loads the world's
    code) before it publishes, so its first situation starts in about 2 ms and its first tick takes
    about 1 ms (measured in-process, markers on; a warm-up tick beforehand changed neither), and in
    real time the answer to step 0 is the command its next tick applies."""
    require_workspace()
    from geometry_msgs.msg import PointStamped, TwistStamped
    from nav_msgs.msg import Odometry

    answers = probe.publisher(TwistStamped, "/cmd_vel")
    first_stamp: list[int] = []

    def answer(ball: PointStamped) -> None:  # walk, at once, whatever the step
        command = TwistStamped()
        command.header.stamp = ball.header.stamp
        command.twist.linear.x = 0.5
        if not first_stamp:
            first_stamp.append(header_stamp_ns(ball))
        answers.publish(command)

    probe.node.create_subscription(PointStamped, "/ball", answer, probe.qos())
    odometry = probe.record(Odometry, "/odom")
    nodes.start(
        "ebn_sim_node",
        "sim",
        params={"stepping": "realtime", "rate": 10.0, "markers": False, "episodes": 1, "start_delay": 0.2},
    )
    assert wait_until(lambda: len(odometry) >= 3, 30), "the sim published no steps"
    by_stamp = {header_stamp_ns(message): message for _, message in list(odometry)}
    stamps = sorted(by_stamp)
    assert first_stamp and stamps[0] == first_stamp[0], "the first /ball seen is not the first step's"

    def x(stamp: int) -> float:
        return float(by_stamp[stamp].pose.pose.position.x)

    def y(stamp: int) -> float:
        return float(by_stamp[stamp].pose.pose.position.y)

    moved = math.hypot(x(stamps[1]) - x(stamps[0]), y(stamps[1]) - y(stamps[0]))
    assert moved > 0.01, "the first tick applied no command: the answer to step 0 came too late"
