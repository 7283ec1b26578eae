"""The transition function T (eq. 7) and effect probabilities over D_k, on hand-made data."""

from __future__ import annotations

import numpy as np
import pytest

from ebn_core.ebn.network import Effect, Literal
from ebn_core.learning.effects import EffectsError, effect_probabilities, effects_of, transitions


def test_transition_finds_the_earliest_change_beyond_the_threshold() -> None:
    # Two propositions over one demonstration of 5 rows (4 steps).
    truth = np.array([[1.0, 0.0], [0.8, 0.1], [0.3, 0.6], [0.3, 0.6], [0.3, 1.0]])
    found = transitions(truth, np.arange(4), np.full(4, 4), threshold=0.5)
    # Step 0: row 1 differs by at most 0.2, row 2 by 0.7 and 0.6.
    # Step 1: rows 2 and 3 differ by exactly 0.5 (not more), row 4 by 0.9 in q.
    # Steps 2 and 3: row 4 differs by 0.4 only: no later change.
    assert list(found.target) == [2, 4, -1, -1]
    assert found.fall[0].tolist() == [True, False] and found.rise[0].tolist() == [False, True]
    assert found.rise[1].tolist() == [False, True] and found.fall[1].tolist() == [False, False]
    assert not found.rise[2:].any() and not found.fall[2:].any()


def test_a_literal_counts_only_when_its_own_change_passes_the_threshold() -> None:
    truth = np.array([[0.0, 0.0, 1.0], [0.2, 0.9, 0.95], [1.0, 1.0, 0.0]])
    found = transitions(truth, np.array([0]), np.array([2]), threshold=0.5)
    assert found.target[0] == 1
    assert found.rise[0].tolist() == [False, True, False]
    assert not found.fall[0].any()


def test_transitions_never_cross_into_the_next_demonstration() -> None:
    truth = np.array([[0.0], [0.0], [1.0], [1.0]])  # rows 0-1: demo A, rows 2-3: demo B
    found = transitions(truth, np.array([0, 2]), np.array([1, 3]), threshold=0.5)
    assert list(found.target) == [-1, -1]


def test_effect_probabilities_are_shares_of_d_k() -> None:
    truth = np.array(
        [
            # demo 1: p rises after step 0, then q rises after step 1
            [0.0, 0.0],
            [1.0, 0.0],
            [1.0, 1.0],
            # demo 2: nothing changes after its only step
            [0.0, 0.0],
            [0.0, 0.0],
        ]
    )
    steps = np.array([0, 1, 3])
    found = transitions(truth, steps, np.array([2, 2, 4]), threshold=0.5)
    pair_steps = np.array([0, 1, 2])
    members = np.array([True, True, True])
    rise, fall, size = effect_probabilities(found, pair_steps, members)
    assert size == 3
    assert rise.tolist() == pytest.approx([1 / 3, 1 / 3])
    assert fall.tolist() == [0.0, 0.0]
    effects = effects_of(rise, fall, ["p", "q"])
    assert effects == (Effect(Literal("p"), 0.3333), Effect(Literal("q"), 0.3333))
    assert effects_of(rise, fall, ["p", "q"], min_probability=0.5) == ()
    empty_rise, _, empty = effect_probabilities(found, pair_steps, np.zeros(3, dtype=bool))
    assert empty == 0 and not empty_rise.any()
    # the pairs given by their indices (the trivial network's lookup) give the same numbers
    some = np.array([True, False, True])
    by_mask = effect_probabilities(found, pair_steps, some)
    by_index = effect_probabilities(found, pair_steps, np.flatnonzero(some))
    assert by_mask[2] == by_index[2] == 2
    assert by_mask[0].tobytes() == by_index[0].tobytes() and by_mask[1].tobytes() == by_index[1].tobytes()
    assert effect_probabilities(found, pair_steps, np.zeros(0, dtype=np.int64))[2] == 0


def test_negative_effects_are_negated_literals() -> None:
    truth = np.array([[1.0], [0.0]])
    found = transitions(truth, np.array([0]), np.array([1]))
    rise, fall, _ = effect_probabilities(found, np.array([0]), np.array([True]))
    assert effects_of(rise, fall, ["ball_left"]) == (Effect(Literal("ball_left", True), 1.0),)


def test_threshold_outside_range_is_refused() -> None:
    with pytest.raises(EffectsError, match="threshold"):
        transitions(np.zeros((2, 1)), np.array([0]), np.array([1]), threshold=1.0)


def test_the_compiled_transition_loop_finds_the_vectorised_targets() -> None:
    # T's compiled loop (effect_targets) against the numpy offset-by-offset version it replaced: runs of
    # equal rows, changes of exactly the threshold, NaN, steps at a demonstration's last row.
    from ebn_core.learning.effects import effect_targets, effect_targets_vectorised

    rng = np.random.default_rng(3)
    levels = np.array([0.0, 0.2, 0.25, 0.5, 0.7, 1.0])
    truth = levels[rng.integers(0, len(levels), size=(400, 6))]
    truth[rng.random(400) < 0.6] = truth[0]  # long stretches without a change
    truth[17, 2] = np.nan
    last_rows = np.repeat(np.arange(39, 400, 40), 40)
    steps = np.arange(400)
    keep = rng.random(400) < 0.8
    for threshold in (0.0, 0.2, 0.5):
        found = effect_targets(truth, steps[keep], last_rows[keep], threshold)
        assert np.array_equal(
            found, effect_targets_vectorised(truth, steps[keep], last_rows[keep], threshold)
        )
        assert (found >= 0).any() and (found < 0).any()
    assert effect_targets(np.zeros((3, 0)), np.arange(2), np.full(2, 2), 0.2).tolist() == [-1, -1]
