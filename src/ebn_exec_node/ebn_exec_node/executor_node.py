"""The executor node: a learned Extended Behavior Network driving the robot.

The network's skill (:func:`ebn_core.skills.paper.network_skill`: the one its file records, or for
a file without one the paper's shipped skill, ``go_to_ball.yaml``: /ball + /obstacles in
base_link) says what to subscribe to and how the messages of one step form the percepts
(:class:`ebn_core.skills.steps.PerceptReader`) -> :class:`ebn_core.ebn.policy.NetworkPolicy` (truth
values, one engine tick) -> /cmd_vel, the Twist the skill declares for the actions that ran, stamped
with the percepts' stamp, and /ebn/status with every module's activation a, executability e and
execution value h and what ran. The paper's world has no percept path of its own.

Under the skill's exact matching (the simulator's lockstep) each percept set is answered exactly
once, as soon as all of its messages are in, which keeps the latency low in real time; a percept
set sent again (same stamp) gets the same answer again without another tick. Under latest matching
a timer at the skill's rate answers each source's latest fresh message. The network's activations
(and the skill's temporal filters) start afresh on an explicit episode start (a /sim/episode start
message; when it names its first stamp, from that stamp on), when time goes backwards (bags played
one after another, a restarted source) and after a gap of more than ``timeout`` seconds between
percept stamps (a source that paused or began a new run): nothing here knows how any source lays
out its time. Invalid percepts (missing, NaN, inf, overflowing positions, a frame other than the
declared one) are answered with a zero command and a throttled warning; a watchdog at the control
rate publishes a zero command while no percepts came for ``timeout`` seconds. Both resume on the
next good percepts.

Ready before subscribed: the node loads its network, runs a first tick on a made-up percept set
(the engine's kernels load then, not on the first real percepts), builds one message of each kind
and freezes its objects out of the garbage collector's reach before it creates its subscriptions.
"""

from __future__ import annotations

import dataclasses
import gc
import math
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from geometry_msgs.msg import Twist, TwistStamped
from rclpy.duration import Duration
from rclpy.node import Node
from rclpy.parameter import Parameter

from ebn_core.ebn.network import Network
from ebn_core.ebn.network_file import NetworkFileError, load_network
from ebn_core.ebn.policy import NetworkPolicy
from ebn_core.io.wire import (
    BASE_FRAME,
    CMD_VEL_TOPIC,
    EPISODE_START,
    EPISODE_TOPIC,
    STATUS_TOPIC,
    episode_first_stamp,
    stamp_to_sec_nanosec,
)
from ebn_core.skills.action_twists import twist_of
from ebn_core.skills.model import EXACT, Skill, SkillError
from ebn_core.skills.paper import network_skill
from ebn_core.skills.steps import PerceptReader, StampedSteps
from ebn_core.worlds.actions import IDLE, Command
from ebn_core.worlds.protocol import PAPER_PARAMETERS
from ebn_exec_node.conversions import StatusMessage
from ebn_ros.conversions import cmd_vel_message, header_stamp_ns, key_values
from ebn_ros.qos import PERCEPT_DEPTH, episode_qos, reliable
from ebn_ros.runtime import (
    ParameterError,
    ParameterSpec,
    apply_realtime_priority,
    declare_parameters,
    run_node,
)
from ebn_ros.skill_types import SKILL_MESSAGE_TYPES, watch_topic_types

