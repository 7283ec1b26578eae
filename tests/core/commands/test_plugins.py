"""Commands and benchmarks found through entry points: listed, run, and refused in one line when broken.

Each test installs a small distribution of its own (a ``.dist-info`` folder and a module on
``sys.path``), as pip would, so discovery goes through ``importlib.metadata`` for real.
"""

from __future__ import annotations

import subprocess
import sys
import textwrap
from collections.abc import Callable, Iterator
from pathlib import Path

import pytest

from ebn_core.cli import main
from ebn_core.plugins import BENCHMARKS, COMMANDS, discover

CORE_COMMANDS = {
    "record",
    "render",
    "learn",
    "combine",
    "show",
    "dot",
    "replay",
    "experiment",
    "report",
    "bench",
    "demo",
}

Install = Callable[..., Path]


@pytest.fixture
def install(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Iterator[Install]:
    """``install(distribution, {group: {name: value}}, {module: source})``: a distribution on sys.path."""
    site = tmp_path / "site"
    site.mkdir()
    monkeypatch.syspath_prepend(str(site))
    written: list[str] = []

    def install_(distribution: str, entry_points: dict[str, dict[str, str]], modules: dict[str, str]) -> Path:
        info = site / f"{distribution}-0.1.dist-info"
        info.mkdir()
        (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {distribution}\nVersion: 0.1\n")
        lines = []
        for group, names in entry_points.items():
            lines.append(f"[{group}]")
            lines += [f"{name} = {value}" for name, value in names.items()]
        (info / "entry_points.txt").write_text("\n".join(lines) + "\n")
        for module, source in modules.items():
            (site / f"{module}.py").write_text(textwrap.dedent(source))
            written.append(module)
        return site

    yield install_
    for module in written:  # the next test's module of that name comes from its own folder
        sys.modules.pop(module, None)


HELLO = '''
    """``ebn hello``: greet someone, the test's own command."""
    import argparse
    from pathlib import Path
    Path(__file__).with_name("hello_was_imported").touch()

    def add_arguments(parser: argparse.ArgumentParser) -> None:
        parser.add_argument("who")

    def run(args: argparse.Namespace) -> int:
        print(f"hello {args.who}")
        return 7
'''


def _status(argv: list[str]) -> int:
    try:
        return main(argv)
    except SystemExit as exit_:  # argparse's --help
        return int(exit_.code or 0)


def test_the_core_registers_its_own_commands_and_benchmarks() -> None:
    assert set(discover(COMMANDS)) >= CORE_COMMANDS
    assert set(discover(BENCHMARKS)) >= {"engine", "sim", "learn"}
    assert discover(COMMANDS)["learn"].distribution.replace("-", "_") == "ebn_core"


def test_a_registered_command_is_listed_without_being_imported_and_runs(
    install: Install, capsys: pytest.CaptureFixture[str]
) -> None:
    site = install("hello-plugin", {COMMANDS: {"hello": "plugin_hello"}}, {"plugin_hello": HELLO})
    assert _status(["--help"]) == 0
    out = capsys.readouterr().out
    assert "hello" in out and "greet someone, the test's own command" in out
    assert not (site / "hello_was_imported").exists()
    assert main(["hello", "world"]) == 7
    assert capsys.readouterr().out == "hello world\n"


def test_a_command_can_name_an_object_inside_its_module(
    install: Install, capsys: pytest.CaptureFixture[str]
) -> None:
    source = '''
        import argparse

        class Wave:
            """wave at the screen"""

            @staticmethod
            def add_arguments(parser: argparse.ArgumentParser) -> None:
                parser.add_argument("--times", type=int, default=1)

            @staticmethod
            def run(args: argparse.Namespace) -> int:
                print("~" * args.times)
                return 0
    '''
    install("wave-plugin", {COMMANDS: {"wave": "plugin_wave:Wave"}}, {"plugin_wave": source})
    assert discover(COMMANDS)["wave"].summary() == "wave at the screen"
    assert main(["wave", "--times", "3"]) == 0
    assert capsys.readouterr().out == "~~~\n"


@pytest.mark.parametrize(
    ("value", "source", "expected"),
    [
        ("plugin_missing_module", None, "plugin_missing_module is not installed"),
        ("plugin_needs", "import no_such_dependency\n", "no_such_dependency is not installed"),
        ("plugin_raises", "raise RuntimeError('boom')\n", "fails to load: RuntimeError: boom"),
        ("plugin_broken", "def (:\n", "fails to load: SyntaxError"),
        ("plugin_no_run", "def add_arguments(parser): pass\n", "has no run"),
        ("plugin_no_run:Absent", "", "fails to load: AttributeError"),
    ],
)
def test_a_missing_or_broken_command_is_one_line_and_status_2(
    install: Install, capsys: pytest.CaptureFixture[str], value: str, source: str | None, expected: str
) -> None:
    module = value.partition(":")[0]
    install("broken-plugin", {COMMANDS: {"broken": value}}, {} if source is None else {module: source})
    assert _status(["--help"]) == 0  # the list still shows, with the others
    assert "broken" in capsys.readouterr().out
    assert main(["broken"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("ebn broken: not available (") and expected in err, err
    assert err.count("\n") == 1 and "Traceback" not in err


def test_one_name_registered_twice_differently_is_refused_by_name(
    install: Install, capsys: pytest.CaptureFixture[str]
) -> None:
    install("first-plugin", {COMMANDS: {"twice": "plugin_hello"}}, {"plugin_hello": HELLO})
    install("second-plugin", {COMMANDS: {"twice": "plugin_other"}}, {})
    assert main(["twice", "x"]) == 2
    err = capsys.readouterr().err
    assert "registered more than once" in err and "first-plugin" in err and "second-plugin" in err


def test_the_same_registration_seen_twice_counts_once(
    install: Install, capsys: pytest.CaptureFixture[str]
) -> None:
    # A sourced colcon workspace and the virtual environment can both hold a package.
    install("hello-plugin", {COMMANDS: {"hello": "plugin_hello"}}, {"plugin_hello": HELLO})
    install("hello_plugin_copy", {COMMANDS: {"hello": "plugin_hello"}}, {})
    assert main(["hello", "again"]) == 7
    assert capsys.readouterr().out == "hello again\n"


def test_a_registered_benchmark_runs_and_a_broken_one_is_one_line(
    install: Install, capsys: pytest.CaptureFixture[str]
) -> None:
    install(
        "bench-plugin",
        {BENCHMARKS: {"hello": "plugin_hello", "gone": "plugin_gone"}},
        {"plugin_hello": HELLO},
    )
    assert main(["bench", "hello", "bench"]) == 7
    assert capsys.readouterr().out == "hello bench\n"
    assert main(["bench", "gone"]) == 2
    err = capsys.readouterr().err
    assert err == "ebn bench gone: not available (plugin_gone is not installed)\n"


def test_the_ros_commands_are_registered_by_a_ros_package() -> None:
    for group, name in ((COMMANDS, "play"), (BENCHMARKS, "ros")):
        plugin = discover(group)[name]
        assert not plugin.module.startswith("ebn_core"), plugin
    for argv in (["play", "--help"], ["bench", "ros", "--help"]):
        result = subprocess.run(
            [sys.executable, "-m", "ebn_core.cli", *argv], capture_output=True, text=True, timeout=60
        )
        assert result.returncode == 0, result.stderr
        assert result.stdout.startswith("usage: ebn ")
