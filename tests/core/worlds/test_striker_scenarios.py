"""The striker's situation sets, its teacher and bad model files / situations."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from ebn_core.worlds.demonstration import Pose, Situation
from ebn_core.worlds.striker.episode import record_striker_demonstrations, run_striker_episode
from ebn_core.worlds.striker.model import StrikerModelError, default_model_path, load_model
from ebn_core.worlds.striker.protocol import STRIKER, STRIKER_AVOID
from ebn_core.worlds.striker.scenarios import avoid_situation, striker_situation, striker_situations
from ebn_core.worlds.striker.teacher import StrikerTeacher, approach_point, approach_target
from ebn_core.worlds.striker.world import StrikerWorld, StrikerWorldError
from ebn_core.worlds.teacher import teacher_seed


def test_situations_lie_in_the_protocols_ranges_with_the_ball_away_from_the_robot() -> None:
    for situation in striker_situations("train", count=200):
        robot, (bx, by) = situation.robot, situation.ball
        assert -4000 <= robot.x <= 0 and -2500 <= robot.y <= 2500 and -180 <= robot.heading <= 180
        assert -1000 <= bx <= 3000 and -2000 <= by <= 2000
        assert math.dist((robot.x, robot.y), (bx, by)) >= 600
        assert situation.step_limit == 600 and situation.skill == STRIKER


def test_obstacles_keep_half_a_metre_from_robot_ball_mouth_and_each_other() -> None:
    for situation in striker_situations("test", count=100, obstacles=5):
        points = [(situation.robot.x, situation.robot.y), situation.ball]
        assert len(situation.obstacles) == 5
        for k, (ox, oy) in enumerate(situation.obstacles):
            assert -1500 <= ox <= 4000 and -2500 <= oy <= 2500
            assert all(math.dist((ox, oy), p) >= 500 for p in points)
            assert math.hypot(ox - 4500, max(0.0, abs(oy) - 750)) >= 500
            assert all(math.dist((ox, oy), other) >= 500 for other in situation.obstacles[:k])
        StrikerWorld(situation)  # and the world accepts it


def test_a_set_is_made_by_seed_and_index_and_training_never_meets_test() -> None:
    assert striker_situations("test", count=5) == [striker_situation("test", i) for i in range(5)]
    assert striker_situations("test", count=3, start=1)[0] == striker_situation("test", 1)
    train = {(s.robot, s.ball) for s in striker_situations("train")}
    test = {(s.robot, s.ball) for s in striker_situations("test")}
    assert len(train) == 1000 and len(test) == 300 and not train & test


def test_the_approach_point_lies_behind_the_ball_on_the_goal_line() -> None:
    point = approach_point((1.0, 0.0), (4.75, 0.0))
    assert point == pytest.approx((0.65, 0.0))


def test_the_teacher_passes_beside_a_ball_that_lies_on_its_way() -> None:
    # robot at the origin, P ahead behind the ball: the path would run over the ball
    target = approach_target((1.0, 0.05), (1.5, 0.0))
    assert target != (1.5, 0.0)
    assert target[1] == pytest.approx(0.05 - 0.45, abs=0.02)  # beside, on the far side from the ball's offset
    assert approach_target((1.0, 1.0), (1.5, 0.0)) == (1.5, 0.0)  # clear path: straight to P


def test_the_human_like_teacher_scores_from_most_test_situations() -> None:
    episodes = [
        run_striker_episode(s, StrikerTeacher(seed=teacher_seed(1, s.index)))
        for s in striker_situations("test", count=12)
    ]
    assert sum(e.succeeded for e in episodes) >= 11
    assert all(e.percept_names[:2] == ("ball.distance", "ball.bearing") for e in episodes)


def test_recorded_demonstrations_are_reproducible_one_by_one() -> None:
    both = record_striker_demonstrations(2, seed=3)
    alone = record_striker_demonstrations(2, seed=3, start=1)
    assert both[1].same_as(alone[0])


def test_the_avoidance_skill_starts_with_the_obstacle_ahead_and_ends_when_it_is_passed() -> None:
    for index in range(20):
        situation = avoid_situation("train", index)
        world = StrikerWorld(situation)
        gap, bearing = world.exact_percept_values()[4:]
        assert 395 <= gap <= 1005 and abs(bearing) <= 30.5
    demos = record_striker_demonstrations(20, seed=1, skill=STRIKER_AVOID)
    assert sum(d.succeeded for d in demos) >= 18
    assert all(d.steps <= 40 for d in demos)


def test_a_model_file_that_does_not_load_fails_with_one_line_naming_it(tmp_path: Path) -> None:
    broken = tmp_path / "broken.xml"
    broken.write_text("<mujoco><worldbody><geom type='sphere'/></worldbody>")
    with pytest.raises(StrikerModelError, match=r"broken.xml: does not load") as caught:
        load_model(broken)
    assert "\n" not in str(caught.value)
    with pytest.raises(StrikerModelError, match="no such model file"):
        load_model(tmp_path / "missing.xml")


def test_a_model_file_without_a_named_body_is_rejected(tmp_path: Path) -> None:
    text = default_model_path().read_text().replace('name="ball"', 'name="sphere"', 1)
    renamed = tmp_path / "renamed.xml"
    renamed.write_text(text)
    with pytest.raises(StrikerModelError, match=r"renamed.xml: the model has no body named 'ball'"):
        load_model(renamed)


@pytest.mark.parametrize(
    ("ball", "obstacles", "message"),
    [
        ((100.0, 0.0), (), "the robot and the ball overlap"),
        ((2000.0, 0.0), ((200.0, 0.0),), "the robot and the obstacle 0 overlap"),
        ((2000.0, 0.0), ((1000.0, 0.0), (1200.0, 0.0)), "the obstacle 0 and the obstacle 1 overlap"),
        ((9000.0, 0.0), (), "the ball at \\(9, 0\\) m is off the field"),
        ((float("nan"), 0.0), (), "not finite"),
    ],
)
def test_a_situation_with_overlapping_bodies_is_rejected(
    ball: tuple[float, float], obstacles: tuple[tuple[float, float], ...], message: str
) -> None:
    situation = Situation("exp6", "test", 7, 0, Pose(0.0, 0.0, 0.0), ball, obstacles, "striker_both", 600)
    with pytest.raises(StrikerWorldError, match=f"situation exp6-test-s0-0007: .*{message}"):
        StrikerWorld(situation)
