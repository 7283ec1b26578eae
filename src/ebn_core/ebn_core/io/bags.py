"""Demonstrations as rosbag2 bags: one directory per demonstration (metadata.yaml v9 + zstd MCAP).

A bag holds exactly the topics, types and frames of :mod:`ebn_core.io.wire`, serialized as CDR with
the rosbags typestore of ROS 2 Jazzy, so ``ros2 bag play`` and Foxglove read it and the teach node
records the same layout from raw subscriptions (:class:`DemonstrationBagWriter.add_raw`):

- ``/sim/episode`` at the start (the situation) and at the end (the situation, outcome, steps);
- per step, all with the step's stamp: ``/odom`` (ground truth), ``/ball`` and ``/obstacles``
  (what the robot perceived, base_link), then ``/cmd_vel`` stamped with the percepts it answers;
  the last step (the end state) has percepts and no command;
- ``custom_data``: skill, seed, resources, teacher, outcome and ``metadata.<key>`` entries.

Reading: :func:`read_bag` gives any bag's raw messages (CDR bytes per topic, in time order) and
:func:`episode_messages` what a demonstration bag says besides its percepts (the episode, /odom,
/cmd_vel, the striker's ball truth). The percepts are a skill's to read: the one reader of a
demonstration is :func:`ebn_core.skills.bag_source.read_demonstration_bag`, which takes them from
their topics through the skill file's extractors (the paper's world through its shipped
``go_to_ball.yaml``, bit-identical to :func:`ebn_core.worlds.percepts.percepts_from_positions`).
A bag that is unreadable, truncated or damaged is rejected with a :class:`BagError`.

Reading runs at the speed of the format, not of a general reader: metadata.yaml goes through
libyaml, the MCAP file through :mod:`ebn_core.io.mcap_records` (one read, one walk of its records)
and the five message types through :mod:`ebn_core.io.cdr` (the needed fields straight from the
bytes).
"""

from __future__ import annotations

import hashlib
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from functools import cache
from pathlib import Path
from types import TracebackType
from typing import Any, Final

import numpy as np

from ebn_core.io import cdr
from ebn_core.io.mcap_records import McapContents, McapError, read_mcap
from ebn_core.io.wire import (
    BALL_TOPIC,
    BALL_TRUTH_TOPIC,
    BASE_FRAME,
    CMD_VEL_TOPIC,
    DIAGNOSTIC_OK,
    EPISODE_END,
    EPISODE_HARDWARE_ID,
    EPISODE_START,
    EPISODE_STATUS_NAME,
    EPISODE_TOPIC,
    OBSTACLES_TOPIC,
    ODOM_FRAME,
    ODOM_TOPIC,
    OPTIONAL_RECORDED_TOPICS,
    RECORDED_TOPICS,
    stamp_to_sec_nanosec,
    twist_from_command,
)
from ebn_core.io.yaml_files import parse_yaml
from ebn_core.worlds.actions import Command
from ebn_core.worlds.demonstration import Demonstration
from ebn_core.worlds.percepts import Point

SCRIPTED_TEACHER: Final = "scripted"
# custom_data entry: SHA-256 over the sorted per-message digests (topic, stamp, CDR bytes). rosbags
# writes MCAP chunks without a CRC, so a flipped bit in a chunk can decode to other numbers without
# any error; with this digest the reader notices. Bags without it (other recorders) are not checked.
DIGEST_KEY: Final = "messages_sha256"
METADATA_PREFIX: Final = "metadata."
_CUSTOM_KEYS: Final = ("skill", "seed", "resources", "teacher", "outcome")


class BagError(Exception):
    """A bag that cannot be read or written as a demonstration; the message is one line naming the file."""


@cache
def typestore() -> Any:
    """The rosbags typestore of ROS 2 Jazzy (built once)."""
    from rosbags.typesys import Stores, get_typestore

    return get_typestore(Stores.ROS2_JAZZY)


