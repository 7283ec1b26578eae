"""``ebn bench ros``: the loop's speed across processes over DDS.

1. Lockstep: sim + executor, each in its own process, run experiment 1's test situations as fast
   as they can; steps per second = steps / the sim's wall time of the episodes.
2. Real time: the sim steps at ``--rate`` Hz (50) for ``--duration`` seconds (60) while the
   executor runs at the same control rate; this process listens to /ball and /cmd_vel and measures
   the percept -> command latency per step (the receive time of the /cmd_vel carrying a step's stamp
   minus that of the step's /ball, both taken by the middleware here), the steps whose answer came
   later than one control period or never (missed periods), and the executor's CPU share.

Targets (issue 5): >= 500 lockstep steps/s; latency p99 <= 5 ms; no missed control periods.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import threading
import time
from pathlib import Path
from typing import Any

import numpy as np

from ebn_core.commands.demo import DemoError, NodeProcesses, default_install
from ebn_core.io.wire import stamp_from_sec_nanosec

TARGET_STEPS_PER_SECOND = 500.0
TARGET_P99_MS = 5.0


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``ebn bench ros``."""
    parser.add_argument("--duration", type=float, default=60.0, help="seconds of the real-time run (60)")
    parser.add_argument(
        "--rate", type=float, default=50.0, help="real-time steps and control rate in Hz (50)"
    )
    parser.add_argument(
        "--episodes", type=int, default=100, help="exp1 test situations of the lockstep run (100)"
    )
    parser.add_argument(
        "--network", type=Path, default=None, help="network file (default: learned from 60 demos)"
    )
    parser.add_argument("--status", action="store_true", help="executor publishes /ebn/status every tick too")
    parser.add_argument(
        "--priority",
        type=int,
        default=0,
        help="executor's realtime_priority (SCHED_FIFO 1-99; 0: normal, default)",
    )
    parser.add_argument(
        "--install", type=Path, default=None, help="the colcon install folder (ros2_ws/install)"
    )
    parser.add_argument("--domain", type=int, default=None, help="ROS_DOMAIN_ID (default: from the pid)")
    parser.add_argument("--json", action="store_true", help="print the results as JSON")


def _network(path: Path | None, folder: Path) -> Path:
    if path is not None:
        return path
    from ebn_core.ebn.network_file import save_network
    from ebn_core.learning.learner import Learner
    from ebn_core.worlds.episode import record_demonstrations

    network = Learner("go_to_ball").fit(record_demonstrations("exp1", 60, seed=1)).network
    target = folder / "go_to_ball.yaml"
    save_network(network, target)
    return target


def _cpu_seconds(pid: int) -> float:
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    ticks = os.sysconf("SC_CLK_TCK")
    return (int(fields[11]) + int(fields[12])) / ticks  # utime + stime


def lockstep_speed(
    processes: NodeProcesses, network: Path, folder: Path, episodes: int, status: bool
) -> dict[str, Any]:
    """Steps per second of sim + executor in lockstep over ``episodes`` situations."""
    results = folder / "lockstep.jsonl"
    executor = processes.start(
        "ebn_exec_node", "executor", "executor-lockstep", {"network_files": [str(network)], "status": status}
    )
    simulator = processes.start(
        "ebn_sim_node",
        "sim",
        "sim-lockstep",
        {
            "experiment": "exp1",
            "split": "test",
            "episodes": episodes,
            "markers": False,
            "results_file": str(results),
        },
    )

    def finished() -> int:
        return len(results.read_text().splitlines()) if results.exists() else 0

    deadline = time.monotonic() + 300

    def wait_for(count: int) -> None:
        while finished() < count:
            processes.check_alive()
            if time.monotonic() > deadline:
                raise DemoError("the lockstep run did not finish within 300 s")
            time.sleep(0.01)

    # CPU time of both processes from the end of the first episode to the end of the last, so
    # start-up does not count: CPU per step does not depend on how busy the machine is.
    wait_for(1)
    cpu_before = _cpu_seconds(simulator.pid) + _cpu_seconds(executor.pid)
    wait_for(episodes)
    cpu = _cpu_seconds(simulator.pid) + _cpu_seconds(executor.pid) - cpu_before
    processes.stop(["executor-lockstep", "sim-lockstep"])
    records = [json.loads(line) for line in results.read_text().splitlines()]
    steps = sum(r["steps"] for r in records)
    seconds = sum(r["seconds"] for r in records)
    measured_steps = steps - records[0]["steps"]
    return {
        "episodes": len(records),
        "steps": steps,
        "seconds": seconds,
        "steps_per_second": steps / seconds,
        "cpu_ms_per_step": 1000.0 * cpu / measured_steps if measured_steps else float("nan"),
    }


