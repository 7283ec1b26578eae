"""The soak run: sim + executor in real time for minutes, watched for missed periods, latency and leaks.

    scripts/soak [--minutes 10] [--rate 50] [--network NET.yaml] [--json]

The sim steps experiment 1's test situations one after another in real time at ``--rate`` Hz and
the executor runs the network at the same control rate, each in its own process. This process
listens to /ball and /cmd_vel and counts, per step:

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
import threading
import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ebn_core.commands.demo import DemoError, NodeProcesses, default_install
from ebn_core.io.wire import stamp_from_sec_nanosec

TARGET_P99_MS = 5.0
TARGET_RSS_GROWTH_MIB = 5.0
WARM_UP_S = 5.0
MEMORY_SAMPLE_S = 5.0


class SoakError(RuntimeError):
    """The soak run could not be made (no build, nodes that did not come up)."""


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


def rss_mib(pid: int) -> float:
    """Resident set size of a process (VmRSS) in MiB."""
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024.0
    raise SoakError(f"process {pid} reports no VmRSS")


def cpu_seconds(pid: int) -> float:
    """User + system CPU time of a process."""
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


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


def default_network(folder: Path) -> Path:
    """A go-to-ball network learned from 60 of the scripted teacher's demonstrations (seed 1)."""
    from ebn_core.ebn.network_file import save_network
    from ebn_core.learning.learner import Learner
    from ebn_core.worlds.episode import record_demonstrations

    network = Learner("go_to_ball").fit(record_demonstrations("exp1", 60, seed=1)).network
    target = folder / "go_to_ball.yaml"
    save_network(network, target)
    return target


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
    import rclpy
    from geometry_msgs.msg import PointStamped, TwistStamped
    from rclpy.context import Context
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.qos import QoSProfile, ReliabilityPolicy

    os.environ["ROS_DOMAIN_ID"] = processes.env["ROS_DOMAIN_ID"]
    os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    context = Context()
    rclpy.init(context=context)
    node = rclpy.create_node("ebn_soak", context=context)
    spin_executor = SingleThreadedExecutor(context=context)
    spin_executor.add_node(node)
    ball_times: dict[int, int] = {}
    command_times: dict[int, int] = {}
    measuring = threading.Event()

    def stamp_of(message: Any) -> int:
        return stamp_from_sec_nanosec(message.header.stamp.sec, message.header.stamp.nanosec)

    def on_ball(message: PointStamped) -> None:
        if measuring.is_set():
            ball_times.setdefault(stamp_of(message), time.perf_counter_ns())

    def on_command(message: TwistStamped) -> None:
        if measuring.is_set():
            command_times.setdefault(stamp_of(message), time.perf_counter_ns())

    qos = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
    node.create_subscription(PointStamped, "/ball", on_ball, qos)
    node.create_subscription(TwistStamped, "/cmd_vel", on_command, qos)
    spinning = True

    def spin() -> None:
        while spinning:
            spin_executor.spin_once(timeout_sec=0.01)

    spinner = threading.Thread(target=spin, daemon=True)
    spinner.start()
    executor_samples: list[float] = []
    sim_samples: list[float] = []
    try:
        executor_process = processes.start(
            "ebn_exec_node", "executor", "executor-soak", {"network_files": [str(network)], "rate": rate}
        )
        sim_process = processes.start(
            "ebn_sim_node",
            "sim",
            "sim-soak",
            {
                "experiment": "exp1",
                "split": "test",
                # enough situations for the run: episodes take ~36 steps, hardly ever fewer than 5
                "episodes": int(rate * (seconds + 60.0) / 5.0) + 100,
                "stepping": "realtime",
                "rate": rate,
                "markers": False,
            },
        )
        if nice:
            for pid in (executor_process.pid, sim_process.pid, os.getpid()):
                _renice(pid, nice)
        deadline = time.monotonic() + 30
        while node.count_publishers("/ball") == 0 or node.count_publishers("/cmd_vel") == 0:
            processes.check_alive()
            if time.monotonic() > deadline:
                raise SoakError("sim and executor did not come up within 30 s")
            time.sleep(0.05)
        time.sleep(WARM_UP_S)  # discovery, the first episodes, the engine's first ticks
        cpu_before = cpu_seconds(executor_process.pid)
        load_before = os.getloadavg()[0]
        meter = _start_stall_meter(1.0 / rate, seconds)
        started = time.monotonic()
        measuring.set()
        next_sample = started
        while (elapsed := time.monotonic() - started) < seconds:
            if time.monotonic() >= next_sample:
                executor_samples.append(rss_mib(executor_process.pid))
                sim_samples.append(rss_mib(sim_process.pid))
                next_sample += MEMORY_SAMPLE_S
                processes.check_alive()
                if progress:
                    print(
                        f"\rsoak: {elapsed:5.0f} / {seconds:.0f} s, {len(ball_times)} steps, "
                        f"executor {executor_samples[-1]:.1f} MiB",
                        end="" if sys.stderr.isatty() else "\n",
                        file=sys.stderr,
                        flush=True,
                    )
            time.sleep(0.2)
        measuring.clear()
        wall = time.monotonic() - started
        executor_samples.append(rss_mib(executor_process.pid))
        sim_samples.append(rss_mib(sim_process.pid))
        cpu = cpu_seconds(executor_process.pid) - cpu_before
        load = (load_before, os.getloadavg()[0])
        stalls = _read_stall_meter(meter)
        if progress:
            print(file=sys.stderr)
    finally:
        spinning = False
        spinner.join(timeout=2)
        node.destroy_node()
        context.try_shutdown()
        processes.stop(["executor-soak", "sim-soak"])
    return _summarise(rate, wall, ball_times, command_times, executor_samples, sim_samples, cpu, load, stalls)


