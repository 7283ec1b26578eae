"""``ebn demo``: the whole loop over ROS 2, each node in its own process.

1. sim (experiment 1's training situations, lockstep) + the scripted teacher + the teach node
   record N go-to-ball demonstrations as bags;
2. the learner builds the network from those bags;
3. sim (experiment 1's test situations, lockstep) + the executor run the network;
4. it prints the network's success rate beside the scripted teacher's on the same situations,
   and writes a plot and a GIF of one episode.

This module never imports rclpy: it starts the workspace's installed executables
(``ros2_ws/install/<pkg>/lib/<pkg>/<exe>``, as ``ros2 run`` would) with
:mod:`ebn_core.io.processes` and reads what they write.
Every process it starts is stopped when it ends, on an error and on Ctrl-C or SIGTERM.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import signal
import sys
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from types import FrameType
from typing import IO, Any

import numpy as np

from ebn_core.io.processes import NodeProcesses, ProcessError, default_install


class DemoError(RuntimeError):
    """The demo cannot go on; the message says why and what to do."""


@contextlib.contextmanager
def terminate_as_interrupt() -> Iterator[None]:
    """Turn SIGTERM into KeyboardInterrupt, so cleanup in ``finally`` runs for both."""

    def handler(signum: int, frame: FrameType | None) -> None:
        del signum, frame
        raise KeyboardInterrupt

    previous = signal.signal(signal.SIGTERM, handler)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


class Progress:
    """One line of progress that rewrites itself on a terminal and prints sparingly otherwise."""

    def __init__(self, stream: IO[str] = sys.stderr, *, quiet: bool = False) -> None:
        self.stream = stream
        self.quiet = quiet
        self.tty = stream.isatty()
        self._last = ""
        self._printed_at = 0.0

    def update(self, text: str, *, final: bool = False) -> None:
        """Show ``text``; on a pipe only every few seconds and at the end of a phase."""
        if self.quiet or text == self._last:
            return
        self._last = text
        if self.tty:
            self.stream.write("\r\033[K" + text + ("\n" if final else ""))
            self.stream.flush()
        elif final or time.monotonic() - self._printed_at > 5.0:
            self.stream.write(text + "\n")
            self.stream.flush()
            self._printed_at = time.monotonic()


def fresh_directory(path: Path) -> Path:
    """``path``, or ``path-1``, ``path-2``, ... when taken: earlier results are never overwritten."""
    candidate, suffix = path, 0
    while candidate.exists():
        suffix += 1
        candidate = path.with_name(f"{path.name}-{suffix}")
    candidate.mkdir(parents=True)
    return candidate


def _wait(
    condition: Callable[[], bool],
    *,
    timeout: float,
    processes: NodeProcesses,
    show: Callable[[], None],
    what: str,
) -> None:
    try:
        processes.wait_for(condition, timeout=timeout, what=what, interval=0.1, tick=show)
    except ProcessError as error:
        raise DemoError(str(error)) from None


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``ebn demo``."""
    parser.add_argument(
        "--demonstrations", type=int, default=60, help="go-to-ball demonstrations to record (60)"
    )
    parser.add_argument("--tests", type=int, default=100, help="experiment 1 test situations to run (100)")
    parser.add_argument("--seed", type=int, default=1, help="the scripted teacher's seed (1)")
    parser.add_argument("--resources", type=int, choices=(1, 2), default=1, help="1 or 2 resources (1)")
    parser.add_argument(
        "--discretization",
        default="mdlp",
        help="mdlp (Fayyad-Irani, default), expert, or a discretization file",
    )
    parser.add_argument(
        "--out", type=Path, default=Path("out/demo"), help="results folder (a fresh one if taken)"
    )
    parser.add_argument(
        "--install", type=Path, default=None, help="the colcon install folder (ros2_ws/install)"
    )
    parser.add_argument(
        "--domain", type=int, default=None, help="ROS_DOMAIN_ID for the nodes (default: from the pid)"
    )
    parser.add_argument(
        "--timeout", type=float, default=150.0, help="seconds allowed for each ROS phase (150)"
    )
    parser.add_argument("--no-gif", action="store_true", help="skip the GIF (saves a few seconds)")
    parser.add_argument("--quiet", action="store_true", help="no progress lines")
    parser.add_argument("--json", action="store_true", help="print the results as JSON")


