"""The decision tree over the fuzzy state (paper section 3), and the tree as a behaviour.

The paper induces a C4.5 tree (RapidMiner) from the demonstration pairs and turns each
root-to-leaf path into a competence module. Here the tree is scikit-learn's
``DecisionTreeClassifier(criterion="entropy")`` over the state l_t of each pair, one ordinal
feature per split percept (the index of its best-matching interval, paper eq. 6), so a test
"interval <= k" keeps adjacent intervals together and becomes one proposition for their union.

Growth is limited by pre-pruning (a minimal leaf size) and cost-complexity pruning; both are
chosen by cross-validation grouped by demonstration (steps of one demonstration are never split
between training and validation, they are far from independent), taking the simplest setting whose
accuracy lies within one standard error of the best. Because the features take few values, the
pairs are aggregated into distinct (state, label) rows with weights before fitting, which makes
every fit cheap; the leaf size is then a weight, ``min_weight_fraction_leaf``. scikit-learn never
merges sibling leaves that predict the same label; :func:`merge_leaves` does, so the network gets
one module where the tree would have two with the same action.

The tree is saved as JSON (never pickle) and loads as :class:`TreePolicy`, the behaviour the
paper compares the network with: percepts -> crisp intervals -> the leaf's action(s).
"""

from __future__ import annotations

import bisect
import copy
import json
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Final

import numpy as np
import numpy.typing as npt

from ebn_core.ebn.jit import COMPILED_FROM_ROWS, lazy_njit
from ebn_core.learning.discretize import PerceptIntervals
from ebn_core.worlds.actions import Command
from ebn_core.worlds.demonstration import Situation
from ebn_core.worlds.protocol import PERCEPT_NAMES

if TYPE_CHECKING:  # scikit-learn is imported where a tree is fitted: loading and running one needs none
    from sklearn.tree import DecisionTreeClassifier

TREE_FORMAT: Final = "ebn-tree"
TREE_VERSION: Final = 1
NO_ACTION: Final = "none"  # the label of "this resource does nothing" in a per-resource tree
DEFAULT_LEAF_SIZES: Final = (1, 5, 25)
MAX_ALPHAS: Final = 12
DEFAULT_FOLDS: Final = 5


class TreeError(ValueError):
    """A tree that cannot be fitted, or a tree file that is malformed."""


@dataclass(frozen=True)
class Leaf:
    """A leaf: the label it predicts and the (weighted) pair counts per label that reached it."""

    label: str
    counts: dict[str, float]

    @property
    def weight(self) -> float:
        """The number of pairs that reached the leaf."""
        return float(sum(self.counts.values()))


@dataclass(frozen=True)
class Split:
    """An inner node: pairs whose interval index of ``feature`` is <= ``at_most`` go to ``low``."""

    feature: int
    at_most: int
    low: Node
    high: Node


Node = Leaf | Split


@dataclass(frozen=True)
class TreePath:
    """A root-to-leaf path: per feature the inclusive interval range it allows, and its leaf."""

    ranges: tuple[tuple[int, int], ...]
    leaf: Leaf


@dataclass(frozen=True)
class FittedTree:
    """One pruned, merged tree and how it was chosen."""

    root: Node
    classes: tuple[str, ...]
    min_samples_leaf: int
    ccp_alpha: float
    cv_accuracy: float | None
    cv_folds: int
    resource: str = ""
    grid: tuple[tuple[int, float, float], ...] = ()

    def paths(self, sizes: Sequence[int]) -> list[TreePath]:
        """Root-to-leaf paths, low branch first; ``sizes`` is the interval count of each feature."""
        found: list[TreePath] = []

        def walk(node: Node, ranges: list[tuple[int, int]]) -> None:
            if isinstance(node, Leaf):
                found.append(TreePath(tuple(ranges), node))
                return
            low, high = ranges[node.feature]
            left = list(ranges)
            left[node.feature] = (low, min(high, node.at_most))
            walk(node.low, left)
            right = list(ranges)
            right[node.feature] = (max(low, node.at_most + 1), high)
            walk(node.high, right)

        walk(self.root, [(0, size - 1) for size in sizes])
        return found

    def leaves(self) -> int:
        """The number of leaves."""
        return _count_leaves(self.root)

    def predict(self, states: npt.NDArray[np.int64]) -> list[str]:
        """The label of each state row (interval indices per feature)."""
        return [_predict_row(self.root, row) for row in np.atleast_2d(states)]


