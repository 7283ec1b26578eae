"""The teach node: /joy -> the protocol's discrete commands on /cmd_vel, and one bag per demonstration.

The stick is read with teleop_twist_joy's parameter names (``enable_button``,
``require_enable_button``, ``axis_linear.x``, ``axis_angular.yaw``, ``publish_stamped_twist``) and
its deadman: nothing moves unless the enable button is held, and releasing it sends one zero
command at once. Each percept set of the sim (/ball + /obstacles with one stamp) is answered with
exactly one command carrying that stamp (zero while the deadman is released): in ``lockstep`` once a
/joy at least as new as the percepts has come (the scripted teacher stamps its /joy with the step it
answers, a gamepad driver with the time of day), in ``realtime`` at once from the latest /joy.

A skill file (``skill``, a path or a shipped skill's name) replaces the paper's world: the node
subscribes to the topics the skill declares (raw, whatever their type among the skill file's; the
first message of each is checked against the declared frame),
answers each step once every source of one stamp is in (latest matching: each message of its first
source), reads the stick with the skill's gamepad
mapping (:class:`~ebn_teach_node.joy_mapping.SkillJoy`) into the skill's actions and publishes
their declared Twists; the recorder keeps the skill's topics, /cmd_vel, /sim/episode and /odom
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
latched on /teach/session for the teleop window. Without /joy for ``joy_timeout`` the deadman
counts as released: the robot stops. With two /joy publishers at once the one that pressed the
deadman first drives until it releases it (:class:`ebn_core.teaching.arbitration.JoySources`;
publishers are told apart by ``header.frame_id``).

Corrections (``corrections``, HG-DAgger's human gate): the executor drives, its /cmd_vel
remapped to /nav_vel (twist_mux's name for a planner); holding the deadman takes over, arbitrated
as twist_mux does (:class:`ebn_core.teaching.arbitration.TwistMux`: joystick priority 100 above
navigation 10, both with 0.5 s timeouts on the steps' sim time, so after the release the zero
command holds 0.5 s before the network drives again). Every episode in which the person took over
is recorded as a correction bag under ``bag_dir/<skill>/corrections/`` with the states the network
led to and the steps the person drove (custom_data ``metadata.kind: correction``,
``metadata.corrected_steps``); episodes nobody corrected are not kept. With ``session`` too, each
run waits for the start button (the network drives only then), end / discard / re-record work on
the run as on a demonstration, and the window counts kept corrections and untouched runs.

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
"""

from __future__ import annotations

import functools
import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, cast

from diagnostic_msgs.msg import DiagnosticStatus, KeyValue
from geometry_msgs.msg import PointStamped, PoseArray, Twist, TwistStamped
from nav_msgs.msg import Odometry
from rclpy.node import Node
from rclpy.serialization import deserialize_message, serialize_message
from sensor_msgs.msg import Joy
from std_srvs.srv import Trigger

from ebn_core.io.bags import SCRIPTED_TEACHER
from ebn_core.io.wire import (
    BALL_TOPIC,
    CMD_VEL_TOPIC,
    DIAGNOSTIC_STATUS_TYPE,
    EPISODE_END,
    EPISODE_START,
    EPISODE_TOPIC,
    JOY_TOPIC,
    OBSTACLES_TOPIC,
    ODOM_TOPIC,
    ODOMETRY_TYPE,
    OPTIONAL_RECORDED_TOPICS,
    TWIST_STAMPED_TYPE,
    TopicsError,
    command_from_twist,
    episode_first_stamp,
    situation_from_values,
)
from ebn_core.learning.corrections import CORRECTED_STEPS_KEY, CORRECTION, KIND_KEY, format_steps
from ebn_core.skills.commands import actions_of_twist
from ebn_core.skills.extractors import frame_of, is_stamped
from ebn_core.skills.model import EXACT, LATEST, Skill, SkillError
from ebn_core.skills.skill_file import load_skill
from ebn_core.skills.steps import RawPercepts, StampedSteps
from ebn_core.teaching import robot
from ebn_core.teaching import session as teaching
from ebn_core.teaching.arbitration import JOYSTICK, NAVIGATION, NAVIGATION_TOPIC, JoySources, TwistMux
from ebn_core.teaching.episodes import STEP_PERIOD_NS, EpisodeTimeline
from ebn_core.teaching.robot import (
    PAPER_RATE_HZ,
    PERSON_OUTCOME,
    Missing,
    RobotSteps,
    RobotTakes,
    SourceWarnings,
    end_values,
    robot_situation,
    start_values,
)
from ebn_core.teaching.session import Action, ButtonEdges, SessionButtons, TeachingSession
from ebn_core.worlds.actions import IDLE, Command
from ebn_ros.conversions import cmd_vel_message, episode_number, header_stamp_ns, key_values, stamp_ns
from ebn_ros.pairing import PerceptPairing
from ebn_ros.qos import TEACH_DEPTH, episode_qos, reliable
from ebn_ros.runtime import ParameterError, ParameterSpec, declare_parameters, run_node
from ebn_ros.skill_types import SKILL_MESSAGE_TYPES, unsubscribable, watch_topic_types
from ebn_teach_node.joy_mapping import Deadman, JoyLayout, SkillJoy
from ebn_teach_node.recorder import PERSON, DemonstrationRecorder, RobotRecorder

