"""The teleop window node in this process, fed over ROS by a second node of the same context:
"action:" cleared while the session waits, who drives in corrections and whether the run is kept,
its Joy per source (a gamepad unplugged is no longer sent, and the real teach node times it out),
and a screenshot at FINISHED."""

from __future__ import annotations

import os
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")  # headless: before pygame starts a display
import pygame
import pytest

from ebn_core.teaching.session import FINISHED, RECORDING, WAITING, SessionStatus
from ebn_teach_node import field_view
from ebn_teach_node.field_view import FieldView
from ebn_teach_node.teleop_sources import KEYS_FRAME, Gamepads
from ebn_testing.ros import Nodes, require_workspace
from ebn_testing.teleop import FakeGamepad


@dataclass
class Window:
    """The window node, a feeder node beside it, and one executor spinning both."""

    node: Any  # TeleopNode (imported with rclpy inside the fixture)
    feeder: Any  # rclpy Node
    spin: Callable[[Callable[[], bool], float], bool]
    publish: Callable[[str, Any], None]  # topic, message
    joys: list[Any]  # what the window published on /joy (its own subscription's copy)


def _status(phase: str, number: int = 1, *, corrections: bool = False) -> Any:
    from diagnostic_msgs.msg import DiagnosticStatus, KeyValue

    status = SessionStatus(phase, number, 3, number - 1, 0, 0, corrections=corrections)
    return DiagnosticStatus(values=[KeyValue(key=k, value=v) for k, v in status.values().items()])


@pytest.fixture
def window(ros_domain: int, tmp_path: Path) -> Iterator[Window]:
    del ros_domain  # the window and its feeder talk in this test's domain
    import rclpy
    from diagnostic_msgs.msg import DiagnosticStatus
    from geometry_msgs.msg import TwistStamped
    from rclpy.executors import SingleThreadedExecutor
    from sensor_msgs.msg import Joy

    from ebn_ros.qos import reliable
    from ebn_teach_node.teleop_node import TeleopNode

    screenshot = tmp_path / "finished.png"
    params = {"width": 300, "height": 300, "use_gamepad": False, "screenshot": str(screenshot)}
    params |= {"screenshot_after": 3, "exit_after_screenshot": True}
    arguments = ["--ros-args"]
    for key, value in params.items():
        arguments += ["-p", f"{key}:={str(value).lower() if isinstance(value, bool) else value}"]
    rclpy.init(args=arguments)
    node = TeleopNode()
    feeder = rclpy.create_node("feeder")
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    executor.add_node(feeder)
    publishers = {
        "/teach/session": feeder.create_publisher(
            DiagnosticStatus, "/teach/session", reliable(1, latched=True)
        ),
        "/cmd_vel": feeder.create_publisher(TwistStamped, "/cmd_vel", reliable()),
        "/joy": feeder.create_publisher(Joy, "/joy", reliable()),
    }
    joys: list[Any] = []
    feeder.create_subscription(Joy, "/joy", joys.append, reliable())

    def spin(condition: Callable[[], bool], timeout: float) -> bool:
        deadline = time.monotonic() + timeout
        while not condition() and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.02)
        return condition()

    def publish(topic: str, message: Any) -> None:
        publishers[topic].publish(message)

    # both nodes see each other before the test publishes (one context: quick)
    assert spin(lambda: all(p.get_subscription_count() > 0 for p in publishers.values()), 10)
    try:
        yield Window(node, feeder, spin, publish, joys)
    finally:
        executor.shutdown()
        node.close()
        node.destroy_node()
        feeder.destroy_node()
        rclpy.shutdown()


def _walking() -> Any:
    from geometry_msgs.msg import TwistStamped

    message = TwistStamped()
    message.twist.linear.x = 1.0
    return message


@pytest.mark.ros
def test_action_shows_the_command_while_recording_and_none_once_the_session_waits(window: Window) -> None:
    window.publish("/teach/session", _status(RECORDING))
    assert window.spin(lambda: window.node.state.phase == RECORDING, 5)
    window.publish("/cmd_vel", _walking())
    assert window.spin(lambda: window.node.state.action == "walk", 5)
    window.publish("/teach/session", _status(WAITING, 2))
    assert window.spin(lambda: window.node.state.phase == WAITING, 5)
    assert window.node.state.action == "none"  # not the last situation's walk
    window.publish("/cmd_vel", _walking())  # a command between demonstrations is none of them
    window.spin(lambda: False, 0.3)
    assert window.node.state.action == "none"


