"""The teleop window: the field from /odom, /ball and /obstacles, and /joy from a gamepad or keys.

In the striker world (its sim publishes /sim/ball_truth) the window shows the striker's whole
field with both goals and the ball's track since the situation began.

A person without ROS's joy driver teaches through this window: it publishes sensor_msgs/Joy as a
gamepad would, one Joy per source and frame, each source with its own ``header.frame_id``
(:mod:`ebn_teach_node.teleop_sources`): the keyboard's u i o / j k l / m , . keys as a virtual
stick with the enable button held while a key is held ("teleop/keys"), and a connected gamepad's
axes and buttons as joy_node reports them ("teleop/gamepad/<id>"). A gamepad unplugged is no
longer sent, so the teach node's timeout per source releases its deadman (a gamepad plugged in
later is taken up). The teaching session's keys (Enter start, e end, Backspace discard, r
re-record) press the session's buttons, and the session's state from /teach/session is drawn: a
square in the top right corner (yellow waiting, red recording, light green finished) and two lines
of text; with corrections a third says who drives (a /joy holding the deadman ``enable_button``:
the person; else the network) and whether the run will be kept (once the person took over).
"action:" is the latest /cmd_vel while a demonstration runs (none while the session waits).
"""

from __future__ import annotations

import os
import sys
import time
from collections.abc import Sequence
from pathlib import Path

import pygame
from diagnostic_msgs.msg import DiagnosticStatus
from geometry_msgs.msg import PointStamped, PoseArray, TwistStamped
from nav_msgs.msg import Odometry
from rclpy.node import Node
from sensor_msgs.msg import Joy

from ebn_core.io.wire import (
    BALL_TOPIC,
    BALL_TRUTH_TOPIC,
    CMD_VEL_TOPIC,
    EPISODE_START,
    EPISODE_TOPIC,
    JOY_TOPIC,
    OBSTACLES_TOPIC,
    ODOM_TOPIC,
    episode_first_stamp,
)
from ebn_core.teaching.episodes import EpisodeTimeline
from ebn_core.teaching.session import FINISHED, RECORDING, SessionButtons, SessionStatus
from ebn_ros.conversions import (
    ball_position,
    command_from_cmd_vel,
    episode_number,
    header_stamp_ns,
    key_values,
    obstacle_positions,
)
from ebn_ros.qos import episode_qos, reliable
from ebn_ros.runtime import ParameterError, ParameterSpec, declare_parameters, run_node
from ebn_teach_node.conversions import joy_message, pose_from_odometry_message
from ebn_teach_node.field_view import FieldState, FieldView, base_link_to_world
from ebn_teach_node.joy_mapping import SESSION_KEYS, JoyLayout
from ebn_teach_node.teach_node import SESSION_TOPIC
from ebn_teach_node.teleop_sources import Gamepads, window_joys

PARAMETERS = (
    ParameterSpec("width", 800, "window width in pixels", minimum=100),
    ParameterSpec("height", 800, "window height in pixels", minimum=100),
    ParameterSpec("rate", 30.0, "frames and /joy messages per second", minimum=0.0, exclusive_minimum=True),
    ParameterSpec(
        "resources",
        1,
        "1: one action a step (diagonal keys only turn); 2: walk and turn combine",
        minimum=1,
        maximum=2,
    ),
    ParameterSpec(
        "enable_button", 0, "button index the virtual stick holds while a key is pressed", minimum=0
    ),
    ParameterSpec("axis_linear.x", 1, "axis index of the virtual stick's forward axis", minimum=0),
    ParameterSpec("axis_angular.yaw", 0, "axis index of the virtual stick's turn axis", minimum=0),
    ParameterSpec("use_gamepad", True, "pass a connected gamepad through as /joy (else only the keys)"),
    ParameterSpec("start_button", 7, "the session's start button (key Enter)"),
    ParameterSpec("end_button", 6, "the session's end button (key e)"),
    ParameterSpec("discard_button", 1, "the session's discard button (key Backspace)"),
    ParameterSpec("rerecord_button", 3, "the session's re-record button (key r)"),
    ParameterSpec("screenshot", "", "save the window to this PNG after screenshot_after frames"),
    ParameterSpec(
        "screenshot_after",
        10,
        "frames drawn with the robot in view (or the session finished) before the screenshot",
        minimum=1,
    ),
    ParameterSpec("exit_after_screenshot", False, "stop the node once the screenshot is saved"),
)

JOY_HEARD_S = 0.5  # the teach node's default joy_timeout: a source silent longer is gone

