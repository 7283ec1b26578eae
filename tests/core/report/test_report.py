"""The report: tables and figures from a results folder, paired comparisons, clear errors."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from ebn_core.cli import main
from ebn_core.experiments.plan import Job, Settings
from ebn_core.experiments.points import ResultPoint
from ebn_core.experiments.runner import run_jobs, write_results
from ebn_core.report import ExperimentResults, ReportError, compare, load_results, rate_text, write_report
from ebn_core.report.tables import BEHAVIOUR, DEMONSTRATIONS, MODULES, SUCCESS, PointRow, point_table, versus

QUICK = Settings(seeds=2, tests=6, quick=True)
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def results_folder(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Results of cheap behaviours only (no learning), in the layout ebn experiment writes."""
    folder = tmp_path_factory.mktemp("results")
    jobs = [Job("exp1", "teacher", 0, seed) for seed in (1, 2)]
    jobs += [Job("exp1", "knn", 30, seed) for seed in (1, 2)]
    jobs += [Job("exp3", "chaser", 0, seed) for seed in (1, 2)]
    jobs += [Job("exp3", "teacher", 0, seed) for seed in (1, 2)]
    jobs += [Job("exp4", "knn", 90, seed) for seed in (1, 2)]
    write_results(run_jobs(jobs, QUICK, processes=1), QUICK, folder, metadata={"experiments": ["test"]})
    return folder


def test_report_has_every_section_and_figure(results_folder: Path, tmp_path: Path) -> None:
    output = write_report(results_folder, tmp_path / "docs" / "results.md", tmp_path / "docs" / "figures")
    text = output.read_text()
    for heading in (
        "## Headline",
        "## Experiment 1",
        "## Experiment 3",
        "## Experiment 4",
        "## Why episodes fail",
    ):
        assert heading in text
    assert "46 %" in text  # the paper's exp3 number without avoidance sits beside ours
    assert "kNN cloning" in text and "straight walker" in text
    figures = sorted(path.name for path in (tmp_path / "docs" / "figures").glob("*.png"))
    assert {"exp1_success.png", "exp3_success.png", "exp4_noise.png"} <= set(figures)
    assert any(name.startswith("failure_collision") for name in figures)
    for name in figures:
        assert (tmp_path / "docs" / "figures" / name).read_bytes()[:8] == PNG_MAGIC
        assert f"figures/{name}" in text


def test_rates_carry_interval_and_seed_range(results_folder: Path) -> None:
    exp1 = load_results(results_folder)["exp1"]
    point = exp1.point("knn", 30)
    assert point is not None
    text = rate_text(point)
    assert "%" in text and "[" in text and "(" in text
    assert point.trials == 2 * QUICK.tests


def _results(rows: list[tuple[str, str, str, bool]]) -> ExperimentResults:
    return ExperimentResults(
        "exp1",
        {"points": []},
        [
            {
                "variant": v,
                "training_size": "90",
                "training_seed": seed,
                "situation": situation,
                "condition": "",
                "success": "1" if success else "0",
            }
            for v, seed, situation, success in rows
        ],
    )


def test_comparison_pairs_episodes_by_seed_and_situation() -> None:
    rows = []
    for index in range(12):
        rows.append(("ebn", "1", f"s{index}", True))
        rows.append(("tree", "1", f"s{index}", index < 2))
    rows.append(("ebn", "2", "s0", True))  # unpaired: the tree has no seed 2
    comparison = compare(_results(rows), ("ebn", 90), ("tree", 90))
    assert comparison is not None
    assert (comparison.only_a, comparison.only_b, comparison.pairs) == (10, 0, 12)
    assert comparison.a_better and comparison.verdict() == "a better"
    reverse = compare(_results(rows), ("tree", 90), ("ebn", 90))
    assert reverse is not None and reverse.verdict() == "b better"


