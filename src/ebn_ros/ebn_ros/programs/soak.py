"""The soak run: sim + executor in real time for minutes, watched for missed periods, latency and leaks.

    scripts/soak [--minutes 10] [--rate 50] [--network NET.yaml] [--json]

The sim steps experiment 1's test situations one after another in real time at ``--rate`` Hz and
the executor runs the network at the same control rate, each in its own process. The latency
probe (:mod:`ebn_ros.latency`, the one ``ebn bench ros`` uses too) counts, per step:

- latency: receive time of the /cmd_vel carrying the step's stamp minus that of the step's /ball;
- missed control periods: steps answered later than one period or never; beside them the sim's
  late ticks (a gap between two /ball messages longer than two periods: the machine's scheduling);
- resident memory (VmRSS) of the executor and the sim, sampled every few seconds; the growth is the
  last sample minus the first one taken after the warm-up;
- the machine's own stalls: a bystander process that only sleeps 5 ms at a time counts how often it
  woke more than one period late (other work, or a hypervisor taking the CPU). No loop can keep its
  period through those, so they are reported beside the missed periods.

Targets (issue 7): no missed period, latency p99 <= 5 ms, executor RSS growth <= 5 MiB.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from ebn_core.io.processes import NodeProcess, NodeProcesses, ProcessError, default_install
from ebn_ros.latency import LatencyProbe, LatencyResult
from ebn_ros.programs.nodes import cpu_seconds, default_network, executor_params, rss_mib, sim_params

TARGET_P99_MS = 5.0
TARGET_RSS_GROWTH_MIB = 5.0
WARM_UP_S = 5.0
MEMORY_SAMPLE_S = 5.0
START_TIMEOUT_S = 30.0


@dataclass
class SoakResult:
    """What the soak run measured."""

    rate_hz: float
    seconds: float
    steps: int
    latency_median_ms: float
    latency_p99_ms: float
    latency_max_ms: float
    late_answers: int  # answered later than one control period
    unanswered: int
    late_sim_ticks: int  # gaps between /ball messages longer than two periods
    executor_rss_start_mib: float
    executor_rss_end_mib: float
    executor_rss_max_mib: float
    sim_rss_growth_mib: float
    executor_cpu_percent: float

    load_average: tuple[float, float]  # 1-minute load average at the start and at the end
    machine_stalls: int  # a separate idle process's 5 ms sleeps that overslept by more than a period
    machine_stall_max_ms: float

    @property
    def missed_periods(self) -> int:
        """Control periods the executor did not keep: answers later than a period, or none.

        The sim's own late ticks are reported beside it: they are the machine's scheduling of the
        sim process, not the control loop.
        """
        return self.late_answers + self.unanswered

    @property
    def executor_rss_growth_mib(self) -> float:
        """Resident memory gained by the executor after the warm-up."""
        return self.executor_rss_end_mib - self.executor_rss_start_mib

    def held(self) -> bool:
        """All three targets met."""
        return (
            self.missed_periods == 0
            and self.latency_p99_ms <= TARGET_P99_MS
            and self.executor_rss_growth_mib <= TARGET_RSS_GROWTH_MIB
        )

    def to_json(self) -> dict[str, Any]:
        """The result as plain data, derived numbers included."""
        data = asdict(self)
        data["missed_periods"] = self.missed_periods
        data["executor_rss_growth_mib"] = self.executor_rss_growth_mib
        data["held"] = self.held()
        return data


def _renice(pid: int, nice: int) -> None:
    """Give every thread of a process the nice value (Linux: nice is per thread, and the DDS
    middleware receives and sends in threads of its own)."""
    for task in Path(f"/proc/{pid}/task").iterdir():
        os.setpriority(os.PRIO_PROCESS, int(task.name), nice)


# A bystander process that only sleeps 5 ms at a time: how often does the machine itself (other work,
# the hypervisor taking the CPU) fail to run a ready process within one control period?
_STALL_METER = """
import json, sys, time
period, end = float(sys.argv[1]), time.monotonic() + float(sys.argv[2])
stalls, worst = 0, 0.0
while time.monotonic() < end:
    begin = time.perf_counter()
    time.sleep(0.005)
    late = time.perf_counter() - begin - 0.005
    worst = max(worst, late)
    stalls += late > period