@cache
def _definition(msgtype: str) -> tuple[str, str]:
    """(message definition, RIHS01 hash) of a type, computed once instead of once per bag."""
    store = typestore()
    return store.generate_msgdef(msgtype, ros_version=2)[0], store.hash_rihs01(msgtype)


def header_message(stamp_ns: int, frame_id: str) -> Any:
    """A std_msgs/Header (rosbags' class) stamped ``stamp_ns`` in ``frame_id``."""
    types = typestore().types
    sec, nanosec = stamp_to_sec_nanosec(stamp_ns)
    return types["std_msgs/msg/Header"](
        stamp=types["builtin_interfaces/msg/Time"](sec=sec, nanosec=nanosec), frame_id=frame_id
    )


def _point(x: float, y: float, z: float = 0.0) -> Any:
    return typestore().types["geometry_msgs/msg/Point"](x=x, y=y, z=z)


def _quaternion(z: float = 0.0, w: float = 1.0) -> Any:
    return typestore().types["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=z, w=w)


def _vector(x: float = 0.0, z: float = 0.0) -> Any:
    return typestore().types["geometry_msgs/msg/Vector3"](x=x, y=0.0, z=z)


def ball_message(stamp_ns: int, ball: Point) -> Any:
    """/ball: the perceived ball centre in base_link (metres)."""
    return typestore().types["geometry_msgs/msg/PointStamped"](
        header=header_message(stamp_ns, BASE_FRAME), point=_point(ball[0], ball[1])
    )


def obstacles_message(stamp_ns: int, obstacles: Sequence[Point]) -> Any:
    """/obstacles: the perceived obstacle centres in base_link (metres)."""
    types = typestore().types
    poses = [
        types["geometry_msgs/msg/Pose"](position=_point(x, y), orientation=_quaternion())
        for x, y in obstacles
    ]
    return types["geometry_msgs/msg/PoseArray"](header=header_message(stamp_ns, BASE_FRAME), poses=poses)


def odometry_message(stamp_ns: int, odometry: tuple[float, float, float, float]) -> Any:
    """/odom: the ground-truth pose (x m, y m, quaternion z, w) in the odom frame."""
    types = typestore().types
    x, y, z, w = odometry
    pose = types["geometry_msgs/msg/PoseWithCovariance"](
        pose=types["geometry_msgs/msg/Pose"](position=_point(x, y), orientation=_quaternion(z, w)),
        covariance=np.zeros(36, dtype=np.float64),
    )
    twist = types["geometry_msgs/msg/TwistWithCovariance"](
        twist=types["geometry_msgs/msg/Twist"](linear=_vector(), angular=_vector()),
        covariance=np.zeros(36, dtype=np.float64),
    )
    return types["nav_msgs/msg/Odometry"](
        header=header_message(stamp_ns, ODOM_FRAME), child_frame_id=BASE_FRAME, pose=pose, twist=twist
    )


def command_message(stamp_ns: int, command: Command) -> Any:
    """/cmd_vel: the command answering the percepts of ``stamp_ns``."""
    types = typestore().types
    linear_x, angular_z = twist_from_command(command)
    twist = types["geometry_msgs/msg/Twist"](linear=_vector(x=linear_x), angular=_vector(z=angular_z))
    return types["geometry_msgs/msg/TwistStamped"](header=header_message(stamp_ns, BASE_FRAME), twist=twist)


def episode_message(values: Iterable[tuple[str, str]]) -> Any:
    """/sim/episode: a DiagnosticStatus with the episode's key-values."""
    types = typestore().types
    pairs = list(values)
    event = dict(pairs).get("event", "")
    return types["diagnostic_msgs/msg/DiagnosticStatus"](
        level=DIAGNOSTIC_OK,
        name=EPISODE_STATUS_NAME,
        message=event,
        hardware_id=EPISODE_HARDWARE_ID,
        values=[types["diagnostic_msgs/msg/KeyValue"](key=k, value=v) for k, v in pairs],
    )


class DemonstrationBagWriter:
    """Writes one demonstration bag (a new rosbag2 directory) from messages or raw CDR bytes.

    Use it as a context manager, or call :meth:`close` in ``finally``: closing writes
    metadata.yaml (with custom_data), so an interrupted recording is still a valid bag, and without
    an end-of-episode message the reader rejects it as incomplete instead of taking half a
    demonstration.

    Args:
        path: The bag directory to create (must not exist).
        skill, seed, resources, teacher: Written into custom_data.
        metadata: Extra custom_data entries (stored as ``metadata.<key>``).
        topics: Topic -> message type of the bag's connections (default: the demonstration's
            topics of :data:`~ebn_core.io.wire.RECORDED_TOPICS`; a skill's recording names its own).
    """

    def __init__(
        self,
        path: str | Path,
        *,
        skill: str,
        seed: int,
        resources: int = 1,
        teacher: str = SCRIPTED_TEACHER,
        metadata: Mapping[str, str] | None = None,
        topics: Mapping[str, str] | None = None,
    ) -> None:
        from rosbags.rosbag2 import Writer
        from rosbags.rosbag2.enums import CompressionFormat, CompressionMode, StoragePlugin

        self.path = Path(path)
        if self.path.exists():
            raise BagError(f"{self.path}: exists already, not overwriting")
        self._writer = Writer(self.path, version=9, storage_plugin=StoragePlugin.MCAP)
        # STORAGE compression = zstd chunks inside the MCAP file, which ros2 bag and Foxglove read
        self._writer.set_compression(CompressionMode.STORAGE, CompressionFormat.ZSTD)
        self._custom: dict[str, str] = {
            "skill": skill,
            "seed": str(int(seed)),
            "resources": str(int(resources)),
            "teacher": teacher,
        }
        for key, value in (metadata or {}).items():
            self._custom[METADATA_PREFIX + key] = str(value)
        try:
            self._writer.open()
        except Exception as error:
            raise BagError(f"{self.path}: cannot create bag ({error})") from None
        self._connections = {
            topic: self._writer.add_connection(
                topic, msgtype, msgdef=_definition(msgtype)[0], rihs01=_definition(msgtype)[1]
            )
            for topic, msgtype in (RECORDED_TOPICS if topics is None else topics).items()
        }
        self._closed = False
        self._digests: list[bytes] = []

    def add_raw(self, topic: str, cdr_bytes: bytes | memoryview, stamp_ns: int) -> None:
        """Write a message already serialized as CDR (as an rclpy ``raw=True`` subscription gives it)."""
        connection = self._connections.get(topic)
        if connection is None:
            msgtype = OPTIONAL_RECORDED_TOPICS.get(topic)
            if msgtype is None:
                raise BagError(f"{self.path}: topic {topic} is not part of a demonstration bag")
            connection = self._connections[topic] = self._writer.add_connection(
                topic, msgtype, msgdef=_definition(msgtype)[0], rihs01=_definition(msgtype)[1]
            )
        data = bytes(cdr_bytes)
        self._writer.write(connection, int(stamp_ns), data)
        self._digests.append(_message_digest(topic, int(stamp_ns), data))

    def add_message(self, topic: str, message: Any, stamp_ns: int) -> None:
        """Serialize a rosbags message of the topic's type and write it."""
        self.add_raw(topic, typestore().serialize_cdr(message, RECORDED_TOPICS[topic]), stamp_ns)

    def add_step(
        self,
        stamp_ns: int,
        *,
        odometry: tuple[float, float, float, float],
        ball: Point,
        obstacles: Sequence[Point],
    ) -> None:
        """The percepts and ground truth of one step (all with the step's stamp)."""
        self.add_message(ODOM_TOPIC, odometry_message(stamp_ns, odometry), stamp_ns)
        self.add_message(BALL_TOPIC, ball_message(stamp_ns, ball), stamp_ns)
        self.add_message(OBSTACLES_TOPIC, obstacles_message(stamp_ns, obstacles), stamp_ns)

    def add_command(self, stamp_ns: int, command: Command) -> None:
        """The command answering the percepts stamped ``stamp_ns``."""
        self.add_message(CMD_VEL_TOPIC, command_message(stamp_ns, command), stamp_ns)

    def add_episode(self, stamp_ns: int, values: Iterable[tuple[str, str]]) -> None:
        """A /sim/episode message (start or end key-values)."""
        pairs = list(values)
        outcome = dict(pairs).get("outcome")
        if outcome is not None:
            self.set_outcome(outcome)
        self.add_message(EPISODE_TOPIC, episode_message(pairs), stamp_ns)

    def set_outcome(self, outcome: str) -> None:
        """Record the outcome in custom_data (done by :meth:`add_episode` for end messages)."""
        self._custom["outcome"] = outcome

    def set_custom_data(self, key: str, value: str) -> None:
        """Set one custom_data entry."""
        self._custom[key] = value

    def close(self) -> None:
        """Write custom_data and metadata.yaml; safe to call twice."""
        if self._closed:
            return
        self._closed = True
        self._custom[DIGEST_KEY] = _messages_digest(self._digests)
        for key, value in self._custom.items():
            self._writer.set_custom_data(key, value)
        self._writer.close()

    def __enter__(self) -> DemonstrationBagWriter:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        traceback: TracebackType | None,
    ) -> None:
        self.close()


