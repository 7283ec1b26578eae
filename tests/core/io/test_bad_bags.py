"""Bad bags: ``ebn learn`` skips each with one line naming the file and the reason, uses every intact one.

Each bad bag is a copy of a good one, broken in one way: truncated at random offsets, bit-flipped
at random bytes, empty, without metadata.yaml, with a wrong message type on a known topic, with
garbage in place of a message, or a recording that never saw the end of its episode. A truncated
or bit-flipped copy may survive intact (a flip in an index the reader does not need), then it
must read exactly as the original; everything else must be skipped.
"""

from __future__ import annotations

import json
import random
import shutil
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import pytest

from ebn_core.cli import main
from ebn_core.ebn.network_file import load_network
from ebn_core.io.bags import DIGEST_KEY, BagError, DemonstrationBagWriter, typestore, write_demonstration_bag
from ebn_core.io.wire import BALL_TOPIC, RECORDED_TOPICS, episode_start_values, step_stamp_ns
from ebn_core.skills.bag_source import read_demonstration_bag
from ebn_core.worlds.demonstration import Demonstration
from ebn_core.worlds.episode import record_demonstrations

SEED = 20261213  # every random offset and bit below comes from it
INTACT = 6


@dataclass(frozen=True)
class BadBag:
    """A broken copy of ``original``; ``may_survive``: reading it whole again is acceptable."""

    path: Path
    original: Path
    may_survive: bool


def _mcap(bag: Path) -> Path:
    (mcap,) = bag.glob("*.mcap")
    return mcap


def _copy(original: Path, folder: Path, name: str) -> Path:
    target = folder / name
    shutil.copytree(original, target)
    return target


