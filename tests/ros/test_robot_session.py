"""Teaching on a robot without a simulator (``episodes:=session``), over ROS.

A fake robot (plain rclpy publishers: /scan at 20 Hz, /odom at 50 Hz, time-of-day stamps, no
/sim/episode, no lockstep) and a scripted gamepad stand in for the robot and the person: start,
drive, end, twice. The teach node steps at 10 Hz from each source's latest message; the bags
are learnable with ``ebn learn --skill``, their commands are the stick's, and with the deadman
released nothing moves. Bad input: a source that never comes, NaN in a source, Ctrl-C during a
demonstration.
"""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest
import yaml

from ebn_core.cli import main
from ebn_core.io.bag_folders import load_demonstrations
from ebn_core.skills.bag_source import demonstration_reader
from ebn_core.skills.skill_file import load_skill
from ebn_core.worlds.actions import IDLE, Command
from ebn_testing import REPO
from ebn_testing.ros import FakeRobot, Gamepad, Nodes, RosProbe, require_workspace, wait_until

pytestmark = [pytest.mark.ros, pytest.mark.timeout(120)]

KEEP_CLEAR = REPO / "tests" / "data" / "skills" / "keep_clear.yaml"
START, END = 7, 6
BACK, LEFT = {1: -1.0}, {0: 1.0}  # the stick pulled back (back_up), pushed left (strafe_left)


def _status(messages: list[tuple[float, Any]]) -> dict[str, str]:
    return {kv.key: kv.value for kv in messages[-1][1].values} if messages else {}


def _teach(nodes: Nodes, skill: Path, bags: Path, **params: object) -> Any:
    return nodes.start(
        "ebn_teach_node",
        "teach",
        params={
            "skill": str(skill),
            "session": True,
            "episodes": "session",
            "teacher": "person",
            "bag_dir": str(bags),
            **params,
        },
        label="teach",
    )


def _drive(gamepad: Gamepad, axes: dict[int, float], seconds: float) -> tuple[float, float]:
    """Hold the deadman and the stick for ``seconds``; (when it began, when it ended), monotonic."""
    import time

    gamepad.hold(deadman=True, axes=axes)
    began = time.monotonic()
    time.sleep(seconds)
    return began, time.monotonic()


