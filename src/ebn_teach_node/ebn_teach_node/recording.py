"""What the teach node hears from a simulator: raw subscriptions of the step topics and of what a bag
holds besides, and /sim/episode read into :class:`EpisodeEvent`.

Every subscription is raw (CDR bytes): a bag gets the bytes as they came and the node reads only
the header stamp (:func:`stamp_of_raw`). The step topics (the paper's /ball and /obstacles, or a
skill file's sources) feed both the recorder and the step answers; the others (/odom, /cmd_vel, the
striker world's /goal and ball ground truth) only the recorder. A skill's first message per topic
is checked against its declared frame (:class:`FrameCheck`).
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any, cast

from diagnostic_msgs.msg import DiagnosticStatus
from rclpy.node import Node
from rclpy.serialization import deserialize_message

from ebn_core.io.wire import (
    EPISODE_START,
    EPISODE_TOPIC,
    TopicsError,
    cdr_header_stamp,
    episode_first_stamp,
    situation_from_values,
)
from ebn_core.skills.extractors import frame_of
from ebn_core.skills.model import Skill
from ebn_core.worlds.demonstration import Situation
from ebn_ros.conversions import episode_number, key_values
from ebn_ros.qos import episode_qos
from ebn_ros.skill_types import SKILL_MESSAGE_TYPES
from ebn_teach_node.recorder import DemonstrationRecorder


@dataclass(frozen=True)
class EpisodeEvent:
    """One /sim/episode message: an episode's start (its step 0's stamp) or end (steps, outcome)."""

    episode: int
    situation: Situation
    event: str  # EPISODE_START, EPISODE_END, or another the node ignores
    first_stamp: int | None = None
    steps: int | None = None
    outcome: str = ""


def episode_event(message: DiagnosticStatus) -> EpisodeEvent | str:
    """The event of a /sim/episode message, or why it cannot be read (one line)."""
    values = key_values(message)
    episode = episode_number(message)
    if episode is None:
        return f"{EPISODE_TOPIC} without an episode number ignored"
    try:
        situation = situation_from_values(values)
    except TopicsError as error:
        return f"{EPISODE_TOPIC}: {error}"
    steps = values.get("steps", "")
    return EpisodeEvent(
        episode,
        situation,
        values.get("event", ""),
        first_stamp=episode_first_stamp(values) if values.get("event") == EPISODE_START else None,
        steps=int(steps) if steps.isdigit() else None,
        outcome=values.get("outcome", ""),
    )


def stamp_of_raw(raw: bytes) -> int | None:
    """The header stamp of a raw stamped message (None when it has none)."""
    try:
        return cdr_header_stamp(raw)
    except ValueError:
        return None


class FrameCheck:
    """A skill's first message of each topic against the frame its percepts declare: a wrong frame
    would be recorded and learned as if it were right."""

    def __init__(self, skill: Skill) -> None:
        self.skill = skill
        self._checked: set[str] = set()

    def problem(self, topic: str, raw: bytes) -> str | None:
        """The line naming the skill file's entry when ``raw`` (the topic's first message) has
        another frame than declared, else None (later messages are not read)."""
        if topic in self._checked:
            return None
        self._checked.add(topic)
        frames = [(p.name, p.frame) for p in self.skill.percepts if p.topic == topic and p.frame]
        if not frames:
            return None
        frame = frame_of(deserialize_message(raw, SKILL_MESSAGE_TYPES[self.skill.topics[topic]]))
        wrong = [(name, declared) for name, declared in frames if declared != frame]
        if not wrong:
            return None
        name, declared = wrong[0]
        return f"{topic}: frame {frame!r}, but {self.skill.source}: percepts.{name} declares {declared!r}"


class RecordingTaps:
    """The node's raw subscriptions of a simulator's topics.

    Args:
        node: Subscribes.
        recorder: Gets every message (None: nothing is recorded, the step topics only answered).
        step_topics: Topic -> message class of the topics whose messages make a step.
        recorded: Topic -> message class of what a bag holds besides (subscribed only to record).
        on_step: Called with (topic, raw) of each step topic's message (the node records and
            answers it).
        on_episode: Called with each /sim/episode message read (or why it cannot be) and its raw
            bytes (the node hands them to the recorder in its order of things).
        qos: Of every subscription but /sim/episode's (latched, the sim's).
    """

    def __init__(
        self,
        node: Node,
        recorder: DemonstrationRecorder | None,
        *,
        step_topics: Mapping[str, type],
        recorded: Mapping[str, type],
        on_step: Callable[[str, bytes], None],
        on_episode: Callable[[EpisodeEvent | str, bytes], None],
        qos: Any,
    ) -> None:
        self.recorder = recorder
        self.on_step = on_step
        self.on_episode = on_episode
        node.create_subscription(DiagnosticStatus, EPISODE_TOPIC, self._episode, episode_qos(), raw=True)
        for topic, message_class in step_topics.items():
            node.create_subscription(
                message_class, topic, functools.partial(self._step, topic), qos, raw=True
            )
        if recorder is not None:
            for topic, message_class in recorded.items():
                node.create_subscription(
                    message_class, topic, functools.partial(self._record, topic), qos, raw=True
                )
            node.create_timer(0.1, recorder.poll)

    def _episode(self, raw: object) -> None:
        data = cast(bytes, raw)
        self.on_episode(episode_event(deserialize_message(data, DiagnosticStatus)), data)

    def _step(self, topic: str, raw: object) -> None:
        self.on_step(topic, cast(bytes, raw))

    def _record(self, topic: str, raw: object) -> None:
        assert self.recorder is not None
        self.recorder.message(topic, cast(bytes, raw))