def _count_bags(folder: Path) -> int:
    return len(list(folder.glob("*/metadata.yaml"))) if folder.is_dir() else 0


def _count_lines(path: Path) -> int:
    if not path.exists():
        return 0
    with path.open("rb") as stream:
        return sum(1 for _ in stream)


def record_over_ros(
    processes: NodeProcesses,
    out: Path,
    *,
    count: int,
    seed: int,
    resources: int,
    timeout: float,
    progress: Progress,
) -> Path:
    """Phase 1: sim + scripted teacher + teach node record ``count`` demonstrations; the bag folder."""
    bag_root = out / "bags"
    processes.start(
        "ebn_teach_node",
        "teach",
        "teach",
        {"bag_dir": str(bag_root), "teacher_seed": seed, "resources": resources, "stepping": "lockstep"},
    )
    processes.start("ebn_teach_node", "teacher", "teacher", {"seed": seed, "resources": resources})
    simulator = processes.start(
        "ebn_sim_node",
        "sim",
        "sim-record",
        {
            "experiment": "exp1",
            "split": "train",
            "episodes": count,
            "resources": resources,
            "exit_when_done": True,
            "markers": False,
        },
    )
    folder = bag_root / "go_to_ball"
    started = time.monotonic()

    def show() -> None:
        done = _count_bags(folder)
        progress.update(
            f"[1/3] recording over ROS: {done}/{count} demonstrations ({time.monotonic() - started:.0f} s)"
        )

    _wait(
        lambda: simulator.poll() is not None and _count_bags(folder) >= count,
        timeout=timeout,
        processes=processes,
        show=show,
        what="recording",
    )
    progress.update(
        f"[1/3] recorded {count} demonstrations in {time.monotonic() - started:.1f} s -> {folder}", final=True
    )
    processes.stop(["teach", "teacher", "sim-record"])
    return folder


def learn_network(
    folder: Path, out: Path, *, resources: int, discretization: str, progress: Progress
) -> Path:
    """Phase 2: learn the go-to-ball network from the recorded bags; the network file."""
    from ebn_core.ebn.network_file import save_network
    from ebn_core.io.bag_folders import load_demonstrations
    from ebn_core.learning.learner import Learner
    from ebn_core.skills.bag_source import demonstration_reader

    started = time.monotonic()
    progress.update("[2/3] learning the network ...")
    read = demonstration_reader()  # the paper's world, through its shipped go_to_ball.yaml
    demonstrations, skipped = load_demonstrations([str(folder)], skill="go_to_ball", read=read)
    if not demonstrations:
        reasons = "; ".join(f"{path}: {reason}" for path, reason in skipped[:3])
        raise DemoError(f"no usable demonstration in {folder} ({reasons})")
    result = Learner("go_to_ball", discretization=discretization, resources=resources).fit(demonstrations)
    path = out / "go_to_ball.yaml"
    save_network(result.network, path)
    progress.update(
        f"[2/3] learned {len(result.network.modules)} modules over "
        f"{len(result.network.propositions)} propositions from {len(demonstrations)} demonstrations "
        f"in {time.monotonic() - started:.1f} s -> {path}"
        + (f" ({len(skipped)} bag(s) skipped)" if skipped else ""),
        final=True,
    )
    return path


def execute_over_ros(
    processes: NodeProcesses,
    network: Path,
    out: Path,
    *,
    tests: int,
    resources: int,
    timeout: float,
    progress: Progress,
) -> list[dict[str, Any]]:
    """Phase 3: sim + executor run the network on experiment 1's test situations; one record each."""
    results = out / "episodes.jsonl"
    processes.start(
        "ebn_exec_node", "executor", "executor", {"network_files": [str(network)], "status": False}
    )
    simulator = processes.start(
        "ebn_sim_node",
        "sim",
        "sim-execute",
        {
            "experiment": "exp1",
            "split": "test",
            "episodes": tests,
            "resources": resources,
            "exit_when_done": True,
            "markers": False,
            "results_file": str(results),
        },
    )
    started = time.monotonic()

    def show() -> None:
        progress.update(
            f"[3/3] executing over ROS: {_count_lines(results)}/{tests} test situations "
            f"({time.monotonic() - started:.0f} s)"
        )

    _wait(
        lambda: simulator.poll() is not None,
        timeout=timeout,
        processes=processes,
        show=show,
        what="execution",
    )
    records = [json.loads(line) for line in results.read_text().splitlines()] if results.exists() else []
    if len(records) != tests:
        raise DemoError(
            f"the sim finished {len(records)} of {tests} test situations (logs in {processes.log_dir})"
        )
    progress.update(
        f"[3/3] executed {tests} test situations in {time.monotonic() - started:.1f} s", final=True
    )
    processes.stop(["executor", "sim-execute"])
    return records


