"""The answer latency of a controller against a bare rclpy node, side by side in one run.

A :class:`PerceptFeeder` (an rclpy node in its own context, in this process) publishes percept sets
(/ball + /obstacles, one stamp each) at a fixed rate, and times the /cmd_vel that carries each stamp:
latency = the /cmd_vel's receive time (the middleware's ``received_timestamp``) minus the time just
before the set's /ball was published, both on this machine's clock. A round starts the answering
processes, waits until they subscribe and publish (discovery, then a short settle for the handshake
in both directions), and counts from the very first percept set: whatever an answerer does on its
first percepts (loading kernels, a first tick) is in the numbers. Reported per answerer and round:
median, p99 and max latency, late answers (later than one period), sets never answered, and the
first set's latency.

The baseline is :mod:`ebn_ros.programs.answer_baseline`: a bare rclpy node with the executor's QoS,
topics and pairing that answers each set with a zero command and does nothing else. It runs beside
the executor, on topics of its own (/bare/ball, /bare/obstacles -> /bare/cmd_vel), and the source
feeds both at the rate with their sets taking turns half a period apart (which one goes first
changes every second): the shortest alternating rounds there are, so both see the same load of the
shared machine (in rounds of 10 s, one answerer after the other, the bare node's own p99 ranged
from 10.0 to 17.9 ms within one run at load 12). The ratios executor / bare are what the targets
are stated on.
"""

from __future__ import annotations

import random
import statistics
import sys
import threading
import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any, Final

import numpy as np

from ebn_core.io.processes import NodeProcess, NodeProcesses, ProcessError
from ebn_core.io.wire import BALL_TOPIC, BASE_FRAME, CMD_VEL_TOPIC, EPISODE_START_NS, OBSTACLES_TOPIC
from ebn_ros.conversions import header_stamp_ns, time_message
from ebn_ros.qos import PROBE_DEPTH, reliable

DISCOVERY_TIMEOUT_S: Final = 60.0
SETTLE_S: Final = 0.5  # after discovery: both ends of every reliable match are in place
DRAIN_S: Final = 0.5  # after the last set: its answer may still be on the way


@dataclass(frozen=True)
class RoundResult:
    """One round: one answering process at one rate, counted from its first percept set."""

    answerer: str  # "bare" or "executor"
    executor: str  # the rclpy executor the answerer spun: "single" or "events"
    rate_hz: float
    sets: int
    latency_median_ms: float
    latency_p99_ms: float
    latency_max_ms: float
    late: int  # answered later than one period
    unanswered: int
    first_answer_ms: float | None  # None: the first set was never answered

    def to_json(self) -> dict[str, Any]:
        """The round as plain data."""
        return asdict(self)


def round_of(
    sent: dict[int, int], received: dict[int, int], rate: float, *, answerer: str, executor: str
) -> RoundResult:
    """The numbers of one round: send and receive times (ns) by stamp, at ``rate`` Hz."""
    stamps = sorted(sent)
    answered = [s for s in stamps if s in received]
    latencies = np.array([received[s] - sent[s] for s in answered], dtype=np.float64) / 1e6
    some = latencies if latencies.size else np.array([np.nan])
    first = float(latencies[0]) if stamps and stamps[0] in received else None
    return RoundResult(
        answerer=answerer,
        executor=executor,
        rate_hz=rate,
        sets=len(stamps),
        latency_median_ms=float(np.median(some)),
        latency_p99_ms=float(np.percentile(some, 99)),
        latency_max_ms=float(np.max(some)),
        late=int(np.sum(latencies > 1000.0 / rate)),
        unanswered=len(stamps) - len(answered),
        first_answer_ms=first,
    )


