"""The teach node: /joy -> the protocol's discrete commands on /cmd_vel, and one bag per demonstration.

The stick is read with teleop_twist_joy's parameter names (``enable_button``,
``require_enable_button``, ``axis_linear.x``, ``axis_angular.yaw``, ``publish_stamped_twist``) and
its deadman: nothing moves unless the enable button is held, and releasing it sends one zero
command at once. Each percept set of the sim (/ball + /obstacles with one stamp) is answered with
exactly one command carrying that stamp (zero while the deadman is released): in ``lockstep`` once a
/joy at least as new as the percepts has come (the scripted teacher stamps its /joy with the step it
answers, a gamepad driver with the time of day), in ``realtime`` at once from the latest /joy.

The paper's world is read through its shipped skill file (``go_to_ball.yaml``:
:func:`ebn_core.skills.paper.paper_skill`), as every node reads it: its topics make a step and its
actions' Twists are the commands; without a ``skill`` the stick is read with the teleop_twist_joy
parameters above and each situation's bag goes to its own skill's folder with what its world
publishes (the striker world's /goal and ball ground truth too). A skill file (``skill``, a path
or a shipped skill's name) names another world: the node subscribes to the topics the skill
declares (raw, whatever their type among the skill file's; the first message of each is checked
against the declared frame), answers each step once every source of one stamp is in (latest
matching: each message of its first source), reads the stick with the skill's gamepad mapping
(:class:`~ebn_teach_node.joy_mapping.SkillJoy`) into the skill's actions and publishes their
declared Twists; the recorder keeps the skill's topics, /cmd_vel, /sim/episode and /odom
(when published) under ``bag_dir/<skill name>/``, which ``ebn learn --skill`` reads. A skill
topic published with another type than the declared one stops the node with one line naming the
skill file's entry; a Joy with too few axes for the mapping is ignored with one line naming the
axis.

Recording (``record``): raw CDR subscriptions of /sim/episode, /odom, /ball, /obstacles and
/cmd_vel (and the striker world's /goal and /sim/ball_truth, where a sim publishes them) feed
:class:`~ebn_teach_node.recorder.DemonstrationRecorder`, which writes one zstd MCAP
rosbag2 bag per demonstration under ``bag_dir/<skill>/`` (fresh names, never overwriting).

Teaching session (``session``, for a person; :mod:`ebn_core.teaching.session` is its state
machine): a situation waits until the person presses ``start_button`` (the teleop window: Enter);
until then, and until the first command that moves the robot, no step is answered (the sim holds
its first step), so no idle time is recorded. ``end_button`` ends the demonstration,
``discard_button`` throws the last one away, ``rerecord_button`` throws it away and sets up its
situation again; thrown-away bags go to ``<skill>/discarded/``, bags cut short (the gamepad fell
silent for ``joy_timeout``, or the node stopped) to ``<skill>/interrupted/``: kept, never learned.
The state (waiting, recording, demonstration k of n, the last outcome, the counts) is published
latched on /teach/session for the teleop window (with a notice when the sim refused a request).
Without /joy for ``joy_timeout`` from the source the node listened to the deadman counts as
released, however many other sources publish: the robot stops. Why a demonstration ended is in
its bag (``metadata.end_reason``: end, discard or re-record pressed; ``metadata.set_apart`` of a
bag set apart), not only the sim's outcome. With two /joy publishers at once the one that pressed the
deadman first drives until it releases it (:class:`ebn_core.teaching.arbitration.JoySources`;
publishers are told apart by ``header.frame_id``).

Corrections (``corrections``, HG-DAgger's human gate): the executor drives, its /cmd_vel
remapped to /nav_vel (twist_mux's name for a planner); holding the deadman takes over, arbitrated
as twist_mux does (:class:`ebn_core.teaching.arbitration.TwistMux`: joystick priority 100 above
navigation 10, both with 0.5 s timeouts on the steps' sim time, so after the release the zero
command holds 0.5 s before the network drives again). Every episode in which the person took over
is recorded as a correction bag under ``bag_dir/<skill>/corrections/`` with the states the network
led to and the steps the person drove (custom_data ``metadata.kind: correction``,
``metadata.corrected_steps``, half-open ranges); episodes nobody corrected are not kept, not even
when cut short. With ``session`` too, each run waits for the start button (the network drives
only then: ``/sim/start`` lets the sim's clock run, so a network that stands at first starts too),
end / discard / re-record work on the run as on a demonstration, and the window counts kept
corrections and untouched runs.

Episode boundaries come from /sim/episode alone, as the executor takes them: its start names the
stamp of step 0, its end the steps (:class:`ebn_core.teaching.episodes.EpisodeTimeline`).

On a robot without a simulator (``episodes:=session``, with ``skill`` and ``session``): the
session's buttons make the episodes and the node steps on its own clock
(:mod:`ebn_core.teaching.robot`): every ``1/rate`` s the latest message of each skill source
gives the step's percepts; a source without a message for ``source_timeout`` (or the skill's
maximum age), or a NaN percept, makes the tick no step (one warning naming it; a demonstration
running then is cut: the robot stops, its bag goes to ``interrupted/``). After start, step 0 is
the first tick the stick moves the robot; each step is answered on /cmd_vel with the stick's
command (zero while the deadman is released); end makes the next tick the end state and keeps
the demonstration as a success. The bag (:class:`~ebn_teach_node.recorder.RobotRecorder`) holds
what /sim/episode would have said, the sources at their receive times and the commands at
their ticks, which ``ebn learn --skill`` reads.

:class:`TeachNode` only wires the collaborators that each do one job: the stick
(:class:`ebn_core.teaching.stick.Stick`: the source in charge, the deadman, each source's
timeout), the step answers (:class:`ebn_core.teaching.answers.StepAnswers`), the correction gate
(:class:`ebn_core.teaching.arbitration.CorrectionGate`), what it hears from a sim and records
(:class:`~ebn_teach_node.recording.RecordingTaps`), the session over ROS
(:class:`~ebn_teach_node.session_control.SessionControl`) and a robot's stepping
(:class:`~ebn_teach_node.robot_stepping.RobotStepping`).
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from geometry_msgs.msg import PointStamped, Twist, TwistStamped
from nav_msgs.msg import Odometry
from rclpy.node import Node
from sensor_msgs.msg import Joy

from ebn_core.io.bag_folders import CORRECTIONS_FOLDER  # what ebn learn reads beside a skill's bags
from ebn_core.io.bags import SCRIPTED_TEACHER
from ebn_core.io.wire import (
    CMD_VEL_TOPIC,
    DIAGNOSTIC_STATUS_TYPE,
    EPISODE_END,
    EPISODE_START,
    EPISODE_TOPIC,
    JOY_TOPIC,
    ODOM_TOPIC,
    ODOMETRY_TYPE,
    OPTIONAL_RECORDED_TOPICS,
    TWIST_STAMPED_TYPE,
)
from ebn_core.learning.corrections import CORRECTED_STEPS_KEY, CORRECTION, KIND_KEY, format_steps
from ebn_core.skills.action_twists import actions_of_twist, twist_of
from ebn_core.skills.extractors import is_stamped
from ebn_core.skills.model import EXACT, Skill, SkillError
from ebn_core.skills.paper import paper_skill
from ebn_core.skills.skill_file import load_skill
from ebn_core.skills.steps import StampedSteps
from ebn_core.teaching import session as teaching
from ebn_core.teaching.answers import StepAnswers
from ebn_core.teaching.arbitration import NAVIGATION_TOPIC, CorrectionGate
from ebn_core.teaching.episodes import EpisodeTimeline
from ebn_core.teaching.session import Action, SessionButtons, TeachingSession
from ebn_core.teaching.stick import JoyInput, Stick
from ebn_core.worlds.actions import ACTIONS, IDLE, Command
from ebn_ros.conversions import cmd_vel_message, header_stamp_ns, stamp_ns
from ebn_ros.qos import TEACH_DEPTH, reliable
from ebn_ros.runtime import ParameterError, ParameterSpec, declare_parameters, run_node
from ebn_ros.skill_types import SKILL_MESSAGE_TYPES, unsubscribable, watch_topic_types
from ebn_teach_node.joy_mapping import JoyLayout, SkillJoy
from ebn_teach_node.recorder import PERSON, DemonstrationRecorder, RobotRecorder
from ebn_teach_node.recording import EpisodeEvent, FrameCheck, RecordingTaps, stamp_of_raw
from ebn_teach_node.robot_stepping import RobotStepping
from ebn_teach_node.session_control import RELEASE_SITUATION, SESSION_TOPIC, SessionControl

# beside metadata.corrected_steps in a correction bag: how to read its ranges
STEP_RANGES = "half-open ranges first..end of 0-based steps: the end step is not included"

LOCKSTEP = "lockstep"
REALTIME = "realtime"
SIM_EPISODES = "sim"
SESSION_EPISODES = "session"

PARAMETERS = (
    ParameterSpec(
        "skill",
        "",
        "a skill file (or a shipped skill's name): record its topics and drive with its gamepad "
        "mapping and actions ('': the paper's world through its shipped go_to_ball skill, the stick "
        "by the parameters below, each situation's bags in its skill's folder)",
    ),
    ParameterSpec("enable_button", 0, "joy button that must be held to move (the deadman)", minimum=0),
    ParameterSpec("require_enable_button", True, "false: the stick moves the robot without the deadman"),
    ParameterSpec("axis_linear.x", 1, "joy axis for walking (pushed forward past axis_threshold)", minimum=0),
    ParameterSpec("axis_angular.yaw", 0, "joy axis for turning (left positive)", minimum=0),
    ParameterSpec(
        "axis_threshold",
        0.5,
        "how far an axis must be pushed to count",
        minimum=0.0,
        maximum=1.0,
        exclusive_minimum=True,
        exclusive_maximum=True,
    ),
    ParameterSpec(
        "publish_stamped_twist", True, "TwistStamped on /cmd_vel (false: plain Twist, no recording)"
    ),
    ParameterSpec("resources", 1, "1: one action a step; 2: walk and a turn together", minimum=1, maximum=2),
    ParameterSpec(
        "stepping",
        LOCKSTEP,
        "lockstep (wait for a /joy as new as the percepts) or realtime",
        choices=(LOCKSTEP, REALTIME),
    ),
    ParameterSpec("record", True, "record each demonstration as a bag"),
    ParameterSpec("bag_dir", "bags", "bags go to bag_dir/<skill>/"),
    ParameterSpec(
        "teacher",
        SCRIPTED_TEACHER,
        "who teaches: the scripted teacher node or a person",
        choices=(SCRIPTED_TEACHER, PERSON),
    ),
    ParameterSpec("teacher_seed", 0, "scripted teacher's base seed (recorded per demonstration)"),
    ParameterSpec("session", False, "a teaching session: situations wait for start; end, discard, re-record"),
    ParameterSpec("demonstrations", 0, "session: demonstrations to keep (0: no limit)"),
    ParameterSpec("start_button", 7, "session: joy button that starts a demonstration (Start)"),
    ParameterSpec("end_button", 6, "session: joy button that ends it (Back)"),
    ParameterSpec("discard_button", 1, "session: joy button that discards the last one (B)"),
    ParameterSpec("rerecord_button", 3, "session: joy button that discards it and repeats its situation (Y)"),
    ParameterSpec("joy_timeout", 0.5, "seconds without /joy after which the deadman counts as released"),
    ParameterSpec(
        "corrections", False, "the executor drives (on /nav_vel); the deadman takes over; correction bags"
    ),
    ParameterSpec(
        "episodes",
        SIM_EPISODES,
        "where demonstrations begin and end: sim (/sim/episode) or session (the session's buttons, "
        "on a robot without a simulator: needs skill and session)",
        choices=(SIM_EPISODES, SESSION_EPISODES),
    ),
    ParameterSpec(
        "rate",
        0.0,
        "episodes:=session: steps per second (0: the skill's step.rate_hz under match: latest, "
        "else the paper's 10 Hz)",
        minimum=0.0,
    ),
    ParameterSpec(
        "source_timeout",
        0.5,
        "episodes:=session: seconds after which a source's latest message is missing (no step; "
        "the skill's max age if smaller)",
        minimum=0.0,
        exclusive_minimum=True,
    ),
)


class TeachNode(Node):
    """The wiring of the teaching collaborators: the stick, the step answers, the recorder's taps,
    the session, the correction gate, a robot's stepping."""

    def __init__(self) -> None:
        super().__init__("teach")
        values = declare_parameters(self, PARAMETERS)
        self.finished = False
        self.exit_status = 0
        named = _load_skill(str(values["skill"]))
        # the paper's world is read through its shipped skill file, as every node reads it; a node
        # without a skill file records each situation's world (its skill's folder, its topics)
        self.skill = named if named is not None else paper_skill()
        self.records_a_skill = named is not None
        self.layout = _layout(values, named)
        self.stepping = str(values["stepping"])
        self.stamped = bool(values["publish_stamped_twist"])
        self.robot = str(values["episodes"]) == SESSION_EPISODES
        _check_parameters(values, named, robot=self.robot, stamped=self.stamped)
        self.timeline = EpisodeTimeline()  # where each episode lies on the stamps (the executor's rule)
        self.recorder = self._recorder(values)
        try:
            self.stick = Stick(self.layout, float(values["joy_timeout"]))
        except ValueError as error:
            raise ParameterError(f"parameter joy_timeout: {error}") from None
        self._warned_sources = False
        self.gate = CorrectionGate() if bool(values["corrections"]) else None
        self.answers: StepAnswers[TwistStamped | Twist] = StepAnswers(
            self.timeline, self._step_topics()[-1], self._pairing()
        )

        qos = reliable(TEACH_DEPTH)
        self.cmd_publisher = self.create_publisher(
            TwistStamped if self.stamped else Twist, CMD_VEL_TOPIC, qos
        )
        self.create_subscription(Joy, JOY_TOPIC, self._on_joy, qos)
        self.create_timer(0.1, self._watch_joy)
        if self.gate is not None:
            self.create_subscription(TwistStamped, NAVIGATION_TOPIC, self._on_nav, qos)
        self.robot_stepping: RobotStepping | None = None
        if self.robot:
            assert isinstance(self.recorder, RobotRecorder)
            self.robot_stepping = RobotStepping(
                self,
                self.skill,
                rate_hz=float(values["rate"]),
                source_timeout_s=float(values["source_timeout"]),
                recorder=self.recorder,
                publish=self._publish_cmd_vel,
                command=lambda: self.stick.command() if self._may_drive() else IDLE,
                carry_out=self._carry_out,
                stop=self._stop,
                finished=lambda: self.finished,
                qos=qos,
            )
        self._frames = FrameCheck(self.skill)
        self.session = self._session(values)
        if self.robot_stepping is not None:
            assert self.session is not None
            self.robot_stepping.start(self.session.session, self.layout.resources, self._on_robot_source)
        else:
            self.taps = RecordingTaps(
                self,
                self.recorder,
                step_topics=self._step_topic_types(),
                recorded=self._recorded_only_types(),
                on_step=self._on_step_message,
                on_episode=self._on_episode,
                qos=qos,
            )
        self._say_hello(values)

    # -- construction ---------------------------------------------------------------------------

    def _recorder(self, values: dict[str, Any]) -> DemonstrationRecorder | None:
        if not bool(values["record"]):
            return None
        bag_dir = Path(str(values["bag_dir"]))
        try:
            bag_dir.mkdir(parents=True, exist_ok=True)
        except OSError as error:
            raise ParameterError(f"parameter bag_dir: {bag_dir}: {error}") from None
        recorder = (RobotRecorder if self.robot else DemonstrationRecorder)(
            bag_dir,
            teacher=str(values["teacher"]),
            base_seed=int(values["teacher_seed"]),
            resources=self.layout.resources,
            log=self.get_logger().info,
            # a skill's bags (its folder, its topics), or each situation's world's
            topics=frozenset(self._step_topics()) if self.records_a_skill else None,
            skill=self.skill.name if self.records_a_skill else None,
            types=_recorded_types(self.skill) if self.records_a_skill else None,
            timeline=self.timeline,
        )
        if bool(values["corrections"]):
            recorder.subfolder = CORRECTIONS_FOLDER
        return recorder

    def _session(self, values: dict[str, Any]) -> SessionControl | None:
        if not bool(values["session"]):
            return None
        if self.recorder is None:
            raise ParameterError("parameter session: a teaching session records (record:=true)")
        try:
            buttons = SessionButtons(
                start_button=int(values["start_button"]),
                end_button=int(values["end_button"]),
                discard_button=int(values["discard_button"]),
                rerecord_button=int(values["rerecord_button"]),
            )
            session = TeachingSession(target=int(values["demonstrations"]), corrections=self.gate is not None)
        except ValueError as error:
            raise ParameterError(
                f"parameters start/end/discard/rerecord_button, demonstrations: {error}"
            ) from None
        if self.layout.enable_button in buttons.indices().values():
            raise ParameterError("parameters: enable_button must differ from the session's buttons")
        stepping = self.robot_stepping
        return SessionControl(
            self,
            session,
            buttons,
            self.recorder,
            on_begin=self._on_begin,
            on_episode_action=None if stepping is None else stepping.episode_action,
        )

    def _step_topics(self) -> list[str]:
        """The topics whose messages make a step (the sim's last one last: its repeat means the
        same step sent again)."""
        return _step_topics(self.skill)

    def _step_topic_types(self) -> dict[str, type]:
        return {topic: SKILL_MESSAGE_TYPES[kind] for topic, kind in self.skill.topics.items()}

    def _recorded_only_types(self) -> dict[str, type]:
        """What a bag holds besides the step topics (subscribed only when recording)."""
        if not self.records_a_skill:
            optional = {topic: PointStamped for topic in OPTIONAL_RECORDED_TOPICS}  # the striker world's
            return {ODOM_TOPIC: Odometry, CMD_VEL_TOPIC: TwistStamped, **optional}
        odom = {} if ODOM_TOPIC in self.skill.topics else {ODOM_TOPIC: Odometry}  # ground truth, if any
        return {CMD_VEL_TOPIC: TwistStamped, **odom}

    def _pairing(self) -> Callable[[str, int], bool]:
        """Whether a message part completes its step: every step topic of one stamp is in."""
        steps = StampedSteps(_step_topics(self.skill))
        return lambda topic, stamp: steps.add(topic, stamp, None) is not None

    def _say_hello(self, values: dict[str, Any]) -> None:
        where = f"recording to {values['bag_dir']}/<skill>/" if self.recorder is not None else "not recording"
        if self.robot_stepping is not None:
            where += f"; episodes from the session's buttons, stepping at {self.robot_stepping.rate_hz:g} Hz"
        where += f"; skill {self.skill.name} ({', '.join(self.skill.topics)})"
        watch_topic_types(self, self.skill, "teach", lambda: self._stop(2))
        stepping = "own clock" if self.robot else self.stepping
        teacher = values["teacher"]
        self.get_logger().info(
            f"teaching ({stepping}, {self.layout.resources} resource(s), teacher {teacher}): {where}"
        )

    def _stop(self, status: int) -> None:
        """Stop with ``status`` (a skill topic of another type or frame: 2)."""
        if not self.finished:
            self.exit_status, self.finished = status, True

    # -- what the sim sends ----------------------------------------------------------------------

    def _on_step_message(self, topic: str, raw: bytes) -> None:
        """A step topic's message: checked (a skill's first one per topic), recorded, answered."""
        if self._check_frame(topic, raw):
            return
        if self.recorder is not None:
            self.recorder.message(topic, raw)
        stamp = stamp_of_raw(raw)
        if stamp is None:
            return
        again = self.answers.part(topic, stamp)
        if again is not None:
            self.cmd_publisher.publish(again)  # the same step sent again
        elif stamp in self.answers.pending:
            self._answer_pending()

    def _on_robot_source(self, topic: str) -> Callable[[Any], None]:
        def on_message(raw: Any) -> None:
            if not self._check_frame(topic, raw) and self.robot_stepping is not None:
                self.robot_stepping.message(topic, raw)

        return on_message

    def _check_frame(self, topic: str, raw: bytes) -> bool:
        """True when nothing more may be done with the message (a wrong frame stops the node)."""
        problem = self._frames.problem(topic, raw) if self._frames is not None else None
        if problem is not None:
            print(f"teach: {problem}", file=sys.stderr)
            self._stop(2)
        return self.finished

    def _on_episode(self, event: EpisodeEvent | str, raw: bytes) -> None:
        """/sim/episode: where the episodes lie; the recorder's bags; the session's situations."""
        if isinstance(event, str):
            self.get_logger().warn(event, throttle_duration_sec=5.0)
            return
        if event.event == EPISODE_START:
            if event.first_stamp is not None:
                self.timeline.started(event.episode, event.first_stamp, event.situation.step_limit)
            if self.recorder is not None:
                self.recorder.episode_started(event.episode, event.situation, raw, event.first_stamp)
            if self.session is not None:
                self._carry_out(self.session.session.situation_ready(event.episode, event.situation.name))
        elif event.event == EPISODE_END and event.steps is not None:
            self.timeline.ended(event.episode, event.steps)
            if (
                self.recorder is not None
                and self.session is not None
                and self.session.session.holds(event.episode)
            ):
                # a situation set aside before it started (a re-record while waiting): no bag of it
                self.recorder.drop(event.episode, "set aside before it was started")
            if self.recorder is not None and event.outcome:
                taken_over = self._mark_correction(event.episode, event.steps) if self.gate else True
                self.recorder.episode_ended(event.episode, raw, event.steps, event.outcome)
                if self.session is not None:
                    self._carry_out(
                        self.session.session.episode_ended(
                            event.episode, event.outcome, taken_over=taken_over
                        )
                    )
        self._answer_pending()

    # -- the stick ------------------------------------------------------------------------------

    def _on_joy(self, message: Joy) -> None:
        problem = self.layout.shortfall(message.axes, message.buttons)
        if problem is not None:
            self.get_logger().warn(f"ignoring /joy: {problem}", throttle_duration_sec=10.0)
            return
        # Sources are told apart by header.frame_id (joy_node "joy", the teleop window "teleop",
        # the scripted teacher "teacher"): this rclpy build cannot hand callbacks the publisher's id.
        source = message.header.frame_id
        joy = JoyInput(source, list(message.axes), list(message.buttons), stamp_ns(message.header.stamp))
        released = self.stick.receive(joy, time.monotonic_ns())
        if released is None:
            if not self._warned_sources:
                self._warned_sources = True
                count = self.stick.sources.sources
                self.get_logger().warn(f"{count} /joy publishers at once: the one holding the deadman drives")
            return
        if self.session is not None:
            self.session.joy(source, joy.buttons)
        if self.stepping == REALTIME and released and self._may_drive():
            # teleop_twist_joy's one zero command on release; off the step grid, so it answers no step.
            self.cmd_publisher.publish(self._cmd_vel(IDLE, self.answers.last_answered + 1))
        self._answer_pending()

    def _watch_joy(self) -> None:
        """A /joy source silent for joy_timeout is gone; the one the stick listened to was a
        release: the robot stops and an open demonstration is cut."""
        gone, silence = self.stick.expire(time.monotonic_ns())
        if self.session is not None:
            for source in gone:
                self.session.forget(source)
        if silence is None:
            return
        self.get_logger().warn(f"{silence.line()} (gamepad unplugged?): the robot stops")
        if self.session is not None:
            self._carry_out(self.session.session.joy_lost(silence.line(), taken_over=self._taken_over()))

    def _may_drive(self) -> bool:
        return self.session is None or self.session.may_drive

    # -- answering ------------------------------------------------------------------------------

    def _answer_pending(self) -> None:
        self.answers.answer(self._decide, self._publish_answer)

    def _decide(self, stamp: int) -> Command | None:
        """The command answering the step at ``stamp``, or None while it must wait."""
        held = self.session is not None and (
            not self.session.may_drive or self.timeline.episode_of(stamp) is None  # its start has not come
        )
        if self.gate is not None:
            if held:
                return None  # the person has not started this run: the sim holds the situation
            # None: the executor's answer to this step has not come yet (an idle first answer goes:
            # the run was released at start)
            return self.gate.choose(stamp, self.stick.holding, self.stick.command())
        if self.stepping == LOCKSTEP and (self.stick.latest is None or self.stick.stamp_ns < stamp):
            return None
        command = self.stick.command()
        if held or (self.session is not None and self.timeline.is_first_step(stamp) and command.is_idle):
            return None  # not started, or started but not moved yet: the sim holds the first step
        return command

    def _publish_answer(self, command: Command, stamp: int) -> TwistStamped | Twist:
        return self._publish_cmd_vel(command, stamp)

    def _publish_cmd_vel(self, command: Command, stamp: int) -> TwistStamped | Twist:
        message = self._cmd_vel(command, stamp)
        self.cmd_publisher.publish(message)
        return message

    def _cmd_vel(self, command: Command, stamp: int) -> TwistStamped | Twist:
        """The /cmd_vel of a command: the Twists the skill declares for its actions."""
        message = cmd_vel_message(command, stamp, stamped=self.stamped)
        twist = message.twist if isinstance(message, TwistStamped) else message
        fields = twist_of(self.skill, command.actions)
        twist.linear.x, twist.linear.y = fields["linear.x"], fields["linear.y"]
        twist.angular.z = fields["angular.z"]
        return message

    # -- the session ----------------------------------------------------------------------------

    def _carry_out(self, actions: list[Action]) -> None:
        assert self.session is not None
        self.session.carry_out(actions)

    def _on_begin(self, action: Action) -> None:
        if self.robot_stepping is not None:
            self.robot_stepping.begin(action)
        if self.gate is not None and self.session is not None:
            # the network drives from the person's start, even one that stands at first: the sim
            # would hold an idle first step for good (hold_first_step)
            self.session.request(RELEASE_SITUATION)
        self._answer_pending()

    # -- corrections ----------------------------------------------------------------------------

    def _on_nav(self, message: TwistStamped) -> None:
        assert self.gate is not None
        self.gate.navigation(header_stamp_ns(message), self._decode(message))
        self._answer_pending()

    def _decode(self, message: TwistStamped) -> Command:
        """The command a /cmd_vel (the executor's, on /nav_vel) means."""
        twist = message.twist
        fields = {"linear.x": twist.linear.x, "linear.y": twist.linear.y, "angular.z": twist.angular.z}
        # the paper's robot with one resource runs one action a step (the one commanded furthest)
        one = self.layout.resources == 1 and set(self.skill.action_names) <= set(ACTIONS)
        return Command.from_actions(actions_of_twist(self.skill, fields, one_action=one))

    def _mark_correction(self, episode: int, length: int) -> bool:
        """At an episode's end: a correction bag if the person took over (True), else no bag."""
        assert self.recorder is not None and self.gate is not None
        steps = self.gate.corrected_steps(self.timeline.span(episode), length)
        if steps:
            self.recorder.mark(episode, KIND_KEY, CORRECTION)
            self.recorder.mark(episode, CORRECTED_STEPS_KEY, format_steps(steps))
            self.recorder.mark(episode, CORRECTED_STEPS_KEY + "_are", STEP_RANGES)
            self.get_logger().info(
                f"correction: the person drove {len(steps)} steps of episode {episode} "
                f"(steps {_inclusive(steps)})"
            )
            return True
        self.recorder.drop(episode, "nobody took over: not a correction")
        return False

    def _taken_over(self) -> bool:
        """Corrections: whether the person drove a step of the open run (else it is no correction)."""
        if self.gate is None or self.recorder is None or self.recorder.open_episode is None:
            return True
        return self.gate.touched(self.timeline.span(self.recorder.open_episode))

    def close(self) -> None:
        """Close the open bag (a valid bag; unfinished ones are skipped by the learner)."""
        taken_over = self._taken_over()
        if self.session is not None:
            self._carry_out(self.session.session.shutdown(taken_over=taken_over))
        if self.gate is not None and self.recorder is not None and self.recorder.open_episode is not None:
            if taken_over:  # an episode cut short is no correction to learn from: kept apart
                self.recorder.set_apart(
                    self.recorder.open_episode, teaching.INTERRUPTED_FOLDER, "stopped during the episode"
                )
            else:  # runs left alone are not kept
                self.recorder.drop(self.recorder.open_episode, "stopped; nobody took over: not a correction")
        if self.recorder is not None:
            self.recorder.close()
            if self.recorder.failed is not None:
                self.exit_status = 1


