"""``ebn bench ros``: the loop's speed across processes over DDS.

1. Lockstep: sim + executor, each in its own process, run experiment 1's test situations as fast
   as they can; steps per second = steps / the sim's wall time of the episodes.
2. Real time: the sim steps at ``--rate`` Hz (50) for ``--duration`` seconds (60) while the
   executor runs at the same control rate; :class:`ebn_ros.latency.LatencyProbe` measures the
   percept -> command latency per step, the steps answered later than one control period or never
   (missed periods), and this module the executor's CPU share.

Targets (issue 5): >= 500 lockstep steps/s; latency p99 <= 5 ms; no missed control periods.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from ebn_core.io.processes import NodeProcesses, ProcessError, default_install
from ebn_ros.latency import LatencyProbe
from ebn_ros.programs.nodes import cpu_seconds, default_network, executor_params, sim_params
from ebn_ros.runtime import realtime_scheduling

TARGET_STEPS_PER_SECOND = 500.0
TARGET_P99_MS = 5.0
LOCKSTEP_TIMEOUT_S = 300.0
START_TIMEOUT_S = 30.0
WARM_UP_S = 2.0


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


def lockstep_speed(
    processes: NodeProcesses, network: Path, folder: Path, episodes: int, status: bool
) -> dict[str, Any]:
    """Steps per second of sim + executor in lockstep over ``episodes`` situations."""
    results = folder / "lockstep.jsonl"
    executor = processes.start(
        "ebn_exec_node", "executor", "executor-lockstep", executor_params(network, status=status)
    )
    simulator = processes.start(
        "ebn_sim_node", "sim", "sim-lockstep", sim_params(episodes=episodes, results_file=results)
    )

    def finished(count: int) -> bool:
        return (len(results.read_text().splitlines()) if results.exists() else 0) >= count

    # CPU time of both processes from the end of the first episode to the end of the last, so
    # start-up does not count: CPU per step does not depend on how busy the machine is.
    processes.wait_for(
        lambda: finished(1), timeout=LOCKSTEP_TIMEOUT_S, what="the lockstep run", interval=0.01
    )
    cpu_before = cpu_seconds(simulator.pid) + cpu_seconds(executor.pid)
    processes.wait_for(
        lambda: finished(episodes), timeout=LOCKSTEP_TIMEOUT_S, what="the lockstep run", interval=0.01
    )
    cpu = cpu_seconds(simulator.pid) + cpu_seconds(executor.pid) - cpu_before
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
    with LatencyProbe(int(processes.env["ROS_DOMAIN_ID"]), name="ebn_bench_ros") as probe:
        if priority:
            realtime_scheduling(priority)  # the measuring end must not be the slow one
        try:
            executor = processes.start(
                "ebn_exec_node",
                "executor",
                "executor-realtime",
                executor_params(network, status=status, rate=rate, realtime_priority=priority),
            )
            processes.start(
                "ebn_sim_node",
                "sim",
                "sim-realtime",
                sim_params(
                    episodes=max(200, int(duration * rate / 10)),  # episodes last about 30 steps
                    realtime_rate=rate,
                    realtime_priority=priority,
                ),
            )
            processes.wait_for(
                probe.loop_is_up, timeout=START_TIMEOUT_S, what="start-up of sim and executor"
            )
            time.sleep(WARM_UP_S)  # discovery and the first episode, then measure
            cpu_before = cpu_seconds(executor.pid)
            wall = probe.measure(duration)
            cpu = cpu_seconds(executor.pid) - cpu_before
            processes.check_alive()
        finally:
            processes.stop(["executor-realtime", "sim-realtime"])
        latency = probe.result(rate)
    return {
        "rate_hz": rate,
        "seconds": wall,
        "steps": latency.steps,
        "latency_median_ms": latency.latency_median_ms,
        "latency_p99_ms": latency.latency_p99_ms,
        "latency_max_ms": latency.latency_max_ms,
        "missed_periods": latency.missed_periods,
        "executor_cpu_percent": 100.0 * cpu / wall,
    }


def measure(args: argparse.Namespace) -> dict[str, Any]:
    """Both measurements in a scratch folder; the result as plain data."""
    install = args.install or default_install()
    domain = args.domain if args.domain is not None else 200 + (os.getpid() + 15) % 30  # see ebn demo
    with tempfile.TemporaryDirectory(prefix="ebn-bench-ros-") as temporary:
        folder = Path(temporary)
        network = args.network or default_network(folder)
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
    return {
        "lockstep": lockstep,
        "realtime": realtime,
        "status_topic": args.status,
        "priority": args.priority,
    }


def print_table(result: dict[str, Any]) -> None:
    """The measurements beside the targets."""
    lockstep, realtime = result["lockstep"], result["realtime"]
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


def run(args: argparse.Namespace) -> int:
    """Run both measurements and print them beside the targets (or as JSON)."""
    if args.duration <= 0 or args.rate <= 0 or args.episodes < 1:
        print("ebn bench ros: --duration, --rate and --episodes must be positive", file=sys.stderr)
        return 2
    try:
        result = measure(args)
    except ProcessError as error:
        print(f"ebn bench ros: {error}", file=sys.stderr)
        return 1
    if args.json:
        print(json.dumps(result, indent=2))
    else:
        print_table(result)
    return 0
