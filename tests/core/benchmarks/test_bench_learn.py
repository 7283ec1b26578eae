"""``ebn bench learn --json``: the from-bags row carries its baseline and ratios (a smoke run, no timing)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from ebn_core import cli
from ebn_core.benchmarks.bag_reading import bare_read, mcap_files, measure_imports, record_bags


def test_bench_learn_json_has_the_bare_baseline_and_the_ratios(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    folder = record_bags(tmp_path / "bags", 6, seed=1)
    arguments = ["--counts", "", "--synthetic-steps", "0", "--bags", str(folder), "--rounds", "2"]
    arguments += ["--skip-imports", "--json"]
    assert cli.main(["bench", "learn", *arguments]) == 0
    data = json.loads(capsys.readouterr().out)
    row = data["from_bags"]
    assert row["bags"] == row["demonstrations"] == 6 and row["skipped"] == 0 and row["rounds"] == 2
    assert row["messages"] == bare_read(mcap_files(sorted(folder.iterdir())))
    for stage in ("bare_read_s", "read_s", "learn_s", "skill_read_s"):
        assert 0 < row[stage]["min"] <= row[stage]["median"]
    read_ratio = row["read_s"]["min"] / row["bare_read_s"]["min"]  # of the rounded times
    assert row["read_ratio"] == pytest.approx(read_ratio, rel=0.01, abs=0.002)
    learn_ratio = row["learn_s"]["min"] / row["bare_read_s"]["min"]  # of the rounded times
    assert row["learn_ratio"] == pytest.approx(learn_ratio, rel=0.01, abs=0.002)
    skill_ratio = row["skill_read_s"]["min"] / row["bare_read_s"]["min"]
    assert row["skill_read_ratio"] == pytest.approx(skill_ratio, rel=0.01, abs=0.002)
    versus = row["skill_read_s"]["min"] / row["read_s"]["min"]  # --skill against the paper's read
    assert row["skill_vs_read"] == pytest.approx(versus, rel=0.01, abs=0.002)
    assert row["targets"] == {"read_ratio": 2.0, "learn_ratio": 3.0, "skill_vs_read": 1.1}
    # learn_ratio >= read_ratio holds on a quiet machine only (separate rounds): not asserted here
    assert row["read_ratio_median"] > 0 and row["learn_ratio"] > 0
    assert data["imports"] is None  # --skip-imports


def test_ebn_learn_imports_neither_rosbags_nor_numba(tmp_path: Path) -> None:
    folder = record_bags(tmp_path / "bags", 6, seed=1)
    imports = measure_imports(folder, modules=("rosbags",))
    assert imports["modules_s"]["rosbags"] > 0
    learn = imports["ebn_learn"]
    assert learn["process_s"] > 0 and learn["imports_s"] > 0 and learn["stages_s"] > 0
    # ebn learn reads bags without rosbags and never loads the engine's numba kernels
    assert "sklearn" in learn["heavy_modules"]
    assert "rosbags" not in learn["heavy_modules"] and "numba" not in learn["heavy_modules"]


def test_ebn_learn_with_a_skill_reads_bags_without_rosbags(tmp_path: Path) -> None:
    # one way to read a bag: the skill's percepts come from the same reader and CDR decoders
    import subprocess
    import sys

    folder = record_bags(tmp_path / "bags", 3, seed=1)
    arguments = ["learn", str(folder), "--skill", "go_to_ball", "-o", str(tmp_path / "n.yaml"), "--json"]
    code = (
        f"import sys\nfrom ebn_core.cli import main\nstatus = main({arguments!r})\n"
        "print('status', status, 'rosbags' in sys.modules)"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert done.stdout.splitlines()[-1] == "status 0 False"
