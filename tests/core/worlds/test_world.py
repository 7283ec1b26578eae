"""The world and its percepts follow the protocol (PROTOCOL.md, "World", "Goals and success")."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ebn_core.worlds.actions import Command
from ebn_core.worlds.demonstration import AVOID_OBSTACLE, BOTH, GO_TO_BALL, Pose, Situation
from ebn_core.worlds.field import Field, WorldError
from ebn_core.worlds.geometry import pose_from_odometry
from ebn_core.worlds.percepts import (
    bearing_degrees,
    noise_draw_count,
    noisy_positions,
    percepts_from_positions,
    validate_percepts,
    validate_positions,
    wrap_degrees,
)
from ebn_core.worlds.protocol import (
    NO_OBSTACLE_BEARING_DEG,
    NO_OBSTACLE_DISTANCE_MM,
    TURN_STEP_DEG,
    WALK_STEP_MM,
)

WALK = Command(walk=True)
LEFT = Command(turn=1)
RIGHT = Command(turn=-1)


ORIGIN = Pose(0.0, 0.0, 0.0)


def make_situation(
    robot: Pose = ORIGIN,
    ball: tuple[float, float] = (2000.0, 0.0),
    obstacles: tuple[tuple[float, float], ...] = (),
    skill: str = GO_TO_BALL,
    step_limit: int = 150,
) -> Situation:
    return Situation("exp1", "test", 0, 1, robot, ball, obstacles, skill, step_limit)


def test_walk_moves_one_step_along_the_heading() -> None:
    world = Field(make_situation(robot=Pose(100.0, -50.0, 30.0)))
    world.step(WALK)
    pose = world.pose
    assert pose.x == pytest.approx(100.0 + WALK_STEP_MM * math.cos(math.radians(30.0)), abs=1e-9)
    assert pose.y == pytest.approx(-50.0 + WALK_STEP_MM * math.sin(math.radians(30.0)), abs=1e-9)
    assert pose.heading == pytest.approx(30.0, abs=1e-9)
    assert world.steps == 1


def test_turns_are_seventeen_degrees_and_headings_wrap() -> None:
    world = Field(make_situation(robot=Pose(0.0, 0.0, 170.0)))
    world.step(LEFT)
    assert world.pose.heading == pytest.approx(wrap_degrees(170.0 + TURN_STEP_DEG), abs=1e-9)
    world.step(RIGHT)
    world.step(RIGHT)
    assert world.pose.heading == pytest.approx(170.0 - TURN_STEP_DEG, abs=1e-9)
    assert world.pose.x == 0.0 and world.pose.y == 0.0  # turning does not move the robot


def test_two_resources_turn_first_then_walk_along_the_new_heading() -> None:
    world = Field(make_situation(), resources=2)
    world.step(Command(walk=True, turn=1))
    pose = world.pose
    assert pose.heading == pytest.approx(TURN_STEP_DEG, abs=1e-9)
    assert pose.x == pytest.approx(WALK_STEP_MM * math.cos(math.radians(TURN_STEP_DEG)), abs=1e-9)
    assert pose.y == pytest.approx(WALK_STEP_MM * math.sin(math.radians(TURN_STEP_DEG)), abs=1e-9)


def test_one_resource_refuses_a_combined_command() -> None:
    world = Field(make_situation(), resources=1)
    with pytest.raises(WorldError, match="one resource"):
        world.step(Command(walk=True, turn=-1))


def test_percepts_of_ball_and_nearest_obstacle() -> None:
    situation = make_situation(
        robot=Pose(0.0, 0.0, 90.0), ball=(-1000.0, 1000.0), obstacles=((0.0, 900.0), (0.0, -700.0))
    )
    percepts = Field(situation).exact_percepts()
    assert percepts[0] == pytest.approx(math.hypot(1000.0, 1000.0))
    assert percepts[1] == pytest.approx(45.0)  # heading up, ball up-left
    assert percepts[2] == pytest.approx(700.0 - 300.0)  # the nearer obstacle is behind
    assert abs(percepts[3]) == pytest.approx(180.0)
    assert percepts.dtype == np.float64 and percepts.shape == (4,)


def test_no_obstacle_gives_the_protocol_values() -> None:
    percepts = Field(make_situation()).percepts()
    assert percepts[2] == NO_OBSTACLE_DISTANCE_MM
    assert percepts[3] == NO_OBSTACLE_BEARING_DEG


def test_bearing_is_in_the_half_open_interval() -> None:
    assert bearing_degrees(-1.0, -0.0) == 180.0
    assert bearing_degrees(-1.0, 0.0) == 180.0
    assert wrap_degrees(-180.0) == 180.0
    assert wrap_degrees(540.0) == 180.0
    assert wrap_degrees(-190.0) == pytest.approx(170.0)


def test_go_to_ball_success_needs_distance_and_bearing() -> None:
    # 250 mm from the ball but facing away: not yet reached
    world = Field(make_situation(robot=Pose(1750.0, 0.0, 90.0)))
    assert world.outcome is None
    for _ in range(4):  # 68 degrees: the bearing of the ball is 22 degrees to the right
        world.step(RIGHT)
    assert world.outcome is None and abs(world.exact_percepts()[1]) > 20.0
    world.step(RIGHT)  # 5 degrees off
    assert world.outcome == "success" and world.done


def test_walking_into_an_obstacle_is_a_collision_at_once() -> None:
    world = Field(make_situation(obstacles=((700.0, 0.0),), skill=BOTH, step_limit=300))
    outcomes = [world.step(WALK) for _ in range(4)]
    assert outcomes == [None, None, None, "collision"]  # gap 400, 300, 200, 100 ... 0 at step 4
    assert world.exact_percepts()[2] <= 0.0
    with pytest.raises(WorldError, match="ended"):
        world.step(WALK)


def test_avoid_obstacle_success_beyond_500() -> None:
    world = Field(
        make_situation(robot=Pose(-650.0, 0.0, 180.0), obstacles=((0.0, 0.0),), skill=AVOID_OBSTACLE)
    )
    outcomes = [world.step(WALK) for _ in range(2)]  # gap 350 -> 450 -> 550
    assert outcomes == [None, "success"]


def test_timeout_at_the_step_limit() -> None:
    world = Field(make_situation(step_limit=5))
    for _ in range(4):
        assert world.step(LEFT) is None
    assert world.step(LEFT) == "timeout"
    assert world.steps == 5


def test_pose_is_read_back_from_odometry_bit_for_bit() -> None:
    world = Field(make_situation(robot=Pose(-321.5, 1234.5, -73.25)), resources=2)
    for command in [WALK, LEFT, Command(walk=True, turn=-1), WALK, RIGHT]:
        world.step(command)
        assert pose_from_odometry(*world.odometry()) == world.pose


def test_perceived_state_is_exact_without_noise() -> None:
    world = Field(make_situation(obstacles=((800.0, 400.0),), skill=BOTH))
    assert world.observe() == world.exact_state()
    ball, obstacles = world.observe()
    assert percepts_from_positions(ball, obstacles) == world.percept_values()


def test_noise_changes_only_what_is_perceived_and_is_seeded() -> None:
    situation = make_situation(obstacles=((800.0, 400.0), (1500.0, -900.0)), skill=BOTH)
    exact = Field(situation).exact_percepts()
    noisy = Field(situation, noise_ratio=0.1, noise_seed=7)
    again = Field(situation, noise_ratio=0.1, noise_seed=7)
    other = Field(situation, noise_ratio=0.1, noise_seed=8)
    assert np.array_equal(noisy.exact_percepts(), exact)
    assert not np.array_equal(noisy.percepts(), exact)
    assert np.array_equal(noisy.percepts(), again.percepts())
    assert not np.array_equal(noisy.percepts(), other.percepts())
    noisy.step(WALK)
    again.step(WALK)
    assert np.array_equal(noisy.percepts(), again.percepts())


def test_noise_follows_the_protocol_in_polar_terms() -> None:
    ball, obstacles = (1.5, 0.5), ((0.9, -0.4),)
    distance, bearing, gap, obstacle_bearing = percepts_from_positions(ball, obstacles)
    normals = [0.5, -1.0, 2.0, 0.25]
    assert len(normals) == noise_draw_count(1)
    noisy = percepts_from_positions(*noisy_positions(ball, obstacles, 0.1, normals))
    assert noisy[0] == pytest.approx(distance * (1 + 0.1 * 0.5), rel=1e-12)
    assert noisy[1] == pytest.approx(bearing - 0.1 * 90.0, abs=1e-9)
    assert noisy[2] == pytest.approx(gap * (1 + 0.1 * 2.0), abs=1e-9)
    assert noisy[3] == pytest.approx(obstacle_bearing + 0.1 * 90.0 * 0.25, abs=1e-9)
    # a large negative draw clips the distance at 0
    clipped = percepts_from_positions(*noisy_positions(ball, obstacles, 0.5, [-3.0, 0.0, -3.0, 0.0]))
    assert clipped[0] == 0.0 and clipped[2] == pytest.approx(0.0, abs=1e-9)


def test_noise_statistics_match_the_ratio() -> None:
    rng = np.random.default_rng(3)
    ball = (2.0, 0.0)
    draws = rng.standard_normal((20_000, 2))
    perceived = np.array(
        [percepts_from_positions(*noisy_positions(ball, (), 0.1, list(d)))[:2] for d in draws]
    )
    assert perceived[:, 0].mean() == pytest.approx(2000.0, rel=0.01)
    assert perceived[:, 0].std() == pytest.approx(200.0, rel=0.03)
    assert perceived[:, 1].std() == pytest.approx(9.0, rel=0.03)
    # without obstacles the no-obstacle values are not noised
    world = Field(make_situation(), noise_ratio=0.2, noise_seed=1)
    assert world.percepts()[2] == NO_OBSTACLE_DISTANCE_MM and world.percepts()[3] == 0.0


def test_validation_names_the_bad_percept() -> None:
    assert validate_percepts([1000.0, 10.0, 5000.0, 0.0]) is None
    assert validate_percepts([1000.0, 10.0, -100.0, 0.0]) is None  # a gap is negative in a collision
    assert "ball.distance is NaN" in (validate_percepts([math.nan, 0.0, 5000.0, 0.0]) or "")
    assert "infinite" in (validate_percepts([1.0, 0.0, math.inf, 0.0]) or "")
    assert "negative" in (validate_percepts([-1.0, 0.0, 5000.0, 0.0]) or "")
    assert "obstacle.bearing" in (validate_percepts([1.0, 0.0, 5000.0, 181.0]) or "")
    assert "expected 4" in (validate_percepts([1.0, 2.0]) or "")
    assert "not finite" in (validate_positions((math.nan, 0.0), ()) or "")


def test_bad_configuration_is_refused() -> None:
    with pytest.raises(WorldError, match="resources"):
        Field(make_situation(), resources=3)
    with pytest.raises(WorldError, match="noise_ratio"):
        Field(make_situation(), noise_ratio=-0.1)


def test_percepts_are_bit_identical_in_another_process() -> None:
    import subprocess
    import sys

    code = (
        "from ebn_core.worlds.scenarios import situation\n"
        "from ebn_core.worlds.field import Field\n"
        "from ebn_core.worlds.actions import Command\n"
        "w = Field(situation('exp3', 'test', 7, obstacles=10), noise_ratio=0.05, noise_seed=3)\n"
        "for c in [Command(walk=True), Command(turn=1), Command(walk=True)]:\n"
        "    w.step(c)\n"
        "print(' '.join(float(v).hex() for v in (*w.percept_values(), *w.odometry())))\n"
    )
    other = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    ).stdout.split()
    from ebn_core.worlds.scenarios import situation

    world = Field(situation("exp3", "test", 7, obstacles=10), noise_ratio=0.05, noise_seed=3)
    for command in [WALK, LEFT, WALK]:
        world.step(command)
    assert other == [float(v).hex() for v in (*world.percept_values(), *world.odometry())]
