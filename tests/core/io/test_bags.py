"""Demonstration bags: written with rosbags, read back field for field, broken ones refused in one line."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from ebn_core.io.bags import (
    BagError,
    DemonstrationBagWriter,
    ball_message,
    obstacles_message,
    odometry_message,
    typestore,
    write_demonstration_bag,
)
from ebn_core.io.wire import (
    BALL_TOPIC,
    BASE_FRAME,
    CMD_VEL_TOPIC,
    EPISODE_TOPIC,
    OBSTACLES_TOPIC,
    ODOM_FRAME,
    ODOM_TOPIC,
    RECORDED_TOPICS,
    episode_start_values,
    step_stamp_ns,
)
from ebn_core.skills.bag_source import read_demonstration_bag
from ebn_core.worlds.demonstration import Demonstration
from ebn_core.worlds.episode import record_demonstrations, run_episode
from ebn_core.worlds.scenarios import situation
from ebn_core.worlds.teacher import Teacher
from ebn_testing import REPO


def mcap_of(bag: Path) -> Path:
    (mcap,) = bag.glob("*.mcap")
    return mcap


def one_line_naming(error: BagError, path: Path) -> None:
    message = str(error)
    assert "\n" not in message and str(path) in message


@pytest.fixture(scope="module")
def exp3_demonstration() -> Demonstration:
    start = situation("exp3", "test", 2, obstacles=10)
    return run_episode(start, Teacher(seed=12, skill=start.skill))


def test_round_trip_is_field_for_field(tmp_path: Path, exp3_demonstration: Demonstration) -> None:
    demonstrations = [
        *record_demonstrations("exp1", 3, seed=1),
        *record_demonstrations("exp2", 2, seed=1),
        *record_demonstrations("exp1", 2, seed=1, resources=2),
        exp3_demonstration,
    ]
    for demonstration in demonstrations:
        bag = write_demonstration_bag(demonstration, tmp_path)
        assert read_demonstration_bag(bag).same_as(demonstration)
        assert read_demonstration_bag(mcap_of(bag)).same_as(demonstration)  # a bare .mcap too


def test_metadata_and_a_noisy_episode_round_trip(tmp_path: Path) -> None:
    start = situation("exp4", "test", 1, noise_ratio=0.15)
    walker = run_episode(start, lambda p: Teacher(seed=1, skill="go_to_ball").intention(p), seed=33)
    noisy = Demonstration(
        situation=walker.situation,
        skill=walker.skill,
        seed=walker.seed,
        percepts=walker.percepts,
        commands=walker.commands,
        poses=walker.poses,
        outcome=walker.outcome,
        metadata={"behaviour": "walker", "note": "seed 33"},
    )
    back = read_demonstration_bag(write_demonstration_bag(noisy, tmp_path))
    assert back.same_as(noisy) and back.metadata == {"behaviour": "walker", "note": "seed 33"}


def test_bag_has_the_topics_types_frames_and_zstd_mcap(tmp_path: Path) -> None:
    from mcap.reader import make_reader
    from rosbags.rosbag2 import Reader

    (demonstration,) = record_demonstrations("exp1", 1, seed=1)
    bag = write_demonstration_bag(demonstration, tmp_path)
    with Reader(bag) as reader:
        assert {c.topic: c.msgtype for c in reader.connections} == RECORDED_TOPICS
        custom = reader.storage.metadata.custom
        assert custom is not None
        assert custom["skill"] == "go_to_ball" and custom["outcome"] == "success"
        assert custom["seed"] == str(demonstration.seed) and custom["resources"] == "1"
        frames: dict[str, set[str]] = {}
        counts: dict[str, int] = {}
        for connection, _t, raw in reader.messages():
            message = typestore().deserialize_cdr(raw, connection.msgtype)
            counts[connection.topic] = counts.get(connection.topic, 0) + 1
            if hasattr(message, "header"):
                frames.setdefault(connection.topic, set()).add(message.header.frame_id)
            if connection.topic == ODOM_TOPIC:
                assert message.child_frame_id == BASE_FRAME
    assert frames == {
        BALL_TOPIC: {BASE_FRAME},
        OBSTACLES_TOPIC: {BASE_FRAME},
        ODOM_TOPIC: {ODOM_FRAME},
        CMD_VEL_TOPIC: {BASE_FRAME},
    }
    steps = demonstration.steps
    assert counts == {
        EPISODE_TOPIC: 2,
        ODOM_TOPIC: steps + 1,
        BALL_TOPIC: steps + 1,
        OBSTACLES_TOPIC: steps + 1,
        CMD_VEL_TOPIC: steps,
    }
    with mcap_of(bag).open("rb") as stream:
        summary = make_reader(stream).get_summary()
        assert summary is not None and summary.chunk_indexes
        assert {chunk.compression for chunk in summary.chunk_indexes} == {"zstd"}
    assert sum(f.stat().st_size for f in bag.iterdir()) < 40_000


def test_existing_bags_are_never_overwritten(tmp_path: Path) -> None:
    (demonstration,) = record_demonstrations("exp1", 1, seed=1)
    first = write_demonstration_bag(demonstration, tmp_path)
    second = write_demonstration_bag(demonstration, tmp_path)
    assert first != second and first.exists() and second.exists()
    with pytest.raises(BagError, match="exists already"):
        DemonstrationBagWriter(first, skill="go_to_ball", seed=1)


@pytest.mark.parametrize("rate_hz", [None, 7.5])
def test_raw_cdr_writer_gives_the_same_demonstration_with_the_real_time_rate_of_its_start(
    tmp_path: Path, rate_hz: float | None
) -> None:
    from dataclasses import replace

    from ebn_core.io.bags import command_message, episode_message
    from ebn_core.io.wire import episode_end_values
    from ebn_core.worlds.field import Field

    (demonstration,) = record_demonstrations("exp2", 1, seed=4)
    store = typestore()
    world = Field(demonstration.situation)
    bag = tmp_path / "live"
    with DemonstrationBagWriter(bag, skill=demonstration.skill, seed=demonstration.seed) as writer:
        start_values = episode_start_values(demonstration.situation, rate_hz=rate_hz)
        writer.add_raw(
            EPISODE_TOPIC,
            store.serialize_cdr(episode_message(start_values), RECORDED_TOPICS[EPISODE_TOPIC]),
            0,
        )
        for step in range(demonstration.steps + 1):
            stamp = step_stamp_ns(step, start_ns=5_000_000_000)
            ball, obstacles = world.observe()
            for topic, message in (
                (ODOM_TOPIC, odometry_message(stamp, world.odometry())),
                (BALL_TOPIC, ball_message(stamp, ball)),
                (OBSTACLES_TOPIC, obstacles_message(stamp, obstacles)),
            ):
                writer.add_raw(topic, store.serialize_cdr(message, RECORDED_TOPICS[topic]), stamp)
            if step < demonstration.steps:
                command = demonstration.commands[step]
                cdr = store.serialize_cdr(command_message(stamp, command), RECORDED_TOPICS[CMD_VEL_TOPIC])
                writer.add_raw(CMD_VEL_TOPIC, cdr, stamp)
                world.step(command)
        end_values = episode_end_values(demonstration.situation, str(world.outcome), world.steps)
        writer.add_episode(stamp, end_values)
    read = read_demonstration_bag(bag)
    # a real-time sim's start names its rate (a person's reaction in seconds); lockstep names none
    assert read.metadata == ({} if rate_hz is None else {"rate_hz": "7.5"})
    assert replace(read, metadata=demonstration.metadata).same_as(demonstration)


def test_unfinished_recording_is_refused(tmp_path: Path) -> None:
    (demonstration,) = record_demonstrations("exp1", 1, seed=1)
    bag = tmp_path / "unfinished"
    writer = DemonstrationBagWriter(bag, skill="go_to_ball", seed=1)
    try:
        writer.add_episode(step_stamp_ns(0), episode_start_values(demonstration.situation))
        world_state = ((-0.1, 0.0, 0.0, 1.0), (1.5, 1.5), ())
        writer.add_step(
            step_stamp_ns(0), odometry=world_state[0], ball=world_state[1], obstacles=world_state[2]
        )
    finally:
        writer.close()  # closed as a recorder must on a signal
    with pytest.raises(BagError, match="incomplete") as error:
        read_demonstration_bag(bag)
    one_line_naming(error.value, bag)


def test_interrupted_write_leaves_nothing(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    (demonstration,) = record_demonstrations("exp1", 1, seed=1)

    def interrupted(*args: object, **kwargs: object) -> None:
        raise KeyboardInterrupt

    monkeypatch.setattr(DemonstrationBagWriter, "add_command", interrupted)
    with pytest.raises(KeyboardInterrupt):
        write_demonstration_bag(demonstration, tmp_path)
    assert list(tmp_path.iterdir()) == []


def test_broken_bags_are_refused_with_one_line_naming_the_file(tmp_path: Path) -> None:
    from rosbags.rosbag2 import Writer
    from rosbags.rosbag2.enums import StoragePlugin

    (demonstration,) = record_demonstrations("exp1", 1, seed=1)
    good = write_demonstration_bag(demonstration, tmp_path / "good")

    missing = tmp_path / "nothing-here"
    with pytest.raises(BagError, match="no such file") as error:
        read_demonstration_bag(missing)
    one_line_naming(error.value, missing)

    no_metadata = tmp_path / "no-metadata"
    shutil.copytree(good, no_metadata)
    (no_metadata / "metadata.yaml").unlink()
    with pytest.raises(BagError, match=r"metadata\.yaml") as error:
        read_demonstration_bag(no_metadata)
    one_line_naming(error.value, no_metadata)

    truncated = tmp_path / "truncated"
    shutil.copytree(good, truncated)
    mcap = mcap_of(truncated)
    mcap.write_bytes(mcap.read_bytes()[: mcap.stat().st_size // 2])
    with pytest.raises(BagError) as error:
        read_demonstration_bag(truncated)
    one_line_naming(error.value, truncated)

    garbage = tmp_path / "garbage.mcap"
    garbage.write_bytes(b"not a bag at all")
    with pytest.raises(BagError, match="unreadable") as error:
        read_demonstration_bag(garbage)
    one_line_naming(error.value, garbage)

    store = typestore()
    lacking = tmp_path / "lacking"
    with Writer(lacking, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        for topic, msgtype in RECORDED_TOPICS.items():
            if topic != CMD_VEL_TOPIC:
                writer.add_connection(topic, msgtype, typestore=store)
    with pytest.raises(BagError, match="missing topic /cmd_vel") as error:
        read_demonstration_bag(lacking)
    one_line_naming(error.value, lacking)

    mistyped = tmp_path / "mistyped"
    with Writer(mistyped, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        for topic, msgtype in RECORDED_TOPICS.items():
            wrong = "geometry_msgs/msg/PoseStamped" if topic == BALL_TOPIC else msgtype
            writer.add_connection(topic, wrong, typestore=store)
    with pytest.raises(BagError, match=r"/ball has type geometry_msgs/msg/PoseStamped") as error:
        read_demonstration_bag(mistyped)
    one_line_naming(error.value, mistyped)


def test_committed_sample_bags_are_the_recording_they_claim() -> None:
    sample = sorted(p for p in (REPO / "bags" / "sample").iterdir() if p.is_dir())
    assert len(sample) == 30
    recorded = {d.situation.index: d for d in record_demonstrations("exp1", 30, seed=1)}
    for bag in sample:
        demonstration = read_demonstration_bag(bag)
        assert demonstration.skill == "go_to_ball" and demonstration.succeeded
        assert demonstration.same_as(recorded[demonstration.situation.index])
        assert sum(f.stat().st_size for f in bag.iterdir()) < 40_000
