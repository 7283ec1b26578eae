"""The soak run in a minute and a half: the executor at 50 Hz beside the bare answer node (``scripts/soak``
runs ten minutes).

Targets (issues 7 and 11), all against the bare rclpy node measured in the same run (the two
answerers side by side, their percept sets taking turns half a period apart, so both meet the same
load of the shared machine): executor p99 <= 1.5 x the bare node's, median <= 1.5 x (the guard that
catches an executor a few milliseconds slower per set when stalls make both p99s), no percept set
unanswered, the first one answered within one period, executor resident memory growth <= 5 MiB. No
load escape: the baseline carries the load. The measured numbers are printed (``pytest -s``).
"""

from __future__ import annotations

import os
import time
from pathlib import Path

import pytest

from ebn_testing.ros import require_workspace

MEASURED_S = 90.0
RATE_HZ = 50.0

pytestmark = [pytest.mark.ros, pytest.mark.slow, pytest.mark.timeout(180)]


def test_ninety_seconds_at_50_hz_as_fast_as_the_bare_node_every_set_answered_and_no_leak(
    ros_domain: int, tmp_path: Path
) -> None:
    require_workspace()
    from ebn_core.io.processes import NodeProcesses, default_install
    from ebn_ros.programs.nodes import default_network
    from ebn_ros.programs.soak import run_soak

    began = time.monotonic()
    network = default_network(tmp_path)
    with NodeProcesses(default_install(), tmp_path / "logs", domain=ros_domain) as processes:
        result = run_soak(processes, network, rate=RATE_HZ, seconds=MEASURED_S)
    took = time.monotonic() - began
    summary = result.to_json()
    print(summary, f"load average {os.getloadavg()}", f"{took:.0f} s in all")
    assert took <= 150.0
    assert result.executor.sets == result.bare.sets == round(RATE_HZ * MEASURED_S)
    assert result.executor.unanswered == 0, summary  # every percept set answered, whatever the load
    assert result.first_answer_in_time(), summary
    assert result.p99_ratio <= 1.5, summary
    assert result.median_ratio <= 1.5, summary
    assert result.executor_rss_growth_mib <= 5.0, summary
    assert result.held()