def realtime_latency(
    processes: NodeProcesses, network: Path, rate: float, duration: float, status: bool, priority: int = 0
) -> dict[str, Any]:
    """Percept -> /cmd_vel latency, missed periods and the executor's CPU share in real time."""
    import rclpy
    from geometry_msgs.msg import PointStamped, TwistStamped
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.qos import QoSProfile, ReliabilityPolicy

    os.environ["ROS_DOMAIN_ID"] = processes.env["ROS_DOMAIN_ID"]
    os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    rclpy.init()
    node = rclpy.create_node("ebn_bench_ros")
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    ball_times: dict[int, int] = {}
    command_times: dict[int, int] = {}
    measuring = threading.Event()

    def stamp_of(message: Any) -> int:
        return stamp_from_sec_nanosec(message.header.stamp.sec, message.header.stamp.nanosec)

    # The middleware's receive times (MessageInfo), not the callbacks' clock: this process's own
    # scheduling then does not count as the loop's latency.
    def on_ball(message: PointStamped, info: dict[str, int]) -> None:
        if measuring.is_set():
            ball_times.setdefault(stamp_of(message), int(info["received_timestamp"]))

    def on_command(message: TwistStamped, info: dict[str, int]) -> None:
        if measuring.is_set():
            command_times.setdefault(stamp_of(message), int(info["received_timestamp"]))

    qos = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
    # rclpy passes MessageInfo to two-argument callbacks; its stubs know only the one-argument form.
    node.create_subscription(PointStamped, "/ball", on_ball, qos)  # type: ignore[arg-type]
    node.create_subscription(TwistStamped, "/cmd_vel", on_command, qos)  # type: ignore[arg-type]
    spinning = True

    def spin() -> None:
        while spinning:
            executor.spin_once(timeout_sec=0.01)

    spinner = threading.Thread(target=spin, daemon=True)
    spinner.start()
    if priority:
        # the measuring end must not be the slow one: this process's middleware threads as well
        from ebn_exec_node.runtime import realtime_scheduling

        realtime_scheduling(priority)
    try:
        executor_process = processes.start(
            "ebn_exec_node",
            "executor",
            "executor-realtime",
            {"network_files": [str(network)], "rate": rate, "status": status, "realtime_priority": priority},
        )
        processes.start(
            "ebn_sim_node",
            "sim",
            "sim-realtime",
            {
                "experiment": "exp1",
                "split": "test",
                "episodes": max(200, int(duration * rate / 10)),  # episodes last about 30 steps
                "stepping": "realtime",
                "rate": rate,
                "realtime_priority": priority,
                "markers": False,
            },
        )
        # Warm up: discovery and the first episode, then measure.
        deadline = time.monotonic() + 30
        while node.count_publishers("/ball") == 0 or node.count_publishers("/cmd_vel") == 0:
            processes.check_alive()
            if time.monotonic() > deadline:
                raise DemoError("sim and executor did not come up within 30 s")
            time.sleep(0.05)
        time.sleep(2.0)
        cpu_before = _cpu_seconds(executor_process.pid)
        wall_before = time.monotonic()
        measuring.set()
        time.sleep(duration)
        measuring.clear()
        wall = time.monotonic() - wall_before
        cpu = _cpu_seconds(executor_process.pid) - cpu_before
        processes.check_alive()
    finally:
        spinning = False
        spinner.join(timeout=2)
        node.destroy_node()
        rclpy.try_shutdown()
        processes.stop(["executor-realtime", "sim-realtime"])
    period_ns = 1e9 / rate
    # The last step of the window may be answered after it closed: leave it out.
    stamps = sorted(ball_times)[:-1]
    latencies = np.array(
        [command_times[s] - ball_times[s] for s in stamps if s in command_times], dtype=np.float64
    )
    missed = sum(1 for s in stamps if s not in command_times or command_times[s] - ball_times[s] > period_ns)
    return {
        "rate_hz": rate,
        "seconds": wall,
        "steps": len(stamps),
        "latency_median_ms": float(np.median(latencies) / 1e6) if latencies.size else float("nan"),
        "latency_p99_ms": float(np.percentile(latencies, 99) / 1e6) if latencies.size else float("nan"),
        "latency_max_ms": float(latencies.max() / 1e6) if latencies.size else float("nan"),
        "missed_periods": missed,
        "executor_cpu_percent": 100.0 * cpu / wall,
    }


