"""The executor node: a learned Extended Behavior Network driving the robot.

/ball + /obstacles (base_link positions, one stamp per step) -> the four percepts
(:func:`ebn_core.worlds.percepts.percepts_from_positions`) ->
:class:`ebn_core.ebn.policy.NetworkPolicy` (truth values, one engine tick) -> /cmd_vel stamped
with the percepts' stamp, and /ebn/status with every module's activation a, executability e and
execution value h and what ran.

Each percept set is answered exactly once, as soon as both of its messages are in, which is what
the simulator's lockstep needs and keeps the latency low in real time. A percept set sent again
(same stamp) gets the same answer again without another tick. A new episode (its stamp lies in a
later episode of the sim's time line, or time went backwards as when bags are played one after
another) resets the network's activations first. Invalid percepts (NaN, inf, absurd values) are
answered with a zero command and a throttled warning; a watchdog at the control rate publishes a
zero command while no percepts came for ``timeout`` seconds. Both resume on the next good percepts.
"""

from __future__ import annotations

import dataclasses
import math
import sys
import time
from collections.abc import Sequence
from pathlib import Path

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PointStamped, PoseArray, TwistStamped
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy

from ebn_core.ebn.network import Network
from ebn_core.ebn.network_file import NetworkFileError, load_network
from ebn_core.ebn.policy import NetworkPolicy
from ebn_core.io.wire import BALL_TOPIC, CMD_VEL_TOPIC, OBSTACLES_TOPIC, STATUS_TOPIC, episode_of_stamp
from ebn_core.worlds.actions import IDLE, Command
from ebn_core.worlds.percepts import percepts_from_positions, validate_positions
from ebn_core.worlds.protocol import PAPER_PARAMETERS
from ebn_exec_node.conversions import (
    ball_position,
    cmd_vel_message,
    obstacle_positions,
    stamp_ns,
    status_message,
)
from ebn_exec_node.runtime import (
    ParameterError,
    ParameterSpec,
    declare_parameters,
    realtime_scheduling,
    run_node,
)

PARAMETERS = (
    ParameterSpec(
        "network_files", Parameter.Type.STRING_ARRAY, "network file(s) to run; several are combined"
    ),
    ParameterSpec(
        "importance", Parameter.Type.STRING_ARRAY, "with several networks: goal=importance entries"
    ),
    ParameterSpec("beta", PAPER_PARAMETERS["beta"], "inertia beta of the activation, in [0, 1)"),
    ParameterSpec("gamma", PAPER_PARAMETERS["gamma"], "activation weight gamma, >= 0"),
    ParameterSpec("delta", PAPER_PARAMETERS["delta"], "inhibition weight delta, >= 0"),
    ParameterSpec("theta", PAPER_PARAMETERS["theta"], "initial activation threshold theta, in (0, 1]"),
    ParameterSpec("theta_decay", PAPER_PARAMETERS["theta_decay"], "threshold decay Theta, in (0, 1)"),
    ParameterSpec("p", 0.5, "risk readiness p of the goal strength u = (r i)^(2p), > 0"),
    ParameterSpec("resources", 0, "1 or 2: the resources the network must use (0: whatever it has)"),
    ParameterSpec("rate", 10.0, "control rate in Hz: the watchdog's and /ebn/status's period"),
    ParameterSpec("timeout", 0.3, "seconds without percepts before the robot is stopped"),
    ParameterSpec("status", True, "publish /ebn/status after every tick"),
    ParameterSpec(
        "realtime_priority", 0, "SCHED_FIFO priority 1-99 for all threads (0: the normal scheduler)"
    ),
)


def _check(name: str, value: float, ok: bool, expected: str) -> float:
    if not (math.isfinite(value) and ok):
        raise ParameterError(f"parameter {name}: must be {expected}, not {value}")
    return value


def _load_networks(files: Sequence[str], importance: Sequence[str]) -> Network:
    if not files:
        raise ParameterError("parameter network_files: no network file given (-p network_files:=[net.yaml])")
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
    try:
        from ebn_core.ebn.combine import combine_networks
    except ImportError:
        raise ParameterError(
            "parameter network_files: combining networks needs ebn_core.ebn.combine"
        ) from None
    combined = networks[0]
    for network in networks[1:]:
        try:
            combined = combine_networks(combined, network, importance=weights)
        except ValueError as error:
            raise ParameterError(f"parameter network_files: cannot combine: {error}") from None
    return combined


