"""The soak run in two minutes: sim + executor in real time at 50 Hz (``scripts/soak`` runs ten).

Targets (issue 7): no missed control period, percept -> /cmd_vel latency p99 <= 5 ms, resident
memory growth of the executor <= 5 MiB. The measured numbers are printed (``pytest -s``). Memory
and "every step answered" are asserted always; the two timing targets only on a machine that does
not itself stall an idle process for more than a period (measured beside the run; else the test is
an expected failure that says so, with the numbers).
"""

from __future__ import annotations

import os
import time
from pathlib import Path

import pytest

from ebn_testing.ros import require_workspace

MEASURED_S = 90.0  # + learning the network, start-up and warm-up: under two minutes in all

pytestmark = [pytest.mark.ros, pytest.mark.slow, pytest.mark.timeout(180)]


def test_two_minutes_at_50_hz_keep_every_period_fast_and_without_leaks(
    ros_domain: int, tmp_path: Path
) -> None:
    require_workspace()
    from ebn_core.io.processes import NodeProcesses, default_install
    from ebn_ros.programs.nodes import default_network
    from ebn_ros.programs.soak import TARGET_P99_MS, TARGET_RSS_GROWTH_MIB, run_soak

    began = time.monotonic()
    network = default_network(tmp_path)
    with NodeProcesses(default_install(), tmp_path / "logs", domain=ros_domain) as processes:
        result = run_soak(processes, network, rate=50.0, seconds=MEASURED_S)
    took = time.monotonic() - began
    print(result.to_json(), f"load average {os.getloadavg()}", f"{took:.0f} s in all")
    assert took <= 120.0
    assert result.steps >= 0.95 * 50.0 * MEASURED_S
    assert result.unanswered == 0, result.to_json()  # every percept set answered, whatever the load
    assert result.executor_rss_growth_mib <= TARGET_RSS_GROWTH_MIB, result.to_json()
    timing_held = result.missed_periods == 0 and result.latency_p99_ms <= TARGET_P99_MS
    busy = max(result.load_average) > (os.cpu_count() or 1) - 0.5
    if not timing_held and (busy or result.machine_stalls != 0):
        # When the machine itself stalls a process that only sleeps for more than a period (other
        # work on the cores, a hypervisor taking the CPU), no loop keeps its period: the timing
        # targets then measure the machine, not the loop.
        pytest.xfail(
            f"the machine stalls: an idle bystander woke {result.machine_stalls} times more than one "
            f"period late (max {result.machine_stall_max_ms:.0f} ms), load "
            f"{result.load_average[0]:.1f} / {result.load_average[1]:.1f} on {os.cpu_count()} cores; "
            f"loop: {result.missed_periods} late answers, p99 {result.latency_p99_ms:.1f} ms"
        )
    assert result.missed_periods == 0, result.to_json()
    assert result.latency_p99_ms <= TARGET_P99_MS, result.to_json()
