"""Fayyad–Irani MDLP and the expert's discretization file."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from ebn_core.learning.discretize import (
    DiscretizationError,
    PerceptIntervals,
    best_cut,
    load_discretization,
    mdlp_cuts,
    mdlp_discretization,
)
from ebn_core.worlds.protocol import PERCEPT_NAMES


def _entropy(labels: np.ndarray) -> float:
    _, counts = np.unique(labels, return_counts=True)
    p = counts / counts.sum()
    return float(-(p * np.log2(p)).sum())


def test_labels_independent_of_a_tied_integer_feature_give_no_cut() -> None:
    rng = np.random.default_rng(3)
    values = rng.integers(0, 10, 4000).astype(float)
    labels = rng.choice(["walk", "turn_left", "turn_right"], 4000)
    assert mdlp_cuts(values, labels) == ()


def test_planted_thresholds_are_recovered() -> None:
    rng = np.random.default_rng(4)
    values = rng.uniform(-180, 180, 20000)
    labels = np.where(values > 25, "turn_left", np.where(values < -10, "turn_right", "walk"))
    noisy = rng.random(len(values)) < 0.1
    labels[noisy] = rng.choice(["walk", "turn_left", "turn_right"], noisy.sum())
    cuts = mdlp_cuts(values, labels)
    assert len(cuts) >= 2
    assert min(abs(cut + 10) for cut in cuts) < 1.0
    assert min(abs(cut - 25) for cut in cuts) < 1.0


def test_cuts_lie_midway_between_distinct_values() -> None:
    rng = np.random.default_rng(5)
    values = np.round(rng.uniform(0, 100, 3000))  # many ties
    labels = np.where(values > 40.0, "a", "b")
    cuts = mdlp_cuts(values, labels)
    distinct = np.unique(values)
    assert cuts
    for cut in cuts:
        assert cut not in distinct
        below, above = distinct[distinct < cut].max(), distinct[distinct > cut].min()
        assert cut == pytest.approx((below + above) / 2)
    assert cuts[0] == pytest.approx(40.5)


def test_a_run_of_tied_values_is_never_split() -> None:
    # Value 5 carries both labels; the only boundaries are 4|5 and 5|6.
    values = np.array([4.0] * 50 + [5.0] * 100 + [6.0] * 50)
    labels = np.array(["a"] * 50 + ["a"] * 50 + ["b"] * 50 + ["b"] * 50)
    cuts = mdlp_cuts(values, labels)
    assert set(cuts) <= {4.5, 5.5}
    assert cuts


def test_vectorised_best_cut_matches_brute_force() -> None:
    rng = np.random.default_rng(6)
    values = np.sort(rng.integers(0, 30, 300)).astype(float)
    labels = np.where(values + rng.normal(0, 5, 300) > 12, 1, 0)
    labels[rng.random(300) < 0.2] = 2
    distinct, inverse = np.unique(values, return_inverse=True)
    counts = np.zeros((len(distinct), 3))
    np.add.at(counts, (inverse, labels), 1)
    cumulative = np.vstack([np.zeros(3), np.cumsum(counts, axis=0)])
    position, _ = best_cut(cumulative, 0, len(distinct))
    best = min(
        range(1, len(distinct)),
        key=lambda i: (
            (values < distinct[i]).sum() * _entropy(labels[values < distinct[i]])
            + (values >= distinct[i]).sum() * _entropy(labels[values >= distinct[i]])
        ),
    )
    assert position == best


def test_mdl_acceptance_uses_the_paper_formula() -> None:
    # Two perfectly separated classes of 20 rows each: gain 1 bit, k = 2, k1 = k2 = 1.
    values = np.arange(40.0)
    labels = np.array(["a"] * 20 + ["b"] * 20)
    n = 40
    delta = math.log2(3**2 - 2) - (2 * 1.0 - 0 - 0)
    assert (math.log2(n - 1) + delta) / n < 1.0
    assert mdlp_cuts(values, labels) == (19.5,)
    # Alternating labels: the best cut (0.5) gains 0.311 bits, below (log2 3 + 2.643) / 4 = 1.057.
    assert mdlp_cuts(np.array([0.0, 1.0, 2.0, 3.0]), np.array(["a", "b", "a", "b"])) == ()


def test_a_constant_percept_has_no_cut() -> None:
    rows = np.column_stack(
        [np.linspace(0, 3000, 500), np.linspace(-90, 90, 500), np.full(500, 5000.0), np.zeros(500)]
    )
    labels = np.where(rows[:, 1] > 10, "turn_left", "walk")
    discretization = mdlp_discretization(rows, labels)
    assert discretization.for_percept("obstacle.distance").cuts == ()
    assert discretization.for_percept("obstacle.bearing").cuts == ()
    assert discretization.for_percept("ball.bearing").cuts


def test_bins_follow_the_cut_convention() -> None:
    intervals = PerceptIntervals("ball.bearing", (-10.0, 10.0))
    assert list(intervals.bins([-20, -10, -9.9, 10, 10.1])) == [0, 0, 1, 1, 2]


def test_expert_file_loads_with_names_for_every_percept() -> None:
    expert = load_discretization("expert")
    assert [entry.percept for entry in expert.percepts] == list(PERCEPT_NAMES)
    bearing = expert.for_percept("ball.bearing")
    assert 20.0 in bearing.cuts and 60.0 in bearing.cuts
    assert len(bearing.names) == len(bearing.cuts) + 1
    assert expert.method == "expert"


def test_a_malformed_discretization_file_names_the_field(tmp_path: Path) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text("percepts:\n  ball.bearing: {cuts: [10, -10], names: [a, b, c]}\n")
    with pytest.raises(DiscretizationError, match=r"bad.yaml.*ball.bearing.*ascending"):
        load_discretization(bad)
    bad.write_text("percepts:\n  ball.speed: {cuts: [1]}\n")
    with pytest.raises(DiscretizationError, match=r"percepts\.ball\.speed: unknown percept"):
        load_discretization(bad)


def test_values_a_float_apart_get_strictly_ascending_cuts_on_the_right_sides() -> None:
    # Three classes on three neighbouring floats (a derived percept computed two ways can differ
    # in its last bit): a midpoint can round onto the value above it.
    low = 350.0
    middle = float(np.nextafter(low, math.inf))
    high = float(np.nextafter(middle, math.inf))
    values = np.array([low] * 100 + [middle] * 100 + [high] * 100)
    labels = np.array(["a"] * 100 + ["b"] * 100 + ["c"] * 100)
    cuts = mdlp_cuts(values, labels)
    assert len(cuts) == 2
    assert cuts[0] < cuts[1]
    # each value in its own interval, with the cut convention (a value equal to a cut is below it)
    bins = np.searchsorted(np.asarray(cuts), [low, middle, high], side="left")
    assert list(bins) == [0, 1, 2]
