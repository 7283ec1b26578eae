"""The third world (ebn_testing.court_world, defined in tests) over ROS: the sim node runs it
(world:=module:attribute, the module on PYTHONPATH) and the executor drives it with a network
learned by ``ebn learn`` from ``ebn record``'s bags, step for step as in one process."""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
import pytest

from ebn_core.cli import main
from ebn_core.ebn.network_file import load_network
from ebn_core.ebn.policy import NetworkPolicy
from ebn_testing import REPO
from ebn_testing.court_world import EXPERIMENT, SPEC, registered_court
from ebn_testing.ros import Nodes, require_workspace, workspace_environment

pytestmark = [pytest.mark.ros, pytest.mark.timeout(120)]


def test_the_sim_runs_the_court_and_the_executor_drives_it_as_in_one_process(
    nodes: Nodes, tmp_path: Path
) -> None:
    require_workspace()
    bags, network_path, results = tmp_path / "bags", tmp_path / "court.yaml", tmp_path / "results.jsonl"
    with registered_court() as court:
        record = ["record", "--experiment", EXPERIMENT, "--n", "30", "--out", str(bags), "--quiet"]
        assert main(record) == 0
        assert main(["learn", str(bags), "--goals", "go_to_ball", "-o", str(network_path), "--quiet"]) == 0
        count = 3
        situations = court.situations(EXPERIMENT, "test", count=count)
        network = load_network(network_path)
        expected = [court.run_episode(situation, NetworkPolicy(network)) for situation in situations]
    # the sim is another process: it imports the court from tests/ (on its PYTHONPATH)
    path = workspace_environment().get("PYTHONPATH", "")
    env = {"PYTHONPATH": os.pathsep.join([str(REPO / "tests"), path])}
    nodes.start("ebn_exec_node", "executor", params={"network_files": [str(network_path)]}, label="executor")
    simulator = nodes.start(
        "ebn_sim_node",
        "sim",
        params={
            "world": SPEC,
            "experiment": EXPERIMENT,
            "split": "test",
            "episodes": count,
            "exit_when_done": True,
            "results_file": str(results),
        },
        env=env,
        label="sim",
    )
    assert simulator.wait(timeout=60) == 0, simulator.output()
    episodes = [json.loads(line) for line in results.read_text().splitlines()]
    assert [record["world"] for record in episodes] == ["court"] * count
    for record, reference in zip(episodes, expected, strict=True):
        assert record["situation"] == reference.situation.name
        assert record["outcome"] == reference.outcome
        assert record["commands"] == [command.label for command in reference.commands]
        assert np.array_equal(np.array(record["percepts"]), reference.percepts)
        assert np.array_equal(np.array(record["poses"]), reference.poses)
    assert any(reference.succeeded for reference in expected)