def teacher_on_tests(tests: int, seed: int, resources: int) -> list[bool]:
    """The scripted teacher's successes on the same test situations (in this process)."""
    from ebn_core.worlds.episode import run_episode
    from ebn_core.worlds.scenarios import situations
    from ebn_core.worlds.teacher import Teacher, teacher_seed

    outcomes = []
    for situation in situations("exp1", "test", count=tests):
        teacher = Teacher(
            seed=teacher_seed(seed, situation.index), skill=situation.skill, resources=resources
        )
        outcomes.append(run_episode(situation, teacher, resources=resources).succeeded)
    return outcomes


def demonstration_of(record: dict[str, Any]) -> Any:
    """The Demonstration of one sim results record (for pictures)."""
    from ebn_core.worlds.actions import Command
    from ebn_core.worlds.demonstration import Demonstration
    from ebn_core.worlds.scenarios import situation

    start = situation(record["experiment"], record["split"], record["index"], seed=record["seed"])
    return Demonstration(
        situation=start,
        skill=start.skill,
        seed=int(record.get("noise_seed", 0)),
        percepts=np.array(record["percepts"], dtype=np.float64),
        commands=tuple(Command.from_label(label) for label in record["commands"]),
        poses=np.array(record["poses"], dtype=np.float64),
        outcome=record["outcome"],
        resources=int(record.get("resources", 1)),
    )


