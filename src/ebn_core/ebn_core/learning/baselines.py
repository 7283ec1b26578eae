"""Baseline behaviours the experiments compare the learned networks with.

Behaviour cloning on the raw percepts: a classifier from scikit-learn learns the teacher's command
label from the four percepts of each step, and a policy maps the percepts of a step to the
predicted :class:`~ebn_core.worlds.actions.Command`. Two classifiers are offered, k-nearest neighbours and
a small multi-layer perceptron, both seeded. They are fitted with scikit-learn; the per-step
prediction reuses the fitted arrays in plain numpy, because scikit-learn's ``predict`` costs
hundreds of microseconds per call for a single row, which would dominate an experiment of a
million steps. The tests check that both give scikit-learn's answer.

Also here: :class:`BallChaser`, the error-free straight-to-the-ball walker the protocol uses to
calibrate experiment 3 (it ignores obstacles).
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Final

import numpy as np
import numpy.typing as npt
from scipy.spatial import cKDTree
from sklearn.exceptions import ConvergenceWarning
from sklearn.neighbors import KNeighborsClassifier
from sklearn.neural_network import MLPClassifier
from sklearn.preprocessing import StandardScaler

from ebn_core.worlds.actions import IDLE, Command
from ebn_core.worlds.demonstration import Demonstration, Situation
from ebn_core.worlds.protocol import TEACHER_TOLERANCE_DEG

KNN_NEIGHBOURS: Final = 5
MLP_HIDDEN_LAYERS: Final = (32, 32)
MLP_MAX_ITERATIONS: Final = 100
MLP_LEARNING_RATE: Final = 0.003


class BaselineError(ValueError):
    """A baseline cannot be fitted from the data it was given."""


def training_pairs(demonstrations: Sequence[Demonstration]) -> tuple[npt.NDArray[np.float64], list[str]]:
    """The (percepts, command label) pairs of every step of the demonstrations.

    Row t of a demonstration's percepts is what the teacher perceived before its command t; the
    final row (after the last command) has no command and is left out.
    """
    rows: list[npt.NDArray[np.float64]] = []
    labels: list[str] = []
    for demonstration in demonstrations:
        if demonstration.steps == 0:
            continue
        rows.append(np.asarray(demonstration.percepts[:-1], dtype=np.float64))
        labels.extend(command.label for command in demonstration.commands)
    if not rows:
        raise BaselineError("behaviour cloning needs at least one demonstration with a step")
    return np.vstack(rows), labels


class _ClonedPolicy:
    """Shared part of the cloning policies: scaling, label decoding, NaN handling."""

    uses_exact_percepts: Final = False

    def __init__(self, scaler: StandardScaler, classes: Sequence[str]) -> None:
        self._mean = np.asarray(scaler.mean_, dtype=np.float64)
        self._scale = np.asarray(scaler.scale_, dtype=np.float64)
        self.classes: tuple[str, ...] = tuple(str(label) for label in classes)
        self._commands = tuple(Command.from_label(label) for label in self.classes)

    def reset(self, situation: Situation | None = None) -> None:
        """Nothing to reset: cloning policies have no memory."""

    def _scaled(self, percepts: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
        return (np.asarray(percepts, dtype=np.float64) - self._mean) / self._scale

    def predict_index(self, rows: npt.NDArray[np.float64]) -> npt.NDArray[np.int64]:
        """Class indices for a matrix of percept rows (N, 4)."""
        raise NotImplementedError

    def predict_labels(self, rows: npt.NDArray[np.float64]) -> list[str]:
        """Command labels for a matrix of percept rows (N, 4)."""
        return [self.classes[index] for index in self.predict_index(np.atleast_2d(rows))]

    def __call__(self, percepts: npt.NDArray[np.float64]) -> Command:
        """The command for one step's percepts (4,); non-finite percepts stop the robot."""
        vector = np.asarray(percepts, dtype=np.float64)
        if not np.all(np.isfinite(vector)):
            return IDLE
        return self._commands[int(self.predict_index(vector.reshape(1, -1))[0])]


class KNearestNeighboursPolicy(_ClonedPolicy):
    """Behaviour cloning with k-nearest neighbours (uniform vote) on standardised raw percepts."""

    def __init__(
        self,
        model: KNeighborsClassifier,
        scaler: StandardScaler,
        points: npt.NDArray[np.float64],
        targets: npt.NDArray[np.int64],
    ) -> None:
        super().__init__(scaler, model.classes_)
        self.model = model
        self.scaler = scaler
        self.neighbours = int(min(model.n_neighbors, len(points)))
        self._points = points
        self._targets = targets
        # A k-d tree answers one query in microseconds; a brute-force scan of 14 000 rows does not.
        self._search = cKDTree(points)
        self._target_list: list[int] = targets.tolist()

    def __call__(self, percepts: npt.NDArray[np.float64]) -> Command:
        """:meth:`predict_index` of one row without its matrices: the same query of the same point,
        the votes counted in a list (the first class wins a tie, as ``argmax``)."""
        vector = np.asarray(percepts, dtype=np.float64)
        if not np.all(np.isfinite(vector)):
            return IDLE
        _, found = self._search.query(self._scaled(vector), k=self.neighbours)
        votes = [0] * len(self.classes)
        for index in np.atleast_1d(found).tolist():
            votes[self._target_list[index]] += 1
        return self._commands[votes.index(max(votes))]

    def predict_index(self, rows: npt.NDArray[np.float64]) -> npt.NDArray[np.int64]:
        """Majority class of the k nearest training rows; ties go to the first class, as in sklearn."""
        scaled = self._scaled(rows)
        _, found = self._search.query(scaled, k=self.neighbours)
        nearest = np.asarray(found, dtype=np.int64).reshape(len(rows), self.neighbours)
        votes = np.zeros((len(rows), len(self.classes)), dtype=np.int64)
        for column in range(nearest.shape[1]):
            np.add.at(votes, (np.arange(len(rows)), self._targets[nearest[:, column]]), 1)
        return np.argmax(votes, axis=1).astype(np.int64)