class ExecutorNode(Node):
    """Runs a network on the percepts of each step and publishes the command."""

    def __init__(self) -> None:
        super().__init__("executor")
        values = declare_parameters(self, PARAMETERS)
        self.finished = False
        self.exit_status = 0
        network = _load_networks(values["network_files"] or [], values["importance"] or [])
        parameters = dataclasses.replace(
            network.parameters,
            beta=_check("beta", float(values["beta"]), 0.0 <= values["beta"] < 1.0, "in [0, 1)"),
            gamma=_check("gamma", float(values["gamma"]), values["gamma"] >= 0.0, ">= 0"),
            delta=_check("delta", float(values["delta"]), values["delta"] >= 0.0, ">= 0"),
            theta=_check("theta", float(values["theta"]), 0.0 < values["theta"] <= 1.0, "in (0, 1]"),
            theta_decay=_check(
                "theta_decay", float(values["theta_decay"]), 0.0 < values["theta_decay"] < 1.0, "in (0, 1)"
            ),
            p=_check("p", float(values["p"]), values["p"] > 0.0, "> 0"),
        )
        resources = int(values["resources"])
        if resources not in (0, 1, 2):
            raise ParameterError(f"parameter resources: must be 1 or 2 (0: the network's), not {resources}")
        if resources and network.resources and len(network.resources) != resources:
            raise ParameterError(
                f"parameter resources: {resources}, but the network uses {len(network.resources)} "
                f"({', '.join(r.name for r in network.resources)})"
            )
        self.rate = _check("rate", float(values["rate"]), values["rate"] > 0.0, "> 0 Hz")
        self.timeout = _check("timeout", float(values["timeout"]), values["timeout"] > 0.0, "> 0 s")
        self.publish_status = bool(values["status"])
        priority = int(values["realtime_priority"])
        if not 0 <= priority <= 99:
            raise ParameterError(f"parameter realtime_priority: must be in 0..99, not {priority}")
        if priority:
            problem = realtime_scheduling(priority)
            if problem:
                self.get_logger().warn(f"realtime_priority {priority} not applied: {problem}")
        try:
            self.policy = NetworkPolicy(network, parameters)
        except ValueError as error:
            raise ParameterError(f"parameters: the network cannot run: {error}") from None
        self.module_names = [module.name for module in network.modules]
        self.module_actions = [module.action for module in network.modules]

        self._balls: dict[int, PointStamped] = {}
        self._obstacles: dict[int, PoseArray] = {}
        self._last_stamp: int | None = None
        self._last_answer: TwistStamped | None = None
        self._episode: int | None = None
        self._last_percepts_at: float | None = None
        self._stopped = False
        self.ticks = 0

        qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10, reliability=ReliabilityPolicy.RELIABLE)
        self.cmd_publisher = self.create_publisher(TwistStamped, CMD_VEL_TOPIC, qos)
        self.status_publisher = self.create_publisher(DiagnosticArray, STATUS_TOPIC, qos)
        self.create_subscription(PointStamped, BALL_TOPIC, self._on_ball, qos)
        self.create_subscription(PoseArray, OBSTACLES_TOPIC, self._on_obstacles, qos)
        self.create_timer(1.0 / self.rate, self._on_watchdog)
        self.get_logger().info(
            f"running {len(self.module_names)} modules from {', '.join(values['network_files'])}"
        )

    def _on_ball(self, message: PointStamped) -> None:
        stamp = stamp_ns(message.header.stamp)
        self._balls[stamp] = message
        self._try_answer(stamp)

    def _on_obstacles(self, message: PoseArray) -> None:
        stamp = stamp_ns(message.header.stamp)
        self._obstacles[stamp] = message
        self._try_answer(stamp)

    def _try_answer(self, stamp: int) -> None:
        if stamp not in self._balls or stamp not in self._obstacles:
            if len(self._balls) > 50 or len(self._obstacles) > 50:  # halves of sets that never completed
                self._forget_before(stamp)
            return
        ball = ball_position(self._balls.pop(stamp))
        obstacles = obstacle_positions(self._obstacles.pop(stamp))
        self._forget_before(stamp)
        self._last_percepts_at = time.monotonic()
        if stamp == self._last_stamp and self._last_answer is not None:
            self.cmd_publisher.publish(self._last_answer)  # the same step sent again
            return
        episode = episode_of_stamp(stamp)
        if self._last_stamp is not None and (stamp < self._last_stamp or episode != self._episode):
            self.policy.reset()
        self._episode = episode
        self._last_stamp = stamp
        reason = validate_positions(ball, obstacles)
        if reason is not None:
            self.get_logger().warn(
                f"invalid percepts ({reason}): holding a zero command", throttle_duration_sec=2.0
            )
            self._answer(stamp, IDLE, note=f"invalid percepts: {reason}")
            return
        if self._stopped:
            self.get_logger().info("percepts are back: running the network again")
            self._stopped = False
        command = self.policy(percepts_from_positions(ball, obstacles))
        self._answer(stamp, command)

    def _forget_before(self, stamp: int) -> None:
        for pending in (self._balls, self._obstacles):
            for old in [s for s in pending if s < stamp]:
                del pending[old]

    def _answer(self, stamp: int, command: Command, note: str = "") -> None:
        message = cmd_vel_message(command, stamp)
        self.cmd_publisher.publish(message)
        self._last_answer = message
        self.ticks += 1
        if not self.publish_status:
            return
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
        self.status_publisher.publish(
            status_message(
                stamp,
                self.module_names,
                self.module_actions,
                activation,
                executability,
                execution_value,
                ran,
                command,
                thresholds,
                note,
            )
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
        """Stop the robot on the way out."""
        try:
            stamp = self._last_stamp if self._last_stamp is not None else 0
            self.cmd_publisher.publish(cmd_vel_message(IDLE, stamp))
        except Exception:  # the context may already be shut down by a signal
            pass


def main(args: Sequence[str] | None = None) -> int:
    """Entry point of ``ros2 run ebn_exec_node executor``."""
    return run_node(
        ExecutorNode,
        program="executor",
        description="Runs a learned Extended Behavior Network: /ball + /obstacles -> /cmd_vel, /ebn/status.",
        specs=PARAMETERS,
        args=args,
    )


if __name__ == "__main__":
    sys.exit(main())
