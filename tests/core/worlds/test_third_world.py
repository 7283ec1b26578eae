"""A third world, defined in tests (ebn_testing.court_world) and registered from there, runs through
``ebn record``, ``ebn learn``, ``ebn experiment``, ``ebn render``, ``ebn report`` and ``ebn bench
sim`` with no core file edited for it (the sim node with the executor over ROS:
tests/ros/test_third_world_over_ros.py)."""

from __future__ import annotations

import csv
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

from ebn_core.cli import main
from ebn_core.ebn.network_file import load_network
from ebn_core.ebn.policy import NetworkPolicy
from ebn_core.skills.bag_source import read_demonstration_bag
from ebn_core.worlds import registry
from ebn_core.worlds.demonstration import Situation
from ebn_testing import REPO
from ebn_testing.court_world import EXPERIMENT, SPEC, CourtTeacher, registered_court


def bags_in(directory: Path) -> list[Path]:
    return sorted(p for p in directory.iterdir() if p.is_dir())


@pytest.mark.slow  # ~6 s: every command once, end to end (matplotlib for render and report)
def test_the_court_records_learns_and_runs_its_experiment_through_the_commands(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bags, network, results = tmp_path / "bags", tmp_path / "court.yaml", tmp_path / "results"
    with registered_court() as court:
        assert EXPERIMENT in registry.experiments()
        record = ["record", "--experiment", EXPERIMENT, "--n", "30", "--seed", "1", "--out", str(bags)]
        assert main([*record, "--quiet"]) == 0
        expected = court.record(EXPERIMENT, 30, 1)
        read = [read_demonstration_bag(bag) for bag in bags_in(bags)]
        read.sort(key=lambda d: d.situation.index)
        assert all(a.same_as(b) for a, b in zip(read, expected, strict=True))  # bit for bit
        assert main(["learn", str(bags), "--goals", "go_to_ball", "-o", str(network), "--quiet"]) == 0
        learned = NetworkPolicy(load_network(network))
        tests = court.situations(EXPERIMENT, "test", count=5)
        assert sum(court.run_episode(s, learned).succeeded for s in tests) >= 3  # it learned to go

        run = ["experiment", EXPERIMENT, "--quick", "--seeds", "1", "--tests", "5", "--jobs", "1"]
        assert main([*run, "--no-progress", "--out", str(results)]) == 0
        assert f"{EXPERIMENT}: 2 points" in capsys.readouterr().out
        with (results / EXPERIMENT / "results.csv").open() as stream:
            rows = list(csv.DictReader(stream))
        assert [(row["variant"], row["training_size"]) for row in rows] == [("ebn", "30")] * 5 + [
            ("teacher", "0")
        ] * 5
        # the teacher's rows are the teacher's episodes, seeded as the suite says
        from ebn_core.worlds.teacher import teacher_seed

        for row, situation in zip(rows[5:], tests, strict=True):
            episode = court.run_episode(situation, CourtTeacher(teacher_seed(10_001, situation.index)))
            assert row["situation"] == situation.name and row["steps"] == str(episode.steps)
            assert row["success"] == str(int(episode.succeeded))
        # ebn render draws a court situation run by its teacher, and a recorded court bag
        picture = tmp_path / "court.png"
        assert main(["render", "--experiment", EXPERIMENT, "--index", "2", "-o", str(picture)]) == 0
        assert main(["render", str(bags_in(bags)[0]), "-o", str(tmp_path / "bag.png")]) == 0
        assert picture.is_file() and (tmp_path / "bag.png").is_file()
        # ebn report gives the court's experiment its section, built from its results
        assert main(["report", str(results), "-o", str(results / "results.md")]) == 0
        report = (results / "results.md").read_text()
        assert (
            f"## {EXPERIMENT}: the court" in report and (results / "figures" / "court1_success.png").is_file()
        )
        # its run's line says its own test size, not "the paper's size" (nor "1 processes")
        assert "- court1: 1 training seeds, 5 test situations per set (quick mode); run of" in report
        assert "on 1 process, finished" in report
    assert "court" not in [world.name for world in registry.registered()]


def test_another_process_finds_the_court_through_ebn_worlds(tmp_path: Path) -> None:
    environment = dict(os.environ)
    environment["EBN_WORLDS"] = SPEC
    environment["PYTHONPATH"] = os.pathsep.join([str(REPO / "tests"), environment.get("PYTHONPATH", "")])
    command = [sys.executable, "-m", "ebn_core.cli", "record", "--experiment", EXPERIMENT, "--n", "2"]
    done = subprocess.run(
        [*command, "--out", str(tmp_path), "--quiet"],
        env=environment,
        capture_output=True,
        text=True,
        check=False,
    )
    assert done.returncode == 0, done.stderr
    from ebn_core.worlds.teacher import teacher_seed

    names = [f"court1-train-s7000-{k:04d}-t{teacher_seed(1, k)}" for k in (0, 1)]
    assert [p.name for p in bags_in(tmp_path)] == names
    wrong = dict(environment, EBN_WORLDS="ebn_testing.court_world:NOTHING")
    done = subprocess.run(command, env=wrong, capture_output=True, text=True, check=False)
    # a world that cannot be loaded is one line and status 2, no traceback
    assert done.returncode == 2, done.stderr
    line = "ebn record: world 'ebn_testing.court_world:NOTHING': "
    assert done.stderr.strip() == line + "ebn_testing.court_world has no attribute 'NOTHING'"


def test_ebn_bench_sim_measures_a_registered_world_through_its_interface(
    capsys: pytest.CaptureFixture[str],
) -> None:
    import json

    with registered_court():
        assert main(["bench", "sim", "--world", "court", "--episodes", "5", "--repeat", "1", "--json"]) == 0
    measured = json.loads(capsys.readouterr().out)
    assert set(measured) == {"court.court1.episodes_per_s", "court.court1.steps_per_s"}
    assert measured["court.court1.steps_per_s"] > measured["court.court1.episodes_per_s"] > 0


def test_a_registered_worlds_own_skill_is_read_back_from_the_episode_messages() -> None:
    import dataclasses

    from ebn_core.io.wire import TopicsError, episode_start_values, situation_from_values
    from ebn_core.worlds.registry import SituationSet, register, unregister
    from ebn_testing.court_world import CourtWorld

    class Pitch(CourtWorld):
        name = "pitch"
        situation_sets = (SituationSet("pitch1", "a pitch", "pitch_ball", training_count=1),)

    paper = registry.world("paper")  # a paper situation, relabelled with the new skill
    situation = dataclasses.replace(paper.situations("exp1", "test", count=1)[0], skill="pitch_ball")
    values = episode_start_values(situation)
    with pytest.raises(TopicsError, match="episode key 'skill' is 'pitch_ball', expected one of go_to_ball"):
        situation_from_values(values)
    register(Pitch())
    try:
        assert situation_from_values(values) == situation
    finally:
        unregister("pitch")


@pytest.mark.slow  # ~2.4 s: ebn record, then ebn learn twice (scikit-learn's import)
def test_a_world_with_a_skill_of_its_own_is_learned_through_a_skill_file_named_so(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # docs/architecture.md, "A world": a set's skill is how its bags are read
    import dataclasses

    from ebn_core.worlds.registry import SituationSet, register, unregister
    from ebn_testing.court_world import COURT_WORLD, CourtWorld

    class Pitch(CourtWorld):
        name = "pitch"
        situation_sets = (SituationSet("pitch1", "a pitch", "pitch_ball", training_count=20),)

        def situations(self, name: str, split: str, **options: Any) -> list[Situation]:
            court = COURT_WORLD.situations(EXPERIMENT, split, **options)
            return [dataclasses.replace(s, experiment=name, skill="pitch_ball") for s in court]

    register(Pitch())
    try:
        bags = tmp_path / "bags"
        assert main(["record", "--experiment", "pitch1", "--n", "12", "--out", str(bags), "--quiet"]) == 0
        capsys.readouterr()
        assert main(["learn", str(bags), "--goals", "go_to_ball", "-o", str(tmp_path / "a.yaml")]) == 1
        assert "holds skill 'pitch_ball', not 'go_to_ball'" in capsys.readouterr().err
        skill = tmp_path / "pitch_ball.yaml"
        skill.write_text("format: ebn-skill\nversion: 1\nextends: go_to_ball\nname: pitch_ball\n")
        assert main(["learn", str(bags), "--skill", str(skill), "-o", str(tmp_path / "b.yaml")]) == 0
        network = load_network(tmp_path / "b.yaml")
        assert network.skill is not None and network.skill["name"] == "pitch_ball"
        assert len(network.modules) >= 2
    finally:
        unregister("pitch")