def _count_leaves(node: Node) -> int:
    if isinstance(node, Leaf):
        return 1
    return _count_leaves(node.low) + _count_leaves(node.high)


def _predict_row(node: Node, row: npt.NDArray[np.int64] | Sequence[int]) -> str:
    while isinstance(node, Split):
        node = node.low if row[node.feature] <= node.at_most else node.high
    return node.label


def merge_leaves(node: Node) -> Node:
    """Merge sibling leaves that predict the same label, bottom-up (so merges can cascade)."""
    if isinstance(node, Leaf):
        return node
    low, high = merge_leaves(node.low), merge_leaves(node.high)
    if isinstance(low, Leaf) and isinstance(high, Leaf) and low.label == high.label:
        counts = dict(low.counts)
        for label, count in high.counts.items():
            counts[label] = counts.get(label, 0.0) + count
        return Leaf(low.label, counts)
    return Split(node.feature, node.at_most, low, high)


def _from_sklearn(model: DecisionTreeClassifier) -> Node:
    structure = model.tree_
    classes = [str(label) for label in model.classes_]

    def build(index: int) -> Node:
        left, right = int(structure.children_left[index]), int(structure.children_right[index])
        if left == -1:
            weights = structure.value[index][0] * structure.weighted_n_node_samples[index]
            counts = {label: float(round(weight, 9)) for label, weight in zip(classes, weights, strict=True)}
            counts = {label: weight for label, weight in counts.items() if weight > 0}
            # Ties between labels go to the first class, as in scikit-learn's predict.
            label = classes[int(np.argmax(structure.value[index][0]))]
            return Leaf(label, counts)
        # The features are integer interval indices, so threshold k + 0.5 means "index <= k".
        at_most = math.floor(float(structure.threshold[index]))
        return Split(int(structure.feature[index]), at_most, build(left), build(right))

    return build(0)


def _aggregate(
    keys: npt.NDArray[np.int64], weights: npt.NDArray[np.float64] | None = None
) -> tuple[npt.NDArray[np.int64], npt.NDArray[np.float64], npt.NDArray[np.int64]]:
    """Distinct rows of non-negative integer ``keys``, the summed weight of each, and each row's index.

    The rows are packed into one int64 per row (mixed radix) so that one 1-D sort finds them: an
    order of magnitude faster than ``np.unique(axis=0)`` on a million rows.
    """
    radices = keys.max(axis=0) + 1 if len(keys) else np.ones(keys.shape[1], dtype=np.int64)
    if float(np.prod(radices.astype(np.float64))) < 2.0**62:
        packed = np.zeros(len(keys), dtype=np.int64)
        for column, radix in enumerate(radices):
            packed = packed * int(radix) + keys[:, column]
        _, first, inverse = np.unique(packed, return_index=True, return_inverse=True)
        unique = keys[first]
    else:  # too many combinations to pack: the general (slower) path
        unique, inverse = np.unique(keys, axis=0, return_inverse=True)
    inverse = inverse.ravel()
    summed = np.bincount(inverse, weights=weights, minlength=len(unique)).astype(np.float64)
    return unique, summed, inverse


