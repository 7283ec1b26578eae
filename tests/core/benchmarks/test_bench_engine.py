"""``ebn bench engine`` at a tiny size (a smoke run; the real measurement is the benchmark)."""

from __future__ import annotations

import json

import pytest

from ebn_core import cli
from ebn_core.benchmarks.engine import measure, table
from ebn_core.commands import bench
from ebn_core.plugins import Plugin


def test_measure_reports_both_engines_on_a_tiny_network() -> None:
    row = measure(12, repetitions=30, budget_s=0.2)
    assert row.modules == 12 and row.links > 0
    assert row.engine_step_us > 0 and row.engine_tick_us > 0 and row.steps_per_tick >= 1
    assert row.reference_step_us is not None and row.ratio is not None and row.ratio > 0
    assert row.engine_bytes > 0
    assert 0 < row.engine_step_us <= row.engine_step_median_us
    assert 0 < row.engine_tick_us <= row.engine_tick_median_us
    assert row.reference_step_median_us is not None and row.reference_step_us is not None
    assert row.ratio == row.reference_step_us / row.engine_step_us  # on the minima
    skipped = measure(12, repetitions=10, budget_s=0.1, reference_max_links=0)
    assert skipped.reference_step_us is None and skipped.ratio is None
    text = table([row, skipped])
    assert "ref step us" in text and f"{row.links:,}" in text


def test_trivial_shaped_rows_give_both_ratios_in_one_run(capsys: pytest.CaptureFixture[str]) -> None:
    # a trivial-shaped network spreads through the literals; its row times the engine's per-link
    # passes and the reference (its step) on the same network in the same run, as ratios
    row = measure(300, repetitions=20, budget_s=0.2, shape="trivial")
    assert row.shape == "trivial" and row.spreading == "literals" and row.links > 20_000
    assert row.links_step_us is not None and row.links_ratio == row.links_step_us / row.engine_step_us
    assert row.reference_step_us is not None and row.ratio == row.reference_step_us / row.engine_step_us
    assert row.reference_tick_us is None  # ten reference steps of seconds each at real sizes
    text = table([measure(12, repetitions=10, budget_s=0.1), row])
    assert "links/lit" in text and "     300 " in text.split("links/lit")[1]
    assert cli.main(["bench", "engine", "--sizes", "5", "--trivial", "40", "--json", "--budget", "0.05"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert [(r["modules"], r["shape"]) for r in rows] == [(5, "random"), (40, "trivial")]
    assert cli.main(["bench", "engine", "--trivial", "x"]) == 2


def test_bench_engine_prints_json_rows(capsys: pytest.CaptureFixture[str]) -> None:
    arguments = ["--sizes", "5,15", "--trivial", "", "--json", "--repetitions", "20", "--budget", "0.1"]
    status = cli.main(["bench", "engine", *arguments])
    assert status == 0
    rows = json.loads(capsys.readouterr().out)
    assert [row["modules"] for row in rows] == [5, 15]
    for row in rows:
        for key in (
            "modules",
            "links",
            "engine_step_us",
            "engine_tick_us",
            "reference_step_us",
            "ratio",
            "engine_step_median_us",
            "engine_tick_median_us",
            "engine_batches",
        ):
            assert key in row


def test_bench_rejects_bad_sizes_and_reports_missing_benchmarks(
    capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    assert cli.main(["bench", "engine", "--sizes", "ten"]) == 2
    registered = bench.discover

    def without_sim(group: str) -> dict[str, Plugin]:
        return {**registered(group), "sim": Plugin("sim", "ebn_core.benchmarks.not_written_yet", "test")}

    monkeypatch.setattr(bench, "discover", without_sim)
    assert cli.main(["bench", "sim"]) == 2
    assert "ebn bench sim: not available" in capsys.readouterr().err
