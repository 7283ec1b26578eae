"""Corrections over ROS: the executor drives on /nav_vel, the deadman takes over, correction bags.

The probe plays the person: in the first situation it takes over for a moment and lets go (the
deadman released mid-correction), in the second it never touches the stick, in the third it holds
on until the situation ends (a correction recorded while the sim resets).
"""

from __future__ import annotations

import time
from pathlib import Path

import pytest

from ebn_core.io.bag_folders import load_demonstrations
from ebn_core.io.wire import episode_of_stamp, episode_start_ns
from ebn_core.learning.corrections import corrected_steps, is_correction
from ebn_testing import DATA
from ebn_testing.ros import Nodes, RosProbe, require_workspace, wait_until

NETWORK = DATA / "networks" / "go_to_ball_one_resource.yaml"
STEP = 100_000_000


def _joy(*, deadman: bool) -> object:
    from sensor_msgs.msg import Joy

    message = Joy()
    message.header.frame_id = "pad"
    message.axes = [1.0 if deadman else 0.0, 0.0]  # the stick pushed left: turn left
    message.buttons = [int(deadman)]
    return message


@pytest.mark.ros
@pytest.mark.timeout(180)
def test_taken_over_stretches_become_correction_bags_and_nothing_else_is_kept(
    nodes: Nodes, probe: RosProbe, tmp_path: Path
) -> None:
    require_workspace()
    from geometry_msgs.msg import TwistStamped
    from nav_msgs.msg import Odometry
    from sensor_msgs.msg import Joy

    odometry = probe.record(Odometry, "/odom")
    commands = probe.record(TwistStamped, "/cmd_vel")
    joy = probe.publisher(Joy, "/joy")
    bags = tmp_path / "bags"
    teach = nodes.start(
        "ebn_teach_node",
        "teach",
        params={"bag_dir": str(bags), "teacher": "person", "corrections": True, "stepping": "realtime"},
        label="teach",
    )
    # the person's gamepad must reach the teach node before the first situation starts
    assert wait_until(lambda: joy.get_subscription_count() > 0, 30), teach.output()  # type: ignore[attr-defined]
    nodes.start(
        "ebn_exec_node",
        "executor",
        args=["--ros-args", "-r", "/cmd_vel:=/nav_vel"],
        params={"network_files": [str(NETWORK)]},
        label="executor",
    )
    sim = nodes.start(
        "ebn_sim_node",
        "sim",
        params={
            "experiment": "exp1",
            "split": "train",
            "episodes": 3,
            "stepping": "realtime",
            "rate": 10.0,
            "exit_when_done": True,
            "markers": False,
            "start_delay": 2.0,  # every subscription (the probe's too) matched before the first step
        },
        label="sim",
    )
    held: dict[int, list[int]] = {0: [], 2: []}
    deadline = time.monotonic() + 120
    while sim.poll() is None and time.monotonic() < deadline:
        if not odometry:
            time.sleep(0.05)
            continue
        stamp = odometry[-1][1].header.stamp.sec * 10**9 + odometry[-1][1].header.stamp.nanosec  # type: ignore[attr-defined]
        episode = episode_of_stamp(stamp)
        step = (stamp - episode_start_ns(episode)) // STEP
        first = min(
            episode_of_stamp(m.header.stamp.sec * 10**9 + m.header.stamp.nanosec) for _, m in odometry[:1]
        )  # type: ignore[attr-defined]
        index = episode - first
        # the first situation: five steps held from its fourth step on, then let go
        holding = (index == 0 and step >= 3 and len(set(held[0]) | {int(step)}) <= 5) or (
            index == 2 and step >= 3
        )
        if holding:
            held[index].append(int(step))
        joy.publish(_joy(deadman=holding))  # type: ignore[attr-defined]
        time.sleep(0.05)
    assert sim.wait(timeout=10) == 0, sim.output()
    assert wait_until(lambda: teach.poll() is None, 1)
    folder = bags / "go_to_ball" / "corrections"
    assert wait_until(lambda: len(list(folder.glob("*/metadata.yaml"))) == 2, 10), (held, teach.output())
    records, skipped = load_demonstrations([bags / "go_to_ball"])
    assert skipped == [] and len(records) == 2 and all(is_correction(r) for r in records)
    first, third = sorted(records, key=lambda r: r.situation.index)
    assert first.situation.index == 0 and third.situation.index == 2  # the second: nobody took over
    # the released deadman: a short stretch of the person's turns, then the network again
    steps = corrected_steps(first)
    # (how many steps the stretch lasts depends on when this loop saw the sim's steps, in real
    # time: only that it ended before the episode did is this test's to check)
    assert steps and steps[-1] < first.steps - 1, (held, steps, first.steps)
    assert all(first.commands[k].turn == 1 for k in steps)
    assert any(not c.turn for c in first.commands[steps[-1] + 6 :]), "the network never drove again"
    # held until the situation ended: corrected up to its last step, and the bag is whole
    assert corrected_steps(third)[-1] == third.steps - 1
    assert commands, "the robot got no command"
