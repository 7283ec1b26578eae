"""Starting the workspace's installed ROS 2 executables in tests, as ``ros2 run`` would.

The processes are :class:`ebn_core.io.processes.NodeProcess` (the one helper ``ebn demo``, the
benchmarks and the soak use too): the file colcon put at ``ros2_ws/install/<pkg>/lib/<pkg>/<exe>``,
started with the environment that sourcing ``install/setup.bash`` gives, the venv first on PATH,
the test's ROS_DOMAIN_ID and ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST. Every process runs in its own
process group and is killed on teardown, whatever the test did.
"""

from __future__ import annotations

import contextlib
import math
import signal
import subprocess
import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, TypeVar

import pytest

from ebn_core.io.processes import NodeProcess, node_command, node_environment
from ebn_testing import REPO

if TYPE_CHECKING:  # rclpy only under a sourced ROS; the probe imports it when it is made
    from rclpy.publisher import Publisher
    from rclpy.qos import QoSProfile

Message = TypeVar("Message")  # a ROS message class's instances (the generated classes are untyped)

WORKSPACE = REPO / "ros2_ws"
INSTALL = WORKSPACE / "install"
VENV_BIN = Path(sys.executable).parent

# package -> executables it installs (setup.py entry points)
EXECUTABLES: dict[str, tuple[str, ...]] = {
    "ebn_sim_node": ("sim",),
    "ebn_teach_node": ("teach", "teacher", "teleop"),
    "ebn_exec_node": ("executor",),
}
# The sim as a teaching session uses it: real time at 10 Hz, each situation's first step held until
# the person moves, no automatic advance to the next situation.
PERSON_PACED_SIM: dict[str, object] = {
    "experiment": "exp1",
    "split": "train",
    "stepping": "realtime",
    "rate": 10.0,
    "hold_first_step": True,
    "autoadvance": False,
    "markers": False,
}
# ROS packages without executables of their own (the libraries the nodes share)
LIBRARIES: tuple[str, ...] = ("ebn_ros",)


def executable(package: str, name: str) -> Path:
    """The installed executable ``install/<package>/lib/<package>/<name>``."""
    return INSTALL / package / "lib" / package / name


def workspace_environment(**extra: str) -> dict[str, str]:
    """The environment for an installed executable: the sourced workspace, the venv, this test's domain."""
    if not (INSTALL / "setup.bash").exists():
        return dict(extra)
    headless = {"SDL_VIDEODRIVER": "dummy", "SDL_AUDIODRIVER": "dummy", "MPLBACKEND": "Agg"}
    env = node_environment(INSTALL)
    for key, value in headless.items():
        env.setdefault(key, value)
    env.update(extra)
    return env


class Nodes:
    """Starts installed executables for one test and kills every one of them on teardown."""

    def __init__(self, log_dir: Path) -> None:
        self.log_dir = log_dir
        self.started: list[NodeProcess] = []

    def start(
        self,
        package: str,
        name: str,
        *,
        params: dict[str, object] | None = None,
        params_file: Path | None = None,
        args: Sequence[str] = (),
        env: dict[str, str] | None = None,
        label: str | None = None,
    ) -> NodeProcess:
        """Start ``install/<package>/lib/<package>/<name>`` with ROS arguments."""
        command = node_command(INSTALL, package, name, params=params, params_file=params_file, args=args)
        label = label or f"{name}-{len(self.started)}"
        environment = workspace_environment(**(env or {}))
        node = NodeProcess(command, env=environment, log_dir=self.log_dir, name=label)
        self.started.append(node)
        return node

    def close(self) -> None:
        """Stop everything still running: SIGINT first, then kill."""
        for node in self.started:
            if node.poll() is None:
                node.send(signal.SIGINT)
        deadline = time.monotonic() + 3.0
        for node in self.started:
            remaining = max(0.1, deadline - time.monotonic())
            with contextlib.suppress(subprocess.TimeoutExpired):
                node.process.wait(timeout=remaining)
            node.close()