class MultiLayerPerceptronPolicy(_ClonedPolicy):
    """Behaviour cloning with a small ReLU multi-layer perceptron on standardised raw percepts."""

    def __init__(self, model: MLPClassifier, scaler: StandardScaler) -> None:
        super().__init__(scaler, model.classes_)
        self.model = model
        self.scaler = scaler
        self._weights = [np.asarray(w, dtype=np.float64) for w in model.coefs_]
        self._biases = [np.asarray(b, dtype=np.float64) for b in model.intercepts_]

    def predict_index(self, rows: npt.NDArray[np.float64]) -> npt.NDArray[np.int64]:
        """The arg-max output of the network (sklearn's forward pass, in numpy)."""
        activation = self._scaled(rows)
        last = len(self._weights) - 1
        for layer, (weights, bias) in enumerate(zip(self._weights, self._biases, strict=True)):
            activation = activation @ weights + bias
            if layer < last:
                activation = np.maximum(activation, 0.0)
        if activation.shape[1] == 1:  # two classes: one logistic output unit
            return (activation[:, 0] > 0.0).astype(np.int64)
        return np.argmax(activation, axis=1).astype(np.int64)


def _single_class_check(labels: Sequence[str]) -> None:
    if len(set(labels)) < 2:
        raise BaselineError(
            f"behaviour cloning needs at least two different commands, got {sorted(set(labels))}"
        )


def fit_knn(
    demonstrations: Sequence[Demonstration], *, neighbours: int = KNN_NEIGHBOURS
) -> KNearestNeighboursPolicy:
    """Fit the k-nearest-neighbours cloning policy (deterministic: no random choice involved)."""
    rows, labels = training_pairs(demonstrations)
    _single_class_check(labels)
    scaler = StandardScaler().fit(rows)
    scaled = scaler.transform(rows)
    model = KNeighborsClassifier(n_neighbors=min(neighbours, len(rows)), algorithm="brute")
    model.fit(scaled, labels)
    classes = [str(label) for label in model.classes_]
    targets = np.array([classes.index(label) for label in labels], dtype=np.int64)
    return KNearestNeighboursPolicy(model, scaler, np.asarray(scaled, dtype=np.float64), targets)


def fit_mlp(
    demonstrations: Sequence[Demonstration],
    *,
    seed: int,
    hidden_layers: tuple[int, ...] = MLP_HIDDEN_LAYERS,
    max_iterations: int = MLP_MAX_ITERATIONS,
) -> MultiLayerPerceptronPolicy:
    """Fit the multi-layer-perceptron cloning policy; ``seed`` fixes its initial weights and batches."""
    rows, labels = training_pairs(demonstrations)
    _single_class_check(labels)
    scaler = StandardScaler().fit(rows)
    model = MLPClassifier(
        hidden_layer_sizes=hidden_layers,
        max_iter=max_iterations,
        learning_rate_init=MLP_LEARNING_RATE,
        random_state=seed,
    )
    with warnings.catch_warnings():
        # A cap on the iterations is part of keeping the baseline small; not converging fully is fine.
        warnings.simplefilter("ignore", ConvergenceWarning)
        model.fit(scaler.transform(rows), labels)
    return MultiLayerPerceptronPolicy(model, scaler)


@dataclass
class BallChaser:
    """The error-free straight-to-the-ball walker: turn toward the ball beyond ``tolerance``, else walk.

    It ignores obstacles; the protocol calibrates experiment 3's obstacle placement with it.
    """

    tolerance: float = TEACHER_TOLERANCE_DEG[0]
    uses_exact_percepts: bool = False

    def reset(self, situation: Situation | None = None) -> None:
        """Nothing to reset."""

    def __call__(self, percepts: npt.NDArray[np.float64]) -> Command:
        """Turn toward the ball or walk; non-finite percepts stop the robot."""
        bearing = float(percepts[1])
        if not math.isfinite(bearing):
            return IDLE
        if bearing > self.tolerance:
            return Command(turn=1)
        if bearing < -self.tolerance:
            return Command(turn=-1)
        return Command(walk=True)
