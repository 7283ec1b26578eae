"""The teaching session where a person broke it, over ROS (the probe plays the person's gamepad).

- Y (re-record) while waiting: the sim sets the held situation aside and sets up the last one again;
  the session goes on (it froze: the sim refused /sim/repeat and the teach node ignored it).
- a gamepad falling silent while it holds the deadman is a release though another /joy source
  (the teleop window) keeps publishing.
- a held situation never starts by itself: an answer to the last situation's end state, younger
  than the sim's command timeout, does not move the next situation's held first step.
- a correction run whose network stands at first starts at Start; runs nobody took over are not
  kept, not even when cut short.
- Back ends with "end pressed", B or Y with "discard pressed" / "re-record pressed", in the
  session's last line and in the bags (not the sim's "timeout").
"""

from __future__ import annotations

import signal
import time
from pathlib import Path
from typing import Any

import pytest

from ebn_testing.ros import PERSON_PACED_SIM, Gamepad, Nodes, RosProbe, require_workspace, wait_until

pytestmark = [pytest.mark.ros, pytest.mark.timeout(120)]

START, END, DISCARD, RERECORD = 7, 6, 1, 3
WALK = {1: 1.0}  # the left stick pushed forward


def _status(messages: list[tuple[float, Any]]) -> dict[str, str]:
    return {kv.key: kv.value for kv in messages[-1][1].values} if messages else {}


def _teach(nodes: Nodes, bags: Path, **params: object) -> Any:
    return nodes.start(
        "ebn_teach_node",
        "teach",
        params={
            "bag_dir": str(bags),
            "teacher": "person",
            "session": True,
            "stepping": "realtime",
            **params,
        },
        label="teach",
    )


