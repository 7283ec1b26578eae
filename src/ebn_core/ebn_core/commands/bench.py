"""``ebn bench BENCHMARK [...]``: the project's benchmarks, one registered module each.

Benchmarks register themselves as entry points of the group ``ebn.benchmarks`` (ebn_core's
engine, sim and learn in its ``setup.py``; the ROS benchmark in the ROS package's), each a module
with ``add_arguments(parser)`` and ``run(args)``. One is imported only when chosen; a missing or
broken one is reported in one line.
"""

from __future__ import annotations

import argparse
import sys

from ebn_core.plugins import BENCHMARKS, PluginError, discover, load_and_parse


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The benchmark's name, then that benchmark's own options (see ``ebn bench NAME --help``)."""
    benchmarks = discover(BENCHMARKS)
    parser.epilog = "benchmarks: " + "; ".join(
        f"{name}: {plugin.summary()}" for name, plugin in benchmarks.items()
    )
    parser.add_argument(
        "benchmark", choices=tuple(benchmarks), metavar="BENCHMARK", help=", ".join(benchmarks)
    )
    parser.add_argument("options", nargs=argparse.REMAINDER, help="options of the benchmark (NAME --help)")


def run(args: argparse.Namespace) -> int:
    """Import the chosen benchmark, parse its options and run it."""
    plugin = discover(BENCHMARKS)[args.benchmark]
    try:
        benchmark, options = load_and_parse(plugin, f"ebn bench {args.benchmark}", args.options)
    except PluginError as error:
        print(f"ebn bench {args.benchmark}: not available ({error})", file=sys.stderr)
        return 2
    return int(benchmark.run(options) or 0)
