"""The soak run: the executor in real time for minutes beside the bare answer node, watched for
latency, dropped percept sets and leaks.

    scripts/soak [--minutes 10] [--rate 50] [--network NET.yaml] [--json]

Two answerers run side by side for the whole run, each in its own process: the executor node
(the network, /ebn/status after every tick, as ``config/executor.yaml`` has it) on /ball +
/obstacles -> /cmd_vel, and the bare baseline (:mod:`ebn_ros.programs.answer_baseline`: the same
node runtime, QoS and pairing, answering with a zero command) on /bare/ball + /bare/obstacles ->
/bare/cmd_vel. This process (:class:`ebn_ros.answer_latency.PerceptFeeder`) feeds each of them
percept sets at ``--rate`` Hz, the two streams taking turns half a period apart: the shortest
possible alternating rounds, so both answerers meet the same moments of the machine's load, and
counted from the very first set each answerer gets. Per answerer: median, p99 and max latency
(the /cmd_vel's receive time minus the set's send time), late answers (> one period), sets never
answered, the first set's latency; the executor's resident memory (VmRSS) every few seconds, its
growth = the last sample minus the first one after the warm-up.

Targets (issues 7 and 11): the executor's p99 <= 1.5 x the bare node's p99 of the same run, no
percept set unanswered, the first answer within one period, executor RSS growth <= 5 MiB; and, as
a guard, its median <= 1.5 x the bare node's (on a busy machine both p99s are the machine's stalls:
an executor 2 ms a set slower passed the p99 ratio at load 9 with 1.33x, the median ratio was 2.9x).
The machine is shared: the bare node's figures, measured under the same load, are the yardstick, so
no load excuses a miss.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any, Final

import numpy as np

from ebn_core.io.processes import NodeProcess, NodeProcesses, ProcessError, default_install
from ebn_ros.answer_latency import BARE_LANE, PerceptFeeder, RoundResult, round_of, start_answerer
from ebn_ros.programs.nodes import cpu_seconds, default_network, rss_mib

TARGET_P99_RATIO: Final = 1.5
# A guard beside the target: on a busy machine both p99s are the machine's stalls, and an executor
# slower by a few milliseconds a set shows in the median long before it does in the p99.
TARGET_MEDIAN_RATIO: Final = 1.5
TARGET_RSS_GROWTH_MIB: Final = 5.0
WARM_UP_S: Final = 5.0  # memory growth is counted from the first sample after this
MEMORY_SAMPLE_S: Final = 5.0
EXECUTOR_LANE: Final = ""


@dataclass
class SoakResult:
    """What the soak run measured: the executor and the bare node over the same seconds."""

    rate_hz: float
    seconds: float
    executor: RoundResult
    bare: RoundResult
    executor_rss_start_mib: float
    executor_rss_end_mib: float
    executor_rss_max_mib: float
    executor_cpu_percent: float
    bare_cpu_percent: float
    load_average: tuple[float, float]  # 1-minute load average at the start and at the end

    @property
    def p99_ratio(self) -> float:
        """Executor p99 / bare p99."""
        return self.executor.latency_p99_ms / self.bare.latency_p99_ms

    @property
    def median_ratio(self) -> float:
        """Executor median / bare median."""
        return self.executor.latency_median_ms / self.bare.latency_median_ms

    @property
    def executor_rss_growth_mib(self) -> float:
        """Resident memory gained by the executor after the warm-up."""
        return self.executor_rss_end_mib - self.executor_rss_start_mib

    def first_answer_in_time(self) -> bool:
        """The executor's first set was answered within one period."""
        first = self.executor.first_answer_ms
        return first is not None and first <= 1000.0 / self.rate_hz

    def checks(self) -> dict[str, bool]:
        """Each target: met or not."""
        return {
            "p99_ratio": self.p99_ratio <= TARGET_P99_RATIO,
            "median_ratio": self.median_ratio <= TARGET_MEDIAN_RATIO,
            "unanswered": self.executor.unanswered == 0,
            "first_answer": self.first_answer_in_time(),
            "rss_growth": self.executor_rss_growth_mib <= TARGET_RSS_GROWTH_MIB,
        }

    def held(self) -> bool:
        """Every target met."""
        return all(self.checks().values())

    def to_json(self) -> dict[str, Any]:
        """The result as plain data, derived numbers included."""
        data = asdict(self)
        data["p99_ratio"] = round(self.p99_ratio, 3)
        data["median_ratio"] = round(self.median_ratio, 3)
        data["executor_rss_growth_mib"] = self.executor_rss_growth_mib
        data["checks"] = self.checks()
        data["held"] = self.held()
        data["targets"] = {
            "p99_ratio": TARGET_P99_RATIO,
            "median_ratio": TARGET_MEDIAN_RATIO,
            "rss_growth_mib": TARGET_RSS_GROWTH_MIB,
        }
        return data


