"""The scripted teacher as a ROS node: it watches the robot and moves a virtual gamepad.

Both worlds' teachers: a situation of the striker world (skill striker, striker_avoid or
striker_both) is taught by :class:`ebn_core.worlds.striker.teacher.StrikerTeacher`, from /odom
and the rolling ball's ground truth (/sim/ball_truth, the same stamp) by
:func:`ebn_core.worlds.striker.percepts.percepts_from_ground_truth`.

From /sim/episode (the situation: where ball and obstacles are) and /odom (the exact pose) it
computes the exact percepts exactly as the world does, asks :class:`ebn_core.worlds.teacher.Teacher` for
the step's command and publishes /joy as a gamepad would (enable button held, stick pushed), with
the step's stamp, so the teach node treats it like a person. Demonstration of situation i uses the
seed ``teacher_seed(seed, i)``, as ``ebn record`` does, so both record the same demonstrations.
With ``start_button`` >= 0 it presses that button at each situation's first step, as a person
starts a teaching session's demonstration (the teach node's ``session``).
"""

from __future__ import annotations

import sys
from collections.abc import Sequence

from diagnostic_msgs.msg import DiagnosticStatus
from geometry_msgs.msg import PointStamped
from nav_msgs.msg import Odometry
from rclpy.node import Node
from sensor_msgs.msg import Joy

from ebn_core.io.wire import (
    BALL_TRUTH_TOPIC,
    EPISODE_END,
    EPISODE_START,
    EPISODE_TOPIC,
    JOY_TOPIC,
    ODOM_TOPIC,
    STEP_PERIOD_NS,
    TopicsError,
    episode_first_stamp,
    situation_from_values,
)
from ebn_core.teaching.episodes import EpisodeTimeline
from ebn_core.worlds.demonstration import Situation
from ebn_core.worlds.percepts import percepts_from_positions
from ebn_core.worlds.striker.percepts import percepts_from_ground_truth
from ebn_core.worlds.striker.protocol import STRIKER, STRIKER_SKILLS
from ebn_core.worlds.striker.teacher import StrikerTeacher
from ebn_core.worlds.teacher import Teacher, teacher_seed
from ebn_ros.conversions import episode_number, key_values, stamp_ns
from ebn_ros.qos import TEACH_DEPTH, episode_qos, reliable
from ebn_ros.runtime import ParameterError, ParameterSpec, declare_parameters, run_node
from ebn_teach_node.conversions import exact_positions, joy_message
from ebn_teach_node.joy_mapping import JoyLayout, command_to_joy

PARAMETERS = (
    ParameterSpec("seed", 0, "base seed: situation i is taught with teacher_seed(seed, i)"),
    ParameterSpec(
        "resources", 1, "1, or 2 to walk and turn together (t < |bearing| < 60)", minimum=1, maximum=2
    ),
    ParameterSpec(
        "enable_button", 0, "the gamepad button the teacher holds (as the teach node expects)", minimum=0
    ),
    ParameterSpec("axis_linear.x", 1, "the stick axis it pushes forward to walk", minimum=0),
    ParameterSpec(
        "axis_angular.yaw", 0, "the stick axis it pushes left (+1) or right (-1) to turn", minimum=0
    ),
    ParameterSpec(
        "start_button",
        -1,
        ">= 0: press this button at each situation's first step (session start)",
        minimum=-1,
    ),
)


