"""The installed node executables: parameters from YAML and -p, clean stops, clear errors."""

from __future__ import annotations

import signal
import time
from pathlib import Path

import pytest

from ebn_testing.networks import copy_network
from ebn_testing.ros import Nodes, RosProbe, require_workspace, wait_until

pytestmark = [pytest.mark.ros, pytest.mark.timeout(120)]


def _write_yaml(path: Path, text: str) -> Path:
    path.write_text(text)
    return path


def _wait_for_text(node: object, text: str, timeout: float = 20.0) -> bool:
    return wait_until(lambda: text in node.output(), timeout)  # type: ignore[attr-defined]


def test_nodes_take_parameters_from_yaml_and_p_and_stop_cleanly_on_sigint(
    nodes: Nodes,
    tmp_path: Path,
) -> None:
    require_workspace()
    network = copy_network("go_to_ball_hand_made", tmp_path / "net.yaml")
    config = _write_yaml(
        tmp_path / "params.yaml",
        f"""
sim:
  ros__parameters:
    experiment: exp2
    split: test
    episodes: 7
    autostart: false
teach:
  ros__parameters:
    record: false
    stepping: realtime
teacher:
  ros__parameters:
    seed: 11
executor:
  ros__parameters:
    network_files: [{network}]
    rate: 20.0
""",
    )
    sim = nodes.start("ebn_sim_node", "sim", params_file=config, params={"episodes": 4})
    teach = nodes.start("ebn_teach_node", "teach", params_file=config)
    teacher = nodes.start("ebn_teach_node", "teacher", params_file=config, params={"seed": 5})
    executor = nodes.start("ebn_exec_node", "executor", params_file=config)
    # -p wins over the file; the file wins over the defaults.
    assert _wait_for_text(sim, "4 situations of exp2 test (paper world), lockstep"), sim.output()
    assert _wait_for_text(teach, "teaching (realtime"), teach.output()
    assert _wait_for_text(teach, "not recording"), teach.output()
    assert _wait_for_text(teacher, "scripted teacher, seed 5"), teacher.output()
    # a network file without a skill (written before networks recorded one) runs on the paper's
    # shipped skill file
    running = f"running 3 modules from {network} (skill go_to_ball: /ball, /obstacles)"
    assert _wait_for_text(executor, running), executor.output()
    for node in (sim, teach, teacher, executor):
        started = time.monotonic()
        node.send(signal.SIGINT)
        assert node.wait(timeout=5) == 0, node.output()
        assert time.monotonic() - started < 1.5, f"{node.name} took too long to stop"
        assert "Traceback" not in node.output(), node.output()


def test_nodes_stop_within_a_second_on_sigterm(nodes: Nodes, tmp_path: Path) -> None:
    require_workspace()
    network = copy_network("go_to_ball_hand_made", tmp_path / "net.yaml")
    started = [
        nodes.start("ebn_sim_node", "sim", params={"autostart": False}),
        nodes.start("ebn_teach_node", "teach", params={"bag_dir": str(tmp_path / "bags")}),
        nodes.start("ebn_exec_node", "executor", params={"network_files": [str(network)]}),
    ]
    for node, text in zip(started, ("situations of", "teaching", "running"), strict=True):
        assert _wait_for_text(node, text), node.output()
    for node in started:
        begin = time.monotonic()
        node.send(signal.SIGTERM)
        assert node.wait(timeout=5) == 0, node.output()
        assert time.monotonic() - begin < 1.0 + 0.5, f"{node.name} took too long to stop"


@pytest.mark.parametrize(
    ("package", "name", "params", "expected"),
    [
        ("ebn_exec_node", "executor", {"network_files": ["/nonexistent/net.yaml"]}, "network_files"),
        ("ebn_exec_node", "executor", {}, "network_files"),
        ("ebn_exec_node", "executor", {"beta": 1.0}, "beta"),
        ("ebn_exec_node", "executor", {"rate": -5.0}, "rate"),
        ("ebn_exec_node", "executor", {"resources": 3}, "resources"),
        ("ebn_sim_node", "sim", {"experiment": "exp9"}, "experiment"),
        ("ebn_sim_node", "sim", {"rate": -1.0}, "rate"),
        ("ebn_sim_node", "sim", {"stepping": "sometimes"}, "stepping"),
        ("ebn_teach_node", "teach", {"resources": 3}, "resources"),
        ("ebn_teach_node", "teach", {"teacher": "robot"}, "teacher"),
        ("ebn_teach_node", "teacher", {"reaction": 0.5}, "reaction: in lockstep a whole number"),
        ("ebn_teach_node", "teacher", {"teacher": "person", "reaction": 2.0}, "reaction"),
    ],
)
def test_bad_parameters_give_one_line_and_a_nonzero_status(
    nodes: Nodes,
    tmp_path: Path,
    package: str,
    name: str,
    params: dict[str, object],
    expected: str,
) -> None:
    require_workspace()
    if name == "executor" and "network_files" not in params and params:
        params = {
            **params,
            "network_files": [str(copy_network("go_to_ball_hand_made", tmp_path / "net.yaml"))],
        }
    node = nodes.start(package, name, params=params)
    status = node.wait(timeout=30)
    assert status != 0
    errors = node.stderr_path.read_text().strip().splitlines()
    assert len(errors) == 1, errors
    assert errors[0].startswith(f"{name}: ") and expected in errors[0], errors
    assert "Traceback" not in node.output()