def test_two_demonstrations_on_a_robot_are_learnable_and_carry_the_stick_s_commands(
    nodes: Nodes, probe: RosProbe, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    require_workspace()
    import time

    from diagnostic_msgs.msg import DiagnosticStatus
    from geometry_msgs.msg import TwistStamped

    FakeRobot(probe)
    gamepad = Gamepad(probe)
    commands = probe.record(TwistStamped, "/cmd_vel")
    statuses = probe.record(DiagnosticStatus, "/teach/session", latched=True)
    bags = tmp_path / "bags"
    teach = _teach(nodes, KEEP_CLEAR, bags, demonstrations=2)
    assert wait_until(lambda: _status(statuses).get("phase") == "waiting", 30), teach.output()
    assert wait_until(gamepad.connected, 10)
    time.sleep(0.3)  # the robot's topics discovered
    assert commands == []  # waiting: nothing is commanded
    # the skill against the robot's live topics, while the teach node waits
    check = subprocess.run(
        [str(Path(sys.executable).parent / "ebn"), "skill", "check", str(KEEP_CLEAR), "--live", "1"],
        capture_output=True, text=True, timeout=60, env=dict(os.environ),
    )  # fmt: skip
    assert check.returncode == 0, check.stdout + check.stderr
    assert re.search(r"/scan: [1-9]\d* messages", check.stdout) and "front.range [m]: min" in check.stdout

    # 1: back up, then let go of the deadman with the stick still pulled back: nothing moves
    gamepad.press(START)
    assert wait_until(lambda: _status(statuses).get("phase") == "recording", 10), teach.output()
    _drive(gamepad, BACK, 1.0)
    gamepad.hold(deadman=False, axes=BACK)
    released = time.monotonic()
    time.sleep(0.6)
    released_until = time.monotonic()
    gamepad.press(END)
    assert wait_until(lambda: _status(statuses).get("kept") == "1", 10), teach.output()
    # 2: strafe left
    gamepad.hold(deadman=False)
    gamepad.press(START)
    assert wait_until(lambda: _status(statuses).get("phase") == "recording", 10), teach.output()
    _drive(gamepad, LEFT, 1.0)
    gamepad.press(END)
    assert wait_until(lambda: _status(statuses).get("phase") == "finished", 10), teach.output()
    gamepad.hold(deadman=False)

    teach.send(signal.SIGINT)
    assert teach.wait(timeout=20) == 0, teach.output()
    folder = bags / "keep_clear"
    found = sorted(path for path in folder.iterdir() if (path / "metadata.yaml").exists())
    assert len(found) == 2, teach.output()
    assert all("metadata.end_reason: end pressed" in (path / "metadata.yaml").read_text() for path in found)

    skill = load_skill(str(KEEP_CLEAR))
    demonstrations, skipped = load_demonstrations([folder], read=demonstration_reader(skill))
    assert skipped == [] and len(demonstrations) == 2
    first, second = sorted(demonstrations, key=lambda d: d.situation.index)
    back_up, strafe = Command.from_actions(("back_up",)), Command.from_actions(("strafe_left",))
    # 10 Hz for about a second of driving, then the released deadman's idle steps, and nothing else
    driven, idle = first.commands.count(back_up), first.commands.count(IDLE)
    assert first.commands == (back_up,) * driven + (IDLE,) * idle
    assert 6 <= driven <= 15 and 3 <= idle <= 11
    assert set(second.commands) == {strafe} and 6 <= second.steps <= 15
    assert all(d.outcome == "success" and d.situation.experiment == "robot" for d in demonstrations)
    assert first.percepts[-1, 0] > first.percepts[0, 0]  # backing up opened the gap in front

    # what the node published: the skill's Twists for the stick, zero while the deadman was released
    twists = [(at, (m.twist.linear.x, m.twist.linear.y)) for at, m in commands]
    assert {t for _, t in twists} <= {(-1.0, 0.0), (0.0, 1.0), (0.0, 0.0)}
    assert (-1.0, 0.0) in {t for _, t in twists} and (0.0, 1.0) in {t for _, t in twists}
    while_released = [t for at, t in twists if released < at < released_until]
    stopped = while_released.index((0.0, 0.0))  # the first answer after the release came
    assert len(while_released) - stopped >= 3 and set(while_released[stopped:]) == {(0.0, 0.0)}

    network = tmp_path / "keep_clear.net.yaml"
    status = main(["learn", str(folder), "--skill", str(KEEP_CLEAR), "-o", str(network), "--quiet"])
    assert status == 0, capsys.readouterr()
    assert network.exists()


def _warnings(output: str, words: str) -> int:
    return sum(1 for line in output.splitlines() if line.startswith("[WARN]") and words in line)


def _with_speed(tmp_path: Path) -> Path:
    """keep_clear with a percept on /odom too (the robot's speed), so a NaN there matters."""
    document = yaml.safe_load(KEEP_CLEAR.read_text())
    document["percepts"]["speed"] = {
        "topic": "/odom",
        "type": "nav_msgs/msg/Odometry",
        "extractor": "speed",
        "units": "m/s",
    }
    path = tmp_path / "keep_clear_speed.yaml"
    path.write_text(yaml.safe_dump(document, sort_keys=False))
    return path


def test_a_missing_source_nan_and_ctrl_c_stop_the_robot_and_lose_nothing(
    nodes: Nodes, probe: RosProbe, tmp_path: Path
) -> None:
    require_workspace()
    import time

    from diagnostic_msgs.msg import DiagnosticStatus
    from geometry_msgs.msg import TwistStamped

    robot = FakeRobot(probe)
    robot.scanning = False  # the scanner's driver is not up
    gamepad = Gamepad(probe)
    commands = probe.record(TwistStamped, "/cmd_vel")
    statuses = probe.record(DiagnosticStatus, "/teach/session", latched=True)
    bags = tmp_path / "bags"
    teach = _teach(nodes, _with_speed(tmp_path), bags)
    # a source that never comes: one line naming it, and no step however the stick is pushed
    assert wait_until(lambda: "/scan: no message yet" in teach.output(), 30), teach.output()
    assert wait_until(gamepad.connected, 10)
    gamepad.press(START)
    assert wait_until(lambda: _status(statuses).get("phase") == "recording", 10), teach.output()
    _drive(gamepad, BACK, 0.8)
    assert commands == [] and _warnings(teach.output(), "/scan: no message yet") == 1, teach.output()

    # the scanner comes: the demonstration begins; then NaN in the odometry cuts it
    robot.scanning = True
    assert wait_until(lambda: any(m.twist.linear.x == -1.0 for _, m in commands), 10), teach.output()
    robot.odom_nan = True
    assert wait_until(lambda: _status(statuses).get("interrupted") == "1", 10), teach.output()
    time.sleep(0.3)
    last = commands[-1][1]
    assert (last.twist.linear.x, last.twist.linear.y) == (0.0, 0.0)
    assert _warnings(teach.output(), "/odom: NaN in percept speed") == 1, teach.output()
    assert _status(statuses).get("phase") == "waiting"

    # Ctrl-C during a demonstration: its bag is kept under interrupted/
    robot.odom_nan = False
    gamepad.press(START)
    assert wait_until(lambda: _status(statuses).get("phase") == "recording", 10), teach.output()
    _drive(gamepad, LEFT, 0.3)
    assert wait_until(lambda: any(m.twist.linear.y == 1.0 for _, m in commands), 10), teach.output()
    teach.send(signal.SIGINT)
    assert teach.wait(timeout=20) == 0, teach.output()
    folder = bags / "keep_clear"
    interrupted = sorted((folder / "interrupted").iterdir())
    assert len(interrupted) == 2 and all((path / "metadata.yaml").exists() for path in interrupted)
    assert not [path for path in folder.iterdir() if (path / "metadata.yaml").exists()]
