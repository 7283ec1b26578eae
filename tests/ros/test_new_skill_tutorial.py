"""docs/new_skill.md over ROS, command by command: a skill no code knows, from its skill file to
its measured success, through the simulator, the teach node, ebn learn and the executor.

Blocks marked ``file=`` are written to files; ``bash`` blocks run to their end (first the
simulators started before, which stop by themselves, are waited for, and every other terminal
gets Ctrl-C, as the text says); ``bash terminal`` blocks start each line in a terminal of its own;
``bash while-running`` blocks run while the terminals run. Everything happens in a fresh folder,
from a shell that sources scripts/env.
"""

from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import time
from pathlib import Path

import pytest

from ebn_testing import REPO
from ebn_testing.ros import require_workspace

TUTORIAL = REPO / "docs" / "new_skill.md"
BLOCK = re.compile(r"```(\w+)([^\n]*)\n(.*?)```", re.S)

pytestmark = [pytest.mark.ros, pytest.mark.timeout(300)]


def blocks() -> list[tuple[str, str, str]]:
    """(language, info, body) of every fenced block of the tutorial, in order."""
    return [(language, info.strip(), body) for language, info, body in BLOCK.findall(TUTORIAL.read_text())]


def _shell(command: str) -> list[str]:
    return ["bash", "-c", f"source {REPO}/scripts/env >/dev/null && {command}"]


class Terminals:
    """The tutorial's terminals: started in the background, stopped with Ctrl-C."""

    def __init__(self, folder: Path, env: dict[str, str]) -> None:
        self.folder, self.env = folder, env
        self.running: list[tuple[str, str, subprocess.Popen[bytes]]] = []
        self.logs: list[Path] = []

    def start(self, command: str) -> None:
        log = self.folder / f"terminal-{len(self.logs)}.log"
        self.logs.append(log)
        process = subprocess.Popen(
            _shell(command), cwd=self.folder, env=self.env, stdout=log.open("wb"),
            stderr=subprocess.STDOUT, start_new_session=True,
        )  # fmt: skip
        self.running.append((command, log.name, process))

    def text(self) -> str:
        return "\n".join(f"== {log.name}\n{log.read_text(errors='replace')[-3000:]}" for log in self.logs)

    def finish(self) -> list[tuple[str, int]]:
        """Wait for the sims that stop by themselves, then Ctrl-C the rest; (command, status)."""
        statuses = []
        for command, _, process in self.running:
            if "exit_when_done:=true" in command:
                try:
                    statuses.append((command, process.wait(timeout=150)))
                except subprocess.TimeoutExpired:
                    statuses.append((command, -999))
        for command, _, process in self.running:
            if "exit_when_done:=true" not in command:
                statuses.append((command, _interrupt(process)))
        self.running = []
        return statuses

    def kill(self) -> None:
        for _, _, process in self.running:
            if process.poll() is None:
                os.killpg(process.pid, signal.SIGKILL)
                process.wait(timeout=10)


def _interrupt(process: subprocess.Popen[bytes]) -> int:
    if process.poll() is None:
        os.killpg(process.pid, signal.SIGINT)
    try:
        return process.wait(timeout=20)
    except subprocess.TimeoutExpired:
        os.killpg(process.pid, signal.SIGKILL)
        return process.wait(timeout=5)


def test_the_tutorial_blocks_are_what_the_test_runs() -> None:
    kinds = [info for language, info, _ in blocks() if language == "bash"]
    assert kinds.count("terminal") == 5 and kinds.count("while-running") == 1
    files = [info for _, info, _ in blocks() if info.startswith("file=")]
    assert files == ["file=keep_clear.yaml", "file=keep_clear_teacher.py"]


def test_every_command_of_the_tutorial_runs_and_the_skill_succeeds(tmp_path: Path, ros_domain: int) -> None:
    require_workspace()
    env = dict(os.environ, ROS_DOMAIN_ID=str(ros_domain))
    terminals = Terminals(tmp_path, env)
    outputs: list[str] = []
    started = time.monotonic()
    try:
        for language, info, body in blocks():
            target = re.search(r"file=(\S+)", info)
            if target:
                (tmp_path / target.group(1)).write_text(body)
                continue
            if language != "bash":
                continue
            commands = [line for line in body.splitlines() if line.strip() and not line.startswith("#")]
            if info == "terminal":
                for command in commands:
                    terminals.start(command)
                continue
            if info == "while-running":
                time.sleep(3.0)  # the sim has started its first situation (a second after the teach node)
            else:
                for command, status in terminals.finish():
                    assert status == 0, f"{command}: status {status}\n{terminals.text()}"
            for command in commands:
                done = subprocess.run(
                    _shell(command), cwd=tmp_path, env=env, capture_output=True, text=True, timeout=120
                )
                assert done.returncode == 0, f"{command}\n{done.stdout}\n{done.stderr}\n{terminals.text()}"
                outputs.append(done.stdout + done.stderr)
    finally:
        terminals.kill()
    elapsed = time.monotonic() - started
    text = "\n".join(outputs)
    # the live check saw the scan and read every percept
    live = text[text.index("live topics") :]
    assert re.search(r"/scan: [1-9]\d* messages", live), live
    assert "front.range [m]: min" in live and "clearance [m]: min" in live
    bags = list((tmp_path / "bags" / "keep_clear").glob("*/metadata.yaml"))
    assert len(bags) == 30
    assert "skill: keep_clear" in text
    network = (tmp_path / "keep_clear.net.yaml").read_text()
    for action in ("back_up", "strafe_left", "strafe_right"):
        assert f"action: {action}" in network
    replay = json.loads((tmp_path / "replay.json").read_text())
    assert replay["agreement"] > 0.8
    records = [json.loads(line) for line in (tmp_path / "keep_clear.test.jsonl").read_text().splitlines()]
    assert len(records) == 20
    # the robot was driven by the skill's Twists: backing up and strafing, nothing else
    moves = {tuple(t) for r in records for t in r["twists"]}
    assert (-1.0, 0.0, 0.0) in moves and {(0.0, 1.0, 0.0), (0.0, -1.0, 0.0)} & moves
    assert moves <= {(-1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, -1.0, 0.0), (0.0, 0.0, 0.0)}
    successes = sum(r["outcome"] == "success" for r in records)
    assert successes >= 16, successes
    (written,) = tmp_path.glob("keep_clear*.evaluation.json")
    evaluation = json.loads(written.read_text())
    assert evaluation["successes"] == successes
    print(f"tutorial: {successes}/20 successes, {elapsed:.0f} s")
