"""EBN_SPEC.md's worked example and checks, number by number, for the engine and the reference."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable

import numpy as np
import pytest

from ebn_core.ebn import engine as engine_module
from ebn_core.ebn import reference_engine
from ebn_core.ebn.engine import Engine, EngineError, Selection
from ebn_core.ebn.network import (
    GLOBAL_RESOURCE,
    CompetenceModule,
    Effect,
    Goal,
    Literal,
    Network,
    Parameters,
    Proposition,
    Resource,
)
from ebn_core.ebn.reference_engine import ReferenceEngine
from ebn_testing.networks import hand_built_network


def kick_approach_search(parameters: Parameters | None = None) -> Network:
    """The spec's example: K kick, A approach, S search, all on one unit of legs."""
    return hand_built_network("kick_approach_search", parameters)


ENGINES = [Engine, ReferenceEngine]
SELECTS = [engine_module.select, reference_engine.select]
K, A, S = 0, 1, 2
TRUTH = np.array([0.3, 0.8, 0.0])  # ballNear, ballVisible, scored


@pytest.mark.parametrize("engine_class", ENGINES)
def test_activations_after_steps_one_to_three(engine_class: type[Engine]) -> None:
    engine = engine_class(kick_approach_search())
    first = engine.step(TRUTH)
    assert first.activation == pytest.approx([0.432, 0.0, 0.0], abs=1e-12)
    assert first.executability == pytest.approx([0.3, 0.8, 1.0], abs=1e-12)
    second = engine.step(TRUTH)
    # S takes the conflictor from K: -0.8 * 0.432 * 0.3 * 0.3
    assert second.activation == pytest.approx([0.648, 0.244944, -0.031104], abs=1e-12)
    third = engine.step(TRUTH)
    assert third.activation[K] == pytest.approx(0.756, abs=1e-12)
    assert third.activation[A] == pytest.approx(0.367416, abs=1e-12)
    # for S the conflictor -0.031104 beats the successor +0.030862944 (strongest path)
    assert engine.goal_activation[S, 0] == pytest.approx(-0.031104, abs=1e-12)
    assert third.activation[S] == pytest.approx(-0.046656, abs=1e-12)


@pytest.mark.parametrize("engine_class", ENGINES)
def test_threshold_sequence_and_approach_binds_legs_at_step_six(engine_class: type[Engine]) -> None:
    engine = engine_class(kick_approach_search())
    expected = [0.54, 0.486, 0.4374, 0.39366, 0.354294]
    for step, threshold in enumerate(expected, start=1):
        tick = engine.step(TRUTH)
        assert tick.ran == (), f"nothing may run at step {step}"
        assert tick.thresholds["legs"] == pytest.approx(threshold, abs=1e-12)
    sixth = engine.step(TRUTH)
    assert sixth.execution_value[A] == pytest.approx(0.379663, abs=1e-6)
    assert sixth.execution_value[A] > 0.354294 > sixth.execution_value[K]
    assert sixth.ran == (A,)  # A binds legs; K, the next candidate, finds them taken
    assert sixth.thresholds["legs"] == pytest.approx(0.6)


@pytest.mark.parametrize("engine_class", ENGINES)
def test_one_control_tick_runs_the_six_steps(engine_class: type[Engine]) -> None:
    engine = engine_class(kick_approach_search())
    tick = engine.tick(TRUTH)
    assert (tick.steps, tick.ran) == (6, (A,))
    assert engine.thresholds == {"legs": pytest.approx(0.6)}
    # activation persists: the next tick starts from where this one left it (a is not reset)
    again = engine.tick(TRUTH)
    assert again.ran == (A,)
    assert again.activation[A] > tick.activation[A]
    engine.reset()
    assert engine.activation.tolist() == [0.0, 0.0, 0.0]
    assert engine.tick(TRUTH).steps == 6


