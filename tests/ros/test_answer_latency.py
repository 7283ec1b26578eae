"""The executor is ready before it subscribes: the very first percept set of a run is answered, none
is dropped at start-up; ``ebn bench ros --json`` carries the bare baseline and the ratios.

No timing is asserted here (the machine is shared): which sets were answered, not how fast.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
from pathlib import Path

import pytest

from ebn_core.io.processes import NodeProcesses
from ebn_ros.answer_latency import EXECUTORS, PerceptSource, start_answerer, summarise
from ebn_testing.networks import copy_network
from ebn_testing.ros import INSTALL, VENV_BIN, require_workspace, workspace_environment

pytestmark = pytest.mark.ros


@pytest.mark.parametrize("executor", EXECUTORS)
def test_the_executor_answers_the_very_first_percept_set_and_drops_none_at_start_up(
    tmp_path: Path, ros_domain: int, executor: str
) -> None:
    require_workspace()
    network = copy_network("go_to_ball_hand_made", tmp_path / "net.yaml")
    with NodeProcesses(INSTALL, tmp_path / "logs", domain=ros_domain) as processes:
        process = start_answerer(processes, "executor", executor, network, 50.0, "executor")
        with PerceptSource(ros_domain, seed=3) as source:
            source.wait_for(process)  # sends as soon as the executor subscribes, and a handshake
            sent, received = source.run(50.0, 2.0)
        assert process.poll() is None, process.tail()
    result = summarise(sent, received, 50.0, answerer="executor", executor=executor)
    first = min(sent)
    assert first in received, "the first percept set of the run was not answered"
    assert result.sets == 100 and result.unanswered == 0, result
    assert set(received) >= set(sent)


def test_ebn_bench_ros_json_has_the_bare_baseline_and_the_ratios(tmp_path: Path, ros_domain: int) -> None:
    require_workspace()
    network = copy_network("go_to_ball_hand_made", tmp_path / "net.yaml")
    arguments = ["bench", "ros", "--rates", "50", "--duration", "1", "--episodes", "2"]
    arguments += ["--executors", "events", "--network", str(network), "--domain", str(ros_domain), "--json"]
    bench = subprocess.Popen(
        [str(VENV_BIN / "ebn"), *arguments],
        env=workspace_environment(ROS_DOMAIN_ID=str(ros_domain)),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )
    try:
        output, errors = bench.communicate(timeout=180)
    finally:
        if bench.poll() is None:
            os.killpg(bench.pid, signal.SIGKILL)
    assert bench.returncode == 0, errors
    result = json.loads(output)
    assert result["lockstep"]["episodes"] == 2 and result["lockstep"]["steps_per_second"] > 0
    (row,) = result["answer"]
    assert row["rate_hz"] == 50 and row["rclpy_executor"] == "events"
    for answerer in ("bare", "executor"):
        cell = row[answerer]
        assert cell["sets"] == 50 and cell["rounds"] == 1
        assert 0 < cell["latency_median_ms"] <= cell["latency_p99_ms"] <= cell["latency_max_ms"]
        assert {"late", "unanswered", "first_answer_ms"} <= set(cell)
    ratios = row["ratios"]
    assert ratios["latency_p99_ms"] == pytest.approx(
        row["executor"]["latency_p99_ms"] / row["bare"]["latency_p99_ms"], rel=0.01
    )
    assert result["targets"]["p99_ratio"] == 1.5 and result["targets"]["p99_ratio_at_hz"] == [50.0, 200.0]
    assert [r["answerer"] for r in result["rounds"]] == ["bare", "executor"]  # alternating, bare first
