"""The report's striker sections (experiments 5-7): figure, every point, paired comparisons, goals."""

from __future__ import annotations

from pathlib import Path

import pytest

from ebn_core.experiments.plan import Job, Settings
from ebn_core.experiments.runner import run_jobs, write_results
from ebn_core.report import load_results, write_report
from ebn_core.report.striker import STRIKER_SECTIONS, striker_goal_rows

QUICK = Settings(seeds=1, tests=2, quick=True)
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def striker_results(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The teachers of experiments 5-7 and exp. 5's trivial network from 30 demonstrations (its fit
    takes ~2 s), in the layout ebn experiment writes."""
    folder = tmp_path_factory.mktemp("striker_results")
    jobs = [Job("exp5", "teacher", 0, 1), Job("exp5", "teacher-2", 0, 1), Job("exp5", "trivial", 30, 1)]
    jobs += [Job("exp6", "teacher", 0, 1), Job("exp7", "teacher", 0, 1)]
    write_results(run_jobs(jobs, QUICK, processes=1), QUICK, folder, metadata={"experiments": ["test"]})
    return folder


def test_each_striker_experiment_gets_its_section_table_and_figure(
    striker_results: Path, tmp_path: Path
) -> None:
    output = write_report(striker_results, tmp_path / "results.md", tmp_path / "figures")
    text = output.read_text()
    for name, section in STRIKER_SECTIONS.items():
        assert f"## {section.title} ({name}" in text
        figure = tmp_path / "figures" / f"{name}_success.png"
        assert figure.read_bytes()[:8] == PNG_MAGIC and f"figures/{name}_success.png" in text
    # exp6 and exp7 list their conditions; every rate carries its Wilson interval
    for condition in ("3 obstacles", "5 obstacles", "noise 0", "noise 0.15"):
        assert f"| {condition} |" in text
    exp5 = text[text.index("## Experiment 5") : text.index("## Experiment 6")]
    assert "teacher, 2 resources" in exp5 and "% [" in exp5
    assert "2 test situations per point and seed" in exp5
    # the trivial network is a row of exp. 5's table, with its size (thousands of modules)
    lines = exp5.splitlines()
    row = next(line for line in lines if line.startswith("| trivial network, F&I |"))
    header = next(line for line in lines if line.startswith("| behaviour |"))
    cells = [cell.strip() for cell in row.split("|")]
    modules = [cell.strip() for cell in header.split("|")].index("modules")
    assert "| 30 |" in row and float(cells[modules].replace(",", "")) > 1000


def test_paired_comparisons_pair_the_teachers_on_the_same_situations(striker_results: Path) -> None:
    from ebn_core.report.striker import paired_comparisons

    found = load_results(striker_results)
    lines = paired_comparisons("exp5", found["exp5"], STRIKER_SECTIONS["exp5"])
    assert lines == []  # exp5's pairs need learned behaviours, none ran here
    section = STRIKER_SECTIONS["exp5"].__class__("t", pairs=(("teacher-2", "teacher"),))
    lines = paired_comparisons("exp5", found["exp5"], section)
    assert any("of 2, p" in line for line in lines)  # 2 paired episodes


def test_the_striker_goals_are_reported_even_when_their_behaviour_did_not_run(striker_results: Path) -> None:
    rows = striker_goal_rows(load_results(striker_results))
    assert [row[0] for row in rows] == [goal.text for s in STRIKER_SECTIONS.values() for goal in s.goals]
    assert all(row[3] == "–" for row in rows)  # no EBN ran: not met, not failed
    assert all(row[2].startswith("≥ ") for row in rows)