def grow_classifier(
    states: npt.NDArray[np.int64],
    labels: npt.NDArray[np.int64],
    weights: npt.NDArray[np.float64],
    leaf_size: int,
    alpha: float,
    seed: int,
) -> DecisionTreeClassifier:
    """scikit-learn's entropy tree on the coded states: leaves of at least ``leaf_size`` of the
    weight, pruned at ``alpha`` (minimal cost-complexity), ``seed`` its random state."""
    from sklearn.tree import DecisionTreeClassifier

    total = float(weights.sum())
    model = DecisionTreeClassifier(
        criterion="entropy",
        min_weight_fraction_leaf=min(0.5, leaf_size / total) if leaf_size > 1 else 0.0,
        ccp_alpha=alpha,
        random_state=seed,
    )
    return model.fit(states, labels, sample_weight=weights)


def pruned_classifier(grown: DecisionTreeClassifier, alpha: float) -> DecisionTreeClassifier:
    """The tree ``grow_classifier`` gives at ``alpha``, from the one it grew at 0 (same data, seed).

    A DecisionTreeClassifier grows its tree without looking at ``ccp_alpha`` and prunes it at
    the end of ``fit`` (``_prune_tree``, which replaces ``tree_`` by a pruned copy), so growing
    once and pruning a shallow copy per alpha gives the same trees as one fit per alpha at a
    fraction of the cost (tests/core/learning checks the predictions and the node counts).
    """
    if alpha == 0.0:
        return grown
    model = copy.copy(grown)
    model.ccp_alpha = alpha
    model._prune_tree()  # sklearn's own pruning step of fit (pinned sklearn)
    return model


def candidate_alphas(
    states: npt.NDArray[np.int64],
    labels: npt.NDArray[np.int64],
    weights: npt.NDArray[np.float64],
    leaf_size: int,
) -> list[float]:
    """The pruning alphas worth trying: the grown tree's effective alphas (at most MAX_ALPHAS,
    spread over them), without the last, which prunes to the root; [0.0] when there are none."""
    from sklearn.tree._tree import ccp_pruning_path

    model = grow_classifier(states, labels, weights, leaf_size, 0.0, 0)
    # what model.cost_complexity_pruning_path(states, labels, weights) returns, without its refit
    # of the same tree (a clone at ccp_alpha 0, the same data and random_state: the same tree)
    ccp_alphas = ccp_pruning_path(model.tree_)["ccp_alphas"]
    alphas = sorted({max(0.0, float(alpha)) for alpha in ccp_alphas})
    if alphas and alphas[-1] > 0:
        alphas = alphas[:-1]  # the last alpha prunes to the root: never a useful behaviour
    if len(alphas) > MAX_ALPHAS:
        picks = np.unique(np.linspace(0, len(alphas) - 1, MAX_ALPHAS).round().astype(int))
        alphas = [alphas[index] for index in picks]
    return alphas or [0.0]


