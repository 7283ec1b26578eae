"""``ebn skill check FILE --live [SECONDS]``: a skill file against the topics a running robot publishes.

Registered with the core's ``ebn skill check`` through the entry-point group ``ebn.skill_checks``
(the core never imports rclpy). For ``SECONDS`` (default 3) it listens to every topic the skill
declares (raw, best effort, so reliable and best-effort publishers both match) and to /joy when
the skill has a gamepad, with the arrival time of each message (the time starts once every
declared topic's publishers are discovered, 5 s at most); what arrived is written to a
temporary bag and checked as ``ebn skill check --bag`` checks a bag
(:func:`ebn_core.skills.bag_source.check_bag`: frames, rates, missing percepts, what each percept
reads), the rates from the arrival times (a simulator's stamps count sim time, which may run slower
than the wall clock the robot's nodes live in). Before that the ROS graph is asked for each
topic's publishers: a topic published with another type than the declared one, and a topic nobody
publishes, are one line each naming the skill file's entry.
"""

from __future__ import annotations

import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from ebn_core.skills.bag_source import JOY_TYPE, CheckReport, check_bag
from ebn_core.skills.model import Skill

DEFAULT_SECONDS = 3.0
DISCOVERY_S = 5.0
_JOY_TOPIC = "/joy"


def check_live(skill: Skill, seconds: float = DEFAULT_SECONDS) -> CheckReport:
    """Listen to the skill's topics for ``seconds`` and check what came (see the module's text)."""
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
    from rclpy.signals import SignalHandlerOptions
    from sensor_msgs.msg import Joy

    from ebn_ros.skill_types import SKILL_MESSAGE_TYPES, topic_type_problems

    topics = dict(skill.topics)
    if skill.gamepad is not None:
        topics[_JOY_TOPIC] = JOY_TYPE
    classes = {**SKILL_MESSAGE_TYPES, JOY_TYPE: Joy}
    received: dict[str, list[tuple[int, bytes]]] = {topic: [] for topic in topics}
    rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
    try:
        node = rclpy.create_node("ebn_skill_check")
        qos = QoSProfile(
            history=HistoryPolicy.KEEP_LAST, depth=1000, reliability=ReliabilityPolicy.BEST_EFFORT
        )
        for topic, message_type in topics.items():
            node.create_subscription(classes[message_type], topic, _keeper(received[topic]), qos, raw=True)
        executor = SingleThreadedExecutor()
        executor.add_node(node)
        # the window opens once every declared topic's publishers are discovered (a few seconds at
        # most), so a slow discovery does not look like a silent sensor
        found_by = time.monotonic() + DISCOVERY_S
        while time.monotonic() < found_by and not all(node.count_publishers(t) for t in skill.topics):
            executor.spin_once(timeout_sec=0.05)
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            executor.spin_once(timeout_sec=0.05)
        unpublished = {topic for topic in skill.topics if node.count_publishers(topic) == 0}
        wrong_type = topic_type_problems(node, skill)
        node.destroy_node()
    finally:
        rclpy.try_shutdown()
    problems = list(wrong_type)
    mistyped = {line.split(" topic ")[1].split(" ")[0] for line in wrong_type}
    named: set[str] = set()
    for percept in skill.percepts:
        if percept.topic in unpublished and percept.topic not in named:
            named.add(percept.topic)  # one line per topic, naming its first percept
            problems.append(
                f"{skill.source}: percepts.{percept.name}: nobody publishes {percept.topic} "
                f"({percept.message_type})"
            )
    with tempfile.TemporaryDirectory(prefix="ebn-skill-check-") as folder:
        path = Path(folder) / "live"
        _write(path, {t: ty for t, ty in topics.items() if t not in mistyped}, received)
        report = check_bag(skill, path, arrival_rates=True)  # the rate the robot's nodes see
    # the bag is gone: name the live topics, not the temporary file, in every line
    report.problems = problems + [
        line.replace(f"{path}: ", f"live ({seconds:g} s): ")
        for line in report.problems
        if not any(f"topic {t} " in line for t in mistyped | unpublished)
    ]
    return report


def _keeper(messages: list[tuple[int, bytes]]) -> Callable[[Any], None]:
    """A raw subscription's callback: each message with its arrival time (ns, wall clock)."""

    def keep(raw: Any) -> None:
        messages.append((time.time_ns(), bytes(raw)))

    return keep


def _write(path: Path, topics: dict[str, str], received: dict[str, list[tuple[int, bytes]]]) -> None:
    """The received raw messages as a rosbag2 bag (a connection per topic, even without messages)."""
    from rosbags.rosbag2 import Writer
    from rosbags.rosbag2.enums import StoragePlugin

    from ebn_core.io.bags import typestore

    store = typestore()
    with Writer(path, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        connections: dict[str, Any] = {
            topic: writer.add_connection(topic, message_type, typestore=store)
            for topic, message_type in topics.items()
        }
        for topic, messages in received.items():
            if topic in connections:
                for time_ns, raw in messages:
                    writer.write(connections[topic], time_ns, raw)
