"""Seeded generators of every situation set of the protocol (``PROTOCOL.md``, "Experiments").

``situations(experiment, split)`` gives a set; ``situations(..., count=n)`` its first n. Situation
i is drawn from its own stream ``default_rng([seed, index])`` (experiment 3 also mixes in the
obstacle count), so a set's first n situations are the same whatever the count (the 500 extended
test situations start with the 100 of the paper) and any situation can be made alone.

- exp1 train: 120 poses x = -100, y ~ U(-2000, 2000), heading ~ U(-90, 90), each with the three
  fixed balls, interleaved: situation i is pose i // 3 with ball i % 3 (360 in all).
- exp1 test: 100 (or 500) with robot x ~ U(-1000, 100), y ~ U(-2000, 2000), heading ~ U(-90, 90),
  ball x ~ U(750, 2500), y ~ U(750, 2500).
- exp2 train (400) and test (100/500): obstacle at (0, 0), ball at (3000, 0), robot at
  x = -(d + 300), y = 0 with gap d ~ U(150, 450), heading ~ U(-45, 45) (the direction to the
  obstacle is 0).
- exp3 test, 6, 8 or 10 obstacles, 300 each: robot and ball as exp1 test; obstacles x ~ U(robot x +
  300, ball x - 300), y ~ U(-3000, 3000), no two overlapping, none within 200 of the robot's or the
  ball's surface, each redrawn until placed.
- exp3 train (not in the paper, which trains experiment 3 on experiments 1 and 2): the same
  generator with its own seed, the situations in which corrections are taught (``ebn_core.
  experiments.corrections``) or a person teaches both goals at once.
- exp4 test: exp1's test situations (same seed) with a noise ratio, experiment label ``exp4``.
"""

from __future__ import annotations

import math
from typing import Final

import numpy as np

from ebn_core.worlds.demonstration import AVOID_OBSTACLE, BOTH, GO_TO_BALL, Pose, Situation
from ebn_core.worlds.protocol import (
    BALL_RADIUS_MM,
    EXP1_TEST_BALL_X_MM,
    EXP1_TEST_BALL_Y_MM,
    EXP1_TEST_HEADING_DEG,
    EXP1_TEST_ROBOT_X_MM,
    EXP1_TEST_ROBOT_Y_MM,
    EXP1_TRAIN_BALLS_MM,
    EXP1_TRAIN_HEADING_DEG,
    EXP1_TRAIN_POSES,
    EXP1_TRAIN_ROBOT_X_MM,
    EXP1_TRAIN_ROBOT_Y_MM,
    EXP2_BALL_MM,
    EXP2_GAP_MM,
    EXP2_HEADING_DEG,
    EXP2_OBSTACLE_MM,
    EXP2_TRAIN_DEMONSTRATIONS,
    EXP3_OBSTACLE_COUNTS,
    EXP3_OBSTACLE_X_MARGIN_MM,
    EXP3_OBSTACLE_Y_MM,
    EXP3_SITUATIONS,
    EXP3_SURFACE_CLEARANCE_MM,
    OBSTACLE_CLEARANCE_MM,
    OBSTACLE_RADIUS_MM,
    ROBOT_RADIUS_MM,
    STEP_LIMITS,
    TEST_SITUATIONS,
)

EXPERIMENTS: Final = ("exp1", "exp2", "exp3", "exp4")
TRAIN: Final = "train"
TEST: Final = "test"
SPLITS: Final = (TRAIN, TEST)

# The fixed generator seeds per (experiment, split). exp4 is exp1's test set with noise.
DEFAULT_SEEDS: Final = {
    ("exp1", TRAIN): 1000,
    ("exp1", TEST): 1001,
    ("exp2", TRAIN): 2000,
    ("exp2", TEST): 2001,
    ("exp3", TRAIN): 3000,
    ("exp3", TEST): 3001,
    ("exp4", TEST): 1001,
}
TRAINING_SEEDS: Final = frozenset(seed for (_, split), seed in DEFAULT_SEEDS.items() if split == TRAIN)
TEST_SEEDS: Final = frozenset(seed for (_, split), seed in DEFAULT_SEEDS.items() if split == TEST)
assert not TRAINING_SEEDS & TEST_SEEDS, "a training seed must never equal a test seed"