class PerceptFeeder:
    """Publishes percept sets at a fixed rate and times their answers; a context manager.

    ``lanes`` are topic prefixes: lane ``""`` is /ball, /obstacles -> /cmd_vel, lane ``"/bare"`` is
    /bare/ball, /bare/obstacles -> /bare/cmd_vel (an answerer started with those remappings).
    :meth:`run` feeds one lane; :meth:`run_interleaved` feeds every lane at the rate, their sets
    taking turns, so answerers that run side by side see the same moments of the machine's load.
    """

    def __init__(self, domain: int, *, seed: int = 0, lanes: Sequence[str] = ("",)) -> None:
        import rclpy
        from geometry_msgs.msg import PointStamped, PoseArray, TwistStamped
        from rclpy.context import Context
        from rclpy.executors import SingleThreadedExecutor

        self._rng = random.Random(seed)
        self._context = Context()
        rclpy.init(context=self._context, domain_id=domain)
        self.node = rclpy.create_node("ebn_percept_source", context=self._context)
        self._types = (PointStamped, PoseArray)
        self.lanes = tuple(lanes)
        self._publishers: dict[str, tuple[Any, Any]] = {}
        self._sent: dict[str, dict[int, int]] = {}
        self._received: dict[str, dict[int, int]] = {}
        for lane in self.lanes:
            self._publishers[lane] = (
                self.node.create_publisher(PointStamped, lane + BALL_TOPIC, reliable(PROBE_DEPTH)),
                self.node.create_publisher(PoseArray, lane + OBSTACLES_TOPIC, reliable(PROBE_DEPTH)),
            )
            self._sent[lane], self._received[lane] = {}, {}
            # rclpy passes MessageInfo to two-argument callbacks; its stubs know only the one-argument form.
            on_command: Any = self._on_command(lane)
            self.node.create_subscription(
                TwistStamped, lane + CMD_VEL_TOPIC, on_command, reliable(PROBE_DEPTH)
            )
        self._executor = SingleThreadedExecutor(context=self._context)
        self._executor.add_node(self.node)
        self._spinning = True
        self._thread = threading.Thread(target=self._spin, daemon=True)
        self._thread.start()

    def _spin(self) -> None:
        while self._spinning and self._context.ok():
            self._executor.spin_once(timeout_sec=0.01)

    def _on_command(self, lane: str) -> Callable[[Any, dict[str, int]], None]:
        received = self._received[lane]

        def on_command(message: Any, info: dict[str, int]) -> None:
            received.setdefault(header_stamp_ns(message), int(info["received_timestamp"]))

        return on_command

    def wait_for(self, answerer: NodeProcess, lane: str = "") -> None:
        """Until ``answerer`` subscribes to both percept topics of ``lane`` and publishes its
        /cmd_vel, then settle."""
        ball, obstacles = self._publishers[lane]
        deadline = time.monotonic() + DISCOVERY_TIMEOUT_S
        while (
            ball.get_subscription_count() < 1
            or obstacles.get_subscription_count() < 1
            or self.node.count_publishers(lane + CMD_VEL_TOPIC) < 1
        ):
            if answerer.poll() is not None:
                raise ProcessError(f"{answerer.name} exited with status {answerer.poll()}: {answerer.tail()}")
            if time.monotonic() > deadline:
                raise ProcessError(f"{answerer.name} did not subscribe within {DISCOVERY_TIMEOUT_S:g} s")
            time.sleep(0.005)
        time.sleep(SETTLE_S)

    def _percept_set(self, stamp: int) -> tuple[Any, Any]:
        ball_type, obstacles_type = self._types
        from geometry_msgs.msg import Pose

        ball = ball_type()
        ball.header.stamp = time_message(stamp)
        ball.header.frame_id = BASE_FRAME
        ball.point.x = self._rng.uniform(0.2, 3.0)
        ball.point.y = self._rng.uniform(-2.0, 2.0)
        obstacles = obstacles_type()
        obstacles.header = ball.header
        for _ in range(self._rng.randrange(0, 3)):
            pose = Pose()
            pose.position.x = self._rng.uniform(0.3, 3.0)
            pose.position.y = self._rng.uniform(-2.0, 2.0)
            pose.orientation.w = 1.0
            obstacles.poses.append(pose)
        return ball, obstacles

    def run(self, rate: float, duration: float, lane: str = "") -> tuple[dict[int, int], dict[int, int]]:
        """Publish ``duration * rate`` sets on ``lane`` on an absolute schedule; (sent, received)
        times by stamp."""
        (result,) = self.run_interleaved(rate, duration, lanes=(lane,)).values()
        return result

    def run_interleaved(
        self,
        rate: float,
        duration: float,
        *,
        lanes: Sequence[str] | None = None,
        tick: Callable[[float], None] | None = None,
    ) -> dict[str, tuple[dict[int, int], dict[int, int]]]:
        """Publish ``duration * rate`` sets on each of ``lanes`` (default: all), each lane at ``rate``
        and its stamps one period apart, the lanes' sets taking turns at even offsets within each
        period; which lane goes first rotates every second (a later slot of the period fares a
        little worse on a busy machine). (sent, received) times by stamp per lane.
        ``tick(elapsed)`` is called between sends about once a second (progress, memory samples)."""
        chosen = tuple(self.lanes if lanes is None else lanes)
        for lane in chosen:
            self._sent[lane].clear()
            self._received[lane].clear()
        period = 1.0 / rate
        step_ns = round(1e9 / rate)
        count = max(1, round(duration * rate))
        start = time.monotonic() + 0.001
        next_tick = start + 1.0
        for index in range(count):
            stamp = EPISODE_START_NS + index * step_ns
            turn = (index // max(1, round(rate))) % len(chosen)  # the lane that goes first, each second
            for slot, lane in enumerate(chosen[turn:] + chosen[:turn]):
                at = start + (index + slot / len(chosen)) * period
                ball, obstacles = self._percept_set(stamp)
                now = time.monotonic()
                if tick is not None and now >= next_tick:
                    tick(now - start)
                    next_tick += 1.0
                    now = time.monotonic()
                if at > now:
                    time.sleep(at - now)
                ball_publisher, obstacles_publisher = self._publishers[lane]
                self._sent[lane][stamp] = time.time_ns()  # the clock of received_timestamp (system time)
                ball_publisher.publish(ball)
                obstacles_publisher.publish(obstacles)
        time.sleep(max(DRAIN_S, 20 * period))
        return {lane: (dict(self._sent[lane]), dict(self._received[lane])) for lane in chosen}

    def close(self) -> None:
        """Stop spinning and shut the source's context down."""
        self._spinning = False
        self._thread.join(timeout=2)
        self.node.destroy_node()
        self._context.try_shutdown()

    def __enter__(self) -> PerceptFeeder:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


ANSWERERS: Final = ("bare", "executor")
EXECUTORS: Final = ("single", "events")  # EBN_EXECUTOR values of ebn_ros.runtime


def lane_remaps(lane: str) -> list[str]:
    """The ``--ros-args -r ... --`` that put a node's percept and /cmd_vel topics on ``lane``."""
    if not lane:
        return []
    topics = (BALL_TOPIC, OBSTACLES_TOPIC, CMD_VEL_TOPIC)
    return ["--ros-args", *(f for t in topics for f in ("-r", f"{t}:={lane}{t}")), "--"]


def start_answerer(
    processes: NodeProcesses,
    answerer: str,
    executor: str,
    network: Path,
    rate: float,
    name: str,
    *,
    lane: str = "",
    params: dict[str, Any] | None = None,
) -> NodeProcess:
    """The bare baseline or the executor node (``params`` added to its parameters), spinning the
    rclpy executor ``executor``, its topics on ``lane``."""
    env = {"EBN_EXECUTOR": executor}
    if answerer == "executor":
        from ebn_ros.programs.nodes import executor_params

        return processes.start(
            "ebn_exec_node",
            "executor",
            name,
            {**executor_params(network, rate=rate), **(params or {})},
            args=lane_remaps(lane),
            env=env,
        )
    command = [sys.executable, "-m", "ebn_ros.programs.answer_baseline", *lane_remaps(lane)]
    process = NodeProcess(command, env={**processes.env, **env}, log_dir=processes.log_dir, name=name)
    processes.running.append(process)
    return process


BARE_LANE: Final = "/bare"  # the bare node's topics when it runs beside the executor
LANES: Final = {"executor": "", "bare": BARE_LANE}


def answer_rounds(
    processes: NodeProcesses,
    network: Path,
    *,
    rates: Sequence[float],
    duration: float,
    rounds: int = 1,
    executors: Sequence[str] = EXECUTORS,
    report: Callable[[RoundResult], None] | None = None,
    executor_params: dict[str, Any] | None = None,
) -> list[RoundResult]:
    """Every (rate, round, rclpy executor): the bare node and the executor node started afresh side
    by side, the bare one on the /bare lane, and fed at ``rate`` each for ``duration`` seconds with
    their percept sets taking turns half a period apart (:meth:`PerceptFeeder.run_interleaved`), so
    both meet the same moments of the machine's load; one result per answerer, the bare one first
    (``executor_params`` are added to the executor node's parameters)."""
    results: list[RoundResult] = []
    with PerceptFeeder(int(processes.env["ROS_DOMAIN_ID"]), lanes=tuple(LANES.values())) as source:
        for rate in rates:
            for index in range(rounds):
                for executor in executors:
                    names = {answerer: f"{answerer}-{executor}-{rate:g}hz-{index}" for answerer in ANSWERERS}
                    started = {
                        answerer: start_answerer(
                            processes,
                            answerer,
                            executor,
                            network,
                            rate,
                            names[answerer],
                            lane=LANES[answerer],
                            params=executor_params,
                        )
                        for answerer in ANSWERERS
                    }
                    try:
                        for answerer, process in started.items():
                            source.wait_for(process, LANES[answerer])
                        lanes = source.run_interleaved(rate, duration)
                        for process in started.values():
                            if process.poll() is not None:
                                raise ProcessError(f"{process.name} exited while answering: {process.tail()}")
                    finally:
                        processes.stop(list(names.values()))
                    for answerer in ANSWERERS:
                        sent, received = lanes[LANES[answerer]]
                        result = round_of(sent, received, rate, answerer=answerer, executor=executor)
                        results.append(result)
                        if report is not None:
                            report(result)
    return results


def compare(results: Sequence[RoundResult]) -> list[dict[str, Any]]:
    """Per rate and rclpy executor: bare and executor side by side (over rounds: the median of the
    medians and p99s, the worst max and first answer, late and unanswered summed) and the ratios."""
    rows = []
    keys = sorted({(r.rate_hz, EXECUTORS.index(r.executor)) for r in results})
    for rate, executor in ((rate, EXECUTORS[index]) for rate, index in keys):
        row: dict[str, Any] = {"rate_hz": rate, "rclpy_executor": executor}
        for answerer in ANSWERERS:
            mine = [r for r in results if (r.rate_hz, r.executor, r.answerer) == (rate, executor, answerer)]
            firsts = [r.first_answer_ms for r in mine]
            first = None if None in firsts else max(f for f in firsts if f is not None)
            row[answerer] = {
                "rounds": len(mine),
                "sets": sum(r.sets for r in mine),
                "latency_median_ms": round(statistics.median(r.latency_median_ms for r in mine), 3),
                "latency_p99_ms": round(statistics.median(r.latency_p99_ms for r in mine), 3),
                "latency_max_ms": round(max(r.latency_max_ms for r in mine), 3),
                "late": sum(r.late for r in mine),
                "unanswered": sum(r.unanswered for r in mine),
                "first_answer_ms": None if first is None else round(first, 3),
            }
        bare, controller = row["bare"], row["executor"]
        row["ratios"] = {
            key: round(controller[key] / bare[key], 3) if bare[key] else None
            for key in ("latency_median_ms", "latency_p99_ms", "latency_max_ms")
        }
        rows.append(row)
    return rows
