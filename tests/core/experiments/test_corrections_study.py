"""The corrections study: corrected episodes under twist_mux arbitration, and a small study's summary."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from ebn_core.ebn.policy import NetworkPolicy
from ebn_core.experiments.behaviours import demonstrations
from ebn_core.experiments.corrections import (
    CORRECTIONS,
    FRESH,
    StudySettings,
    combined_network,
    format_summary,
    run_corrected_episode,
    run_study,
    skills_of_step,
)
from ebn_core.experiments.plan import Settings
from ebn_core.teaching.corrector import CorrectionRule, ScriptedCorrector
from ebn_core.worlds.actions import Command
from ebn_core.worlds.episode import run_episode
from ebn_core.worlds.scenarios import situations
from ebn_core.worlds.teacher import Teacher


def _weak_network() -> NetworkPolicy:
    go = demonstrations("exp1", 5, 2, 1, Settings())
    avoid = demonstrations("exp2", 5, 2, 1, Settings())
    return NetworkPolicy(combined_network(go, avoid, weight=1, seed=2))


def test_a_corrector_that_never_takes_over_leaves_the_network_episode_as_it_was() -> None:
    situation = situations("exp3", "train", count=1)[0]
    never = CorrectionRule(danger_gap_mm=-1.0, stall_steps=10_000)
    watched = run_corrected_episode(
        situation, _weak_network(), ScriptedCorrector(Teacher(seed=1, skill="both"), never)
    )
    alone = run_episode(situation, _weak_network())
    assert watched.takeovers == 0 and not any(watched.corrected.values())
    assert watched.episode.commands == alone.commands and watched.episode.outcome == alone.outcome


def test_corrected_steps_are_the_ones_the_corrector_drove() -> None:
    network = _weak_network()
    found = False
    for situation in situations("exp3", "train", count=6):
        watched = run_corrected_episode(situation, network, ScriptedCorrector(Teacher(seed=5, skill="both")))
        steps = sorted({step for skill_steps in watched.corrected.values() for step in skill_steps})
        if steps:
            found = True
            assert watched.takeovers >= 1
            assert all(0 <= step < watched.episode.steps for step in steps)
    assert found, "the weak network never went wrong in six situations: the rule never fired"


def test_steps_go_to_the_network_of_the_rule_that_chose_them() -> None:
    avoid_turn = np.array([2000.0, 0.0, 200.0, 20.0])
    assert skills_of_step(avoid_turn, Command(turn=-1)) == ("avoid_obstacle",)
    assert skills_of_step(np.array([2000.0, 0.0, 400.0, 80.0]), Command(walk=True)) == (
        "go_to_ball",
        "avoid_obstacle",
    )
    assert skills_of_step(np.array([2000.0, 40.0, 5000.0, 0.0]), Command(turn=1)) == ("go_to_ball",)


def test_a_small_study_writes_both_arms_per_round_with_paired_tests(tmp_path: Path) -> None:
    settings = StudySettings(seeds=(1,), rounds=2, per_round=3, tests=8)
    summary = run_study(settings, tmp_path, progress=lambda _: None)
    assert [entry["round"] for entry in summary["rounds"]] == [0, 1, 2]
    first = summary["rounds"][1]
    assert 0 < first[CORRECTIONS]["recorded_steps_mean"] < first[FRESH]["recorded_steps_mean"]
    assert 0.0 <= first["mid_p"] <= 1.0
    assert json.loads((tmp_path / "summary.json").read_text())["goal"] == summary["goal"]
    assert "round | corrections" in format_summary(summary)


def test_in_the_striker_world_the_corrector_takes_over_a_robot_that_stands_and_hands_back() -> None:
    from ebn_core.experiments.corrections import STRIKER_WORLD, StudySettings, study_world
    from ebn_core.teaching.corrector import StrikerCorrector
    from ebn_core.worlds.actions import IDLE

    world = study_world(StudySettings(world=STRIKER_WORLD))
    (situation,) = world.training(0, 1)
    corrector = world.corrector(1, situation)
    assert isinstance(corrector, StrikerCorrector)
    watched = world.watch(situation, lambda _: IDLE, corrector)
    steps = watched.corrected.get("striker", [])
    assert watched.takeovers >= 1 and set(watched.reasons) == {"no progress"}
    rule = corrector.rule
    assert steps and steps[0] == rule.stall_steps  # after a window without progress
    # it drove at most max_hold_steps at a time, and the robot stood still whenever it did not
    runs = [[steps[0]]]
    for step in steps[1:]:
        if step == runs[-1][-1] + 1:
            runs[-1].append(step)
        else:
            runs.append([step])
    assert all(len(run) <= rule.max_hold_steps for run in runs)
    driven = set(steps)
    assert all(watched.episode.commands[k].is_idle for k in range(watched.episode.steps) if k not in driven)
    assert watched.episode.percept_names == ("ball.distance", "ball.bearing", "goal.distance", "goal.bearing")


def test_the_diagnosis_crosses_the_arms_networks_and_describes_the_corrector() -> None:
    from ebn_core.experiments.corrections_diagnosis import diagnose_seed

    rows = diagnose_seed(1, StudySettings(seeds=(1,), rounds=1, per_round=2, tests=2))
    base, first = rows
    assert base["round"] == 0 and "go_c_avoid_f" not in base
    assert 0.0 <= first["go_c_avoid_f"] <= 1.0 and 0.0 <= first["go_f_avoid_c"] <= 1.0
    assert first["corrections"]["modules"] >= 1 and first["fresh"]["go_to_ball_records"] >= 5
    assert first["corrector"]["stretches"] == sum(first["corrector"]["reasons"].values())