SKILL_OF: Final = {"exp1": GO_TO_BALL, "exp2": AVOID_OBSTACLE, "exp3": BOTH, "exp4": GO_TO_BALL}
DEFAULT_COUNTS: Final = {
    ("exp1", TRAIN): EXP1_TRAIN_POSES * len(EXP1_TRAIN_BALLS_MM),
    ("exp1", TEST): TEST_SITUATIONS,
    ("exp2", TRAIN): EXP2_TRAIN_DEMONSTRATIONS,
    ("exp2", TEST): TEST_SITUATIONS,
    ("exp3", TRAIN): EXP3_SITUATIONS,
    ("exp3", TEST): EXP3_SITUATIONS,
    ("exp4", TEST): TEST_SITUATIONS,
}

# Exp. 3 clearances between centres: obstacles do not overlap; none within 200 of a surface.
EXP3_OBSTACLE_SPACING_MM: Final = 2 * OBSTACLE_RADIUS_MM
EXP3_ROBOT_SPACING_MM: Final = ROBOT_RADIUS_MM + OBSTACLE_RADIUS_MM + EXP3_SURFACE_CLEARANCE_MM
EXP3_BALL_SPACING_MM: Final = BALL_RADIUS_MM + OBSTACLE_RADIUS_MM + EXP3_SURFACE_CLEARANCE_MM
_EXP3_MAX_DRAWS_PER_OBSTACLE: Final = 10_000


class ScenarioError(ValueError):
    """A situation set that the protocol does not define (the message says which and why)."""


def default_seed(experiment: str, split: str) -> int:
    """The fixed generator seed of a situation set."""
    try:
        return DEFAULT_SEEDS[(experiment, split)]
    except KeyError:
        raise ScenarioError(_unknown_set(experiment, split)) from None


def _unknown_set(experiment: str, split: str) -> str:
    known = ", ".join(f"{e} {s}" for e, s in DEFAULT_SEEDS)
    return f"no situation set '{experiment} {split}'; known: {known}"


def _rng(seed: int, *keys: int) -> np.random.Generator:
    return np.random.default_rng([seed, *keys])


def _uniform(rng: np.random.Generator, bounds: tuple[float, float]) -> float:
    return float(rng.uniform(bounds[0], bounds[1]))


def _exp1_train(seed: int, index: int) -> Situation:
    pose_index, ball_index = divmod(index, len(EXP1_TRAIN_BALLS_MM))
    rng = _rng(seed, pose_index)
    robot = Pose(
        EXP1_TRAIN_ROBOT_X_MM, _uniform(rng, EXP1_TRAIN_ROBOT_Y_MM), _uniform(rng, EXP1_TRAIN_HEADING_DEG)
    )
    return Situation(
        "exp1",
        TRAIN,
        index,
        seed,
        robot,
        EXP1_TRAIN_BALLS_MM[ball_index],
        (),
        GO_TO_BALL,
        STEP_LIMITS["exp1"],
    )


def _exp1_test_pose_and_ball(rng: np.random.Generator) -> tuple[Pose, tuple[float, float]]:
    robot = Pose(
        _uniform(rng, EXP1_TEST_ROBOT_X_MM),
        _uniform(rng, EXP1_TEST_ROBOT_Y_MM),
        _uniform(rng, EXP1_TEST_HEADING_DEG),
    )
    return robot, (_uniform(rng, EXP1_TEST_BALL_X_MM), _uniform(rng, EXP1_TEST_BALL_Y_MM))


def _exp1_test(seed: int, index: int, experiment: str, noise_ratio: float) -> Situation:
    robot, ball = _exp1_test_pose_and_ball(_rng(seed, index))
    return Situation(
        experiment, TEST, index, seed, robot, ball, (), GO_TO_BALL, STEP_LIMITS[experiment], noise_ratio
    )


def _exp2(split: str, seed: int, index: int) -> Situation:
    rng = _rng(seed, index)
    gap = _uniform(rng, EXP2_GAP_MM)
    heading = _uniform(rng, EXP2_HEADING_DEG)
    robot = Pose(EXP2_OBSTACLE_MM[0] - (gap + OBSTACLE_CLEARANCE_MM), EXP2_OBSTACLE_MM[1], heading)
    return Situation(
        "exp2",
        split,
        index,
        seed,
        robot,
        EXP2_BALL_MM,
        (EXP2_OBSTACLE_MM,),
        AVOID_OBSTACLE,
        STEP_LIMITS["exp2"],
    )