@pytest.mark.parametrize("engine_class", ENGINES)
def test_subtractive_rule_lets_approach_run_at_step_two(engine_class: type[Engine]) -> None:
    engine = engine_class(kick_approach_search(Parameters(decay="subtractive")))
    first = engine.step(TRUTH)
    assert first.ran == ()
    assert first.thresholds["legs"] == pytest.approx(1e-5)  # 0.6 - 0.9 hits the floor
    assert engine.step(TRUTH).ran == (A,)
    engine.reset()
    assert engine.tick(TRUTH).steps == 2


@pytest.mark.parametrize("engine_class", ENGINES)
def test_in_place_updates_depend_on_the_order_of_the_modules(engine_class: type[Engine]) -> None:
    # Dorer's in-place update (synchronous=False): A reads K's new activation in the same step
    in_place = Parameters(synchronous=False)
    listed = engine_class(kick_approach_search(in_place)).step(TRUTH)
    assert listed.activation == pytest.approx([0.432, 0.244944, -0.031104], abs=1e-12)
    network = kick_approach_search(in_place)
    reversed_order = dataclasses.replace(network, modules=network.modules[::-1])  # S, A, K
    reversed_tick = engine_class(reversed_order).step(TRUTH)
    assert reversed_tick.activation == pytest.approx([0.0, 0.0, 0.432], abs=1e-12)


@pytest.mark.parametrize("engine_class", ENGINES)
def test_product_t_norm_in_executability(engine_class: type[Engine]) -> None:
    network = Network(
        propositions=(Proposition("x"), Proposition("y"), Proposition("goal")),
        goals=(Goal("g", (Literal("goal"),), 1.0),),
        modules=(
            CompetenceModule("m", (Literal("x"), Literal("y")), "walk", (Effect(Literal("goal"), 1.0),)),
        ),
    )
    truth = np.array([0.6, 0.7, 0.0])
    assert engine_class(network).step(truth).executability[0] == pytest.approx(0.6)
    product = engine_class(network, Parameters(t_norm="product")).step(truth)
    assert product.executability[0] == pytest.approx(0.42)


@pytest.mark.parametrize("engine_class", ENGINES)
def test_two_goals_add_up_with_their_signs(engine_class: type[Engine]) -> None:
    network = Network(
        propositions=(Proposition("g1"), Proposition("g2")),
        goals=(Goal("first", (Literal("g1"),), 0.8), Goal("second", (Literal("g2"),), 0.6)),
        modules=(
            CompetenceModule("m", (), "walk", (Effect(Literal("g1"), 1.0), Effect(Literal("g2", True), 0.5))),
        ),
    )
    engine = engine_class(network)
    tick = engine.step(np.array([0.0, 0.0]))
    assert engine.goal_activation[0] == pytest.approx([0.72, -0.24], abs=1e-12)
    assert tick.activation[0] == pytest.approx(0.48, abs=1e-12)


@pytest.mark.parametrize("engine_class", ENGINES)
def test_goal_relevance_scales_the_goal_strength(engine_class: type[Engine]) -> None:
    network = Network(
        propositions=(Proposition("goal"), Proposition("relevant")),
        goals=(Goal("g", (Literal("goal"),), 0.8, (Literal("relevant"),)),),
        modules=(CompetenceModule("m", (), "walk", (Effect(Literal("goal"), 1.0),)),),
    )
    engine = engine_class(network)
    assert engine.step(np.array([0.0, 0.5])).activation[0] == pytest.approx(0.9 * 0.4)
    risky = engine_class(network, Parameters(p=1.0))  # u = (r i)^2
    assert risky.step(np.array([0.0, 0.5])).activation[0] == pytest.approx(0.9 * 0.16)


CONCURRENT_H = [0.55, 0.50, 0.45, 0.42, 0.30, 0.005]  # Z X Y W V Q
CONCURRENT_NEEDS = [{"legs": 1}, {"legs": 1}, {"head": 1}, {"arms": 1, "head": 1}, {"arms": 2}, {"arms": 1}]
CAPACITIES = {"legs": 1.0, "head": 1.0, "arms": 2.0}
THRESHOLDS = {"legs": 0.4, "head": 0.4, "arms": 0.4}


