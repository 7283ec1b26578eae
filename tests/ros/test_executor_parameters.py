"""The executor runs a network with the network file's own Pi unless a parameter says otherwise
(``ebn combine --tuning exp3`` writes beta 0.8: the executor runs 0.8, not the paper's 0.5)."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest

from ebn_core.ebn.network_file import load_network, save_network
from ebn_testing.networks import copy_network

pytestmark = [pytest.mark.ros, pytest.mark.timeout(60)]


def _executor(ros_domain: int, *arguments: str) -> tuple[float, float, float]:
    """(engine's beta, the beta parameter, engine's theta) of an executor built in this process."""
    del ros_domain
    import rclpy

    from ebn_exec_node.executor_node import ExecutorNode

    rclpy.init(args=["--ros-args", *arguments])
    try:
        node = ExecutorNode()
        try:
            parameters = node.policy.parameters
            return parameters.beta, node.get_parameter("beta").value, parameters.theta
        finally:
            node.destroy_node()
    finally:
        rclpy.shutdown()


def test_pi_is_the_network_files_unless_a_parameter_is_given(tmp_path: Path, ros_domain: int) -> None:
    path = copy_network("go_to_ball_hand_made", tmp_path / "net.yaml")
    network = load_network(path)
    tuned = tmp_path / "tuned.yaml"
    save_network(
        dataclasses.replace(
            network, parameters=dataclasses.replace(network.parameters, beta=0.8, theta=0.55)
        ),
        tuned,
    )
    assert _executor(ros_domain, "-p", f"network_files:=[{tuned}]") == (0.8, 0.8, 0.55)
    assert _executor(ros_domain, "-p", f"network_files:=[{tuned}]", "-p", "beta:=0.3") == (0.3, 0.3, 0.55)
    assert _executor(ros_domain, "-p", f"network_files:=[{path}]") == (0.5, 0.5, 0.6)  # the paper's


def test_a_network_of_other_percepts_without_a_skill_is_refused(tmp_path: Path, ros_domain: int) -> None:
    # nothing would say where its percepts come from: the executor must not feed it /ball's
    import yaml

    from ebn_ros.runtime import ParameterError

    path = copy_network("go_to_ball_hand_made", tmp_path / "net.yaml")
    document = yaml.safe_load(path.read_text())
    renamed = {"ball.distance": "beacon.range", "ball.bearing": "beacon.heading"}
    for proposition in document["propositions"]:
        membership = proposition.get("membership")
        if membership:
            membership["percept"] = renamed.get(membership["percept"], membership["percept"])
    document["percepts"] = ["beacon.range", "beacon.heading", "obstacle.distance", "obstacle.bearing"]
    other = tmp_path / "other.yaml"
    other.write_text(yaml.safe_dump(document, sort_keys=False))
    load_network(other)  # a valid network file
    with pytest.raises(ParameterError, match=r"the network reads beacon.range, beacon.heading, .* no skill"):
        _executor(ros_domain, "-p", f"network_files:=[{other}]")
