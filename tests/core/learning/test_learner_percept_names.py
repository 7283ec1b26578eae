"""The learner reads each demonstration's own percept names (a world other than the paper's)."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from ebn_core.ebn.network_file import load_network, save_network
from ebn_core.ebn.policy import NetworkPolicy
from ebn_core.learning.learner import Learner, LearnError
from ebn_core.learning.tree import TreePolicy, load_tree, save_tree
from ebn_core.skills.skill_file import load_skill
from ebn_core.worlds.actions import Command
from ebn_core.worlds.demonstration import Demonstration, Pose, Situation
from ebn_core.worlds.striker.protocol import STRIKER

SKILL = load_skill("striker")
STRIKER_PERCEPTS = SKILL.percept_names  # the four read ones and the derived ones (goal_ball.angle, P's)

LEFT, RIGHT, WALK = Command(turn=1), Command(turn=-1), Command(walk=True)


def _demonstration(index: int, names: tuple[str, ...] = STRIKER_PERCEPTS) -> Demonstration:
    # A synthetic striker-like rule on the goal's bearing alone: turn toward the goal, walk when it is ahead.
    rng = np.random.default_rng(index)
    rows = np.column_stack(
        [
            rng.uniform(300, 3000, 41),
            rng.uniform(-90, 90, 41),
            rng.uniform(500, 8000, 41),
            rng.uniform(-90, 90, 41),
            *(rng.uniform(-180, 180, 41) for _ in names[4:]),
        ]
    )
    goal = rows[:, names.index("goal.bearing")] if "goal.bearing" in names else rows[:, 3]
    commands = tuple(LEFT if g > 15 else RIGHT if g < -15 else WALK for g in goal[:-1])
    situation = Situation("exp5", "train", index, 0, Pose(0.0, 0.0, 0.0), (1000.0, 0.0), (), STRIKER, 600)
    return Demonstration(
        situation, STRIKER, index, rows, commands, np.zeros((41, 3)), "success", percept_names=names
    )


def test_a_network_learned_on_the_strikers_percepts_reads_them_by_name(tmp_path: Path) -> None:
    # the striker's goals, with every percept split (the shipped file leaves goal.bearing unsplit)
    goals = dataclasses.replace(SKILL.goals, percepts=STRIKER_PERCEPTS)
    result = Learner(goals=goals, discretization="mdlp", method="tree", seed=1, skill=SKILL).fit(
        [_demonstration(i) for i in range(20)]
    )
    assert result.network.percept_names == STRIKER_PERCEPTS
    split = {p.membership.percept for p in result.network.propositions if p.membership}
    assert "goal.bearing" in split
    assert result.tree is not None
    tree = TreePolicy(result.tree)
    rest = [0.0] * (len(STRIKER_PERCEPTS) - 4)
    assert tree(np.array([1000.0, 0.0, 4000.0, 60.0, *rest])) == LEFT
    assert tree(np.array([1000.0, 0.0, 4000.0, -60.0, *rest])) == RIGHT
    # the files keep the names, and a loaded network reads the same columns
    save_network(result.network, tmp_path / "n.yaml")
    loaded = load_network(tmp_path / "n.yaml")
    assert loaded.percept_names == STRIKER_PERCEPTS
    assert "percepts:" in (tmp_path / "n.yaml").read_text()
    policy = NetworkPolicy(loaded)
    assert policy(np.array([1000.0, 0.0, 4000.0, 60.0, *rest])) is not None
    save_tree(result.tree, tmp_path / "t.json")
    assert load_tree(tmp_path / "t.json").percept_names == STRIKER_PERCEPTS


def test_demonstrations_with_different_percepts_are_refused_in_one_line() -> None:
    other = dataclasses.replace(
        _demonstration(1),
        percept_names=("ball.distance", "ball.bearing", "obstacle.distance", "obstacle.bearing", *"xyz"),
    )
    with pytest.raises(LearnError, match="different percepts"):
        Learner(goals="go_to_ball", discretization="mdlp").fit([_demonstration(0), other])
