"""Experiment 6's combined network (the striker + its avoidance skill, ``ebn combine``) acts.

Two hand-picked situations, a network learned from a few demonstrations of each skill. Before
these tests the combined network ran with the avoidance network's Pi (the paper's delta 0.8,
theta 0.6): the striker's modules stayed below threshold and the robot stood still (every
episode of ``ebn experiment exp6 --quick`` a ``timeout stuck``); and the avoidance goal was relevant
whenever an obstacle was close, also behind the robot, where its turn modules spun it on the spot.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from ebn_core.cli import main
from ebn_core.ebn.network import Network
from ebn_core.ebn.network_file import load_network, save_network
from ebn_core.experiments import striker
from ebn_core.worlds.demonstration import Pose, Situation
from ebn_core.worlds.striker.episode import run_striker_episode
from ebn_core.worlds.striker.percepts import percept_names

STEPS = 100


@pytest.fixture(scope="module")
def parts() -> tuple[Network, Network]:
    striker_fit, _, _ = striker._learn("striker", "tree", "mdlp", 1, 12, 1)
    avoid_fit, _, _ = striker._learn(striker.AVOID_SKILL, "tree", "mdlp", 1, 20, 1)
    return striker_fit.network, avoid_fit.network


@pytest.fixture(scope="module")
def combined(parts: tuple[Network, Network]) -> striker.ByName:
    return striker.combined_policy(striker.combined_network(*parts), percept_names(True))


def test_ebn_combine_with_the_shipped_exp6_tuning_writes_the_experiments_network(
    parts: tuple[Network, Network], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    first, second = tmp_path / "striker.yaml", tmp_path / "avoid.yaml"
    save_network(parts[0], first)
    save_network(parts[1], second)
    importance = ",".join(f"{k}={v}" for k, v in striker.COMBINED_IMPORTANCE.items())
    out = tmp_path / "both.yaml"
    arguments = [str(first), str(second), "--importance", importance, "--tuning", "exp6", "-o", str(out)]
    assert main(["combine", *arguments]) == 0
    capsys.readouterr()
    built, expected = load_network(out), striker.combined_network(*parts)
    assert built.propositions == expected.propositions and built.goals == expected.goals
    assert built.modules == expected.modules and built.parameters == expected.parameters
    assert built.parameters.delta == 0.1 and built.parameters.beta == 0.8  # the striker's Pi, tuned
    assert built.percept_names == expected.percept_names


def _situation(
    index: int, robot: tuple[float, float], ball: tuple[float, float], obstacle: tuple[float, float]
) -> Situation:
    return Situation("exp6", "test", index, 0, Pose(*robot, 0.0), ball, (obstacle,), "striker_both", STEPS)


@pytest.mark.slow
def test_the_combined_network_turns_away_from_an_obstacle_between_robot_and_ball(
    combined: striker.ByName,
) -> None:
    # robot at (-2, 0) facing +x, an obstacle 0.4 m ahead (gap) slightly left, the ball beyond it
    situation = _situation(0, (-2000.0, 0.0), (0.0, 0.0), (-1300.0, 80.0))
    episode = run_striker_episode(situation, combined, seed=1)
    assert episode.outcome != "collision"
    assert not any(command.is_idle for command in episode.commands)  # it acts in every step
    close_ahead = [
        command
        for percepts, command in zip(episode.percepts, episode.commands, strict=False)
        if percepts[4] < 190.0 and 0.0 < percepts[5] < 30.0  # gap below 0.2 m, obstacle ahead on the left
    ]
    # it turns right, away from it, as soon as it is close (with one resource it may then turn to
    # and fro at the edge of the avoidance cone, as the teacher does, but it never walks into it)
    assert close_ahead and sum(command.turn == -1 for command in close_ahead) > len(close_ahead) / 2
    assert min(percepts[4] for percepts in episode.percepts) > 100.0  # it stopped walking at it


@pytest.mark.slow
def test_the_combined_network_walks_away_from_an_obstacle_close_behind(combined: striker.ByName) -> None:
    # an obstacle 0.12 m (gap) straight behind, the ball 1.2 m ahead: the avoidance goal is not
    # relevant (nothing ahead), so the striker walks to the ball instead of turning on the spot
    situation = _situation(1, (-2000.0, 0.0), (-800.0, 0.0), (-2420.0, 0.0))
    episode = run_striker_episode(situation, combined, seed=1)
    walks = sum(command.walk for command in episode.commands[:20])
    assert walks >= 15, [str(command) for command in episode.commands[:20]]
    assert episode.percepts[20][4] > 500.0  # the gap grew: it walked away
