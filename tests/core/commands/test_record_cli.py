"""``ebn record``, ``ebn experiment teacher`` and ``ebn bench sim`` from the command line."""

from __future__ import annotations

import argparse
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from ebn_core.cli import main
from ebn_core.experiments.reference import teacher_reference
from ebn_core.io.bags import bag_teacher
from ebn_core.skills.bag_source import read_demonstration_bag
from ebn_core.worlds.episode import record_demonstrations


def bags_in(directory: Path) -> list[Path]:
    return sorted(p for p in directory.iterdir() if p.is_dir())


def test_record_writes_the_teachers_demonstrations(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "exp1"
    assert main(["record", "--experiment", "exp1", "--n", "4", "--seed", "7", "--out", str(out)]) == 0
    captured = capsys.readouterr()
    assert "wrote 4 bags" in captured.out and "4/4 demonstrations" in captured.err
    expected = record_demonstrations("exp1", 4, seed=7)
    read = sorted((read_demonstration_bag(b) for b in bags_in(out)), key=lambda d: d.situation.index)
    assert all(a.same_as(b) for a, b in zip(read, expected, strict=True))


def test_record_with_the_person_teacher_writes_its_d(tmp_path: Path) -> None:
    out = tmp_path / "person"
    args = ["record", "--n", "4", "--seed", "7", "--teacher", "person", "--out", str(out), "--quiet"]
    assert main(args) == 0
    expected = record_demonstrations("exp1", 4, seed=7, teacher="person")
    read = sorted((read_demonstration_bag(b) for b in bags_in(out)), key=lambda d: d.situation.index)
    assert all(a.same_as(b) for a, b in zip(read, expected, strict=True))
    assert {d.metadata["reaction_steps"] for d in read} <= {"1", "2"}
    assert {bag_teacher(b) for b in bags_in(out)} == {"person"}


def test_record_for_a_skill_file_labels_files_and_reads_back_its_bags(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from ebn_core.io.bags import read_bag
    from ebn_core.skills.skill_file import load_skill

    monkeypatch.chdir(tmp_path)
    skill_text = "format: ebn-skill\nversion: 1\nname: my_ball\nextends: go_to_ball\n"
    (tmp_path / "my_ball.yaml").write_text(skill_text)
    assert main(["record", "--n", "3", "--seed", "7", "--skill", "my_ball.yaml", "--quiet"]) == 0
    bags = bags_in(tmp_path / "bags" / "my_ball")  # filed under the skill's name, not the situation's
    assert len(bags) == 3
    assert {read_bag(b).custom_data["skill"] for b in bags} == {"my_ball"}
    skill = load_skill(tmp_path / "my_ball.yaml")
    read = sorted((read_demonstration_bag(b, skill) for b in bags), key=lambda d: d.situation.index)
    expected = record_demonstrations("exp1", 3, seed=7)
    assert [d.skill for d in read] == ["my_ball"] * 3
    assert all(np.array_equal(a.percepts, b.percepts) for a, b in zip(read, expected, strict=True))
    assert [a.commands for a in read] == [b.commands for b in expected]


def test_record_for_a_skill_the_world_cannot_feed_is_one_line_and_keeps_no_bag(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "striker_bags"
    # the striker's skill reads /goal, which the paper's world never publishes
    assert main(["record", "--n", "2", "--skill", "striker", "--out", str(out), "--quiet"]) == 2
    message = capsys.readouterr().err.strip()
    assert len(message.splitlines()) == 1 and "--skill striker" in message and "/goal" in message
    assert not any(out.iterdir())
    # several training sets: which one the skill is for is not said
    assert main(["record", "--experiment", "exp3", "--skill", "go_to_ball", "--out", str(out)]) == 2
    assert "2 training sets" in capsys.readouterr().err


def test_record_never_overwrites(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "bags"
    for _ in range(2):
        assert main(["record", "--n", "2", "--out", str(out), "--quiet"]) == 0
    assert len(bags_in(out)) == 4
    assert "suffix" in capsys.readouterr().out


def test_record_avoidance_with_two_resources(tmp_path: Path) -> None:
    code = main(
        ["record", "--experiment", "exp2", "--n", "2", "--resources", "2", "--out", str(tmp_path), "--quiet"]
    )
    assert code == 0
    demonstrations = [read_demonstration_bag(b) for b in bags_in(tmp_path)]
    assert {d.skill for d in demonstrations} == {"avoid_obstacle"}
    assert {d.resources for d in demonstrations} == {2}


def test_record_usage_errors_are_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["record", "--n", "0", "--out", str(tmp_path)]) == 2
    assert "--n must be at least 1" in capsys.readouterr().err
    a_file = tmp_path / "file"
    a_file.write_text("x")
    assert main(["record", "--n", "1", "--out", str(a_file)]) == 2
    assert "is a file" in capsys.readouterr().err
    assert main(["record", "--n", "1", "--scenario-seed", "1001", "--out", str(tmp_path / "x")]) == 2
    assert "test seed" in capsys.readouterr().err
    # bad input is status 2 (it was 1, as for a bag that cannot be written), as argparse's own
    assert main(["record", "--n", "1", "--scenario-seed", "1001", "--out", str(tmp_path / "y")]) == 2
    capsys.readouterr()
    assert not (tmp_path / "y").exists() or not any((tmp_path / "y").iterdir())


def test_a_teacher_the_world_lacks_is_bad_input(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from ebn_testing.court_world import registered_court

    with registered_court():
        assert (
            main(
                [
                    "record",
                    "--experiment",
                    "court1",
                    "--n",
                    "1",
                    "--teacher",
                    "person",
                    "--out",
                    str(tmp_path),
                ]
            )
            == 2
        )
    assert (
        capsys.readouterr().err.strip()
        == "ebn record: --teacher person: the court world's teachers are scripted"
    )


def test_sigterm_keeps_every_finished_bag(tmp_path: Path) -> None:
    out = tmp_path / "interrupted"
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    process = subprocess.Popen(
        [sys.executable, "-m", "ebn_core.cli", "record", "--n", "360", "--out", str(out), "--quiet"],
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    try:
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline and (not out.exists() or len(bags_in(out)) < 5):
            time.sleep(0.05)
        process.send_signal(signal.SIGTERM)
        process.wait(timeout=10)
    finally:
        if process.poll() is None:
            process.kill()
    assert process.returncode == 130
    bags = bags_in(out)
    assert 5 <= len(bags) < 360
    for bag in bags:  # none half-written
        assert read_demonstration_bag(bag).outcome == "success"


def test_teacher_reference_matches_the_protocol() -> None:
    rows = {(r.test_set, r.behaviour): r for r in teacher_reference(100, seed=1)}
    exp1 = rows[("exp1 test", "teacher")]
    assert exp1.rate >= 0.98 and 28.0 <= exp1.mean_steps <= 40.0
    assert exp1.wilson_low <= exp1.rate <= exp1.wilson_high
    assert rows[("exp2 test", "teacher")].rate >= 0.95
    for obstacles, walker_rate in ((6, 0.42), (8, 0.31), (10, 0.23)):
        teacher = rows[(f"exp3 test, {obstacles} obstacles", "teacher")]
        walker = rows[(f"exp3 test, {obstacles} obstacles", "walker")]
        assert teacher.situations == 300
        assert 0.1 <= teacher.rate <= 0.6  # mostly oscillating between turning away and back
        assert abs(walker.rate - walker_rate) <= 0.08  # the protocol's check of the placement
        assert walker.timeouts == 0  # the walker either arrives or collides


def test_experiment_teacher_command_prints_json(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["experiment", "teacher", "--json", "--no-walker", "--seed", "2"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert [r["test_set"] for r in rows][:2] == ["exp1 test", "exp2 test"]
    assert all(r["behaviour"] == "teacher" for r in rows)


def test_experiment_teacher_quick_runs_ten_situations_per_set(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["experiment", "teacher", "--quick", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert len(rows) == 2 + 2 * 3  # exp1, exp2, and teacher + walker on each exp3 obstacle count
    assert all(r["situations"] == 10 for r in rows)


def test_bench_sim_reports_the_targets(capsys: pytest.CaptureFixture[str]) -> None:
    from ebn_core.benchmarks import sim

    parser = argparse.ArgumentParser()
    sim.add_arguments(parser)
    assert sim.run(parser.parse_args(["--steps", "2000", "--repeat", "1"])) == 0
    out = capsys.readouterr().out
    assert "<= 10 us" in out and "<= 0.5 s" in out and "episodes/s" in out