def _message_digest(topic: str, stamp_ns: int, data: bytes) -> bytes:
    return hashlib.sha256(b"%s\0%d\0%s" % (topic.encode(), stamp_ns, data)).digest()


def _messages_digest(digests: list[bytes]) -> str:
    # sorted: the reader gets messages of one stamp in storage order, not necessarily write order
    return hashlib.sha256(b"".join(sorted(digests))).hexdigest()


def fresh_bag_path(directory: str | Path, name: str) -> Path:
    """``directory/name``, or ``name-1``, ``name-2``, ... when taken (never an existing path)."""
    directory = Path(directory)
    candidate = directory / name
    suffix = 0
    while candidate.exists():
        suffix += 1
        candidate = directory / f"{name}-{suffix}"
    return candidate


def demonstration_bag_name(demonstration: Demonstration) -> str:
    """The default bag name of a demonstration, e.g. ``exp1-train-s1000-0042-t123456``."""
    return f"{demonstration.situation.name}-t{demonstration.seed}"


def write_demonstration_bag(
    demonstration: Demonstration,
    directory: str | Path,
    *,
    teacher: str = SCRIPTED_TEACHER,
    name: str | None = None,
) -> Path:
    """Write one demonstration as a new bag directory under ``directory``; returns its path.

    The demonstration's world (the one that names its situation's experiment) runs it again and
    each step is written as the sim publishes it: :func:`ebn_core.io.world_bags.write_world_bag`.
    The name is :func:`demonstration_bag_name` (or ``name``), with a numeric suffix when taken:
    an existing bag is never overwritten.

    Raises:
        BagError: The demonstration cannot be reproduced by the world, or the bag cannot be made.
    """
    from ebn_core.io.world_bags import write_world_bag  # it builds on this module's writer
    from ebn_core.worlds.registry import world_of

    world = world_of(demonstration.situation.experiment)
    return write_world_bag(world, demonstration, directory, teacher=teacher, name=name)