@lazy_njit
def pruning_sequence(children_left, children_right, weighted, impurity):  # type: ignore[no-untyped-def]
    """The steps of scikit-learn's minimal cost-complexity pruning of a grown tree: the node each
    step collapses into a leaf and its effective alpha, in order.

    ``_cost_complexity_prune`` of sklearn/tree/_tree.pyx (the pinned version), operation for
    operation (the same sums in the same order, the same first-minimum choice), without its stop:
    pruning at ``ccp_alpha`` performs the steps before the first whose alpha exceeds it.
    """
    n_nodes = len(children_left)
    total = weighted[0]
    r_node = np.empty(n_nodes)
    for i in range(n_nodes):
        r_node[i] = weighted[i] * impurity[i] / total
    parent = np.full(n_nodes, -1, dtype=np.int64)
    leaf = np.zeros(n_nodes, dtype=np.bool_)
    for i in range(n_nodes):
        if children_left[i] == -1:
            leaf[i] = True
        else:
            parent[children_left[i]] = i
            parent[children_right[i]] = i
    n_leaves = np.zeros(n_nodes, dtype=np.int64)
    r_branch = np.zeros(n_nodes)
    for i in range(n_nodes):
        if not leaf[i]:
            continue
        r_branch[i] = r_node[i]
        current = r_node[i]
        node = i
        while node != 0:
            up = parent[node]
            r_branch[up] += current
            n_leaves[up] += 1
            node = up
    candidate = ~leaf
    in_subtree = np.ones(n_nodes, dtype=np.bool_)
    pruned = np.empty(n_nodes, dtype=np.int64)
    alphas = np.empty(n_nodes)
    count = 0
    stack = np.empty(n_nodes, dtype=np.int64)
    while candidate[0]:
        effective = 1.7976931348623157e308  # np.finfo(np.float64).max, as sklearn starts
        chosen = 0
        for i in range(n_nodes):
            if not candidate[i]:
                continue
            subtree_alpha = (r_node[i] - r_branch[i]) / (n_leaves[i] - 1)
            if subtree_alpha < effective:
                effective = subtree_alpha
                chosen = i
        pruned[count] = chosen
        alphas[count] = effective
        count += 1
        top = 0
        stack[top] = chosen
        top += 1
        while top:
            top -= 1
            node = stack[top]
            if not in_subtree[node]:
                continue
            candidate[node] = False
            in_subtree[node] = False
            if children_left[node] != -1:
                stack[top] = children_left[node]
                stack[top + 1] = children_right[node]
                top += 2
        in_subtree[chosen] = True
        pruned_leaves = n_leaves[chosen] - 1
        n_leaves[chosen] = 0
        r_diff = r_node[chosen] - r_branch[chosen]
        r_branch[chosen] = r_node[chosen]
        node = parent[chosen]
        while node != -1:
            n_leaves[node] -= pruned_leaves
            r_branch[node] += r_diff
            node = parent[node]
    return pruned[:count], alphas[:count]


@lazy_njit
def _pruned_leaves(children_left, children_right, pruned, steps, leaves):  # type: ignore[no-untyped-def]
    """The leaf of the tree pruned by the first ``steps`` pruning steps that each row reaches, from
    the grown tree's leaf of the row: its highest ancestor (or itself) collapsed by those steps."""
    n_nodes = len(children_left)
    collapsed = np.zeros(n_nodes, dtype=np.bool_)
    for k in range(steps):
        collapsed[pruned[k]] = True
    top = np.full(n_nodes, -1, dtype=np.int64)  # the highest collapsed node on the way to a node
    stack = np.empty(n_nodes, dtype=np.int64)
    stack[0] = 0
    size = 1
    while size:
        size -= 1
        node = stack[size]
        if top[node] < 0 and collapsed[node]:
            top[node] = node
        if children_left[node] != -1:
            for child in (children_left[node], children_right[node]):
                top[child] = top[node]
                stack[size] = child
                size += 1
    out = np.empty(len(leaves), dtype=np.int64)
    for row in range(len(leaves)):
        reached = top[leaves[row]]
        out[row] = leaves[row] if reached < 0 else reached
    return out


def pruned_predictions(
    grown: DecisionTreeClassifier, alphas: Sequence[float], states: npt.NDArray[np.int64]
) -> list[npt.NDArray[np.int64]]:
    """``pruned_classifier(grown, alpha).predict(states)`` for each alpha, from one pruning sequence.

    The tree pruned at alpha is the grown tree with the pruning steps before the first whose
    effective alpha exceeds alpha performed (none at alpha 0: ``_prune_tree`` returns at once);
    its nodes keep the grown tree's values, so a row's prediction is the class of the largest
    value of the highest collapsed node on its way to its grown leaf (tests/core/learning checks
    this against scikit-learn's pruning at every alpha).
    """
    if len(states) < COMPILED_FROM_ROWS:
        # few rows: scikit-learn's own pruning per alpha (the same predictions, tested), and numba
        # is never loaded (ebn learn on a few bags)
        return [np.asarray(pruned_classifier(grown, alpha).predict(states)) for alpha in alphas]
    tree = grown.tree_
    left = np.asarray(tree.children_left, dtype=np.int64)
    right = np.asarray(tree.children_right, dtype=np.int64)
    pruned, steps_alpha = pruning_sequence(
        left,
        right,
        np.asarray(tree.weighted_n_node_samples, dtype=np.float64),
        np.asarray(tree.impurity, dtype=np.float64),
    )
    leaves = np.asarray(grown.apply(states), dtype=np.int64)
    node_class = grown.classes_.take(np.argmax(tree.value[:, 0, :], axis=1), axis=0)
    predictions = []
    for alpha in alphas:
        steps = 0
        if alpha != 0.0:
            while steps < len(steps_alpha) and not alpha < steps_alpha[steps]:
                steps += 1
        predictions.append(node_class[_pruned_leaves(left, right, pruned, steps, leaves)])
    return predictions


