"""The fast bag reader: MCAP records and CDR payloads read straight from bytes, as rosbags and mcap read them.

Every claim is checked against an independent reader: mcap's own reader for the records, rosbags'
deserializer for the payloads (valid and damaged alike), rosbags' bag reader for the raw messages
of a bag, and rosbags-written sqlite3 and file-compressed bags for the other storage.
"""

from __future__ import annotations

import io
import random
from pathlib import Path
from typing import Any

import pytest

from ebn_core.io import cdr
from ebn_core.io.bag_folders import load_demonstrations
from ebn_core.io.bags import (
    BagError,
    bag_messages,
    ball_message,
    command_message,
    episode_message,
    obstacles_message,
    odometry_message,
    read_bag,
    typestore,
    write_demonstration_bag,
)
from ebn_core.io.mcap_records import McapError, read_mcap
from ebn_core.io.wire import (
    BALL_TOPIC,
    CMD_VEL_TOPIC,
    DIAGNOSTIC_STATUS_TYPE,
    EPISODE_TOPIC,
    OBSTACLES_TOPIC,
    ODOM_TOPIC,
    ODOMETRY_TYPE,
    POINT_STAMPED_TYPE,
    POSE_ARRAY_TYPE,
    RECORDED_TOPICS,
    TWIST_STAMPED_TYPE,
)
from ebn_core.skills.bag_source import demonstration_reader, read_demonstration_bag
from ebn_core.worlds.actions import Command
from ebn_core.worlds.episode import record_demonstrations

SEED = 20261215


def _values(msgtype: str, message: Any) -> Any:
    """The fields the decoders return, taken from a rosbags message object."""
    if msgtype == POINT_STAMPED_TYPE:
        return _stamp(message), message.point.x, message.point.y
    if msgtype == POSE_ARRAY_TYPE:
        return _stamp(message), tuple((p.position.x, p.position.y) for p in message.poses)
    if msgtype == ODOMETRY_TYPE:
        pose = message.pose.pose
        return _stamp(message), (pose.position.x, pose.position.y, pose.orientation.z, pose.orientation.w)
    if msgtype == TWIST_STAMPED_TYPE:
        return _stamp(message), message.twist.linear.x, message.twist.linear.y, message.twist.angular.z
    return message.message, {kv.key: kv.value for kv in message.values}


def _stamp(message: Any) -> int:
    return int(message.header.stamp.sec) * 1_000_000_000 + int(message.header.stamp.nanosec)


def _samples(rng: random.Random) -> list[tuple[str, Any]]:
    """Messages of every decoded type with varied stamps, lengths and values."""
    samples: list[tuple[str, Any]] = []
    for _ in range(20):
        stamp = rng.randrange(0, 2**40)
        samples.append((POINT_STAMPED_TYPE, ball_message(stamp, (rng.uniform(-9, 9), rng.uniform(-9, 9)))))
        obstacles = [(rng.uniform(-5, 5), rng.uniform(-5, 5)) for _ in range(rng.randrange(0, 6))]
        samples.append((POSE_ARRAY_TYPE, obstacles_message(stamp, obstacles)))
        odometry = (rng.uniform(-5, 5), rng.uniform(-5, 5), rng.uniform(-1, 1), rng.uniform(-1, 1))
        samples.append((ODOMETRY_TYPE, odometry_message(stamp, odometry)))
        command = Command(walk=rng.random() < 0.5, turn=rng.choice((-1, 0, 1)))
        samples.append((TWIST_STAMPED_TYPE, command_message(stamp, command)))
        pairs = [
            (f"k{i}" * rng.randrange(1, 4), "vä" * rng.randrange(0, 5)) for i in range(rng.randrange(0, 5))
        ]
        samples.append((DIAGNOSTIC_STATUS_TYPE, episode_message([("event", "start"), *pairs])))
    return samples


def _rosbags(data: bytes, msgtype: str) -> Any:
    """rosbags' reading of a payload: its values, or the exception class it raises."""
    try:
        return _values(msgtype, typestore().deserialize_cdr(data, msgtype))
    except Exception as error:
        return type(error)


def _ours(data: bytes, msgtype: str) -> Any:
    try:
        return cdr.DECODERS[msgtype](data)
    except cdr.CdrError as error:
        assert "\n" not in str(error)
        return type(error)


@pytest.mark.parametrize("little_endian", [True, False])
def test_each_decoder_reads_what_rosbags_reads_in_either_byte_order(little_endian: bool) -> None:
    store = typestore()
    for msgtype, message in _samples(random.Random(SEED)):
        data = bytes(store.serialize_cdr(message, msgtype, little_endian=little_endian))
        assert cdr.DECODERS[msgtype](data) == _values(msgtype, message), msgtype