print(json.dumps({"stalls": stalls, "max_ms": 1000.0 * worst}))
"""


def _start_stall_meter(period: float, seconds: float) -> subprocess.Popen[str]:
    return subprocess.Popen(
        [sys.executable, "-c", _STALL_METER, str(period), str(seconds)], stdout=subprocess.PIPE, text=True
    )


def _read_stall_meter(meter: subprocess.Popen[str]) -> tuple[int, float]:
    try:
        output, _ = meter.communicate(timeout=10)
        data = json.loads(output)
        return int(data["stalls"]), float(data["max_ms"])
    except (subprocess.TimeoutExpired, ValueError, KeyError):
        meter.kill()
        return -1, float("nan")


@dataclass
class _Run:
    """The soak's processes and what is sampled of them while it measures."""

    executor: NodeProcess
    sim: NodeProcess
    executor_samples: list[float] = field(default_factory=list)
    sim_samples: list[float] = field(default_factory=list)

    def sample_memory(self) -> None:
        self.executor_samples.append(rss_mib(self.executor.pid))
        self.sim_samples.append(rss_mib(self.sim.pid))


def _start_loop(
    processes: NodeProcesses, network: Path, *, rate: float, seconds: float, nice: int
) -> _Run:
    """Start executor and real-time sim (given ``nice`` with this process)."""
    executor = processes.start(
        "ebn_exec_node", "executor", "executor-soak", executor_params(network, status=True, rate=rate)
    )
    # enough situations for the run: episodes take ~36 steps, hardly ever fewer than 5
    episodes = int(rate * (seconds + 60.0) / 5.0) + 100
    sim = processes.start(
        "ebn_sim_node", "sim", "sim-soak", sim_params(episodes=episodes, realtime_rate=rate)
    )
    if nice:
        for pid in (executor.pid, sim.pid, os.getpid()):
            _renice(pid, nice)
    return _Run(executor=executor, sim=sim)


def _measure(
    processes: NodeProcesses, probe: LatencyProbe, run: _Run, *, seconds: float, progress: bool
) -> tuple[float, float]:
    """Open the probe's window for ``seconds``, sampling memory and checking the processes every few
    seconds; the wall time and the executor's CPU seconds of the window."""
    cpu_before = cpu_seconds(run.executor.pid)
    started = time.monotonic()
    probe.start()
    next_sample = started
    while (elapsed := time.monotonic() - started) < seconds:
        if time.monotonic() >= next_sample:
            run.sample_memory()
            next_sample += MEMORY_SAMPLE_S
            processes.check_alive()
            if progress:
                print(
                    f"\rsoak: {elapsed:5.0f} / {seconds:.0f} s, {probe.steps_seen()} steps, "
                    f"executor {run.executor_samples[-1]:.1f} MiB",
                    end="" if sys.stderr.isatty() else "\n",
                    file=sys.stderr,
                    flush=True,
                )
        time.sleep(0.2)
    probe.stop()
    wall = time.monotonic() - started
    run.sample_memory()
    if progress:
        print(file=sys.stderr)
    return wall, cpu_seconds(run.executor.pid) - cpu_before


def run_soak(
    processes: NodeProcesses,
    network: Path,
    *,
    rate: float,
    seconds: float,
    progress: bool = False,
    nice: int = 0,
) -> SoakResult:
    """Run sim + executor in real time for ``seconds`` after a warm-up and measure (module doc).

    ``nice`` (below 0 needs root) is given to the sim, the executor and this process: on a busy
    machine a controller's processes get the CPU first, as a robot's would.
    """
    with LatencyProbe(int(processes.env["ROS_DOMAIN_ID"]), name="ebn_soak") as probe:
        try:
            run = _start_loop(processes, network, rate=rate, seconds=seconds, nice=nice)
            processes.wait_for(
                probe.loop_is_up, timeout=START_TIMEOUT_S, what="start-up of sim and executor"
            )
            time.sleep(WARM_UP_S)  # discovery, the first episodes, the engine's first ticks
            load_before = os.getloadavg()[0]
            meter = _start_stall_meter(1.0 / rate, seconds)
            wall, cpu = _measure(processes, probe, run, seconds=seconds, progress=progress)
            load = (load_before, os.getloadavg()[0])
            stalls = _read_stall_meter(meter)
        finally:
            processes.stop(["executor-soak", "sim-soak"])
        latency = probe.result(rate)
    return _summarise(latency, wall, run, cpu, load, stalls)


