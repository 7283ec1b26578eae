"""Fuzzy logic: t-norms, literals, trapezoid memberships and the vectorised truth function."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ebn_core.ebn.logic import (
    LogicError,
    TruthFunction,
    conjunction,
    conjunction_of_literals,
    literal_truth,
    trapezoid_membership,
)
from ebn_core.ebn.network import Literal, Proposition, Trapezoid
from ebn_core.worlds.protocol import PERCEPT_NAMES


def test_min_t_norm_of_the_spec_example() -> None:
    assert conjunction([0.6, 0.7]) == 0.6
    assert conjunction([0.6, 0.7], "min") == 0.6


def test_product_t_norm_of_the_spec_example() -> None:
    assert conjunction([0.6, 0.7], "product") == pytest.approx(0.42)


def test_empty_conjunction_is_true_under_both_t_norms() -> None:
    assert conjunction([]) == 1.0
    assert conjunction([], "product") == 1.0


def test_unknown_t_norm_is_rejected_with_its_name() -> None:
    with pytest.raises(LogicError, match="lukasiewicz"):
        conjunction([0.5], "lukasiewicz")


def test_negated_literal_is_one_minus_the_truth() -> None:
    truth = {"near": 0.3}
    assert literal_truth(Literal("near"), truth) == 0.3
    assert literal_truth(Literal("near", True), truth) == pytest.approx(0.7)
    literals = (Literal("near"), Literal("near", True))
    assert conjunction_of_literals(literals, truth) == 0.3
    assert conjunction_of_literals(literals, truth, "product") == pytest.approx(0.21)


def test_trapezoid_shape_and_open_sides() -> None:
    middle = Trapezoid("ball.distance", 100.0, 200.0, 300.0, 500.0)
    values = np.array([0.0, 100.0, 150.0, 200.0, 250.0, 300.0, 400.0, 500.0, 600.0, math.nan])
    expected = [0.0, 0.0, 0.5, 1.0, 1.0, 1.0, 0.5, 0.0, 0.0, 0.0]
    assert trapezoid_membership(middle, values).tolist() == expected
    left = Trapezoid("ball.distance", -math.inf, -math.inf, 300.0, 400.0)
    right = Trapezoid("ball.distance", 300.0, 400.0, math.inf, math.inf)
    grid = np.array([-1e9, 0.0, 350.0, 1e9, -math.inf, math.inf])
    assert trapezoid_membership(left, grid).tolist() == [1.0, 1.0, 0.5, 0.0, 1.0, 0.0]
    assert trapezoid_membership(right, grid).tolist() == [0.0, 0.0, 0.5, 1.0, 0.0, 1.0]
    # neighbouring intervals that share their soft edge sum to one
    assert np.allclose(trapezoid_membership(left, grid[:4]) + trapezoid_membership(right, grid[:4]), 1.0)


edges = st.floats(-1e4, 1e4, allow_nan=False)


@settings(max_examples=200, deadline=None)
@given(
    points=st.lists(edges, min_size=4, max_size=4),
    values=st.lists(st.one_of(edges, st.just(math.nan), st.just(math.inf), st.just(-math.inf)), max_size=20),
    open_left=st.booleans(),
    open_right=st.booleans(),
)
def test_vectorised_membership_equals_the_scalar_method_bit_for_bit(
    points: list[float], values: list[float], open_left: bool, open_right: bool
) -> None:
    a, b, c, d = sorted(points)
    if open_left:
        a = b = -math.inf
    if open_right:
        c = d = math.inf
    trapezoid = Trapezoid("ball.bearing", a, b, c, d)
    vectorised = trapezoid_membership(trapezoid, np.array(values, dtype=np.float64))
    assert vectorised.tolist() == [trapezoid.membership(value) for value in values]


def _propositions() -> list[Proposition]:
    return [
        Proposition("near", Trapezoid("ball.distance", -math.inf, -math.inf, 300.0, 400.0)),
        Proposition("far", Trapezoid("ball.distance", 300.0, 400.0, math.inf, math.inf)),
        Proposition("ahead", Trapezoid("ball.bearing", -30.0, -10.0, 10.0, 30.0)),
        Proposition("scored"),  # no membership: truth from outside
        Proposition("blocked", Trapezoid("obstacle.distance", -math.inf, -math.inf, 200.0, 500.0)),
    ]


def test_truth_function_maps_one_percept_vector_in_proposition_order() -> None:
    function = TruthFunction(_propositions())
    truth = function(np.array([350.0, 20.0, 5000.0, 0.0]))
    assert truth.shape == (5,)
    assert truth.tolist() == [0.5, 0.5, 0.5, 0.0, 0.0]
    assert function.names == ("near", "far", "ahead", "scored", "blocked")


def test_truth_function_takes_truth_of_membership_free_propositions_from_extra() -> None:
    function = TruthFunction(_propositions())
    assert function(np.array([0.0, 0.0, 0.0, 0.0]), {"scored": 0.75})[3] == 0.75


def test_truth_function_on_a_matrix_equals_row_by_row_and_nan_is_false() -> None:
    function = TruthFunction(_propositions())
    rng = np.random.default_rng(3)
    percepts = rng.uniform([0, -180, -300, -180], [2000, 180, 1000, 180], size=(500, 4))
    percepts[7, 0] = math.nan
    matrix = function(percepts)
    assert matrix.shape == (500, 5)
    assert np.array_equal(matrix, np.array([function(row) for row in percepts]))
    assert matrix[7, 0] == 0.0 and matrix[7, 1] == 0.0


def test_truth_function_rejects_unknown_percepts_and_wrong_shapes() -> None:
    with pytest.raises(LogicError, match=r"'odd'.*ball.weight"):
        TruthFunction([Proposition("odd", Trapezoid("ball.weight", 0.0, 1.0, 2.0, 3.0))])
    function = TruthFunction(_propositions())
    with pytest.raises(LogicError, match="shape"):
        function(np.zeros(3))
    assert function.percept_names == PERCEPT_NAMES
