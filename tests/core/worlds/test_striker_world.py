"""The striker world (MuJoCo): the model's physics as the protocol states it, outcomes, determinism."""

from __future__ import annotations

import math
import warnings

import mujoco
import numpy as np
import pytest

from ebn_core.worlds.actions import Command
from ebn_core.worlds.demonstration import COLLISION, INVALID, OUT, OWN_GOAL, SUCCESS, TIMEOUT, Pose, Situation
from ebn_core.worlds.striker.episode import run_striker_episode
from ebn_core.worlds.striker.model import load_model
from ebn_core.worlds.striker.protocol import (
    ACTUATOR_RISE_TIME_S,
    BALL_STOP_DISTANCE_M,
    STRIKER,
    STRIKER_BOTH,
    TURN_RATE_RAD_S,
    WALK_SPEED_M_S,
)
from ebn_core.worlds.striker.scenarios import striker_situation
from ebn_core.worlds.striker.teacher import StrikerTeacher
from ebn_core.worlds.striker.world import StrikerWorld

WALK = Command(walk=True)


def _situation(
    robot: Pose,
    ball: tuple[float, float],
    obstacles: tuple[tuple[float, float], ...] = (),
    *,
    step_limit: int = 600,
) -> Situation:
    skill = STRIKER_BOTH if obstacles else STRIKER
    return Situation("exp5", "test", 0, 0, robot, ball, obstacles, skill, step_limit)


def _roll(speed: float, *, spin: bool) -> float:
    model, layout = load_model()
    data = mujoco.MjData(model)
    b = layout.ball_qpos
    data.qpos[b : b + 3] = (-3.0, -2.5, 0.05)
    data.qpos[layout.robot_qpos : layout.robot_qpos + 2] = (0.0, 2.5)
    data.qvel[layout.ball_qvel] = speed
    if spin:  # rolling without slipping: angular velocity v / r about +y
        data.qvel[layout.ball_qvel + 4] = speed / 0.05
    start = float(data.qpos[b])
    for _ in range(4000):
        mujoco.mj_step(model, data)
        if math.hypot(data.qvel[layout.ball_qvel], data.qvel[layout.ball_qvel + 1]) < 1e-3:
            break
    return float(data.qpos[b]) - start


def test_a_ball_rolling_at_one_metre_per_second_stops_after_three_metres() -> None:
    distance = _roll(1.0, spin=True)
    assert BALL_STOP_DISTANCE_M[0] <= distance <= BALL_STOP_DISTANCE_M[1], distance
    assert 2.8 < distance < 2.95  # the value docs/striker.md states (2.88 m)
    # launched without spin it slides first and stops much sooner (the calibration's trap)
    assert _roll(1.0, spin=False) < 2.0


@pytest.mark.parametrize(
    ("actuator", "target", "dof"), [("forward", WALK_SPEED_M_S, 0), ("yaw", TURN_RATE_RAD_S, 2)]
)
def test_the_velocity_servos_reach_ninety_percent_within_the_rise_time(
    actuator: str, target: float, dof: int
) -> None:
    model, layout = load_model()
    data = mujoco.MjData(model)
    data.qpos[layout.ball_qpos : layout.ball_qpos + 3] = (3.0, 2.0, 0.05)
    data.ctrl[getattr(layout, actuator)] = target
    steps = round(ACTUATOR_RISE_TIME_S / model.opt.timestep)
    mujoco.mj_step(model, data, steps)
    reached = data.qvel[layout.robot_qvel + dof] / target
    assert 0.9 <= reached <= 1.0001
    mujoco.mj_step(model, data, 100)
    assert data.qvel[layout.robot_qvel + dof] == pytest.approx(target, rel=1e-3)


def test_a_resting_ball_sleeps_the_robot_never_and_the_robots_touch_wakes_the_ball() -> None:
    # The model enables MuJoCo's sleeping (a resting ball is not integrated); the ball must still
    # move as soon as the robot pushes it, and the robot must always answer its commands.
    model, layout = load_model()
    geoms = (layout.ball_geom, layout.robot_geom)
    ball_tree, robot_tree = (int(model.body_treeid[model.geom_bodyid[g]]) for g in geoms)
    assert model.tree_sleep_policy[robot_tree] == mujoco.mjtSleepPolicy.mjSLEEP_AUTO_NEVER
    world = StrikerWorld(_situation(Pose(-1000.0, 0.0, 0.0), (0.0, 0.0)))
    world.step(Command())
    world.step(Command())  # the ball settles into its floor contact, then sleeps
    assert world.data.tree_asleep[ball_tree] >= 0 and world.data.tree_asleep[robot_tree] < 0
    for _ in range(40):  # 0.3 m/s for 4 s: the robot's front reaches the ball after ~2.8 s
        world.step(WALK)
    assert world.data.tree_asleep[ball_tree] < 0
    assert world.ball[0] > 250.0 and world.pose.x > -1000.0 + 1000.0