def _summarise(
    latency: LatencyResult,
    wall: float,
    run: _Run,
    cpu: float,
    load: tuple[float, float],
    stalls: tuple[int, float],
) -> SoakResult:
    return SoakResult(
        rate_hz=latency.rate_hz,
        seconds=wall,
        steps=latency.steps,
        latency_median_ms=latency.latency_median_ms,
        latency_p99_ms=latency.latency_p99_ms,
        latency_max_ms=latency.latency_max_ms,
        late_answers=latency.late_answers,
        unanswered=latency.unanswered,
        late_sim_ticks=latency.late_sim_ticks,
        executor_rss_start_mib=run.executor_samples[0],
        executor_rss_end_mib=run.executor_samples[-1],
        executor_rss_max_mib=max(run.executor_samples),
        sim_rss_growth_mib=run.sim_samples[-1] - run.sim_samples[0],
        executor_cpu_percent=100.0 * cpu / wall,
        load_average=load,
        machine_stalls=stalls[0],
        machine_stall_max_ms=stalls[1],
    )


def print_result(result: SoakResult) -> None:
    """The result table beside the targets."""

    def mark(ok: bool) -> str:
        return "ok" if ok else "MISSED"

    rows = [
        ("steps measured", f"{result.steps}", f"{result.seconds:.0f} s at {result.rate_hz:g} Hz"),
        ("missed control periods", f"{result.missed_periods}", f"0 {mark(result.missed_periods == 0)}"),
        ("  answered late / never", f"{result.late_answers} / {result.unanswered}", ""),
        ("  sim ticks late (> 2 periods)", f"{result.late_sim_ticks}", ""),
        ("latency median (ms)", f"{result.latency_median_ms:.2f}", ""),
        (
            "latency p99 (ms)",
            f"{result.latency_p99_ms:.2f}",
            f"<= {TARGET_P99_MS:g} {mark(result.latency_p99_ms <= TARGET_P99_MS)}",
        ),
        ("latency max (ms)", f"{result.latency_max_ms:.2f}", ""),
        (
            "executor RSS growth (MiB)",
            f"{result.executor_rss_growth_mib:+.2f}",
            f"<= {TARGET_RSS_GROWTH_MIB:g} {mark(result.executor_rss_growth_mib <= TARGET_RSS_GROWTH_MIB)}",
        ),
        ("  executor RSS start / end / max (MiB)",
         f"{result.executor_rss_start_mib:.1f} / {result.executor_rss_end_mib:.1f} / "
         f"{result.executor_rss_max_mib:.1f}", ""),
        ("sim RSS growth (MiB)", f"{result.sim_rss_growth_mib:+.2f}", ""),
        ("executor CPU (% of one core)", f"{result.executor_cpu_percent:.1f}", ""),
        ("machine load (1 min) start / end", "{:.2f} / {:.2f}".format(*result.load_average), ""),
        (
            "machine stalls > 1 period (idle bystander)",
            f"{result.machine_stalls} (max {result.machine_stall_max_ms:.0f} ms)",
            "",
        ),
    ]
    for name, value, target in rows:
        print(f"{name:<40} {value:>22}  {target}")


def main(argv: list[str] | None = None) -> int:
    """``scripts/soak``: run and print; exit 0 when every target held, 1 if not, 2 on an error."""
    parser = argparse.ArgumentParser(prog="soak", description=__doc__.splitlines()[0])
    parser.add_argument("--minutes", type=float, default=10.0, help="measured minutes (default 10)")
    parser.add_argument("--rate", type=float, default=50.0, help="steps and control rate in Hz (default 50)")
    parser.add_argument("--network", type=Path, default=None, help="network file (default: learned from 60)")
    parser.add_argument("--install", type=Path, default=None, help="colcon install folder (ros2_ws/install)")
    parser.add_argument("--domain", type=int, default=None, help="ROS_DOMAIN_ID (default: from the pid)")
    parser.add_argument(
        "--nice", type=int, default=0, help="nice value of sim, executor and the probe (< 0 needs root)"
    )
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
                    processes,
                    network,
                    rate=args.rate,
                    seconds=60.0 * args.minutes,
                    progress=not args.json,
                    nice=args.nice,
                )
        except (ProcessError, PermissionError) as error:
            print(f"soak: {error}", file=sys.stderr)
            return 2
    if args.json:
        print(json.dumps(result.to_json(), indent=2))
    else:
        print_result(result)
    return 0 if result.held() else 1


if __name__ == "__main__":
    sys.exit(main())
