"""Commands and benchmarks that register themselves, found through entry points (as ros2cli does).

A package adds a subcommand of ``ebn`` by naming it in its ``setup.py``::

    entry_points={
        "ebn.commands": ["play = ebn_ros.programs.play"],
        "ebn.benchmarks": ["ros = ebn_ros.programs.bench_ros"],
    }

The value is a module (or ``module:attribute``, an object) providing ``add_arguments(parser)`` and
``run(args) -> int``; its docstring's first line is the help shown by ``ebn --help``. So the core
never imports a package that registers itself, and a package that is not installed simply does
not appear. Nothing is imported until a command is chosen: the help lines are read from the
source without running it, which keeps ``ebn --help`` fast and lets a broken plugin appear in
the list while failing, when chosen, with one line.
"""

from __future__ import annotations

import argparse
import ast
import importlib.metadata
import importlib.util
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Final, Protocol

COMMANDS: Final = "ebn.commands"
BENCHMARKS: Final = "ebn.benchmarks"

# The docstring's own label, e.g. "``ebn record``: " in front of the help line.
_LABEL = re.compile(r"^``[^`]*``:\s*")


class PluginError(RuntimeError):
    """A registered command that cannot be used (the message says why, in one line)."""


class CommandModule(Protocol):
    """What an entry point of ``ebn.commands`` or ``ebn.benchmarks`` resolves to."""

    def add_arguments(self, parser: argparse.ArgumentParser) -> None:
        """Add the command's options to its parser."""

    def run(self, args: argparse.Namespace) -> int | None:
        """Run with the parsed options; the return value is the exit status (None: 0)."""


@dataclass(frozen=True)
class Plugin:
    """One registered command: its name, where it lives and which distribution registered it."""

    name: str
    value: str  # "module" or "module:attribute"
    distribution: str
    conflicts: tuple[str, ...] = ()  # other registrations of the same name ("value (distribution)")

    @property
    def module(self) -> str:
        """The module the entry point names."""
        return self.value.partition(":")[0].strip()

    @property
    def attribute(self) -> str | None:
        """The object inside the module, if the entry point names one."""
        return self.value.partition(":")[2].strip() or None

    def summary(self) -> str:
        """The help line: the first line of the docstring, read from the source without importing it."""
        try:
            spec = importlib.util.find_spec(self.module)
        except (ImportError, ValueError):
            spec = None
        if spec is None or not spec.origin or not spec.origin.endswith(".py"):
            return f"(not available: {self.module} is not installed)"
        try:
            tree = ast.parse(Path(spec.origin).read_text(encoding="utf-8"))
        except (OSError, SyntaxError, UnicodeDecodeError):
            return f"(not available: {self.module} cannot be read)"
        owner: ast.AST = tree
        for node in tree.body:
            if isinstance(node, ast.ClassDef | ast.FunctionDef) and node.name == self.attribute:
                owner = node
        docstring = ast.get_docstring(owner) or ""  # type: ignore[arg-type]
        first = docstring.strip().splitlines()[0] if docstring.strip() else ""
        return _LABEL.sub("", first).replace("``", "").rstrip(".")

    def load(self) -> CommandModule:
        """Import the command.

        Raises:
            PluginError: It is registered twice, its module (or one it needs) is not installed, it
                fails while importing, or it lacks ``add_arguments`` / ``run``.
        """
        if self.conflicts:
            others = ", ".join(self.conflicts)
            raise PluginError(f"registered more than once: {self.value} ({self.distribution}), {others}")
        try:
            target: Any = importlib.import_module(self.module)
            if self.attribute:
                for part in self.attribute.split("."):
                    target = getattr(target, part)
        except ModuleNotFoundError as error:
            raise PluginError(f"{error.name or self.module} is not installed") from error
        except Exception as error:  # any failure of someone else's import is one line
            reason = str(error).splitlines()[0] if str(error) else ""
            raise PluginError(
                f"{self.value} from {self.distribution} fails to load: {type(error).__name__}: {reason}"
            ) from error
        missing = [name for name in ("add_arguments", "run") if not callable(getattr(target, name, None))]
        if missing:
            raise PluginError(f"{self.value} from {self.distribution} has no {' or '.join(missing)}")
        return target


def discover(group: str) -> dict[str, Plugin]:
    """Every entry point of ``group`` by name, sorted.

    The same registration seen twice (the virtual environment and a sourced colcon workspace hold
    the same package) counts once; two different ones of a name are kept as a conflict, reported
    when that name is chosen.
    """
    found: dict[str, list[tuple[str, str]]] = {}
    for entry in importlib.metadata.entry_points(group=group):
        distribution = entry.dist.name if entry.dist is not None else "?"
        registrations = found.setdefault(entry.name, [])
        if all(value != entry.value for value, _ in registrations):
            registrations.append((entry.value, distribution))
    plugins = {}
    for name in sorted(found):
        (value, distribution), *others = found[name]
        conflicts = tuple(f"{other} ({where})" for other, where in others)
        plugins[name] = Plugin(name, value, distribution, conflicts)
    return plugins


def load_and_parse(plugin: Plugin, prog: str, argv: list[str]) -> tuple[CommandModule, argparse.Namespace]:
    """Load ``plugin``, give it a parser named ``prog`` and parse ``argv`` with it.

    Raises:
        PluginError: The plugin cannot be loaded (see :meth:`Plugin.load`).
    """
    command = plugin.load()
    parser = argparse.ArgumentParser(prog=prog, description=plugin.summary())
    command.add_arguments(parser)
    return command, parser.parse_args(argv)
