"""The simulator node: ebn_core's world over ROS 2 (percepts out, /cmd_vel in).

Two ways to step (parameter ``stepping``):

- ``lockstep``: a step's messages (/clock, /odom, /ball, /obstacles, /sim/markers) all carry the
  step's sim-time stamp; the sim waits for exactly one /cmd_vel with that stamp, applies it and
  steps. Commands with any other stamp are ignored, so a run is deterministic whatever the timing.
  If no answer comes within ``resend_period`` the step's messages are published again (a node that
  joined late, or a message lost before discovery finished); answering nodes recognise the stamp.
- ``realtime``: steps at ``rate`` Hz for a person at the controls. Each tick applies the command
  that answered the current step if it has arrived, else the latest command younger than
  ``command_timeout``, else nothing.

Any registered world (parameter ``world``, :mod:`ebn_core.worlds.registry`): ``paper``, the
paper's 2D field (the default), ``striker``, the striker's MuJoCo field (experiments exp5-exp7 and
the avoidance skill's set ``striker_avoid``), or ``module:attribute`` naming a World in any
importable module (a world outside the core, e.g. one defined in tests: ``world:=my_worlds.line:WORLD``
with the module on PYTHONPATH; the environment variable ``EBN_WORLDS`` registers it as well). Every
world has the same topics and contract; a world's own point topics come on top (the striker's
/goal, the perceived goal centre in base_link, and /sim/ball_truth, the rolling ball's ground
truth in odom), and its markers draw its field.

Situations come from the world (``experiment``: one of its situation sets, ``split``,
``scenario_seed``, ``episode_index`` .. + ``episodes``). /sim/episode
announces each situation's start and end (with the outcome); the std_srvs/Trigger service
``/sim/next`` starts the next situation, or they follow each other with
``autostart``/``autoadvance``. ``results_file`` collects one JSON line per finished episode
(situation, outcome, perceived percepts, commands, poses) for ``ebn demo`` and tests; when the last
situation is done the sim logs the success rate with its Wilson interval
(:mod:`ebn_core.analysis.evaluation`; ``ebn evaluate`` writes it beside a network).

For skills of other robots (``docs/new_skill.md``): ``scan`` adds a laser scanner on /scan
(:mod:`ebn_core.worlds.scan`, the obstacles seen from base_link), and ``motion:=twist`` moves the
robot by the commanded Twist itself (linear.x, linear.y, angular.z held for the step period), so
any action a skill file declares (strafing, backing up) does what it says; the default decodes
/cmd_vel into the paper's walk and turns.

For a person teaching (``hold_first_step``, real time): a situation waits at its first step until
a command that moves the robot arrives, so its clock does not run and no idle step is recorded
before the person starts. ``/sim/end`` ends the running situation now (outcome timeout, the person
pressed end) and ``/sim/repeat`` sets up the last situation again (re-record; a situation held at
its first step is set aside for it, ended with no step and no result line, and comes next);
``/sim/start`` lets the held situation's clock run with whatever command comes, a standing one too
(a correction run: the network drives from the person's start, even if it starts idle).
"""

from __future__ import annotations

import contextlib
import json
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import IO, Any

from diagnostic_msgs.msg import DiagnosticStatus
from geometry_msgs.msg import PointStamped, PoseArray, TwistStamped
from nav_msgs.msg import Odometry
from rclpy.duration import Duration
from rclpy.node import Node
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import LaserScan
from std_srvs.srv import Trigger
from visualization_msgs.msg import MarkerArray

from ebn_core.io.wire import (
    BALL_TOPIC,
    CLOCK_TOPIC,
    CMD_VEL_TOPIC,
    EPISODE_START_NS,
    EPISODE_TOPIC,
    MARKERS_TOPIC,
    OBSTACLES_TOPIC,
    ODOM_TOPIC,
    episode_end_values,
    episode_start_ns,
    episode_start_values,
    step_stamp_ns,
)
from ebn_core.worlds.actions import IDLE, Command
from ebn_core.worlds.demonstration import TIMEOUT, Situation
from ebn_core.worlds.registry import World, WorldEpisode, WorldRegistryError, world_of
from ebn_core.worlds.registry import world as registered_world
from ebn_core.worlds.scan import ScanLayout, scan_ranges
from ebn_ros.conversions import command_from_cmd_vel, header_stamp_ns
from ebn_ros.qos import episode_qos, reliable
from ebn_ros.runtime import (
    ParameterError,
    ParameterSpec,
    apply_realtime_priority,
    declare_parameters,
    run_node,
)
from ebn_sim_node.conversions import (
    ball_message,
    clock_message,
    episode_message,
    markers_message,
    obstacles_message,
    odometry_message,
    scan_message,
    striker_markers_message,
)