def wait_until(predicate: Callable[[], bool], timeout: float, interval: float = 0.05) -> bool:
    """Poll ``predicate`` until it is true or ``timeout`` seconds have passed."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return True
        time.sleep(interval)
    return predicate()


def require_workspace() -> None:
    """Skip with a clear reason when the colcon build is missing (run scripts/setup)."""
    if not (INSTALL / "setup.bash").exists():
        pytest.skip("ros2_ws/install is missing: run scripts/setup (it builds the workspace with colcon)")


class RosProbe:
    """An rclpy node inside the test process (its own context), spun in a background thread.

    ``publisher(type, topic)`` and ``record(type, topic)`` (messages with their monotonic receive
    times) let a test drive an executable and watch what it publishes.
    """

    def __init__(self, name: str = "probe") -> None:
        import threading

        import rclpy
        from rclpy.context import Context
        from rclpy.executors import SingleThreadedExecutor

        self.context = Context()
        rclpy.init(context=self.context)
        self.node = rclpy.create_node(name, context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.received: dict[str, list[tuple[float, Any]]] = {}  # per topic: messages of its type
        self._lock = threading.Lock()
        self._thread = threading.Thread(target=self._spin, daemon=True)
        self._running = True
        self._thread.start()

    def _spin(self) -> None:
        while self._running and self.context.ok():
            try:
                self.executor.spin_once(timeout_sec=0.02)
            except Exception:  # shutdown while spinning
                return

    @staticmethod
    def qos(depth: int = 50, *, latched: bool = False) -> QoSProfile:
        """Reliable, optionally transient-local QoS (what the nodes use)."""
        from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

        return QoSProfile(
            depth=depth,
            reliability=ReliabilityPolicy.RELIABLE,
            durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE,
        )

    def publisher(self, message_type: type, topic: str) -> Publisher:
        """A reliable publisher."""
        return self.node.create_publisher(message_type, topic, self.qos())

    def record(
        self, message_type: type[Message], topic: str, *, latched: bool = False
    ) -> list[tuple[float, Message]]:
        """Keep every message of ``topic`` with its receive time; returns the (growing) list."""
        box: list[tuple[float, Message]] = []
        self.received[topic] = box

        def keep(message: Message) -> None:
            with self._lock:
                box.append((time.monotonic(), message))

        self.node.create_subscription(message_type, topic, keep, self.qos(latched=latched))
        return box

    def close(self) -> None:
        """Stop spinning and shut the context down."""
        self._running = False
        self._thread.join(timeout=2)
        self.node.destroy_node()
        self.context.try_shutdown()


def raw_step(stamp: int, ball_x: float) -> dict[str, bytes]:
    """One recorded step of the paper's world as the teach node's recorder receives it.

    Serialized /odom, /ball (at ``ball_x`` m ahead), /obstacles and /cmd_vel (walking), all
    stamped ``stamp`` ns, in the sim's frames (base_link; /odom in odom).
    """
    from geometry_msgs.msg import PointStamped, PoseArray, TwistStamped
    from nav_msgs.msg import Odometry
    from rclpy.serialization import serialize_message

    sec, nanosec = divmod(stamp, 1_000_000_000)
    messages: dict[str, object] = {
        "/odom": Odometry(),
        "/ball": PointStamped(),
        "/obstacles": PoseArray(),
        "/cmd_vel": TwistStamped(),
    }
    for message in messages.values():
        message.header.stamp.sec, message.header.stamp.nanosec = sec, nanosec  # type: ignore[attr-defined]
        message.header.frame_id = "base_link"  # type: ignore[attr-defined]  # what the sim perceives in
    messages["/odom"].header.frame_id = "odom"  # type: ignore[attr-defined]
    messages["/odom"].pose.pose.orientation.w = 1.0  # type: ignore[attr-defined]
    messages["/ball"].point.x = ball_x  # type: ignore[attr-defined]
    messages["/cmd_vel"].twist.linear.x = 1.0  # type: ignore[attr-defined]
    return {topic: serialize_message(message) for topic, message in messages.items()}


class FakeRobot:
    """A robot without a simulator, as plain rclpy publishers on a probe's node: a LaserScan on
    /scan and odometry on /odom, each on its own timer (``scan_hz``, ``odom_hz``), stamped with
    the time of day like a driver's, and /cmd_vel moving it (the latest Twist, held while it is
    fresher than 0.3 s). One obstacle (a point ``obstacle`` m away in the odom frame) is the
    scan's only return (360 beams, the others out of range). No /sim/episode, no lockstep.

    ``scanning`` false silences /scan; ``odom_nan`` puts NaN in the odometry's twist.
    """

    def __init__(
        self,
        probe: RosProbe,
        *,
        scan_hz: float = 20.0,
        odom_hz: float = 50.0,
        obstacle: tuple[float, float] = (0.4, 0.1),
    ) -> None:
        from geometry_msgs.msg import TwistStamped
        from nav_msgs.msg import Odometry
        from sensor_msgs.msg import LaserScan

        self.node = probe.node
        self.obstacle = obstacle
        self.x = self.y = 0.0
        self.scanning = True
        self.odom_nan = False
        self._twist = (0.0, 0.0)
        self._twist_time = -math.inf
        self._last_move = time.monotonic()
        self._scan = self.node.create_publisher(LaserScan, "/scan", probe.qos())
        self._odom = self.node.create_publisher(Odometry, "/odom", probe.qos())
        self.node.create_subscription(TwistStamped, "/cmd_vel", self._on_cmd_vel, probe.qos())
        self.node.create_timer(1.0 / scan_hz, self._publish_scan)
        self.node.create_timer(1.0 / odom_hz, self._publish_odom)

    def _on_cmd_vel(self, message: Any) -> None:
        self._twist = (message.twist.linear.x, message.twist.linear.y)
        self._twist_time = time.monotonic()

    def _move(self) -> None:
        now = time.monotonic()
        if now - self._twist_time < 0.3:
            self.x += self._twist[0] * (now - self._last_move) * 0.1  # slowly: 0.1 m/s per unit
            self.y += self._twist[1] * (now - self._last_move) * 0.1
        self._last_move = now

    def _header(self, message: Any, frame: str) -> None:
        message.header.stamp = self.node.get_clock().now().to_msg()
        message.header.frame_id = frame

    def _publish_scan(self) -> None:
        from sensor_msgs.msg import LaserScan

        self._move()
        if not self.scanning:
            return
        message = LaserScan()
        self._header(message, "base_link")
        message.angle_min, message.angle_max = 0.0, math.radians(359.0)
        message.angle_increment = math.radians(1.0)
        message.scan_time, message.range_min, message.range_max = 0.05, 0.05, 5.0
        ranges = [math.inf] * 360
        dx, dy = self.obstacle[0] - self.x, self.obstacle[1] - self.y
        ranges[round(math.degrees(math.atan2(dy, dx))) % 360] = min(4.9, math.hypot(dx, dy))
        message.ranges = ranges
        self._scan.publish(message)

    def _publish_odom(self) -> None:
        from nav_msgs.msg import Odometry

        message = Odometry()
        self._header(message, "odom")
        message.child_frame_id = "base_link"
        message.pose.pose.position.x, message.pose.pose.position.y = self.x, self.y
        message.pose.pose.orientation.w = 1.0
        speed = self._twist[0] * 0.1 if time.monotonic() - self._twist_time < 0.3 else 0.0
        message.twist.twist.linear.x = math.nan if self.odom_nan else speed
        self._odom.publish(message)


class Gamepad:
    """A gamepad driver as a test plays it: /joy at ``rate_hz`` from a timer on a probe's node
    (``frame_id`` "joy", joy_node's), with the deadman, the stick and presses of session buttons.

    ``hold(deadman=..., axes={index: value})`` sets what is held; ``press(button)`` holds a
    button for three messages, as a thumb does; ``silent`` true stops its messages (unplugged).
    """

    def __init__(
        self, probe: RosProbe, *, axes: int = 6, buttons: int = 11, rate_hz: float = 20.0, frame: str = "joy"
    ) -> None:
        from sensor_msgs.msg import Joy

        self.frame = frame  # header.frame_id: who publishes (the teleop window's is "teleop")

        self.node = probe.node
        self.axes = [0.0] * axes
        self.buttons = [0] * buttons
        self.deadman_button = 0
        self.silent = False
        self._pressed: dict[int, int] = {}
        self._publisher = self.node.create_publisher(Joy, "/joy", probe.qos())
        self.node.create_timer(1.0 / rate_hz, self._publish)

    def hold(self, *, deadman: bool, axes: dict[int, float] | None = None) -> None:
        """Hold (or release) the deadman and set the stick's axes (the others centred)."""
        self.axes = [0.0] * len(self.axes)
        for index, value in (axes or {}).items():
            self.axes[index] = value
        self.buttons[self.deadman_button] = int(deadman)

    def connected(self) -> bool:
        """True once something subscribes to its /joy (a press before that would be lost)."""
        return bool(self._publisher.get_subscription_count())

    def press(self, button: int) -> None:
        """Press ``button`` for three messages, then release it."""
        self._pressed[button] = 3

    def _publish(self) -> None:
        from sensor_msgs.msg import Joy

        if self.silent:
            return
        message = Joy()
        message.header.stamp = self.node.get_clock().now().to_msg()
        message.header.frame_id = self.frame
        buttons = list(self.buttons)
        for button, left in list(self._pressed.items()):
            buttons[button] = 1
            if left <= 1:
                del self._pressed[button]
            else:
                self._pressed[button] = left - 1
        message.axes = list(self.axes)
        message.buttons = buttons
        self._publisher.publish(message)