def fit_tree(
    states: npt.NDArray[np.int64],
    labels: Sequence[str],
    groups: npt.NDArray[np.int64],
    *,
    seed: int = 0,
    leaf_sizes: Sequence[int] = DEFAULT_LEAF_SIZES,
    folds: int = DEFAULT_FOLDS,
    resource: str = "",
) -> FittedTree:
    """Fit the entropy tree, choosing leaf size and pruning by cross-validation grouped by demonstration.

    Args:
        states: interval index of each split percept per pair, shape (N, F) (F may be 0).
        labels: the action label of each pair.
        groups: the demonstration of each pair (rows of one group never straddle folds).
        seed: the seed of the fold shuffle and of scikit-learn's tie-breaking.
        leaf_sizes: candidate minimal leaf sizes (in pairs).
        folds: the number of folds (fewer when there are fewer demonstrations).
        resource: which resource the tree decides for (kept for reports and the file).

    Returns:
        The tree with merged sibling leaves and the chosen setting with its grouped-CV accuracy.
    """
    states = np.asarray(states, dtype=np.int64).reshape(len(labels), -1)
    if len(labels) == 0:
        raise TreeError("no demonstration pairs to learn a tree from")
    classes, codes = np.unique(np.asarray(labels, dtype=str), return_inverse=True)
    class_names = tuple(str(label) for label in classes)
    if states.shape[1] == 0:
        return _one_leaf(codes, class_names, resource)
    rows = _weighted_rows(states, codes, np.asarray(groups, dtype=np.int64))
    n_folds = min(folds, len(rows.groups))
    grid: list[tuple[int, float, float, float]] = []
    if n_folds >= 2 and len(classes) > 1:
        grid = _cross_validate(rows, n_folds, leaf_sizes, seed)
    leaf_size, alpha, cv_accuracy = _one_standard_error(grid)
    model = grow_classifier(rows.states, rows.codes, rows.weights, leaf_size, alpha, seed)
    model.classes_ = np.asarray(class_names)  # codes -> label names for the conversion
    root = merge_leaves(_from_sklearn(model))
    return FittedTree(
        root,
        class_names,
        leaf_size,
        alpha,
        cv_accuracy,
        n_folds if grid else 0,
        resource,
        tuple((size, a, mean) for size, a, mean, _ in grid),
    )


def _one_leaf(codes: npt.NDArray[np.int64], class_names: tuple[str, ...], resource: str) -> FittedTree:
    """No percept was split: the tree is one leaf, the most frequent label."""
    counts = np.bincount(codes, minlength=len(class_names)).astype(np.float64)
    leaf = Leaf(
        class_names[int(np.argmax(counts))],
        {c: float(n) for c, n in zip(class_names, counts, strict=True)},
    )
    return FittedTree(leaf, class_names, 1, 0.0, float(counts.max() / counts.sum()), 0, resource)


@dataclass(frozen=True)
class _WeightedRows:
    """The pairs aggregated for fitting: distinct (state, label) rows with their counts, and the
    distinct (demonstration, state, label) rows that folds select from."""

    states: npt.NDArray[np.int64]  # distinct (state, label) rows: the state part (D, F)
    codes: npt.NDArray[np.int64]  # ... and the label code (D,)
    weights: npt.NDArray[np.float64]  # pairs behind each distinct row (D,)
    grouped: npt.NDArray[np.int64]  # distinct (demonstration, state, label) rows (G, 1 + F + 1)
    grouped_weights: npt.NDArray[np.float64]  # pairs behind each (G,)
    row_of_grouped: npt.NDArray[np.int64]  # the distinct (state, label) row of each grouped row (G,)
    groups: npt.NDArray[np.int64]  # the distinct demonstrations


