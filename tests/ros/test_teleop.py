"""The teleop window's picture and key mapping, and the joystick mapping of the teach node."""

from __future__ import annotations

import os
import time
from pathlib import Path

import pytest

from ebn_testing.ros import Nodes, RosProbe, require_workspace, wait_until

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")  # headless: before pygame starts a display
import pygame

from ebn_core.worlds.actions import IDLE, Command
from ebn_teach_node import field_view
from ebn_teach_node.field_view import FieldState, FieldView, base_link_to_world
from ebn_teach_node.joy_mapping import Deadman, JoyLayout, command_to_joy, keys_to_command


def _drawn(state: FieldState, tmp_path: Path) -> tuple[FieldView, pygame.Surface]:
    pygame.init()
    surface = pygame.Surface((400, 400))
    view = FieldView((400, 400))
    view.fit(state)
    view.draw(surface, state)
    path = os.path.join(str(tmp_path), "field.png")
    pygame.image.save(surface, path)
    return view, pygame.image.load(path)


def test_window_shows_robot_heading_ball_goal_radius_and_obstacles(tmp_path: Path) -> None:
    state = FieldState(
        robot=(0.0, 0.0, 0.0), ball=(2000.0, 1000.0), obstacles=[(1000.0, -1000.0)], action="walk"
    )
    view, image = _drawn(state, tmp_path)
    robot = view.to_pixels((0.0, 0.0))
    ball = view.to_pixels((2000.0, 1000.0))
    obstacle = view.to_pixels((1000.0, -1000.0))
    # The robot's body just behind its centre (the heading line covers the centre and the front).
    behind = view.to_pixels((-80.0, 0.0))
    assert tuple(image.get_at(behind))[:3] == field_view.ROBOT
    assert tuple(image.get_at(ball))[:3] == field_view.BALL
    assert tuple(image.get_at(obstacle))[:3] == field_view.OBSTACLE
    # The heading: a light line ahead of the robot's centre, along +x.
    ahead = view.to_pixels((200.0, 0.0))
    assert tuple(image.get_at(ahead))[:3] == field_view.HEADING
    # The goal radius (300 mm) around the ball: its ring crosses the line to the left of the ball.
    ring = [tuple(image.get_at((x, ball[1])))[:3] for x in range(ball[0] - view.radius(340), ball[0])]
    assert field_view.GOAL_RADIUS in ring
    assert robot != ball


def test_window_draws_the_current_action_text(tmp_path: Path) -> None:
    _, walking = _drawn(FieldState(robot=(0.0, 0.0, 90.0), action="walk"), tmp_path)
    _, turning = _drawn(FieldState(robot=(0.0, 0.0, 90.0), action="turn_left+walk"), tmp_path)
    band = [(x, y) for x in range(8, 200) for y in range(8, 26)]
    texts = [sum(tuple(image.get_at(p))[:3] == field_view.TEXT for p in band) for image in (walking, turning)]
    assert texts[0] > 20 and texts[1] > texts[0]


def test_base_link_points_are_placed_in_the_world_by_the_robot_pose() -> None:
    x, y = base_link_to_world((1000.0, 500.0, 90.0), (1.0, 0.0))
    assert x == pytest.approx(1000.0) and y == pytest.approx(1500.0)


def test_keys_follow_teleop_twist_keyboard_without_walking_backwards() -> None:
    assert keys_to_command(["i"]) == Command(walk=True)
    assert keys_to_command(["j"]) == Command(turn=1)
    assert keys_to_command(["l"]) == Command(turn=-1)
    assert keys_to_command(["k"]) == IDLE
    assert keys_to_command([","]) == IDLE
    assert keys_to_command(["u"]) == Command(turn=1)  # one resource: the turn of a diagonal key
    assert keys_to_command(["u"], resources=2) == Command(walk=True, turn=1)
    assert keys_to_command(["o"], resources=2) == Command(walk=True, turn=-1)
    assert keys_to_command(["m"]) == Command(turn=-1)
    assert keys_to_command(["."]) == Command(turn=1)
    assert keys_to_command(["x"]) is None