def write_failure(path: Path, error: Exception) -> BagError:
    """A failed write (a full disk shows up as OSError from rosbags) as one line naming the bag."""
    reason = error.strerror if isinstance(error, OSError) and error.strerror else str(error)
    return BagError(f"{path}: cannot write the bag ({' '.join(reason.split()) or type(error).__name__})")


@dataclass(frozen=True)
class BagMessages:
    """Every message of one bag as recorded: raw CDR bytes, in time order.

    Attributes:
        path: The bag directory or bare ``.mcap`` file.
        custom_data: The bag's custom_data (metadata.yaml, or the rosbag2 record of a bare .mcap).
        topics: Topic -> ROS message type (e.g. ``geometry_msgs/msg/PointStamped``).
        messages: (topic, log time ns, CDR bytes), in log-time order (stable: messages of one
            time keep their order in the file), as ``ros2 bag play`` and rosbags give them.
    """

    path: Path
    custom_data: dict[str, str]
    topics: dict[str, str]
    messages: list[tuple[str, int, bytes]]

    def by_topic(self, topics: Iterable[str] | None = None) -> dict[str, list[tuple[int, bytes]]]:
        """(log time ns, CDR bytes) per topic, in time order; only ``topics`` when given.

        A topic the bag declares but that has no messages maps to an empty list; deserialize a
        payload with ``typestore().deserialize_cdr(data, bag.topics[topic])``.
        """
        wanted = set(self.topics) if topics is None else set(topics)
        grouped: dict[str, list[tuple[int, bytes]]] = {topic: [] for topic in wanted if topic in self.topics}
        for topic, log_time, data in self.messages:
            if topic in grouped:
                grouped[topic].append((log_time, data))
        return grouped


