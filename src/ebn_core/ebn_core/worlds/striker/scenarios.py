"""Seeded situation sets of the striker protocol (train 1000, test 300; exp. 6 with 3 or 5 obstacles).

Situation i of a set comes from its own stream ``default_rng([seed, index, obstacles])``, so the
first n situations are the same whatever the count and any one can be made alone. Training and
test sets have different fixed seeds (``TRAIN_SEED`` / ``TEST_SEED``), and positions are drawn
from continuous ranges, so no training situation is a test situation.

- robot x ~ U(-4, 0), y ~ U(-2.5, 2.5) m, heading ~ U(-180, 180) deg;
- ball x ~ U(-1, 3), y ~ U(-2, 2) m, redrawn until at least 0.6 m from the robot's centre;
- obstacles (3 or 5): x ~ U(-1.5, 4), y ~ U(-2.5, 2.5) m, each redrawn until its centre is at
  least 0.5 m from the robot's and the ball's centres, from the goal mouth (the segment x = 4.5,
  |y| <= 0.75) and from every obstacle placed before it.
- the avoidance skill's situations: one obstacle whose gap ahead is U(0.4, 1.0) m within
  U(-30, 30) deg of the robot's heading, the ball 1.0 m beyond the obstacle's far side on the same
  ray; the robot anywhere in the robot range (heading any).
"""

from __future__ import annotations

import math
from typing import Final

import numpy as np

from ebn_core.worlds.demonstration import Pose, Situation
from ebn_core.worlds.striker.protocol import (
    AVOID_BALL_BEHIND_M,
    AVOID_GAP_M,
    AVOID_OFFSET_DEG,
    AVOID_STEP_LIMIT,
    AVOID_TEST_SEED,
    AVOID_TRAIN_SEED,
    BALL_MIN_ROBOT_DISTANCE_M,
    BALL_X_M,
    BALL_Y_M,
    GOAL_LINE_X_M,
    GOAL_POST_Y_M,
    OBSTACLE_CLEARANCE_M,
    OBSTACLE_COUNTS,
    OBSTACLE_RADIUS_M,
    OBSTACLE_SPACING_M,
    OBSTACLE_X_M,
    OBSTACLE_Y_M,
    ROBOT_HEADING_DEG,
    ROBOT_X_M,
    ROBOT_Y_M,
    STEP_LIMIT,
    STRIKER,
    STRIKER_AVOID,
    STRIKER_BOTH,
    TEST_SEED,
    TEST_SITUATIONS,
    TRAIN_SEED,
    TRAIN_SITUATIONS,
)

TRAIN: Final = "train"
TEST: Final = "test"
_MAX_DRAWS: Final = 10_000
_MM: Final = 1000.0


class StrikerScenarioError(ValueError):
    """A situation set the striker protocol does not define."""


def uniform(rng: np.random.Generator, bounds: tuple[float, float]) -> float:
    """One draw of ``rng`` in ``bounds`` (the situations' every coordinate, in their order)."""
    return float(rng.uniform(bounds[0], bounds[1]))


def mouth_distance(x: float, y: float) -> float:
    """The distance of a point (m) from the attacked goal's mouth (the segment between its posts)."""
    return math.hypot(x - GOAL_LINE_X_M, max(0.0, abs(y) - GOAL_POST_Y_M))