_KEY_NAMES = {
    pygame.K_u: "u",
    pygame.K_i: "i",
    pygame.K_o: "o",
    pygame.K_j: "j",
    pygame.K_k: "k",
    pygame.K_l: "l",
    pygame.K_m: "m",
    pygame.K_COMMA: ",",
    pygame.K_PERIOD: ".",
}


class TeleopNode(Node):
    """A pygame window that shows the field and publishes /joy."""

    def __init__(self) -> None:
        super().__init__("teleop")
        values = declare_parameters(self, PARAMETERS)
        width, height, rate = int(values["width"]), int(values["height"]), float(values["rate"])
        try:
            self.layout = JoyLayout(
                enable_button=int(values["enable_button"]),
                axis_linear_x=int(values["axis_linear.x"]),
                axis_angular_yaw=int(values["axis_angular.yaw"]),
                resources=int(values["resources"]),
            )
            self.session_buttons = SessionButtons(
                start_button=int(values["start_button"]),
                end_button=int(values["end_button"]),
                discard_button=int(values["discard_button"]),
                rerecord_button=int(values["rerecord_button"]),
            )
        except ValueError as error:
            raise ParameterError(f"parameters: {error}") from None
        self.screenshot = Path(values["screenshot"]) if values["screenshot"] else None
        self.screenshot_after = int(values["screenshot_after"])
        self.exit_after_screenshot = bool(values["exit_after_screenshot"])
        self.finished = False
        self.exit_status = 0
        self._frames = 0

        pygame.display.init()
        pygame.font.init()
        self.surface = pygame.display.set_mode((width, height))
        pygame.display.set_caption("EBN teleop: u i o / j k l / m , .")
        self.view = FieldView((width, height))
        self.state = FieldState(info="waiting for /odom")
        self._ball_m: tuple[float, float] | None = None
        self._obstacles_m: list[tuple[float, float]] = []
        self.gamepads: Gamepads | None = None
        if values["use_gamepad"]:
            pygame.joystick.init()
            self.gamepads = Gamepads(
                pygame.joystick.Joystick, pygame.joystick.get_count, self.get_logger().info
            )
        # corrections: who drives (each /joy source's latest deadman, by frame_id) and whether
        # the person took over in this run
        self._deadman: dict[str, tuple[float, bool]] = {}
        self._taken_over = False
        self._corrections = False
        self._number = 0

        qos = reliable()
        self.joy_publisher = self.create_publisher(Joy, JOY_TOPIC, qos)
        self.create_subscription(Joy, JOY_TOPIC, self._on_joy, qos)  # every source's, the window's too
        self.create_subscription(Odometry, ODOM_TOPIC, self._on_odom, qos)
        self.create_subscription(PointStamped, BALL_TOPIC, self._on_ball, qos)
        self.create_subscription(PoseArray, OBSTACLES_TOPIC, self._on_obstacles, qos)
        self.create_subscription(TwistStamped, CMD_VEL_TOPIC, self._on_cmd_vel, qos)
        # Only the striker world's sim publishes the ball's ground truth: its field, and the track.
        self.create_subscription(PointStamped, BALL_TRUTH_TOPIC, self._on_ball_truth, qos)
        self._track_episode: int | None = None
        self.timeline = EpisodeTimeline()  # which situation a ball position is of: /sim/episode says
        self.create_subscription(DiagnosticStatus, EPISODE_TOPIC, self._on_episode, episode_qos())
        self.create_subscription(DiagnosticStatus, SESSION_TOPIC, self._on_session, reliable(1, latched=True))
        self.create_timer(1.0 / rate, self._on_frame)

    def _on_odom(self, message: Odometry) -> None:
        pose = pose_from_odometry_message(message)
        self.state.robot = (pose.x, pose.y, pose.heading)
        self.state.info = f"x {pose.x:.0f} mm  y {pose.y:.0f} mm  heading {pose.heading:.0f} deg"
        self._place_perceived()

    def _on_ball(self, message: PointStamped) -> None:
        self._ball_m = ball_position(message)
        self._place_perceived()

    def _on_episode(self, message: DiagnosticStatus) -> None:
        values = key_values(message)
        episode, first = episode_number(message), episode_first_stamp(values)
        if values.get("event") == EPISODE_START and episode is not None and first is not None:
            limit = values.get("step_limit", "")
            self.timeline.started(episode, first, int(limit) if limit.isdigit() else 0)

    def _on_ball_truth(self, message: PointStamped) -> None:
        self.state.striker = True  # only the striker world's sim publishes it: draw its field
        episode = self.timeline.episode_of(header_stamp_ns(message))
        if episode is None:
            return  # its situation's start has not come yet: no track to add to
        if episode != self._track_episode:  # a new situation: a new track
            self._track_episode = episode
            self.state.ball_track = []
        point = (message.point.x * 1000.0, message.point.y * 1000.0)
        if not self.state.ball_track or self.state.ball_track[-1] != point:
            self.state.ball_track.append(point)

    def _on_obstacles(self, message: PoseArray) -> None:
        self._obstacles_m = list(obstacle_positions(message))
        self._place_perceived()

    def _on_cmd_vel(self, message: TwistStamped) -> None:
        if self.state.phase and self.state.phase != RECORDING:
            return  # a session between demonstrations: nothing is being demonstrated
        command = command_from_cmd_vel(message, resources=2)
        self.state.action = command.label

    def _on_joy(self, message: Joy) -> None:
        buttons, index = message.buttons, self.layout.enable_button
        held = len(buttons) > index and bool(buttons[index])
        self._deadman[message.header.frame_id] = (time.monotonic(), held)

    def _on_session(self, message: DiagnosticStatus) -> None:
        try:
            status = SessionStatus.from_values({kv.key: kv.value for kv in message.values})
        except ValueError as error:
            self.get_logger().warn(f"{SESSION_TOPIC}: {error}", throttle_duration_sec=10.0)
            return
        if status.phase == RECORDING and (self.state.phase != RECORDING or status.number != self._number):
            self._taken_over = False  # a new run
        if status.phase != RECORDING:
            self.state.action = "none"  # the last situation's command is not this one's
        if status.phase == FINISHED and self.state.robot is None:
            self.state.info = ""  # a finished session sets up no situation: no /odom to wait for
        self._number = status.number
        self._corrections = status.corrections
        self.state.phase = status.phase
        self.state.session = status.lines()

    def _person_drives(self) -> bool:
        # A /joy source that held the deadman in its latest message, heard within the teach
        # node's default timeout: twist_mux gives it the robot over the network.
        now = time.monotonic()
        return any(held and now - heard < JOY_HEARD_S for heard, held in self._deadman.values())

    def _driver_line(self) -> str:
        if not (self._corrections and self.state.phase == RECORDING):
            return ""
        if self._person_drives():
            self._taken_over = True
            return "DRIVING: you (deadman held) - kept as a correction"
        if self._taken_over:
            return "DRIVING: network again - kept as a correction"
        return "DRIVING: network - not kept unless you take over"

    def _place_perceived(self) -> None:
        # What the robot perceives, drawn where it perceives it.
        if self.state.robot is None:
            return
        if self._ball_m is not None:
            self.state.ball = base_link_to_world(self.state.robot, self._ball_m)
        self.state.obstacles = [base_link_to_world(self.state.robot, point) for point in self._obstacles_m]

    def _on_frame(self) -> None:
        for event in pygame.event.get():
            if event.type == pygame.QUIT:
                self.finished = True
            elif self.gamepads is not None:
                self.gamepads.handle(event)  # plugged in, unplugged
        keys = pygame.key.get_pressed()
        pressed = [name for code, name in _KEY_NAMES.items() if keys[code]]
        held = [name for name in SESSION_KEYS if keys[pygame.key.key_code(name)]]
        gamepad = self.gamepads.read() if self.gamepads is not None else None
        stamp = self.get_clock().now().nanoseconds
        for values in window_joys(gamepad, pressed, held, self.layout, self.session_buttons):
            joy = joy_message(values.axes, values.buttons, stamp)
            joy.header.frame_id = values.frame_id  # the teach node times each source out on its own
            self.joy_publisher.publish(joy)
        self.state.driver = self._driver_line()
        self.view.fit(self.state)
        self.view.draw(self.surface, self.state)
        pygame.display.flip()
        if self.state.robot is not None or self.state.phase == FINISHED:
            # frames with the robot in view (a screenshot shows the field), or of a finished
            # session, which sets up no situation: no /odom would ever come
            self._frames += 1
        if self.screenshot is not None and self._frames == self.screenshot_after:
            self.screenshot.parent.mkdir(parents=True, exist_ok=True)
            pygame.image.save(self.surface, os.fspath(self.screenshot))
            self.get_logger().info(f"screenshot saved to {self.screenshot}")
            if self.exit_after_screenshot:
                self.finished = True

    def close(self) -> None:
        """Close the window."""
        pygame.quit()


def main(args: Sequence[str] | None = None) -> int:
    """Entry point of ``ros2 run ebn_teach_node teleop``."""
    return run_node(
        TeleopNode,
        program="teleop",
        package="ebn_teach_node",
        description="Teleop window: shows the field, publishes /joy from a gamepad or the keyboard.",
        specs=PARAMETERS,
        args=args,
    )


if __name__ == "__main__":
    sys.exit(main())