def test_joy_layout_maps_stick_to_discrete_actions_with_the_deadman() -> None:
    layout = JoyLayout(enable_button=4, axis_linear_x=1, axis_angular_yaw=3)
    buttons = [0, 0, 0, 0, 1]
    assert layout.command([0.0, 0.9, 0.0, 0.1], buttons) == Command(walk=True)
    assert layout.command([0.0, 0.2, 0.0, -0.8], buttons) == Command(turn=-1)
    assert layout.command([0.0, 0.7, 0.0, 0.9], buttons) == Command(turn=1)  # the larger deflection
    assert layout.command([0.0, 0.9, 0.0, 0.9], [0, 0, 0, 0, 0]) == IDLE  # deadman released
    two = JoyLayout(resources=2)
    assert two.command([0.9, 0.9], [1]) == Command(walk=True, turn=1)
    assert layout.shortfall([0.0, 0.0], buttons) is not None
    assert layout.shortfall([0.0] * 4, [1]) is not None
    assert layout.shortfall([0.0] * 4, buttons) is None


def test_deadman_sends_one_zero_command_on_release_then_nothing() -> None:
    deadman = Deadman()
    assert deadman.update(False, IDLE) is None
    assert deadman.update(True, Command(walk=True)) == Command(walk=True)
    assert deadman.update(False, IDLE) == IDLE
    assert deadman.update(False, IDLE) is None
    assert deadman.update(False, IDLE) is None


def test_command_to_joy_round_trips_through_the_layout() -> None:
    layout = JoyLayout(enable_button=2, axis_linear_x=1, axis_angular_yaw=0, resources=2)
    for command in (IDLE, Command(walk=True), Command(turn=1), Command(turn=-1), Command(walk=True, turn=-1)):
        axes, buttons = command_to_joy(command, layout)
        assert layout.shortfall(axes, buttons) is None
        assert layout.command(axes, buttons) == command


@pytest.mark.ros
@pytest.mark.timeout(120)
def test_teleop_window_runs_headless_shows_the_robot_and_publishes_joy(
    nodes: Nodes,
    probe: RosProbe,
    tmp_path: Path,
) -> None:
    require_workspace()
    from geometry_msgs.msg import PointStamped, PoseArray
    from nav_msgs.msg import Odometry
    from sensor_msgs.msg import Joy

    screenshot = os.path.join(str(tmp_path), "teleop.png")
    joys = probe.record(Joy, "/joy")
    odom = probe.publisher(Odometry, "/odom")
    ball = probe.publisher(PointStamped, "/ball")
    obstacles = probe.publisher(PoseArray, "/obstacles")
    teleop = nodes.start(
        "ebn_teach_node",
        "teleop",
        params={
            "width": 400,
            "height": 400,
            "screenshot": screenshot,
            "screenshot_after": 30,
            "exit_after_screenshot": True,
        },
        env={"SDL_VIDEODRIVER": "dummy"},
    )
    message = Odometry()
    message.pose.pose.orientation.w = 1.0  # robot at the origin, heading +x
    seen = PointStamped()
    seen.point.x, seen.point.y = 2.0, 1.0  # the ball 2 m ahead, 1 m to the left
    deadline = time.monotonic() + 60
    while teleop.poll() is None and time.monotonic() < deadline:
        odom.publish(message)
        ball.publish(seen)
        obstacles.publish(PoseArray())
        time.sleep(0.05)
    assert teleop.wait(timeout=5) == 0, teleop.output()
    image = pygame.image.load(screenshot)
    view = FieldView((400, 400))
    view.fit(FieldState(robot=(0.0, 0.0, 0.0), ball=(2000.0, 1000.0)))
    assert tuple(image.get_at(view.to_pixels((-80.0, 0.0))))[:3] == field_view.ROBOT
    assert tuple(image.get_at(view.to_pixels((2000.0, 1000.0))))[:3] == field_view.BALL
    # No key held: the virtual stick at rest with the deadman released.
    assert wait_until(lambda: len(joys) > 0, 5)
    last = joys[-1][1]
    assert list(last.buttons) == [0] and list(last.axes) == [0.0, 0.0]
    assert last.header.frame_id == "teleop/keys"  # its own source: the teach node times each out


