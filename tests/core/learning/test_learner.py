"""The learning pipeline: demonstrations -> network that links to its goals and performs the skill."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from ebn_core.ebn.links import build_links
from ebn_core.ebn.network import Effect, Literal
from ebn_core.ebn.network_file import dumps_network
from ebn_core.ebn.policy import NetworkPolicy
from ebn_core.learning.discretize import Discretization, PerceptIntervals
from ebn_core.learning.effects import effect_probabilities, transitions
from ebn_core.learning.learner import Learner, LearnError
from ebn_core.worlds.actions import Command
from ebn_core.worlds.demonstration import Demonstration, Pose, Situation
from ebn_core.worlds.episode import record_demonstrations, run_episode
from ebn_core.worlds.scenarios import situations

SITUATION = Situation("exp1", "train", 0, 0, Pose(0.0, 0.0, 0.0), (1000.0, 0.0), (), "go_to_ball", 150)
BEARING_ONLY = Discretization((PerceptIntervals("ball.bearing", (-10.0, 10.0)),), method="test")


def _demonstration(bearings: list[float], distances: list[float], commands: list[Command]) -> Demonstration:
    rows = len(bearings)
    percepts = np.column_stack([distances, bearings, np.full(rows, 5000.0), np.zeros(rows)])
    return Demonstration(
        SITUATION, "go_to_ball", 0, percepts, tuple(commands), np.zeros((rows, 3)), "timeout"
    )


LEFT, WALK = Command(turn=1), Command(walk=True)


def _hand_made() -> list[Demonstration]:
    return [
        # turn left from 30 to 13: still "left" of the 10-degree cut, but now in front (|b| <= 20)
        _demonstration([30.0, 13.0, 13.0], [1000.0, 1000.0, 900.0], [LEFT, WALK]),
        # turn left from 30 to 5: ahead and in front
        _demonstration([30.0, 5.0, 5.0], [1000.0, 1000.0, 900.0], [LEFT, WALK]),
    ]


def test_hand_made_effects_and_probabilities() -> None:
    result = Learner("go_to_ball", discretization=BEARING_ONLY, method="trivial", overlap=0.0).fit(
        _hand_made()
    )
    network = result.network
    by_state = {(module.precondition, module.action): module for module in network.modules}
    turn = by_state[((Literal("ball.bearing:10.."),), "turn_left")]
    assert set(turn.effects) == {
        Effect(Literal("ball_in_front"), 1.0),
        Effect(Literal("ball.bearing:-10..10"), 0.5),
        Effect(Literal("ball.bearing:10..", True), 0.5),
    }
    # Walking from 1000 to 900 mm changes nothing the vocabulary can see.
    assert all(not module.effects for module in network.modules if module.action == "walk")
    # The turn makes the goal's literal true: a goal link.
    assert build_links(network).counts["goal"] == 1


def test_effects_are_estimated_over_the_broader_precondition_of_a_tree_module() -> None:
    demonstrations = _hand_made() * 20
    result = Learner("go_to_ball", discretization=BEARING_ONLY, overlap=0.0, leaf_sizes=(1,)).fit(
        demonstrations
    )
    turns = [module for module in result.network.modules if module.action == "turn_left"]
    assert len(turns) == 1
    effects = {effect.literal: effect.probability for effect in turns[0].effects}
    assert effects[Literal("ball_in_front")] == 1.0
    assert result.stats["module_support"][turns[0].name] == 40


def test_trivial_method_makes_one_module_per_distinct_state_and_action() -> None:
    demonstrations = record_demonstrations("exp1", 12, seed=3)
    learner = Learner("go_to_ball", method="trivial")
    result = learner.fit(demonstrations)
    states = result.vocabulary.state(np.concatenate([d.percepts[:-1] for d in demonstrations]))
    actions = [command.label for d in demonstrations for command in d.commands]
    assert len(result.network.modules) == len(
        {(tuple(state), action) for state, action in zip(states, actions, strict=True)}
    )
    assert result.tree is None


def test_the_trivial_modules_pairs_looked_up_by_state_give_the_masks_network(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    # a trivial module's pairs are those of its action and state: looked up once for all modules
    # instead of compared with every pair per module; the network must be the same to the bit
    from ebn_core.learning import learner as learner_module

    demonstrations = record_demonstrations("exp1", 12, seed=3)
    looked_up = Learner("go_to_ball", method="trivial").fit(demonstrations)
    monkeypatch.setattr(learner_module, "_pairs_by_state", lambda *_: None)
    masked = Learner("go_to_ball", method="trivial").fit(demonstrations)
    assert dumps_network(looked_up.network) == dumps_network(masked.network)
    assert looked_up.stats == masked.stats and len(looked_up.network.modules) > 10


def test_learning_twice_from_the_same_input_gives_the_same_file() -> None:
    demonstrations = record_demonstrations("exp1", 30, seed=2)
    first = dumps_network(Learner("go_to_ball", seed=5).fit(demonstrations).network)
    second = dumps_network(Learner("go_to_ball", seed=5).fit(demonstrations).network)
    assert first == second


def test_learned_go_to_ball_network_links_to_its_goal_and_reaches_the_ball() -> None:
    result = Learner("go_to_ball", seed=1).fit(record_demonstrations("exp1", 60, seed=1))
    network = result.network
    counts = build_links(network).counts
    assert counts["goal"] >= 2 and counts["successor"] >= 1
    assert {module.action for module in network.modules} == {"walk", "turn_left", "turn_right"}
    assert result.stats["trees"][0]["cv_accuracy"] > 0.8
    tests = situations("exp1", "test", count=20)
    successes = sum(run_episode(situation, NetworkPolicy(network)).succeeded for situation in tests)
    assert successes >= 19


def test_two_resources_learn_walk_and_turns_on_separate_resources() -> None:
    demonstrations = record_demonstrations("exp1", 30, seed=4, resources=2)
    assert any(command.walk and command.turn for d in demonstrations for command in d.commands)
    result = Learner("go_to_ball", resources=2).fit(demonstrations)
    network = result.network
    assert {resource.name for resource in network.resources} == {"translation", "rotation"}
    for module in network.modules:
        assert dict(module.resources) == ({"translation": 1} if module.action == "walk" else {"rotation": 1})
    assert [tree["resource"] for tree in result.stats["trees"]] == ["translation", "rotation"]
    # A combined step gives two pairs.
    steps = sum(d.steps for d in demonstrations)
    combined = sum(1 for d in demonstrations for command in d.commands if command.walk and command.turn)
    assert result.stats["pairs"] == steps + combined


def test_expert_discretization_uses_the_expert_names() -> None:
    result = Learner("go_to_ball", discretization="expert").fit(record_demonstrations("exp1", 30, seed=1))
    names = {literal.proposition for module in result.network.modules for literal in module.precondition}
    assert names and all(name.startswith("ball_") for name in names)


def test_nothing_to_learn_is_a_clear_error() -> None:
    idle = _demonstration([30.0, 30.0], [1000.0, 1000.0], [Command()])
    with pytest.raises(LearnError, match="no demonstration pairs"):
        Learner("go_to_ball").fit([idle])
    with pytest.raises(LearnError, match="method"):
        Learner("go_to_ball", method="forest")


def test_effect_vocabulary_includes_goal_propositions() -> None:
    result = Learner("go_to_ball").fit(record_demonstrations("exp1", 30, seed=1))
    names = [proposition.name for proposition in result.network.propositions]
    assert "ball_close" in names and "ball_in_front" in names
    walks = [module for module in result.network.modules if module.action == "walk"]
    assert any(effect.literal == Literal("ball_close") for module in walks for effect in module.effects)


def test_transitions_on_learned_vocabulary_are_consistent_with_module_effects() -> None:
    # A sanity check of the plumbing: recomputing one module's effects by hand gives the file's.
    demonstrations = record_demonstrations("exp1", 20, seed=6)
    result = Learner("go_to_ball", method="trivial").fit(demonstrations)
    network = result.network
    from ebn_core.ebn.logic import TruthFunction

    module = max(network.modules, key=lambda m: result.stats["module_support"][m.name])
    truth_function = TruthFunction(network.propositions)
    rows = np.concatenate([d.percepts for d in demonstrations])
    truth = truth_function(rows)
    offsets = np.cumsum([0] + [len(d.percepts) for d in demonstrations])
    steps = np.concatenate([offsets[i] + np.arange(d.steps) for i, d in enumerate(demonstrations)])
    last = np.concatenate([np.full(d.steps, offsets[i + 1] - 1) for i, d in enumerate(demonstrations)])
    found = transitions(truth, steps, last)
    actions = np.array([c.label for d in demonstrations for c in d.commands])
    pre = [network.proposition_index()[literal.proposition] for literal in module.precondition]
    members = (actions == module.action) & (truth[steps][:, pre] > 0.5).all(axis=1)
    rise, fall, _ = effect_probabilities(found, np.arange(len(steps)), members)
    index = network.proposition_index()
    for effect in module.effects:
        value = fall if effect.literal.negated else rise
        assert value[index[effect.literal.proposition]] == pytest.approx(effect.probability, abs=1e-4)


def test_a_goals_file_chooses_pi_for_the_networks_learned_with_it(tmp_path: Path) -> None:
    from ebn_core.ebn.goals import GoalsError, load_goals
    from ebn_core.ebn.network import Parameters

    text = (
        "propositions:\n  ball_close: {percept: ball.distance, at_most: 300, soft: 100}\n"
        "goals:\n  - {name: go_to_ball, condition: [ball_close], importance: 1.0}\n"
    )
    plain = tmp_path / "plain.yaml"
    plain.write_text(text)
    chosen = tmp_path / "chosen.yaml"
    chosen.write_text(text + "parameters: {delta: 0.1, theta: 0.2}\n")
    demonstrations = _hand_made()
    assert load_goals(plain).parameters is None
    assert Learner(plain, discretization=BEARING_ONLY).fit(demonstrations).network.parameters == Parameters()
    learned = Learner(chosen, discretization=BEARING_ONLY).fit(demonstrations).network.parameters
    assert (learned.delta, learned.theta, learned.gamma, learned.beta) == (0.1, 0.2, 0.9, 0.5)
    # parameters given to the learner win over the file's
    given = Parameters(theta=0.3)
    assert (
        Learner(chosen, discretization=BEARING_ONLY, parameters=given).fit(demonstrations).network.parameters
        == given
    )
    bad = tmp_path / "bad.yaml"
    bad.write_text(text + "parameters: {thetta: 0.2}\n")
    with pytest.raises(GoalsError, match=r"bad.yaml: parameters: unknown key 'thetta'"):
        load_goals(bad)
    bad.write_text(text + "parameters: {beta: 1.5}\n")
    with pytest.raises(GoalsError, match=r"bad.yaml: parameters.beta"):
        load_goals(bad)


def test_a_leaf_action_share_adds_modules_for_the_minority_actions_of_a_leaf(tmp_path: Path) -> None:
    demonstrations = [
        _demonstration([30.0, 20.0, 13.0, 13.0], [1000.0, 1000.0, 1000.0, 900.0], [LEFT, LEFT, WALK]),
        _demonstration([30.0, 20.0, 5.0, 5.0], [1000.0, 1000.0, 1000.0, 900.0], [LEFT, LEFT, WALK]),
        _demonstration([30.0, 5.0, 5.0], [1000.0, 1000.0, 900.0], [LEFT, WALK]),
    ]

    def modules(
        leaf_action_share: float | None = None,
    ) -> dict[tuple[str, tuple[Literal, ...]], tuple[Effect, ...]]:
        learner = Learner("go_to_ball", discretization=BEARING_ONLY, leaf_action_share=leaf_action_share)
        network = learner.fit(demonstrations).network
        return {(m.action, m.precondition): m.effects for m in network.modules}

    left_of_ten = (Literal("ball.bearing:10.."),)
    paper = modules()
    # the leaf "bearing above 10" holds 5 turns and 1 walk (at 13 degrees): the paper keeps its label
    assert set(paper) == {("walk", (Literal("ball.bearing:..10"),)), ("turn_left", left_of_ten)}
    assert modules(leaf_action_share=0.2) == paper
    shared = modules(leaf_action_share=0.15)
    assert set(shared) == set(paper) | {("walk", left_of_ten)}
    assert shared[("turn_left", left_of_ten)] == paper[("turn_left", left_of_ten)]
    assert shared[("walk", left_of_ten)] == ()  # its one pair (1000 -> 900 mm) changes nothing seen
    # a goals file can ask for it; a share outside (0, 1] is refused
    goals = tmp_path / "goals.yaml"
    goals.write_text(
        "propositions:\n  ball_in_front: {percept: ball.bearing, between: [-20, 20], soft: 5}\n"
        "goals:\n  - {name: go_to_ball, condition: [ball_in_front], importance: 1.0}\n"
        "learning: {leaf_action_share: 0.15}\n"
    )
    network = Learner(goals, discretization=BEARING_ONLY).fit(demonstrations).network
    assert ("walk", left_of_ten) in {(m.action, m.precondition) for m in network.modules}
    assert network.source["leaf_action_share"] == 0.15
    with pytest.raises(LearnError, match="leaf_action_share"):
        Learner("go_to_ball", leaf_action_share=1.5)
    from ebn_core.ebn.goals import GoalsError, load_goals

    goals.write_text(goals.read_text().replace("0.15", "0"))
    with pytest.raises(GoalsError, match=r"learning.leaf_action_share: must lie in \(0, 1\]"):
        load_goals(goals)
