"""``ebn bench sim --world striker``: the striker world's speed lines, measured for real (small)."""

from __future__ import annotations

from ebn_core.benchmarks import striker


def test_the_striker_benchmark_measures_speed_and_the_ratio_to_bare_mujoco() -> None:
    results = striker.measure(episodes=1, control_steps=200)
    for obstacles in (0, 5):
        assert results[f"striker_{obstacles}_obstacles_x_real_time"] > 10.0
    assert results["striker_bare_mj_step_control_step_us"] > 0.0
    # the world adds its outcome and percepts to MuJoCo's 20 physics steps; timings on a shared
    # machine scatter by tens of percent, so only a sane ratio is checked here
    assert 0.5 < results["striker_world_over_bare_ratio"] < 20.0
    lines = striker.report(results)
    assert any("800x" in line for line in lines) and any("ratio" in line for line in lines)