def test_a_damaged_payload_is_refused_exactly_when_rosbags_refuses_it() -> None:
    # truncated, bit-flipped, overwritten and padded payloads: where rosbags still reads numbers,
    # the decoder reads the same numbers; where rosbags refuses, the decoder refuses
    store = typestore()
    rng = random.Random(SEED + 1)
    refused = 0
    for msgtype, message in _samples(rng):
        data = bytes(store.serialize_cdr(message, msgtype, little_endian=True))
        damaged = [data[: rng.randrange(len(data))], data + bytes(rng.randrange(1, 12))]
        for _ in range(10):
            flipped = bytearray(data)
            flipped[rng.randrange(len(flipped))] ^= 1 << rng.randrange(8)
            damaged.append(bytes(flipped))
        damaged.append(rng.randbytes(len(data)))
        for payload in damaged:
            expected = _rosbags(payload, msgtype)
            ours = _ours(payload, msgtype)
            if isinstance(expected, type):
                assert ours is cdr.CdrError, (msgtype, payload.hex(), expected)
                refused += 1
            else:
                assert ours == expected, (msgtype, payload.hex())
    assert refused > 100  # the damage above is mostly of the kind a reader must notice


def _mcap_library_messages(data: bytes) -> list[tuple[str, str, int, bytes]]:
    from mcap.reader import make_reader

    reader = make_reader(io.BytesIO(data))
    return [
        (channel.topic, schema.name if schema else "", message.log_time, message.data)
        for schema, channel, message in reader.iter_messages(log_time_order=False)
    ]


def _ours_messages(data: bytes) -> list[tuple[str, str, int, bytes]]:
    contents = read_mcap(data)
    return [
        (contents.channels[c].topic, contents.channels[c].schema, log_time, payload)
        for c, log_time, payload in contents.messages
    ]


def _written_with_mcap(compression: Any, *, chunking: bool, chunk_size: int = 1024) -> bytes:
    """An MCAP file from mcap's own writer: three topics, messages of random sizes."""
    from mcap.writer import Writer

    rng = random.Random(SEED + 2)
    stream = io.BytesIO()
    writer = Writer(stream, compression=compression, use_chunking=chunking, chunk_size=chunk_size)
    writer.start(profile="ros2", library="test")
    schema = writer.register_schema("geometry_msgs/msg/PointStamped", "ros2msg", b"definition")
    channels = [writer.register_channel(f"/topic{i}", "cdr", schema, {"k": "v"}) for i in range(3)]
    for index in range(300):
        writer.add_message(
            channels[index % 3],
            log_time=index // 2,
            data=rng.randbytes(rng.randrange(0, 90)),
            publish_time=index,
        )
    writer.add_metadata("rosbag2", {"serialized_metadata": "custom_data: {a: b}"})
    writer.finish()
    return stream.getvalue()


@pytest.mark.parametrize("chunking", [True, False])
@pytest.mark.parametrize("compression", ["NONE", "LZ4", "ZSTD"])
def test_the_records_are_the_messages_mcaps_reader_gives(compression: str, chunking: bool) -> None:
    from mcap.writer import CompressionType

    data = _written_with_mcap(CompressionType[compression], chunking=chunking)
    assert _ours_messages(data) == _mcap_library_messages(data)
    assert read_mcap(data).metadata == {"rosbag2": {"serialized_metadata": "custom_data: {a: b}"}}


def test_a_demonstration_bag_reads_as_mcaps_reader_reads_it(tmp_path: Path) -> None:
    (demonstration,) = record_demonstrations("exp1", 1, seed=3)
    bag = write_demonstration_bag(demonstration, tmp_path)
    (mcap,) = bag.glob("*.mcap")
    data = mcap.read_bytes()
    assert _ours_messages(data) == _mcap_library_messages(data)


def test_an_mcap_file_cut_anywhere_is_refused_and_a_flipped_bit_never_crashes(tmp_path: Path) -> None:
    from mcap.writer import CompressionType

    data = _written_with_mcap(CompressionType.ZSTD, chunking=True, chunk_size=512)
    for end in range(len(data)):
        with pytest.raises(McapError):
            read_mcap(data[:end])
    rng = random.Random(SEED + 3)
    for _ in range(500):
        flipped = bytearray(data)
        flipped[rng.randrange(len(flipped))] ^= 1 << rng.randrange(8)
        try:
            read_mcap(bytes(flipped))
        except McapError as error:
            assert "\n" not in str(error)


