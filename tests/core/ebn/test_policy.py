"""NetworkPolicy: percepts -> truth -> one control tick -> the command of the modules that ran."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from ebn_core.ebn.logic import LogicError
from ebn_core.ebn.network import (
    Effect,
    Literal,
    Network,
    Resource,
)
from ebn_core.ebn.policy import NetworkPolicy
from ebn_core.worlds.actions import IDLE, Command
from ebn_testing.networks import hand_built_network

INF = math.inf


def go_to_ball(two_resources: bool = False) -> Network:
    """A hand-made go-to-ball network over the protocol's percepts."""
    return hand_built_network("go_to_ball_two_resources" if two_resources else "go_to_ball_one_resource")


def percepts(distance: float, bearing: float) -> np.ndarray:
    return np.array([distance, bearing, 5000.0, 0.0])


def test_policy_turns_toward_the_ball_and_walks_when_it_is_ahead() -> None:
    policy = NetworkPolicy(go_to_ball())
    assert policy(percepts(1000.0, 60.0)) == Command(turn=1)
    assert policy.ran_names() == ("turn_to_left",)
    policy.reset()
    assert policy(percepts(1000.0, -60.0)) == Command(turn=-1)
    policy.reset()
    assert policy(percepts(1000.0, 0.0)) == Command(walk=True)
    assert policy.last_tick is not None and policy.last_tick.ran == (0,)


def test_lost_percepts_stop_the_robot_and_good_ones_resume() -> None:
    policy = NetworkPolicy(go_to_ball())
    assert policy(percepts(1000.0, 0.0)) == Command(walk=True)
    assert policy(percepts(math.nan, 0.0)) == IDLE
    assert policy.last_tick is None
    assert policy(np.array([1000.0, INF, 5000.0, 0.0])) == IDLE
    assert policy(percepts(1000.0, 0.0)) == Command(walk=True)


def test_wrong_percept_shape_is_a_programming_error() -> None:
    with pytest.raises(LogicError, match="shape"):
        NetworkPolicy(go_to_ball())(np.zeros(3))


def test_reset_forgets_the_activation() -> None:
    policy = NetworkPolicy(go_to_ball())
    policy(percepts(1000.0, 0.0))
    assert np.any(policy.engine.activation != 0)
    policy.reset()
    assert np.all(policy.engine.activation == 0) and policy.last_tick is None


def test_two_resources_combine_walk_and_turn() -> None:
    network = go_to_ball(two_resources=True)
    strong = dataclasses.replace(
        network,
        modules=(
            dataclasses.replace(
                network.modules[0], precondition=(), effects=(Effect(Literal("reached"), 1.0),)
            ),
            dataclasses.replace(
                network.modules[1], precondition=(), effects=(Effect(Literal("reached"), 1.0),)
            ),
            network.modules[2],
        ),
    )
    # both modules get 0.9 from the goal at once and need disjoint resources: one pass runs both
    assert NetworkPolicy(strong)(percepts(1000.0, 20.0)) == Command(walk=True, turn=1)
    # with one resource a command never holds two actions
    one = NetworkPolicy(go_to_ball())
    assert all(not (c.walk and c.turn) for c in (one(percepts(1000.0, 20.0)) for _ in range(10)))


def test_opposite_turns_on_separate_resources_keep_the_stronger_one() -> None:
    network = go_to_ball()
    left, right = network.modules[1], network.modules[2]
    split = dataclasses.replace(
        network,
        modules=(
            network.modules[0],
            dataclasses.replace(left, resources={"left_wheel": 1}, precondition=()),
            dataclasses.replace(right, resources={"right_wheel": 1}, precondition=()),
        ),
        resources=(Resource("legs"), Resource("left_wheel"), Resource("right_wheel")),
    )
    policy = NetworkPolicy(split)
    command = policy(percepts(1000.0, 90.0))
    assert policy.last_tick is not None and len(policy.last_tick.ran) == 2
    assert command == Command(turn=1)  # both ran with equal h; the first bound (module order) wins


@pytest.mark.parametrize("two_resources", [False, True])
def test_the_compiled_call_gives_the_truth_functions_commands_and_ticks(two_resources: bool) -> None:
    # a call without `extra` takes the compiled path; with `extra={}` the TruthFunction path
    fast, slow = NetworkPolicy(go_to_ball(two_resources)), NetworkPolicy(go_to_ball(two_resources))
    rng = np.random.default_rng(3)
    values = np.array([2000.0, 40.0, 5000.0, 0.0])
    for step in range(300):
        values = values + rng.normal(0.0, [80.0, 12.0, 0.0, 0.0])
        shown = np.array([math.nan, *values[1:]]) if step % 37 == 5 else values  # lost percepts too
        assert fast(shown) == slow(shown, extra={})
        a, b = fast.last_tick, slow.last_tick
        assert (a is None) == (b is None)
        if a is not None and b is not None:
            assert (a.ran, a.steps, a.thresholds) == (b.ran, b.steps, b.thresholds)
            for left, right in ((a.activation, b.activation), (a.execution_value, b.execution_value)):
                assert np.array_equal(left, right)
            assert fast.last_truth is not None and slow.last_truth is not None
            assert np.array_equal(fast.last_truth, slow.last_truth)
