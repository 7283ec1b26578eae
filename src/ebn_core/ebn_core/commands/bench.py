"""``ebn bench {engine,sim,learn,ros} [...]``: the project's benchmarks, one module each.

Each benchmark module provides ``add_arguments(parser)`` and ``run(args)``; it is imported only
when chosen (``ros`` needs rclpy), and a missing one is reported as not available.
"""

from __future__ import annotations

import argparse
import importlib
import sys

BENCHMARKS: dict[str, tuple[str, str]] = {
    "engine": ("ebn_core.benchmarks.engine", "activation spreading: engine vs reference over network sizes"),
    "sim": ("ebn_core.benchmarks.sim", "simulator steps/s and teacher episodes/s"),
    "learn": ("ebn_core.benchmarks.learn", "time of each learning stage over demonstration counts"),
    "ros": ("ebn_exec_node.bench_ros", "lockstep steps/s and percept -> /cmd_vel latency over ROS"),
}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The benchmark's name, then that benchmark's own options (see ``ebn bench NAME --help``)."""
    parser.epilog = "benchmarks: " + "; ".join(
        f"{name}: {text}" for name, (_module, text) in BENCHMARKS.items()
    )
    parser.add_argument(
        "benchmark", choices=tuple(BENCHMARKS), metavar="BENCHMARK", help=", ".join(BENCHMARKS)
    )
    parser.add_argument("options", nargs=argparse.REMAINDER, help="options of the benchmark (NAME --help)")


def run(args: argparse.Namespace) -> int:
    """Import the chosen benchmark module, parse its options and run it."""
    module_name, help_text = BENCHMARKS[args.benchmark]
    try:
        module = importlib.import_module(module_name)
    except ImportError as error:
        missing = getattr(error, "name", None) or module_name
        print(f"ebn bench {args.benchmark}: not available ({missing} is not installed)", file=sys.stderr)
        return 2
    parser = argparse.ArgumentParser(prog=f"ebn bench {args.benchmark}", description=help_text)
    module.add_arguments(parser)
    return int(module.run(parser.parse_args(args.options)) or 0)