def test_a_bad_parameter_file_is_reported_in_one_line(nodes: Nodes, tmp_path: Path) -> None:
    require_workspace()
    bad = _write_yaml(tmp_path / "bad.yaml", "sim: [this is: not, a parameter file\n")
    node = nodes.start("ebn_sim_node", "sim", params_file=bad)
    assert node.wait(timeout=30) != 0
    errors = node.stderr_path.read_text().strip().splitlines()
    assert len(errors) == 1 and errors[0].startswith("sim: "), errors


def test_sim_starts_the_next_situation_on_the_trigger_service(
    nodes: Nodes,
    probe: RosProbe,
) -> None:
    require_workspace()
    from diagnostic_msgs.msg import DiagnosticStatus
    from std_srvs.srv import Trigger

    episodes = probe.record(DiagnosticStatus, "/sim/episode", latched=True)
    nodes.start("ebn_sim_node", "sim", params={"autostart": False, "episodes": 2, "episode_index": 5})
    client = probe.node.create_client(Trigger, "/sim/next")
    assert client.wait_for_service(timeout_sec=20)

    def call() -> object:
        future = client.call_async(Trigger.Request())
        assert wait_until(future.done, 10)
        return future.result()

    first = call()
    assert first.success and "exp1-test-s1001-0005" in first.message  # type: ignore[attr-defined]
    second = call()  # nobody answers the percepts, so the first situation is still running
    assert not second.success and "still running" in second.message  # type: ignore[attr-defined]
    assert wait_until(lambda: len(episodes) >= 1, 5)
    values = {kv.key: kv.value for kv in episodes[0][1].values}
    assert values["event"] == "start" and values["index"] == "5" and values["experiment"] == "exp1"


def test_teach_ignores_a_joy_with_too_few_axes_and_says_so_once(
    nodes: Nodes,
    probe: RosProbe,
) -> None:
    require_workspace()
    from sensor_msgs.msg import Joy

    teach = nodes.start("ebn_teach_node", "teach", params={"record": False, "axis_angular.yaw": 3})
    joy = probe.publisher(Joy, "/joy")
    assert wait_until(lambda: joy.get_subscription_count() > 0, 20)
    for _ in range(10):
        joy.publish(Joy(axes=[0.0, 1.0], buttons=[1]))
        time.sleep(0.02)
    assert wait_until(lambda: "ignoring /joy" in teach.output(), 5), teach.output()
    time.sleep(0.3)
    assert teach.output().count("ignoring /joy") == 1
    assert "need 4" in teach.output()


def test_teach_maps_the_stick_and_sends_one_zero_command_when_the_deadman_is_released(
    nodes: Nodes,
    probe: RosProbe,
) -> None:
    require_workspace()
    from geometry_msgs.msg import PointStamped, PoseArray, TwistStamped
    from sensor_msgs.msg import Joy

    nodes.start(
        "ebn_teach_node",
        "teach",
        params={"record": False, "stepping": "realtime", "enable_button": 2, "axis_linear.x": 1},
    )
    joy = probe.publisher(Joy, "/joy")
    ball = probe.publisher(PointStamped, "/ball")
    obstacles = probe.publisher(PoseArray, "/obstacles")
    commands = probe.record(TwistStamped, "/cmd_vel")
    assert wait_until(lambda: joy.get_subscription_count() > 0 and ball.get_subscription_count() > 0, 20)
    assert wait_until(lambda: probe.node.count_publishers("/cmd_vel") > 0, 20)
    time.sleep(0.5)

    def percepts(stamp: int) -> None:
        message = PointStamped()
        message.header.stamp.sec, message.header.stamp.nanosec = divmod(stamp, 1_000_000_000)
        message.header.frame_id = "base_link"  # go_to_ball.yaml's frame, which the node checks
        obstacles.publish(PoseArray(header=message.header))
        ball.publish(message)

    def answer(stamp: int) -> object:
        assert wait_until(lambda: any(_stamp(m) == stamp for _, m in commands), 5), stamp
        return next(m for _, m in commands if _stamp(m) == stamp)

    held = Joy(axes=[0.0, 1.0], buttons=[0, 0, 1])
    joy.publish(held)
    time.sleep(0.2)
    percepts(1_000_000_000)
    walking = answer(1_000_000_000)
    assert walking.twist.linear.x > 0 and walking.twist.angular.z == 0  # type: ignore[attr-defined]
    before = len(commands)
    joy.publish(Joy(axes=[0.0, 1.0], buttons=[0, 0, 0]))  # deadman released, stick still pushed
    assert wait_until(lambda: len(commands) > before, 5)
    time.sleep(0.3)
    released = [m for _, m in commands[before:]]
    assert len(released) == 1 and released[0].twist.linear.x == 0.0
    joy.publish(Joy(axes=[0.0, 1.0], buttons=[0, 0, 0]))  # still released: nothing more
    time.sleep(0.3)
    assert len(commands) == before + 1
    percepts(1_100_000_000)  # the next step is answered, with a zero command
    stopped = answer(1_100_000_000)
    assert stopped.twist.linear.x == 0.0 and stopped.twist.angular.z == 0.0  # type: ignore[attr-defined]


def _stamp(message: object) -> int:
    header = message.header  # type: ignore[attr-defined]
    return int(header.stamp.sec) * 1_000_000_000 + int(header.stamp.nanosec)