def striker_situation(
    split: str, index: int, *, obstacles: int = 0, seed: int | None = None, experiment: str | None = None
) -> Situation:
    """Situation ``index`` of the striker's training or test set (with 0, 3 or 5 obstacles).

    ``experiment`` labels it (default exp5, exp6 with obstacles); the label is not part of the draw.
    """
    experiment = experiment or ("exp6" if obstacles else "exp5")
    if split not in (TRAIN, TEST):
        raise StrikerScenarioError(f"unknown split {split!r}; expected {TRAIN} or {TEST}")
    if obstacles not in (0, *OBSTACLE_COUNTS):
        raise StrikerScenarioError(f"obstacle count {obstacles}; the protocol has 0, 3 or 5")
    seed = (TRAIN_SEED if split == TRAIN else TEST_SEED) if seed is None else int(seed)
    rng = np.random.default_rng([seed, index, obstacles])
    robot = (uniform(rng, ROBOT_X_M), uniform(rng, ROBOT_Y_M))
    heading = uniform(rng, ROBOT_HEADING_DEG)
    for _ in range(_MAX_DRAWS):
        ball = (uniform(rng, BALL_X_M), uniform(rng, BALL_Y_M))
        if math.dist(ball, robot) >= BALL_MIN_ROBOT_DISTANCE_M:
            break
    placed: list[tuple[float, float]] = []
    for k in range(obstacles):
        for _ in range(_MAX_DRAWS):
            candidate = (uniform(rng, OBSTACLE_X_M), uniform(rng, OBSTACLE_Y_M))
            if (
                math.dist(candidate, robot) >= OBSTACLE_SPACING_M
                and math.dist(candidate, ball) >= OBSTACLE_SPACING_M
                and mouth_distance(*candidate) >= OBSTACLE_SPACING_M
                and all(math.dist(candidate, other) >= OBSTACLE_SPACING_M for other in placed)
            ):
                placed.append(candidate)
                break
        else:  # pragma: no cover - the ranges leave ample room
            raise StrikerScenarioError(f"could not place obstacle {k} of situation {index}")
    return Situation(
        experiment,
        split,
        index,
        seed,
        Pose(robot[0] * _MM, robot[1] * _MM, heading),
        (ball[0] * _MM, ball[1] * _MM),
        tuple((x * _MM, y * _MM) for x, y in placed),
        STRIKER_BOTH if obstacles else STRIKER,
        STEP_LIMIT,
    )


def striker_situations(
    split: str,
    *,
    count: int | None = None,
    obstacles: int = 0,
    seed: int | None = None,
    start: int = 0,
    experiment: str | None = None,
) -> list[Situation]:
    """Situations ``start .. count - 1`` of a set (default count: 1000 train, 300 test)."""
    total = (TRAIN_SITUATIONS if split == TRAIN else TEST_SITUATIONS) if count is None else count
    return [
        striker_situation(split, index, obstacles=obstacles, seed=seed, experiment=experiment)
        for index in range(start, total)
    ]


def avoid_situation(split: str, index: int, *, seed: int | None = None) -> Situation:
    """Situation ``index`` of the avoidance skill's training or test set."""
    if split not in (TRAIN, TEST):
        raise StrikerScenarioError(f"unknown split {split!r}; expected {TRAIN} or {TEST}")
    seed = (AVOID_TRAIN_SEED if split == TRAIN else AVOID_TEST_SEED) if seed is None else int(seed)
    rng = np.random.default_rng([seed, index])
    for _ in range(_MAX_DRAWS):
        x, y, heading = uniform(rng, ROBOT_X_M), uniform(rng, ROBOT_Y_M), uniform(rng, ROBOT_HEADING_DEG)
        gap, offset = uniform(rng, AVOID_GAP_M), uniform(rng, AVOID_OFFSET_DEG)
        direction = math.radians(heading + offset)
        reach = gap + OBSTACLE_CLEARANCE_M
        obstacle = (x + reach * math.cos(direction), y + reach * math.sin(direction))
        beyond = reach + OBSTACLE_RADIUS_M + AVOID_BALL_BEHIND_M
        ball = (x + beyond * math.cos(direction), y + beyond * math.sin(direction))
        if all(abs(px) < 4.3 and abs(py) < 2.8 for px, py in (obstacle, ball)):
            break
    return Situation(
        STRIKER_AVOID,
        split,
        index,
        seed,
        Pose(x * _MM, y * _MM, heading),
        (ball[0] * _MM, ball[1] * _MM),
        ((obstacle[0] * _MM, obstacle[1] * _MM),),
        STRIKER_AVOID,
        AVOID_STEP_LIMIT,
    )