def _inclusive(steps: set[int]) -> str:
    """Steps as a person reads them: ``{27, 28, 41}`` -> ``"27-28, 41"`` (both ends included)."""
    ranges: list[list[int]] = []
    for step in sorted(steps):
        if ranges and ranges[-1][1] == step - 1:
            ranges[-1][1] = step
        else:
            ranges.append([step, step])
    return ", ".join(f"{low}-{high}" if high > low else f"{low}" for low, high in ranges)


def _layout(values: dict[str, Any], skill: Skill | None) -> JoyLayout | SkillJoy:
    """How the stick reads: the skill's gamepad, or teleop_twist_joy's parameters (the paper's)."""
    try:
        if skill is not None:
            return SkillJoy(skill, int(values["resources"]))
        return JoyLayout(
            enable_button=int(values["enable_button"]),
            require_enable_button=bool(values["require_enable_button"]),
            axis_linear_x=int(values["axis_linear.x"]),
            axis_angular_yaw=int(values["axis_angular.yaw"]),
            axis_threshold=float(values["axis_threshold"]),
            resources=int(values["resources"]),
        )
    except ValueError as error:
        raise ParameterError(f"parameter{' skill' if skill is not None else 's'}: {error}") from None


def _check_parameters(values: dict[str, Any], skill: Skill | None, *, robot: bool, stamped: bool) -> None:
    """The combinations the node refuses."""
    if bool(values["record"]) and not stamped:
        raise ParameterError(
            "parameter publish_stamped_twist: recording needs stamped commands (TwistStamped)"
        )
    if robot:
        _check_robot_parameters(values, skill)
    if bool(values["corrections"]) and not bool(values["record"]):
        raise ParameterError("parameter corrections: needs record:=true")


