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
from ebn_core.io.wire import EPISODE_START, episode_first_stamp
from ebn_core.learning.corrections import corrected_steps, is_correction
from ebn_core.skills.bag_source import demonstration_reader
from ebn_core.teaching.episodes import EpisodeTimeline
from ebn_testing import DATA
from ebn_testing.ros import PERSON_PACED_SIM, Nodes, RosProbe, require_workspace, wait_until

NETWORK = DATA / "networks" / "go_to_ball_one_resource.yaml"


def _joy(*, deadman: bool) -> object:
    from sensor_msgs.msg import Joy

    message = Joy()
    message.header.frame_id = "pad"
    message.axes = [1.0 if deadman else 0.0, 0.0]  # the stick pushed left: turn left
    message.buttons = [int(deadman)]
    return message


def _start_the_executor_on_nav_vel(nodes: Nodes) -> None:
    """The executor drives through the teach node's arbitration: its /cmd_vel remapped to /nav_vel."""
    nodes.start(
        "ebn_exec_node",
        "executor",
        args=["--ros-args", "-r", "/cmd_vel:=/nav_vel"],
        params={"network_files": [str(NETWORK)]},
        label="executor",
    )


@pytest.mark.ros
@pytest.mark.timeout(180)
def test_taken_over_stretches_become_correction_bags_and_nothing_else_is_kept(
    nodes: Nodes, probe: RosProbe, tmp_path: Path
) -> None:
    require_workspace()
    from diagnostic_msgs.msg import DiagnosticStatus
    from geometry_msgs.msg import TwistStamped
    from nav_msgs.msg import Odometry
    from sensor_msgs.msg import Joy

    from ebn_ros.conversions import episode_number, key_values, stamp_ns

    odometry = probe.record(Odometry, "/odom")
    episodes = probe.record(DiagnosticStatus, "/sim/episode", latched=True)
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
    assert wait_until(lambda: joy.get_subscription_count() > 0, 30), teach.output()
    _start_the_executor_on_nav_vel(nodes)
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
    # where the sim's episodes lie on the stamps: what /sim/episode says, as the nodes read it
    timeline = EpisodeTimeline()
    seen: list[int] = []  # the episodes' numbers, in the order the sim announced them
    read = 0
    held: dict[int, list[int]] = {0: [], 2: []}
    deadline = time.monotonic() + 120
    while sim.poll() is None and time.monotonic() < deadline:
        for _, message in episodes[read:]:
            read += 1
            values = key_values(message)
            first_stamp, number = episode_first_stamp(values), episode_number(message)
            if values.get("event") == EPISODE_START and first_stamp is not None and number is not None:
                timeline.started(number, first_stamp, int(values["step_limit"]))
                seen += [] if number in seen else [number]
        located = timeline.locate(stamp_ns(odometry[-1][1].header.stamp)) if odometry else None
        if located is None:
            time.sleep(0.05)
            continue
        number, step = located
        index = seen.index(number)
        # the first situation: five steps held from its fourth step on, then let go
        holding = (index == 0 and step >= 3 and len(set(held[0]) | {int(step)}) <= 5) or (
            index == 2 and step >= 3
        )
        if holding:
            held[index].append(int(step))
        joy.publish(_joy(deadman=holding))
        time.sleep(0.05)
    assert sim.wait(timeout=10) == 0, sim.output()
    assert wait_until(lambda: teach.poll() is None, 1)
    folder = bags / "go_to_ball" / "corrections"
    assert wait_until(lambda: len(list(folder.glob("*/metadata.yaml"))) == 2, 10), (held, teach.output())
    records, skipped = load_demonstrations([bags / "go_to_ball"], read=demonstration_reader())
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


def _pad(*, deadman: bool = False, press: int | None = None) -> object:
    from sensor_msgs.msg import Joy

    message = Joy()
    message.header.frame_id = "pad"
    message.axes = [1.0 if deadman else 0.0, 0.0]  # the stick pushed left: turn left
    buttons = [0] * 8
    buttons[0] = int(deadman)
    if press is not None:
        buttons[press] = 1
    message.buttons = buttons
    return message