Twist3 = tuple[float, float, float]  # linear.x, linear.y, angular.z

LOCKSTEP = "lockstep"
REALTIME = "realtime"
COMMANDS = "commands"
TWIST = "twist"
SCAN_TOPIC = "/scan"

PAPER = "paper"
DEFAULT_EXPERIMENT = "exp1"
# the markers of a world's ``marker_style`` (its field drawn in RViz)
MARKERS = {"paper": markers_message, "striker_field": striker_markers_message}

PARAMETERS = (
    ParameterSpec(
        "world",
        PAPER,
        "a registered world (paper: the paper's 2D world; striker: the striker's MuJoCo field, "
        "PROTOCOL_STRIKER.md) or module:attribute naming a World in an importable module",
    ),
    ParameterSpec(
        "experiment",
        DEFAULT_EXPERIMENT,
        "the world's situation set: exp1-exp4 (paper world); exp5-exp7, striker_avoid (the avoidance "
        "skill's) in the striker world; another world reads exp1 as its first set",
    ),
    ParameterSpec("split", "test", "which situations of the set", choices=("train", "test")),
    ParameterSpec(
        "scenario_seed", -1, "generator seed of the set (-1: the protocol's fixed seed)", minimum=-1
    ),
    ParameterSpec(
        "obstacles", 0, "exp3: 6, 8 or 10 obstacles; exp6: 3 or 5 (0: the default, 10 and 5)", minimum=0
    ),
    ParameterSpec("episode_index", 0, "index of the first situation to run", minimum=0),
    ParameterSpec("episodes", 0, "how many situations to run (0: to the end of the set)", minimum=0),
    ParameterSpec(
        "noise", 0.0, "perception noise ratio r (exp4 and exp7 write it into the situations)", minimum=0.0
    ),
    ParameterSpec("noise_seed", 0, "seed of the perception noise (each episode starts from it)"),
    ParameterSpec(
        "resources", 1, "1: one action a step; 2: a turn and walk in one step", minimum=1, maximum=2
    ),
    ParameterSpec(
        "stepping",
        LOCKSTEP,
        "lockstep (step when the step's command came) or realtime (at rate Hz)",
        choices=(LOCKSTEP, REALTIME),
    ),
    ParameterSpec("rate", 10.0, "realtime: steps per second", minimum=0.0, exclusive_minimum=True),
    ParameterSpec(
        "command_timeout",
        0.5,
        "realtime: seconds a command is held when no newer one came",
        minimum=0.0,
        exclusive_minimum=True,
    ),
    ParameterSpec(
        "resend_period",
        0.5,
        "lockstep: seconds without an answer before a step is sent again",
        minimum=0.0,
        exclusive_minimum=True,
    ),
    ParameterSpec("autostart", True, "start the first situation once a controller listens (else /sim/next)"),
    ParameterSpec(
        "start_delay", 0.5, "autostart: seconds to wait after the controller appeared", minimum=0.0
    ),
    ParameterSpec("autoadvance", True, "start the next situation when one ends (else wait for /sim/next)"),
    ParameterSpec("exit_when_done", False, "stop the node after the last situation"),
    ParameterSpec("markers", True, "publish /sim/markers every step"),
    ParameterSpec("scan", False, "publish /scan (sensor_msgs/LaserScan, base_link) every step"),
    ParameterSpec(
        "motion",
        COMMANDS,
        "commands: /cmd_vel decoded into walk and turns; twist: the Twist itself moves the robot "
        "(linear.x, linear.y, angular.z over the step period: any skill's actions)",
        choices=(COMMANDS, TWIST),
    ),
    ParameterSpec("results_file", "", "append one JSON line per finished episode to this file"),
    ParameterSpec(
        "hold_first_step", False, "realtime: a situation waits at its first step for a command that moves"
    ),
    ParameterSpec(
        "realtime_priority",
        0,
        "SCHED_FIFO priority for all threads (0: the normal scheduler)",
        minimum=0,
        maximum=99,
    ),
)


