"""The ``ebn`` command: one entry point, one module per subcommand, imported only when used.

Each subcommand lives in ``ebn_core.commands.<name>`` (or, for the ones that need rclpy, in a node
package) and provides ``add_arguments(parser)`` and ``run(args) -> int``. Importing lazily keeps
``ebn --help`` fast and keeps rclpy out of every offline command.
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys
from collections.abc import Sequence

# name -> (module, one-line help). Modules that need rclpy sit in node packages.
SUBCOMMANDS: dict[str, tuple[str, str]] = {
    "record": ("ebn_core.commands.record", "record the scripted teacher's demonstrations as rosbag2 bags"),
    "render": ("ebn_core.commands.render", "draw a situation or a recorded demonstration (PNG, GIF)"),
    "learn": ("ebn_core.commands.learn", "learn a network from demonstrations (bags)"),
    "combine": ("ebn_core.commands.combine", "join the networks of two skills into one"),
    "show": ("ebn_core.commands.show", "print a readable summary of a network file"),
    "dot": ("ebn_core.commands.dot", "write a network as Graphviz (and SVG/PNG when dot is installed)"),
    "replay": ("ebn_core.commands.replay", "run a network over recorded demonstrations offline"),
    "experiment": ("ebn_core.commands.experiment", "run the paper's experiments (or the teacher alone)"),
    "report": ("ebn_core.commands.report", "write docs/results.md and plots from experiment results"),
    "bench": ("ebn_core.commands.bench", "benchmarks: engine, sim, learn, ros"),
    "demo": ("ebn_core.commands.demo", "the whole loop over ROS: record, learn, execute, report"),
    "play": ("ebn_exec_node.play", "publish a recorded bag's topics (a stand-in for ros2 bag play)"),
}


def _top_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="ebn",
        description="Learn Extended Behavior Networks from demonstrations and run them.",
        epilog="Run 'ebn COMMAND --help' for a command's options.",
    )
    parser.add_argument("--version", action="version", version="ebn 0.1.0")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name, (_module, help_text) in SUBCOMMANDS.items():
        sub.add_parser(name, help=help_text, add_help=False)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``ebn``; returns the process exit status."""
    args = list(sys.argv[1:] if argv is None else argv)
    if not args or args[0] not in SUBCOMMANDS:
        _top_parser().parse_args(args or ["--help"])
        return 2
    name, rest = args[0], args[1:]
    module_name, help_text = SUBCOMMANDS[name]
    try:
        module = importlib.import_module(module_name)
    except ModuleNotFoundError as error:
        missing = error.name or module_name
        print(f"ebn {name}: not available ({missing} is not installed)", file=sys.stderr)
        return 2
    parser = argparse.ArgumentParser(prog=f"ebn {name}", description=help_text)
    module.add_arguments(parser)
    parsed = parser.parse_args(rest)
    try:
        return int(module.run(parsed) or 0)
    except KeyboardInterrupt:
        print(f"ebn {name}: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        # The reader went away (e.g. `ebn show NET | head`): not an error of ours. Point stdout at
        # devnull so the interpreter's final flush does not raise again.
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0


if __name__ == "__main__":
    sys.exit(main())