@pytest.mark.ros
@pytest.mark.timeout(240)
def test_corrections_in_a_teaching_session_start_end_and_keep_from_the_gamepad(
    nodes: Nodes, probe: RosProbe, tmp_path: Path
) -> None:
    """Session and corrections together: the person starts each run from the gamepad (the sim holds
    the situation until then), leaves the first run alone (untouched: no bag), unplugs the gamepad
    while correcting the second (interrupted, kept apart), takes over in the third and ends it with
    the end button (a correction kept, counted in /teach/session)."""
    require_workspace()
    from diagnostic_msgs.msg import DiagnosticStatus
    from geometry_msgs.msg import TwistStamped
    from nav_msgs.msg import Odometry
    from sensor_msgs.msg import Joy

    start, end = 7, 6
    odometry = probe.record(Odometry, "/odom")
    commands = probe.record(TwistStamped, "/cmd_vel")
    statuses = probe.record(DiagnosticStatus, "/teach/session", latched=True)
    joy = probe.publisher(Joy, "/joy")
    bags = tmp_path / "bags"
    teach = nodes.start(
        "ebn_teach_node",
        "teach",
        params={
            "bag_dir": str(bags),
            "teacher": "person",
            "corrections": True,
            "session": True,
            "demonstrations": 1,
            "stepping": "realtime",
        },
        label="teach",
    )
    assert wait_until(lambda: joy.get_subscription_count() > 0, 30), teach.output()
    _start_the_executor_on_nav_vel(nodes)
    sim = nodes.start(
        "ebn_sim_node",
        "sim",
        params=PERSON_PACED_SIM,
        label="sim",
    )

    def status() -> dict[str, str]:
        return {kv.key: kv.value for kv in statuses[-1][1].values} if statuses else {}

    def publish_for(seconds: float, message: object) -> None:
        stop = time.monotonic() + seconds
        while time.monotonic() < stop:
            joy.publish(message)
            time.sleep(0.05)

    def press_until(button: int, done: object, timeout: float = 15.0) -> None:
        deadline = time.monotonic() + timeout
        while not done() and time.monotonic() < deadline:  # type: ignore[operator]
            publish_for(0.2, _pad(press=button))
            publish_for(0.1, _pad())
        assert done(), (status(), teach.output())  # type: ignore[operator]

    def publishing_until(done: object, timeout: float) -> bool:
        deadline = time.monotonic() + timeout
        while not done() and time.monotonic() < deadline:  # type: ignore[operator]
            publish_for(0.1, _pad())
        return bool(done())  # type: ignore[operator]

    def stamps() -> set[int]:
        return {stamp_of(m) for _, m in odometry}

    def stamp_of(message: object) -> int:
        header = message.header  # type: ignore[attr-defined]
        return int(header.stamp.sec) * 10**9 + int(header.stamp.nanosec)

    assert wait_until(lambda: len(odometry) > 0 and status().get("mode") == "corrections", 30), sim.output()
    # waiting: the network's answers come, but nothing moves before the person presses start
    publish_for(1.5, _pad())
    assert len(stamps()) == 1, "the sim stepped before the person started"
    assert status()["phase"] == "waiting"
    press_until(start, lambda: status().get("phase") == "recording")
    # a gamepad driver publishes all the time (joy_node's autorepeat): silence would interrupt the run
    assert publishing_until(lambda: len(stamps()) > 5, 15), (status(), teach.output())
    # the first run is left alone, ended early: untouched, no bag
    press_until(end, lambda: status().get("untouched") == "1")
    assert status()["phase"] == "waiting" and status()["kept"] == "0"
    # the second run: taken over, then the gamepad falls silent mid-correction (unplugged): the
    # run is cut, its bag closed and marked, kept apart in corrections/interrupted/, the robot stops
    press_until(start, lambda: status().get("phase") == "recording")
    publish_for(0.6, _pad(deadman=True))
    silent = time.monotonic()
    assert wait_until(lambda: status().get("interrupted") == "1", 5), (status(), teach.output())
    interrupted = bags / "go_to_ball" / "corrections" / "interrupted"
    assert wait_until(lambda: len(list(interrupted.glob("*/metadata.yaml"))) == 1, 5), teach.output()
    (cut,) = interrupted.glob("*/metadata.yaml")
    assert "set_apart" in cut.read_text() and "no /joy" in cut.read_text()
    time.sleep(1.0)
    late = [m for t, m in commands if t > silent + 0.5 + 0.3 and (m.twist.linear.x or m.twist.angular.z)]
    assert not late, "the robot was driven on after the gamepad fell silent (joy timeout 0.5 s)"
    # the third run: started, taken over for a moment, released, ended: a correction kept
    press_until(start, lambda: status().get("phase") == "recording")
    publish_for(0.3, _pad())  # the network drives a little
    publish_for(0.6, _pad(deadman=True))
    publish_for(0.8, _pad())  # released mid-run: the network again after the mux's timeout
    press_until(end, lambda: status().get("phase") == "finished")
    assert (status()["kept"], status()["untouched"], status()["interrupted"]) == ("1", "1", "1"), status()
    folder = bags / "go_to_ball" / "corrections"
    assert wait_until(lambda: len(list(folder.glob("*/metadata.yaml"))) == 1, 10), teach.output()
    records, skipped = load_demonstrations([bags / "go_to_ball"], read=demonstration_reader())
    assert skipped == [] and len(records) == 1 and is_correction(records[0])
    steps = corrected_steps(records[0])
    assert steps and all(records[0].commands[k].turn == 1 for k in steps)
    # the run began at start with whatever the network answered (a network standing at first
    # starts too: tests/ros/test_teach_session_person.py); the person's steps are the turns
    assert records[0].steps > max(steps)
