"""Experiment 6's combined network (the striker + its avoidance skill, ``ebn combine``) acts.

Two hand-picked situations, a network learned from a few demonstrations of each skill. Before
these tests the combined network ran with the avoidance network's Pi (the paper's delta 0.8,
theta 0.6): the striker's modules stayed below threshold and the robot stood still (every
episode of ``ebn experiment exp6 --quick`` a ``timeout stuck``); and the avoidance goal was relevant
whenever an obstacle was close, also behind the robot, where its turn modules spun it on the spot.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from ebn_core.cli import main
from ebn_core.ebn.network import Network
from ebn_core.ebn.network_file import load_network, save_network
from ebn_core.experiments import striker
from ebn_core.worlds.demonstration import Pose, Situation
from ebn_core.worlds.striker.episode import run_striker_episode
from ebn_core.worlds.striker.percepts import percept_names

STEPS = 100
SIZES = (("striker", 12), (striker.AVOID_SKILL, 20))  # demonstrations of each part


@pytest.fixture(scope="module")
def parts() -> tuple[Network, Network]:
    striker_fit, _, _ = striker.learn_fit("striker", "tree", "mdlp", 1, 12, 1)
    avoid_fit, _, _ = striker.learn_fit(striker.AVOID_SKILL, "tree", "mdlp", 1, 20, 1)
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
        if percepts[4] < 45.0 and 0.0 < percepts[5] < 30.0  # gap below 50 mm, obstacle ahead on the left
    ]
    # it turns right, away from it, as soon as it is close (the avoidance goal's gap, 50 mm; with
    # one resource it may then turn to and fro at the edge of the avoidance cone, as the teacher
    # does, but it never walks into it)
    assert close_ahead and sum(command.turn == -1 for command in close_ahead) > len(close_ahead) / 2
    assert min(percepts[4] for percepts in episode.percepts) > 10.0  # it stopped walking at it


@pytest.mark.slow
def test_the_combined_network_walks_past_an_obstacle_beside_its_way(combined: striker.ByName) -> None:
    # the ball 1.2 m straight ahead, an obstacle whose edge the straight walk passes 80 mm beside
    # (its gap falls below the teacher's 0.2 m within 60 deg ahead): relevant from 0.2 m, as the
    # teacher's rule, the avoidance goal turned the robot away, and it turned to and fro at the
    # edge of the cone for the rest of the episode; relevant from 50 mm it walks on to the ball
    situation = _situation(2, (-2000.0, 0.0), (-800.0, 0.0), (-1500.0, 380.0))
    episode = run_striker_episode(situation, combined, seed=1)
    assert episode.outcome != "collision"
    walks = sum(command.walk for command in episode.commands[:25])
    assert walks >= 20, [str(command) for command in episode.commands[:25]]
    assert episode.percepts[25][0] < 500.0  # at the ball (centre distance), past the obstacle


@pytest.mark.slow
def test_the_combined_network_walks_away_from_an_obstacle_close_behind(combined: striker.ByName) -> None:
    # an obstacle 0.12 m (gap) straight behind, the ball 1.2 m ahead: the avoidance goal is not
    # relevant (nothing ahead), so the striker walks to the ball instead of turning on the spot
    situation = _situation(1, (-2000.0, 0.0), (-800.0, 0.0), (-2420.0, 0.0))
    episode = run_striker_episode(situation, combined, seed=1)
    walks = sum(command.walk for command in episode.commands[:20])
    assert walks >= 15, [str(command) for command in episode.commands[:20]]
    assert episode.percepts[20][4] > 500.0  # the gap grew: it walked away


def test_with_two_resources_the_strikers_goals_let_go_while_its_straight_walk_would_hit_an_obstacle() -> None:
    # with two resources the striker's walk kept the translation while the avoidance turned, and
    # the robot walked into the obstacle it turned from: exp6_2.yaml makes the striker's goals
    # relevant only while walking straight on would not touch the nearest obstacle within 0.2 m
    from ebn_core.ebn.logic import TruthFunction

    def relevance(network: Network, obstacle: tuple[float, float]) -> dict[str, float]:
        # the ball 1 m ahead, the goal 3 m ahead, the nearest obstacle (gap mm, bearing deg)
        columns = striker.combined_policy(network, percept_names(True)).columns
        row = columns.row(np.array([1000.0, 0.0, 3000.0, 0.0, *obstacle]))
        truth = TruthFunction(network.propositions, network.percept_names)(row[None, :])[0]
        index = {proposition.name: k for k, proposition in enumerate(network.propositions)}
        return {
            goal.name: min(
                (1.0 - truth[index[lit.proposition]] if lit.negated else truth[index[lit.proposition]])
                for lit in goal.relevance
            )
            if goal.relevance
            else 1.0
            for goal in network.goals
        }

    fits = {r: [striker.learn_fit(k, "tree", "mdlp", r, n, 1)[0].network for k, n in SIZES] for r in (1, 2)}
    two = striker.combined_network(*fits[2])
    assert two.parameters.beta == 0.8
    on_the_way, beside = relevance(two, (100.0, 0.0)), relevance(two, (100.0, 60.0))
    for goal in ("score", "lined_up", "facing_ball", "at_p"):
        assert on_the_way[goal] == 0.0 and beside[goal] == 1.0
    # with one resource (exp6.yaml) they are relevant wherever the obstacle is, and the avoidance
    # goal only once it is at hand (gap below 50 mm) and ahead
    one = striker.combined_network(*fits[1])
    assert relevance(one, (100.0, 0.0))["score"] == 1.0
    assert relevance(one, (100.0, 0.0))["avoid_obstacle"] == 0.0
    assert relevance(one, (30.0, 0.0))["avoid_obstacle"] == 1.0


def test_the_combination_reads_the_strikers_percepts_as_its_striker_part_learned_them() -> None:
    # the combined network reads the avoidance skill's columns; its striker part was learned on
    # skills/striker.yaml's: both skills must give the striker's percepts the same values (filtered
    # alike, or, as shipped for exp. 6, neither filtered)
    from ebn_core.worlds.actions import Command

    world = percept_names(True)
    both = striker.Columns(world, striker.skill(striker.AVOID_SKILL))
    alone = striker.Columns(world, striker.skill(striker.SKILL_OF["exp6"]))
    assert (alone.filters is None) == (both.filters is None)
    shared = [k for k, name in enumerate(both.names) if name in alone.names]
    rows = [(1000.0 + 40.0 * k, 10.0 - 3.0 * k, 3000.0, 5.0, 400.0, 20.0) for k in range(6)]
    for values in rows:
        mine, theirs = both.row(values), alone.row(values)
        assert [mine[k] for k in shared] == [theirs[alone.names.index(both.names[k])] for k in shared]
        for columns in (both, alone):
            columns.command(Command(walk=True, turn=1))
