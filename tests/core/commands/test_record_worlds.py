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


def test_the_paper_worlds_bags_are_write_demonstration_bags_message_for_message(tmp_path: Path) -> None:
    paper = world("paper")
    for name, teacher in (("exp1", "scripted"), ("exp2", "person")):
        for demonstration in paper.record(name, 2, 3, teacher=teacher):
            old = write_demonstration_bag(demonstration, tmp_path / "old", teacher=teacher)
            new = write_world_bag(paper, demonstration, tmp_path / "new", teacher=teacher)
            # custom_data holds the digest of every message (topic, stamp, bytes)
            assert read_bag(old).custom_data == read_bag(new).custom_data


def test_a_bad_count_is_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["record", "--experiment", "exp5", "--n", "0", "--out", str(tmp_path)]) == 2
    assert capsys.readouterr().err.strip() == "ebn record: --n must be at least 1, not 0"
