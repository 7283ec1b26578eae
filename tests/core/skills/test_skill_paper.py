"""The paper's two skills as shipped skill files give the protocol's percepts bit for bit."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from ebn_core.io.bags import write_demonstration_bag
from ebn_core.io.wire import command_from_twist, twist_from_command
from ebn_core.skills.action_twists import actions_of_twist, twist_of
from ebn_core.skills.bag_source import bag_steps, read_demonstration_bag
from ebn_core.skills.skill_file import load_skill, packaged_skills
from ebn_core.worlds.actions import Command
from ebn_core.worlds.episode import record_demonstrations, run_episode
from ebn_core.worlds.protocol import PERCEPT_NAMES
from ebn_core.worlds.scenarios import situation
from ebn_testing import REPO

SAMPLE_BAGS = sorted((REPO / "bags" / "sample").iterdir())


def test_the_paper_skills_are_shipped_with_the_protocol_percepts_and_actions() -> None:
    assert {"go_to_ball", "avoid_obstacle"} <= set(packaged_skills())
    for name in ("go_to_ball", "avoid_obstacle"):
        skill = load_skill(name)
        assert skill.source == name
        assert skill.percept_names == PERCEPT_NAMES
        assert skill.action_names == ("walk", "turn_left", "turn_right")
        assert skill.goals.names == (name,)
    assert load_skill("avoid_obstacle").goals.percepts == ("obstacle.distance", "obstacle.bearing")


def test_the_skill_reads_the_sample_bags_bit_identical_to_the_percept_function() -> None:
    skill = load_skill("go_to_ball")
    assert len(SAMPLE_BAGS) >= 10
    # the sample bags are experiment 1's first 30 training demonstrations (seed 1), whose percepts
    # the world computed in process with percepts_from_positions
    recorded = {d.situation.index: d for d in record_demonstrations("exp1", 30, seed=1)}
    for bag in SAMPLE_BAGS:
        demonstration = read_demonstration_bag(bag)  # the one reader: through the shipped skill
        expected = recorded[demonstration.situation.index].percepts
        _, percepts = bag_steps(skill, bag)
        assert percepts.tobytes() == expected.tobytes(), bag.name
        assert demonstration.percepts.tobytes() == expected.tobytes(), bag.name


def _walker(_percepts: np.ndarray) -> Command:
    return Command(walk=True)


@pytest.mark.parametrize("noise", [0.0, 0.1])
def test_obstacles_nearest_gap_and_its_absence_match_the_percept_function(
    tmp_path: Path, noise: float
) -> None:
    demonstrations = record_demonstrations("exp2", 3, seed=5)
    # many obstacles (ties and changes of the nearest) and noisy perception
    crowded = replace(situation("exp3", "test", 4, obstacles=10), noise_ratio=noise)
    demonstrations.append(run_episode(crowded, _walker, seed=3))
    skill = load_skill("avoid_obstacle")
    for demonstration in demonstrations:
        bag = write_demonstration_bag(demonstration, tmp_path)
        _, percepts = bag_steps(skill, bag)
        expected = demonstration.percepts  # the world's, in process: percepts_from_positions
        assert percepts.tobytes() == expected.tobytes()
        assert read_demonstration_bag(bag, skill).percepts.tobytes() == expected.tobytes()
        assert (percepts[:, 2] < 5000).any()


def test_the_skill_actions_decode_twists_as_the_wire_format_does() -> None:
    skill = load_skill("go_to_ball")
    speeds = [-2.0, -0.3, 0.0, 0.4, 1.0, 3.5, float("nan")]
    for linear in speeds:
        for angular in speeds:
            twist = {"linear.x": linear, "angular.z": angular}
            assert actions_of_twist(skill, twist) == command_from_twist(linear, angular, resources=2).actions
            one = actions_of_twist(skill, twist, {"translation": 1, "rotation": 1, "legs": 1})
            assert one == command_from_twist(linear, angular, resources=2).actions
            # a demonstration with the one resource: the action commanded furthest, walk on a tie
            single = actions_of_twist(skill, twist, one_action=True)
            assert single == command_from_twist(linear, angular, resources=1).actions, twist
    for linear, angular in ((0.5, 2.9670597283903604 / 2), (0.5, -2.9670597283903604 / 2), (0.4, 1.5)):
        twist = {"linear.x": linear, "angular.z": angular}
        assert (
            actions_of_twist(skill, twist, one_action=True)
            == command_from_twist(linear, angular, resources=1).actions
        )
    for command in (Command(True, 0), Command(False, 1), Command(True, -1), Command()):
        twist = twist_of(skill, command.actions)
        assert (twist["linear.x"], twist["angular.z"]) == twist_from_command(command)
