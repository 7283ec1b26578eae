"""``ebn bench ros``: the loop's speed across processes over DDS, beside a bare rclpy node.

1. Lockstep: sim + executor, each in its own process, run experiment 1's test situations as fast
   as they can; steps per second = steps / the sim's wall time of the episodes.
2. Answer latency (:mod:`ebn_ros.answer_latency`): this process publishes percept sets at 50, 200
   and 1000 Hz and times the /cmd_vel answering each, counted from the very first set of a freshly
   started answerer: the bare baseline node (:mod:`ebn_ros.programs.answer_baseline`) and the
   executor node side by side, their sets taking turns half a period apart, each spinning rclpy's
   SingleThreadedExecutor and its EventsExecutor (``--status``: the executor publishes /ebn/status
   after every tick, as its config file has it). Reported for both: median, p99, max latency, late
   answers (> one period), sets never answered, the first set's latency, and the ratios
   executor / bare.

Targets (issue 11): executor p99 <= 1.5 x the bare node's p99 at 50 and 200 Hz, no set unanswered,
the first answer within one period; at 1 kHz the figures are reported. Lockstep >= 500 steps/s.
The machine is shared: only the ratios, measured under the same load, are targets.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
from pathlib import Path
from typing import Any

from ebn_core.io.processes import NodeProcesses, ProcessError, default_install
from ebn_ros.answer_latency import EXECUTORS, RoundResult, answer_rounds, compare
from ebn_ros.programs.nodes import cpu_seconds, default_network, executor_params, sim_params

TARGET_STEPS_PER_SECOND = 500.0
TARGET_P99_RATIO = 1.5
TARGET_RATES_HZ = (50.0, 200.0)  # where the ratio is a target; 1 kHz is reported
LOCKSTEP_TIMEOUT_S = 300.0


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``ebn bench ros``."""
    parser.add_argument("--duration", type=float, default=15.0, help="seconds of each answer round (15)")
    parser.add_argument("--rates", default="50,200,1000", help="percept rates in Hz (default 50,200,1000)")
    parser.add_argument("--rounds", type=int, default=1, help="rounds per rate and executor (default 1)")
    parser.add_argument(
        "--executors", default=",".join(EXECUTORS), help="rclpy executors to measure (default single,events)"
    )
    parser.add_argument(
        "--episodes", type=int, default=100, help="exp1 test situations of the lockstep run (100)"
    )
    parser.add_argument(
        "--network", type=Path, default=None, help="network file (default: learned from 60 demos)"
    )
    parser.add_argument(
        "--status", action="store_true", help="the executor publishes /ebn/status after every tick too"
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


def _numbers(text: str) -> list[float]:
    return [float(part) for part in text.split(",") if part.strip()]


def measure(args: argparse.Namespace) -> dict[str, Any]:
    """Both measurements in a scratch folder; the result as plain data."""
    install = args.install or default_install()
    domain = args.domain if args.domain is not None else 200 + (os.getpid() + 15) % 30  # see ebn demo
    executors = [name for name in args.executors.split(",") if name]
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

            def report(result: RoundResult) -> None:
                if not args.json:
                    print(
                        f"  {result.answerer:<8} {result.executor:<6} {result.rate_hz:>6g} Hz: "
                        f"p99 {result.latency_p99_ms:.2f} ms, unanswered {result.unanswered}",
                        file=sys.stderr,
                    )

            if not args.json:
                print(f"answer latency: {args.duration:g} s per round ...", file=sys.stderr)
            rounds = answer_rounds(
                processes,
                network,
                rates=_numbers(args.rates),
                duration=args.duration,
                rounds=args.rounds,
                executors=executors,
                report=report,
                executor_params={"status": args.status},
            )
    return {
        "lockstep": lockstep,
        "answer": compare(rounds),
        "rounds": [result.to_json() for result in rounds],
        "targets": {
            "p99_ratio": TARGET_P99_RATIO,
            "p99_ratio_at_hz": list(TARGET_RATES_HZ),
            "unanswered": 0,
            "first_answer_within_period": True,
            "lockstep_steps_per_second": TARGET_STEPS_PER_SECOND,
        },
        "status_topic": args.status,
    }


def verdicts(row: dict[str, Any]) -> dict[str, bool | None]:
    """Which targets one rate's row meets (None: not a target at that rate)."""
    executor, ratio = row["executor"], row["ratios"]["latency_p99_ms"]
    period_ms = 1000.0 / row["rate_hz"]
    first = executor["first_answer_ms"]
    return {
        "p99_ratio": (ratio is not None and ratio <= TARGET_P99_RATIO)
        if row["rate_hz"] in TARGET_RATES_HZ
        else None,
        "unanswered": executor["unanswered"] == 0,
        "first_answer": first is not None and first <= period_ms,
    }


def print_table(result: dict[str, Any]) -> None:
    """The measurements beside the baseline and the targets."""
    lockstep = result["lockstep"]
    steps_ok = lockstep["steps_per_second"] >= TARGET_STEPS_PER_SECOND
    print(
        f"lockstep (sim + executor): {lockstep['steps_per_second']:.0f} steps/s "
        f"(target >= {TARGET_STEPS_PER_SECOND:.0f}: {'ok' if steps_ok else 'MISSED'}), "
        f"{lockstep['steps']} steps in {lockstep['episodes']} episodes, "
        f"{lockstep['cpu_ms_per_step']:.2f} CPU ms per step"
    )
    print("answer latency from the first percept set (ms; late: > one period):")
    print(
        f"{'Hz':>6} {'rclpy':<7} {'answerer':<9} {'median':>7} {'p99':>7} {'max':>8} {'late':>5} "
        f"{'unans.':>6} {'first':>7}   p99 ratio"
    )

    def mark(ok: bool | None) -> str:
        return "" if ok is None else (" ok" if ok else " MISSED")

    for row in result["answer"]:
        checks = verdicts(row)
        for answerer in ("bare", "executor"):
            cell = row[answerer]
            first = "never" if cell["first_answer_ms"] is None else f"{cell['first_answer_ms']:.2f}"
            tail = ""
            if answerer == "executor":
                ratio = row["ratios"]["latency_p99_ms"]
                tail = f"   {ratio:.2f}x{mark(checks['p99_ratio'])}" if ratio is not None else "   -"
                tail += f"; unanswered{mark(checks['unanswered'])}, first{mark(checks['first_answer'])}"
            print(
                f"{row['rate_hz']:>6g} {row['rclpy_executor']:<7} {answerer:<9} "
                f"{cell['latency_median_ms']:>7.2f} {cell['latency_p99_ms']:>7.2f} "
                f"{cell['latency_max_ms']:>8.2f} "
                f"{cell['late']:>5} {cell['unanswered']:>6} {first:>7}{tail}"
            )


def _usage(message: str) -> int:
    print(f"ebn bench ros: {message}", file=sys.stderr)
    return 2


def run(args: argparse.Namespace) -> int:
    """Run both measurements and print them beside the baseline and targets (or as JSON)."""
    try:
        rates = _numbers(args.rates)
    except ValueError:
        return _usage(f"--rates must be numbers separated by commas, not {args.rates!r}")
    unknown = [name for name in args.executors.split(",") if name and name not in EXECUTORS]
    if args.duration <= 0 or args.episodes < 1 or args.rounds < 1 or not rates or min(rates) <= 0:
        return _usage("--duration, --rates, --rounds and --episodes must be positive")
    if unknown:
        return _usage(f"--executors: {', '.join(unknown)} (choose from {', '.join(EXECUTORS)})")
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
