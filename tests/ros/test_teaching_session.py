"""A teaching session over ROS: start when ready, discard, the gamepad unplugged, two gamepads.

The scripted teacher stands in for the person (it presses start at each situation's first step);
the test's probe presses the other buttons and plays the gamepads of the fault cases.
"""

from __future__ import annotations

import json
import time
from pathlib import Path

import pytest

from ebn_core.cli import main
from ebn_core.io.bag_folders import load_demonstrations
from ebn_core.skills.bag_source import demonstration_reader, read_demonstration_bag
from ebn_testing.ros import PERSON_PACED_SIM, Nodes, RosProbe, require_workspace, wait_until

START, DISCARD = 7, 1


def _status(messages: list[tuple[float, object]]) -> dict[str, str]:
    if not messages:
        return {}
    return {kv.key: kv.value for kv in messages[-1][1].values}  # type: ignore[attr-defined]


def _joy(frame: str, *, deadman: bool = False, walk: bool = False, press: int | None = None) -> object:
    from sensor_msgs.msg import Joy

    message = Joy()
    message.header.frame_id = frame
    message.axes = [0.0, 1.0 if walk else 0.0]
    buttons = [0] * 8
    buttons[0] = int(deadman)
    if press is not None:
        buttons[press] = 1
    message.buttons = buttons
    return message


