"""Properties of the engine over random networks (hypothesis), with the reference as the oracle."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ebn_core.benchmarks.synthetic import random_network, random_truth
from ebn_core.ebn.engine import Engine, Tick, goal_strength
from ebn_core.ebn.links import build_links
from ebn_core.ebn.logic import conjunction
from ebn_core.ebn.network import CompetenceModule, Effect, Goal, Literal, Network, Parameters, Proposition
from ebn_core.ebn.reference_engine import ReferenceEngine

parameters_strategy = st.builds(
    Parameters,
    beta=st.sampled_from([0.0, 0.3, 0.5, 0.9]),
    gamma=st.sampled_from([0.5, 0.9, 1.0]),
    delta=st.sampled_from([0.4, 0.8, 1.0]),
    theta=st.sampled_from([0.2, 0.6]),
    theta_decay=st.sampled_from([0.5, 0.9]),
    p=st.sampled_from([0.5, 1.0]),
    t_norm=st.sampled_from(["min", "product"]),
    sigmoid=st.booleans(),
    decay=st.sampled_from(["multiplicative", "subtractive"]),
    selection=st.sampled_from(["concurrent", "sequential"]),
    max_steps=st.integers(1, 10),
    synchronous=st.booleans(),
)


@st.composite
def networks(draw: st.DrawFn, parameters: st.SearchStrategy[Parameters] = parameters_strategy) -> Network:
    """Small random networks: any size, vocabulary, goal count, resource layout and parameters."""
    return random_network(
        draw(st.integers(0, 40)),
        seed=draw(st.integers(0, 2**32 - 1)),
        propositions=draw(st.integers(1, 8)),
        precondition_literals=draw(st.sampled_from([1.0, 2.0, 3.0])),
        effects=draw(st.sampled_from([1.0, 2.0, 3.0])),
        goals=draw(st.integers(0, 6)),  # 4 and more: the four-goal pass of the engine
        resources=draw(st.integers(1, 4)),
        global_share=draw(st.sampled_from([0.0, 0.3, 1.0])),
        relevance_share=draw(st.sampled_from([0.0, 0.5])),
        parameters=draw(parameters),
    )


def assert_same_tick(left: Tick, right: Tick, tolerance: float = 1e-9) -> None:
    assert left.ran == right.ran
    assert left.steps == right.steps
    np.testing.assert_allclose(left.activation, right.activation, rtol=0, atol=tolerance)
    np.testing.assert_allclose(left.executability, right.executability, rtol=0, atol=tolerance)
    np.testing.assert_allclose(left.execution_value, right.execution_value, rtol=0, atol=tolerance)
    assert left.thresholds.keys() == right.thresholds.keys()
    for name, value in left.thresholds.items():
        assert abs(value - right.thresholds[name]) <= tolerance


@settings(max_examples=150, deadline=None)
@given(
    network=networks(),
    truth_seed=st.integers(0, 1000),
    spreading=st.sampled_from([None, "links", "literals"]),
)
def test_engine_agrees_with_the_reference(network: Network, truth_seed: int, spreading: str | None) -> None:
    if spreading == "literals" and not network.parameters.synchronous:
        spreading = None  # in place reads the links
    engine, reference = Engine(network, spreading=spreading), ReferenceEngine(network)
    for index, truth in enumerate(random_truth(network, 8, seed=truth_seed)):
        if index == 5:  # state survives ticks; reset must forget it in both
            engine.reset()
            reference.reset()
        step = index % 3 == 0
        left = engine.step(truth) if step else engine.tick(truth)
        right = reference.step(truth) if step else reference.tick(truth)
        assert_same_tick(left, right)
        np.testing.assert_allclose(engine.goal_activation, reference.goal_activation, rtol=0, atol=1e-9)


@settings(max_examples=60, deadline=None)
@given(
    network=networks(parameters_strategy.filter(lambda parameters: not parameters.sigmoid)),
    truth_seed=st.integers(0, 1000),
)
def test_activation_stays_within_the_bound(network: Network, truth_seed: int) -> None:
    parameters = network.parameters
    engine = Engine(network)
    truth = random_truth(network, 1, seed=truth_seed)[0]
    index = network.proposition_index()

    def tau(literal_name: str, negated: bool) -> float:
        value = float(truth[index[literal_name]])
        return 1.0 - value if negated else value

    strengths = [
        goal_strength(
            conjunction([tau(lit.proposition, lit.negated) for lit in goal.relevance], parameters.t_norm),
            goal.importance,
            parameters.p,
        )
        for goal in network.goals
    ]
    bound = sum(max(parameters.gamma, parameters.delta) * u for u in strengths) / (1.0 - parameters.beta)
    for _ in range(6):
        tick = engine.tick(truth)
        assert np.all(np.abs(tick.activation) <= bound + 1e-12)


@settings(max_examples=40, deadline=None)
@given(network=networks(), truth_seed=st.integers(0, 1000))
def test_runs_are_deterministic(network: Network, truth_seed: int) -> None:
    truths = random_truth(network, 5, seed=truth_seed)
    first, second = Engine(network), Engine(network)
    for truth in truths:
        left, right = first.tick(truth), second.tick(truth)
        assert_same_tick(left, right, tolerance=0.0)


@pytest.mark.parametrize("goals", [1, 2, 3, 4, 5, 6])
@pytest.mark.parametrize(
    ("synchronous", "spreading"), [(True, "links"), (True, "literals"), (False, "links")]
)
def test_the_grouped_links_give_the_references_numbers_bit_for_bit(
    goals: int, synchronous: bool, spreading: str
) -> None:
    # The engine groups a module's links by literal, skips the groups of factor 0 and passes over
    # the links for four, two or one goal at a time, or spreads through the literals (the largest
    # and smallest activation among each literal's holders); the reference adds every link one by
    # one. The strongest contribution must come out the same, to the last bit, in every mode.
    network = random_network(
        120, seed=goals, goals=goals, relevance_share=0.5, parameters=Parameters(synchronous=synchronous)
    )
    engine, reference = Engine(network, spreading=spreading), ReferenceEngine(network)
    assert engine.spreading == spreading
    for truth in random_truth(network, 30, seed=3):
        left, right = engine.tick(truth), reference.tick(truth)
        assert left.ran == right.ran and left.steps == right.steps
        assert left.activation.tobytes() == right.activation.tobytes()
        assert left.execution_value.tobytes() == right.execution_value.tobytes()
        assert left.thresholds == right.thresholds


synchronous_parameters = parameters_strategy.filter(lambda parameters: parameters.synchronous)


@settings(max_examples=60, deadline=None)
@given(
    network=networks(synchronous_parameters),
    truth_seed=st.integers(0, 1000),
    permutation_seed=st.integers(0, 1000),
)
def test_results_do_not_depend_on_the_order_of_the_modules(
    network: Network, truth_seed: int, permutation_seed: int
) -> None:
    order = np.random.default_rng(permutation_seed).permutation(len(network.modules))
    shuffled = dataclasses.replace(network, modules=tuple(network.modules[k] for k in order))
    original, permuted = Engine(network), Engine(shuffled)
    for truth in random_truth(network, 5, seed=truth_seed):
        left, right = original.tick(truth), permuted.tick(truth)
        # module order[i] of the original sits at position i of the shuffled network
        assert np.array_equal(left.activation[order], right.activation)
        assert np.array_equal(left.execution_value[order], right.execution_value)
        assert left.thresholds == right.thresholds
        assert left.steps == right.steps
        candidates = left.execution_value[left.execution_value >= network.parameters.epsilon]
        if len(np.unique(candidates)) == len(candidates):  # ties go to module order, by the spec
            names = [network.modules[k].name for k in left.ran]
            assert names == [shuffled.modules[k].name for k in right.ran]


@settings(max_examples=40, deadline=None)
@given(network=networks())
def test_links_never_join_a_module_to_itself_and_match_the_reference(network: Network) -> None:
    links = build_links(network)
    for kind in (links.successor, links.conflictor):
        assert not np.any(kind.target == kind.source)
    reference = ReferenceEngine(network)
    assert len(links.successor) + len(links.conflictor) == sum(len(row) for row in reference.module_links)
    assert len(links.goal) + len(links.protected_goal) == sum(len(row) for row in reference.goal_links)
    assert sum(links.counts.values()) == links.total


def test_synthetic_network_of_two_hundred_modules_has_about_eight_thousand_links() -> None:
    network = random_network(200, seed=1)
    assert 6000 <= build_links(network).total <= 10000
    assert random_network(200, seed=1) == network  # seeded: the same network again


def _tied_paths(effects_order: tuple[int, int]) -> Network:
    """K gets +0.5 through a successor and -0.5 through a conflictor: equally strong paths."""
    effects = (Effect(Literal("q1"), 0.5), Effect(Literal("q2", True), 0.5))
    goal = Literal("g")
    return Network(
        propositions=(Proposition("g"), Proposition("q1"), Proposition("q2")),
        goals=(Goal("goal", (goal,), 1.0),),
        modules=(
            CompetenceModule("L1", (Literal("q1"),), "walk", (Effect(goal, 1.0),)),
            CompetenceModule("L2", (Literal("q2"),), "walk", (Effect(goal, 1.0),)),
            CompetenceModule("K", (), "walk", tuple(effects[i] for i in effects_order)),
        ),
        parameters=Parameters(gamma=1.0, delta=1.0),
    )


@pytest.mark.parametrize("engine_class", [Engine, ReferenceEngine])
@pytest.mark.parametrize("effects_order", [(0, 1), (1, 0)])
def test_equally_strong_paths_of_opposite_sign_resolve_to_the_positive_one(
    engine_class: type[Engine], effects_order: tuple[int, int]
) -> None:
    engine = engine_class(_tied_paths(effects_order))
    truth = np.array([0.0, 0.0, 1.0])
    engine.step(truth)
    engine.step(truth)
    assert engine.goal_activation[2, 0] == 0.5