PARAMETERS: tuple[ParameterSpec, ...] = (
    ParameterSpec(
        "network_files", Parameter.Type.STRING_ARRAY, "network file(s) to run; several are combined"
    ),
    ParameterSpec(
        "importance", Parameter.Type.STRING_ARRAY, "with several networks: goal=importance entries"
    ),
    ParameterSpec(
        "beta",
        PAPER_PARAMETERS["beta"],
        "inertia beta of the activation",
        minimum=0.0,
        maximum=1.0,
        exclusive_maximum=True,
    ),
    ParameterSpec("gamma", PAPER_PARAMETERS["gamma"], "activation weight gamma", minimum=0.0),
    ParameterSpec("delta", PAPER_PARAMETERS["delta"], "inhibition weight delta", minimum=0.0),
    ParameterSpec(
        "theta",
        PAPER_PARAMETERS["theta"],
        "initial activation threshold theta",
        minimum=0.0,
        maximum=1.0,
        exclusive_minimum=True,
    ),
    ParameterSpec(
        "theta_decay",
        PAPER_PARAMETERS["theta_decay"],
        "threshold decay Theta",
        minimum=0.0,
        maximum=1.0,
        exclusive_minimum=True,
        exclusive_maximum=True,
    ),
    ParameterSpec(
        "p", 0.5, "risk readiness p of the goal strength u = (r i)^(2p)", minimum=0.0, exclusive_minimum=True
    ),
    ParameterSpec(
        "resources",
        0,
        "1 or 2: the resources the network must use (0: whatever it has)",
        minimum=0,
        maximum=2,
    ),
    ParameterSpec(
        "rate",
        10.0,
        "control rate in Hz: the watchdog's period",
        minimum=0.0,
        exclusive_minimum=True,
    ),
    ParameterSpec(
        "timeout",
        0.3,
        "seconds without percepts before the robot is stopped and, between two percept "
        "stamps, before the activations start afresh",
        minimum=0.0,
        exclusive_minimum=True,
    ),
    ParameterSpec("status", True, "publish /ebn/status (after the tick's /cmd_vel is sent)"),
    ParameterSpec(
        "status_rate", 0.0, "most /ebn/status messages per second (0: one after every tick)", minimum=0.0
    ),
    ParameterSpec(
        "realtime_priority",
        0,
        "SCHED_FIFO priority for all threads (0: the normal scheduler)",
        minimum=0,
        maximum=99,
    ),
)

# Pi and p: each defaults to the network file's value (the paper's in a learned network)
PI_NAMES = ("beta", "gamma", "delta", "theta", "theta_decay", "p")
PARAMETERS = tuple(
    dataclasses.replace(spec, description=f"{spec.description} (default: the network file's)")
    if spec.name in PI_NAMES
    else spec
    for spec in PARAMETERS
)
NETWORK_HINT = "--ros-args -p network_files:=[net.yaml]"
CLOSE_ACK_S = 0.3
ZERO_TWIST = (0.0, 0.0, 0.0)  # linear.x, linear.y, angular.z of a zero command


def _skill(network: Network, files: Sequence[str]) -> Skill:
    """The skill whose percepts the network reads (its file's, else the paper's), checked for this node."""
    try:
        skill = network_skill(network, f"parameter network_files: {', '.join(files)}")
    except SkillError as error:
        raise ParameterError(str(error)) from None
    for percept in skill.percepts:
        if percept.message_type not in SKILL_MESSAGE_TYPES:
            raise ParameterError(
                f"{skill.source}: percepts.{percept.name}: the executor cannot subscribe "
                f"to {percept.message_type}"
            )
    return skill


def _load_networks(files: Sequence[str], importance: Sequence[str]) -> Network:
    if not files:
        raise ParameterError(f"parameter network_files: no network file given ({NETWORK_HINT})")
    networks = []
    for name in files:
        path = Path(name)
        if not path.is_file():
            raise ParameterError(f"parameter network_files: {path}: no such file")
        try:
            networks.append(load_network(path))
        except NetworkFileError as error:
            raise ParameterError(f"parameter network_files: {error}") from None
        except (OSError, ValueError) as error:
            raise ParameterError(f"parameter network_files: {path}: {error}") from None
    if len(networks) == 1:
        return networks[0]
    weights: dict[str, float] = {}
    for entry in importance:
        goal, _, text = entry.partition("=")
        try:
            weights[goal.strip()] = float(text)
        except ValueError:
            raise ParameterError(f"parameter importance: {entry!r} is not goal=number") from None
    from ebn_core.ebn.combine import combine_networks

    combined = networks[0]
    for network in networks[1:]:
        try:
            combined = combine_networks(combined, network, importance=weights)
        except ValueError as error:
            raise ParameterError(f"parameter network_files: cannot combine: {error}") from None
    return combined