SESSION_TOPIC = "/teach/session"
CORRECTIONS_FOLDER = "corrections"  # what ebn learn reads beside a skill's demonstrations
# the session's actions a simulator carries out, which the node does itself on a robot
ROBOT_EPISODE_ACTIONS = (teaching.END_EPISODE, teaching.NEXT_SITUATION, teaching.REPEAT_SITUATION)

LOCKSTEP = "lockstep"
REALTIME = "realtime"
SIM_EPISODES = "sim"
SESSION_EPISODES = "session"

PARAMETERS = (
    ParameterSpec(
        "skill",
        "",
        "a skill file (or a shipped skill's name): record its topics and drive with its gamepad "
        "mapping and actions ('': the paper's /ball and /obstacles, walk and turns)",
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
    """Joystick to commands, one answer per percept set, and the demonstration recorder."""

    def __init__(self) -> None:
        super().__init__("teach")
        values = declare_parameters(self, PARAMETERS)
        self.finished = False
        self.exit_status = 0
        self.skill = _load_skill(str(values["skill"]))
        self.layout: JoyLayout | SkillJoy
        if self.skill is not None:
            try:
                self.layout = SkillJoy(self.skill, int(values["resources"]))
            except ValueError as error:
                raise ParameterError(f"parameter skill: {error}") from None
        else:
            self.layout = _paper_layout(values)
        self.stepping = str(values["stepping"])

        self.stamped = bool(values["publish_stamped_twist"])
        teacher = str(values["teacher"])
        record = bool(values["record"])
        if record and not self.stamped:
            raise ParameterError(
                "parameter publish_stamped_twist: recording needs stamped commands (TwistStamped)"
            )
        # where each episode lies on the stamps, from /sim/episode alone (the executor's rule)
        self.timeline = EpisodeTimeline()
        self.robot = str(values["episodes"]) == SESSION_EPISODES
        if self.robot:
            _check_robot_parameters(values, self.skill)
        self.recorder: DemonstrationRecorder | None = None
        if record:
            bag_dir = Path(str(values["bag_dir"]))
            try:
                bag_dir.mkdir(parents=True, exist_ok=True)
            except OSError as error:
                raise ParameterError(f"parameter bag_dir: {bag_dir}: {error}") from None
            self.recorder = (RobotRecorder if self.robot else DemonstrationRecorder)(
                bag_dir,
                teacher=teacher,
                base_seed=int(values["teacher_seed"]),
                resources=self.layout.resources,
                log=self.get_logger().info,
                topics=None if self.skill is None else frozenset(_step_topics(self.skill)),
                skill=None if self.skill is None else self.skill.name,
                types=None if self.skill is None else _recorded_types(self.skill),
                timeline=self.timeline,
            )

        self.joy_timeout = float(values["joy_timeout"])
        if not self.joy_timeout > 0.0:
            raise ParameterError(f"parameter joy_timeout: must be > 0, not {self.joy_timeout}")
        self.sources = JoySources(self.layout.enable_button, self.joy_timeout)
        self._joy_received: float | None = None
        self._warned_sources = False
        self.corrections = bool(values["corrections"])
        self.session: TeachingSession | None = None
        if bool(values["session"]):
            if self.recorder is None:
                raise ParameterError("parameter session: a teaching session records (record:=true)")
            try:
                buttons = SessionButtons(
                    start_button=int(values["start_button"]),
                    end_button=int(values["end_button"]),
                    discard_button=int(values["discard_button"]),
                    rerecord_button=int(values["rerecord_button"]),
                )
                self.session = TeachingSession(
                    target=int(values["demonstrations"]), corrections=self.corrections
                )
            except ValueError as error:
                raise ParameterError(
                    f"parameters start/end/discard/rerecord_button, demonstrations: {error}"
                ) from None
            if self.layout.enable_button in buttons.indices().values():
                raise ParameterError("parameters: enable_button must differ from the session's buttons")
            self.edges = ButtonEdges(buttons)

        if self.corrections and self.recorder is None:
            raise ParameterError("parameter corrections: needs record:=true")
        if self.corrections and self.recorder is not None:
            self.recorder.subfolder = CORRECTIONS_FOLDER
        self.mux = TwistMux()
        self._nav: dict[int, Command] = {}  # the executor's answer per step stamp
        self._corrected: set[int] = set()  # stamps of the steps the person drove
        self._was_holding = False

        self.deadman = Deadman()
        self._joy: Joy | None = None
        self._joy_stamp = -1
        self._pairing: PerceptPairing[None] = PerceptPairing()
        self._skill_steps = StampedSteps(_step_topics(self.skill)) if self.skill is not None else None
        # the topic whose repeated message means "the same step sent again" (the sim's last one)
        self._repeat_topic = BALL_TOPIC if self.skill is None else _step_topics(self.skill)[-1]
        self._pending: list[int] = []  # complete percept sets waiting for a new enough /joy
        self._answered: dict[int, TwistStamped | Twist] = {}
        self._last_answered = 0

        qos = reliable(TEACH_DEPTH)
        message_type = TwistStamped if self.stamped else Twist
        self.cmd_publisher = self.create_publisher(message_type, CMD_VEL_TOPIC, qos)
        self.create_subscription(Joy, JOY_TOPIC, self._on_joy, qos)
        self.create_timer(0.1, self._watch_joy)
        if self.corrections:
            self.create_subscription(TwistStamped, NAVIGATION_TOPIC, self._on_nav, qos)
        self.sim_services: dict[str, Any] = {}
        if self.session is not None:
            self.status_publisher = self.create_publisher(
                DiagnosticStatus, SESSION_TOPIC, reliable(1, latched=True)
            )
            if not self.robot:
                self.sim_services = {
                    teaching.END_EPISODE: self.create_client(Trigger, "/sim/end"),
                    teaching.NEXT_SITUATION: self.create_client(Trigger, "/sim/next"),
                    teaching.REPEAT_SITUATION: self.create_client(Trigger, "/sim/repeat"),
                }
            self.create_timer(1.0, self._publish_status)
            self._publish_status()
        if self.robot:
            assert self.skill is not None
            self._start_robot(self.skill, values, qos)
        elif self.recorder is None:  # recording reads /sim/episode raw; otherwise only for the timeline
            self.create_subscription(DiagnosticStatus, EPISODE_TOPIC, self._on_episode, episode_qos())
        if self.robot:
            pass  # _start_robot subscribed to what a robot's session records
        elif self.skill is not None:
            self._subscribe_skill(self.skill, qos)
        elif self.recorder is not None:
            # Raw subscriptions: the bytes go to the bag as they came; only header stamps are read.
            self.create_subscription(
                DiagnosticStatus, EPISODE_TOPIC, self._on_episode_raw, episode_qos(), raw=True
            )
            self.create_subscription(
                Odometry, ODOM_TOPIC, lambda raw: self._record(ODOM_TOPIC, cast(bytes, raw)), qos, raw=True
            )
            self.create_subscription(
                TwistStamped,
                CMD_VEL_TOPIC,
                lambda raw: self._record(CMD_VEL_TOPIC, cast(bytes, raw)),
                qos,
                raw=True,
            )
            self.create_subscription(PointStamped, BALL_TOPIC, self._on_ball_raw, qos, raw=True)
            self.create_subscription(PoseArray, OBSTACLES_TOPIC, self._on_obstacles_raw, qos, raw=True)
            for topic in OPTIONAL_RECORDED_TOPICS:  # the striker world's /goal and ball ground truth
                self.create_subscription(
                    PointStamped, topic, functools.partial(self._record_raw, topic), qos, raw=True
                )
            self.create_timer(0.1, self.recorder.poll)
        else:
            self.create_subscription(PointStamped, BALL_TOPIC, self._on_ball, qos)
            self.create_subscription(PoseArray, OBSTACLES_TOPIC, self._on_obstacles, qos)

        where = f"recording to {values['bag_dir']}/<skill>/" if self.recorder is not None else "not recording"
        if self.robot:
            where += (
                f"; episodes from the session's buttons, stepping at {1e9 / self.robot_steps.period_ns:g} Hz"
            )
        if self.skill is not None:
            where += f"; skill {self.skill.name} ({', '.join(self.skill.topics)})"
            watch_topic_types(self, self.skill, "teach", self._stop_on_bad_topic_type)
        stepping = "own clock" if self.robot else self.stepping
        self.get_logger().info(
            f"teaching ({stepping}, {self.layout.resources} resource(s), teacher {teacher}): {where}"
        )

    # -- a skill's topics -----------------------------------------------------------------------

    def _subscribe_skill(self, skill: Skill, qos: Any) -> None:
        """Raw subscriptions of the skill's topics (recorded as they came, stamps read from the
        bytes), /sim/episode and /cmd_vel for the recorder, /odom too when it is published."""
        if self.recorder is not None:
            self.create_subscription(
                DiagnosticStatus, EPISODE_TOPIC, self._on_episode_raw, episode_qos(), raw=True
            )
            self.create_subscription(
                TwistStamped,
                CMD_VEL_TOPIC,
                lambda raw: self._record(CMD_VEL_TOPIC, cast(bytes, raw)),
                qos,
                raw=True,
            )
            if ODOM_TOPIC not in skill.topics:  # the ground truth, when there is one (not required)
                self.create_subscription(
                    Odometry,
                    ODOM_TOPIC,
                    lambda raw: self._record(ODOM_TOPIC, cast(bytes, raw)),
                    qos,
                    raw=True,
                )
            self.create_timer(0.1, self.recorder.poll)
        for topic, message_type in skill.topics.items():
            self.create_subscription(
                SKILL_MESSAGE_TYPES[message_type], topic, self._skill_callback(topic), qos, raw=True
            )

    def _skill_callback(self, topic: str) -> Callable[[Any], None]:
        skill = self.skill
        assert skill is not None
        frames = [(p.name, p.frame) for p in skill.percepts if p.topic == topic and p.frame]
        message_class = SKILL_MESSAGE_TYPES[skill.topics[topic]]
        checked = [not frames]

        def on_message(raw: Any) -> None:
            if not checked[0]:
                # the first message's frame against the declared one: a wrong frame would be
                # recorded and learned as if it were right, so nothing is answered or kept
                checked[0] = True
                frame = frame_of(deserialize_message(cast(bytes, raw), message_class))
                wrong = [(name, declared) for name, declared in frames if declared != frame]
                if wrong:
                    name, declared = wrong[0]
                    print(
                        f"teach: {topic}: frame {frame!r}, but {skill.source}: percepts.{name} "
                        f"declares {declared!r}",
                        file=sys.stderr,
                    )
                    self.exit_status, self.finished = 2, True
            if self.finished:
                return
            if self.robot:
                self._robot_message(topic, cast(bytes, raw))
                return
            if self.recorder is not None:
                self._record(topic, cast(bytes, raw))
            self._percept_part(topic, _stamp_of_raw(cast(bytes, raw)))

        return on_message

    def _stop_on_bad_topic_type(self) -> None:
        """A skill topic of another type (``watch_topic_types`` said which): stop with status 2."""
        if not self.finished:
            self.exit_status = 2
            self.finished = True

    def _cmd_vel(self, command: Command, stamp: int) -> TwistStamped | Twist:
        """The /cmd_vel of a command: the paper's speeds, or the skill's declared Twists."""
        message = cmd_vel_message(command, stamp, stamped=self.stamped)
        if isinstance(self.layout, SkillJoy):
            twist = message.twist if isinstance(message, TwistStamped) else message
            fields = self.layout.twist(command)
            twist.linear.x, twist.linear.y = fields["linear.x"], fields["linear.y"]
            twist.angular.z = fields["angular.z"]
        return message

    def _decode(self, message: TwistStamped) -> Command:
        """The command a /cmd_vel (the executor's, on /nav_vel) means."""
        twist = message.twist
        if self.skill is None:
            return command_from_twist(twist.linear.x, twist.angular.z, resources=self.layout.resources)
        fields = {"linear.x": twist.linear.x, "linear.y": twist.linear.y, "angular.z": twist.angular.z}
        return Command.from_actions(actions_of_twist(self.skill, fields))

    # -- recording ------------------------------------------------------------------------------

    def _record(self, topic: str, raw: bytes) -> None:
        assert self.recorder is not None
        self.recorder.message(topic, raw)

    def _record_raw(self, topic: str, raw: object) -> None:
        self._record(topic, cast(bytes, raw))

    def _on_episode(self, message: DiagnosticStatus) -> None:
        """/sim/episode when not recording: only where the episodes lie."""
        values = key_values(message)
        episode = episode_number(message)
        if episode is None:
            return
        try:
            situation = situation_from_values(values)
        except TopicsError:
            return
        first = episode_first_stamp(values)
        if values.get("event") == EPISODE_START and first is not None:
            self.timeline.started(episode, first, situation.step_limit)
        elif values.get("event") == EPISODE_END and values.get("steps", "").isdigit():
            self.timeline.ended(episode, int(values["steps"]))
        self._answer_pending()

    def _on_episode_raw(self, raw: bytes) -> None:
        assert self.recorder is not None
        message = deserialize_message(raw, DiagnosticStatus)
        values = key_values(message)
        episode = episode_number(message)
        if episode is None:
            self.get_logger().warn(
                f"{EPISODE_TOPIC} without an episode number ignored", throttle_duration_sec=5.0
            )
            return
        try:
            situation = situation_from_values(values)
        except TopicsError as error:
            self.get_logger().warn(f"{EPISODE_TOPIC}: {error}", throttle_duration_sec=5.0)
            return
        event = values.get("event")
        if event == EPISODE_START:
            first = episode_first_stamp(values)
            if first is not None:
                self.timeline.started(episode, first, situation.step_limit)
            self.recorder.episode_started(episode, situation, raw, first)
            if self.session is not None:
                self._carry_out(self.session.situation_ready(episode, situation.name))
        elif event == EPISODE_END:
            steps, outcome = values.get("steps", ""), values.get("outcome", "")
            if steps.isdigit() and outcome:
                self.timeline.ended(episode, int(steps))
                taken_over = self._mark_correction(episode, int(steps)) if self.corrections else True
                self.recorder.episode_ended(episode, raw, int(steps), outcome)
                if self.session is not None:
                    self._carry_out(self.session.episode_ended(episode, outcome, taken_over=taken_over))
        self._answer_pending()

    def _on_ball_raw(self, raw: bytes) -> None:
        self._record(BALL_TOPIC, raw)
        self._percept_part(BALL_TOPIC, _stamp_of_raw(raw))

    def _on_obstacles_raw(self, raw: bytes) -> None:
        self._record(OBSTACLES_TOPIC, raw)
        self._percept_part(OBSTACLES_TOPIC, _stamp_of_raw(raw))

    # -- answering ------------------------------------------------------------------------------

    def _on_ball(self, message: PointStamped) -> None:
        self._percept_part(BALL_TOPIC, header_stamp_ns(message))

    def _on_obstacles(self, message: PoseArray) -> None:
        self._percept_part(OBSTACLES_TOPIC, header_stamp_ns(message))

    def _percept_part(self, topic: str, stamp: int | None) -> None:
        if stamp is None:
            return
        if stamp in self._answered:
            if topic == self._repeat_topic:
                self.cmd_publisher.publish(self._answered[stamp])  # the same step sent again
            return
        if stamp in self._pending:
            return  # sent again while it still waits for its /joy
        if self._skill_steps is not None:
            complete = self._skill_steps.add(topic, stamp, None) is not None
        else:
            complete = self._pairing.add(topic, stamp, None) is not None
        if complete:
            # an unanswered step of an episode that is over (its end state) must not block this one
            episode = self.timeline.episode_of(stamp)
            self._pending = [s for s in self._pending if self.timeline.episode_of(s) == episode]
            self._pending.append(stamp)
            self._answer_pending()

    def _on_joy(self, message: Joy) -> None:
        problem = self.layout.shortfall(message.axes, message.buttons)
        if problem is not None:
            self.get_logger().warn(f"ignoring /joy: {problem}", throttle_duration_sec=10.0)
            return
        # Sources are told apart by header.frame_id (joy_node "joy", the teleop window "teleop",
        # the scripted teacher "teacher"): this rclpy build cannot hand callbacks the publisher's id.
        source = message.header.frame_id
        if not self.sources.accept(source, message.buttons, self.get_clock().now().nanoseconds):
            if not self._warned_sources:
                self._warned_sources = True
                self.get_logger().warn(
                    f"{self.sources.sources} /joy publishers at once: the one holding the deadman drives"
                )
            return
        self._joy = message
        self._joy_stamp = stamp_ns(message.header.stamp)
        self._joy_received = time.monotonic()
        if self.session is not None:
            for button in self.edges.presses(source, message.buttons):
                self._carry_out(self.session.press(button))
        enabled = self.layout.enabled(message.buttons)
        released = self.deadman.update(enabled, self.layout.command(message.axes, message.buttons))
        if self.stepping == REALTIME and not enabled and released is not None and self._may_drive():
            # teleop_twist_joy's one zero command on release; off the step grid, so it answers no step.
            self.cmd_publisher.publish(self._cmd_vel(IDLE, self._last_answered + 1))
        self._answer_pending()

    def _may_drive(self) -> bool:
        return self.session is None or self.session.may_drive

    def _answer_pending(self) -> None:
        while self._pending:
            stamp = self._pending[0]
            if self.corrections:
                if self.session is not None and (
                    not self.session.may_drive or self.timeline.episode_of(stamp) is None
                ):
                    return  # the person has not started this run: the sim holds the situation
                command = self._arbitrate(stamp)
                if command is None:
                    return  # the executor's answer to this step has not come yet
                if self.session is not None and self.timeline.is_first_step(stamp) and command.is_idle:
                    return  # nothing moves yet: an idle answer would hold the sim's first step for good
                self._pending.pop(0)
                self._publish_answer(command, stamp)
                continue
            if self.stepping == LOCKSTEP and (self._joy is None or self._joy_stamp < stamp):
                return
            if self.session is not None and (
                not self.session.may_drive
                or self.timeline.episode_of(stamp) is None  # its start has not come yet
                or (self.timeline.is_first_step(stamp) and self._command().is_idle)
            ):
                return  # not started, or started but not moved yet: the sim holds the first step
            self._pending.pop(0)
            self._publish_answer(self._command(), stamp)

    def _publish_answer(self, command: Command, stamp: int) -> None:
        message = self._cmd_vel(command, stamp)
        self.cmd_publisher.publish(message)
        self._answered[stamp] = message
        self._last_answered = stamp
        if len(self._answered) > 20:
            for old in sorted(self._answered)[:-10]:
                del self._answered[old]

    # -- corrections ----------------------------------------------------------------------------

    def _on_nav(self, message: TwistStamped) -> None:
        stamp = header_stamp_ns(message)
        self._nav[stamp] = self._decode(message)
        for old in sorted(self._nav)[:-20]:
            del self._nav[old]
        self._answer_pending()

    def _arbitrate(self, stamp: int) -> Command | None:
        """twist_mux on the step's sim time: the held deadman, its zero on release, else the executor."""
        holding = self._joy is not None and self.layout.enabled(self._joy.buttons)
        if holding:
            self.mux.offer(JOYSTICK, self._command(), stamp)
            self._corrected.add(stamp)
        elif self._was_holding:
            self.mux.offer(JOYSTICK, IDLE, stamp)  # teleop_twist_joy's one zero command on release
        self._was_holding = holding
        if stamp in self._nav:
            self.mux.offer(NAVIGATION, self._nav[stamp], stamp)
        elif not self.mux.active(JOYSTICK, stamp):
            return None
        chosen = self.mux.select(stamp)
        return IDLE if chosen is None else chosen[1]

    def _mark_correction(self, episode: int, length: int) -> bool:
        """At an episode's end: a correction bag if the person took over (True), else no bag."""
        assert self.recorder is not None
        span = self.timeline.span(episode)
        mine = {stamp for stamp in self._corrected if span is not None and span.holds(stamp)}
        self._corrected = {stamp for stamp in self._corrected - mine if span is None or stamp > span.last}
        first = span.first if span is not None else 0
        # an answer to the end state (the sim sends it in real time) is no step of the episode
        steps = {step for step in ((stamp - first) // STEP_PERIOD_NS for stamp in mine) if step < length}
        if steps:
            self.recorder.mark(episode, KIND_KEY, CORRECTION)
            self.recorder.mark(episode, CORRECTED_STEPS_KEY, format_steps(steps))
            self.get_logger().info(f"correction: the person drove {len(steps)} steps of episode {episode}")
            return True
        self.recorder.drop(episode, "nobody took over: not a correction")
        return False

    def _command(self) -> Command:
        if self._joy is None:
            return IDLE
        return self.layout.command(self._joy.axes, self._joy.buttons)

    # -- a robot without a simulator (episodes:=session) -----------------------------------------

    def _start_robot(self, skill: Skill, values: dict[str, Any], qos: Any) -> None:
        """Subscribe to the skill's sources (and /odom) raw, step on a timer, hold take 1."""
        rate = float(values["rate"]) or (skill.step.rate_hz if skill.step.match == LATEST else PAPER_RATE_HZ)
        assert rate is not None
        timeout = float(values["source_timeout"])
        sources = list(skill.topics)
        recorded = [] if ODOM_TOPIC in skill.topics else [ODOM_TOPIC]
        percepts = RawPercepts(skill)
        self.robot_steps = RobotSteps(
            sources,
            round(1e9 / rate),
            {topic: min(skill.step.max_age(topic), timeout) for topic in sources},
            percepts,
            skill.percept_names,
            recorded=recorded,
            percept_topics={p.name: p.topic for p in skill.percepts},
        )
        self.robot_takes = RobotTakes()
        self._robot_episode = 1
        self._robot_warnings = SourceWarnings(grace_ns=round(timeout * 1e9))
        for topic, message_type in skill.topics.items():
            self.create_subscription(
                SKILL_MESSAGE_TYPES[message_type], topic, self._skill_callback(topic), qos, raw=True
            )
        for topic in recorded:
            self.create_subscription(
                Odometry, topic, functools.partial(self._robot_raw, topic), qos, raw=True
            )
        self.create_timer(1.0 / rate, self._robot_tick)
        assert self.session is not None
        self._carry_out(self.session.situation_ready(1, robot_situation(skill.name, 1).name))

    def _robot_raw(self, topic: str, raw: object) -> None:
        self._robot_message(topic, cast(bytes, raw))

    def _robot_message(self, topic: str, raw: bytes) -> None:
        """A source (or /odom) message: kept by receive time, and recorded while a bag is open."""
        now = self.get_clock().now().nanoseconds
        self.robot_steps.history.add(topic, now, raw)
        if self.recorder is not None:
            self.recorder.message(topic, raw, now)

    def _robot_tick(self) -> None:
        if self.finished:
            return
        ticks = self.robot_steps.due(self.get_clock().now().nanoseconds)
        jumped = self.robot_steps.jumped_ns
        if jumped and self.session is not None:
            self.get_logger().warn(f"the clock jumped by {jumped / 1e9:+.1f} s: stepping starts afresh")
            if self.robot_takes.begun:
                self.cmd_publisher.publish(self._cmd_vel(IDLE, ticks[0]))  # the robot stops
                self._carry_out(self.session.interrupted(f"the clock jumped by {jumped / 1e9:+.1f} s"))
        for tick in ticks:
            self._robot_step(tick)

    def _robot_step(self, tick: int) -> None:
        """One tick: the percepts from the latest messages, then what the demonstration makes of it."""
        assert (
            self.skill is not None and self.session is not None and isinstance(self.recorder, RobotRecorder)
        )
        try:
            percepts = self.robot_steps.at(tick)
        except SkillError as error:  # a frame other than the declared one
            print(f"teach: {error}", file=sys.stderr)
            self.exit_status, self.finished = 2, True
            return
        self._robot_say(percepts, tick)
        command = self._command() if self._may_drive() else IDLE
        kind = self.robot_takes.tick(percepts, moves=not command.is_idle)
        episode = self.robot_takes.episode
        if kind in (robot.NOTHING, robot.HELD) or episode is None:
            return
        situation = robot_situation(self.skill.name, episode)
        resources = self.layout.resources
        if kind == robot.CUT:
            assert isinstance(percepts, Missing)
            self.cmd_publisher.publish(self._cmd_vel(IDLE, tick))  # the robot stops
            self._carry_out(self.session.interrupted(f"{percepts.line()}: the robot stopped"))
            return
        if kind == robot.FINAL:
            self.cmd_publisher.publish(self._cmd_vel(IDLE, tick))  # the end state: the robot stops
            self.recorder.end(episode, tick, end_values(situation, self.robot_takes.steps, resources))
            self.robot_takes.forget()
            self._carry_out(self.session.episode_ended(episode, PERSON_OUTCOME))
            return
        if kind == robot.BEGIN_STEP:
            first = start_values(situation, tick, self.robot_steps.period_ns, resources)
            self.recorder.begin(episode, situation, tick, first, self.robot_steps.history.since_latest(tick))
        message = self._cmd_vel(command, tick)
        self.cmd_publisher.publish(message)
        self.recorder.command(serialize_message(message), tick)
        self.robot_takes.stepped(tick, kind)

    def _robot_say(self, percepts: list[float] | Missing, tick: int) -> None:
        """One warning per outage of a source (naming it), one line when it is back."""
        warnings, notes = self._robot_warnings.update(percepts, tick)
        for line in warnings:
            self.get_logger().warn(line)
        for line in notes:
            self.get_logger().info(line)

    def _robot_episode_action(self, action: Action) -> None:
        """The simulator's part of the session's actions, on a robot."""
        assert self.session is not None and self.skill is not None
        if action.kind == teaching.END_EPISODE:
            if action.episode is not None and self.robot_takes.end(action.episode):
                return  # its next tick is the end state
            self.robot_takes.forget()
            current = self.session.current
            if current is not None and current.episode == action.episode:
                # ended before the robot moved: there is no step to keep
                self._carry_out(self.session.interrupted("ended before the robot moved: nothing recorded"))
            elif action.episode is not None:
                self._carry_out(self.session.episode_ended(action.episode, PERSON_OUTCOME))
            return
        # the next situation, or the same again: on a robot, wherever the person puts it
        self._robot_episode += 1
        name = robot_situation(self.skill.name, self._robot_episode).name
        self._carry_out(self.session.situation_ready(self._robot_episode, name))

    # -- the teaching session -------------------------------------------------------------------

    def _watch_joy(self) -> None:
        """No /joy for joy_timeout: the deadman counts as released; an open demonstration is cut."""
        if self._joy_received is None or time.monotonic() - self._joy_received <= self.joy_timeout:
            return
        self._joy_received = None
        self._joy = None  # every answer from now on is the zero command
        self.deadman.update(False, IDLE)
        self.get_logger().warn(f"no /joy for {self.joy_timeout:g} s (gamepad unplugged?): the robot stops")
        if self.session is not None:
            self._carry_out(self.session.joy_lost(f"no /joy for {self.joy_timeout:g} s"))

    def _carry_out(self, actions: list[Action]) -> None:
        assert self.session is not None and self.recorder is not None
        for action in actions:
            if action.kind == teaching.BEGIN:
                self.get_logger().info(f"recording demonstration {self.session.status().number}")
                if self.robot and action.episode is not None:
                    self.robot_takes.begin(action.episode)
                self._answer_pending()
            elif self.robot and action.kind in ROBOT_EPISODE_ACTIONS:
                self._robot_episode_action(action)
            elif action.kind in self.sim_services:
                client = self.sim_services[action.kind]
                if not client.service_is_ready():
                    self.get_logger().warn(f"{client.srv_name} is not available: is the sim running?")
                client.call_async(Trigger.Request())
            elif action.kind == teaching.DISCARD_BAG and action.episode is not None:
                self.recorder.set_apart(action.episode, teaching.DISCARDED_FOLDER, action.reason)
            elif action.kind == teaching.INTERRUPT_BAG and action.episode is not None:
                if self.robot and self.robot_takes.episode == action.episode:
                    self.robot_takes.forget()  # cut: no end state to step to
                self.recorder.set_apart(action.episode, teaching.INTERRUPTED_FOLDER, action.reason)
            elif action.kind == teaching.DROP and action.episode is not None:
                self.recorder.drop(action.episode)
        self._publish_status()

    def _publish_status(self) -> None:
        if self.session is None:
            return
        status = self.session.status()
        message = DiagnosticStatus(name="teach session", message=status.lines()[0], hardware_id="teach")
        message.values = [KeyValue(key=key, value=value) for key, value in status.values().items()]
        self.status_publisher.publish(message)

    def close(self) -> None:
        """Close the open bag (a valid bag; unfinished ones are skipped by the learner)."""
        if self.session is not None:
            self._carry_out(self.session.shutdown())
        if self.corrections and self.recorder is not None and self.recorder.open_episode is not None:
            # an episode cut short is no correction to learn from: kept apart, as a session's
            self.recorder.set_apart(
                self.recorder.open_episode, teaching.INTERRUPTED_FOLDER, "stopped during the episode"
            )
        if self.recorder is not None:
            self.recorder.close()
            if self.recorder.failed is not None:
                self.exit_status = 1


def _paper_layout(values: dict[str, Any]) -> JoyLayout:
    try:
        return JoyLayout(
            enable_button=int(values["enable_button"]),
            require_enable_button=bool(values["require_enable_button"]),
            axis_linear_x=int(values["axis_linear.x"]),
            axis_angular_yaw=int(values["axis_angular.yaw"]),
            axis_threshold=float(values["axis_threshold"]),
            resources=int(values["resources"]),
        )
    except ValueError as error:
        raise ParameterError(f"parameters: {error}") from None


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


def _stamp_of_raw(raw: bytes) -> int | None:
    from ebn_core.io.wire import cdr_header_stamp

    try:
        return cdr_header_stamp(raw)
    except ValueError:
        return None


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


__all__ = ["TeachNode", "main"]