def _start(
    processes: NodeProcesses, network: Path, rate: float, executor_params: dict[str, Any] | None
) -> tuple[NodeProcess, NodeProcess]:
    params = {"status": True, **(executor_params or {})}
    executor = start_answerer(
        processes, "executor", "events", network, rate, "executor-soak", lane=EXECUTOR_LANE, params=params
    )
    bare = start_answerer(processes, "bare", "events", network, rate, "bare-soak", lane=BARE_LANE)
    return executor, bare


def run_soak(
    processes: NodeProcesses,
    network: Path,
    *,
    rate: float,
    seconds: float,
    progress: bool = False,
    executor_params: dict[str, Any] | None = None,
) -> SoakResult:
    """Run the executor and the bare node side by side for ``seconds`` (module doc) and measure.

    ``executor_params`` are added to the executor's parameters (``status`` is true unless given).
    """
    samples: list[tuple[float, float]] = []  # (elapsed s, executor VmRSS MiB)
    with PerceptFeeder(int(processes.env["ROS_DOMAIN_ID"]), lanes=(EXECUTOR_LANE, BARE_LANE)) as source:
        executor, bare = _start(processes, network, rate, executor_params)
        try:
            source.wait_for(executor, EXECUTOR_LANE)
            source.wait_for(bare, BARE_LANE)
            load_before = os.getloadavg()[0]
            cpu_before = (cpu_seconds(executor.pid), cpu_seconds(bare.pid))
            next_sample = 0.0

            def tick(elapsed: float) -> None:
                nonlocal next_sample
                if elapsed < next_sample:
                    return
                next_sample += MEMORY_SAMPLE_S
                processes.check_alive()
                samples.append((elapsed, rss_mib(executor.pid)))
                if progress:
                    print(
                        f"\rsoak: {elapsed:5.0f} / {seconds:.0f} s, executor {samples[-1][1]:.1f} MiB",
                        end="" if sys.stderr.isatty() else "\n",
                        file=sys.stderr,
                        flush=True,
                    )

            began = time.monotonic()
            lanes = source.run_interleaved(rate, seconds, tick=tick)
            wall = time.monotonic() - began
            processes.check_alive()
            samples.append((wall, rss_mib(executor.pid)))
            cpu = (cpu_seconds(executor.pid) - cpu_before[0], cpu_seconds(bare.pid) - cpu_before[1])
            load = (load_before, os.getloadavg()[0])
        finally:
            processes.stop(["executor-soak", "bare-soak"])
    if progress:
        print(file=sys.stderr)
    after = [mib for at, mib in samples if at >= WARM_UP_S] or [samples[-1][1]]
    return SoakResult(
        rate_hz=rate,
        seconds=wall,
        executor=round_of(*lanes[EXECUTOR_LANE], rate, answerer="executor", executor="events"),
        bare=round_of(*lanes[BARE_LANE], rate, answerer="bare", executor="events"),
        executor_rss_start_mib=after[0],
        executor_rss_end_mib=after[-1],
        executor_rss_max_mib=float(np.max([mib for _, mib in samples])),
        executor_cpu_percent=100.0 * cpu[0] / wall,
        bare_cpu_percent=100.0 * cpu[1] / wall,
        load_average=load,
    )


