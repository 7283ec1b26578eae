"""Behaviour-cloning baselines: they learn the commands of hand-made demonstrations and agree with sklearn."""

from __future__ import annotations

import numpy as np
import pytest

from ebn_core.learning.baselines import BallChaser, BaselineError, fit_knn, fit_mlp, training_pairs
from ebn_core.worlds.actions import Command
from ebn_core.worlds.demonstration import GO_TO_BALL, Demonstration, Pose, Situation


def _situation(index: int) -> Situation:
    return Situation("exp1", "train", index, 7, Pose(0.0, 0.0, 0.0), (1000.0, 0.0), (), GO_TO_BALL, 150)


def _demonstration(index: int, bearings: np.ndarray) -> Demonstration:
    """A demonstration whose teacher turns toward the ball beyond 15 degrees and walks otherwise."""
    steps = len(bearings)
    percepts = np.zeros((steps + 1, 4))
    percepts[:, 0] = np.linspace(2000.0, 1000.0, steps + 1)
    percepts[:-1, 1] = bearings
    percepts[:, 2] = 5000.0
    commands = tuple(
        Command(turn=1) if b > 15 else Command(turn=-1) if b < -15 else Command(walk=True) for b in bearings
    )
    poses = np.zeros((steps + 1, 3))
    return Demonstration(_situation(index), GO_TO_BALL, index, percepts, commands, poses, "success")


@pytest.fixture
def demonstrations() -> list[Demonstration]:
    rng = np.random.default_rng(3)
    return [_demonstration(i, rng.uniform(-90, 90, 40)) for i in range(12)]


def test_training_pairs_leave_out_the_final_row(demonstrations: list[Demonstration]) -> None:
    rows, labels = training_pairs(demonstrations)
    assert rows.shape == (12 * 40, 4)
    assert len(labels) == 12 * 40
    assert set(labels) == {"walk", "turn_left", "turn_right"}


@pytest.mark.parametrize("fit", [lambda d: fit_knn(d), lambda d: fit_mlp(d, seed=1)], ids=["knn", "mlp"])
def test_cloning_learns_the_teacher_rule(fit: object, demonstrations: list[Demonstration]) -> None:
    policy = fit(demonstrations)  # type: ignore[operator]
    far = [2000.0, 0.0, 5000.0, 0.0]
    assert policy(np.array([far[0], 60.0, 5000.0, 0.0])) == Command(turn=1)
    assert policy(np.array([far[0], -60.0, 5000.0, 0.0])) == Command(turn=-1)
    assert policy(np.array([far[0], 0.0, 5000.0, 0.0])) == Command(walk=True)


def test_fast_prediction_equals_sklearn(demonstrations: list[Demonstration]) -> None:
    rng = np.random.default_rng(11)
    rows = np.column_stack(
        [rng.uniform(900, 2100, 300), rng.uniform(-100, 100, 300), np.full(300, 5000.0), np.zeros(300)]
    )
    knn = fit_knn(demonstrations)
    assert knn.predict_labels(rows) == list(knn.model.predict(knn.scaler.transform(rows)))
    # one row at a time (the experiments' call) gives the batch's answer too
    assert [knn(row).label for row in rows] == knn.predict_labels(rows)
    mlp = fit_mlp(demonstrations, seed=4)
    assert mlp.predict_labels(rows) == list(mlp.model.predict(mlp.scaler.transform(rows)))


def test_mlp_is_reproducible_from_its_seed(demonstrations: list[Demonstration]) -> None:
    first, again = fit_mlp(demonstrations, seed=5), fit_mlp(demonstrations, seed=5)
    for a, b in zip(first.model.coefs_, again.model.coefs_, strict=True):
        np.testing.assert_array_equal(a, b)


def test_non_finite_percepts_stop_the_robot(demonstrations: list[Demonstration]) -> None:
    assert fit_knn(demonstrations)(np.array([np.nan, 0.0, 5000.0, 0.0])).is_idle


def test_one_command_only_is_a_clear_error() -> None:
    walking = _demonstration(0, np.zeros(10))
    with pytest.raises(BaselineError, match="two different commands"):
        fit_knn([walking])


def test_ball_chaser_turns_toward_the_ball_then_walks() -> None:
    chaser = BallChaser(tolerance=10.0)
    assert chaser(np.array([1000.0, 30.0, 5000.0, 0.0])) == Command(turn=1)
    assert chaser(np.array([1000.0, -30.0, 5000.0, 0.0])) == Command(turn=-1)
    assert chaser(np.array([1000.0, 5.0, 5000.0, 0.0])) == Command(walk=True)