def _summarise(
    rate: float,
    wall: float,
    ball_times: dict[int, int],
    command_times: dict[int, int],
    executor_samples: list[float],
    sim_samples: list[float],
    cpu: float,
    load: tuple[float, float],
    stalls: tuple[int, float],
) -> SoakResult:
    period_ns = 1e9 / rate
    stamps = sorted(ball_times)[:-1]  # the window's last step may be answered after it closed
    answered = [s for s in stamps if s in command_times]
    latencies = np.array([command_times[s] - ball_times[s] for s in answered], dtype=np.float64)
    arrivals = np.array(sorted(ball_times[s] for s in stamps), dtype=np.float64)
    gaps = np.diff(arrivals) if arrivals.size > 1 else np.zeros(0)

    def milliseconds(statistic: float) -> float:
        return float(statistic) / 1e6 if latencies.size else float("nan")

    empty = not latencies.size
    return SoakResult(
        rate_hz=rate,
        seconds=wall,
        steps=len(stamps),
        latency_median_ms=milliseconds(0.0 if empty else np.median(latencies)),
        latency_p99_ms=milliseconds(0.0 if empty else np.percentile(latencies, 99)),
        latency_max_ms=milliseconds(0.0 if empty else latencies.max()),
        late_answers=int(np.sum(latencies > period_ns)),
        unanswered=len(stamps) - len(answered),
        late_sim_ticks=int(np.sum(gaps > 2 * period_ns)),
        executor_rss_start_mib=executor_samples[0],
        executor_rss_end_mib=executor_samples[-1],
        executor_rss_max_mib=max(executor_samples),
        sim_rss_growth_mib=sim_samples[-1] - sim_samples[0],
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
        except (DemoError, SoakError, PermissionError) as error:
            print(f"soak: {error}", file=sys.stderr)
            return 2
    if args.json:
        print(json.dumps(result.to_json(), indent=2))
    else:
        print_result(result)
    return 0 if result.held() else 1


if __name__ == "__main__":
    sys.exit(main())