def _weighted_rows(
    states: npt.NDArray[np.int64], codes: npt.NDArray[np.int64], groups: npt.NDArray[np.int64]
) -> _WeightedRows:
    features = states.shape[1]
    # One row per (demonstration, state, label) with its count: folds select demonstrations.
    keys = np.concatenate(
        [np.unique(groups, return_inverse=True)[1][:, None], states, codes[:, None]], axis=1
    )
    grouped, grouped_weights, _ = _aggregate(keys)
    # Every fold fits on the distinct (state, label) rows of the whole set, weighted by the fold's
    # counts (rows absent from the fold dropped): one bincount per fold instead of a sort.
    all_rows, all_weights, row_of_grouped = _aggregate(grouped[:, 1:], grouped_weights)
    return _WeightedRows(
        all_rows[:, :features],
        all_rows[:, features],
        all_weights,
        grouped,
        grouped_weights,
        row_of_grouped,
        np.unique(groups),
    )


def _cross_validate(
    rows: _WeightedRows, n_folds: int, leaf_sizes: Sequence[int], seed: int
) -> list[tuple[int, float, float, float]]:
    """(leaf size, alpha, mean accuracy, its standard error) of every setting, over grouped folds."""
    from sklearn.model_selection import GroupKFold

    splitter = GroupKFold(n_splits=n_folds, shuffle=True, random_state=seed)
    fold_indices = list(splitter.split(rows.grouped, groups=rows.grouped[:, 0]))
    size = len(rows.codes)
    grid: list[tuple[int, float, float, float]] = []
    for leaf_size in leaf_sizes:
        alphas = candidate_alphas(rows.states, rows.codes, rows.weights, leaf_size)
        scores = np.zeros((len(alphas), n_folds))
        for fold, (train, test) in enumerate(fold_indices):
            train_weights = np.bincount(
                rows.row_of_grouped[train], rows.grouped_weights[train], minlength=size
            ).astype(np.float64)
            test_weights = np.bincount(
                rows.row_of_grouped[test], rows.grouped_weights[test], minlength=size
            ).astype(np.float64)
            present = train_weights > 0
            # one grown tree per fold, pruned at each alpha: what fitting at each alpha does
            states, codes = rows.states[present], rows.codes[present]
            grown = grow_classifier(states, codes, train_weights[present], leaf_size, 0.0, seed)
            for index, predicted in enumerate(pruned_predictions(grown, alphas, rows.states)):
                correct = predicted == rows.codes
                scores[index, fold] = float(test_weights[correct].sum() / test_weights.sum())
        for index, alpha in enumerate(alphas):
            mean = float(scores[index].mean())
            error = float(scores[index].std(ddof=1) / math.sqrt(n_folds)) if n_folds > 1 else 0.0
            grid.append((leaf_size, alpha, mean, error))
    return grid


def _one_standard_error(grid: Sequence[tuple[int, float, float, float]]) -> tuple[int, float, float | None]:
    """The most pruned setting still within one standard error of the best: (leaf size, alpha,
    its accuracy); without a grid (too few demonstrations or one label) no pruning, no accuracy."""
    if not grid:
        return 1, 0.0, None
    best = max(grid, key=lambda entry: entry[2])
    eligible = [entry for entry in grid if entry[2] >= best[2] - best[3]]
    leaf_size, alpha, accuracy, _ = max(eligible, key=lambda entry: (entry[1], entry[0]))
    return leaf_size, alpha, accuracy


