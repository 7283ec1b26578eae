"""``ebn record`` records any registered world's training sets in process: the striker's too, as
bags laid out as the teach node records them (the sim's topics, /goal and /sim/ball_truth)."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from ebn_core.cli import main
from ebn_core.experiments.striker import Columns
from ebn_core.io.bags import bag_teacher, read_bag, write_demonstration_bag
from ebn_core.io.world_bags import write_world_bag
from ebn_core.skills.bag_source import demonstration_reader
from ebn_core.skills.skill_file import load_skill
from ebn_core.worlds.registry import world
from ebn_core.worlds.striker.episode import record_striker_demonstrations
from ebn_core.worlds.striker.percepts import percept_names


def bags_in(directory: Path) -> list[Path]:
    return sorted(p for p in directory.iterdir() if p.is_dir())


def test_the_striker_training_set_recorded_in_process_reads_as_the_experiments_demonstrations(
    tmp_path: Path,
) -> None:
    out = tmp_path / "striker"
    args = ["record", "--experiment", "exp5", "--n", "2", "--seed", "2", "--out", str(out), "--quiet"]
    assert main(args) == 0
    expected = record_striker_demonstrations(2, 2)
    shipped = load_skill("striker_filtered")
    read = demonstration_reader(dataclasses.replace(shipped, filters=()))
    filtered = demonstration_reader(shipped)
    columns = Columns(percept_names(False), shipped)
    for bag, reference in zip(bags_in(out), expected, strict=True):
        # the topics the sim publishes and the teach node records, the striker's own among them
        assert set(read_bag(bag).topics) == {
            "/sim/episode",
            "/odom",
            "/ball",
            "/obstacles",
            "/cmd_vel",
            "/goal",
            "/sim/ball_truth",
        }
        assert bag_teacher(bag) == "scripted"
        assert np.array_equal(filtered(bag).percepts, columns.demonstration(reference).percepts)
        recorded = read(bag)
        assert recorded.commands == reference.commands and recorded.outcome == reference.outcome
        assert np.array_equal(recorded.percepts[:, :4], reference.percepts)  # bit for bit
        assert recorded.balls is not None and reference.balls is not None
        assert np.array_equal(recorded.balls, reference.balls)


def test_an_experiment_of_two_training_sets_records_both_into_their_skills_folders(tmp_path: Path) -> None:
    args = ["record", "--experiment", "exp6", "--n", "1", "--out", str(tmp_path), "--quiet"]
    assert main(args) == 0
    assert [p.name for p in bags_in(tmp_path / "striker")] == ["exp5-train-s5000-0000-t1835504127"]
    assert [p.name for p in bags_in(tmp_path / "striker_avoid")] == [
        "striker_avoid-train-s6000-0000-t1835504127"
    ]


# The messages' digests of the paper world's bags as the paper-only writer (io.bags' own replay
# of the field) wrote them on main at 1ca6827: the one writer must write them message for message.
PAPER_BAG_DIGESTS = {
    "exp1-train-s1000-0000-t1576890651": "7236001c1ba70a32dbe1ad8ba87b6f998672303506a6900bcf4152951a56c5d1",
    "exp1-train-s1000-0001-t457190280": "9b884699fdb47ec0020a7c6a233eb22b587eabdaf18d4fc9d459f139c5de2d95",
    "exp2-train-s2000-0000-t1576890651": "5e71766a0e09dceec84f16da0c6e3ce9a7aac520e78598b0bb39cfa22b753760",
    "exp2-train-s2000-0001-t457190280": "6ddfe80500814781b9a55de5a84b30a6f91fcd5413edc7ed29073dc0b9de0350",
}


def test_the_paper_worlds_bags_are_the_paper_only_writers_message_for_message(tmp_path: Path) -> None:
    paper = world("paper")
    written = {}
    for name, teacher in (("exp1", "scripted"), ("exp2", "person")):
        for demonstration in paper.record(name, 2, 3, teacher=teacher):
            bag = write_world_bag(paper, demonstration, tmp_path / "world", teacher=teacher)
            # write_demonstration_bag is the same writer, with the demonstration's own world
            again = write_demonstration_bag(demonstration, tmp_path / "paper", teacher=teacher)
            assert read_bag(again).custom_data == read_bag(bag).custom_data
            written[bag.name] = read_bag(bag).custom_data["messages_sha256"]
    assert written == PAPER_BAG_DIGESTS


def test_a_bad_count_is_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["record", "--experiment", "exp5", "--n", "0", "--out", str(tmp_path)]) == 2
    assert capsys.readouterr().err.strip() == "ebn record: --n must be at least 1, not 0"