def write_pictures(
    records: list[dict[str, Any]], teacher: list[bool], out: Path, *, gif: bool
) -> dict[str, str]:
    """The success plot (network over ROS vs teacher, Wilson intervals, steps) and one episode's GIF."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ebn_core.analysis.render import animate_demonstration, render_demonstration
    from ebn_core.analysis.statistics import wilson_interval

    written: dict[str, str] = {}
    n = len(records)
    network_successes = sum(r["outcome"] == "success" for r in records)
    teacher_successes = sum(teacher)
    figure, (left, right) = plt.subplots(1, 2, figsize=(10, 4))
    for x, (successes, colour) in enumerate(
        ((network_successes, "tab:blue"), (teacher_successes, "tab:gray"))
    ):
        low, high = wilson_interval(successes, n)
        rate = successes / n
        left.bar(x, 100 * rate, color=colour)
        left.errorbar(
            x, 100 * rate, yerr=[[100 * (rate - low)], [100 * (high - rate)]], color="black", capsize=6
        )
        # inside the bar, clear of the interval's caps
        left.text(
            x, max(8.0, 100 * rate - 12), f"{100 * rate:.0f} %", ha="center", color="white", fontsize=12
        )
    left.set_xticks([0, 1], ["EBN over ROS", "scripted teacher"])
    left.set_ylim(0, 110)
    left.set_ylabel("success on experiment 1's test situations (%)")
    left.set_title(f"go to ball, {n} situations (95 % Wilson intervals)", fontsize=10)
    steps = [r["steps"] for r in records if r["outcome"] == "success"]
    if steps:
        right.hist(steps, bins=20, color="tab:blue")
    right.set_xlabel("steps to the ball (successful episodes)")
    right.set_ylabel("episodes")
    right.set_title(f"mean {np.mean(steps):.1f} steps" if steps else "no success", fontsize=10)
    figure.tight_layout()
    plot = out / "success.png"
    figure.savefig(plot, dpi=100)
    plt.close(figure)
    written["plot"] = str(plot)
    # The episode shown: the first success (else the first episode), drawn and animated.
    chosen = next((r for r in records if r["outcome"] == "success"), records[0])
    demonstration = demonstration_of(chosen)
    written["episode_png"] = str(render_demonstration(demonstration, out / "episode.png"))
    if gif:
        written["episode_gif"] = str(animate_demonstration(demonstration, out / "episode.gif"))
    return written


def _rate(successes: int, n: int, low: float, high: float) -> str:
    return f"{100 * successes / n:5.1f} %  [{100 * low:.1f}, {100 * high:.1f}]  ({successes}/{n})"


def run(args: argparse.Namespace) -> int:
    """Record over ROS, learn, execute over ROS, report; every started process is stopped at the end."""
    from ebn_core.analysis.statistics import wilson_interval

    if args.demonstrations < 1 or args.tests < 1:
        print("ebn demo: --demonstrations and --tests must be at least 1", file=sys.stderr)
        return 2
    install = args.install or default_install()
    # Ctrl-C must stop the demo even when it was started from a shell that ignores SIGINT (a
    # background job, nohup): Python then keeps SIG_IGN and KeyboardInterrupt would never come.
    signal.signal(signal.SIGINT, signal.default_int_handler)
    # 200-229: away from the test suite's domains (40-190); the highest ids Fast DDS maps to ports.
    domain = args.domain if args.domain is not None else 200 + os.getpid() % 30
    progress = Progress(quiet=args.quiet)
    started = time.monotonic()
    try:
        out = fresh_directory(args.out)
    except OSError as error:
        print(f"ebn demo: cannot create {args.out}: {error}", file=sys.stderr)
        return 1
    try:
        with terminate_as_interrupt(), NodeProcesses(install, out / "logs", domain=domain) as processes:
            folder = record_over_ros(
                processes,
                out,
                count=args.demonstrations,
                seed=args.seed,
                resources=args.resources,
                timeout=args.timeout,
                progress=progress,
            )
            network = learn_network(
                folder, out, resources=args.resources, discretization=args.discretization, progress=progress
            )
            records = execute_over_ros(
                processes,
                network,
                out,
                tests=args.tests,
                resources=args.resources,
                timeout=args.timeout,
                progress=progress,
            )
    except (DemoError, ProcessError) as error:
        print(f"\nebn demo: {error}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print(
            f"\nebn demo: interrupted; every node it started is stopped (partial results in {out})",
            file=sys.stderr,
        )
        return 130

    progress.update("report: the teacher on the same situations, plot and GIF ...")
    teacher = teacher_on_tests(args.tests, args.seed, args.resources)
    pictures = write_pictures(records, teacher, out, gif=not args.no_gif)
    n = len(records)
    successes = sum(r["outcome"] == "success" for r in records)
    teacher_successes = sum(teacher)
    low, high = wilson_interval(successes, n)
    teacher_low, teacher_high = wilson_interval(teacher_successes, n)
    summary = {
        "demonstrations": args.demonstrations,
        "tests": n,
        "network": str(network),
        "success": successes / n,
        "success_interval": [low, high],
        "teacher_success": teacher_successes / n,
        "teacher_interval": [teacher_low, teacher_high],
        "mean_steps": float(np.mean([r["steps"] for r in records])),
        "outcomes": {o: sum(r["outcome"] == o for r in records) for o in ("success", "collision", "timeout")},
        "seconds": time.monotonic() - started,
        "out": str(out),
        **pictures,
    }
    progress.update("", final=False)
    if args.json:
        print(json.dumps(summary, indent=2))
        return 0
    print()
    print(
        f"go to ball over ROS: {args.demonstrations} demonstrations recorded, learned, run on {n} situations"
    )
    print(f"  learned EBN  : {_rate(successes, n, low, high)}")
    print(f"  teacher      : {_rate(teacher_successes, n, teacher_low, teacher_high)}")
    outcomes = ", ".join(f"{k} {v}" for k, v in summary["outcomes"].items())
    print(f"  outcomes     : {outcomes}; mean {summary['mean_steps']:.1f} steps")
    print(f"  network      : {network}")
    print(f"  plot         : {pictures['plot']}")
    if "episode_gif" in pictures:
        print(f"  episode GIF  : {pictures['episode_gif']}")
    print(f"  took {summary['seconds']:.0f} s; everything is in {out}")
    return 0
