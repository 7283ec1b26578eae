"""Intervals -> fuzzy propositions: soft edges, memberships summing to 1, the state l_t."""

from __future__ import annotations

import numpy as np
import pytest

from ebn_core.ebn.logic import TruthFunction
from ebn_core.learning.discretize import Discretization, PerceptIntervals
from ebn_core.learning.fuzzy import FuzzyError, fuzzify, half_widths


def _discretization(**cuts: tuple[float, ...]) -> Discretization:
    return Discretization(
        tuple(PerceptIntervals(name.replace("_", "."), value) for name, value in cuts.items())
    )


@pytest.mark.parametrize("overlap", [0.0, 0.2, 0.5, 1.0])
def test_memberships_of_one_percept_sum_to_one(overlap: float) -> None:
    vocabulary = fuzzify(
        _discretization(ball_bearing=(-60.0, -14.0, -12.0, 14.0, 60.0)),
        overlap,
        {"ball.bearing": (-180, 180)},
    )
    (bearing,) = vocabulary.percepts
    values = np.linspace(-200, 200, 4001)
    memberships = bearing.memberships(values)
    assert memberships.shape == (len(values), 6)
    np.testing.assert_allclose(memberships.sum(axis=1), 1.0, atol=1e-12)
    assert memberships.min() >= 0.0


def test_absolute_overlap_is_clipped_so_edges_never_cross() -> None:
    intervals = PerceptIntervals("ball.distance", (300.0, 350.0, 1000.0), overlap=400.0)
    widths = half_widths(intervals, 0.2)
    assert widths[0] <= 25.0 and widths[1] <= 25.0
    vocabulary = fuzzify(Discretization((intervals,)))
    memberships = vocabulary.percepts[0].memberships(np.linspace(0, 2000, 2001))
    np.testing.assert_allclose(memberships.sum(axis=1), 1.0, atol=1e-12)


def test_two_cuts_closer_than_two_minimal_half_widths_make_valid_propositions() -> None:
    # MDLP put two cuts 0.84e-6 mm apart on the striker's ball distance (a ball resting at nearly
    # the same distance in two demonstrations); the minimal half-width 1e-6 made b > c and the
    # fit failed. The other cuts keep their widths; memberships still sum to one.
    cuts = (1200.0, 3152.978448462882, 3152.978449302882, 4000.0)
    intervals = PerceptIntervals("ball.distance", cuts)
    widths = half_widths(intervals, 0.2, (0.0, 9000.0))
    far = PerceptIntervals("ball.distance", (1200.0, 3152.978448462882, 4000.0))
    assert widths[0] == half_widths(far, 0.2, (0.0, 9000.0))[0]
    assert widths[1] == widths[2] == pytest.approx((cuts[2] - cuts[1]) / 4.0)
    vocabulary = fuzzify(Discretization((intervals,)), 0.2, {"ball.distance": (0.0, 9000.0)})
    (distance,) = vocabulary.percepts
    values = np.array([*np.linspace(0.0, 9000.0, 901), *np.linspace(cuts[1] - 1e-5, cuts[2] + 1e-5, 201)])
    memberships = distance.memberships(values)
    np.testing.assert_allclose(memberships.sum(axis=1), 1.0, atol=1e-9)
    assert memberships.min() >= 0.0


def test_soft_edge_is_centred_on_the_cut() -> None:
    vocabulary = fuzzify(_discretization(ball_bearing=(0.0, 20.0)), 0.5, {"ball.bearing": (-20, 40)})
    left, middle, _right = vocabulary.percepts[0].propositions
    assert left.membership is not None and middle.membership is not None
    assert left.membership.membership(0.0) == pytest.approx(0.5)
    assert middle.membership.membership(0.0) == pytest.approx(0.5)
    assert middle.membership.membership(10.0) == 1.0
    assert left.membership.membership(-6.0) == 1.0  # the edge spans 0.5 * 20 = 10 degrees


def test_state_is_the_best_matching_interval_and_agrees_with_crisp_bins() -> None:
    discretization = _discretization(ball_distance=(300.0, 1000.0), ball_bearing=(-15.0, 15.0))
    vocabulary = fuzzify(discretization, 0.3, {"ball.distance": (0, 4000), "ball.bearing": (-180, 180)})
    rng = np.random.default_rng(1)
    percepts = np.column_stack(
        [rng.uniform(0, 4000, 500), rng.uniform(-180, 180, 500), np.full(500, 5000.0), np.zeros(500)]
    )
    state = vocabulary.state(percepts)
    best = np.column_stack(
        [
            np.argmax(fuzzy.memberships(percepts[:, column]), axis=1)
            for fuzzy, column in zip(vocabulary.percepts, (0, 1), strict=True)
        ]
    )
    np.testing.assert_array_equal(state, best)
    np.testing.assert_array_equal(state, discretization.bins(percepts)[:, :2])


def test_a_percept_without_cut_yields_no_proposition() -> None:
    vocabulary = fuzzify(_discretization(ball_bearing=(-15.0, 15.0), obstacle_distance=()))
    assert vocabulary.for_percept("obstacle.distance") is None
    assert all(
        p.membership is not None and p.membership.percept == "ball.bearing" for p in vocabulary.propositions
    )
    assert len(vocabulary.propositions) == 3


def test_union_of_adjacent_intervals_is_the_sum_of_their_memberships() -> None:
    vocabulary = fuzzify(
        _discretization(ball_bearing=(-60.0, -15.0, 15.0, 60.0)), 0.4, {"ball.bearing": (-180, 180)}
    )
    bearing = vocabulary.percepts[0]
    union = bearing.range_proposition(2, 4)
    assert union.name == "ball.bearing:-15.."
    values = np.linspace(-180, 180, 721)
    truth = TruthFunction([union])(np.column_stack([np.zeros_like(values), values, values, values]))[:, 0]
    np.testing.assert_allclose(truth, bearing.memberships(values)[:, 2:].sum(axis=1), atol=1e-12)


def test_interval_names_come_from_the_cuts_or_the_expert() -> None:
    vocabulary = fuzzify(_discretization(ball_bearing=(-14.26, 9.0)))
    assert [p.name for p in vocabulary.propositions] == [
        "ball.bearing:..-14.3",
        "ball.bearing:-14.3..9",
        "ball.bearing:9..",
    ]
    named = fuzzify(Discretization((PerceptIntervals("ball.bearing", (0.0,), ("right", "left")),)))
    assert [p.name for p in named.propositions] == ["right", "left"]
    assert named.percepts[0].range_name(0, 1) == "right..left"


def test_overlap_outside_zero_one_is_refused() -> None:
    with pytest.raises(FuzzyError, match="overlap"):
        fuzzify(_discretization(ball_bearing=(0.0,)), 1.5)
