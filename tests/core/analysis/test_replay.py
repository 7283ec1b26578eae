"""Replaying demonstrations through a network: agreement, confusion matrix, plot, command."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from ebn_core.analysis.replay import plot_replay, replay
from ebn_core.cli import main
from ebn_core.ebn.network_file import save_network
from ebn_core.learning.learner import Learner
from ebn_core.worlds.episode import record_demonstrations
from ebn_testing import REPO


def test_replay_agrees_with_the_teacher_on_most_steps_and_counts_every_step() -> None:
    demonstrations = record_demonstrations("exp1", 20, seed=8)
    network = Learner("go_to_ball").fit(demonstrations).network
    report = replay(network, demonstrations[:5])
    assert report.steps == sum(d.steps for d in demonstrations[:5])
    assert int(report.confusion.sum()) == report.steps
    assert int(np.trace(report.confusion)) == sum(r.agreements for r in report.replays)
    # The teacher errs on about a fifth of the steps; the network follows its intention.
    assert 0.7 < report.agreement < 1.0
    first = report.replays[0]
    assert first.activation.shape == (first.steps, len(network.modules))
    assert all(len(ran) == 1 for ran in first.ran)  # one resource: one module per step
    data = report.to_json()
    assert data["confusion"]["labels"][0] == "walk"


def test_state_is_carried_between_steps() -> None:
    demonstrations = record_demonstrations("exp1", 10, seed=9)
    network = Learner("go_to_ball").fit(demonstrations).network
    trace = replay(network, demonstrations[:1]).replays[0]
    # Activation builds up over the first steps (inertia beta) rather than restarting each step.
    peak = trace.activation.max(axis=1)
    assert peak[2] > peak[0]


def test_plot_is_written(tmp_path: Path) -> None:
    demonstrations = record_demonstrations("exp1", 10, seed=9)
    network = Learner("go_to_ball").fit(demonstrations).network
    path = tmp_path / "replay.png"
    plot_replay(replay(network, demonstrations[:1]).replays[0], path)
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_ebn_replay_on_sample_bags(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    sample = REPO / "bags" / "sample"
    if not sample.is_dir():
        pytest.skip("bags/sample is missing")
    network = Learner("go_to_ball").fit(record_demonstrations("exp1", 30, seed=1)).network
    save_network(network, tmp_path / "net.yaml")
    bags = sorted(str(path) for path in sample.iterdir() if path.is_dir())[:3]
    plot = tmp_path / "out.png"
    assert (
        main(["replay", *bags, "--network", str(tmp_path / "net.yaml"), "--plot", str(plot), "--json"]) == 0
    )
    data = json.loads(capsys.readouterr().out)
    assert len(data["demonstrations"]) == 3 and 0.5 < data["agreement"] <= 1.0
    assert plot.exists()
    assert main(["replay", str(tmp_path), "--network", str(tmp_path / "missing.yaml")]) == 1