def _place_obstacles(
    rng: np.random.Generator, robot: Pose, ball: tuple[float, float], count: int
) -> tuple[tuple[float, float], ...] | None:
    x_range = (robot.x + EXP3_OBSTACLE_X_MARGIN_MM, ball[0] - EXP3_OBSTACLE_X_MARGIN_MM)
    placed: list[tuple[float, float]] = []
    for _ in range(count):
        for _attempt in range(_EXP3_MAX_DRAWS_PER_OBSTACLE):
            x, y = _uniform(rng, x_range), _uniform(rng, EXP3_OBSTACLE_Y_MM)
            if (
                math.hypot(x - robot.x, y - robot.y) >= EXP3_ROBOT_SPACING_MM
                and math.hypot(x - ball[0], y - ball[1]) >= EXP3_BALL_SPACING_MM
                and all(math.hypot(x - ox, y - oy) >= EXP3_OBSTACLE_SPACING_MM for ox, oy in placed)
            ):
                placed.append((x, y))
                break
        else:
            return None
    return tuple(placed)


def _exp3(split: str, seed: int, index: int, obstacles: int) -> Situation:
    rng = _rng(seed, obstacles, index)
    while True:
        # a robot and ball too close in x for the obstacles to fit are drawn again (never seen with
        # the protocol's ranges, but the loop must end on any seed)
        robot, ball = _exp1_test_pose_and_ball(rng)
        placed = _place_obstacles(rng, robot, ball, obstacles)
        if placed is not None:
            return Situation("exp3", split, index, seed, robot, ball, placed, BOTH, STEP_LIMITS["exp3"])


def situation(
    experiment: str,
    split: str,
    index: int,
    *,
    seed: int | None = None,
    obstacles: int | None = None,
    noise_ratio: float = 0.0,
) -> Situation:
    """Situation ``index`` of a set (the same as ``situations(...)[index]``)."""
    return situations(
        experiment,
        split,
        count=index + 1,
        seed=seed,
        obstacles=obstacles,
        noise_ratio=noise_ratio,
        start=index,
    )[0]


def situations(
    experiment: str,
    split: str,
    *,
    count: int | None = None,
    seed: int | None = None,
    obstacles: int | None = None,
    noise_ratio: float = 0.0,
    start: int = 0,
) -> list[Situation]:
    """The situations ``start .. count - 1`` of a set of the protocol.

    Args:
        experiment: ``exp1`` .. ``exp4``.
        split: ``train`` (exp1, exp2, exp3) or ``test`` (all).
        count: How many (default: the protocol's size; test sets may go to 500 and beyond).
        seed: The generator seed (default: the set's fixed seed). A training set never takes a
            test set's seed.
        obstacles: exp3 only: 6, 8 or 10 (default 10).
        noise_ratio: exp4 only: the perception noise ratio written into each situation.
        start: The index of the first situation returned.

    Raises:
        ScenarioError: The set, count or option is not one of the protocol's.
    """
    if (experiment, split) not in DEFAULT_SEEDS:
        raise ScenarioError(_unknown_set(experiment, split))
    seed = default_seed(experiment, split) if seed is None else int(seed)
    if split == TRAIN and seed in TEST_SEEDS:
        raise ScenarioError(f"seed {seed} is a test seed; a training set must use another seed")
    count = DEFAULT_COUNTS[(experiment, split)] if count is None else int(count)
    if count < 0 or start < 0:
        raise ScenarioError(f"count and start must be >= 0, not {count} and {start}")
    if experiment == "exp1" and split == TRAIN and count > DEFAULT_COUNTS[(experiment, split)]:
        raise ScenarioError(f"exp1 train has {DEFAULT_COUNTS[(experiment, split)]} situations, not {count}")
    if obstacles is not None and experiment != "exp3":
        raise ScenarioError(f"obstacles is an option of exp3, not of {experiment}")
    if noise_ratio and experiment != "exp4":
        raise ScenarioError(f"noise_ratio is an option of exp4, not of {experiment}")
    if not (math.isfinite(noise_ratio) and noise_ratio >= 0.0):
        raise ScenarioError(f"noise_ratio must be a finite number >= 0, not {noise_ratio}")
    indices = range(start, count)
    if experiment == "exp1":
        if split == TRAIN:
            return [_exp1_train(seed, i) for i in indices]
        return [_exp1_test(seed, i, "exp1", 0.0) for i in indices]
    if experiment == "exp2":
        return [_exp2(split, seed, i) for i in indices]
    if experiment == "exp3":
        obstacle_count = EXP3_OBSTACLE_COUNTS[-1] if obstacles is None else int(obstacles)
        if obstacle_count not in EXP3_OBSTACLE_COUNTS:
            raise ScenarioError(
                f"exp3 places {', '.join(map(str, EXP3_OBSTACLE_COUNTS))} obstacles, not {obstacle_count}"
            )
        return [_exp3(split, seed, i, obstacle_count) for i in indices]
    return [_exp1_test(seed, i, "exp4", float(noise_ratio)) for i in indices]
