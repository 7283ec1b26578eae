"""Bad parameters: every node exits with one clear line and a non-zero status, before publishing.

All the bad configurations start at once (one process each) while a probe in the same ROS domain
listens on every topic the nodes publish; when they have all exited nothing may have arrived, and
each process must have written exactly one line, naming the parameter (and the file and entry
for a bad network file), and nothing else.
"""

from __future__ import annotations

import time
from pathlib import Path

import pytest

from ebn_core.ebn.network_file import dumps_network, load_network
from ebn_testing import REPO
from ebn_testing.networks import copy_network
from ebn_testing.ros import Nodes, RosProbe, require_workspace

pytestmark = [pytest.mark.ros, pytest.mark.timeout(120)]

KEEP_CLEAR = str(REPO / "tests" / "data" / "skills" / "keep_clear.yaml")


def _network_files(folder: Path) -> dict[str, Path]:
    """A good network and broken variants of it."""
    good = copy_network("go_to_ball_hand_made", folder / "good.yaml")
    text = good.read_text()
    files = {"good": good}
    files["garbled"] = folder / "garbled.yaml"
    files["garbled"].write_text(text.replace("modules:", "modules: [", 1))
    files["bad_entry"] = folder / "bad_entry.yaml"
    files["bad_entry"].write_text(text.replace("probability: 0.8", "probability: 1.8", 1))
    files["rising_threshold"] = folder / "rising.yaml"
    files["rising_threshold"].write_text(text.replace("theta_decay: 0.9", "theta_decay: 1.5", 1))
    files["binary"] = folder / "binary.yaml"
    files["binary"].write_bytes(b"\x89PNG\r\n\x1a\n\xff\xfe\x00\x00")
    files["folder"] = folder / "folder.yaml"
    files["folder"].mkdir()
    network = load_network(good)
    from dataclasses import replace

    from ebn_core.ebn.network import Resource

    two = replace(
        network,
        resources=(Resource("translation", 1), Resource("rotation", 1)),
        modules=tuple(
            replace(module, resources={"translation" if module.action == "walk" else "rotation": 1})
            for module in network.modules
        ),
    )
    files["two_resources"] = folder / "two.yaml"
    files["two_resources"].write_text(dumps_network(two))
    return files


def _cases(files: dict[str, Path]) -> list[tuple[str, str, dict[str, object], tuple[str, ...]]]:
    """(package, executable, parameters, words the one line must hold)."""
    good = [str(files["good"])]
    executor = "ebn_exec_node", "executor"
    return [
        (*executor, {"network_files": ["/nonexistent/net.yaml"]}, ("network_files", "/nonexistent/net.yaml")),
        (*executor, {"network_files": [str(files["garbled"])]}, ("network_files", "garbled.yaml", "YAML")),
        (
            *executor,
            {"network_files": [str(files["bad_entry"])]},
            ("bad_entry.yaml", "modules[0].effects[0].probability"),
        ),
        (*executor, {"network_files": [str(files["rising_threshold"])]}, ("rising.yaml", "theta_decay")),
        (*executor, {"network_files": [str(files["binary"])]}, ("binary.yaml", "UTF-8")),
        (*executor, {"network_files": [str(files["folder"])]}, ("network_files", "folder.yaml")),
        (*executor, {"network_files": good, "beta": 1.0}, ("beta",)),
        (*executor, {"network_files": good, "beta": 7.5}, ("beta",)),
        (*executor, {"network_files": good, "beta": "high"}, ("beta",)),
        (*executor, {"network_files": good, "rate": -10.0}, ("rate",)),
        (*executor, {"network_files": good, "rate": 0.0}, ("rate",)),
        (*executor, {"network_files": good, "timeout": -0.3}, ("timeout",)),
        (*executor, {"network_files": good, "resources": 3}, ("resources",)),
        (*executor, {"network_files": good, "resources": -1}, ("resources",)),
        (*executor, {"network_files": [str(files["two_resources"])], "resources": 1}, ("resources",)),
        ("ebn_sim_node", "sim", {"rate": -1.0}, ("rate",)),
        ("ebn_sim_node", "sim", {"resources": 3}, ("resources",)),
        ("ebn_sim_node", "sim", {"noise": -0.5}, ("noise",)),
        ("ebn_teach_node", "teach", {"resources": 0}, ("resources",)),
        ("ebn_teach_node", "teach", {"episodes": "session"}, ("episodes", "skill:=FILE")),
        ("ebn_teach_node", "teach", {"episodes": "session", "skill": KEEP_CLEAR}, ("episodes", "session:")),
        ("ebn_teach_node", "teach", {"episodes": "robot"}, ("episodes",)),
        ("ebn_teach_node", "teacher", {"resources": 3}, ("resources",)),
        ("ebn_teach_node", "teleop", {"rate": -30.0}, ("rate",)),
    ]


def test_bad_parameters_stop_every_node_before_it_publishes(
    nodes: Nodes,
    probe: RosProbe,
    tmp_path: Path,
) -> None:
    require_workspace()
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
    from geometry_msgs.msg import PointStamped, PoseArray, TwistStamped
    from nav_msgs.msg import Odometry
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import Joy
    from visualization_msgs.msg import MarkerArray

    topics = {
        "/cmd_vel": TwistStamped,
        "/ebn/status": DiagnosticArray,
        "/ball": PointStamped,
        "/obstacles": PoseArray,
        "/odom": Odometry,
        "/clock": Clock,
        "/sim/markers": MarkerArray,
        "/joy": Joy,
    }
    received = {topic: probe.record(kind, topic) for topic, kind in topics.items()}
    episodes = probe.record(DiagnosticStatus, "/sim/episode", latched=True)
    cases = _cases(_network_files(tmp_path))
    started = [
        nodes.start(package, name, params=params, label=f"{name}-{index}")
        for index, (package, name, params, _words) in enumerate(cases)
    ]
    deadline = time.monotonic() + 90
    for node in started:
        node.wait(timeout=max(1.0, deadline - time.monotonic()))
    time.sleep(0.5)  # anything sent before the exits has arrived by now
    failures = []
    for node, (_package, name, params, words) in zip(started, cases, strict=True):
        status = node.poll()
        lines = node.stderr_path.read_text(errors="replace").strip().splitlines()
        stdout = node.stdout_path.read_text(errors="replace").strip()
        if status in (None, 0) or len(lines) != 1 or stdout:
            failures.append(f"{name} {params}: status {status}, stderr {lines}, stdout {stdout!r}")
            continue
        line = lines[0]
        if not line.startswith(f"{name}: ") or not all(word in line for word in words) or "Traceback" in line:
            failures.append(f"{name} {params}: {line!r} should name {words}")
    assert not failures, "\n".join(failures)
    published = {topic: len(box) for topic, box in received.items() if box}
    assert not published and not episodes, f"published before exiting: {published}"
