"""A bag's messages through a skill: percept steps, and the checks of ``ebn skill check --bag``.

The bag is read by the project's one bag reader (:func:`ebn_core.io.bags.read_bag`: MCAP records
walked once, every bad-bag check of a demonstration) and only the skill's source topics are decoded,
straight from their CDR bytes into message objects (:data:`ebn_core.io.cdr.MESSAGE_DECODERS`, checked
against rosbags' deserializer). :func:`bag_steps` gives the percept vectors of every step as the
skill forms them, so a bag recorded once can be read again with other percepts;
:func:`read_demonstration_bag` is the one reader of a demonstration (any skill's, the paper's world
through its shipped ``go_to_ball.yaml`` by default). :func:`check_bag`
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

from ebn_core.io import cdr
from ebn_core.io.bags import (
    METADATA_PREFIX,
    BagError,
    BagMessages,
    episode_messages,
    read_bag,
    typestore,
)
from ebn_core.io.wire import (
    BALL_TRUTH_TOPIC,
    CMD_VEL_TOPIC,
    EPISODE_TOPIC,
    ODOM_TOPIC,
    REALTIME_RATE_KEY,
    TopicsError,
    episode_first_stamp,
    episode_rate,
    episode_step_period,
    outcome_from_values,
    resources_from_values,
    situation_from_values,
)
from ebn_core.skills.action_twists import actions_of_twist
from ebn_core.skills.extractors import frame_of, stamp_of
from ebn_core.skills.model import EXACT, Skill, SkillError
from ebn_core.skills.paper import paper_skill
from ebn_core.skills.steps import (
    PerceptReader,
    exact_rows,
    exact_steps,
    filter_demonstration,
    latest_steps,
    messages_by_stamp,
)
from ebn_core.worlds.actions import Command
from ebn_core.worlds.demonstration import Demonstration
from ebn_core.worlds.geometry import pose_from_odometry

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
    decoders = {}
    for topic, message_type in topics.items():
        if topic in bag.topics and bag.topics[topic] != message_type:
            raise SkillError(
                f"{bag.path}: topic {topic} has type {bag.topics[topic]}, the skill reads {message_type}"
            )
        decoder = cdr.MESSAGE_DECODERS.get(message_type)
        if decoder is None:
            raise SkillError(f"{bag.path}: topic {topic}: no reader for messages of type {message_type}")
        decoders[topic] = decoder
    for topic, log_time, data in bag.messages:
        decode = decoders.get(topic)
        if decode is not None:
            try:
                message = decode(data)
            except cdr.CdrError as error:
                raise SkillError(f"{bag.path}: a {topic} message does not decode ({error})") from None
            yield topic, log_time, message


def decoded_messages(path: str | Path, topics: Mapping[str, str]) -> Iterator[tuple[str, int, Any]]:
    """(topic, log time ns, decoded message) of the given topics of a bag, in log-time order (the raw
    CDR bytes per topic: :func:`ebn_core.io.bags.bag_messages`)."""
    return messages_of(_read(Path(path)), topics)


def write_bag(path: str | Path, messages: Iterable[tuple[str, str, int, Any]]) -> Path:
    """Write (topic, message type, log time ns, message) as a new rosbag2 bag (MCAP); its path.

    For recordings of any skill's topics (``ros2 bag play`` and the readers here take them). A
    message is a rosbags message or any object with the type's field names (what
    :func:`decoded_messages` reads, so a bag read here can be written again).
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
            message = _rosbags_message(store, message_type, message)
            writer.write(connections[key], time_ns, store.serialize_cdr(message, message_type))
    return path


_NAME_NODE, _ARRAY_NODE, _SEQUENCE_NODE = 2, 3, 4  # rosbags' field node kinds (1: a base type)
_NUMPY_TYPES = {
    "bool": np.bool_,
    "byte": np.uint8,
    "char": np.uint8,
    "octet": np.uint8,
    "int8": np.int8,
    "uint8": np.uint8,
    "int16": np.int16,
    "uint16": np.uint16,
    "int32": np.int32,
    "uint32": np.uint32,
    "int64": np.int64,
    "uint64": np.uint64,
    "float32": np.float32,
    "float64": np.float64,
}