class SimNode(Node):
    """The protocol's world, one situation after another, over ROS topics."""

    def __init__(self) -> None:
        super().__init__("sim")
        values = declare_parameters(self, PARAMETERS)
        self._configure(values)
        self.finished = False
        self.exit_status = 0
        self.world: WorldEpisode | None = None  # the running episode of self.world_definition
        self.episode = -1  # ROS episode number of the running (or last) situation
        self._next_index = 0  # position in self.situations
        self._awaited: int | None = None  # lockstep: the stamp whose command we wait for
        self._sent_at = 0.0
        self._latest: tuple[int, Command, float, Twist3] | None = (
            None  # realtime: stamp, command, received, twist
        )
        self._episode_started = 0.0
        self._released = False  # hold_first_step: /sim/start let the running situation's clock run
        self._trajectory: dict[str, list[Any]] = {}
        self._results: IO[str] | None = None
        if self.results_path is not None:
            self.results_path.parent.mkdir(parents=True, exist_ok=True)
            self._results = self.results_path.open("a", encoding="utf-8")

        qos = reliable()
        self.clock_publisher = self.create_publisher(Clock, CLOCK_TOPIC, qos)
        self.odom_publisher = self.create_publisher(Odometry, ODOM_TOPIC, qos)
        self.ball_publisher = self.create_publisher(PointStamped, BALL_TOPIC, qos)
        self.obstacles_publisher = self.create_publisher(PoseArray, OBSTACLES_TOPIC, qos)
        self.markers_publisher = self.create_publisher(MarkerArray, MARKERS_TOPIC, qos)
        # the world's own point topics (the striker's /sim/ball_truth and /goal)
        self.extra_publishers = {
            topic: self.create_publisher(PointStamped, topic, qos)
            for topic in self.world_definition.extra_topics
        }
        self.scan_publisher = self.create_publisher(LaserScan, SCAN_TOPIC, qos) if self.publish_scan else None
        self.scan_layout = ScanLayout()
        # Latched, so a node that starts late still learns the running situation.
        self.episode_publisher = self.create_publisher(DiagnosticStatus, EPISODE_TOPIC, episode_qos(2))
        self.create_subscription(TwistStamped, CMD_VEL_TOPIC, self._on_cmd_vel, reliable(100))
        self.create_service(Trigger, "/sim/next", self._on_next)
        self.create_service(Trigger, "/sim/end", self._on_end)
        self.create_service(Trigger, "/sim/repeat", self._on_repeat)
        self.create_service(Trigger, "/sim/start", self._on_start)
        self._outcomes: list[dict[str, Any]] = []
        if self.stepping == LOCKSTEP:
            self.create_timer(0.02, self._on_lockstep_timer)
        else:
            self.create_timer(1.0 / self.rate, self._on_realtime_tick)
        self.get_logger().info(
            f"{len(self.situations)} situations of {self.experiment} {self.split} ({self.world_name} world), "
            f"{self.stepping}" + (f" at {self.rate:g} Hz" if self.stepping == REALTIME else "")
        )

    def _configure(self, values: dict[str, Any]) -> None:
        self.experiment = str(values["experiment"])
        self.split = str(values["split"])
        self.stepping = str(values["stepping"])
        self.rate = float(values["rate"])
        self.resources = int(values["resources"])
        self.noise = float(values["noise"])
        self.noise_seed = int(values["noise_seed"])
        self.command_timeout = float(values["command_timeout"])
        self.resend_period = float(values["resend_period"])
        first, count = int(values["episode_index"]), int(values["episodes"])
        seed = int(values["scenario_seed"])
        obstacles = int(values["obstacles"])
        self.world_definition = self._world(str(values["world"]))
        self.world_name = self.world_definition.name
        end = None if count == 0 else first + count
        self.situations: list[Situation] = self._situations(first, end, seed, obstacles)
        if not self.situations:
            raise ParameterError(f"parameters episode_index/episodes: no situation from index {first}")
        self.autostart = bool(values["autostart"])
        self.start_delay = float(values["start_delay"])
        self._listening_since: float | None = None
        self.autoadvance = bool(values["autoadvance"])
        self.exit_when_done = bool(values["exit_when_done"])
        self.publish_markers = bool(values["markers"])
        self.publish_scan = bool(values["scan"])
        self.motion = str(values["motion"])
        if not self.world_definition.moves_by_twist and (self.motion == TWIST or self.publish_scan):
            raise ParameterError(
                "parameters motion:=twist and scan:=true: the paper's world only (world:=paper)"
            )
        self.results_path = Path(values["results_file"]) if values["results_file"] else None
        self.hold_first_step = bool(values["hold_first_step"])
        apply_realtime_priority(self, int(values["realtime_priority"]))

    def _world(self, name: str) -> World:
        """The registered world ``name`` (or the World that ``module:attribute`` names)."""
        try:
            return registered_world(name)
        except WorldRegistryError as error:
            raise ParameterError(f"parameter world: {error}") from None

    def _situations(self, first: int, end: int | None, seed: int, obstacles: int) -> list[Situation]:
        """The world's set ``experiment`` (a world other than the paper's reads the default exp1 as
        its first set: the striker's exp5); the noise goes into a noisy set's situations."""
        world = self.world_definition
        if self.experiment == DEFAULT_EXPERIMENT and self.experiment not in world.set_names:
            self.experiment = world.set_names[0]
        if self.experiment not in world.set_names:
            try:
                owner = world_of(self.experiment).name
            except WorldRegistryError:
                raise ParameterError(
                    f"parameter experiment: {self.experiment} is not a set of the {world.name} world, "
                    f"which has {', '.join(world.set_names)}"
                ) from None
            raise ParameterError(
                f"parameter experiment: {self.experiment} is the {owner} world's; set world:={owner}"
            )
        try:
            return world.situations(
                self.experiment,
                self.split,
                count=end,
                start=first,
                seed=None if seed < 0 else seed,
                obstacles=obstacles or None,
                noise_ratio=self.noise,
            )
        except ValueError as error:  # the worlds' scenario errors
            raise ParameterError(f"parameters experiment/split/scenario_seed/obstacles: {error}") from None

    # -- situations -------------------------------------------------------------------------

    def _controller_listening(self) -> bool:
        """True ``start_delay`` seconds after a controller was first seen (its /cmd_vel and a /ball
        or /scan subscriber): the delay lets the rest of the nodes' subscriptions (a recorder's /odom, a
        teacher's) match too, which matters in real time, where a step is never sent again."""
        if self._listening_since is None:
            percepts = (
                [self.ball_publisher, self.scan_publisher] if self.scan_publisher else [self.ball_publisher]
            )
            if self.count_publishers(CMD_VEL_TOPIC) > 0 and any(
                p.get_subscription_count() > 0 for p in percepts
            ):
                self._listening_since = time.monotonic()
            return False
        return time.monotonic() - self._listening_since >= self.start_delay

    def start_next(self) -> str:
        """Start the next situation; returns what happened, for the service's answer."""
        if self.world is not None:
            return f"situation {self.world.situation.name} is still running"
        if self._next_index >= len(self.situations):
            return "no situation left"
        situation = self.situations[self._next_index]
        self._next_index += 1
        self.episode += 1
        try:
            self.world = self.world_definition.start(
                situation,
                noise_ratio=self.noise if self.noise > 0.0 else None,
                noise_seed=self.noise_seed,
                resources=self.resources,
            )
        except ValueError as error:  # WorldError, StrikerWorldError: a situation the world refuses
            raise ParameterError(f"situation {situation.name}: {error}") from None
        self._trajectory = {"percepts": [], "poses": [], "commands": []}
        if self.world_definition.ball_rolls:
            self._trajectory["balls"] = []  # the ball's ground truth (mm), it rolls
        self._episode_started = time.monotonic()
        self._released = False
        self.episode_publisher.publish(
            episode_message(
                episode_start_values(
                    situation,
                    resources=self.resources,
                    first_stamp=episode_start_ns(self.episode),
                    rate_hz=self.rate if self.stepping == REALTIME else None,
                ),
                self.episode,
            )
        )
        self._publish_step()
        return f"started {situation.name}"

    def _stamp(self) -> int:
        assert self.world is not None
        return step_stamp_ns(self.world.steps, episode_start_ns(self.episode))

    def _publish_step(self) -> None:
        world = self.world
        assert world is not None
        stamp = self._stamp()
        odometry = world.odometry()
        world_ball, world_obstacles = world.world_positions()
        perceived = self.world_definition.perceive(world)
        ball, obstacles = perceived.ball, perceived.obstacles
        self.clock_publisher.publish(clock_message(stamp))
        # a world's own points (the striker's rolling ball's ground truth) come before /odom, which
        # the scripted teacher reads
        for topic, (point, frame) in perceived.extra.items():
            self.extra_publishers[topic].publish(ball_message(point, stamp, frame=frame))
        self.odom_publisher.publish(odometry_message(odometry, stamp))
        self.obstacles_publisher.publish(obstacles_message(obstacles, stamp))
        if self.scan_publisher is not None:
            self.scan_publisher.publish(
                scan_message(scan_ranges(obstacles, self.scan_layout), self.scan_layout, stamp)
            )
        # /ball last: receivers treat a step as complete once they hold both percept messages.
        self.ball_publisher.publish(ball_message(ball, stamp))
        if self.publish_markers:
            draw = MARKERS.get(self.world_definition.marker_style, markers_message)
            self.markers_publisher.publish(draw(odometry, world_ball, world_obstacles, stamp))
        if not world.done:
            self._awaited = stamp
            self._sent_at = time.monotonic()
        if len(self._trajectory["percepts"]) == world.steps:
            pose = world.pose
            self._trajectory["percepts"].append(list(world.percept_values()))
            self._trajectory["poses"].append([pose.x, pose.y, pose.heading])
            if self.world_definition.ball_rolls:
                self._trajectory["balls"].append(list(world.ball))  # type: ignore[attr-defined]

    def _apply(self, command: Command, twist: Twist3 = (0.0, 0.0, 0.0)) -> None:
        world = self.world
        assert world is not None
        self._awaited = None
        self._trajectory["commands"].append(command.label)
        if self.motion == TWIST:
            self._trajectory.setdefault("twists", []).append(list(twist))
            world.step_twist(*twist)  # type: ignore[attr-defined]  # moves_by_twist worlds
        else:
            world.step(command)
        self._publish_step()
        if world.done:
            self._end_episode()

    def _end_episode(self, outcome: str | None = None) -> None:
        world = self.world
        assert world is not None
        outcome = world.outcome if outcome is None else outcome
        assert outcome is not None
        situation = world.situation
        self.episode_publisher.publish(
            episode_message(
                episode_end_values(situation, outcome, world.steps, resources=self.resources),
                self.episode,
            )
        )
        self.get_logger().info(f"{situation.name}: {outcome} after {world.steps} steps")
        self._outcomes.append(
            {
                "experiment": situation.experiment,
                "split": situation.split,
                "outcome": outcome,
                "steps": world.steps,
            }
        )
        if self._results is not None:
            record = {
                "episode": self.episode,
                "situation": situation.name,
                "experiment": situation.experiment,
                "split": situation.split,
                "seed": situation.seed,
                "index": situation.index,
                "outcome": outcome,
                "steps": world.steps,
                "resources": self.resources,
                "noise_seed": self.noise_seed,
                "world": self.world_name,
                "seconds": time.monotonic() - self._episode_started,  # wall time, for benchmarks
                **self._trajectory,
            }
            self._results.write(json.dumps(record) + "\n")
            self._results.flush()
        self.world = None
        self._awaited = None
        self._latest = None
        if self._next_index >= len(self.situations):
            self._log_evaluation()
            if self.exit_when_done:
                self.finished = True
        elif self.autoadvance:
            self.start_next()

    # -- callbacks ------------------------------------------------------------------------

    def _on_next(self, request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        del request
        message = self.start_next()
        response.success = message.startswith("started")
        response.message = message
        return response

    def _on_end(self, request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        del request
        if self.world is None:
            response.success, response.message = False, "no situation is running"
            return response
        name = self.world.situation.name
        self._end_episode(TIMEOUT)  # ended by the person before its goal, collision or step limit
        response.success, response.message = True, f"ended {name}"
        return response

    def _on_repeat(self, request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        del request
        if self.world is not None and self.world.steps == 0:
            self._set_aside_held()  # held, never started: the person re-records the last one first
        if self.world is not None:
            response.success, response.message = (
                False,
                f"situation {self.world.situation.name} is still running",
            )
            return response
        self._next_index = max(0, self._next_index - 1)
        response.message = self.start_next()
        response.success = response.message.startswith("started")
        return response

    def _on_start(self, request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        del request
        if self.world is None:
            response.success, response.message = False, "no situation is running"
            return response
        self._released = True  # the clock runs from the next tick, a standing command too
        response.success, response.message = True, f"started {self.world.situation.name}"
        return response

    def _set_aside_held(self) -> None:
        """End the situation held at its first step without a result (it never ran) and put it
        back in line: it comes again after the one set up instead."""
        world = self.world
        assert world is not None
        self.episode_publisher.publish(
            episode_message(
                episode_end_values(world.situation, TIMEOUT, 0, resources=self.resources), self.episode
            )
        )
        self.get_logger().info(f"{world.situation.name}: set aside before it started")
        self.world, self._awaited, self._latest = None, None, None
        self._next_index = max(0, self._next_index - 1)

    def _log_evaluation(self) -> None:
        from ebn_core.analysis.evaluation import Evaluation

        if self._outcomes:
            self.get_logger().info(f"all situations done: {Evaluation.of(self._outcomes).text()}")

    def _on_cmd_vel(self, message: TwistStamped) -> None:
        stamp = header_stamp_ns(message)
        command = command_from_cmd_vel(message, self.resources)
        velocity = message.twist
        twist = (float(velocity.linear.x), float(velocity.linear.y), float(velocity.angular.z))
        if self.stepping == LOCKSTEP:
            if self.world is not None and stamp == self._awaited:
                self._apply(command, twist)
        elif not self._answers_an_earlier_situation(stamp):
            # an answer to the last situation's end state, younger than command_timeout, would
            # otherwise move the next situation's held first step: it started by itself
            self._latest = (stamp, command, time.monotonic(), twist)

    def _answers_an_earlier_situation(self, stamp: int) -> bool:
        """Whether ``stamp`` is a step of a situation that is over (sim time; other clocks' are not)."""
        running = self.episode if self.world is not None else self.episode + 1
        return EPISODE_START_NS <= stamp < episode_start_ns(running)

    def _on_lockstep_timer(self) -> None:
        if self.world is None:
            if self.autostart and self.episode < 0 and self._controller_listening():
                self.start_next()
            return
        if self._awaited is not None and time.monotonic() - self._sent_at > self.resend_period:
            self.get_logger().warn(
                f"no /cmd_vel for step {self.world.steps} of {self.world.situation.name}: sending it again",
                throttle_duration_sec=5.0,
            )
            self._publish_step()

    def _on_realtime_tick(self) -> None:
        if self.world is None:
            if self.autostart and self.episode < 0 and self._controller_listening():
                self.start_next()
            return
        command, twist = IDLE, (0.0, 0.0, 0.0)
        if self._latest is not None:
            stamp, latest, received, latest_twist = self._latest
            if stamp == self._awaited or time.monotonic() - received <= self.command_timeout:
                command, twist = latest, latest_twist
        idle = command.is_idle if self.motion == COMMANDS else not any(twist)
        if self.hold_first_step and self.world.steps == 0 and idle and not self._released:
            # the person has not started: no step, no clock; the first step again for late joiners
            self._publish_step()
            return
        self._apply(command, twist)

    def close(self) -> None:
        """Close the results file; when the last situation is done, let the last messages arrive."""
        if self._results is not None:
            self._results.close()
            self._results = None
        if self.finished:
            # exit_when_done: the final step and the end of the last episode were just published;
            # a writer that goes away at once can take them with it, so wait for the acknowledgements.
            for publisher in (self.episode_publisher, self.odom_publisher, self.ball_publisher):
                with contextlib.suppress(Exception):
                    publisher.wait_for_all_acked(Duration(seconds=1.0))


def main(args: Sequence[str] | None = None) -> int:
    """Entry point of ``ros2 run ebn_sim_node sim``."""
    return run_node(
        SimNode,
        program="sim",
        package="ebn_sim_node",
        description="The protocol's 2D world over ROS 2: percepts out, /cmd_vel in (lockstep or realtime).",
        specs=PARAMETERS,
        args=args,
    )


if __name__ == "__main__":
    sys.exit(main())
