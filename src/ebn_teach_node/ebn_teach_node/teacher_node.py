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

Like a person (PROTOCOL.md, "The person teacher"), it can answer late. ``teacher:=person`` draws d
per demonstration as the protocol says (from {1, 2}, the striker's world {2, 3}, by the
demonstration's seed: the d ``ebn record --teacher person`` draws); ``reaction`` fixes the lateness
instead. How late depends on ``stepping``, which says how the sim steps:

- ``lockstep``: each step's /joy is the answer to the percepts of d steps before (``reaction`` in
  steps; the first step's while fewer exist), stamped with the step it answers;
- ``realtime``: it decides on what it sees at once and its hand moves ``reaction`` seconds later
  (a person's seconds: the /joy is published then); ``teacher:=person`` waits d - 0.5 step periods
  (measured from the /odom arrivals), so the teach node records the answer d steps late.

Each demonstration's d is logged ("situation 3: answering 2 steps late").
"""

from __future__ import annotations

import heapq
import statistics
import sys
import time
from collections.abc import Sequence
from typing import Any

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
from ebn_core.worlds.striker.teacher import StrikerTeacher, make_striker_teacher
from ebn_core.worlds.teacher import (
    PERSON_TEACHER,
    SCRIPTED_TEACHER,
    TEACHER_KINDS,
    PersonTeacher,
    Teacher,
    make_teacher,
    teacher_seed,
)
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
    ParameterSpec(
        "teacher",
        SCRIPTED_TEACHER,
        "scripted, or person: answer d steps late, d drawn per demonstration (PROTOCOL.md)",
        choices=TEACHER_KINDS,
    ),
    ParameterSpec(
        "reaction",
        0.0,
        "answer late by this much: steps in lockstep (a whole number), seconds in realtime",
        minimum=0.0,
        maximum=20.0,
    ),
    ParameterSpec(
        "stepping",
        "lockstep",
        "how the sim steps: lockstep (reaction in steps) or realtime (reaction in seconds)",
        choices=("lockstep", "realtime"),
    ),
)
# Real time, before two step periods were measured: the quickstart's 5 Hz.
DEFAULT_PERIOD_S = 0.2
# How often a delayed /joy is looked at (real time): well inside half a step at 20 Hz.
DELAY_TICK_S = 0.005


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
        self.kind = str(values["teacher"])
        self.reaction = float(values["reaction"])
        self.realtime = str(values["stepping"]) == "realtime"
        if self.kind == PERSON_TEACHER and self.reaction:
            raise ParameterError("parameter reaction: teacher person draws its own; give one or the other")
        if not self.realtime and self.reaction != int(self.reaction):
            raise ParameterError(
                f"parameter reaction: in lockstep a whole number of steps, not {self.reaction:g}"
            )
        self._delayed: list[tuple[float, int, Joy]] = []  # (due, order, message)
        self._sent = 0
        self._arrivals: list[float] = []  # realtime: wall intervals between consecutive steps
        self._previous_arrival: float | None = None
        self._reaction_steps = 0
        self._situations: dict[int, Situation] = {}
        self.timeline = EpisodeTimeline()  # which episode an /odom is of: /sim/episode says
        self._teacher: Teacher | StrikerTeacher | PersonTeacher | None = None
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
        if self.realtime and (self.kind == PERSON_TEACHER or self.reaction > 0.0):
            self.create_timer(DELAY_TICK_S, self._publish_due)
        late = ""
        if self.kind == PERSON_TEACHER:
            late = ", a person: d steps late, drawn per demonstration"
        elif self.reaction:
            late = f", {self.reaction:g} {'s' if self.realtime else 'steps'} late"
        self.get_logger().info(f"scripted teacher, seed {self.seed}, {self.resources} resource(s){late}")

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
        if self.realtime:
            self._measure_period()
        if self._last is not None and self._last[0] == stamp:
            if not self._delay():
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
            self._teacher = self._new_teacher(situation, striker)
            self._teacher_episode = episode
        if striker:
            with_obstacles = bool(situation.obstacles) or situation.skill != STRIKER
            percepts, robot = percepts_from_ground_truth(
                odometry,
                self._ball_truths.pop(stamp),
                [(x / 1000.0, y / 1000.0) for x, y in situation.obstacles],
                with_obstacles=with_obstacles,
            )
            assert not isinstance(self._teacher, Teacher)  # the striker's (perhaps answering late)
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
        self._last = (stamp, joy)
        delay = self._delay()
        if delay > 0.0:
            # a person's hand: what they saw now moves the stick this much later
            self._sent += 1
            heapq.heappush(self._delayed, (time.monotonic() + delay, self._sent, joy))
            return
        self.joy_publisher.publish(joy)

    def _new_teacher(self, situation: Situation, striker: bool) -> Any:
        """The teacher of one demonstration: scripted, or answering late as the parameters say."""
        seed = teacher_seed(self.seed, situation.index)
        make = make_striker_teacher if striker else make_teacher
        teacher: Any = make(self.kind, seed=seed, skill=situation.skill, resources=self.resources)
        if not self.realtime and self.reaction:
            teacher = PersonTeacher(teacher, reaction=int(self.reaction))
        teacher.reset(situation)
        self._reaction_steps = int(getattr(teacher, "reaction_steps", 0) or 0)
        if self.realtime and isinstance(teacher, PersonTeacher):
            # in real time the lateness is the hand's delay: it sees each step as it comes
            teacher = teacher.teacher
        if self.kind == PERSON_TEACHER or self.reaction:
            steps = f"{self._reaction_steps} step{'' if self._reaction_steps == 1 else 's'} late"
            if not self.realtime:
                late = steps
            elif self.kind == PERSON_TEACHER:
                late = f"{steps} ({self._delay():.2f} s after seeing)"
            else:
                late = f"{self.reaction:g} s late"
            self.get_logger().info(f"situation {situation.index}: answering {late}")
        return teacher

    def _delay(self) -> float:
        """Real time: how long after seeing a step its /joy goes out (0: at once).

        The person teacher's d steps: d - 0.5 step periods, so its answer reaches the teach node
        half a period before the step d later, which the teach node answers with it.
        """
        if not self.realtime:
            return 0.0
        if self.kind == PERSON_TEACHER:
            return max(0.0, (self._reaction_steps - 0.5) * self._period_s())
        return self.reaction

    def _measure_period(self) -> None:
        """Real time: the wall time between /odom arrivals (one per tick, a held step's too)."""
        now = time.monotonic()
        if self._previous_arrival is not None and 0.0 < now - self._previous_arrival < 1.0:
            self._arrivals = [*self._arrivals[-8:], now - self._previous_arrival]
        self._previous_arrival = now

    def _period_s(self) -> float:
        return statistics.median(self._arrivals) if len(self._arrivals) >= 2 else DEFAULT_PERIOD_S

    def _publish_due(self) -> None:
        now = time.monotonic()
        while self._delayed and self._delayed[0][0] <= now:
            self.joy_publisher.publish(heapq.heappop(self._delayed)[2])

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
