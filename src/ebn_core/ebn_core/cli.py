"""The ``ebn`` command: one entry point; its subcommands register themselves.

Each subcommand is an entry point of the group ``ebn.commands`` (see :mod:`ebn_core.plugins`):
ebn_core registers its own in its ``setup.py``, and a ROS package adds ``play`` and the ROS
benchmark in its own, so this module never imports a node or ROS package. A command is imported
only when chosen, which keeps ``ebn --help`` fast and rclpy out of every offline command.
"""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Sequence

from ebn_core.plugins import COMMANDS, Plugin, PluginError, discover, load_and_parse


def _top_parser(commands: dict[str, Plugin]) -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="ebn",
        description="Learn Extended Behavior Networks from demonstrations and run them.",
        epilog="Run 'ebn COMMAND --help' for a command's options.",
    )
    parser.add_argument("--version", action="version", version="ebn 0.1.0")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name, plugin in commands.items():
        sub.add_parser(name, help=plugin.summary(), add_help=False)
    return parser


def _world_registry_error(error: Exception) -> bool:
    """Whether ``error`` is the registry's (a world that cannot be loaded or is not registered);
    only a command that used the registry can raise one, so the registry is imported by then."""
    registry = sys.modules.get("ebn_core.worlds.registry")
    return registry is not None and isinstance(error, registry.WorldRegistryError)


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``ebn``; returns the process exit status."""
    args = list(sys.argv[1:] if argv is None else argv)
    commands = discover(COMMANDS)
    if not commands:
        print("ebn: no commands are registered (is ebn_core installed? run scripts/setup)", file=sys.stderr)
        return 2
    if not args or args[0] not in commands:
        _top_parser(commands).parse_args(args or ["--help"])
        return 2
    name, rest = args[0], args[1:]
    try:
        command, parsed = load_and_parse(commands[name], f"ebn {name}", rest)
    except PluginError as error:
        print(f"ebn {name}: not available ({error})", file=sys.stderr)
        return 2
    except Exception as error:
        if _world_registry_error(error):  # a world named in EBN_WORLDS or an entry point is broken
            print(f"ebn {name}: {error}", file=sys.stderr)
            return 2
        raise
    try:
        return int(command.run(parsed) or 0)
    except KeyboardInterrupt:
        print(f"ebn {name}: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        # The reader went away (e.g. `ebn show NET | head`): not an error of ours. Point stdout at
        # devnull so the interpreter's final flush does not raise again.
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except Exception as error:
        if _world_registry_error(error):
            print(f"ebn {name}: {error}", file=sys.stderr)
            return 2
        raise


if __name__ == "__main__":
    sys.exit(main())