def _check_robot_parameters(values: dict[str, Any], skill: Skill | None) -> None:
    """episodes:=session needs a skill, a session that records, and no corrections."""
    if skill is None:
        raise ParameterError("parameter episodes: session needs skill:=FILE (the sources to step on)")
    if not bool(values["session"]):
        raise ParameterError(
            "parameter episodes: session needs session:=true (its buttons make the episodes)"
        )
    if not bool(values["record"]):
        raise ParameterError("parameter episodes: session records demonstrations (record:=true)")
    if bool(values["corrections"]):
        raise ParameterError("parameter episodes: session has no corrections yet (they need the sim)")


def _step_topics(skill: Skill) -> list[str]:
    """The topics whose messages make a step: under exact matching all of the skill's sources (one
    stamp), under latest matching its first source alone (the others are not synchronised with it:
    each of its messages is a step, answered at once; the others are recorded as they come)."""
    topics = list(skill.topics)
    return topics if skill.step.match == EXACT else topics[:1]


def _recorded_types(skill: Skill) -> dict[str, str]:
    """What a skill's bag holds: the episode, the ground truth, the skill's sources, the commands."""
    return {
        EPISODE_TOPIC: DIAGNOSTIC_STATUS_TYPE,
        ODOM_TOPIC: ODOMETRY_TYPE,
        **skill.topics,
        CMD_VEL_TOPIC: TWIST_STAMPED_TYPE,
    }


def _load_skill(name: str) -> Skill | None:
    """The skill file of parameter ``skill`` checked for teaching (None: the paper's world)."""
    if not name:
        return None
    try:
        skill = load_skill(name)
    except SkillError as error:
        raise ParameterError(f"parameter skill: {error}") from None
    problem = unsubscribable(skill, skill.source)
    if problem is not None:
        raise ParameterError(f"parameter skill: {problem}")
    for percept in skill.percepts:
        if not is_stamped(percept.message_type):
            raise ParameterError(
                f"parameter skill: {skill.source}: percepts.{percept.name}: {percept.message_type} has no "
                "header stamp; the recorder sorts a step's messages by their stamps"
            )
    return skill


def main(args: Sequence[str] | None = None) -> int:
    """Entry point of ``ros2 run ebn_teach_node teach``."""
    return run_node(
        TeachNode,
        program="teach",
        package="ebn_teach_node",
        description="Teaching: /joy -> discrete commands on /cmd_vel, one rosbag2 bag per demonstration.",
        specs=PARAMETERS,
        args=args,
    )


if __name__ == "__main__":
    sys.exit(main())


__all__ = ["SESSION_TOPIC", "TeachNode", "main"]