@pytest.mark.ros
def test_corrections_say_who_drives_and_whether_the_run_is_kept(window: Window) -> None:
    from sensor_msgs.msg import Joy

    def joy(held: bool) -> Joy:
        message = Joy(axes=[0.0, 1.0], buttons=[int(held)])
        message.header.frame_id = "joy"  # a gamepad under joy_node
        return message

    window.publish("/teach/session", _status(WAITING, corrections=True))
    assert window.spin(lambda: window.node.state.phase == WAITING, 5)
    assert window.spin(lambda: True, 0.2) and window.node.state.driver == ""  # nothing runs yet
    window.publish("/teach/session", _status(RECORDING, corrections=True))
    assert window.spin(
        lambda: window.node.state.driver == "DRIVING: network - not kept unless you take over", 5
    )
    window.publish("/joy", joy(True))
    assert window.spin(lambda: window.node.state.driver.startswith("DRIVING: you"), 5)
    window.publish("/joy", joy(False))
    assert window.spin(lambda: "network again - kept as a correction" in window.node.state.driver, 5)
    # the next run starts untouched
    window.publish("/teach/session", _status(RECORDING, 2, corrections=True))
    assert window.spin(lambda: "not kept unless you take over" in window.node.state.driver, 5)
    # demonstrations: the person always drives, no line
    window.publish("/teach/session", _status(RECORDING, 3))
    assert window.spin(lambda: window.node.state.driver == "", 5)


@pytest.mark.ros
def test_the_window_sends_a_gamepads_joy_under_its_frame_and_stops_when_it_is_unplugged(
    window: Window,
) -> None:
    pad = FakeGamepad(5, [0.0, -1.0], [1, 0, 0, 0, 0, 0, 0, 0])
    window.node.gamepads = Gamepads(lambda index: pad, lambda: 1)
    frames = lambda: {m.header.frame_id for m in window.joys[-6:]}  # noqa: E731
    assert window.spin(lambda: frames() == {KEYS_FRAME, "teleop/gamepad/5"}, 5), frames()
    pygame.event.post(pygame.event.Event(pygame.JOYDEVICEREMOVED, instance_id=5))
    assert window.spin(lambda: frames() == {KEYS_FRAME}, 5), frames()


@pytest.mark.ros
def test_a_screenshot_at_finished_is_taken_without_odometry_and_shows_the_finished_square(
    window: Window, tmp_path: Path
) -> None:
    window.publish("/teach/session", _status(FINISHED, 3))
    assert window.spin(lambda: window.node.finished, 10), "no screenshot without /odom at FINISHED"
    assert window.node.state.info == ""  # not "waiting for /odom": none will come
    image = pygame.image.load(str(tmp_path / "finished.png"))
    size = field_view.PHASE_SQUARE
    centre = (300 - 6 - size // 2, 6 + size // 2)
    assert tuple(image.get_at(centre))[:3] == field_view.PHASE_COLOURS[FINISHED]
    assert tuple(image.get_at((300 - 6 - size + 1, 6 + 1)))[:3] == field_view.PHASE_OUTLINE
    assert FieldView((300, 300)).size == image.get_size()


@pytest.mark.ros
@pytest.mark.timeout(60)
def test_the_teach_node_hears_the_windows_gamepad_fall_silent_while_its_keys_go_on(
    window: Window, nodes: Nodes, tmp_path: Path
) -> None:
    """Through the real teach node: the window passes a gamepad through that holds the deadman
    and walks; unplugged, the window sends only its keys' /joy, and the teach node times the
    gamepad's source out (the robot stops) although /joy goes on at 30 Hz."""
    require_workspace()
    pad = FakeGamepad(5, [0.0, -1.0], [1, 0, 0, 0, 0, 0, 0, 0])
    window.node.gamepads = Gamepads(lambda index: pad, lambda: 1)
    teach = nodes.start("ebn_teach_node", "teach", params={"bag_dir": str(tmp_path / "bags")})
    # the window's own subscription, the feeder's and the teach node's
    heard = lambda: window.node.joy_publisher.get_subscription_count() > 2  # noqa: E731
    assert window.spin(heard, 30), teach.output()
    window.spin(lambda: False, 1.5)  # the gamepad holds the deadman for a while: no silence
    silent = "no /joy from 'teleop/gamepad/5' for 0.5 s while others publish"
    assert silent not in teach.output()
    pygame.event.post(pygame.event.Event(pygame.JOYDEVICEREMOVED, instance_id=5))
    assert window.spin(lambda: silent in teach.output(), 10), teach.output()
    assert "the robot stops" in teach.output()