def test_missing_results_are_a_one_line_error(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(ReportError, match="no such results folder"):
        load_results(tmp_path / "nothing")
    (tmp_path / "empty").mkdir()
    assert main(["report", str(tmp_path / "empty"), "-o", str(tmp_path / "r.md")]) == 1
    error = capsys.readouterr().err
    assert error.startswith("ebn report:") and error.count("\n") == 1


def test_an_existing_report_or_its_figures_are_kept_without_force(
    results_folder: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    output, figures = tmp_path / "docs" / "results.md", tmp_path / "docs" / "figures"
    figures.mkdir(parents=True)
    (figures / "exp1_success.png").write_bytes(b"the shipped figure")
    assert main(["report", str(results_folder), "-o", str(output)]) == 1
    error = capsys.readouterr().err
    assert error.startswith("ebn report:") and error.count("\n") == 1 and "--force" in error
    assert not output.exists() and (figures / "exp1_success.png").read_bytes() == b"the shipped figure"
    output.write_text("the shipped report")
    assert main(["report", str(results_folder), "-o", str(output), "--figures", str(tmp_path / "new")]) == 1
    assert str(output) in capsys.readouterr().err and output.read_text() == "the shipped report"
    assert main(["report", str(results_folder), "-o", str(output), "--force"]) == 0
    assert output.read_text().startswith("#")
    assert (figures / "exp1_success.png").read_bytes()[:8] == PNG_MAGIC


def test_points_read_back_as_the_runner_wrote_them(results_folder: Path) -> None:
    summary = json.loads((results_folder / "exp1" / "summary.json").read_text())
    points = load_results(results_folder)["exp1"].points
    assert [point.to_json() for point in points] == summary["points"]
    knn = next(point for point in points if point.variant == "knn")
    assert (knn.training_size, knn.seeds, knn.trials) == (30, (1, 2), 2 * QUICK.tests)
    assert knn.key == ("exp1", "knn", 30, "")


def test_a_malformed_point_is_one_line_naming_the_file_and_field(
    results_folder: Path, tmp_path: Path
) -> None:
    broken = tmp_path / "results"
    shutil.copytree(results_folder, broken)
    path = broken / "exp1" / "summary.json"
    summary = json.loads(path.read_text())
    del summary["points"][0]["wilson_low"]
    summary["points"][1]["trials"] = "many"
    path.write_text(json.dumps(summary))
    with pytest.raises(ReportError, match=r"exp1/summary.json: a point has no 'wilson_low'"):
        load_results(broken)
    del summary["points"][0]
    path.write_text(json.dumps(summary))
    with pytest.raises(ReportError, match=r"'trials' is not of type int: 'many'"):
        load_results(broken)


def test_every_per_behaviour_table_comes_from_one_builder() -> None:
    point = ResultPoint.from_json(
        {
            "experiment": "exp1",
            "variant": "knn",
            "label": "kNN cloning",
            "training_size": 30,
            "condition": "",
            "seeds": [1],
            "successes_per_seed": [9],
            "tests_per_seed": [10],
            "successes": 9,
            "trials": 10,
            "rate": 0.9,
            "rate_min": 0.9,
            "rate_max": 0.9,
            "wilson_low": 0.6,
            "wilson_high": 0.98,
            "mean_steps_success": 31.5,
            "failures": {"collision": 1},
            "modules": float("nan"),
            "propositions": float("nan"),
            "links": float("nan"),
            "learn_time_s": 0.25,
            "decision_time_us": 12.0,
            "decisions": 300.0,
        }
    )
    columns = [BEHAVIOUR, DEMONSTRATIONS, SUCCESS, MODULES, versus("vs")]
    lines = point_table([point, PointRow(point, ("3 vs 1 of 10",))], columns)
    assert lines == [
        "| behaviour | demos | success | modules | vs |",
        "|---|---|---|---|---|",
        "| kNN cloning | 30 | 90.0 % [60.0–98.0] | – | – |",
        "| kNN cloning | 30 | 90.0 % [60.0–98.0] | – | 3 vs 1 of 10 |",
        "",
    ]


def test_an_interrupted_run_is_marked_incomplete_in_the_report(results_folder: Path, tmp_path: Path) -> None:
    folder = tmp_path / "results"
    shutil.copytree(results_folder, folder)
    path = folder / "exp1" / "summary.json"
    summary = json.loads(path.read_text())
    summary["metadata"]["interrupted"] = "SIGINT after 3 of 57 jobs"
    path.write_text(json.dumps(summary))
    text = write_report(folder, tmp_path / "r.md", tmp_path / "figures").read_text()
    assert "**Interrupted (SIGINT after 3 of 57 jobs): incomplete.**" in text
