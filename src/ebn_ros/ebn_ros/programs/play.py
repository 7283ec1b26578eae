"""``ebn play BAG...``: publish recorded bags' topics, a stand-in for ``ros2 bag play``.

The messages go out as the raw CDR bytes the bag holds (nothing is decoded), on their recorded
topics and types, bag after bag. ``--rate R`` plays at R times the recorded speed (1: as
recorded). ``--rate 0`` plays as fast as the executor keeps up: each step's percepts are
published and the next step waits for the /cmd_vel that answers them (or ``--step-timeout``);
the recorded /cmd_vel is not published then, so the answers are the executor's own. This drives
an executor from a recording, e.g. ``ebn play bags/sample --rate 0`` beside
``ros2 run ebn_exec_node executor``. Ctrl-C or SIGTERM stops it after the message in flight
(status 130).
"""

from __future__ import annotations

import argparse
import importlib
import importlib.util
import re
import signal
import sys
import threading
import time
from collections.abc import Iterator
from pathlib import Path
from types import FrameType
from typing import Any

from ebn_core.io.wire import (
    CLOCK_TOPIC,
    CMD_VEL_TOPIC,
    cdr_header_stamp,
    stamp_from_sec_nanosec,
)
from ebn_ros.pairing import PERCEPT_TOPICS, PerceptPairing


