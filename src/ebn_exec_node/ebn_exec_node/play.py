"""``ebn play BAG...``: publish recorded bags' topics, a stand-in for ``ros2 bag play``.

The messages go out as the raw CDR bytes the bag holds (nothing is decoded), on their recorded
topics and types, bag after bag. ``--rate R`` plays at R times the recorded speed (1: as
recorded). ``--rate 0`` plays as fast as the executor keeps up: each step's percepts are
published and the next step waits for the /cmd_vel that answers them (or ``--step-timeout``);
the recorded /cmd_vel is not published then, so the answers are the executor's own. This drives
an executor from a recording, e.g. ``ebn play bags/sample --rate 0`` beside
``ros2 run ebn_exec_node executor``.
"""

from __future__ import annotations

import argparse
import importlib
import importlib.util
import re
import sys
import threading
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from ebn_core.io.wire import (
    BALL_TOPIC,
    CLOCK_TOPIC,
    CMD_VEL_TOPIC,
    OBSTACLES_TOPIC,
    cdr_header_stamp,
    stamp_from_sec_nanosec,
)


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


def _message_class(msgtype: str) -> Any:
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


def run(args: argparse.Namespace) -> int:
    """Play the bags; exit status 0, 1 when a bag could not be read."""
    import rclpy
    from builtin_interfaces.msg import Time
    from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from rosgraph_msgs.msg import Clock

    if args.rate < 0:
        print("ebn play: --rate must be >= 0", file=sys.stderr)
        return 2
    try:
        paths = _bag_paths(args.bags)
    except PlayError as error:
        print(f"ebn play: {error}", file=sys.stderr)
        return 1
    lockstep = args.rate == 0
    skipped = set(args.skip_topic) | ({CMD_VEL_TOPIC} if lockstep else set())
    rclpy.init()
    node = rclpy.create_node("ebn_play")
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    qos = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
    publishers: dict[str, Any] = {}
    clock = node.create_publisher(Clock, CLOCK_TOPIC, qos) if args.clock else None
    answered: set[int] = set()
    answer_event = threading.Event()
    if lockstep:
        from geometry_msgs.msg import TwistStamped

        def on_answer(message: TwistStamped) -> None:
            answered.add(stamp_from_sec_nanosec(message.header.stamp.sec, message.header.stamp.nanosec))
            answer_event.set()

        node.create_subscription(TwistStamped, CMD_VEL_TOPIC, on_answer, qos)
    spinning = True

    def spin() -> None:
        while spinning and rclpy.ok():
            try:
                executor.spin_once(timeout_sec=0.02)
            except Exception:  # shut down while spinning
                return

    spinner = threading.Thread(target=spin, daemon=True)
    spinner.start()
    status = 0
    waited = False
    played = 0
    unanswered = 0
    try:
        for path in paths:
            start_wall: float | None = None
            step_parts: dict[int, set[str]] = {}
            answered.clear()  # every bag's time line starts again
            start_stamp = 0
            for topic, msgtype, timestamp, raw in _messages(path):
                if topic in skipped:
                    continue
                publisher = publishers.get(topic)
                if publisher is None:
                    publisher = publishers[topic] = node.create_publisher(_message_class(msgtype), topic, qos)
                if not waited:
                    # Give discovery a moment: a subscriber of any played topic is enough.
                    waited = True
                    deadline = time.monotonic() + args.wait
                    for name, msgtype_of in _topics(path).items():
                        if name not in skipped and name not in publishers:
                            publishers[name] = node.create_publisher(_message_class(msgtype_of), name, qos)
                    while time.monotonic() < deadline and not (
                        any(p.get_subscription_count() for p in publishers.values())
                        and (not lockstep or node.count_publishers(CMD_VEL_TOPIC) > 0)
                    ):
                        time.sleep(0.02)
                    time.sleep(0.2)
                if start_wall is None:
                    start_wall, start_stamp = time.monotonic(), timestamp
                if not lockstep:
                    delay = start_wall + (timestamp - start_stamp) / 1e9 / args.rate - time.monotonic()
                    if delay > 0:
                        time.sleep(delay)
                if clock is not None:
                    sec, nanosec = divmod(timestamp, 1_000_000_000)
                    clock.publish(Clock(clock=Time(sec=sec, nanosec=nanosec)))
                publisher.publish(raw)
                played += 1
                if lockstep and topic in (BALL_TOPIC, OBSTACLES_TOPIC):
                    # The executor answers a step once both of its percept messages are in.
                    stamp = cdr_header_stamp(raw)
                    parts = step_parts.setdefault(stamp, set())
                    parts.add(topic)
                    if len(parts) < 2:
                        continue
                    del step_parts[stamp]
                    deadline = time.monotonic() + args.step_timeout
                    while stamp not in answered and time.monotonic() < deadline:
                        answer_event.wait(0.01)
                        answer_event.clear()
                    if stamp not in answered:
                        unanswered += 1
            if not args.quiet:
                print(f"played {path}", file=sys.stderr)
    except PlayError as error:
        print(f"ebn play: {error}", file=sys.stderr)
        status = 1
    except (KeyboardInterrupt, ExternalShutdownException):
        status = 130
    finally:
        time.sleep(0.2)  # let the last messages leave before the participant goes
        spinning = False
        spinner.join(timeout=1)
        node.destroy_node()
        rclpy.try_shutdown()
    if not args.quiet:
        extra = f", {unanswered} step(s) without an answer" if lockstep else ""
        print(f"ebn play: {played} messages from {len(paths)} bag(s){extra}", file=sys.stderr)
    return status
