"""The engine on networks of the trivial method's shape: spreading through the literals gives the
reference's numbers (at a size the reference runs in seconds) and the per-link passes' numbers,
bit for bit, at the size of the striker's trivial network (thousands of modules, millions of links)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from ebn_core.benchmarks.synthetic import random_truth, trivial_network
from ebn_core.ebn.engine import LINKS, LITERALS, Engine, EngineError, Tick
from ebn_core.ebn.links import build_links, link_counts
from ebn_core.ebn.network import Parameters
from ebn_core.ebn.reference_engine import ReferenceEngine


def assert_same_bits(left: Tick, right: Tick) -> None:
    assert left.ran == right.ran and left.steps == right.steps
    assert left.activation.tobytes() == right.activation.tobytes()
    assert left.executability.tobytes() == right.executability.tobytes()
    assert left.execution_value.tobytes() == right.execution_value.tobytes()
    assert left.thresholds == right.thresholds


def crisp_truth(network_truth: np.ndarray, percepts: int, intervals: int, seed: int) -> np.ndarray:
    """Truth vectors as percepts give them: per percept one interval true, or two adjacent ones
    sharing the membership (a value on a soft edge); goal propositions 0 or 1."""
    rng = np.random.default_rng(seed)
    truth = np.zeros_like(network_truth)
    for row in truth:
        for i in range(percepts):
            j = int(rng.integers(intervals - 1))
            share = float(rng.choice([1.0, 1.0, rng.random()]))
            row[i * intervals + j] = share
            row[i * intervals + j + 1] = 1.0 - share
        row[percepts * intervals :] = rng.integers(2, size=len(row) - percepts * intervals)
    return truth


@pytest.mark.parametrize("seed", [2])
def test_spreading_through_the_literals_gives_the_references_numbers_bit_for_bit(seed: int) -> None:
    # ~250 modules with repeated states: many holders per literal, equal activations among them
    # (the runner-up equals the best), and a module's own interval falling as its effect (the
    # conflictor it would have from itself is excluded, the other holders' kept)
    network = trivial_network(240, seed=seed, parameters=Parameters(theta=0.9))
    assert sum(link_counts(network).values()) > 40_000
    engine, reference = Engine(network), ReferenceEngine(network)
    assert engine.spreading == LITERALS
    truths = np.concatenate(
        [random_truth(network, 3, seed=seed), crisp_truth(random_truth(network, 4, seed=seed), 5, 6, seed)]
    )
    for index, truth in enumerate(truths):
        left = engine.step(truth) if index % 2 else engine.tick(truth)
        right = reference.step(truth) if index % 2 else reference.tick(truth)
        assert_same_bits(left, right)
        assert engine.goal_activation.tobytes() == reference.goal_activation.tobytes()


@pytest.mark.parametrize("spreading", [LITERALS, LINKS])
def test_a_network_that_stands_still_keeps_the_references_state_bit_for_bit(spreading: str) -> None:
    # no module executable (its state is none of the truth's): every tick runs all N_max steps;
    # once a step leaves A_k[g] as it was, the engine skips the spreading of the tick's later steps
    # and only a_k (beta a_k + sum A_k) and the thresholds go on: the same bits as the reference's
    network = trivial_network(200, seed=4, parameters=Parameters(max_steps=10))
    engine, reference = Engine(network, spreading=spreading), ReferenceEngine(network)
    still = np.zeros(len(network.propositions))
    still[-4:] = 1.0  # the goal propositions hold, no interval does: e_k = 0 for every module
    moving = crisp_truth(random_truth(network, 2, seed=9), 5, 6, 9)
    for truth in (moving[0], still, still, moving[1], still):
        left, right = engine.tick(truth), reference.tick(truth)
        assert_same_bits(left, right)
        assert engine.state_bytes() == reference_state(reference)
    assert left.steps == 10 and not left.ran


def reference_state(reference: ReferenceEngine) -> bytes:
    """The reference's A_k[g], a_k and thresholds in the engine's state_bytes layout."""
    thresholds = np.array(list(reference.thresholds.values()), dtype=np.float64)
    return reference.goal_activation.tobytes() + reference.activation.tobytes() + thresholds.tobytes()


def test_at_the_size_of_the_striker_trivial_network_literals_and_links_agree_bit_for_bit() -> None:
    # 3,000 modules, ~4 million links: the reference would take ~15 s a step; the per-link passes
    # (checked against the reference on smaller networks) stand in for it
    network = trivial_network(3000, seed=3, percepts=5, intervals=6)
    counts = link_counts(network)
    assert sum(counts.values()) > 3_000_000
    by_literals, by_links = Engine(network), Engine(network, spreading=LINKS)
    assert by_links.links.counts == counts == by_literals.links.counts
    truths = np.concatenate(
        [random_truth(network, 4, seed=4), crisp_truth(random_truth(network, 8, seed=5), 5, 6, 5)]
    )
    ran: set[int] = set()  # module indices
    for truth in truths:
        left, right = by_literals.tick(truth), by_links.tick(truth)
        assert_same_bits(left, right)
        ran.update(left.ran)
    assert ran  # modules did run: the ticks reached selection, not only the spreading
    assert by_literals.goal_activation.tobytes() == by_links.goal_activation.tobytes()
    assert by_literals.state_bytes() == by_links.state_bytes()


def test_the_literals_engine_does_not_build_the_links_it_does_not_read() -> None:
    network = trivial_network(300, seed=1)
    engine = Engine(network)
    assert engine._links is None  # built on first use only (ebn bench, ebn show read them)
    assert engine.links.counts == build_links(network).counts
    assert engine.nbytes < Engine(network, spreading=LINKS).nbytes


def test_spreading_must_be_known_and_in_place_steps_read_links() -> None:
    network = trivial_network(20, seed=1)
    with pytest.raises(EngineError, match="unknown spreading"):
        Engine(network, spreading="magic")
    in_place = dataclasses.replace(network.parameters, synchronous=False)
    with pytest.raises(EngineError, match="synchronous"):
        Engine(network, in_place, spreading=LITERALS)
    assert Engine(network, in_place).spreading == LINKS


def test_link_counts_equal_the_built_links_on_both_shapes() -> None:
    from ebn_core.benchmarks.synthetic import random_network

    for seed in range(20):
        shapes = (random_network(30, seed=seed, propositions=5, goals=3), trivial_network(40, seed=seed))
        for network in shapes:
            assert link_counts(network) == build_links(network).counts