def test_window_draws_the_striker_field_its_goals_and_the_balls_track(tmp_path: Path) -> None:
    track = [(0.0, 0.0), (1000.0, 200.0), (2000.0, 400.0)]
    state = FieldState(
        robot=(-1500.0, 0.0, 0.0), ball=track[-1], striker=True, ball_track=track, obstacles=[(0.0, 2000.0)]
    )
    view, image = _drawn(state, tmp_path)
    # the whole field is in view, whatever robot and ball do: both goals' posts at x = +-4.5 m
    for post in ((4500.0, 750.0), (4500.0, -750.0), (-4500.0, 750.0)):
        assert tuple(image.get_at(view.to_pixels(post)))[:3] == field_view.GOAL, post
    assert tuple(image.get_at(view.to_pixels((4750.0, -750.0))))[:3] == field_view.GOAL  # side wall
    assert tuple(image.get_at(view.to_pixels((500.0, 100.0))))[:3] == field_view.BALL_TRACK
    assert tuple(image.get_at(view.to_pixels(track[-1])))[:3] == field_view.BALL
    assert tuple(image.get_at(view.to_pixels((-1500.0 - 100.0, 0.0))))[:3] == field_view.ROBOT
    assert tuple(image.get_at(view.to_pixels((0.0, 2000.0))))[:3] == field_view.OBSTACLE
    # no go-to-ball goal radius in this world
    ball = view.to_pixels(track[-1])
    ring = [tuple(image.get_at((x, ball[1])))[:3] for x in range(ball[0] - view.radius(340), ball[0])]
    assert field_view.GOAL_RADIUS not in ring


def test_teleop_window_shows_the_striker_field_once_the_balls_ground_truth_comes(
    nodes: Nodes,
    probe: RosProbe,
    tmp_path: Path,
) -> None:
    require_workspace()
    from geometry_msgs.msg import PointStamped
    from nav_msgs.msg import Odometry

    screenshot = os.path.join(str(tmp_path), "teleop.png")
    odom = probe.publisher(Odometry, "/odom")
    ball = probe.publisher(PointStamped, "/ball")
    truth = probe.publisher(PointStamped, "/sim/ball_truth")
    teleop = nodes.start(
        "ebn_teach_node",
        "teleop",
        params={
            "width": 400,
            "height": 300,
            "screenshot": screenshot,
            "screenshot_after": 30,
            "exit_after_screenshot": True,
        },
        env={"SDL_VIDEODRIVER": "dummy"},
    )
    message = Odometry()
    message.pose.pose.orientation.w = 1.0
    seen, rolled = PointStamped(), PointStamped()
    deadline = time.monotonic() + 60
    step = 0
    while teleop.poll() is None and time.monotonic() < deadline:
        step += 1
        x = min(step, 40) * 0.05  # the ball rolls from (0, 0) to (2, 0)
        seen.point.x = rolled.point.x = x
        rolled.header.stamp.sec = 1 + step // 10
        rolled.header.stamp.nanosec = (step % 10) * 100_000_000
        odom.publish(message)
        truth.publish(rolled)
        ball.publish(seen)
        time.sleep(0.05)
    assert teleop.wait(timeout=5) == 0, teleop.output()
    image = pygame.image.load(screenshot)
    view = FieldView((400, 300))
    view.fit(FieldState(striker=True))
    assert tuple(image.get_at(view.to_pixels((4500.0, 750.0))))[:3] == field_view.GOAL
    assert tuple(image.get_at(view.to_pixels((-4500.0, -750.0))))[:3] == field_view.GOAL