@pytest.mark.ros
@pytest.mark.timeout(180)
def test_a_session_keeps_what_the_person_keeps_and_sets_discarded_ones_apart(
    nodes: Nodes, probe: RosProbe, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    require_workspace()
    from diagnostic_msgs.msg import DiagnosticStatus
    from sensor_msgs.msg import Joy

    statuses = probe.record(DiagnosticStatus, "/teach/session", latched=True)
    joy = probe.publisher(Joy, "/joy")
    bags = tmp_path / "bags"
    teach = nodes.start(
        "ebn_teach_node",
        "teach",
        params={"bag_dir": str(bags), "teacher": "person", "session": True, "demonstrations": 2},
        label="teach",
    )
    nodes.start("ebn_teach_node", "teacher", params={"seed": 4, "start_button": START}, label="teacher")
    sim = nodes.start(
        "ebn_sim_node",
        "sim",
        params={
            "experiment": "exp1",
            "split": "train",
            "episodes": 4,
            "markers": False,
            "autoadvance": False,
        },
        label="sim",
    )
    folder = bags / "go_to_ball"
    assert wait_until(lambda: _status(statuses).get("phase") == "finished", 90), sim.output()
    assert _status(statuses)["kept"] == "2" and len(list(folder.glob("*/metadata.yaml"))) == 2
    # the terminal says so too, once, for a person who watches the log rather than the window
    assert wait_until(lambda: "session FINISHED - 2 demonstrations kept" in teach.output(), 5), teach.output()
    # the person throws the last one away (the teacher is silent now: its deadman timed out)
    time.sleep(1.0)
    joy.publish(_joy("pad", press=DISCARD))
    joy.publish(_joy("pad"))
    # the session reopens and the sim sets up the next situation; the teacher records it
    assert wait_until(lambda: (folder / "discarded").is_dir() and any((folder / "discarded").iterdir()), 20)
    assert wait_until(
        lambda: _status(statuses).get("discarded") == "1" and _status(statuses).get("phase") == "finished", 60
    ), sim.output()
    status = _status(statuses)
    assert (status["kept"], status["discarded"]) == ("2", "1")
    # finished again after the discard reopened it
    assert wait_until(lambda: teach.output().count("session FINISHED") == 2, 5), teach.output()
    (discarded,) = (folder / "discarded").iterdir()
    assert read_demonstration_bag(discarded).steps > 0  # whole, kept apart
    demonstrations, skipped = load_demonstrations([folder], read=demonstration_reader())
    assert len(demonstrations) == 2 and skipped == []
    # no idle step before the first command: every recorded demonstration begins by moving
    assert all(not d.commands[0].is_idle for d in demonstrations)
    # the two bags counted twice: learn and replay count the same steps, idle ones too
    network = tmp_path / "net.yaml"
    assert main(["learn", str(folder), "--goals", "go_to_ball", "-o", str(network), "--json"]) == 0
    learned = json.loads(capsys.readouterr().out)
    assert main(["replay", str(folder), "--network", str(network), "--json"]) == 0
    replayed = json.loads(capsys.readouterr().out)
    steps = sum(d.steps for d in demonstrations)
    assert learned["steps"] == replayed["steps"] == steps
    assert learned["idle_steps"] == replayed["idle_steps"] == sum(d.idle_steps for d in demonstrations)


@pytest.mark.ros
@pytest.mark.timeout(180)
def test_an_unplugged_gamepad_stops_the_robot_and_interrupts_the_demonstration(
    nodes: Nodes, probe: RosProbe, tmp_path: Path
) -> None:
    """Real time: the sim holds the situation until the person moves; two gamepads; then silence."""
    require_workspace()
    from diagnostic_msgs.msg import DiagnosticStatus
    from geometry_msgs.msg import TwistStamped
    from nav_msgs.msg import Odometry
    from sensor_msgs.msg import Joy

    commands = probe.record(TwistStamped, "/cmd_vel")
    odometry = probe.record(Odometry, "/odom")
    joy = probe.publisher(Joy, "/joy")
    bags = tmp_path / "bags"
    nodes.start(
        "ebn_teach_node",
        "teach",
        params={"bag_dir": str(bags), "teacher": "person", "session": True, "stepping": "realtime"},
        label="teach",
    )
    sim = nodes.start(
        "ebn_sim_node",
        "sim",
        params=PERSON_PACED_SIM,
        label="sim",
    )

    def publish_for(seconds: float, *messages: object) -> None:
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            for message in messages:
                joy.publish(message)
            time.sleep(0.05)

    assert wait_until(lambda: len(odometry) > 0, 30), sim.output()
    # waiting: the stick is pushed but start is not pressed: nothing moves, no step is taken
    publish_for(1.5, _joy("pad", deadman=True, walk=True))
    stamps = {m.header.stamp.sec * 10**9 + m.header.stamp.nanosec for _, m in odometry}
    assert len(stamps) == 1, "the sim stepped before the person started"
    statuses = probe.record(DiagnosticStatus, "/teach/session", latched=True)
    assert wait_until(lambda: _status(statuses).get("phase") == "waiting", 10)
    deadline = time.monotonic() + 10
    while _status(statuses).get("phase") != "recording" and time.monotonic() < deadline:
        publish_for(0.2, _joy("pad", press=START))
        publish_for(0.1, _joy("pad"))
    assert _status(statuses).get("phase") == "recording", nodes.started[0].output()
    # recording, with a second gamepad at rest publishing at once: the first keeps driving
    publish_for(2.0, _joy("pad", deadman=True, walk=True), _joy("window"))
    moving = [m for _, m in commands[-5:]]
    assert moving and all(m.twist.linear.x > 0 for m in moving), nodes.started[0].output()
    unplugged = time.monotonic()
    assert wait_until(lambda: (bags / "go_to_ball" / "interrupted").is_dir(), 5), sim.output()
    time.sleep(1.0)
    last_walk = max(t for t, m in commands if m.twist.linear.x > 0)
    assert last_walk <= unplugged + 0.5 + 0.3, "the robot walked on after the joy timeout (0.5 s)"
    (interrupted,) = (bags / "go_to_ball" / "interrupted").iterdir()
    assert (interrupted / "metadata.yaml").exists()  # closed, a valid bag, never learned
    assert "no /joy" in (interrupted / "metadata.yaml").read_text()  # marked: why it was cut
    demonstrations, _ = load_demonstrations([bags / "go_to_ball"], read=demonstration_reader())
    assert demonstrations == []