def _rosbags_message(store: Any, message_type: str, message: Any) -> Any:
    """``message`` as rosbags' message of its type (field by field; a rosbags message as it is)."""
    kind = store.types[message_type]
    if isinstance(message, kind):
        return message
    values: dict[str, Any] = {}
    for name, (node, detail) in store.fielddefs[message_type][1]:
        value = getattr(message, name)
        if node == _NAME_NODE:
            value = _rosbags_message(store, detail, value)
        elif node in (_ARRAY_NODE, _SEQUENCE_NODE):
            (element_node, element), _size = detail
            if element_node == _NAME_NODE:
                value = [_rosbags_message(store, element, item) for item in value]
            elif element[0] in _NUMPY_TYPES:
                value = np.asarray(value, dtype=_NUMPY_TYPES[element[0]])
            else:
                value = list(value)
        values[name] = value
    return kind(**values)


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
    steps: list[tuple[int, Any]]
    if skill.step.match == EXACT:
        steps = exact_rows(reader, ((topic, message) for topic, _, message in messages))
    else:
        steps = latest_steps(reader, messages)
    matrix = np.array([row for _, row in steps], dtype=np.float64).reshape(len(steps), len(reader.names))
    return [stamp for stamp, _ in steps], matrix


def read_demonstration_bag(path: str | Path, skill: Skill | None = None) -> Demonstration:
    """Read one demonstration from a bag directory or a bare ``.mcap`` file through ``skill``.

    The one reader of a demonstration bag: :func:`skill_demonstration` of :func:`read_bag`.
    ``skill``: the skill file whose percepts to read (default: the paper's world,
    :func:`ebn_core.skills.paper.paper_skill`, whose percepts are the protocol's bit for bit).

    Raises:
        BagError: The bag is unreadable, truncated, incomplete, lacks a topic or has a wrong type;
            the message is one line that names the file.
    """
    return skill_demonstration(paper_skill() if skill is None else skill, read_bag(path))


def demonstration_reader(skill: Skill | None = None) -> Callable[[Path], Demonstration]:
    """:func:`read_demonstration_bag` with ``skill`` (default the paper's) for
    :func:`ebn_core.io.bag_folders.load_demonstrations` (each file read once)."""
    chosen = paper_skill() if skill is None else skill

    def read(path: Path) -> Demonstration:
        return skill_demonstration(chosen, read_bag(path))

    return read


