"""Experiment 6's combined network (the striker + its avoidance skill, ``ebn combine``) acts.

Two hand-picked situations, a network learned from a few demonstrations of each skill. Before
these tests the combined network ran with the avoidance network's Pi (the paper's delta 0.8,
theta 0.6): the striker's modules stayed below threshold and the robot stood still (every
episode of ``ebn experiment exp6 --quick`` a ``timeout stuck``); and the avoidance goal was relevant
whenever an obstacle was close, also behind the robot, where its turn modules spun it on the spot.
"""

from __future__ import annotations

import pytest

from ebn_core.experiments import striker
from ebn_core.worlds.demonstration import Pose, Situation
from ebn_core.worlds.striker.episode import run_striker_episode
from ebn_core.worlds.striker.percepts import percept_names

STEPS = 100


@pytest.fixture(scope="module")
def combined() -> striker.ByName:
    striker_fit, _, _ = striker._learn("striker", "tree", "mdlp", 1, 12, 1)
    avoid_fit, _, _ = striker._learn(striker.AVOID_SKILL, "tree", "mdlp", 1, 20, 1)
    network = striker.combined_network(striker_fit.network, avoid_fit.network)
    return striker.combined_policy(network, percept_names(True))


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
        if percepts[4] < 190.0 and 0.0 < percepts[5] < 55.0  # gap below 0.2 m, obstacle on the left
    ]
    assert close_ahead and all(command.turn == -1 for command in close_ahead)  # turns right, away


@pytest.mark.slow
def test_the_combined_network_walks_away_from_an_obstacle_close_behind(combined: striker.ByName) -> None:
    # an obstacle 0.12 m (gap) straight behind, the ball 1.2 m ahead: the avoidance goal is not
    # relevant (nothing ahead), so the striker walks to the ball instead of turning on the spot
    situation = _situation(1, (-2000.0, 0.0), (-800.0, 0.0), (-2420.0, 0.0))
    episode = run_striker_episode(situation, combined, seed=1)
    walks = sum(command.walk for command in episode.commands[:20])
    assert walks >= 15, [str(command) for command in episode.commands[:20]]
    assert episode.percepts[20][4] > 500.0  # the gap grew: it walked away
