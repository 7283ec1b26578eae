"""The one percept -> /cmd_vel latency probe, used by ``ebn bench ros`` and the soak run.

The probe is an rclpy node in its own context, spun in a background thread, that listens to /ball
and /cmd_vel. For each step (stamp) it keeps the receive time of the step's first /ball and of the
first /cmd_vel carrying that stamp, both as the middleware took them (``MessageInfo``'s
``received_timestamp``), so this process's own scheduling does not count as the loop's latency.
:func:`latency_of` turns those times into the numbers both programs report:

- latency: /cmd_vel receive time minus /ball receive time, per answered step;
- late answers: answered later than one control period; unanswered: never answered;
- late sim ticks: gaps between two /ball messages longer than two periods (the machine's
  scheduling of the source, reported beside the loop's own misses).
"""

from __future__ import annotations

import os
import threading
import time
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from ebn_core.io.wire import BALL_TOPIC, CMD_VEL_TOPIC
from ebn_ros.conversions import header_stamp_ns
from ebn_ros.qos import PROBE_DEPTH, reliable


@dataclass(frozen=True)
class LatencyResult:
    """What the probe measured over its window."""

    rate_hz: float
    steps: int
    latency_median_ms: float
    latency_p99_ms: float
    latency_max_ms: float
    late_answers: int  # answered later than one control period
    unanswered: int
    late_sim_ticks: int  # gaps between /ball messages longer than two periods

    @property
    def missed_periods(self) -> int:
        """Control periods the controller did not keep: answers later than a period, or none."""
        return self.late_answers + self.unanswered

    def to_json(self) -> dict[str, Any]:
        """The result as plain data, ``missed_periods`` included."""
        return {**asdict(self), "missed_periods": self.missed_periods}


def latency_of(ball_times: dict[int, int], command_times: dict[int, int], rate: float) -> LatencyResult:
    """The latency numbers of receive times (ns) by stamp, at a control rate of ``rate`` Hz.

    The window's last step is left out: its answer may come after the window closed.
    """
    period_ns = 1e9 / rate
    stamps = sorted(ball_times)[:-1]
    answered = [s for s in stamps if s in command_times]
    latencies = np.array([command_times[s] - ball_times[s] for s in answered], dtype=np.float64)
    arrivals = np.array(sorted(ball_times[s] for s in stamps), dtype=np.float64)
    gaps = np.diff(arrivals) if arrivals.size > 1 else np.zeros(0)

    def milliseconds(statistic: Any) -> float:
        return float(statistic) / 1e6 if latencies.size else float("nan")

    some = latencies if latencies.size else np.zeros(1)
    return LatencyResult(
        rate_hz=rate,
        steps=len(stamps),
        latency_median_ms=milliseconds(np.median(some)),
        latency_p99_ms=milliseconds(np.percentile(some, 99)),
        latency_max_ms=milliseconds(some.max()),
        late_answers=int(np.sum(latencies > period_ns)),
        unanswered=len(stamps) - len(answered),
        late_sim_ticks=int(np.sum(gaps > 2 * period_ns)),
    )


class LatencyProbe:
    """Listens to /ball and /cmd_vel in ``domain`` and times each step while measuring.

    Use as a context manager; :meth:`measuring` opens and closes the window.
    """

    def __init__(self, domain: int | None = None, *, name: str = "ebn_latency_probe") -> None:
        import rclpy
        from geometry_msgs.msg import PointStamped, TwistStamped
        from rclpy.context import Context
        from rclpy.executors import SingleThreadedExecutor

        os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
        self.ball_times: dict[int, int] = {}
        self.command_times: dict[int, int] = {}
        self._measuring = threading.Event()
        self._context = Context()
        rclpy.init(context=self._context, domain_id=domain)
        self.node = rclpy.create_node(name, context=self._context)
        self._executor = SingleThreadedExecutor(context=self._context)
        self._executor.add_node(self.node)
        qos = reliable(PROBE_DEPTH)
        # rclpy passes MessageInfo to two-argument callbacks; its stubs know only the one-argument form.
        self.node.create_subscription(PointStamped, BALL_TOPIC, self._on_ball, qos)  # type: ignore[arg-type]
        self.node.create_subscription(TwistStamped, CMD_VEL_TOPIC, self._on_command, qos)  # type: ignore[arg-type]
        self._spinning = True
        self._thread = threading.Thread(target=self._spin, daemon=True)
        self._thread.start()

    def _spin(self) -> None:
        while self._spinning and self._context.ok():
            self._executor.spin_once(timeout_sec=0.01)

    def _on_ball(self, message: Any, info: dict[str, int]) -> None:
        if self._measuring.is_set():
            self.ball_times.setdefault(header_stamp_ns(message), int(info["received_timestamp"]))

    def _on_command(self, message: Any, info: dict[str, int]) -> None:
        if self._measuring.is_set():
            self.command_times.setdefault(header_stamp_ns(message), int(info["received_timestamp"]))

    def loop_is_up(self) -> bool:
        """True once a source publishes /ball and a controller /cmd_vel (as this probe sees them)."""
        return self.node.count_publishers(BALL_TOPIC) > 0 and self.node.count_publishers(CMD_VEL_TOPIC) > 0

    def start(self) -> None:
        """Open the measuring window (times of earlier messages are not kept)."""
        self._measuring.set()

    def stop(self) -> None:
        """Close the measuring window."""
        self._measuring.clear()

    def steps_seen(self) -> int:
        """Steps (/ball stamps) seen in the window so far."""
        return len(self.ball_times)

    def measure(self, seconds: float) -> float:
        """Open the window for ``seconds``; the wall time it was open."""
        started = time.monotonic()
        self.start()
        time.sleep(seconds)
        self.stop()
        return time.monotonic() - started

    def result(self, rate: float) -> LatencyResult:
        """The numbers of the window (see :func:`latency_of`)."""
        return latency_of(dict(self.ball_times), dict(self.command_times), rate)

    def close(self) -> None:
        """Stop spinning and shut the probe's context down."""
        self._spinning = False
        self._thread.join(timeout=2)
        self.node.destroy_node()
        self._context.try_shutdown()

    def __enter__(self) -> LatencyProbe:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