@pytest.mark.parametrize("select", SELECTS)
def test_concurrent_pass_binds_disjoint_resources_all_or_nothing(select: Callable[..., Selection]) -> None:
    selection = select(CONCURRENT_H, CONCURRENT_NEEDS, CAPACITIES, THRESHOLDS)
    assert selection.ran == (0, 2)  # Z and Y
    assert selection.free == {"legs": 0.0, "head": 0.0, "arms": 2.0}  # W failed atomically
    assert selection.thresholds == pytest.approx({"legs": 0.6, "head": 0.6, "arms": 0.36})


@pytest.mark.parametrize("select", SELECTS)
def test_sequential_pass_stops_after_the_first_module_that_runs(select: Callable[..., Selection]) -> None:
    sequential = Parameters(selection="sequential")
    selection = select(CONCURRENT_H, CONCURRENT_NEEDS, CAPACITIES, THRESHOLDS, sequential)
    assert selection.ran == (0,)
    # the candidates after Z were never tried, so their resources keep their thresholds
    assert selection.thresholds == pytest.approx({"legs": 0.6, "head": 0.4, "arms": 0.4})


@pytest.mark.parametrize("select", SELECTS)
def test_pass_ties_go_to_module_order_and_global_resource_is_unlimited(
    select: Callable[..., Selection],
) -> None:
    tied = select([0.5, 0.5], [{"legs": 1}, {"legs": 1}], {"legs": 1.0}, {"legs": 0.4})
    assert tied.ran == (0,)
    unlimited = select([0.7, 0.65, 0.5], [{}, {}, {}], {}, {})
    assert unlimited.ran == (0, 1)  # 0.5 does not pass theta = 0.6
    assert unlimited.thresholds == {GLOBAL_RESOURCE: 0.6}


@pytest.mark.parametrize("engine_class", ENGINES)
def test_two_resources_let_walk_and_turn_run_in_the_same_tick(engine_class: type[Engine]) -> None:
    goal = Literal("there")
    modules = (
        CompetenceModule("walk", (), "walk", (Effect(goal, 1.0),), {"translation": 1}),
        CompetenceModule("left", (), "turn_left", (Effect(goal, 0.9),), {"rotation": 1}),
        CompetenceModule("right", (), "turn_right", (Effect(goal, 0.8),), {"rotation": 1}),
    )
    two = Network(
        propositions=(Proposition("there"),),
        goals=(Goal("g", (goal,), 1.0),),
        modules=modules,
        resources=(Resource("translation"), Resource("rotation")),
    )
    assert engine_class(two).tick(np.array([0.0])).ran == (0, 1)
    one = dataclasses.replace(
        two,
        modules=tuple(dataclasses.replace(module, resources={"legs": 1}) for module in modules),
        resources=(Resource("legs"),),
    )
    assert engine_class(one).tick(np.array([0.0])).ran == (0,)


@pytest.mark.parametrize("engine_class", ENGINES)
def test_bad_input_gets_a_clear_error(engine_class: type[Engine]) -> None:
    engine = engine_class(kick_approach_search())
    with pytest.raises(EngineError, match="3"):
        engine.tick(np.zeros(2))
    if engine_class is Engine:
        with pytest.raises(EngineError, match="finite"):
            engine.tick(np.array([0.3, np.nan, 0.0]))
    broken = dataclasses.replace(kick_approach_search(), resources=())
    with pytest.raises(EngineError, match="'legs'"):
        engine_class(broken)
    with pytest.raises(EngineError, match="t-norm"):
        engine_class(kick_approach_search(Parameters(t_norm="max")))
    network = kick_approach_search()
    twice = dataclasses.replace(network, propositions=(*network.propositions, network.propositions[0]))
    with pytest.raises(EngineError, match="twice"):
        engine_class(twice)


def test_warm_up_loads_the_compiled_kernels() -> None:
    assert engine_module.warm_up() >= 0.0
