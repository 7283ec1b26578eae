"""The rclpy message classes a skill's percepts may be read from (the skill file's fixed set of types).

Shared by the nodes that subscribe to what a skill declares: the executor, the teach node and
``ebn skill check --live``.
"""

from __future__ import annotations

import sys
from typing import Any, Final

from geometry_msgs.msg import PointStamped, PoseArray, PoseStamped
from nav_msgs.msg import Odometry
from sensor_msgs.msg import JointState, LaserScan, Range
from std_msgs.msg import Bool, Float32, Float64, Int32, Int64

from ebn_core.skills.model import Skill

SKILL_MESSAGE_TYPES: Final[dict[str, Any]] = {
    "geometry_msgs/msg/PointStamped": PointStamped,
    "geometry_msgs/msg/PoseStamped": PoseStamped,
    "geometry_msgs/msg/PoseArray": PoseArray,
    "sensor_msgs/msg/LaserScan": LaserScan,
    "sensor_msgs/msg/Range": Range,
    "sensor_msgs/msg/JointState": JointState,
    "nav_msgs/msg/Odometry": Odometry,
    "std_msgs/msg/Bool": Bool,
    "std_msgs/msg/Float32": Float32,
    "std_msgs/msg/Float64": Float64,
    "std_msgs/msg/Int32": Int32,
    "std_msgs/msg/Int64": Int64,
}


def topic_type_problems(node: Any, skill: Skill) -> list[str]:
    """One line per skill source whose topic is published with another type than the declared one.

    Asks the ROS graph for each topic's publishers as the node sees them now (a topic nobody
    publishes yet is no problem here: it may come later; ``ebn skill check --live`` reports it).
    Only publishers count: the node's own subscription has the declared type.
    """
    problems = []
    for percept in skill.percepts:
        types = sorted({info.topic_type for info in node.get_publishers_info_by_topic(percept.topic)})
        if types and percept.message_type not in types:
            problems.append(
                f"{skill.source}: percepts.{percept.name}: topic {percept.topic} has type "
                f"{', '.join(types)}, the skill declares {percept.message_type}"
            )
    return problems


def watch_topic_types(node: Any, skill: Skill, label: str, stop: Any) -> None:
    """Check the skill's topics' types on a timer (every 0.5 s for 10 s, then every 2 s).

    On the first topic published with another type than the skill declares, one line on stderr
    starting with ``label`` and ``stop()``: the node ends with status 2, as for any bad input
    (a subscription of the declared type would never receive a message from that publisher).
    """
    checks = 0
    timer: Any = None

    def check() -> None:
        nonlocal checks
        checks += 1
        if checks > 20 and checks % 4:
            return
        problems = topic_type_problems(node, skill)
        if problems:
            timer.cancel()  # said once
            print(f"{label}: {problems[0]}", file=sys.stderr)
            stop()

    timer = node.create_timer(0.5, check)


def unsubscribable(skill: Skill, where: str) -> str | None:
    """Why a node cannot subscribe to the skill's sources (a type without an rclpy class), or None."""
    for percept in skill.percepts:
        if percept.message_type not in SKILL_MESSAGE_TYPES:
            return f"{where}: percepts.{percept.name}: no subscription for {percept.message_type}"
    return None
