"""Mistakes on a node's command line: one line naming the mistake, status 2, for every node.

``sim --bogus``, ``-p x:=y`` without ``--ros-args`` (rcl would run with the wrong set and only a
deprecation warning), a misspelled parameter (``-p bta:=0.3``, which rclpy alone ignores), a
``--params-file`` that does not exist; ``--version`` and ``--help`` answer and exit 0. All cases
start at once (one process each) so the whole check takes a few seconds.
"""

from __future__ import annotations

import time

import pytest

from ebn_testing.ros import EXECUTABLES, Nodes, require_workspace

pytestmark = [pytest.mark.ros, pytest.mark.timeout(120)]

NODES = [(package, name) for package, names in EXECUTABLES.items() for name in names]
# (arguments, words the one line must hold)
MISTAKES: list[tuple[list[str], tuple[str, ...]]] = [
    (["--bogus"], ("unknown argument '--bogus'", "--help")),
    (["-p", "x:=y"], ("-p x:=y must come after --ros-args", "--ros-args -p x:=y")),
    (["rate:=5"], ("rate:=5 must come after --ros-args",)),
    (["--ros-args", "-p", "bta:=0.3"], ("unknown parameter bta",)),
    (["--ros-args", "--params-file", "/nonexistent/p.yaml"], ("/nonexistent/p.yaml", "no such file")),
]


def test_each_command_line_mistake_of_each_node_is_one_line_and_status_2(nodes: Nodes) -> None:
    require_workspace()
    cases = [(package, name, args, words) for package, name in NODES for args, words in MISTAKES]
    started = [
        nodes.start(package, name, args=args, label=f"{name}-{index}")
        for index, (package, name, args, _words) in enumerate(cases)
    ]
    deadline = time.monotonic() + 90
    failures = []
    for node, (_package, name, args, words) in zip(started, cases, strict=True):
        status = node.wait(timeout=max(1.0, deadline - time.monotonic()))
        lines = node.stderr().strip().splitlines()
        if status != 2 or len(lines) != 1 or node.stdout().strip():
            failures.append(f"{name} {args}: status {status}, stderr {lines}, stdout {node.stdout()!r}")
        elif not lines[0].startswith(f"{name}: ") or not all(word in lines[0] for word in words):
            failures.append(f"{name} {args}: {lines[0]!r} should name {words}")
    assert not failures, "\n".join(failures)


def test_the_executor_without_a_network_shows_the_whole_ros_args_hint(nodes: Nodes) -> None:
    require_workspace()
    executor = nodes.start("ebn_exec_node", "executor")
    assert executor.wait(timeout=60) == 2
    (line,) = executor.stderr().strip().splitlines()
    assert line.startswith("executor: parameter network_files:")
    assert "--ros-args -p network_files:=[net.yaml]" in line


def test_version_and_help_answer_without_starting_the_node(nodes: Nodes) -> None:
    require_workspace()
    versions = {name: nodes.start(package, name, args=["--version"]) for package, name in NODES}
    helps = {name: nodes.start(package, name, args=["--help"]) for package, name in NODES}
    packages = dict((name, package) for package, name in NODES)
    for name, node in versions.items():
        assert node.wait(timeout=60) == 0, node.output()
        assert node.stdout().strip() == f"{name} ({packages[name]}) 0.1.0"
        assert not node.stderr().strip()
    for name, node in helps.items():
        assert node.wait(timeout=60) == 0, node.output()
        text = node.stdout()
        assert text.startswith(f"usage: {name} [--help] [--version] [--ros-args")
        assert "default:" in text