def _policy(network: Network, values: dict[str, Any]) -> NetworkPolicy:
    """The network with Pi and p from the parameters, checked against the resources asked for."""
    parameters = dataclasses.replace(
        network.parameters,
        beta=float(values["beta"]),
        gamma=float(values["gamma"]),
        delta=float(values["delta"]),
        theta=float(values["theta"]),
        theta_decay=float(values["theta_decay"]),
        p=float(values["p"]),
    )
    resources = int(values["resources"])
    if resources and network.resources and len(network.resources) != resources:
        raise ParameterError(
            f"parameter resources: {resources}, but the network uses {len(network.resources)} "
            f"({', '.join(r.name for r in network.resources)})"
        )
    try:
        return NetworkPolicy(network, parameters)
    except ValueError as error:
        raise ParameterError(f"parameters: the network cannot run: {error}") from None


class EpisodeResets:
    """When the network's activations must start afresh, from the percept stamps and /sim/episode.

    ``due(stamp)`` is asked once per new percept set, in order of answering; it is true on the first
    set of an announced episode, when time went backwards, and after a stamp gap of more than
    ``gap_ns``. An announced start that names its first stamp takes effect from that stamp on (the
    announcement may overtake the previous episode's last step); one without a stamp (a bag written
    by ``ebn record``) takes effect on the next new set; one for a stamp already answered (it came
    late, the gap rule already reset) is ignored.
    """

    def __init__(self, gap_ns: int) -> None:
        self.gap_ns = gap_ns
        self._last: int | None = None
        self._announced: int | None = None  # the first stamp of an announced episode
        self._announced_next = False  # an announced episode without a first stamp

    def announced(self, first_stamp: int | None) -> None:
        """A /sim/episode start arrived (``first_stamp``: the stamp of its step 0, if it says)."""
        if first_stamp is None:
            self._announced_next = True
        elif self._last is None or first_stamp > self._last:
            self._announced = first_stamp

    def due(self, stamp: int) -> bool:
        """Whether the set stamped ``stamp`` starts afresh (and remember it as the last answered)."""
        last, self._last = self._last, stamp
        reset = self._announced_next or (self._announced is not None and stamp >= self._announced)
        if reset:
            self._announced_next = False
            self._announced = None
        if last is None:
            return reset
        return reset or stamp < last or stamp - last > self.gap_ns


