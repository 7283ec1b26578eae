"""``ebn bench sim --world striker``: the striker world's speed lines, measured for real (small)."""

from __future__ import annotations

import pytest

from ebn_core.benchmarks import striker


def test_the_striker_benchmark_measures_speed_and_the_ratio_to_bare_mujoco() -> None:
    results = striker.measure(episodes=1, control_steps=200)
    for obstacles in (0, 5):
        assert results[f"striker_{obstacles}_obstacles_x_real_time"] > 0.0
    assert results["striker_bare_mj_step_control_step_us"] > 0.0
    # Speed is the benchmark's verdict, not a test's (a shared machine stalls): the test checks that
    # both sides were measured and that the ratio is theirs.
    world, bare = results["striker_world_control_step_us"], results["striker_bare_mj_step_control_step_us"]
    assert world > 0.0 and results["striker_world_over_bare_ratio"] == pytest.approx(world / bare)
    lines = striker.report(results)
    assert any("800x" in line for line in lines) and any("ratio" in line for line in lines)
    for obstacles in (0, 5):
        key = f"striker_{obstacles}_obstacles"
        assert results[f"{key}_bare_x_real_time"] > 0.0
        assert results[f"{key}_episode_over_bare_ratio"] == pytest.approx(
            results[f"{key}_episode_step_us"] / results[f"{key}_bare_step_us"]
        )
    assert any("same episodes" in line for line in lines)