def test_a_world_runs_the_model_without_its_unused_obstacles_and_the_same_physics() -> None:
    # A world compiles the file without the obstacle bodies its situation does not use (speed);
    # the full model, its spare obstacles parked off the field, gives the same states bit for bit.
    situation = striker_situation("test", 2, obstacles=3)
    world = StrikerWorld(situation)
    assert world.model.nmocap == 3 and load_model()[0].nmocap == 5
    full, layout = load_model()
    data = mujoco.MjData(full)
    data.qpos[:] = world.data.qpos
    data.mocap_pos[:3] = world.data.mocap_pos
    mujoco.mj_forward(full, data)
    teacher = StrikerTeacher(seed=5, skill=situation.skill)
    teacher.reset(situation)
    while not world.done and world.steps < 150:
        command = teacher(world.exact_percept_values(), pose=world.pose_values)
        world.step(command)
        data.ctrl[layout.forward] = WALK_SPEED_M_S if command.walk else 0.0
        data.ctrl[layout.yaw] = TURN_RATE_RAD_S * command.turn
        mujoco.mj_step(full, data, 20)
        assert np.array_equal(world.data.qpos, data.qpos) and np.array_equal(world.data.qvel, data.qvel)
    assert world.steps > 50


def test_mujocos_profiling_timers_are_off_once_the_model_is_loaded() -> None:
    # The bindings' clock (mjcb_time) cost ~18 % of MuJoCo's time; the model loader sets it to
    # NULL, MuJoCo's "no timer": the stages are still counted, but no clock is read.
    world = StrikerWorld(_situation(Pose(0.0, 0.0, 0.0), (1000.0, 1000.0)))
    world.step(WALK)
    step = world.data.timer[mujoco.mjtTimer.mjTIMER_STEP]
    assert step.number >= 20 and step.duration == 0.0


def test_walk_moves_the_robot_along_its_heading_and_turn_turns_it() -> None:
    world = StrikerWorld(_situation(Pose(-3000.0, 0.0, 90.0), (2000.0, 2000.0)))
    for _ in range(10):
        world.step(WALK)
    pose = world.pose
    assert abs(pose.x + 3000.0) < 5.0 and 200.0 < pose.y < 300.0  # ~0.3 m/s for 1 s, minus the rise
    for _ in range(10):
        world.step(Command(turn=1))
    assert world.pose.heading == pytest.approx(150.0, abs=5.0)


def test_the_goal_percepts_point_at_the_goal_centre_behind_the_mouth() -> None:
    world = StrikerWorld(_situation(Pose(0.0, 0.0, 0.0), (1000.0, 1000.0)))
    ball_distance, ball_bearing, goal_distance, goal_bearing = world.exact_percept_values()
    assert world.percept_names == ("ball.distance", "ball.bearing", "goal.distance", "goal.bearing")
    assert ball_distance == pytest.approx(math.hypot(1000.0, 1000.0), abs=1e-6)
    assert ball_bearing == pytest.approx(45.0)
    assert goal_distance == pytest.approx(4750.0) and goal_bearing == pytest.approx(0.0, abs=1e-9)


def test_obstacle_percepts_give_the_nearest_gap_and_no_obstacle_its_default() -> None:
    world = StrikerWorld(_situation(Pose(0.0, 0.0, 90.0), (-1000.0, 1000.0), ((0.0, 1000.0), (2000.0, 0.0))))
    values = world.exact_percept_values()
    assert values[4] == pytest.approx(700.0) and values[5] == pytest.approx(0.0, abs=1e-9)
    alone = StrikerWorld(_situation(Pose(0.0, 0.0, 0.0), (1000.0, 0.0)), with_obstacle_percepts=True)
    assert alone.exact_percept_values()[4:] == (5000.0, 0.0)


def test_pushing_the_ball_over_the_goal_line_inside_the_posts_is_a_success() -> None:
    world = StrikerWorld(_situation(Pose(3700.0, 0.0, 0.0), (4000.0, 0.0)))
    while not world.done:
        world.step(WALK)
    assert world.outcome == SUCCESS and world.steps < 60


def test_a_ball_into_the_own_goal_and_one_beside_the_goal_end_the_episode() -> None:
    own = StrikerWorld(_situation(Pose(-3700.0, 0.0, 180.0), (-4000.0, 0.0)))
    while not own.done:
        own.step(WALK)
    assert own.outcome == OWN_GOAL
    out = StrikerWorld(_situation(Pose(0.0, 2300.0, 90.0), (0.0, 2600.0)))
    while not out.done:
        out.step(WALK)
    assert out.outcome == OUT


