"""Joining two skills' networks: one vocabulary, both goals, all modules, links rebuilt."""

from __future__ import annotations

from pathlib import Path

import pytest

from ebn_core.cli import main
from ebn_core.ebn.combine import CombineError, combine_networks, parse_importance
from ebn_core.ebn.links import build_links
from ebn_core.ebn.network import Goal, Literal, Network, Proposition, Trapezoid
from ebn_core.ebn.network_file import load_network, save_network
from ebn_core.ebn.policy import NetworkPolicy
from ebn_core.learning.learner import Learner
from ebn_core.worlds.episode import record_demonstrations, run_episode
from ebn_core.worlds.scenarios import situations


@pytest.fixture(scope="module")
def networks() -> tuple[Network, Network]:
    # The protocol's sizes of experiment 3's ingredients: 90 go-to-ball and 400 avoid demonstrations.
    go_to_ball = Learner("go_to_ball").fit(record_demonstrations("exp1", 90, seed=1)).network
    avoid = Learner("avoid_obstacle").fit(record_demonstrations("exp2", 400, seed=1)).network
    return go_to_ball, avoid


def test_combined_network_has_both_goals_all_modules_and_one_vocabulary(
    networks: tuple[Network, Network],
) -> None:
    go_to_ball, avoid = networks
    both = combine_networks(go_to_ball, avoid, importance={"avoid_obstacle": 1.0, "go_to_ball": 0.6})
    assert {goal.name: goal.importance for goal in both.goals} == {"go_to_ball": 0.6, "avoid_obstacle": 1.0}
    assert len(both.modules) == len(go_to_ball.modules) + len(avoid.modules)
    names = [proposition.name for proposition in both.propositions]
    assert len(names) == len(set(names))
    assert set(names) == {p.name for p in go_to_ball.propositions} | {p.name for p in avoid.propositions}
    assert all(module.name.startswith(("go_to_ball.", "avoid_obstacle.")) for module in both.modules)
    links = build_links(both)
    separate = sum(build_links(network).counts["goal"] for network in networks)
    assert links.counts["goal"] == separate


def test_a_clashing_proposition_is_kept_apart_and_renamed() -> None:
    ball = Trapezoid("ball.distance", float("-inf"), float("-inf"), 300.0, 400.0)
    other = Trapezoid("ball.distance", float("-inf"), float("-inf"), 500.0, 600.0)
    first = Network((Proposition("near", ball),), (Goal("a", (Literal("near"),), 1.0),), ())
    second = Network((Proposition("near", other),), (Goal("b", (Literal("near"),), 1.0),), ())
    both = combine_networks(first, second)
    assert [p.name for p in both.propositions] == ["near", "near@b"]
    assert both.goals[1].condition == (Literal("near@b"),)


def test_bad_importance_and_goal_clash_are_refused(networks: tuple[Network, Network]) -> None:
    go_to_ball, avoid = networks
    with pytest.raises(CombineError, match="unknown goal"):
        combine_networks(go_to_ball, avoid, importance={"score": 1.0})
    with pytest.raises(CombineError, match=r"\[0, 1\]"):
        combine_networks(go_to_ball, avoid, importance={"go_to_ball": 2.0})
    with pytest.raises(CombineError, match="both networks have a goal"):
        combine_networks(go_to_ball, go_to_ball)
    assert parse_importance("avoid_obstacle=1.0, go_to_ball=0.6") == {
        "avoid_obstacle": 1.0,
        "go_to_ball": 0.6,
    }
    with pytest.raises(CombineError, match="goal=value"):
        parse_importance("avoid_obstacle")


def test_combined_network_avoids_obstacles_better_than_going_straight(
    networks: tuple[Network, Network],
) -> None:
    go_to_ball, avoid = networks
    both = combine_networks(go_to_ball, avoid, importance={"avoid_obstacle": 1.0, "go_to_ball": 0.6})
    tests = situations("exp3", "test", count=40, obstacles=8)
    with_avoidance = sum(run_episode(s, NetworkPolicy(both)).succeeded for s in tests)
    without = sum(run_episode(s, NetworkPolicy(go_to_ball)).succeeded for s in tests)
    assert with_avoidance > without + 4


def test_ebn_combine_command_writes_a_loadable_file(
    networks: tuple[Network, Network], tmp_path: Path
) -> None:
    first, second = tmp_path / "a.yaml", tmp_path / "b.yaml"
    save_network(networks[0], first)
    save_network(networks[1], second)
    output = tmp_path / "both.yaml"
    arguments = [
        "combine",
        str(first),
        str(second),
        "--importance",
        "avoid_obstacle=1.0,go_to_ball=0.6",
        "-o",
        str(output),
    ]
    assert main(arguments) == 0
    assert {goal.name for goal in load_network(output).goals} == {"go_to_ball", "avoid_obstacle"}
    assert main(arguments) == 1  # exists
    assert main([*arguments, "--force", "--importance", "nope=1"]) == 1


def test_tuning_resources_first_gives_every_module_the_first_parts_needs_for_its_action() -> None:
    from ebn_core.ebn.combine import tune_network
    from ebn_core.ebn.network import CompetenceModule, Effect, Resource

    near = Trapezoid("ball.distance", float("-inf"), float("-inf"), 300.0, 400.0)
    legs = (Resource("legs", 1),)
    one = Network(
        (Proposition("near", near),),
        (Goal("a", (Literal("near"),), 1.0),),
        tuple(
            CompetenceModule(action, (), action, (Effect(Literal("near"), 0.5),), {"legs": 1})
            for action in ("walk", "turn_left")
        ),
        legs,
    )
    two = Network(
        (Proposition("near", near),),
        (Goal("b", (Literal("near", True),), 1.0),),
        (
            CompetenceModule("walk", (), "walk", (Effect(Literal("near", True), 0.5),), {"translation": 1}),
            CompetenceModule("turn_left", (), "turn_left", (), {"rotation": 1}),
        ),
        (Resource("translation", 1), Resource("rotation", 1)),
    )
    union = combine_networks(one, two)
    assert [r.name for r in union.resources] == ["legs", "translation", "rotation"]  # two robots
    shared = tune_network(union, {"resources": "first"}, "t.yaml")
    assert shared.resources == legs  # one robot: the second part's walk and turn compete for legs
    assert [dict(m.resources) for m in shared.modules] == [{"legs": 1}] * 4
    assert [m.name for m in shared.modules] == ["a.walk", "a.turn_left", "b.walk", "b.turn_left"]
    with pytest.raises(CombineError, match=r"t\.yaml: resources: must be 'first'"):
        tune_network(union, {"resources": "second"}, "t.yaml")
    kicker = Network((), (Goal("c", (), 1.0),), (CompetenceModule("kick", (), "kick", ()),))
    lonely = combine_networks(one, kicker)
    with pytest.raises(CombineError, match=r"first: the first part has no module for action 'kick'"):
        tune_network(lonely, {"resources": "first"}, "t.yaml")
