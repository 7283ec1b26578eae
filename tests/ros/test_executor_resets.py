"""The executor starts its activations afresh on an explicit episode start, when time goes
backwards and after a gap longer than its timeout, and nowhere else; it knows nothing of how the
simulator lays out its time (the stamps here are not the sim's layout).

A probe plays the percept source: step by step it sends /obstacles and /ball with one stamp, waits
for the executor's /ebn/status of that stamp and reads every module's activation a. The same
percepts go through an in-process :class:`NetworkPolicy` with resets exactly where the rules say;
the activations must match step for step, and a policy never reset must differ at each reset (so
the comparison can fail).
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from typing import Any

import pytest

from ebn_core.ebn.network_file import load_network
from ebn_core.ebn.policy import NetworkPolicy
from ebn_core.io.wire import episode_start_values
from ebn_core.worlds.percepts import percepts_from_positions
from ebn_core.worlds.protocol import PAPER_PARAMETERS
from ebn_core.worlds.scenarios import situations
from ebn_testing.networks import copy_network
from ebn_testing.ros import Nodes, RosProbe, require_workspace, wait_until

pytestmark = [pytest.mark.ros, pytest.mark.timeout(120)]

STEP = 100_000_000  # 0.1 s between percept sets
START = 7_000_000_000  # any time line: not the sim's (episodes 1000 s apart from 1 s)


def _plan() -> tuple[list[int], list[int], dict[int, int]]:
    """Stamps of the steps, the indices where the activations must start afresh, and the
    announced episode starts (index of the step before which it is announced -> first stamp)."""
    stamps = [START + k * STEP for k in range(5)]  # a run
    announced = {5: stamps[-1] + STEP}  # an episode announced, its first step right after, no gap
    stamps += [stamps[-1] + k * STEP for k in range(1, 5)]
    stamps += [stamps[-1] - 3 * STEP + k * STEP for k in range(3)]  # time goes backwards
    stamps += [stamps[-1] + 5 * STEP + k * STEP for k in range(3)]  # a 0.5 s gap (timeout 0.3 s)
    return stamps, [5, 9, 12], announced


def _positions(k: int) -> tuple[tuple[float, float], tuple[tuple[float, float], ...]]:
    angle = 0.9 * math.sin(0.7 * k)  # the ball swings from side to side
    return (1.2 * math.cos(angle), 1.2 * math.sin(angle)), ((2.0, -1.5),)


def _activations(status: Any) -> list[str]:
    return [next(v.value for v in s.values if v.key == "a") for s in status.status[1:]]


def _in_process(network_path: Path, stamps: list[int], resets: list[int] | None) -> list[list[str]]:
    network = load_network(network_path)
    paper = PAPER_PARAMETERS
    parameters = dataclasses.replace(
        network.parameters,
        beta=paper["beta"],
        gamma=paper["gamma"],
        delta=paper["delta"],
        theta=paper["theta"],
        theta_decay=paper["theta_decay"],
        p=0.5,
    )
    policy = NetworkPolicy(network, parameters)
    rows = []
    for k in range(len(stamps)):
        if resets is not None and k in resets:
            policy.reset()
        policy(percepts_from_positions(*_positions(k)))
        assert policy.last_tick is not None
        rows.append([f"{a:.6g}" for a in policy.last_tick.activation.tolist()])
    return rows


def test_activations_start_afresh_on_episode_start_time_going_back_and_a_gap_only(
    nodes: Nodes, probe: RosProbe, tmp_path: Path
) -> None:
    require_workspace()
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
    from geometry_msgs.msg import Point, PointStamped, Pose, PoseArray

    from ebn_ros.conversions import time_message

    network = copy_network("go_to_ball_hand_made", tmp_path / "net.yaml")
    nodes.start("ebn_exec_node", "executor", params={"network_files": [str(network)], "timeout": 0.3})
    statuses = probe.record(DiagnosticArray, "/ebn/status")
    ball_out = probe.publisher(PointStamped, "/ball")
    obstacles_out = probe.publisher(PoseArray, "/obstacles")
    episode_out = probe.node.create_publisher(DiagnosticStatus, "/sim/episode", probe.qos(latched=True))
    assert wait_until(
        lambda: (
            ball_out.get_subscription_count() > 0
            and episode_out.get_subscription_count() > 0
            and probe.node.count_publishers("/ebn/status") > 0
        ),
        60,
    )
    situation = situations("exp1", "test", count=1)[0]
    stamps, resets, announced = _plan()
    seen: list[list[str]] = []
    for k, stamp in enumerate(stamps):
        if k in announced:
            values = episode_start_values(situation, first_stamp=announced[k])
            episode_out.publish(
                DiagnosticStatus(
                    name="sim/episode",
                    message="episode 1 start",
                    values=[KeyValue(key=key, value=value) for key, value in values],
                )
            )
        ball, obstacles = _positions(k)
        obstacles_message = PoseArray(poses=[Pose(position=Point(x=x, y=y)) for x, y in obstacles])
        obstacles_message.header.stamp = time_message(stamp)
        obstacles_message.header.frame_id = "base_link"  # the frame the paper's skill file declares
        ball_message = PointStamped(point=Point(x=ball[0], y=ball[1]))
        ball_message.header = obstacles_message.header
        obstacles_out.publish(obstacles_message)
        ball_out.publish(ball_message)

        def answered(stamp: int = stamp) -> bool:
            return any(
                m.header.stamp.sec * 1_000_000_000 + m.header.stamp.nanosec == stamp
                for _, m in list(statuses)
            )

        assert wait_until(answered, 10), f"no /ebn/status for step {k}"
        message = next(
            m for _, m in reversed(list(statuses))
            if m.header.stamp.sec * 1_000_000_000 + m.header.stamp.nanosec == stamp
        )  # fmt: skip
        seen.append(_activations(message))

    expected = _in_process(network, stamps, resets)
    never_reset = _in_process(network, stamps, None)
    assert seen == expected
    for k in resets:
        assert never_reset[k] != expected[k], f"step {k}: a reset changes nothing here: no proof"