def run(args: argparse.Namespace) -> int:
    """Run both measurements and print them beside the targets."""
    if args.duration <= 0 or args.rate <= 0 or args.episodes < 1:
        print("ebn bench ros: --duration, --rate and --episodes must be positive", file=sys.stderr)
        return 2
    install = args.install or default_install()
    domain = args.domain if args.domain is not None else 200 + (os.getpid() + 15) % 30  # see ebn demo
    with tempfile.TemporaryDirectory(prefix="ebn-bench-ros-") as temporary:
        folder = Path(temporary)
        try:
            network = _network(args.network, folder)
            with NodeProcesses(install, folder / "logs", domain=domain) as processes:
                if not args.json:
                    print(
                        f"lockstep: sim + executor over {args.episodes} exp1 test situations ...",
                        file=sys.stderr,
                    )
                lockstep = lockstep_speed(processes, network, folder, args.episodes, args.status)
                if not args.json:
                    print(f"real time: {args.rate:g} Hz for {args.duration:g} s ...", file=sys.stderr)
                realtime = realtime_latency(
                    processes, network, args.rate, args.duration, args.status, args.priority
                )
        except DemoError as error:
            print(f"ebn bench ros: {error}", file=sys.stderr)
            return 1
    result = {
        "lockstep": lockstep,
        "realtime": realtime,
        "status_topic": args.status,
        "priority": args.priority,
    }
    if args.json:
        print(json.dumps(result, indent=2))
        return 0
    steps_ok = lockstep["steps_per_second"] >= TARGET_STEPS_PER_SECOND
    p99_ok = realtime["latency_p99_ms"] <= TARGET_P99_MS
    print(f"{'measure':<38} {'value':>12}  target")
    print(
        f"{'lockstep steps/s (sim + executor)':<38} {lockstep['steps_per_second']:>12.0f}  "
        f">= {TARGET_STEPS_PER_SECOND:.0f} {'ok' if steps_ok else 'MISSED'}"
    )
    print(f"{'  steps / episodes':<38} {lockstep['steps']:>7} / {lockstep['episodes']:<4}")
    print(f"{'  CPU ms per step (sim + executor)':<38} {lockstep['cpu_ms_per_step']:>12.2f}")
    print(f"{'realtime percept->cmd_vel median (ms)':<38} {realtime['latency_median_ms']:>12.2f}")
    print(
        f"{'realtime percept->cmd_vel p99 (ms)':<38} {realtime['latency_p99_ms']:>12.2f}  "
        f"<= {TARGET_P99_MS:.0f} {'ok' if p99_ok else 'MISSED'}"
    )
    print(f"{'realtime percept->cmd_vel max (ms)':<38} {realtime['latency_max_ms']:>12.2f}")
    print(
        f"{'missed control periods':<38} {realtime['missed_periods']:>12}  "
        f"0 {'ok' if realtime['missed_periods'] == 0 else 'MISSED'}"
    )
    print(f"{'  of steps at ' + format(realtime['rate_hz'], 'g') + ' Hz':<38} {realtime['steps']:>12}")
    print(f"{'executor CPU (% of one core)':<38} {realtime['executor_cpu_percent']:>12.1f}")
    return 0
