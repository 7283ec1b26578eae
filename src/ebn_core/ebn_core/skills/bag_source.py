"""A bag's messages through a skill: percept steps, and the checks of ``ebn skill check --bag``.

The bag is read with rosbags (the same typestore as :mod:`ebn_core.io.bags`); only the skill's
source topics are deserialized. :func:`bag_steps` gives the percept vectors of every step as the
skill forms them, so a bag recorded once can be read again with other percepts. :func:`check_bag`
compares a bag with a skill (topics present, types, frames, rates, missing percepts) and summarises
what each percept reads.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Iterator, Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from ebn_core.io.bags import BagError, BagMessages, demonstration_from_messages, read_bag, typestore
from ebn_core.skills.extractors import frame_of, stamp_of
from ebn_core.skills.model import EXACT, Skill, SkillError
from ebn_core.skills.steps import PerceptReader, exact_steps, latest_steps
from ebn_core.worlds.demonstration import Demonstration

JOY_TYPE = "sensor_msgs/msg/Joy"


def _read(path: Path) -> BagMessages:
    try:
        return read_bag(path)
    except BagError as error:
        raise SkillError(str(error)) from None


def bag_topics(path: str | Path) -> dict[str, str]:
    """Topic -> message type of every connection of a bag."""
    return dict(_read(Path(path)).topics)


def messages_of(bag: BagMessages, topics: Mapping[str, str]) -> Iterator[tuple[str, int, Any]]:
    """(topic, log time ns, deserialized message) of the given topics of a read bag, in time order.

    Raises:
        SkillError: A topic's type differs from the one given, or a message does not decode.
    """
    store = typestore()
    for topic, message_type in topics.items():
        if topic in bag.topics and bag.topics[topic] != message_type:
            raise SkillError(
                f"{bag.path}: topic {topic} has type {bag.topics[topic]}, the skill reads {message_type}"
            )
    for topic, log_time, data in bag.messages:
        if topic in topics:
            try:
                message = store.deserialize_cdr(data, topics[topic])
            except Exception as error:  # rosbags' decoder: the bag's bytes, not the program
                raise SkillError(f"{bag.path}: a {topic} message does not decode ({error})") from None
            yield topic, log_time, message


def bag_messages(path: str | Path, topics: Mapping[str, str]) -> Iterator[tuple[str, int, Any]]:
    """(topic, log time ns, deserialized message) of the given topics of a bag, in log-time order."""
    return messages_of(_read(Path(path)), topics)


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
    return steps_of(skill, _read(Path(path)))


def steps_of(skill: Skill, bag: BagMessages) -> tuple[list[int], npt.NDArray[np.float64]]:
    """:func:`bag_steps` of a bag already read."""
    for topic in skill.topics:
        if topic not in bag.topics:
            raise SkillError(f"{bag.path}: no topic {topic} (the skill {skill.name} reads it)")
    reader = PerceptReader(skill)
    messages = messages_of(bag, skill.topics)
    if skill.step.match == EXACT:
        steps = exact_steps(reader, ((topic, message) for topic, _, message in messages))
    else:
        steps = latest_steps(reader, messages)
    matrix = np.array([vector for _, vector in steps], dtype=np.float64).reshape(
        len(steps), len(reader.names)
    )
    return [stamp for stamp, _ in steps], matrix


def skill_demonstration_reader(skill: Skill) -> Callable[[Path], Demonstration]:
    """A bag reader for :func:`ebn_core.io.bag_folders.load_demonstrations` that takes the percepts
    from the recorded messages through ``skill``'s extractors (the file is read once).

    The bag must hold a demonstration (episode, commands, poses); its percepts are replaced by
    the skill's, row by row. A bag whose skill sources give another number of steps, or a percept
    missing in a step (no absent value), raises :class:`BagError` naming the file.
    """

    def read(path: Path) -> Demonstration:
        bag = read_bag(path)
        demonstration = demonstration_from_messages(bag)
        try:
            _, percepts = steps_of(skill, bag)
        except SkillError as error:
            raise BagError(str(error)) from None
        if percepts.shape[0] != demonstration.percepts.shape[0]:
            raise BagError(
                f"{path}: the skill {skill.name} reads {percepts.shape[0]} steps, the demonstration has "
                f"{demonstration.percepts.shape[0]}"
            )
        lacking = [name for k, name in enumerate(skill.percept_names) if np.isnan(percepts[:, k]).any()]
        if lacking:
            raise BagError(f"{path}: percept {lacking[0]} is missing in some steps (and has no absent value)")
        return replace(demonstration, percepts=percepts, percept_names=skill.percept_names)

    return read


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
