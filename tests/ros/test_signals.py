"""SIGINT and SIGTERM to every node in the middle of its work: a clean stop.

Two scenes, each node getting the signal while it works: recording (sim in lockstep, the scripted
teacher, the teach node writing bags) and driving (sim in real time at 100 Hz writing its results,
the executor, the teleop window). Each
must exit with status 0 or 130, write no traceback, no ``[FATAL]`` line, no "publisher's context
is invalid" and no "Failed to publish log message to rosout", and add at most one line of its own
to stderr after the signal (its regular progress lines, an episode's end or a finished bag, may
still come from the callback that was running). Nothing is lost: every results line of the sim is
whole, every bag the teach node finished reads back, and only the one in progress may be cut short.
"""

from __future__ import annotations

import json
import re
import signal
from pathlib import Path

import pytest

from ebn_core.io.bags import BagError
from ebn_core.io.processes import NodeProcess
from ebn_core.skills.bag_source import read_demonstration_bag
from ebn_testing.networks import copy_network
from ebn_testing.ros import Nodes, require_workspace, wait_until

pytestmark = [pytest.mark.ros, pytest.mark.timeout(120)]

BROKEN = ("Traceback", "[FATAL]", "context is invalid", "Failed to publish", "[ERROR]")
# the nodes' regular work lines: the sim's end of an episode, the recorder's finished bag
PROGRESS = re.compile(r"^\[INFO\] \[[0-9.]+\] \[\w+\]: (.+: \w+ after \d+ steps|recorded .+)$")


def _stop(node: NodeProcess, signum: int) -> tuple[int | None, list[str]]:
    """Signal the node; its exit status and the non-progress lines it wrote after the signal."""
    before = len(node.stderr())
    node.send(signum)
    try:
        status: int | None = node.wait(timeout=5)
    except Exception:
        node.kill()
        status = None
    after = node.stderr()[before:].splitlines()
    return status, [line for line in after if line.strip() and not PROGRESS.match(line)]


def _check(stopped: dict[str, tuple[int | None, list[str]]], processes: list[NodeProcess]) -> list[str]:
    print("after the signal:", {name: (status, len(lines)) for name, (status, lines) in stopped.items()})
    failures = [
        f"{name}: status {status}, lines after the signal {lines}"
        for name, (status, lines) in stopped.items()
        if status not in (0, 130) or len(lines) > 1
    ]
    for node in processes:
        broken = [line for line in node.stderr().splitlines() if any(mark in line for mark in BROKEN)]
        if broken:
            failures.append(f"{node.name}: {broken}")
    return failures


def _recorded(teach: NodeProcess) -> list[str]:
    return [line for line in teach.stderr().splitlines() if "]: recorded " in line]


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_every_node_stops_cleanly_in_the_middle_of_its_work(
    nodes: Nodes, tmp_path: Path, signum: int
) -> None:
    require_workspace()
    # Recording: sim in lockstep, the scripted teacher, the teach node writing bags.
    bags, results = tmp_path / "bags", tmp_path / "episodes.jsonl"
    teach = nodes.start("ebn_teach_node", "teach", params={"bag_dir": str(bags), "teacher_seed": 2})
    teacher = nodes.start("ebn_teach_node", "teacher", params={"seed": 2})
    sim = nodes.start(
        "ebn_sim_node", "sim", params={"experiment": "exp1", "split": "train", "markers": False}
    )
    assert wait_until(lambda: len(_recorded(teach)) >= 2, 60), teach.output()
    stopped = {node.name: _stop(node, signum) for node in (teach, teacher, sim)}
    failures = _check(stopped, [teach, teacher, sim])

    # Driving: sim in real time at 100 Hz writing its results, the executor, the teleop window.
    network = copy_network("go_to_ball_hand_made", tmp_path / "net.yaml")
    sim = nodes.start(
        "ebn_sim_node",
        "sim",
        params={
            "experiment": "exp1", "split": "test", "stepping": "realtime", "rate": 100.0,
            "markers": False, "results_file": str(results),
        },
    )  # fmt: skip
    executor = nodes.start("ebn_exec_node", "executor", params={"network_files": [str(network)]})
    teleop = nodes.start("ebn_teach_node", "teleop", params={"rate": 30.0})
    assert wait_until(lambda: results.exists() and results.read_text().count("\n") >= 2, 60), sim.output()
    assert teleop.poll() is None, teleop.output()
    stopped = {node.name: _stop(node, signum) for node in (executor, teleop, sim)}
    failures += _check(stopped, [executor, teleop, sim])
    assert not failures, "\n".join(failures)

    lines = results.read_text().splitlines()
    assert lines and all(json.loads(line)["outcome"] for line in lines)  # no results line cut in half
    bags_in_order = sorted((bags / "go_to_ball").iterdir())
    unfinished = []
    for bag in bags_in_order:
        assert (bag / "metadata.yaml").exists(), f"{bag.name} was left open"
        try:
            read_demonstration_bag(bag)
        except BagError as error:
            unfinished.append((bag.name, str(error)))
    # every bag it said it finished reads back; only the one in progress at the signal may not
    assert len(bags_in_order) - len(unfinished) == len(_recorded(teach))
    assert len(unfinished) <= 1 and all(name == bags_in_order[-1].name for name, _ in unfinished), (
        "\n".join(error for _, error in unfinished) + "\n" + teach.stderr()
    )


def test_a_node_started_in_the_background_with_scripts_env_stops_on_kill_int(
    ros_domain: int, tmp_path: Path
) -> None:
    """``source scripts/env; ros2 run ... & kill -INT $!``: $! is the node itself (the fallback
    ros2 execs it), so the signal stops it; before, it reached only a subshell and the node ran on."""
    require_workspace()
    import subprocess

    from ebn_testing import REPO

    script = f"""
source {REPO}/scripts/env >/dev/null
ros2 run ebn_teach_node teach --ros-args -p record:=false > {tmp_path}/teach.log 2>&1 &
node=$!
for _ in $(seq 100); do grep -q teaching {tmp_path}/teach.log && break; sleep 0.1; done
kill -INT $node
for _ in $(seq 50); do kill -0 $node 2>/dev/null || break; sleep 0.1; done
if kill -0 $node 2>/dev/null; then echo still-running; kill -KILL $node; exit 1; fi
wait $node; echo "status $?"
"""
    done = subprocess.run(["bash", "-c", script], capture_output=True, text=True, timeout=60, check=False)
    log = (tmp_path / "teach.log").read_text() if (tmp_path / "teach.log").exists() else ""
    assert done.returncode == 0 and done.stdout.split()[-2:] in (["status", "0"], ["status", "130"]), (
        done.stdout + done.stderr + log
    )
    assert "Traceback" not in log, log