def _node_to_json(node: Node, intervals: Sequence[PerceptIntervals]) -> dict[str, Any]:
    if isinstance(node, Leaf):
        return {"leaf": node.label, "counts": dict(sorted(node.counts.items()))}
    feature = intervals[node.feature]
    test = f"{feature.percept} <= {feature.cuts[node.at_most]:g}" if node.at_most < len(feature.cuts) else ""
    return {
        "percept": feature.percept,
        "interval_at_most": node.at_most,
        "test": test,
        "low": _node_to_json(node.low, intervals),
        "high": _node_to_json(node.high, intervals),
    }


def _node_from_json(entry: Any, percepts: Sequence[str], where: str) -> Node:
    if not isinstance(entry, dict):
        raise TreeError(f"{where}: a node must be a mapping")
    if "leaf" in entry:
        counts = entry.get("counts", {})
        if not isinstance(counts, dict):
            raise TreeError(f"{where}.counts: must map labels to counts")
        return Leaf(str(entry["leaf"]), {str(k): float(v) for k, v in counts.items()})
    try:
        feature = percepts.index(str(entry["percept"]))
        at_most = int(entry["interval_at_most"])
    except (KeyError, ValueError, TypeError) as error:
        raise TreeError(
            f"{where}: needs 'percept' (one of the file's percepts) and 'interval_at_most'"
        ) from error
    return Split(
        feature,
        at_most,
        _node_from_json(entry.get("low"), percepts, f"{where}.low"),
        _node_from_json(entry.get("high"), percepts, f"{where}.high"),
    )


@dataclass(frozen=True)
class LearnedTree:
    """The learned tree(s) with the crisp intervals they test: what the tree file holds.

    With one resource there is one tree whose leaves are actions; with two there is one tree per
    resource (translation: walk or none; rotation: a turn or none).
    """

    intervals: tuple[PerceptIntervals, ...]
    trees: tuple[FittedTree, ...]
    source: dict[str, Any] = field(default_factory=dict)
    percept_names: tuple[str, ...] = PERCEPT_NAMES  # the columns of the percept vectors it reads

    def to_json(self) -> dict[str, Any]:
        """The readable document saved by :func:`save_tree`."""
        document = self._document()
        if self.percept_names != PERCEPT_NAMES:  # a skill's; the paper's tree files stay as they were
            document["percept_names"] = list(self.percept_names)
        return document

    def _document(self) -> dict[str, Any]:
        return {
            "format": TREE_FORMAT,
            "version": TREE_VERSION,
            "percepts": [
                {"percept": entry.percept, "cuts": list(entry.cuts), "names": list(entry.names)}
                for entry in self.intervals
            ],
            "trees": [
                {
                    "resource": tree.resource,
                    "classes": list(tree.classes),
                    "min_samples_leaf": tree.min_samples_leaf,
                    "ccp_alpha": tree.ccp_alpha,
                    "cv_accuracy": tree.cv_accuracy,
                    "cv_folds": tree.cv_folds,
                    "leaves": tree.leaves(),
                    "root": _node_to_json(tree.root, self.intervals),
                }
                for tree in self.trees
            ],
            "source": self.source,
        }