def _rewrite(original: Path, target: Path, *, ball_type: str | None = None, garbage: bool = False) -> None:
    """Copy a bag message by message, declaring /ball with another type or replacing its payloads."""
    from rosbags.rosbag2 import Reader, Writer
    from rosbags.rosbag2.enums import StoragePlugin

    store = typestore()
    with Reader(original) as reader, Writer(target, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        connections = {}
        for topic, msgtype in RECORDED_TOPICS.items():
            declared = ball_type if (topic == BALL_TOPIC and ball_type) else msgtype
            connections[topic] = writer.add_connection(topic, declared, typestore=store)
        # without the digest: the type check and the deserializer must catch these on their own
        for key, value in (reader.storage.metadata.custom or {}).items():
            if key != DIGEST_KEY:
                writer.set_custom_data(str(key), str(value))
        for connection, timestamp, raw in reader.messages():
            data = bytes(raw)
            if connection.topic == BALL_TOPIC:
                if ball_type:
                    data = bytes(store.serialize_cdr(store.types[ball_type](data="ball"), ball_type))
                elif garbage:
                    data = random.Random(timestamp).randbytes(len(data))
            writer.write(connections[connection.topic], timestamp, data)


def _unfinished(folder: Path, demonstration: Demonstration) -> Path:
    """A recording cut off before the end of its episode (closed cleanly, as on SIGTERM)."""
    path = folder / "bad-90-unfinished"
    with DemonstrationBagWriter(path, skill=demonstration.skill, seed=demonstration.seed) as writer:
        writer.add_episode(step_stamp_ns(0), episode_start_values(demonstration.situation))
        for step in range(3):
            writer.add_step(step_stamp_ns(step), odometry=(0.0, 0.0, 0.0, 1.0), ball=(1.0, 0.5), obstacles=())
    return path


@pytest.fixture(scope="module")
def recorded(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, list[Demonstration]]:
    """Intact bags of the scripted teacher in a folder of their own."""
    folder = tmp_path_factory.mktemp("intact")
    demonstrations = record_demonstrations("exp1", INTACT, seed=5)
    for demonstration in demonstrations:
        write_demonstration_bag(demonstration, folder)
    return folder, demonstrations


@pytest.fixture(scope="module")
def mixed(
    recorded: tuple[Path, list[Demonstration]], tmp_path_factory: pytest.TempPathFactory
) -> tuple[Path, list[BadBag]]:
    """The intact bags and a broken copy of them for every kind of damage, in one folder."""
    intact_folder, demonstrations = recorded
    folder = tmp_path_factory.mktemp("mixed")
    originals = sorted(path for path in intact_folder.iterdir())
    for original in originals:
        shutil.copytree(original, folder / original.name)
    rng = random.Random(SEED)
    bad: list[BadBag] = []

    def add(path: Path, original: Path, may_survive: bool = False) -> None:
        bad.append(BadBag(path, original, may_survive))

    for k in range(6):  # truncated: at 0, inside the header, and at random offsets
        original = originals[k % len(originals)]
        path = _copy(original, folder, f"bad-{10 + k}-truncated")
        mcap = _mcap(path)
        size = mcap.stat().st_size
        offset = (0, 5)[k] if k < 2 else rng.randrange(8, size)
        with mcap.open("r+b") as stream:
            stream.truncate(offset)
        add(path, original, may_survive=True)
    for k in range(8):  # one to three flipped bits at random bytes of the MCAP file
        original = originals[k % len(originals)]
        path = _copy(original, folder, f"bad-{20 + k}-bitflip")
        mcap = _mcap(path)
        data = bytearray(mcap.read_bytes())
        for _ in range(rng.randint(1, 3)):
            data[rng.randrange(len(data))] ^= 1 << rng.randrange(8)
        mcap.write_bytes(bytes(data))
        add(path, original, may_survive=True)
    path = folder / "bad-30-empty-folder"  # an empty bag directory
    path.mkdir()
    add(path, originals[0])
    path = folder / "bad-31-empty-files"  # both files there, both empty
    path.mkdir()
    (path / "metadata.yaml").write_text("")
    (path / "bad-31-empty-files.mcap").write_bytes(b"")
    add(path, originals[0])
    path = folder / "bad-32-empty.mcap"  # a bare, empty .mcap file
    path.write_bytes(b"")
    add(path, originals[0])
    path = _copy(originals[1], folder, "bad-40-no-metadata")
    (path / "metadata.yaml").unlink()
    add(path, originals[1])
    path = _copy(originals[2], folder, "bad-41-metadata-garbled")
    (path / "metadata.yaml").write_text("rosbag2_bagfile_information: [version: 9\n")
    add(path, originals[2])
    path = folder / "bad-50-ball-is-a-string"
    _rewrite(originals[3], path, ball_type="std_msgs/msg/String")
    add(path, originals[3])
    path = folder / "bad-51-ball-is-garbage"
    _rewrite(originals[4], path, garbage=True)
    add(path, originals[4])
    add(_unfinished(folder, demonstrations[0]), originals[0])
    return folder, bad


def _learn(capsys: pytest.CaptureFixture[str], *arguments: str) -> tuple[int, str]:
    status = main(["learn", *arguments, "--goals", "go_to_ball", "--discretization", "expert"])
    captured = capsys.readouterr()
    assert "Traceback" not in captured.out + captured.err
    return status, captured.out + captured.err


def _survivors(bad: list[BadBag]) -> Iterator[BadBag]:
    """The damaged copies the reader accepts; each must be exactly its original."""
    for bag in bad:
        try:
            demonstration = read_demonstration_bag(bag.path)
        except BagError:
            continue
        assert bag.may_survive, f"{bag.path.name} was read although it is broken beyond repair"
        assert demonstration.same_as(read_demonstration_bag(bag.original)), f"{bag.path.name} reads altered"
        yield bag


def test_each_bad_bag_is_skipped_with_one_line_and_every_intact_one_is_used(
    mixed: tuple[Path, list[BadBag]], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    folder, bad = mixed
    survivors = list(_survivors(bad))
    skipped = [bag for bag in bad if bag not in survivors]
    assert len(skipped) >= len(bad) - 8  # most truncations and flips must be noticed, not only the rest
    status, text = _learn(capsys, str(folder), "-o", str(tmp_path / "net.yaml"))
    assert status == 3, text  # learned, but some inputs were skipped
    assert f"learned from {INTACT + len(survivors)} demonstrations" in text
    for bag in skipped:
        lines = [line for line in text.splitlines() if bag.path.name in line]
        assert len(lines) == 1, f"{bag.path.name}: {lines}"
        line = lines[0].strip()
        assert line.startswith(str(bag.path)), line
        reason = line[len(str(bag.path)) :].strip(": ")
        assert len(reason) > 10, line
    for bag in survivors:
        assert not [line for line in text.splitlines() if bag.path.name in line]
    assert f"skipped {len(skipped)} input(s)" in text


def test_the_network_is_the_one_learned_from_the_intact_bags_alone(
    recorded: tuple[Path, list[Demonstration]],
    mixed: tuple[Path, list[BadBag]],
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
) -> None:
    intact_folder, _ = recorded
    folder, bad = mixed
    survivors = list(_survivors(bad))
    # copies that read whole are the same demonstrations again: leave them out of the comparison
    arguments = [str(folder / path.name) for path in sorted(intact_folder.iterdir())]
    arguments += [str(bag.path) for bag in bad if bag not in survivors]
    status, _ = _learn(capsys, *arguments, "-o", str(tmp_path / "mixed.yaml"))
    assert status == 3
    status, text = _learn(capsys, str(intact_folder), "-o", str(tmp_path / "clean.yaml"))
    assert status == 0 and "skipped" not in text  # nothing skipped: exit 0
    mixed_network = load_network(tmp_path / "mixed.yaml")
    clean_network = load_network(tmp_path / "clean.yaml")
    assert mixed_network.modules == clean_network.modules
    assert mixed_network.propositions == clean_network.propositions
    assert mixed_network.goals == clean_network.goals


def test_the_json_report_lists_every_skipped_file_with_its_reason(
    mixed: tuple[Path, list[BadBag]], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    folder, bad = mixed
    survivors = list(_survivors(bad))
    status, text = _learn(capsys, str(folder), "-o", str(tmp_path / "net.yaml"), "--json")
    assert status == 3
    data = json.loads(text)
    reported = {Path(entry["path"]): entry["reason"] for entry in data["skipped"]}
    assert set(reported) == {bag.path for bag in bad if bag not in survivors}
    assert all(reason and "\n" not in reason for reason in reported.values())
    assert data["demonstrations"] == INTACT + len(survivors)


def test_only_bad_bags_is_an_error_that_names_each(
    mixed: tuple[Path, list[BadBag]], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    _, bad = mixed
    hopeless = [bag for bag in bad if not bag.may_survive]
    status, text = _learn(capsys, *(str(bag.path) for bag in hopeless), "-o", str(tmp_path / "net.yaml"))
    assert status == 1 and "no usable demonstrations" in text
    assert not (tmp_path / "net.yaml").exists()
    for bag in hopeless:
        assert len([line for line in text.splitlines() if f"skipped {bag.path}: " in line]) == 1
    assert "skipped" in text and f"{hopeless[0].path}: an empty folder" in text


def test_no_single_bit_flip_changes_a_demonstration_silently(
    recorded: tuple[Path, list[Demonstration]], tmp_path: Path
) -> None:
    # rosbags writes MCAP chunks without a CRC: before the bag's digest, about 6 % of single bit
    # flips decoded to other numbers without an error (measured with this loop)
    intact_folder, _ = recorded
    original = sorted(intact_folder.iterdir())[0]
    reference = read_demonstration_bag(original)
    data = _mcap(original).read_bytes()
    rng = random.Random(SEED + 1)
    copy = _copy(original, tmp_path, "flipped")
    mcap = _mcap(copy)
    outcomes = {"rejected": 0, "intact": 0}
    for _ in range(200):
        flipped = bytearray(data)
        flipped[rng.randrange(len(flipped))] ^= 1 << rng.randrange(8)
        mcap.write_bytes(bytes(flipped))
        try:
            demonstration = read_demonstration_bag(copy)
        except BagError as error:
            assert "\n" not in str(error) and str(copy) in str(error)
            outcomes["rejected"] += 1
            continue
        assert demonstration.same_as(reference), "a flipped bit changed the demonstration silently"
        outcomes["intact"] += 1
    assert outcomes["rejected"] >= 40, outcomes  # the flips that matter are caught, not rare luck