class ExecutorNode(Node):
    """Runs a network on the percepts of each step and publishes the command."""

    def __init__(self) -> None:
        super().__init__("executor")
        first = [spec for spec in PARAMETERS if spec.name not in PI_NAMES]
        values = declare_parameters(self, first, later=PI_NAMES)
        self.finished = False
        self.exit_status = 0
        network = _load_networks(values["network_files"] or [], values["importance"] or [])
        # Pi defaults to the network file's own (ebn combine --tuning exp3 writes beta 0.8): the
        # parameters declared now, with those values, so ros2 param get shows what runs
        own = [
            dataclasses.replace(spec, default=float(getattr(network.parameters, spec.name)))
            for spec in PARAMETERS
            if spec.name in PI_NAMES
        ]
        values.update(declare_parameters(self, own, later=[spec.name for spec in first]))
        self.policy = _policy(network, values)
        self.rate = float(values["rate"])
        self.timeout = float(values["timeout"])
        self.publish_status = bool(values["status"])
        status_rate = float(values["status_rate"])
        self.status_period = 1.0 / status_rate if status_rate > 0.0 else 0.0
        self._status_due = 0.0  # time.monotonic() from which the next /ebn/status may go out
        apply_realtime_priority(self, int(values["realtime_priority"]))
        self.module_names = [module.name for module in network.modules]
        self.module_actions = [module.action for module in network.modules]
        self._status_message = StatusMessage(self.module_names, self.module_actions)
        # One /cmd_vel message, filled in per answer: publish() serialises it at once, and the
        # one kept for a set sent again is then simply the last answer.
        self._command_message = TwistStamped()
        self._command_message.header.frame_id = BASE_FRAME

        self.skill = _skill(network, values["network_files"] or [])
        # the skill's filters run over the steps answered, in order
        self.reader = PerceptReader(self.skill, live=True)
        self._twists: dict[tuple[str, ...], tuple[float, float, float]] = {}
        self._steps = StampedSteps(self.skill.topics)
        self._latest: dict[str, tuple[float, Any]] = {}
        self._resets = EpisodeResets(round(self.timeout * 1e9))
        self._last_stamp: int | None = None
        self._last_answer: TwistStamped | Twist | None = None
        self._last_percepts_at: float | None = None
        self._stopped = False
        self.ticks = 0

        qos = reliable(PERCEPT_DEPTH)  # percepts in, commands out (a stall delays them, loses none)
        self.cmd_publisher = self.create_publisher(TwistStamped, CMD_VEL_TOPIC, qos)
        self.status_publisher = self.create_publisher(DiagnosticArray, STATUS_TOPIC, qos)
        self._warm_up()
        # Subscribed last, once ready: a source that sees these subscriptions may send at once, and
        # the very first percept set is answered within a control period. /sim/episode first: when
        # its message and a step's are ready together, the episode goes first.
        self.create_subscription(DiagnosticStatus, EPISODE_TOPIC, self._on_episode, episode_qos())
        self._subscribe(self.skill, qos)
        self.create_timer(1.0 / self.rate, self._on_watchdog)
        self.get_logger().info(
            f"running {len(self.module_names)} modules from {', '.join(values['network_files'])} "
            f"(skill {self.skill.name}: {', '.join(self.skill.topics)})"
        )

    def _subscribe(self, skill: Skill, qos: Any) -> None:
        """Subscribe to what the skill declares; its step rule says when a step is complete."""
        for topic, message_type in skill.topics.items():
            callback = self._percept_callback(topic, skill.step.match == EXACT)
            self.create_subscription(SKILL_MESSAGE_TYPES[message_type], topic, callback, qos)
        if skill.step.match != EXACT and skill.step.rate_hz is not None:
            self.create_timer(1.0 / skill.step.rate_hz, self._on_control_tick)
        watch_topic_types(self, skill, "executor", self._stop_on_bad_topic_type)

    def _stop_on_bad_topic_type(self) -> None:
        """A skill topic of another type (``watch_topic_types`` said which): stop with status 2."""
        if not self.finished:
            self.exit_status = 2
            self.finished = True

    def _percept_callback(self, topic: str, exact: bool) -> Any:
        steps, answer = self._steps, self._answer_step

        def on_message(message: Any) -> None:
            if exact:
                stamp = header_stamp_ns(message)
                step = steps.add(topic, stamp, message)
                if step is not None:
                    answer(stamp, step)
            else:
                self._latest[topic] = (time.monotonic(), message)

        return on_message

    def _on_control_tick(self) -> None:
        """match: latest: every source's latest message not older than its maximum age."""
        now = time.monotonic()
        step = self.skill.step
        fresh = {t: m for t, (at, m) in self._latest.items() if now - at <= step.max_age(t)}
        if fresh:
            self._answer_step(self.get_clock().now().nanoseconds, fresh)

    def _answer_step(self, stamp: int, messages: dict[str, Any]) -> None:
        """One step's messages: the skill's extractors -> the network -> the declared actions' Twist."""
        self._last_percepts_at = time.monotonic()
        if stamp == self._last_stamp and self._last_answer is not None:
            self.cmd_publisher.publish(self._last_answer)  # the same step sent again
            return
        if self._resets.due(stamp):
            self.policy.reset()
            self.reader.reset()
        self._last_stamp = stamp
        # a plain list, checked in Python: a handful of numbers costs less than numpy's calls
        percepts, reason = self._percepts(messages)
        if reason:
            self.get_logger().warn(
                f"invalid percepts ({reason}): holding a zero command", throttle_duration_sec=2.0
            )
            self._answer(stamp, IDLE, note=f"invalid percepts: {reason}")
            return
        if self._stopped:
            self.get_logger().info("percepts are back: running the network again")
            self._stopped = False
        command = self.policy(percepts)
        actions = self.policy.actions()
        self.reader.commanded(actions)  # the motion the filters' points move by before the next step
        twist = self._twists.get(actions)
        if twist is None:  # the Twist of each set of actions, summed once
            fields = twist_of(self.skill, actions)
            twist = self._twists[actions] = (fields["linear.x"], fields["linear.y"], fields["angular.z"])
        self._answer(stamp, command, twist=twist)

    def _percepts(self, messages: dict[str, Any]) -> tuple[list[float], str]:
        """The step's percept vector, and why it cannot be acted on ("" when it can)."""
        try:
            percepts = self.reader.row(messages)
        except SkillError as error:  # a frame other than the declared one
            return [], str(error)
        missing = self.reader.missing_in(percepts)
        if missing:  # no message and no absent value, or a NaN read (a NaN position)
            return percepts, f"missing percepts {', '.join(missing)}"
        if not all(map(math.isfinite, percepts)):
            names = zip(self.reader.names, percepts, strict=True)
            return percepts, f"{', '.join(name for name, value in names if math.isinf(value))} not finite"
        return percepts, ""

    def _warm_up(self) -> None:
        """Everything a first answer would pay, paid now: the engine's compiled kernels load on the
        first tick (about 0.4 s), the messages' conversions run once; then the garbage collector's
        full pass, and what exists so far is frozen out of its reach."""
        command = self.policy([1.0] * len(self.policy.truth_function.percept_names))
        self._command(0, ZERO_TWIST)
        self._status(0, command, "")
        self.policy.reset()
        gc.collect()
        gc.freeze()

    def _on_episode(self, message: DiagnosticStatus) -> None:
        values = key_values(message)
        if values.get("event") == EPISODE_START:
            self._resets.announced(episode_first_stamp(values))

    def _answer(
        self, stamp: int, command: Command, note: str = "", twist: tuple[float, float, float] = ZERO_TWIST
    ) -> None:
        message = self._command(stamp, twist)
        self.cmd_publisher.publish(message)
        self._last_answer = message
        self.ticks += 1
        if self.publish_status:
            # after the command is on its way; at most one per status period
            now = time.monotonic()
            if now >= self._status_due:
                self._status_due = now + self.status_period
                self.status_publisher.publish(self._status(stamp, command, note))

    def _command(self, stamp: int, twist: tuple[float, float, float]) -> TwistStamped:
        """The /cmd_vel of the skill's ``twist`` (linear.x, linear.y, angular.z) stamped ``stamp``, in
        the node's one command message (what :func:`ebn_ros.conversions.cmd_vel_message` builds)."""
        message = self._command_message
        message.header.stamp.sec, message.header.stamp.nanosec = stamp_to_sec_nanosec(stamp)
        message.twist.linear.x, message.twist.linear.y, message.twist.angular.z = twist
        return message

    def _status(self, stamp: int, command: Command, note: str) -> DiagnosticArray:
        tick = self.policy.last_tick
        if tick is None or note:
            zeros = [0.0] * len(self.module_names)
            activation, executability, execution_value = zeros, zeros, zeros
            ran: tuple[str, ...] = ()
            thresholds: dict[str, float] = {}
        else:
            activation = tick.activation.tolist()
            executability = tick.executability.tolist()
            execution_value = tick.execution_value.tolist()
            ran = tuple(self.module_names[k] for k in tick.ran)
            thresholds = dict(tick.thresholds)
        return self._status_message.update(
            stamp, activation, executability, execution_value, ran, command, thresholds, note
        )

    def _on_watchdog(self) -> None:
        if self._last_percepts_at is None:
            return
        silent = time.monotonic() - self._last_percepts_at
        if silent <= self.timeout:
            return
        if not self._stopped:
            self.get_logger().warn(
                f"no percepts for {silent:.2f} s: stopping the robot", throttle_duration_sec=2.0
            )
            self._stopped = True
        # Zero commands until percepts return. The stamp is off the sim's 0.1 s grid, so a lockstep
        # sim never takes it for the answer of a step; a realtime sim applies the latest command.
        stamp = (self._last_stamp if self._last_stamp is not None else 0) + 1
        self.cmd_publisher.publish(cmd_vel_message(IDLE, stamp))

    def close(self) -> None:
        """Stop the robot on the way out (the runtime calls this while the context is still valid)."""
        stamp = self._last_stamp if self._last_stamp is not None else 0
        self.cmd_publisher.publish(cmd_vel_message(IDLE, stamp))
        # a writer that goes away at once can take its last message with it: let the zero arrive
        self.cmd_publisher.wait_for_all_acked(Duration(seconds=CLOSE_ACK_S))


def main(args: Sequence[str] | None = None) -> int:
    """Entry point of ``ros2 run ebn_exec_node executor``."""
    return run_node(
        ExecutorNode,
        program="executor",
        package="ebn_exec_node",
        description=(
            "Runs a learned Extended Behavior Network: its skill's percepts (the paper's: /ball + "
            "/obstacles) -> /cmd_vel, /ebn/status."
        ),
        specs=PARAMETERS,
        args=args,
    )


if __name__ == "__main__":
    sys.exit(main())
