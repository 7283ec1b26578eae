"""Every situation set follows the bounds and rules of the protocol (PROTOCOL.md, "Experiments")."""

from __future__ import annotations

import itertools
import math

import pytest

from ebn_core.worlds.demonstration import AVOID_OBSTACLE, BOTH, GO_TO_BALL
from ebn_core.worlds.protocol import (
    EXP1_TRAIN_BALLS_MM,
    EXP3_OBSTACLE_COUNTS,
    NOISE_RATIOS,
    STEP_LIMITS,
)
from ebn_core.worlds.scenarios import (
    DEFAULT_SEEDS,
    TEST_SEEDS,
    TRAINING_SEEDS,
    ScenarioError,
    situation,
    situations,
)


def within(value: float, bounds: tuple[float, float]) -> bool:
    return bounds[0] <= value <= bounds[1]


def test_training_and_test_seeds_never_coincide() -> None:
    assert not TRAINING_SEEDS & TEST_SEEDS
    for experiment in ("exp1", "exp2"):
        assert DEFAULT_SEEDS[(experiment, "train")] != DEFAULT_SEEDS[(experiment, "test")]
    with pytest.raises(ScenarioError, match="test seed"):
        situations("exp1", "train", seed=DEFAULT_SEEDS[("exp1", "test")])


def test_exp1_training_set_interleaves_three_balls_over_120_poses() -> None:
    train = situations("exp1", "train")
    assert len(train) == 360
    for i, s in enumerate(train):
        assert s.index == i and s.split == "train" and s.skill == GO_TO_BALL
        assert s.ball == EXP1_TRAIN_BALLS_MM[i % 3]
        assert s.robot.x == -100.0
        assert within(s.robot.y, (-2000.0, 2000.0)) and within(s.robot.heading, (-90.0, 90.0))
        assert s.obstacles == () and s.step_limit == STEP_LIMITS["exp1"]
        assert s.robot == train[3 * (i // 3)].robot  # one pose, three balls
    assert len({s.robot for s in train}) == 120
    # the first n are a fair subset: every ball equally often
    first = train[:30]
    assert [sum(s.ball == b for s in first) for b in EXP1_TRAIN_BALLS_MM] == [10, 10, 10]
    with pytest.raises(ScenarioError, match="360"):
        situations("exp1", "train", count=361)


def test_exp1_test_sets_bounds_and_extended_prefix() -> None:
    test = situations("exp1", "test")
    extended = situations("exp1", "test", count=500)
    assert len(test) == 100 and len(extended) == 500
    assert extended[:100] == test
    for s in extended:
        assert within(s.robot.x, (-1000.0, 100.0)) and within(s.robot.y, (-2000.0, 2000.0))
        assert within(s.robot.heading, (-90.0, 90.0))
        assert within(s.ball[0], (750.0, 2500.0)) and within(s.ball[1], (750.0, 2500.0))
        assert s.step_limit == 150 and s.skill == GO_TO_BALL and s.obstacles == ()
    assert len({s.ball for s in extended}) == 500


def test_exp2_sets_place_the_robot_behind_the_obstacle() -> None:
    train = situations("exp2", "train")
    test = situations("exp2", "test", count=500)
    assert len(train) == 400 and len(test) == 500
    assert not {s.robot for s in train} & {s.robot for s in test}
    for s in train + test:
        assert s.obstacles == ((0.0, 0.0),) and s.ball == (3000.0, 0.0)
        gap = -s.robot.x - 300.0
        assert within(gap, (150.0, 450.0)) and s.robot.y == 0.0
        assert within(s.robot.heading, (-45.0, 45.0))
        assert s.skill == AVOID_OBSTACLE and s.step_limit == 40


@pytest.mark.parametrize("count", EXP3_OBSTACLE_COUNTS)
def test_exp3_obstacle_placement_rules(count: int) -> None:
    sets = situations("exp3", "test", obstacles=count)
    assert len(sets) == 300
    for s in sets:
        assert len(s.obstacles) == count and s.skill == BOTH and s.step_limit == 300
        assert within(s.robot.x, (-1000.0, 100.0)) and within(s.ball[0], (750.0, 2500.0))
        for x, y in s.obstacles:
            assert within(x, (s.robot.x + 300.0, s.ball[0] - 300.0))
            assert within(y, (-3000.0, 3000.0))
            assert math.hypot(x - s.robot.x, y - s.robot.y) >= 150.0 + 150.0 + 200.0
            assert math.hypot(x - s.ball[0], y - s.ball[1]) >= 50.0 + 150.0 + 200.0
        for (ax, ay), (bx, by) in itertools.combinations(s.obstacles, 2):
            assert math.hypot(ax - bx, ay - by) >= 300.0


def test_exp4_is_exp1_test_with_a_noise_ratio() -> None:
    exp1 = situations("exp1", "test")
    for ratio in NOISE_RATIOS:
        exp4 = situations("exp4", "test", noise_ratio=ratio)
        assert [(s.robot, s.ball) for s in exp4] == [(s.robot, s.ball) for s in exp1]
        assert all(s.noise_ratio == ratio and s.experiment == "exp4" for s in exp4)


def test_sets_are_reproducible_and_seeded() -> None:
    assert situations("exp3", "test", count=5, obstacles=8) == situations(
        "exp3", "test", count=5, obstacles=8
    )
    assert situations("exp1", "test", count=5, seed=77) != situations("exp1", "test", count=5)
    assert situation("exp3", "test", 42, obstacles=6) == situations("exp3", "test", count=43, obstacles=6)[42]
    assert situations("exp2", "train", count=20, start=10) == situations("exp2", "train", count=20)[10:]
    assert situation("exp1", "test", 3).name == f"exp1-test-s{DEFAULT_SEEDS[('exp1', 'test')]}-0003"


def test_sets_outside_the_protocol_are_refused() -> None:
    with pytest.raises(ScenarioError, match="no situation set 'exp4 train'"):
        situations("exp4", "train")
    with pytest.raises(ScenarioError, match="not 7"):
        situations("exp3", "test", obstacles=7)
    with pytest.raises(ScenarioError, match="obstacles is an option of exp3"):
        situations("exp1", "test", obstacles=6)
    with pytest.raises(ScenarioError, match="noise_ratio is an option of exp4"):
        situations("exp1", "test", noise_ratio=0.1)


def test_exp3_has_a_training_set_of_its_own_apart_from_the_test_set() -> None:
    train = situations("exp3", "train", count=5)
    test = situations("exp3", "test", count=5)
    assert all(s.split == "train" and s.seed == DEFAULT_SEEDS[("exp3", "train")] for s in train)
    assert {s.robot for s in train}.isdisjoint({s.robot for s in test})
    assert all(len(s.obstacles) == 10 and s.skill == "both" for s in train)