def _press_until(pad: Gamepad, button: int, done: Any, timeout: float = 10.0) -> bool:
    """Press ``button`` (again every 0.5 s) until ``done()`` (a press the node did not hear is lost)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        pad.press(button)
        if wait_until(done, 0.5):
            return True
    return done()


def _waiting(statuses: list[tuple[float, Any]], pad: Gamepad) -> bool:
    """The session waits at a situation the sim set up, and the node hears the pad."""

    def ready() -> bool:
        status = _status(statuses)
        return status.get("phase") == "waiting" and bool(status.get("situation")) and pad.connected()

    return wait_until(ready, 30)


def _drive(pad: Gamepad, seconds: float) -> None:
    pad.hold(deadman=True, axes=WALK)
    time.sleep(seconds)
    pad.hold(deadman=False)


def test_rerecord_while_waiting_sets_the_last_situation_up_again_and_the_session_goes_on(
    nodes: Nodes, probe: RosProbe, tmp_path: Path
) -> None:
    require_workspace()
    from diagnostic_msgs.msg import DiagnosticStatus

    statuses = probe.record(DiagnosticStatus, "/teach/session", latched=True)
    pad = Gamepad(probe)
    bags = tmp_path / "bags"
    teach = _teach(nodes, bags)
    sim = nodes.start("ebn_sim_node", "sim", params=PERSON_PACED_SIM, label="sim")
    assert _waiting(statuses, pad), sim.output()
    first = _status(statuses)["situation"]
    assert _press_until(pad, START, lambda: _status(statuses).get("phase") == "recording"), teach.output()
    _drive(pad, 1.0)
    assert _press_until(pad, END, lambda: _status(statuses).get("kept") == "1"), teach.output()
    assert wait_until(lambda: _status(statuses).get("situation", first) != first, 10), teach.output()
    assert _status(statuses)["last"] == "1 end pressed, kept"
    # Y while the next situation waits: the last one is thrown away and its situation comes again
    assert _press_until(
        pad,
        RERECORD,
        lambda: _status(statuses).get("discarded") == "1" and _status(statuses)["situation"] == first,
    ), f"{_status(statuses)}\n{teach.output()}{sim.output()}"
    assert _press_until(pad, START, lambda: _status(statuses).get("phase") == "recording"), teach.output()
    _drive(pad, 1.0)
    assert _press_until(
        pad,
        END,
        lambda: _status(statuses).get("kept") == "1" and "discarded" not in _status(statuses)["last"],
    ), teach.output()
    folder = bags / "go_to_ball"
    assert wait_until(lambda: len(list(folder.glob("*/metadata.yaml"))) == 1, 5), teach.output()
    (kept,) = folder.glob("*/metadata.yaml")
    (discarded,) = (folder / "discarded").glob("*/metadata.yaml")
    assert kept.parent.name.startswith(first) and discarded.parent.name.startswith(first)
    assert "metadata.end_reason: end pressed" in kept.read_text()
    assert 'metadata.set_apart: "re-record pressed"' in discarded.read_text()
    # the situation set aside left no bag (it never ran), and nothing refused anything
    assert len(list(folder.rglob("metadata.yaml"))) == 2
    assert "refused" not in teach.output()


def test_a_gamepad_silent_while_holding_the_deadman_is_a_release_though_the_window_publishes(
    nodes: Nodes, probe: RosProbe, tmp_path: Path
) -> None:
    require_workspace()
    from diagnostic_msgs.msg import DiagnosticStatus
    from geometry_msgs.msg import TwistStamped

    statuses = probe.record(DiagnosticStatus, "/teach/session", latched=True)
    commands = probe.record(TwistStamped, "/cmd_vel")
    pad = Gamepad(probe)
    Gamepad(probe, frame="teleop", rate_hz=30.0)  # the teleop window at rest, publishing all along
    bags = tmp_path / "bags"
    teach = _teach(nodes, bags)
    sim = nodes.start("ebn_sim_node", "sim", params=PERSON_PACED_SIM, label="sim")
    assert _waiting(statuses, pad), sim.output()
    assert _press_until(pad, START, lambda: _status(statuses).get("phase") == "recording"), teach.output()
    pad.hold(deadman=True, axes=WALK)
    assert wait_until(lambda: any(m.twist.linear.x > 0 for _, m in commands), 5), teach.output()
    time.sleep(0.5)
    pad.silent = True  # unplugged with the deadman held
    unplugged = time.monotonic()
    interrupted = bags / "go_to_ball" / "interrupted"
    assert wait_until(lambda: _status(statuses).get("interrupted") == "1", 5), teach.output()
    assert wait_until(lambda: any(interrupted.glob("*/metadata.yaml")), 5), teach.output()
    time.sleep(0.5)
    last_walk = max(t for t, m in commands if m.twist.linear.x > 0)
    assert last_walk <= unplugged + 0.5 + 0.3, "the robot walked on after the pad's 0.5 s timeout"
    (metadata,) = interrupted.glob("*/metadata.yaml")
    assert "no /joy from 'joy'" in metadata.read_text() and "no /joy from 'joy'" in teach.output()


def test_an_answer_to_the_last_situation_s_end_never_starts_the_next_held_situation(
    nodes: Nodes, probe: RosProbe
) -> None:
    require_workspace()
    from diagnostic_msgs.msg import DiagnosticStatus
    from geometry_msgs.msg import PointStamped, TwistStamped
    from nav_msgs.msg import Odometry
    from std_srvs.srv import Trigger

    from ebn_core.io.wire import EPISODE_END, EPISODE_START, episode_first_stamp
    from ebn_ros.conversions import key_values, stamp_ns, time_message

    episodes = probe.record(DiagnosticStatus, "/sim/episode", latched=True)
    odometry = probe.record(Odometry, "/odom")
    probe.record(PointStamped, "/ball")  # a controller: the sim sets up its first situation for it
    cmd_vel = probe.publisher(TwistStamped, "/cmd_vel")
    end, next_situation = (probe.node.create_client(Trigger, name) for name in ("/sim/end", "/sim/next"))
    sim = nodes.start("ebn_sim_node", "sim", params=PERSON_PACED_SIM, label="sim")

    def events(kind: str) -> list[dict[str, str]]:
        return [values for _, m in episodes if (values := key_values(m)).get("event") == kind]

    def walk(stamp: int) -> None:
        message = TwistStamped()
        message.header.stamp = time_message(stamp)
        message.twist.linear.x = 1.0
        cmd_vel.publish(message)

    def call(client: Any) -> None:
        assert client.wait_for_service(timeout_sec=10)
        future = client.call_async(Trigger.Request())
        assert wait_until(future.done, 5) and future.result().success, future.result()

    assert wait_until(lambda: len(events(EPISODE_START)) == 1, 30), sim.output()
    first = episode_first_stamp(events(EPISODE_START)[0])
    assert first is not None
    walk(first)  # the person starts: the clock runs
    assert wait_until(lambda: len({stamp_ns(m.header.stamp) for _, m in odometry}) >= 3, 10), sim.output()
    call(end)
    assert wait_until(lambda: len(events(EPISODE_END)) == 1, 5)
    steps = int(events(EPISODE_END)[0]["steps"])
    walk(first + steps * 100_000_000)  # the stick still pushed: the end state answered
    call(next_situation)
    assert wait_until(lambda: len(events(EPISODE_START)) == 2, 5)
    second = episode_first_stamp(events(EPISODE_START)[1])
    walk(first + steps * 100_000_000)  # and once more, after the next situation was set up
    time.sleep(1.0)
    later = {stamp_ns(m.header.stamp) for _, m in odometry if stamp_ns(m.header.stamp) >= (second or 0)}
    assert later == {second}, "the held situation started by itself"


def test_a_correction_run_of_a_standing_network_starts_and_runs_left_alone_are_not_kept(
    nodes: Nodes, probe: RosProbe, tmp_path: Path
) -> None:
    """The network (the probe, answering every step with the zero command on /nav_vel) stands at
    first: the run starts at Start anyway. Left alone, ended with Back or cut short by a silent
    gamepad, no run is kept, not in corrections/interrupted/ either."""
    require_workspace()
    from diagnostic_msgs.msg import DiagnosticStatus
    from geometry_msgs.msg import PointStamped, TwistStamped
    from nav_msgs.msg import Odometry

    from ebn_ros.conversions import stamp_ns

    nav = probe.publisher(TwistStamped, "/nav_vel")

    def stand(ball: Any) -> None:
        answer = TwistStamped()
        answer.header.stamp = ball.header.stamp
        nav.publish(answer)

    probe.node.create_subscription(PointStamped, "/ball", stand, probe.qos())
    statuses = probe.record(DiagnosticStatus, "/teach/session", latched=True)
    odometry = probe.record(Odometry, "/odom")
    pad = Gamepad(probe)
    bags = tmp_path / "bags"
    teach = _teach(nodes, bags, corrections=True)
    sim = nodes.start("ebn_sim_node", "sim", params=PERSON_PACED_SIM, label="sim")
    assert _waiting(statuses, pad), sim.output()
    assert _press_until(pad, START, lambda: _status(statuses).get("phase") == "recording"), teach.output()
    assert wait_until(lambda: len({stamp_ns(m.header.stamp) for _, m in odometry}) >= 5, 5), (
        "the run of a standing network never started\n" + teach.output() + sim.output()
    )
    assert "correction run 1: the network drives" in teach.output()
    assert _press_until(pad, END, lambda: _status(statuses).get("untouched") == "1"), teach.output()
    assert wait_until(lambda: _status(statuses).get("phase") == "waiting", 10), teach.output()
    assert _press_until(pad, START, lambda: _status(statuses).get("phase") == "recording"), teach.output()
    time.sleep(0.5)
    pad.silent = True  # cut short, nobody took over
    assert wait_until(lambda: _status(statuses).get("untouched") == "2", 5), teach.output()
    assert _status(statuses)["interrupted"] == "0"
    # a third run left alone, stopped with Ctrl-C mid-run
    pad.silent = False
    assert wait_until(lambda: _status(statuses).get("phase") == "waiting", 10), teach.output()
    assert _press_until(pad, START, lambda: _status(statuses).get("phase") == "recording"), teach.output()
    time.sleep(0.5)
    teach.send(signal.SIGINT)
    assert teach.wait(timeout=10) in (0, 130), teach.output()
    assert not list((bags / "go_to_ball").rglob("metadata.yaml")), "a run left alone was kept"