def test_the_step_limit_ends_an_episode_as_a_timeout() -> None:
    world = StrikerWorld(_situation(Pose(0.0, 0.0, 0.0), (2000.0, 1000.0), step_limit=5))
    for _ in range(5):
        world.step(Command(turn=1))
    assert world.outcome == TIMEOUT


def test_touching_an_obstacle_is_a_collision_seen_in_mujocos_contacts() -> None:
    world = StrikerWorld(_situation(Pose(0.0, 0.0, 0.0), (0.0, 2000.0), ((600.0, 0.0),)))
    while not world.done:
        world.step(WALK)
    assert world.outcome == COLLISION
    assert min(world.obstacle_gaps()) < 0.005  # it stopped where it touched


def test_the_same_seed_and_commands_give_the_same_trajectory() -> None:
    situation = striker_situation("test", 3, obstacles=3)
    runs = [
        run_striker_episode(
            situation, StrikerTeacher(seed=7, skill=situation.skill), seed=11, noise_ratio=0.1
        )
        for _ in range(2)
    ]
    assert runs[0].same_as(runs[1])
    assert runs[0].balls is not None and runs[0].percept_names[-1] == "obstacle.bearing"
    other = run_striker_episode(
        situation, StrikerTeacher(seed=7, skill=situation.skill), seed=12, noise_ratio=0.1
    )
    assert not np.array_equal(other.percepts[:3], runs[0].percepts[:3])


def test_a_physics_blow_up_ends_the_episode_as_invalid_naming_the_step() -> None:
    world = StrikerWorld(_situation(Pose(0.0, 0.0, 0.0), (1000.0, 1000.0)))
    world.step(WALK)
    world.data.qvel[0] = float("nan")  # what a diverged solver leaves behind
    assert world.step(WALK) == INVALID
    assert world.invalid_reason is not None and world.invalid_reason.startswith("step 2:")


def test_nan_and_absurd_commands_are_clamped_to_the_actions_and_warned_once() -> None:
    world = StrikerWorld(_situation(Pose(0.0, 0.0, 0.0), (2000.0, 1000.0)))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        world.step_velocity(float("nan"), 1e9)
        world.step_velocity(50.0, -math.inf)
        world.step_velocity(-1.0, 0.0)
    assert len(caught) == 1 and "clamped" in str(caught[0].message)
    assert world.clamped_commands == 3
    layout_ctrl = world.data.ctrl
    assert list(layout_ctrl) == [0.0, 0.0, 0.0]  # backward speed is not an action: 0
    assert all(math.isfinite(v) for v in world.exact_percept_values())


def test_the_worlds_own_percepts_are_striker_percepts_bit_for_bit() -> None:
    # The world computes its noise-free percepts inline (speed); they must be the one function's.
    from ebn_core.worlds.striker.percepts import striker_percepts

    situation = striker_situation("test", 1, obstacles=5)
    world = StrikerWorld(situation)
    for k in range(60):
        x, y, yaw = world._robot
        cos, sin = math.cos(yaw), math.sin(yaw)

        def local(px: float, py: float) -> tuple[float, float]:
            dx, dy = px - x, py - y  # noqa: B023 (used at once)
            return (cos * dx + sin * dy, cos * dy - sin * dx)  # noqa: B023

        expected = striker_percepts(
            local(*world._ball), local(4.75, 0.0), [local(*o) for o in world.obstacles], with_obstacles=True
        )
        assert world.exact_percept_values() == expected
        if world.step(Command(turn=1) if k % 4 == 0 else WALK) is not None:
            break


def test_a_world_after_an_invalid_one_runs_as_in_a_fresh_process() -> None:
    # Worlds reuse MjData of collected worlds (mj_resetData): after a blow-up the next episode
    # is the same as the first one of the process, and so is one after a finished episode.
    situation = striker_situation("test", 4, obstacles=3)
    first = run_striker_episode(situation, StrikerTeacher(seed=3, skill=situation.skill))
    broken = StrikerWorld(_situation(Pose(0.0, 0.0, 0.0), (1000.0, 1000.0)))
    broken.step(WALK)
    broken.data.qvel[0] = float("nan")
    assert broken.step(WALK) == INVALID
    del broken
    again = run_striker_episode(situation, StrikerTeacher(seed=3, skill=situation.skill))
    assert again.balls is not None and first.balls is not None
    assert again.same_as(first) and np.array_equal(again.balls, first.balls)
