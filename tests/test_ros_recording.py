"""Demonstrations recorded over ROS (sim + scripted teacher + teach node) are `ebn record`'s."""

from __future__ import annotations

import signal
import time
from pathlib import Path

import pytest
from mcap.reader import make_reader
from ros_helpers import Nodes, nodes, require_workspace, wait_until  # noqa: F401  (fixtures)

from ebn_core.bags import BagError, read_demonstration_bag
from ebn_core.episode import record_demonstrations

pytestmark = [pytest.mark.ros, pytest.mark.timeout(120)]


def _start_teaching(
    nodes: Nodes,  # noqa: F811
    bag_dir: Path,
    seed: int,
    episodes: int,
    **sim: object,
) -> tuple[object, object, object]:
    teach = nodes.start(
        "ebn_teach_node", "teach", params={"bag_dir": str(bag_dir), "teacher_seed": seed}, label="teach"
    )
    teacher = nodes.start("ebn_teach_node", "teacher", params={"seed": seed}, label="teacher")
    simulator = nodes.start(
        "ebn_sim_node",
        "sim",
        params={"experiment": "exp1", "split": "train", "episodes": episodes, "markers": False, **sim},
        label="sim",
    )
    return teach, teacher, simulator


def test_demonstrations_recorded_over_ros_equal_ebn_record_for_the_same_seed(
    nodes: Nodes,  # noqa: F811
    tmp_path: Path,
) -> None:
    require_workspace()
    seed, count = 3, 8
    teach, _teacher, simulator = _start_teaching(nodes, tmp_path / "bags", seed, count, exit_when_done=True)
    assert simulator.wait(timeout=60) == 0, simulator.output()  # type: ignore[attr-defined]
    folder = tmp_path / "bags" / "go_to_ball"
    assert wait_until(lambda: len(list(folder.glob("*/metadata.yaml"))) == count, 10), teach.output()  # type: ignore[attr-defined]
    teach.send(signal.SIGINT)  # type: ignore[attr-defined]
    assert teach.wait(timeout=5) == 0  # type: ignore[attr-defined]

    expected = record_demonstrations("exp1", count, seed=seed)
    bags = sorted(folder.iterdir())
    assert [bag.name for bag in bags] == [f"{d.situation.name}-t{d.seed}" for d in expected]
    for bag, reference in zip(bags, expected, strict=True):
        recorded = read_demonstration_bag(bag)
        assert recorded.same_as(reference), bag.name
    # zstd-compressed MCAP, skill/seed/outcome in custom_data
    metadata = (bags[0] / "metadata.yaml").read_text()
    assert "storage_identifier: mcap" in metadata
    with next(bags[0].glob("*.mcap")).open("rb") as stream:
        summary = make_reader(stream).get_summary()
    assert summary is not None and {chunk.compression for chunk in summary.chunk_indexes} == {"zstd"}
    for key in ("skill: go_to_ball", f"seed: '{expected[0].seed}'", "outcome: success"):
        assert key in metadata, key


def test_sigterm_during_recording_leaves_every_finished_bag_readable(
    nodes: Nodes,  # noqa: F811
    tmp_path: Path,
) -> None:
    require_workspace()
    # Real time at 100 steps/s: a demonstration lasts about 0.3 s, so the signal lands mid-way.
    teach, _teacher, _simulator = _start_teaching(
        nodes, tmp_path / "bags", 4, 40, stepping="realtime", rate=100.0
    )
    folder = tmp_path / "bags" / "go_to_ball"
    assert wait_until(lambda: len(list(folder.glob("*/metadata.yaml"))) >= 3, 30), teach.output()  # type: ignore[attr-defined]
    time.sleep(0.13)
    begin = time.monotonic()
    teach.send(signal.SIGTERM)  # type: ignore[attr-defined]
    assert teach.wait(timeout=5) == 0, teach.output()  # type: ignore[attr-defined]
    assert time.monotonic() - begin < 1.5
    readable, skipped = 0, []
    for bag in sorted(folder.iterdir()):
        assert (bag / "metadata.yaml").exists(), f"{bag} was left without metadata.yaml"
        try:
            demonstration = read_demonstration_bag(bag)
        except BagError as error:
            skipped.append(str(error))
            continue
        readable += 1
        assert demonstration.outcome == "success"
        assert demonstration.steps == len(demonstration.commands)
    assert readable >= 3
    # at most the one in progress is lost, and the reader says why
    assert len(skipped) <= 1
    for reason in skipped:
        assert "incomplete" in reason


def test_sigkill_during_recording_loses_only_the_demonstration_in_progress(
    nodes: Nodes,  # noqa: F811
    tmp_path: Path,
) -> None:
    require_workspace()
    from ebn_core.learn import load_demonstrations

    teach, _teacher, _simulator = _start_teaching(
        nodes, tmp_path / "bags", 5, 40, stepping="realtime", rate=100.0
    )
    folder = tmp_path / "bags" / "go_to_ball"
    assert wait_until(lambda: len(list(folder.glob("*/metadata.yaml"))) >= 2, 30), teach.output()  # type: ignore[attr-defined]
    time.sleep(0.17)
    teach.send(signal.SIGKILL)  # type: ignore[attr-defined]
    teach.wait(timeout=5)  # type: ignore[attr-defined]
    finished = sorted(bag.parent for bag in folder.glob("*/metadata.yaml"))
    demonstrations, skipped = load_demonstrations([str(folder)])
    assert len(demonstrations) == len(finished) >= 2
    # The killed recorder's open bag (no metadata.yaml) is the only one skipped, with its reason.
    assert len(skipped) <= 1
    for path, reason in skipped:
        assert Path(path) not in finished and "metadata.yaml" in reason
