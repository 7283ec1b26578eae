"""README's quickstart, command by command, from a shell that sources scripts/env.

The person teacher stands in for the person, in real time (the README's own alternative to the
window: ``teacher --ros-args -p start_button:=7 -p teacher:=person -p stepping:=realtime``): the
scripted teacher answering what it saw d steps before, d drawn per demonstration from {1, 2}
(PROTOCOL.md), as a person does, so ``ebn learn`` must find the reaction in the bags to learn a
network that reaches the ball. To keep the test short the training situations run at 10 steps a
second instead of 5. Everything else is the README's text, and the learned network must succeed
on at least 90 % of the 20 test situations over ROS. Commands run in a fresh folder (``scripts/``
resolved to the repository), so their bags and networks land there.
"""

from __future__ import annotations

import os
import re
import signal
import subprocess
import time
from pathlib import Path

import pytest

from ebn_testing import REPO
from ebn_testing.ros import require_workspace, wait_until

PERSON = (
    "ros2 run ebn_teach_node teacher --ros-args -p start_button:=7 -p teacher:=person -p stepping:=realtime"
)
DEMONSTRATIONS = 10  # the README's
SUBSTITUTIONS = (
    ("ros2 run ebn_teach_node teleop", PERSON),
    ("rate:=5.0", "rate:=10.0"),
    ("scripts/", f"{REPO}/scripts/"),
)
MIN_SUCCESS = 18  # of the 20 test situations: 90 %


def quickstart_blocks() -> list[list[str]]:
    """The bash blocks of the README's quickstart, one command per line (comments dropped)."""
    text = (REPO / "README.md").read_text()
    section = text[text.index("## Quickstart") : text.index("### On a machine with ROS 2 Jazzy")]
    blocks = re.findall(r"```bash\n(.*?)```", section, flags=re.S)
    commands = []
    for block in blocks:
        lines = [line.split("  #")[0].strip() for line in block.splitlines()]
        commands.append([line for line in lines if line and not line.startswith("#")])
    return commands


def _shell(command: str) -> list[str]:
    for old, new in SUBSTITUTIONS:
        command = command.replace(old, new)
    return ["bash", "-c", f"source {REPO}/scripts/env >/dev/null && {command}"]


def _run(command: str, cwd: Path, env: dict[str, str]) -> subprocess.CompletedProcess[str]:
    return subprocess.run(_shell(command), cwd=cwd, env=env, capture_output=True, text=True, timeout=300)


def _start(command: str, cwd: Path, env: dict[str, str], name: str) -> subprocess.Popen[bytes]:
    log = (cwd / f"{name}.log").open("wb")
    return subprocess.Popen(
        _shell(command), cwd=cwd, env=env, stdout=log, stderr=subprocess.STDOUT, start_new_session=True
    )


def _stop(process: subprocess.Popen[bytes]) -> int:
    """Ctrl-C, as the README says."""
    if process.poll() is None:
        os.killpg(process.pid, signal.SIGINT)
    try:
        return process.wait(timeout=15)
    except subprocess.TimeoutExpired:
        os.killpg(process.pid, signal.SIGKILL)
        return process.wait(timeout=5)


def test_the_quickstart_has_the_set_up_the_three_terminals_and_the_run() -> None:
    setup, terminals, run = quickstart_blocks()
    assert setup == ["scripts/setup", "source scripts/env"]
    assert [c.split(" --ros-args")[0] for c in terminals] == [
        "ros2 run ebn_sim_node sim",
        "ros2 run ebn_teach_node teach",
        "ros2 run ebn_teach_node teleop",
    ]
    assert run[0].startswith("ebn learn bags/go_to_ball") and run[-1].startswith("ebn evaluate")


@pytest.mark.ros
@pytest.mark.slow
@pytest.mark.timeout(600)
def test_every_command_of_the_quickstart_runs(tmp_path: Path, ros_domain: int) -> None:
    require_workspace()
    setup, terminals, run = quickstart_blocks()
    env = dict(os.environ, ROS_DOMAIN_ID=str(ros_domain), SDL_VIDEODRIVER="dummy")
    assert _run(setup[0], tmp_path, env).returncode == 0
    sourced = _run("echo $ROS_DOMAIN_ID $ROS_AUTOMATIC_DISCOVERY_RANGE; type ros2", tmp_path, env)
    assert sourced.stdout.startswith(f"{ros_domain} LOCALHOST"), sourced.stderr

    started = time.monotonic()
    running = [_start(command, tmp_path, env, f"terminal-{k}") for k, command in enumerate(terminals)]
    folder = tmp_path / "bags" / "go_to_ball"

    def logs() -> str:
        return "\n".join((tmp_path / f"terminal-{k}.log").read_text(errors="replace") for k in range(3))

    try:
        assert wait_until(lambda: len(list(folder.glob("*/metadata.yaml"))) >= DEMONSTRATIONS, 300), logs()
        taught = time.monotonic() - started
    finally:
        statuses = [_stop(process) for process in running]
    assert statuses == [0, 0, 0], logs()
    assert len(list(folder.glob("*/metadata.yaml"))) == DEMONSTRATIONS
    taught_late = re.findall(r"answering (\d) steps? late", logs())
    assert len(taught_late) >= DEMONSTRATIONS and set(taught_late) <= {"1", "2"}, logs()

    for command in run:
        if command.startswith("ros2 run ebn_sim_node sim"):
            sim = _start(command, tmp_path, env, "sim-test")
        elif command.startswith("ros2 run ebn_exec_node executor"):
            executor = _start(command, tmp_path, env, "executor")
            evaluated = time.monotonic()
            try:
                assert sim.wait(timeout=180) == 0, (tmp_path / "sim-test.log").read_text()
            finally:
                assert _stop(executor) == 0, (tmp_path / "executor.log").read_text()
            evaluated = time.monotonic() - evaluated
        else:
            done = _run(command, tmp_path, env)
            assert done.returncode == 0, f"{command}\n{done.stdout}\n{done.stderr}"
            if command.startswith("ebn learn"):
                learn = done
    tested = re.search(
        r"all situations done: exp1 test: success (\d+)/20", (tmp_path / "sim-test.log").read_text()
    )
    assert tested is not None, (tmp_path / "sim-test.log").read_text()
    learned = learn.stdout + learn.stderr
    assert int(tested.group(1)) >= MIN_SUCCESS, f"{tested.group(0)}\n{learned}"
    # the estimate, printed in steps and in seconds at the rate the real-time sim named in its bags
    assert re.search(r"reaction: \d steps?, [\d.]+ s at 10 Hz", learned), learned
    assert "success" in done.stdout and (tmp_path / "networks" / "go_to_ball.evaluation.json").exists()
    assert (tmp_path / "networks" / "go_to_ball.svg").read_text().lstrip().startswith(("<?xml", "<svg"))
    print(
        f"quickstart: {DEMONSTRATIONS} person-teacher demonstrations in {taught:.0f} s at 10 Hz; "
        f"{tested.group(0)} in {evaluated:.0f} s; taught {' '.join(taught_late)} steps late, learned with "
        + next(line for line in learned.splitlines() if "reaction:" in line).strip()
    )
