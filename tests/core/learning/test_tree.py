"""The entropy decision tree over the fuzzy state: grouped CV, merged leaves, paths, JSON, TreePolicy."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from ebn_core.learning.discretize import PerceptIntervals
from ebn_core.learning.tree import (
    FittedTree,
    Leaf,
    LearnedTree,
    Split,
    TreeError,
    TreePolicy,
    fit_tree,
    load_tree,
    merge_leaves,
    save_tree,
)
from ebn_core.worlds.actions import Command


def _teacher_like(n: int, seed: int, error: float = 0.15) -> tuple[np.ndarray, list[str], np.ndarray]:
    """States (distance interval 0..2, bearing interval 0..4) and noisy labels that depend on bearing."""
    rng = np.random.default_rng(seed)
    distance = rng.integers(0, 3, n)
    bearing = rng.integers(0, 5, n)
    labels = np.where(bearing <= 1, "turn_right", np.where(bearing >= 3, "turn_left", "walk")).astype(object)
    wrong = rng.random(n) < error
    labels[wrong] = rng.choice(["walk", "turn_left", "turn_right"], wrong.sum())
    return np.column_stack([distance, bearing]), [str(label) for label in labels], np.arange(n) // 30


def test_the_tree_finds_the_three_regions_of_the_teacher() -> None:
    states, labels, groups = _teacher_like(6000, 1)
    tree = fit_tree(states, labels, groups, seed=0)
    paths = tree.paths([3, 5])
    assert sorted((path.ranges[1], path.leaf.label) for path in paths) == [
        ((0, 1), "turn_right"),
        ((2, 2), "walk"),
        ((3, 4), "turn_left"),
    ]
    # Distance does not matter, so no path restricts it.
    assert all(path.ranges[0] == (0, 2) for path in paths)
    assert tree.cv_accuracy is not None and 0.8 < tree.cv_accuracy < 0.95
    assert tree.cv_folds == 5


def test_sibling_leaves_with_the_same_label_are_merged_bottom_up() -> None:
    leaf = Leaf("walk", {"walk": 3.0})
    nested = Split(
        0, 1, Split(1, 0, leaf, Leaf("walk", {"walk": 2.0, "turn_left": 1.0})), Leaf("walk", {"walk": 1.0})
    )
    merged = merge_leaves(nested)
    assert merged == Leaf("walk", {"walk": 6.0, "turn_left": 1.0})
    kept = merge_leaves(Split(0, 1, leaf, Leaf("turn_left", {"turn_left": 1.0})))
    assert isinstance(kept, Split)


def test_fitting_is_deterministic_for_a_seed() -> None:
    states, labels, groups = _teacher_like(3000, 2, error=0.3)
    first = fit_tree(states, labels, groups, seed=7)
    second = fit_tree(states, labels, groups, seed=7)
    assert first.root == second.root and first.ccp_alpha == second.ccp_alpha


def test_one_demonstration_means_no_cross_validation() -> None:
    states, labels, _ = _teacher_like(300, 3)
    tree = fit_tree(states, labels, np.zeros(300, dtype=np.int64))
    assert tree.cv_accuracy is None and tree.cv_folds == 0
    assert tree.leaves() >= 3


def test_no_split_percept_gives_a_single_leaf() -> None:
    tree = fit_tree(np.zeros((5, 0), dtype=np.int64), ["walk"] * 4 + ["turn_left"], np.arange(5))
    assert tree.root == Leaf("walk", {"walk": 4.0, "turn_left": 1.0})


def test_tree_file_round_trips_and_loads_as_a_policy(tmp_path: Path) -> None:
    states, labels, groups = _teacher_like(3000, 4)
    fitted = fit_tree(states, labels, groups, resource="legs")
    intervals = (
        PerceptIntervals("ball.distance", (300.0, 1000.0)),
        PerceptIntervals("ball.bearing", (-60.0, -15.0, 15.0, 60.0)),
    )
    learned = LearnedTree(intervals, (fitted,), {"method": "tree"})
    path = tmp_path / "tree.json"
    save_tree(learned, path)
    document = json.loads(path.read_text())
    assert document["format"] == "ebn-tree" and document["trees"][0]["root"]["test"].startswith(
        "ball.bearing <="
    )
    loaded = load_tree(path)
    assert loaded.trees[0].root == fitted.root
    policy = TreePolicy(path)
    policy.reset(None)
    assert policy(np.array([2000.0, 40.0, 5000.0, 0.0])) == Command(turn=1)
    assert policy(np.array([2000.0, -40.0, 5000.0, 0.0])) == Command(turn=-1)
    assert policy(np.array([2000.0, 3.0, 5000.0, 0.0])) == Command(walk=True)
    assert policy(np.array([np.nan, 3.0, 5000.0, 0.0])) == Command()


def test_two_resource_trees_join_into_one_command() -> None:
    walk = FittedTree(
        Split(0, 1, Leaf("walk", {}), Leaf("none", {})), ("none", "walk"), 1, 0.0, None, 0, "translation"
    )
    turn = FittedTree(
        Split(0, 0, Leaf("turn_right", {}), Split(0, 1, Leaf("none", {}), Leaf("turn_left", {}))),
        ("none", "turn_left", "turn_right"),
        1,
        0.0,
        None,
        0,
        "rotation",
    )
    policy = TreePolicy(LearnedTree((PerceptIntervals("ball.bearing", (-10.0, 10.0)),), (walk, turn)))
    assert policy(np.array([0.0, -30.0, 0.0, 0.0])) == Command(walk=True, turn=-1)
    assert policy(np.array([0.0, 0.0, 0.0, 0.0])) == Command(walk=True)
    assert policy(np.array([0.0, 30.0, 0.0, 0.0])) == Command(turn=1)


def test_a_malformed_tree_file_names_the_problem(tmp_path: Path) -> None:
    path = tmp_path / "tree.json"
    path.write_text('{"format": "something-else"}')
    with pytest.raises(TreeError, match=r"tree\.json: not an ebn-tree file"):
        load_tree(path)
    path.write_text(
        '{"format": "ebn-tree", "version": 1, "percepts": [], "trees": [{"root": {"percept": "x"}}]}'
    )
    with pytest.raises(TreeError, match=r"trees\[0\].root"):
        load_tree(path)


def test_pruning_one_grown_tree_gives_the_tree_fitted_at_each_alpha() -> None:
    from ebn_core.learning.tree import candidate_alphas, grow_classifier, pruned_classifier

    rng = np.random.default_rng(4)
    states = rng.integers(0, 6, size=(400, 4)).astype(np.int64)
    noise = rng.random(400) < 0.1
    labels = ((states[:, 0] + states[:, 1] > 5) + (states[:, 2] == 3) + noise).astype(np.int64)
    weights = rng.integers(1, 5, size=400).astype(np.float64)
    for leaf_size in (1, 8):
        alphas = candidate_alphas(states, labels, weights, leaf_size)
        assert len(alphas) > 3
        grown = grow_classifier(states, labels, weights, leaf_size, 0.0, 7)
        for alpha in alphas:
            fitted, pruned = (
                grow_classifier(states, labels, weights, leaf_size, alpha, 7),
                pruned_classifier(grown, alpha),
            )
            a, b = fitted.tree_, pruned.tree_
            assert a.node_count == b.node_count
            for name in ("children_left", "children_right", "feature", "threshold", "value"):
                assert np.array_equal(getattr(a, name), getattr(b, name))
            assert np.array_equal(fitted.predict(states), pruned.predict(states))
        assert (
            grown.tree_.node_count
            == grow_classifier(states, labels, weights, leaf_size, 0.0, 7).tree_.node_count
        )


@pytest.mark.parametrize("seed", [4, 11])
def test_one_pruning_sequence_predicts_as_sklearns_pruned_tree_at_every_alpha(seed: int) -> None:
    # The cross-validation scores every alpha from one pruning sequence of the grown tree
    # (pruned_predictions) instead of sklearn's pruning per alpha: the same predictions, and the
    # sequence's alphas are sklearn's pruning path to the bit.
    from sklearn.tree._tree import ccp_pruning_path

    from ebn_core.learning.tree import (
        candidate_alphas,
        grow_classifier,
        pruned_classifier,
        pruned_predictions,
        pruning_sequence,
    )

    rng = np.random.default_rng(seed)
    states = rng.integers(0, 7, size=(600, 5)).astype(np.int64)
    noise = rng.random(600) < 0.15
    labels = ((states[:, 0] + states[:, 1] > 6) + 2 * (states[:, 2] == 3) + noise).astype(np.int64)
    weights = rng.integers(1, 6, size=600).astype(np.float64)
    for leaf_size in (1, 5, 25):
        grown = grow_classifier(states, labels, weights, leaf_size, 0.0, seed)
        tree = grown.tree_
        _, alphas = pruning_sequence(
            np.asarray(tree.children_left, dtype=np.int64),
            np.asarray(tree.children_right, dtype=np.int64),
            np.asarray(tree.weighted_n_node_samples, dtype=np.float64),
            np.asarray(tree.impurity, dtype=np.float64),
        )
        path = ccp_pruning_path(tree)["ccp_alphas"]
        assert alphas.tobytes() == path[1:].tobytes()
        candidates = candidate_alphas(states, labels, weights, leaf_size)
        # every candidate, 0, each path alpha and its neighbouring floats (the stop's edges)
        probes = sorted(
            {0.0, *candidates, *path, *np.nextafter(path, np.inf), *np.nextafter(path, -np.inf), 1.0}
        )
        probes = [alpha for alpha in probes if alpha >= 0.0]
        predicted = pruned_predictions(grown, probes, states)
        for alpha, mine in zip(probes, predicted, strict=True):
            assert np.array_equal(mine, pruned_classifier(grown, alpha).predict(states)), (leaf_size, alpha)


@pytest.mark.parametrize("resources", [1, 2])
def test_the_policys_remembered_commands_are_the_trees_predictions(resources: int) -> None:
    # TreePolicy predicts each state once and looks it up afterwards (bisect on the cuts): on
    # random percepts, on the cuts themselves and beside them it must give what the tree says.
    states, labels, groups = _teacher_like(3000, 5)
    if resources == 1:
        trees: tuple[FittedTree, ...] = (fit_tree(states, labels, groups, resource="legs"),)
    else:
        walk = [label if label == "walk" else "none" for label in labels]
        turn = [label if label != "walk" else "none" for label in labels]
        trees = (
            fit_tree(states, walk, groups, resource="translation"),
            fit_tree(states, turn, groups, resource="rotation"),
        )
    intervals = (
        PerceptIntervals("ball.distance", (300.0, 1000.0)),
        PerceptIntervals("ball.bearing", (-60.0, -15.0, 15.0, 60.0)),
    )
    policy = TreePolicy(LearnedTree(intervals, trees))
    rng = np.random.default_rng(0)
    edges = [300.0, 1000.0, -60.0, -15.0, 15.0, 60.0]
    values = [
        *rng.uniform(-2000.0, 2000.0, 300),
        *edges,
        *np.nextafter(edges, np.inf),
        *np.nextafter(edges, -np.inf),
    ]
    for distance in values[::7]:
        for bearing in values:
            percepts = np.array([distance, bearing, 5000.0, 0.0])
            expected = Command.from_actions(label for label in policy.labels(percepts) if label != "none")
            assert policy(percepts) == expected
            assert policy(percepts) == expected  # the second time from what it remembered