class PlayError(RuntimeError):
    """A bag that cannot be played (the message names it)."""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``ebn play``."""
    parser.add_argument(
        "bags", nargs="+", metavar="BAG", help="bag directories, .mcap files or folders of bags"
    )
    parser.add_argument(
        "--rate",
        type=float,
        default=1.0,
        help="speed factor (1: as recorded); 0: as fast as /cmd_vel answers",
    )
    parser.add_argument("--clock", action="store_true", help="also publish /clock from the recorded stamps")
    parser.add_argument(
        "--skip-topic", action="append", default=[], metavar="TOPIC", help="do not publish TOPIC"
    )
    parser.add_argument(
        "--wait", type=float, default=5.0, help="seconds to wait for a subscriber before playing (5)"
    )
    parser.add_argument(
        "--step-timeout", type=float, default=1.0, help="with --rate 0: seconds to wait for an answer (1)"
    )
    parser.add_argument("--quiet", action="store_true", help="no progress lines")


def _bag_paths(arguments: list[str]) -> list[Path]:
    paths: list[Path] = []
    for argument in arguments:
        path = Path(argument)
        if not path.exists():
            raise PlayError(f"{path}: no such file or directory")
        if path.is_dir() and not (path / "metadata.yaml").exists() and not any(path.glob("*.mcap")):
            paths.extend(
                sorted(child for child in path.iterdir() if child.is_dir() or child.suffix == ".mcap")
            )
        else:
            paths.append(path)
    return paths


_MESSAGE_TYPE = re.compile(r"[a-z][a-z0-9_]*/msg/[A-Z][A-Za-z0-9]*")


def message_class(msgtype: str) -> Any:
    """The rclpy class of ``package/msg/Name``.

    The name comes from the bag, a file a user may have received: only a ROS interface package
    (a top-level package with a ``msg`` subpackage, found without importing anything) is imported,
    so a bag cannot make ``ebn play`` import any other installed module.
    """
    if not _MESSAGE_TYPE.fullmatch(msgtype):
        raise PlayError(f"message type {msgtype!r} is not a ROS message type (package/msg/Name)")
    package, _, name = msgtype.partition("/msg/")
    spec = importlib.util.find_spec(package)
    locations = (spec.submodule_search_locations or []) if spec is not None else []
    if not any((Path(location) / "msg" / "__init__.py").is_file() for location in locations):
        raise PlayError(f"message type {msgtype} is not installed")
    try:
        return getattr(importlib.import_module(f"{package}.msg"), name)
    except (ImportError, AttributeError):
        raise PlayError(f"message type {msgtype} is not installed") from None


def _messages(path: Path) -> Iterator[tuple[str, str, int, bytes]]:
    from rosbags.rosbag2 import Reader

    try:
        with Reader(path) as reader:
            for connection, timestamp, raw in reader.messages():
                yield connection.topic, connection.msgtype, timestamp, bytes(raw)
    except PlayError:
        raise
    except Exception as error:
        raise PlayError(f"{path}: unreadable bag ({' '.join(str(error).split())})") from None


def _topics(path: Path) -> dict[str, str]:
    from rosbags.rosbag2 import Reader

    try:
        with Reader(path) as reader:
            return {connection.topic: connection.msgtype for connection in reader.connections}
    except Exception as error:
        raise PlayError(f"{path}: unreadable bag ({' '.join(str(error).split())})") from None


class _Player:
    """The playing node: one publisher per recorded topic, and in lockstep the answers it waits for."""

    def __init__(self, args: argparse.Namespace) -> None:
        import rclpy
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.signals import SignalHandlerOptions

        from ebn_ros.qos import PROBE_DEPTH, reliable

        self.args = args
        self.lockstep = args.rate == 0
        self.skipped = set(args.skip_topic) | ({CMD_VEL_TOPIC} if self.lockstep else set())
        self.qos = reliable(PROBE_DEPTH)
        # No rclpy signal handlers: they would shut the context down under a publish; Ctrl-C and
        # SIGTERM reach run() as KeyboardInterrupt instead, and close() runs with a valid context.
        rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
        self.node = rclpy.create_node("ebn_play")
        self._executor = SingleThreadedExecutor()
        self._executor.add_node(self.node)
        self.publishers: dict[str, Any] = {}
        self.clock = self._clock_publisher() if args.clock else None
        self.answered: set[int] = set()
        self.answer_event = threading.Event()
        if self.lockstep:
            self._listen_for_answers()
        self.played = 0
        self.unanswered = 0
        self._waited = False
        self._spinning = True
        self._spinner = threading.Thread(target=self._spin, daemon=True)
        self._spinner.start()

    def _clock_publisher(self) -> Any:
        from rosgraph_msgs.msg import Clock

        return self.node.create_publisher(Clock, CLOCK_TOPIC, self.qos)

    def _listen_for_answers(self) -> None:
        from geometry_msgs.msg import TwistStamped

        def on_answer(message: TwistStamped) -> None:
            self.answered.add(stamp_from_sec_nanosec(message.header.stamp.sec, message.header.stamp.nanosec))
            self.answer_event.set()

        self.node.create_subscription(TwistStamped, CMD_VEL_TOPIC, on_answer, self.qos)

    def _spin(self) -> None:
        import rclpy

        while self._spinning and rclpy.ok():
            try:
                self._executor.spin_once(timeout_sec=0.02)
            except Exception:  # shut down while spinning
                return

    def publisher(self, topic: str, msgtype: str) -> Any:
        """The publisher of ``topic`` (created on first use)."""
        if topic not in self.publishers:
            self.publishers[topic] = self.node.create_publisher(message_class(msgtype), topic, self.qos)
        return self.publishers[topic]

    def wait_for_subscribers(self, path: Path) -> None:
        """Once, before the first message: create every publisher of the bag and give discovery up
        to ``--wait`` seconds to find a subscriber of any (and, in lockstep, a /cmd_vel publisher)."""
        if self._waited:
            return
        self._waited = True
        for name, msgtype in _topics(path).items():
            if name not in self.skipped:
                self.publisher(name, msgtype)
        deadline = time.monotonic() + self.args.wait
        while time.monotonic() < deadline and not (
            any(p.get_subscription_count() for p in self.publishers.values())
            and (not self.lockstep or self.node.count_publishers(CMD_VEL_TOPIC) > 0)
        ):
            time.sleep(0.02)
        time.sleep(0.2)

    def publish_clock(self, timestamp: int) -> None:
        """/clock at a recorded time (with --clock)."""
        if self.clock is None:
            return
        from builtin_interfaces.msg import Time
        from rosgraph_msgs.msg import Clock

        sec, nanosec = divmod(timestamp, 1_000_000_000)
        self.clock.publish(Clock(clock=Time(sec=sec, nanosec=nanosec)))

    def wait_for_answer(self, stamp: int) -> None:
        """Lockstep: wait up to ``--step-timeout`` for the /cmd_vel answering ``stamp``."""
        deadline = time.monotonic() + self.args.step_timeout
        while stamp not in self.answered and time.monotonic() < deadline:
            self.answer_event.wait(0.01)
            self.answer_event.clear()
        if stamp not in self.answered:
            self.unanswered += 1

    def play_bag(self, path: Path) -> None:
        """Every message of one bag, at the recorded pace or (lockstep) one answered step at a time."""
        start_wall: float | None = None
        start_stamp = 0
        steps: PerceptPairing[None] = PerceptPairing()
        self.answered.clear()  # every bag's time line starts again
        for topic, msgtype, timestamp, raw in _messages(path):
            if topic in self.skipped:
                continue
            publisher = self.publisher(topic, msgtype)
            self.wait_for_subscribers(path)
            if start_wall is None:
                start_wall, start_stamp = time.monotonic(), timestamp
            if not self.lockstep:
                delay = start_wall + (timestamp - start_stamp) / 1e9 / self.args.rate - time.monotonic()
                if delay > 0:
                    time.sleep(delay)
            self.publish_clock(timestamp)
            publisher.publish(raw)
            self.played += 1
            # The executor answers a step once both of its percept messages are in.
            if self.lockstep and topic in PERCEPT_TOPICS:
                stamp = cdr_header_stamp(raw)
                if steps.add(topic, stamp, None) is not None:
                    self.wait_for_answer(stamp)

    def close(self) -> None:
        """Let the last messages leave, stop spinning, shut down."""
        import rclpy

        time.sleep(0.2)  # the last messages leave before the participant goes
        self._spinning = False
        self._spinner.join(timeout=1)
        self.node.destroy_node()
        rclpy.try_shutdown()


def _interrupt(signum: int, frame: FrameType | None) -> None:
    del signum, frame
    raise KeyboardInterrupt


def run(args: argparse.Namespace) -> int:
    """Play the bags; exit status 0, 1 when a bag could not be read, 130 when interrupted."""
    from rclpy.executors import ExternalShutdownException

    if args.rate < 0:
        print("ebn play: --rate must be >= 0", file=sys.stderr)
        return 2
    try:
        paths = _bag_paths(args.bags)
    except PlayError as error:
        print(f"ebn play: {error}", file=sys.stderr)
        return 1
    previous = signal.signal(signal.SIGTERM, _interrupt)
    player = _Player(args)
    status = 0
    try:
        for path in paths:
            player.play_bag(path)
            if not args.quiet:
                print(f"played {path}", file=sys.stderr)
    except PlayError as error:
        print(f"ebn play: {error}", file=sys.stderr)
        status = 1
    except (KeyboardInterrupt, ExternalShutdownException):
        status = 130
    finally:
        player.close()
        signal.signal(signal.SIGTERM, previous)
    if not args.quiet:
        extra = f", {player.unanswered} step(s) without an answer" if player.lockstep else ""
        print(f"ebn play: {player.played} messages from {len(paths)} bag(s){extra}", file=sys.stderr)
    return status