def skill_demonstration(skill: Skill, bag: BagMessages) -> Demonstration:
    """The demonstration of a bag read with ``skill``: the simulator's bags, the teach node's for
    any skill, a robot's recording.

    The bag holds the skill's topics, /sim/episode (its start and end: the situation and the
    outcome), /cmd_vel (TwistStamped; a step without a command: the robot stood) and /odom,
    optionally (without it: NaN poses). Steps are formed as the skill says (a robot's recording
    at its own ticks); each step's command is its /cmd_vel decoded into the skill's actions
    (:func:`ebn_core.skills.action_twists.actions_of_twist`; one action a step when the demonstration
    had one resource; a Twist with a NaN field is no command): under exact matching the one stamped
    with the step, under latest matching the last one received before the next tick (none within a
    period: idle). Poses come from /odom at the steps; the striker world's rolling ball from
    /sim/ball_truth. The skill's temporal filters run along the record, from its commands.

    Raises:
        BagError: One line naming the bag: no episode end, a missing topic or percept, a step
            without one of its messages (truncated), a step count other than the episode's.
    """
    path = bag.path
    if EPISODE_TOPIC not in bag.topics:
        raise BagError(f"{path}: no topic {EPISODE_TOPIC} (the episode's start, end and outcome)")
    if CMD_VEL_TOPIC not in bag.topics:  # a recording without the teacher's commands teaches nothing
        raise BagError(f"{path}: missing topic {CMD_VEL_TOPIC} (the teacher's commands)")
    record = episode_messages(bag)
    grid = _grid_of(record.start, record.end)
    exact = grid is None and skill.step.match == EXACT
    try:
        stamps, percepts = (
            _exact_steps_of(skill, bag)
            if exact
            else (steps_of(skill, bag) if grid is None else ticked_steps_of(skill, bag, *grid))
        )
    except SkillError as error:
        raise BagError(str(error)) from None
    end = record.end
    if end is None:
        raise BagError(f"{path}: incomplete demonstration (no end of episode on {EPISODE_TOPIC})")
    try:
        situation = situation_from_values(record.start or end)
        outcome = outcome_from_values(end) or bag.custom_data.get("outcome")
        seed = int(bag.custom_data.get("seed", "0"))
        custom_resources = bag.custom_data.get("resources")
        resources = int(custom_resources) if custom_resources is not None else resources_from_values(end)
    except (TopicsError, ValueError) as error:
        raise BagError(f"{path}: {error}") from None
    if outcome is None:
        raise BagError(f"{path}: incomplete demonstration (no outcome)")
    if not stamps:
        raise BagError(f"{path}: no step of the skill {skill.name}")
    expected = end.get("steps")
    if expected is not None and expected.isdigit() and int(expected) != len(stamps) - 1:
        raise BagError(f"{path}: truncated: {len(stamps) - 1} steps, the episode ended after {expected}")
    lacking = [name for k, name in enumerate(skill.percept_names) if np.isnan(percepts[:, k]).any()]
    if lacking:
        raise BagError(f"{path}: percept {lacking[0]} is missing in some steps (and has no absent value)")
    # recorded with fewer resources than the skill declares (the paper's robot with its one): one
    # action a step, as the teacher's gamepad mapping (SkillJoy) sent it
    one_action = resources == 1 < len(skill.resources)
    decoded: dict[tuple[float, float, float], Command] = {}  # a handful of distinct Twists
    commands = []
    for twist in _step_twists(skill, stamps, record.twists, exact=grid is not None):
        if twist is None:
            commands.append(Command())
            continue
        command = decoded.get(twist)
        if command is None:
            fields = {"linear.x": twist[0], "linear.y": twist[1], "angular.z": twist[2]}
            command = decoded[twist] = Command.from_actions(
                actions_of_twist(skill, fields, one_action=one_action)
            )
        commands.append(command)
    odometry = [(stamp if grid is None else log_time, pose) for stamp, log_time, pose in record.odometry]
    poses = _poses(stamps, odometry, exact=exact)
    if exact and record.odometry:
        for row, stamp in enumerate(stamps):
            if np.isnan(poses[row, 0]):
                raise BagError(f"{path}: step at stamp {stamp} ns has no {ODOM_TOPIC} message (truncated?)")
    metadata = {
        k[len(METADATA_PREFIX) :]: v for k, v in bag.custom_data.items() if k.startswith(METADATA_PREFIX)
    }
    # The rate a person taught at (a real-time sim's, a robot's ticks), for their reaction in
    # seconds; a demonstration's own metadata says otherwise only if it was given one.
    rate = episode_rate(record.start or {})
    if rate is not None:
        metadata.setdefault(REALTIME_RATE_KEY, f"{rate:g}")
    try:
        demonstration = Demonstration(
            situation=situation,
            skill=bag.custom_data.get("skill") or situation.skill or skill.name,
            seed=seed,
            percepts=percepts,
            commands=tuple(commands),
            poses=poses,
            outcome=outcome,
            resources=resources,
            metadata=metadata,
            percept_names=skill.percept_names,
        )
    except ValueError as error:
        raise BagError(f"{path}: {error}") from None
    if record.ball_truths:
        missing = [stamp for stamp in stamps if stamp not in record.ball_truths]
        if missing:
            raise BagError(f"{path}: step at stamp {missing[0]} ns has no {BALL_TRUTH_TOPIC} message")
        truths = np.array([record.ball_truths[stamp] for stamp in stamps], dtype=np.float64)
        demonstration = replace(demonstration, balls=truths)
    # the skill's temporal filters along the record, from its commands (as the executor runs them)
    return filter_demonstration(skill, demonstration)