class TreePolicy:
    """The decision tree as a behaviour (paper section 4): percepts -> crisp intervals -> actions.

    With two resources the command joins the actions of the per-resource trees. Accepts a
    :class:`LearnedTree` or a tree file's path.
    """

    def __init__(self, tree: LearnedTree | str | Path) -> None:
        self.tree = tree if isinstance(tree, LearnedTree) else load_tree(tree)
        self._columns = [self.tree.percept_names.index(entry.percept) for entry in self.tree.intervals]
        self._cuts = [np.asarray(entry.cuts, dtype=np.float64) for entry in self.tree.intervals]
        # A step's command depends only on its state (the interval indices), of which a tree has
        # few: each is predicted once, then looked up (bisect on the same cuts as searchsorted).
        self._cut_lists = [[float(cut) for cut in cuts] for cuts in self._cuts]
        self._commands: dict[tuple[int, ...], Command] = {}

    def reset(self, situation: Situation | None = None) -> None:
        """Nothing to reset: the tree has no memory (the network has: activation, thresholds)."""

    def state(self, percepts: npt.ArrayLike) -> list[int]:
        """The crisp interval index of each split percept for one percept vector."""
        row = np.asarray(percepts, dtype=np.float64)
        return [
            int(np.searchsorted(cuts, row[column], side="left"))
            for cuts, column in zip(self._cuts, self._columns, strict=True)
        ]

    def labels(self, percepts: npt.ArrayLike) -> list[str]:
        """The label each tree predicts for one percept vector."""
        state = self.state(percepts)
        return [_predict_row(tree.root, state) for tree in self.tree.trees]

    def __call__(self, percepts: npt.NDArray[np.float64]) -> Command:
        """The command for one step's percepts (idle when a percept is not finite)."""
        row = np.asarray(percepts, dtype=np.float64).tolist()
        if not all(math.isfinite(value) for value in row):
            return Command()
        state = tuple(
            bisect.bisect_left(cuts, row[column])
            for cuts, column in zip(self._cut_lists, self._columns, strict=True)
        )
        command = self._commands.get(state)
        if command is None:
            actions = [_predict_row(tree.root, state) for tree in self.tree.trees]
            command = Command.from_actions(label for label in actions if label != NO_ACTION)
            self._commands[state] = command
        return command


def save_tree(tree: LearnedTree, path: str | Path) -> None:
    """Write the learned tree as indented JSON."""
    Path(path).write_text(json.dumps(tree.to_json(), indent=2) + "\n", encoding="utf-8")


def load_tree(path: str | Path) -> LearnedTree:
    """Read a tree file written by :func:`save_tree`; errors name the file and field."""
    file = Path(path)
    try:
        document = json.loads(file.read_text(encoding="utf-8"))
    except OSError as error:
        raise TreeError(f"{file}: cannot read ({error.strerror or error})") from error
    except json.JSONDecodeError as error:
        raise TreeError(f"{file}: not valid JSON ({error})") from error
    if not isinstance(document, dict) or document.get("format") != TREE_FORMAT:
        raise TreeError(f"{file}: not an {TREE_FORMAT} file (field 'format')")
    if document.get("version") != TREE_VERSION:
        raise TreeError(f"{file}: version {document.get('version')!r} is not {TREE_VERSION}")
    try:
        intervals = tuple(
            PerceptIntervals(
                str(entry["percept"]),
                tuple(float(c) for c in entry["cuts"]),
                tuple(str(n) for n in entry.get("names", [])),
            )
            for entry in document["percepts"]
        )
    except (KeyError, TypeError, ValueError) as error:
        raise TreeError(f"{file}: percepts: {error}") from error
    percept_names = tuple(str(name) for name in document.get("percept_names", PERCEPT_NAMES))
    for entry in intervals:
        if entry.percept not in percept_names:
            raise TreeError(f"{file}: percepts: unknown percept {entry.percept!r}")
    names = [entry.percept for entry in intervals]
    trees = []
    for index, entry in enumerate(document.get("trees", [])):
        where = f"{file}: trees[{index}]"
        if not isinstance(entry, dict):
            raise TreeError(f"{where}: must be a mapping")
        root = _node_from_json(entry.get("root"), names, f"{where}.root")
        trees.append(
            FittedTree(
                root,
                tuple(str(c) for c in entry.get("classes", [])),
                int(entry.get("min_samples_leaf", 1)),
                float(entry.get("ccp_alpha", 0.0)),
                None if entry.get("cv_accuracy") is None else float(entry["cv_accuracy"]),
                int(entry.get("cv_folds", 0)),
                str(entry.get("resource", "")),
            )
        )
    if not trees:
        raise TreeError(f"{file}: trees: needs at least one tree")
    return LearnedTree(intervals, tuple(trees), dict(document.get("source", {})), percept_names)