def read_bag(path: str | Path) -> BagMessages:
    """Every message of a bag directory (rosbag2, metadata.yaml) or of a bare ``.mcap`` file.

    MCAP bags (the ones this project writes, and ``ros2 bag record``'s default) are read by
    :mod:`ebn_core.io.mcap_records` at the speed of the format; other storage (sqlite3, whole-file
    compression) by rosbags. A bag carrying the digest this project writes is checked against it.

    Raises:
        BagError: No bag there, an unreadable, truncated or damaged one; one line naming the file.
    """
    path = Path(path)
    if not path.exists():
        raise BagError(f"{path}: no such file or directory")
    if path.is_dir() and not (path / "metadata.yaml").exists():
        raise BagError(f"{path}: not a rosbag2 bag (no metadata.yaml; an unfinished recording?)")
    try:
        if path.is_dir():
            information = _bag_information(path)
            if _mcap_storage(information):
                bag = _read_mcap_bag(path, information)
            else:
                bag = _read_with_rosbags(path)
        else:
            bag = _read_bare_mcap(path)
    except BagError:
        raise
    except Exception as error:  # McapError, OSError, rosbags' errors: the bag, not the program
        reason = " ".join(str(error).split()) or type(error).__name__
        raise BagError(f"{path}: unreadable bag ({reason})") from None
    expected = bag.custom_data.get(DIGEST_KEY)
    if expected is not None:
        digests = [_message_digest(topic, log_time, data) for topic, log_time, data in bag.messages]
        if _messages_digest(digests) != expected:
            raise BagError(f"{path}: corrupt bag (its messages do not match the digest written with them)")
    return bag


def bag_messages(path: str | Path, topics: Iterable[str] | None = None) -> dict[str, list[tuple[int, bytes]]]:
    """(log time ns, CDR bytes) per topic of one bag: :func:`read_bag` then :meth:`BagMessages.by_topic`."""
    return read_bag(path).by_topic(topics)


class _MetadataError(Exception):
    pass


def _bag_information(path: Path) -> dict[str, Any]:
    """``rosbag2_bagfile_information`` of metadata.yaml (libyaml's safe loader: 10x PyYAML's)."""
    try:
        text = (path / "metadata.yaml").read_bytes().decode()
        document = parse_yaml(text, "metadata.yaml", _MetadataError)
    except UnicodeDecodeError:
        raise BagError(f"{path}: unreadable bag (metadata.yaml is not UTF-8 text)") from None
    except _MetadataError as error:
        raise BagError(f"{path}: unreadable bag ({error})") from None
    information = document.get("rosbag2_bagfile_information") if isinstance(document, dict) else None
    if not isinstance(information, dict):
        raise BagError(f"{path}: unreadable bag (metadata.yaml has no rosbag2_bagfile_information)")
    return information