def print_result(result: SoakResult) -> None:
    """The executor beside the bare node and the targets."""

    def mark(ok: bool) -> str:
        return "ok" if ok else "MISSED"

    checks = result.checks()
    print(f"{result.seconds:.0f} s at {result.rate_hz:g} Hz, the executor and the bare node side by side")
    print(f"{'':<28} {'bare':>12} {'executor':>12}  target")
    executor, bare = result.executor, result.bare

    def first(cell: RoundResult) -> str:
        return "never" if cell.first_answer_ms is None else f"{cell.first_answer_ms:.2f}"

    rows = [
        ("percept sets", f"{bare.sets}", f"{executor.sets}", ""),
        (
            "latency median (ms)",
            f"{bare.latency_median_ms:.2f}",
            f"{executor.latency_median_ms:.2f}",
            f"ratio {result.median_ratio:.2f}x <= {TARGET_MEDIAN_RATIO:g}x {mark(checks['median_ratio'])}",
        ),
        (
            "latency p99 (ms)",
            f"{bare.latency_p99_ms:.2f}",
            f"{executor.latency_p99_ms:.2f}",
            f"ratio {result.p99_ratio:.2f}x <= {TARGET_P99_RATIO:g}x {mark(checks['p99_ratio'])}",
        ),
        ("latency max (ms)", f"{bare.latency_max_ms:.2f}", f"{executor.latency_max_ms:.2f}", ""),
        ("late (> one period)", f"{bare.late}", f"{executor.late}", ""),
        ("never answered", f"{bare.unanswered}", f"{executor.unanswered}", f"0 {mark(checks['unanswered'])}"),
        (
            "first answer (ms)",
            first(bare),
            first(executor),
            f"<= {1000.0 / result.rate_hz:g} {mark(checks['first_answer'])}",
        ),
        ("CPU (% of one core)", f"{result.bare_cpu_percent:.1f}", f"{result.executor_cpu_percent:.1f}", ""),
    ]
    for name, left, right, target in rows:
        print(f"{name:<28} {left:>12} {right:>12}  {target}")
    print(
        f"executor RSS growth {result.executor_rss_growth_mib:+.2f} MiB "
        f"(start / end / max {result.executor_rss_start_mib:.1f} / {result.executor_rss_end_mib:.1f} / "
        f"{result.executor_rss_max_mib:.1f}), target <= {TARGET_RSS_GROWTH_MIB:g} "
        f"{mark(checks['rss_growth'])}"
    )
    print("machine load (1 min) start / end: {:.2f} / {:.2f}".format(*result.load_average))


def main(argv: list[str] | None = None) -> int:
    """``scripts/soak``: run and print; exit 0 when every target held, 1 if not, 2 on an error."""
    parser = argparse.ArgumentParser(prog="soak", description=__doc__.splitlines()[0])
    parser.add_argument("--minutes", type=float, default=10.0, help="measured minutes (default 10)")
    parser.add_argument("--rate", type=float, default=50.0, help="percept sets per second (default 50)")
    parser.add_argument("--network", type=Path, default=None, help="network file (default: learned from 60)")
    parser.add_argument("--install", type=Path, default=None, help="colcon install folder (ros2_ws/install)")
    parser.add_argument("--domain", type=int, default=None, help="ROS_DOMAIN_ID (default: from the pid)")
    parser.add_argument("--json", action="store_true", help="print the result as JSON")
    args = parser.parse_args(argv)
    if args.minutes <= 0 or args.rate <= 0:
        print("soak: --minutes and --rate must be positive", file=sys.stderr)
        return 2
    domain = args.domain if args.domain is not None else 100 + (os.getpid() + 25) % 100
    with tempfile.TemporaryDirectory(prefix="ebn-soak-") as temporary:
        folder = Path(temporary)
        try:
            network = args.network or default_network(folder)
            install = args.install or default_install()
            with NodeProcesses(install, folder / "logs", domain=domain) as processes:
                result = run_soak(
                    processes, network, rate=args.rate, seconds=60.0 * args.minutes, progress=not args.json
                )
        except ProcessError as error:
            print(f"soak: {error}", file=sys.stderr)
            return 2
    if args.json:
        print(json.dumps(result.to_json(), indent=2))
    else:
        print_result(result)
    return 0 if result.held() else 1


if __name__ == "__main__":
    sys.exit(main())
