"""A bag's messages through a skill: percept steps, and the checks of ``ebn skill check --bag``.

The bag is read with rosbags (the same typestore as :mod:`ebn_core.io.bags`); only the skill's
source topics are deserialized. :func:`bag_steps` gives the percept vectors of every step as the
skill forms them, so a bag recorded once can be read again with other percepts. :func:`check_bag`
compares a bag with a skill (topics present, types, frames, rates, missing percepts) and summarises
what each percept reads.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from ebn_core.io.bags import typestore
from ebn_core.skills.extractors import frame_of, stamp_of
from ebn_core.skills.model import EXACT, Skill, SkillError
from ebn_core.skills.steps import PerceptReader, exact_steps, latest_steps

JOY_TYPE = "sensor_msgs/msg/Joy"


def _open(path: Path) -> Any:
    from rosbags.rosbag2 import Reader

    if not path.exists():
        raise SkillError(f"{path}: no such bag")
    if path.is_dir() and not (path / "metadata.yaml").exists():
        raise SkillError(f"{path}: not a rosbag2 bag (no metadata.yaml)")
    return Reader(path)


def bag_topics(path: str | Path) -> dict[str, str]:
    """Topic -> message type of every connection of a bag."""
    path = Path(path)
    try:
        with _open(path) as reader:
            return {c.topic: c.msgtype for c in reader.connections}
    except SkillError:
        raise
    except Exception as error:
        raise SkillError(f"{path}: unreadable bag ({' '.join(str(error).split())})") from None


def bag_messages(path: str | Path, topics: dict[str, str]) -> Iterator[tuple[str, int, Any]]:
    """(topic, log time ns, deserialized message) of the given topics, in log-time order.

    Raises:
        SkillError: The bag is unreadable, or a topic's type differs from the one given.
    """
    path = Path(path)
    store = typestore()
    try:
        with _open(path) as reader:
            present = {c.topic: c.msgtype for c in reader.connections}
            for topic, message_type in topics.items():
                if topic in present and present[topic] != message_type:
                    raise SkillError(
                        f"{path}: topic {topic} has type {present[topic]}, the skill reads {message_type}"
                    )
            wanted = [c for c in reader.connections if c.topic in topics]
            for connection, timestamp, raw in reader.messages(connections=wanted):
                yield connection.topic, timestamp, store.deserialize_cdr(raw, connection.msgtype)
    except SkillError:
        raise
    except Exception as error:
        raise SkillError(
            f"{path}: unreadable bag ({' '.join(str(error).split()) or type(error).__name__})"
        ) from None


def write_bag(path: str | Path, messages: Iterable[tuple[str, str, int, Any]]) -> Path:
    """Write (topic, message type, log time ns, message) as a new rosbag2 bag (MCAP); its path.

    For recordings of any skill's topics (``ros2 bag play`` and the readers here take them).
    """
    from rosbags.rosbag2 import Writer
    from rosbags.rosbag2.enums import StoragePlugin

    path = Path(path)
    if path.exists():
        raise SkillError(f"{path}: exists already, not overwriting")
    store = typestore()
    connections: dict[tuple[str, str], Any] = {}
    with Writer(path, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        for topic, message_type, time_ns, message in messages:
            key = (topic, message_type)
            if key not in connections:
                connections[key] = writer.add_connection(topic, message_type, typestore=store)
            writer.write(connections[key], time_ns, store.serialize_cdr(message, message_type))
    return path


def bag_steps(skill: Skill, path: str | Path) -> tuple[list[int], npt.NDArray[np.float64]]:
    """The stamps (ns) and the percept matrix (one row per step) of a bag read with ``skill``.

    Raises:
        SkillError: A source topic is missing or has another type, or a frame differs.
    """
    present = bag_topics(path)
    for topic in skill.topics:
        if topic not in present:
            raise SkillError(f"{path}: no topic {topic} (the skill {skill.name} reads it)")
    reader = PerceptReader(skill)
    messages = bag_messages(path, skill.topics)
    if skill.step.match == EXACT:
        steps = exact_steps(reader, ((topic, message) for topic, _, message in messages))
    else:
        steps = latest_steps(reader, messages)
    matrix = np.array([vector for _, vector in steps], dtype=np.float64).reshape(
        len(steps), len(reader.names)
    )
    return [stamp for stamp, _ in steps], matrix


@dataclass
class TopicReport:
    """What a bag holds of one source topic."""

    topic: str
    message_type: str
    found_type: str | None = None
    messages: int = 0
    rate_hz: float = 0.0
    frames: set[str] = field(default_factory=set)


@dataclass
class CheckReport:
    """The findings of :func:`check_bag`: problems (one line each) and per-percept summaries."""

    problems: list[str]
    topics: list[TopicReport]
    steps: int
    percepts: list[tuple[str, str, int, float, float, float]]  # name, units, missing, min, mean, max

    @property
    def ok(self) -> bool:
        """True when the bag fits the skill."""
        return not self.problems


def _rate(times: list[int]) -> float:
    if len(times) < 2 or times[-1] == times[0]:
        return 0.0
    return (len(times) - 1) / ((times[-1] - times[0]) / 1e9)


def check_bag(skill: Skill, path: str | Path) -> CheckReport:
    """Compare a bag with a skill: topics, types, frames, rates, missing percepts, values read."""
    path = Path(path)
    present = bag_topics(path)
    problems: list[str] = []
    reports = []
    for topic, message_type in skill.topics.items():
        report = TopicReport(topic, message_type, present.get(topic))
        reports.append(report)
        if report.found_type is None:
            problems.append(f"{path}: no topic {topic} (percepts {_readers(skill, topic)} read it)")
        elif report.found_type != message_type:
            problems.append(
                f"{path}: topic {topic} has type {report.found_type}, the skill declares {message_type}"
            )
    readable = {r.topic: r.message_type for r in reports if r.found_type == r.message_type}
    times: dict[str, list[int]] = {topic: [] for topic in readable}
    by_topic = {r.topic: r for r in reports}
    joy_sizes: set[tuple[int, int]] = set()
    collected: list[tuple[str, int, Any]] = []
    wanted = dict(readable)
    if skill.gamepad is not None and present.get("/joy") == JOY_TYPE:
        wanted["/joy"] = JOY_TYPE
    for topic, time, message in bag_messages(path, wanted):
        if topic == "/joy":
            joy_sizes.add((len(message.axes), len(message.buttons)))
            continue
        report = by_topic[topic]
        report.messages += 1
        stamp = stamp_of(message)
        times[topic].append(time if stamp is None else stamp)
        frame = frame_of(message)
        if frame is not None:
            report.frames.add(frame)
        collected.append((topic, time, message))
    for report in reports:
        report.rate_hz = _rate(sorted(times.get(report.topic, [])))
        for percept in skill.percepts:
            if percept.topic == report.topic and percept.frame is not None:
                wrong = sorted(report.frames - {percept.frame})
                if wrong:  # one line per topic, naming its first percept
                    problems.append(
                        f"{path}: topic {report.topic} has frame {wrong[0]!r}, "
                        f"percepts.{percept.name} declares {percept.frame!r}"
                    )
                    break
        if report.found_type == report.message_type and report.messages == 0:
            problems.append(f"{path}: topic {report.topic} has no messages")
        if skill.step.match != EXACT and skill.step.rate_hz and 0 < report.rate_hz < skill.step.rate_hz / 2:
            problems.append(
                f"{path}: topic {report.topic} comes at {report.rate_hz:.3g} Hz, below half the control "
                f"rate {skill.step.rate_hz:g} Hz"
            )
    if skill.gamepad is not None:
        from ebn_core.skills.commands import joy_shortfall

        for axes, buttons in sorted(joy_sizes):
            shortfall = joy_shortfall(skill.gamepad, axes, buttons)
            if shortfall:
                problems.append(f"{path}: /joy: {shortfall}")
    summaries: list[tuple[str, str, int, float, float, float]] = []
    steps = 0
    if not any("frame" in p for p in problems) and collected:
        reader = PerceptReader(skill)
        if skill.step.match == EXACT:
            rows = [v for _, v in exact_steps(reader, ((t, m) for t, _, m in collected))]
        else:
            rows = [v for _, v in latest_steps(reader, collected)]
        steps = len(rows)
        matrix = np.array(rows, dtype=np.float64).reshape(steps, len(reader.names))
        for k, name in enumerate(reader.names):
            column = matrix[:, k]
            valid = column[~np.isnan(column)]
            missing = int(steps - len(valid))
            low, mean, high = (
                (float(valid.min()), float(valid.mean()), float(valid.max()))
                if len(valid)
                else (math.nan,) * 3
            )
            summaries.append((name, skill.units(name), missing, low, mean, high))
            if missing:
                problems.append(
                    f"{path}: percept {name} is missing in {missing} of {steps} steps (no absent value)"
                )
    return CheckReport(problems, reports, steps, summaries)


def _readers(skill: Skill, topic: str) -> str:
    return ", ".join(p.name for p in skill.percepts if p.topic == topic)
