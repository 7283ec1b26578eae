"""`colcon test` runs each package's part of the suite and `colcon test-result` reports it."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from ebn_testing.ros import EXECUTABLES, INSTALL, LIBRARIES, require_workspace

# One quick test from each package's part (the [tool:pytest] testpaths of its setup.cfg).
QUICK = {
    "ebn_core": "threshold_sequence_and_approach",
    "ebn_sim_node": "a_bad_parameter_file_is_reported_in_one_line",
    "ebn_teach_node": "keys_follow_teleop_twist_keyboard",
    "ebn_exec_node": "executor_combines_several_network_files",
    "ebn_ros": "unknown_parameter_names_the_closest_one",
}


@pytest.mark.ros
@pytest.mark.timeout(240)
def test_colcon_test_runs_each_packages_tests_and_test_result_counts_them(tmp_path: Path) -> None:
    require_workspace()
    packages = sorted({"ebn_core", *LIBRARIES, *EXECUTABLES})
    assert set(QUICK) >= set(packages), f"add a quick test of the new package(s) to QUICK: {packages}"
    colcon = str(Path(sys.executable).parent / "colcon")
    results = tmp_path / "results"
    workspace = INSTALL.parent
    run = subprocess.run(
        [
            colcon, "--log-base", str(tmp_path / "log"), "test",
            "--base-paths", "../src", "--build-base", "build", "--install-base", "install",
            "--test-result-base", str(results), "--packages-select", *packages,
            "--event-handlers", "console_direct-", "--pytest-args", "-k", " or ".join(QUICK.values()),
        ],
        cwd=workspace, capture_output=True, text=True, timeout=220,
    )  # fmt: skip
    assert run.returncode == 0, run.stdout + run.stderr
    for package in packages:
        report = results / package / "pytest.xml"
        assert report.is_file(), f"colcon test wrote no result for {package}"
        assert 'tests="0"' not in report.read_text(), f"colcon test ran no test of {package}"
    summary = subprocess.run(
        [colcon, "test-result", "--test-result-base", str(results), "--all"],
        cwd=workspace, capture_output=True, text=True, timeout=60,
    )  # fmt: skip
    assert summary.returncode == 0, summary.stdout + summary.stderr
    assert "0 errors, 0 failures" in summary.stdout