def _mcap_storage(information: Mapping[str, Any]) -> bool:
    """Whether the bag's files are plain MCAP (chunk compression inside them is fine)."""
    compression = str(information.get("compression_mode") or "").upper()
    return information.get("storage_identifier") == "mcap" and compression in ("", "NONE")


def _custom(values: object) -> dict[str, str]:
    return {str(k): str(v) for k, v in values.items()} if isinstance(values, dict) else {}


def _read_mcap_bag(path: Path, information: Mapping[str, Any]) -> BagMessages:
    files = information.get("relative_file_paths")
    if not isinstance(files, list) or not files or not all(isinstance(name, str) for name in files):
        raise BagError(f"{path}: unreadable bag (metadata.yaml lists no storage files)")
    topics: dict[str, str] = {}
    messages: list[tuple[str, int, bytes]] = []
    for name in files:
        file = path / name
        try:
            data = file.read_bytes()
        except FileNotFoundError:
            raise BagError(f"{path}: unreadable bag (its file {name} is missing)") from None
        try:
            _add_mcap(read_mcap(data), topics, messages)
        except McapError as error:
            raise BagError(f"{path}: unreadable bag ({name}: {error})") from None
    messages.sort(key=_log_time)
    return BagMessages(path, _custom(information.get("custom_data")), topics, messages)


def _read_bare_mcap(path: Path) -> BagMessages:
    contents = read_mcap(path.read_bytes())
    topics: dict[str, str] = {}
    messages: list[tuple[str, int, bytes]] = []
    _add_mcap(contents, topics, messages)
    messages.sort(key=_log_time)
    custom: dict[str, str] = {}
    serialized = contents.metadata.get("rosbag2", {}).get("serialized_metadata")
    if serialized is not None:  # the copy of metadata.yaml rosbag2 writes into the file
        information = parse_yaml(serialized, "the rosbag2 metadata record", _MetadataError)
        if isinstance(information, dict):
            information = information.get("rosbag2_bagfile_information") or information
            custom = _custom(information.get("custom_data"))
    return BagMessages(path, custom, topics, messages)


def _log_time(message: tuple[str, int, bytes]) -> int:
    return message[1]


def _add_mcap(contents: McapContents, topics: dict[str, str], messages: list[tuple[str, int, bytes]]) -> None:
    for channel in contents.channels.values():
        if channel.message_encoding != "cdr":
            raise McapError(f"topic {channel.topic} is {channel.message_encoding!r}, not CDR")
        if topics.setdefault(channel.topic, channel.schema) != channel.schema:
            raise McapError(
                f"topic {channel.topic} has two types, {topics[channel.topic]} and {channel.schema}"
            )
    names = {channel_id: channel.topic for channel_id, channel in contents.channels.items()}
    messages.extend((names[channel_id], log_time, data) for channel_id, log_time, data in contents.messages)


def _read_with_rosbags(path: Path) -> BagMessages:
    """Any other bag rosbags reads (sqlite3 storage, whole-file compression)."""
    from rosbags.rosbag2 import Reader

    with Reader(path) as reader:
        custom = _custom(reader.storage.metadata.custom) if hasattr(reader, "storage") else {}
        topics: dict[str, str] = {}
        for connection in reader.connections:
            if topics.setdefault(connection.topic, connection.msgtype) != connection.msgtype:
                raise BagError(f"{path}: topic {connection.topic} has two types")
        messages = [(c.topic, timestamp, bytes(raw)) for c, timestamp, raw in reader.messages()]
    return BagMessages(path, custom, topics, messages)


