"""Corrections as learning data: marked records, stretches, weights, bags, and `ebn learn`."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

from ebn_core.cli import main
from ebn_core.ebn.network_file import load_network
from ebn_core.io.bag_folders import load_demonstrations
from ebn_core.io.bags import write_demonstration_bag
from ebn_core.learning.corrections import (
    CorrectionError,
    corrected_steps,
    correction_record,
    fold_corrections,
    format_steps,
    is_correction,
    parse_steps,
    stretches,
)
from ebn_core.skills.bag_source import demonstration_reader, read_demonstration_bag
from ebn_core.worlds.episode import record_demonstrations
from ebn_testing import REPO

SAMPLE = REPO / "bags" / "sample"


def test_corrected_steps_are_written_as_half_open_ranges_and_read_back() -> None:
    assert format_steps([9, 3, 4, 5]) == "3..6,9..10"
    assert parse_steps("3..6,9..10", 10) == [3, 4, 5, 9]
    assert format_steps([]) == "" and parse_steps("", 5) == []
    with pytest.raises(CorrectionError, match="outside the record's 10 steps"):
        parse_steps("8..12", 10)
    with pytest.raises(CorrectionError, match="not a range"):
        parse_steps("3-6", 10)


def test_a_correction_is_cut_into_its_stretches_each_with_the_state_it_led_to() -> None:
    episode = record_demonstrations("exp1", 1, seed=3)[0]
    record = correction_record(episode, [2, 3, 4, 10, 11])
    assert is_correction(record) and not is_correction(episode)
    assert corrected_steps(record) == [2, 3, 4, 10, 11]
    first, second = stretches(record, corrected_steps(record))
    assert first.steps == 3 and second.steps == 2
    assert np.array_equal(first.percepts, episode.percepts[2:6])
    assert first.commands == episode.commands[2:5]
    with pytest.raises(CorrectionError, match="outside"):
        correction_record(episode, [episode.steps])


def test_folding_keeps_demonstrations_and_repeats_corrected_stretches_by_weight() -> None:
    demonstrations = record_demonstrations("exp1", 3, seed=1)
    correction = correction_record(demonstrations[2], [0, 1, 2, 7, 8])
    folded = fold_corrections([*demonstrations[:2], correction], weight=3)
    assert folded.demonstrations == 2 and folded.corrections == 1 and folded.corrected_steps == 5
    assert folded.demonstration_steps == demonstrations[0].steps + demonstrations[1].steps
    assert len(folded.training) == 2 + 2 * 3  # two stretches, three times each
    assert fold_corrections([correction], weight=0).training == []
    with pytest.raises(CorrectionError, match=">= 0"):
        fold_corrections([correction], weight=-1)


def test_a_correction_bag_round_trips_with_its_marks(tmp_path: Path) -> None:
    episode = record_demonstrations("exp1", 1, seed=2)[0]
    path = write_demonstration_bag(correction_record(episode, range(4, 9)), tmp_path)
    back = read_demonstration_bag(path)
    assert is_correction(back) and corrected_steps(back) == [4, 5, 6, 7, 8]
    assert back.same_as(correction_record(episode, range(4, 9)))


def test_learn_reads_corrections_apart_and_never_the_set_apart_folders(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    if not SAMPLE.is_dir():
        pytest.skip("bags/sample is missing")
    folder = tmp_path / "go_to_ball"
    for bag in sorted(path for path in SAMPLE.iterdir() if path.is_dir())[:6]:
        shutil.copytree(bag, folder / bag.name)
    episode = record_demonstrations("exp1", 1, seed=7)[0]
    write_demonstration_bag(correction_record(episode, range(0, 6)), folder / "corrections")
    # what the person threw away or what was cut short: kept, but never learned from
    write_demonstration_bag(episode, folder / "discarded")
    (folder / "interrupted" / "half-a-bag").mkdir(parents=True)
    records, skipped = load_demonstrations([folder], read=demonstration_reader())
    assert skipped == [] and len(records) == 7 and sum(map(is_correction, records)) == 1
    output = tmp_path / "net.yaml"
    status = main(
        ["learn", str(folder), "--goals", "go_to_ball", "-o", str(output), "--correction-weight", "2"]
    )
    text = capsys.readouterr().out
    assert status == 0, text
    assert "learned from 6 demonstrations and 1 corrections (6 corrected steps, each counted 2 times)" in text
    source = load_network(output).source
    assert source["demonstrations"] == 6 and source["corrections"] == 1 and source["correction_weight"] == 2