class TeacherNode(Node):
    """The scripted, human-like teacher publishing /joy."""

    def __init__(self) -> None:
        super().__init__("teacher")
        values = declare_parameters(self, PARAMETERS)
        self.finished = False
        self.exit_status = 0
        self.seed = int(values["seed"])
        self.resources = int(values["resources"])
        try:
            self.layout = JoyLayout(
                enable_button=int(values["enable_button"]),
                axis_linear_x=int(values["axis_linear.x"]),
                axis_angular_yaw=int(values["axis_angular.yaw"]),
                resources=self.resources,
            )
        except ValueError as error:
            raise ParameterError(f"parameters: {error}") from None
        self.start_button = int(values["start_button"])
        if self.start_button == self.layout.enable_button:
            raise ParameterError("parameter start_button: must differ from enable_button")
        self._situations: dict[int, Situation] = {}
        self.timeline = EpisodeTimeline()  # which episode an /odom is of: /sim/episode says
        self._teacher: Teacher | StrikerTeacher | None = None
        self._ball_truths: dict[int, tuple[float, float]] = {}  # striker: stamp -> ball (odom, m)
        self._odom_waiting: dict[int, Odometry] = {}  # striker: /odom before its ball truth
        self._teacher_episode: int | None = None
        self._waiting: list[Odometry] = []
        self._last: tuple[int, Joy] | None = None

        qos = reliable(TEACH_DEPTH)
        latched = episode_qos()
        self.joy_publisher = self.create_publisher(Joy, JOY_TOPIC, qos)
        self.create_subscription(DiagnosticStatus, EPISODE_TOPIC, self._on_episode, latched)
        self.create_subscription(Odometry, ODOM_TOPIC, self._on_odom, qos)
        self.create_subscription(PointStamped, BALL_TRUTH_TOPIC, self._on_ball_truth, qos)
        self.get_logger().info(f"scripted teacher, seed {self.seed}, {self.resources} resource(s)")

    def _on_episode(self, message: DiagnosticStatus) -> None:
        values = key_values(message)
        episode = episode_number(message)
        if episode is None:
            return
        if values.get("event") == EPISODE_END and values.get("steps", "").isdigit():
            self.timeline.ended(episode, int(values["steps"]))
            return
        first = episode_first_stamp(values)
        if values.get("event") != EPISODE_START or first is None:
            return
        try:
            situation = situation_from_values(values)
        except TopicsError as error:
            self.get_logger().warn(f"{EPISODE_TOPIC}: {error}", throttle_duration_sec=5.0)
            return
        self.timeline.started(episode, first, situation.step_limit)
        self._situations[episode] = situation
        for old in [e for e in self._situations if e < episode - 1]:
            del self._situations[old]
        waiting, self._waiting = self._waiting, []
        for odometry in waiting:
            self._on_odom(odometry)

    def _on_odom(self, message: Odometry) -> None:
        stamp = stamp_ns(message.header.stamp)
        if self._last is not None and self._last[0] == stamp:
            self.joy_publisher.publish(self._last[1])  # the same step sent again
            return
        episode = self.timeline.episode_of(stamp)
        situation = self._situations.get(episode) if episode is not None else None
        if episode is None or situation is None:
            self._waiting.append(message)  # its situation's start has not arrived yet
            del self._waiting[:-20]
            return
        striker = situation.skill in STRIKER_SKILLS
        pose = message.pose.pose
        odometry = (pose.position.x, pose.position.y, pose.orientation.z, pose.orientation.w)
        if striker and stamp not in self._ball_truths:
            self._odom_waiting[stamp] = message  # the ball rolls: wait for its ground truth
            return
        if self._teacher_episode != episode or self._teacher is None:
            seed = teacher_seed(self.seed, situation.index)
            if striker:
                self._teacher = StrikerTeacher(seed=seed, skill=situation.skill, resources=self.resources)
            else:
                self._teacher = Teacher(seed=seed, skill=situation.skill, resources=self.resources)
            self._teacher.reset(situation)
            self._teacher_episode = episode
        if striker:
            with_obstacles = bool(situation.obstacles) or situation.skill != STRIKER
            percepts, robot = percepts_from_ground_truth(
                odometry,
                self._ball_truths.pop(stamp),
                [(x / 1000.0, y / 1000.0) for x, y in situation.obstacles],
                with_obstacles=with_obstacles,
            )
            assert isinstance(self._teacher, StrikerTeacher)
            command = self._teacher(percepts, pose=robot)
        else:
            ball, obstacles = exact_positions(situation, odometry)
            command = self._teacher(percepts_from_positions(ball, obstacles))
        axes, buttons = command_to_joy(command, self.layout)
        if self.start_button >= 0:
            buttons += [0] * (self.start_button + 1 - len(buttons))
            buttons[self.start_button] = int(self.timeline.is_first_step(stamp))  # released after
        joy = joy_message(axes, buttons, stamp)
        joy.header.frame_id = "teacher"  # the teach node tells /joy publishers apart by it
        self.joy_publisher.publish(joy)
        self._last = (stamp, joy)

    def _on_ball_truth(self, message: PointStamped) -> None:
        stamp = stamp_ns(message.header.stamp)
        self._ball_truths[stamp] = (float(message.point.x), float(message.point.y))
        for old in [s for s in self._ball_truths if s < stamp - 10 * STEP_PERIOD_NS]:
            del self._ball_truths[old]  # steps long answered (or of an episode that is over)
        waiting = self._odom_waiting.pop(stamp, None)
        for old in [s for s in self._odom_waiting if s < stamp]:
            del self._odom_waiting[old]
        if waiting is not None:
            self._on_odom(waiting)

    def close(self) -> None:
        """Nothing to close: the teacher writes no files."""


def main(args: Sequence[str] | None = None) -> int:
    """Entry point of ``ros2 run ebn_teach_node teacher``."""
    return run_node(
        TeacherNode,
        program="teacher",
        package="ebn_teach_node",
        description="The scripted human-like teacher: /odom + /sim/episode -> /joy, as a gamepad.",
        specs=PARAMETERS,
        args=args,
    )


if __name__ == "__main__":
    sys.exit(main())
