"""The report's person-teacher section: four runs side by side, paired, with the estimate's counts."""

from __future__ import annotations

from pathlib import Path

import pytest

from ebn_core.cli import main
from ebn_core.experiments.plan import Job, Settings
from ebn_core.experiments.runner import run_jobs, write_results
from ebn_core.report import ReportError
from ebn_core.report.person import PERSON_RUNS, estimate_counts, load_person_runs

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
REACTIONS = (
    "experiment,variant,training_size,training_seed,"
    "reaction_demonstrations,reaction_correct,reaction_folder\n"
)


@pytest.fixture(scope="module")
def person_folder(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The four runs of the teacher alone (no learning): scripted twice, the person teacher twice."""
    folder = tmp_path_factory.mktemp("person")
    jobs = [Job("exp1", "teacher", 0, seed) for seed in (1, 2)]
    for run in PERSON_RUNS:
        teacher, reaction = run.split("-")
        settings = Settings(
            seeds=2, tests=5, quick=True, teacher=teacher, reaction="0" if reaction == "reaction0" else "auto"
        )
        write_results(run_jobs(jobs, settings, processes=1), settings, folder / run, metadata={})
    # what a learned variant adds: one row per job (two variants of one training set count once)
    (folder / "person-auto" / "exp1" / "reactions.csv").write_text(
        REACTIONS
        + "exp1,ebn-expert-1,90,1,90,88,2\nexp1,ebn-mdlp-1,90,1,90,88,2\nexp1,ebn-expert-1,90,2,90,81,2\n"
    )
    (folder / "scripted-auto" / "exp1" / "reactions.csv").write_text(
        REACTIONS + "exp1,ebn-expert-1,90,1,90,90,0\nexp1,ebn-expert-1,90,2,90,90,0\n"
    )
    return folder


def test_the_section_sets_the_four_runs_side_by_side(person_folder: Path, tmp_path: Path) -> None:
    results = person_folder / "scripted-reaction0"
    output = tmp_path / "docs" / "results.md"
    args = ["report", str(results), "-o", str(output), "--person", str(person_folder)]
    assert main(args) == 0
    text = output.read_text()
    section = text[text.index("## The person teacher") : text.index("## Why episodes fail")]
    assert (
        "| behaviour | scripted, as recorded | scripted, estimate | person, as recorded | person, estimate |"
        in (section)
    )
    row = next(line for line in section.splitlines() if line.startswith("| exp1 teacher"))
    assert row.count("%") >= 4 and " of 10, p " in row  # 2 seeds x 5 situations, paired
    # the teacher answers late only in the person runs: the scripted runs' rows are the same rows
    assert "exp1's rows with the estimate = as recorded | 0 of 10 rows differ | 0 | yes" in section
    assert "169 of 180 demonstrations (93.9 %) | ≥ 90 % | yes" in section  # seed 1 once, seed 2
    assert "180 of 180 demonstrations (100.0 %) | ≥ 99 % | yes" in section
    assert (tmp_path / "docs" / "figures" / "person_teacher.png").read_bytes().startswith(PNG_MAGIC)


def test_estimates_count_each_training_set_once_and_missing_runs_are_named(
    person_folder: Path, tmp_path: Path
) -> None:
    runs = load_person_runs(person_folder)
    assert estimate_counts(runs.reactions["person-auto"]["exp1"]) == (169, 180)
    with pytest.raises(ReportError, match="scripted-auto: missing"):
        (tmp_path / "scripted-reaction0").mkdir()
        load_person_runs(tmp_path)