@dataclass(frozen=True)
class EpisodeMessages:
    """What a demonstration bag says besides its percepts (which a skill reads from their topics).

    Attributes:
        start: The key-values of the first /sim/episode start (None: none recorded).
        end: The key-values of the last /sim/episode end (None: the recording never saw it).
        odometry: (header stamp ns, log time ns, (x m, y m, quaternion z, w)) of each /odom.
        twists: (header stamp ns, log time ns, (linear.x, linear.y, angular.z)) of each /cmd_vel.
        ball_truths: The striker world's rolling ball (/sim/ball_truth, odom) in mm, by stamp.
    """

    start: dict[str, str] | None
    end: dict[str, str] | None
    odometry: list[tuple[int, int, tuple[float, float, float, float]]]
    twists: list[tuple[int, int, tuple[float, float, float]]]
    ball_truths: dict[int, Point]


# the record's topics besides the percepts, and the types a demonstration bag gives them
_RECORD_TYPES: Final = {
    EPISODE_TOPIC: RECORDED_TOPICS[EPISODE_TOPIC],
    ODOM_TOPIC: RECORDED_TOPICS[ODOM_TOPIC],
    CMD_VEL_TOPIC: RECORDED_TOPICS[CMD_VEL_TOPIC],
    BALL_TRUTH_TOPIC: OPTIONAL_RECORDED_TOPICS[BALL_TRUTH_TOPIC],
}


def episode_messages(bag: BagMessages) -> EpisodeMessages:
    """The episode, ground truth and commands of a bag already read with :func:`read_bag`.

    Each of /sim/episode, /odom, /cmd_vel and /sim/ball_truth is optional here (the reader of the
    demonstration, :func:`ebn_core.skills.bag_source.skill_demonstration`, says which it needs)
    but must have its demonstration type; the fields needed are decoded straight from the CDR
    bytes (:mod:`ebn_core.io.cdr`).

    Raises:
        BagError: One line naming the bag: a topic of another type, a message that does not decode.
    """
    for topic, msgtype in _RECORD_TYPES.items():
        if topic in bag.topics and bag.topics[topic] != msgtype:
            raise BagError(f"{bag.path}: topic {topic} has type {bag.topics[topic]}, expected {msgtype}")
    start: dict[str, str] | None = None
    end: dict[str, str] | None = None
    odometry: list[tuple[int, int, tuple[float, float, float, float]]] = []
    twists: list[tuple[int, int, tuple[float, float, float]]] = []
    truths: dict[int, Point] = {}
    topic = ""
    try:
        for topic, log_time, data in bag.messages:
            if topic == ODOM_TOPIC:
                stamp, pose = cdr.odometry(data)
                odometry.append((stamp, log_time, pose))
            elif topic == CMD_VEL_TOPIC:
                stamp, linear_x, linear_y, angular_z = cdr.twist_stamped(data)
                twists.append((stamp, log_time, (linear_x, linear_y, angular_z)))
            elif topic == EPISODE_TOPIC:
                text, values = cdr.diagnostic_status(data)
                event = values.get("event", text)
                if event == EPISODE_START and start is None:
                    start = values
                elif event == EPISODE_END:
                    end = values
            elif topic == BALL_TRUTH_TOPIC:  # the striker world's rolling ball (odom, metres)
                stamp, x, y = cdr.point_stamped(data)
                truths[stamp] = (x * 1000.0, y * 1000.0)
    except cdr.CdrError as error:
        raise BagError(f"{bag.path}: unreadable bag (a {topic} message: {error})") from None
    return EpisodeMessages(start, end, odometry, twists, truths)


def bag_teacher(path: str | Path) -> str | None:
    """The ``teacher`` entry of a bag directory's custom_data (None when absent or unreadable)."""
    try:
        return _custom(_bag_information(Path(path)).get("custom_data")).get("teacher")
    except (BagError, OSError):
        return None


__all__ = [
    "BagError",
    "BagMessages",
    "DemonstrationBagWriter",
    "EpisodeMessages",
    "bag_messages",
    "episode_messages",
    "fresh_bag_path",
    "read_bag",
    "write_demonstration_bag",
]
