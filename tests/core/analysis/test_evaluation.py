"""A run against the sim as a success rate with its Wilson interval, printed and written beside it."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from ebn_core.analysis.evaluation import Evaluation, EvaluationError, evaluate_results, evaluation_path
from ebn_core.analysis.statistics import wilson_interval
from ebn_core.cli import main


def _results(path: Path, outcomes: list[str]) -> Path:
    lines = [
        json.dumps({"experiment": "exp1", "split": "test", "outcome": outcome, "steps": 20 + k})
        for k, outcome in enumerate(outcomes)
    ]
    path.write_text("\n".join(lines) + "\n")
    return path


def test_the_evaluation_counts_outcomes_and_gives_the_wilson_interval(tmp_path: Path) -> None:
    evaluation = evaluate_results(_results(tmp_path / "r.jsonl", ["success"] * 8 + ["timeout", "collision"]))
    assert (evaluation.successes, evaluation.episodes) == (8, 10)
    assert evaluation.interval == wilson_interval(8, 10)
    low, high = wilson_interval(8, 10)
    assert evaluation.text() == (
        f"exp1 test: success 8/10 = 80.0 % [{100 * low:.1f}-{100 * high:.1f} %, 95 % Wilson] "
        "(collision 1, timeout 1; mean 24.5 steps)"
    )


def test_ebn_evaluate_prints_it_and_writes_it_beside_the_network(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    results = _results(tmp_path / "r.jsonl", ["success", "success", "timeout"])
    network = tmp_path / "networks" / "go_to_ball.yaml"
    network.parent.mkdir()
    network.write_text("format: ebn-network\n")
    assert main(["evaluate", str(results), "--network", str(network)]) == 0
    out = capsys.readouterr().out
    assert "success 2/3 = 66.7 %" in out and "go_to_ball.evaluation.json" in out
    written = json.loads(evaluation_path(network).read_text())
    assert written["successes"] == 2 and written["episodes"] == 3 and written["network"] == str(network)
    assert evaluation_path(network) == tmp_path / "networks" / "go_to_ball.evaluation.json"


def test_a_bad_results_file_is_named_with_its_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bad = tmp_path / "bad.jsonl"
    bad.write_text('{"outcome": "success"}\nnot json\n')
    with pytest.raises(EvaluationError, match=r"bad.jsonl:2: not a JSON line"):
        evaluate_results(bad)
    assert main(["evaluate", str(tmp_path / "missing.jsonl")]) == 1
    assert "missing.jsonl" in capsys.readouterr().err
    empty = tmp_path / "empty.jsonl"
    empty.write_text("")
    with pytest.raises(EvaluationError, match="no finished episode"):
        evaluate_results(empty)
    assert Evaluation.of([]).episodes == 0