def _exact_steps_of(skill: Skill, bag: BagMessages) -> tuple[list[int], npt.NDArray[np.float64]]:
    """:func:`steps_of` under exact matching, where a step is every source's message of one stamp:
    a stamp that lacks one (a truncated recording) is refused, as the executor never answers it.

    Raises:
        SkillError: A source topic is missing or has another type, a frame differs, or a step lacks
            one of its messages.
    """
    for topic in skill.topics:
        if topic not in bag.topics:
            raise SkillError(f"{bag.path}: no topic {topic} (the skill {skill.name} reads it)")
    by_stamp = messages_by_stamp(
        ((topic, message) for topic, _, message in messages_of(bag, skill.topics)), skill.topics
    )
    stamps = sorted(by_stamp)
    sources = len(skill.topics)
    for stamp in stamps:
        if len(by_stamp[stamp]) < sources:
            lost = next(topic for topic in skill.topics if topic not in by_stamp[stamp])
            raise SkillError(f"{bag.path}: step at stamp {stamp} ns has no {lost} message (truncated?)")
    row = PerceptReader(skill).row
    matrix = np.array([row(by_stamp[stamp]) for stamp in stamps], dtype=np.float64)
    return stamps, matrix.reshape(len(stamps), len(skill.percept_names))


def _robot_grid(bag: BagMessages) -> tuple[int, int, int] | None:
    """(first tick, period, steps) of a bag recorded on a robot (its episode start names the tick
    period, :data:`~ebn_core.io.wire.STEP_PERIOD_KEY`), None for any other bag (never raises:
    what is wrong with the episode is said where it is read)."""
    try:
        record = episode_messages(bag)
    except BagError:
        return None
    return _grid_of(record.start, record.end)


def _grid_of(start: Mapping[str, str] | None, end: Mapping[str, str] | None) -> tuple[int, int, int] | None:
    """:func:`_robot_grid` from the episode's start and end key-values."""
    steps = None if end is None else end.get("steps")
    if start is None or steps is None or not steps.isdigit():
        return None
    first, period = episode_first_stamp(start), episode_step_period(start)
    if first is None or period is None:
        return None
    return first, period, int(steps)


def ticked_steps_of(
    skill: Skill, bag: BagMessages, first: int, period: int, steps: int
) -> tuple[list[int], npt.NDArray[np.float64]]:
    """:func:`steps_of` of a robot's bag: step k at tick ``first + k * period`` (k = 0..steps),
    its percepts from each source's latest message received by then (the skill's maximum ages
    apply), as the teach node read them when it answered the step."""
    for topic in skill.topics:
        if topic not in bag.topics:
            raise SkillError(f"{bag.path}: no topic {topic} (the skill {skill.name} reads it)")
    reader = PerceptReader(skill)
    found = latest_steps(
        reader,
        messages_of(bag, skill.topics),
        start_ns=first,
        end_ns=first + steps * period,
        period_ns=period,
    )
    matrix = np.array([row for _, row in found], dtype=np.float64).reshape(len(found), len(reader.names))
    return [tick for tick, _ in found], matrix


def _step_twists(
    skill: Skill,
    stamps: list[int],
    twists: list[tuple[int, int, tuple[float, float, float]]],
    *,
    exact: bool = False,
) -> list[tuple[float, float, float] | None]:
    """The commanded Twist of each step but the last (None: no command, the robot stood); a
    robot's bag (``exact``) stamps each answer with its tick. ``twists``: (header stamp, log time,
    (linear.x, linear.y, angular.z)). A Twist with a NaN field commands nothing."""
    if exact or skill.step.match == EXACT:
        by_stamp: dict[int, tuple[float, float, float]] = {}
        for stamp, _, twist in twists:
            by_stamp.setdefault(stamp, twist)  # lockstep answers a step once; the first counts
        return [_twist_fields(by_stamp.get(stamp)) for stamp in stamps[:-1]]
    assert skill.step.rate_hz is not None
    period = round(1e9 / skill.step.rate_hz)
    ordered = sorted(twists, key=lambda item: item[1])
    found: list[tuple[float, float, float] | None] = []
    position = 0
    latest: tuple[int, tuple[float, float, float]] | None = None
    for tick in stamps[:-1]:
        while position < len(ordered) and ordered[position][1] < tick + period:
            latest = (ordered[position][1], ordered[position][2])
            position += 1
        found.append(_twist_fields(latest[1]) if latest is not None and latest[0] > tick - period else None)
    return found