def _rosbags_messages(bag: Path) -> dict[str, list[tuple[int, bytes]]]:
    from rosbags.rosbag2 import Reader

    grouped: dict[str, list[tuple[int, bytes]]] = {}
    with Reader(bag) as reader:
        for connection in reader.connections:
            grouped.setdefault(connection.topic, [])
        for connection, timestamp, raw in reader.messages():
            grouped[connection.topic].append((timestamp, bytes(raw)))
    return grouped


def test_raw_messages_per_topic_are_rosbags_own(tmp_path: Path) -> None:
    (demonstration,) = record_demonstrations("exp1", 1, seed=4)
    bag = write_demonstration_bag(demonstration, tmp_path)
    assert bag_messages(bag) == _rosbags_messages(bag)
    assert set(bag_messages(bag, [BALL_TOPIC, "/not/there"])) == {BALL_TOPIC}
    contents = read_bag(bag)
    assert contents.topics == RECORDED_TOPICS
    assert contents.custom_data["skill"] == "go_to_ball"
    assert len(contents.by_topic()[CMD_VEL_TOPIC]) == demonstration.steps
    message = typestore().deserialize_cdr(contents.by_topic()[ODOM_TOPIC][0][1], contents.topics[ODOM_TOPIC])
    assert message.header.frame_id == "odom"
    assert [len(contents.by_topic()[t]) for t in (EPISODE_TOPIC, OBSTACLES_TOPIC)] == [
        2,
        demonstration.steps + 1,
    ]


def _copy_with_rosbags(original: Path, target: Path, storage: Any, compression: Any = None) -> None:
    """The same messages and custom_data in another storage, written by rosbags."""
    from rosbags.rosbag2 import Reader, Writer

    writer = Writer(target, version=9, storage_plugin=storage)
    if compression is not None:
        writer.set_compression(*compression)
    writer.open()
    try:
        with Reader(original) as reader:
            connections = {
                c.id: writer.add_connection(c.topic, c.msgtype, typestore=typestore())
                for c in reader.connections
            }
            for key, value in (reader.storage.metadata.custom or {}).items():
                writer.set_custom_data(str(key), str(value))
            for connection, timestamp, raw in reader.messages():
                writer.write(connections[connection.id], timestamp, bytes(raw))
    finally:
        writer.close()


def test_sqlite3_and_file_compressed_bags_read_through_rosbags(tmp_path: Path) -> None:
    from rosbags.rosbag2.enums import CompressionFormat, CompressionMode, StoragePlugin

    (demonstration,) = record_demonstrations("exp1", 1, seed=5)
    bag = write_demonstration_bag(demonstration, tmp_path / "mcap")
    sqlite = tmp_path / "sqlite3"
    _copy_with_rosbags(bag, sqlite, StoragePlugin.SQLITE3)
    assert read_demonstration_bag(sqlite).same_as(demonstration)
    compressed = tmp_path / "file-compressed"
    _copy_with_rosbags(bag, compressed, StoragePlugin.MCAP, (CompressionMode.FILE, CompressionFormat.ZSTD))
    assert not list(compressed.glob("*.mcap"))  # a .mcap.zstd: not what the fast path reads
    assert read_demonstration_bag(compressed).same_as(demonstration)
    assert bag_messages(compressed) == bag_messages(bag) == bag_messages(sqlite)


def test_a_bag_whose_metadata_lists_a_missing_file_is_refused_in_one_line(tmp_path: Path) -> None:
    (demonstration,) = record_demonstrations("exp1", 1, seed=6)
    bag = write_demonstration_bag(demonstration, tmp_path)
    (mcap,) = bag.glob("*.mcap")
    mcap.rename(bag / "elsewhere.bin")
    with pytest.raises(BagError, match="missing") as error:
        read_demonstration_bag(bag)
    assert "\n" not in str(error.value) and str(bag) in str(error.value)


def test_loading_reports_progress_after_every_bag(tmp_path: Path) -> None:
    for demonstration in record_demonstrations("exp1", 4, seed=7):
        write_demonstration_bag(demonstration, tmp_path / "bags")
    (tmp_path / "bags" / "broken.mcap").write_bytes(b"no")
    calls: list[tuple[int, int]] = []
    demonstrations, skipped = load_demonstrations(
        [str(tmp_path / "bags"), str(tmp_path / "none-*")],
        read=demonstration_reader(),
        progress=lambda done, total: calls.append((done, total)),
    )
    assert len(demonstrations) == 4 and [path for path, _ in skipped][-1].endswith("none-*")
    assert calls == [(done, 5) for done in range(1, 6)]
