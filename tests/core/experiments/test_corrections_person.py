"""The corrections study with the person teacher: a corrector that sees d steps late, in the striker world."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from ebn_core.cli import main
from ebn_core.experiments.corrections import (
    CORRECTIONS,
    FIGURE_FILE,
    FRESH,
    STRIKER_WORLD,
    StudySettings,
    format_summary,
    plot_summary,
    run_study,
    study_world,
)
from ebn_core.teaching.corrector import StrikerCorrector
from ebn_core.worlds.actions import IDLE
from ebn_core.worlds.demonstration import Pose
from ebn_core.worlds.striker.teacher import StrikerTeacher
from ebn_core.worlds.teacher import REACTION_STEPS_KEY, PersonTeacher


@pytest.mark.parametrize("reaction", [2, 3])
def test_the_person_corrector_answers_what_it_saw_d_steps_before(reaction: int) -> None:
    world = study_world(StudySettings(world=STRIKER_WORLD))
    (situation,) = world.training(0, 1)
    person = PersonTeacher(StrikerTeacher(seed=7, skill=situation.skill), reaction=reaction)
    corrector = StrikerCorrector(person)
    watched = world.watch(situation, lambda _: IDLE, corrector)  # the robot stands: it takes over
    steps = watched.corrected.get("striker", [])
    assert watched.takeovers >= 1 and steps
    assert watched.episode.metadata[REACTION_STEPS_KEY] == str(reaction)
    # the same scripted teacher, answering the recorded percepts and poses of d steps before
    alone = StrikerTeacher(seed=7, skill=situation.skill)
    alone.reset(situation)
    episode = watched.episode
    answers = []
    for step in steps:
        seen = max(0, step - reaction)
        x, y, heading = episode.poses[seen]
        answers.append(alone(episode.percepts[seen], pose=Pose(float(x), float(y), float(heading))))
    assert [episode.commands[step] for step in steps] == answers
    # and not the answers to the very state (the robot moves while it drives)
    now = StrikerTeacher(seed=7, skill=situation.skill)
    now.reset(situation)
    immediate = [
        now(episode.percepts[step], pose=Pose(*(float(v) for v in episode.poses[step]))) for step in steps
    ]
    assert immediate != answers


def test_the_corrector_sees_as_late_as_its_teacher_reacts() -> None:
    scripted = StrikerCorrector(StrikerTeacher(seed=3))
    scripted.reset()
    assert scripted.reaction_steps == 0
    person = StrikerCorrector(PersonTeacher(StrikerTeacher(seed=3)))
    person.reset()
    assert person.reaction_steps in (2, 3)  # the striker world's d, drawn at the reset


@pytest.mark.slow  # ~3 s on a quiet machine: three striker fits, eight short episodes
def test_a_tiny_person_teacher_study_in_the_striker_world(tmp_path: Path) -> None:
    settings = StudySettings(
        world=STRIKER_WORLD, teacher="person", seeds=(1,), rounds=1, per_round=1, tests=2, base_go=2
    )
    summary = run_study(settings, tmp_path, progress=lambda _: None)
    assert summary["settings"]["teacher"] == "person" and summary["settings"]["behaviour"] == "ebn"
    first = summary["rounds"][1]
    assert first[CORRECTIONS]["recorded_steps_mean"] < first[FRESH]["recorded_steps_mean"]
    rows = json.loads((tmp_path / "rows.json").read_text())
    assert {row["arm"] for row in rows} == {CORRECTIONS, FRESH}
    # every failed test episode has one of the experiments' failure classes
    for entry in summary["rounds"]:
        for arm in (CORRECTIONS, FRESH):
            failed = round((1 - entry[arm]["success"]) * 2)
            assert sum(entry[arm]["failures"].values()) == failed
    assert {"stays_from", "significantly_below"} <= set(summary["goal"])
    text = format_summary(summary)
    assert "teacher person" in text and "driver ebn" in text and "failures (pooled" in text
    plot_summary(summary, tmp_path / FIGURE_FILE)
    assert (tmp_path / FIGURE_FILE).stat().st_size > 1000


def test_the_person_teacher_gives_the_base_and_the_fresh_demonstrations_their_d() -> None:
    world = study_world(StudySettings(world=STRIKER_WORLD, teacher="person", base_go=2))
    base = world.base(1)["striker"]
    assert [d.metadata[REACTION_STEPS_KEY] in ("2", "3") for d in base] == [True, True]
    (situation,) = world.training(0, 1)
    fresh = world.fresh(situation, 1)
    assert fresh.metadata[REACTION_STEPS_KEY] in ("2", "3")
    assert isinstance(world.corrector(1, situation).teacher, PersonTeacher)


def test_bad_options_are_one_line_and_status_2(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["corrections", "--world", "exp3", "--teacher", "person"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--teacher person" in err[0]
    assert main(["corrections", "--tests", "0"]) == 2
    with pytest.raises(ValueError, match="teacher must be one of"):
        StudySettings(teacher="robot")


def test_correction_stretches_keep_the_steps_before_them_as_ebn_learn_does() -> None:
    from ebn_core.learning.reaction import MAX_STEPS

    assert StudySettings(reaction="0").context_steps() == 0
    assert StudySettings(reaction="auto").context_steps() == MAX_STEPS
    assert StudySettings(reaction="3").context_steps() == 3


def test_a_striker_corrector_that_shows_the_push_hands_back_after_walks_in_a_row() -> None:
    from ebn_core.teaching.corrector import StrikerCorrectionRule

    with pytest.raises(ValueError, match="settle_walks"):
        StrikerCorrectionRule(settle_walks=-1)
    rule = StrikerCorrectionRule(settle_walks=10)
    world = study_world(StudySettings(world=STRIKER_WORLD, striker_rule=rule))
    (situation,) = world.training(0, 1)
    watched = world.watch(situation, lambda _: IDLE, world.corrector(1, situation))
    steps = watched.corrected.get("striker", [])
    runs: list[list[int]] = []
    for step in steps:
        if runs and step == runs[-1][-1] + 1:
            runs[-1].append(step)
        else:
            runs.append([step])
    handed_back = [
        run for run in runs if len(run) < rule.max_hold_steps and run[-1] + 1 < watched.episode.steps
    ]
    assert handed_back, "the corrector never handed back before its limit"
    for run in handed_back:  # it let go only after 10 walks in a row
        assert all(watched.episode.commands[step].walk for step in run[-rule.settle_walks :])