def _twist_fields(twist: tuple[float, float, float] | None) -> tuple[float, float, float] | None:
    """The Twist as commanded, None for none or one with a NaN field (it commands nothing)."""
    if twist is None or twist[0] != twist[0] or twist[1] != twist[1] or twist[2] != twist[2]:
        return None
    return twist


def _poses(
    stamps: list[int], odometry: list[tuple[int, tuple[float, float, float, float]]], *, exact: bool
) -> npt.NDArray[np.float64]:
    """(x mm, y mm, heading deg) at each step from /odom (its stamp, or the latest), NaN without."""
    poses = np.full((len(stamps), 3), np.nan)
    if not odometry:
        return poses
    by_stamp = dict(odometry)
    ordered = sorted(odometry)
    position = 0
    latest: tuple[float, float, float, float] | None = None
    for row, stamp in enumerate(stamps):
        if exact:
            found = by_stamp.get(stamp)
        else:
            while position < len(ordered) and ordered[position][0] <= stamp:
                latest = ordered[position][1]
                position += 1
            found = latest
        if found is not None:
            pose = pose_from_odometry(*found)
            poses[row] = (pose.x, pose.y, pose.heading)
    return poses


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


def check_bag(skill: Skill, path: str | Path, *, arrival_rates: bool = False) -> CheckReport:
    """Compare a bag with a skill: topics, types, frames, rates, missing percepts, values read
    (at the steps the skill forms, or a robot's recording at its own ticks).

    A topic's rate is that of its messages' stamps (the recording's own clock: a lockstep
    simulator's steps), or with ``arrival_rates`` that of their log times (when they arrived: a
    live check, where a simulator stamping 10 Hz of sim time that runs at half speed delivers 5 Hz).
    """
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
    for topic, time, message in decoded_messages(path, wanted):
        if topic == "/joy":
            joy_sizes.add((len(message.axes), len(message.buttons)))
            continue
        report = by_topic[topic]
        report.messages += 1
        stamp = stamp_of(message)
        times[topic].append(time if stamp is None or arrival_rates else stamp)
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
        from ebn_core.skills.action_twists import joy_shortfall

        for axes, buttons in sorted(joy_sizes):
            shortfall = joy_shortfall(skill.gamepad, axes, buttons)
            if shortfall:
                problems.append(f"{path}: /joy: {shortfall}")
    summaries: list[tuple[str, str, int, float, float, float]] = []
    steps = 0
    if not any("frame" in p for p in problems) and collected:
        reader = PerceptReader(skill)
        grid = _robot_grid(_read(path)) if EPISODE_TOPIC in present else None
        if grid is not None:  # a robot's recording: its own ticks, as the learner reads it
            first, period, count = grid
            ticks = latest_steps(
                reader, collected, start_ns=first, end_ns=first + count * period, period_ns=period
            )
            rows = [v for _, v in ticks]
        elif skill.step.match == EXACT:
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
            refused = reader.refused[k] if k < len(skill.percepts) else 0
            if refused:  # counted per read message: each refused read leaves its step without it
                percept = skill.percepts[k]
                problems.append(
                    f"{path}: percept {name}: {refused} reads outside its plausible range "
                    f"{percept.low:g}..{percept.high:g} {percept.units} (taken as missing)"
                )
            elif missing:
                problems.append(
                    f"{path}: percept {name} is missing in {missing} of {steps} steps (no absent value)"
                )
    return CheckReport(problems, reports, steps, summaries)


def _readers(skill: Skill, topic: str) -> str:
    return ", ".join(p.name for p in skill.percepts if p.topic == topic)
