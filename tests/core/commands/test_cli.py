"""The `ebn` entry point itself: help, unknown commands, a reader that goes away."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

from ebn_core.cli import main
from ebn_core.plugins import COMMANDS, discover
from ebn_testing import REPO


def test_top_level_help_lists_every_subcommand() -> None:
    result = subprocess.run(
        [sys.executable, "-m", "ebn_core.cli", "--help"], capture_output=True, text=True, check=True
    )
    names = set(discover(COMMANDS))
    assert {"record", "learn", "experiment", "report", "bench", "demo", "play"} <= names
    for name in names:
        assert name in result.stdout


def test_unknown_subcommand_is_an_error_not_a_traceback() -> None:
    result = subprocess.run(
        [sys.executable, "-m", "ebn_core.cli", "no-such-command"], capture_output=True, text=True
    )
    assert result.returncode != 0
    assert "Traceback" not in result.stderr


def test_no_arguments_prints_help_and_returns_usage_status() -> None:
    try:
        status = main([])
    except SystemExit as exit_:  # argparse's --help exits 0
        status = int(exit_.code or 0)
    assert status in (0, 2)


def test_a_reader_that_closes_the_pipe_gets_no_traceback(tmp_path: Path) -> None:
    network = tmp_path / "net.yaml"
    learned = subprocess.run(
        [
            sys.executable,
            "-m",
            "ebn_core.cli",
            "learn",
            str(REPO / "bags" / "sample"),
            "--goals",
            "go_to_ball",
            "-o",
            str(network),
        ],
        capture_output=True,
        text=True,
    )
    assert learned.returncode == 0, learned.stderr
    process = subprocess.Popen(
        [sys.executable, "-m", "ebn_core.cli", "show", "--links", str(network)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    assert process.stdout is not None and process.stderr is not None
    process.stdout.close()  # before the interpreter has started: its writes hit a closed pipe
    stderr = process.stderr.read().decode()
    assert process.wait(timeout=60) == 0, stderr
    assert "Traceback" not in stderr and "BrokenPipe" not in stderr
