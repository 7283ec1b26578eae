"""``ebn learn`` end to end: bags in, network file out; skipped inputs, refusals, exit codes."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from ebn_core.cli import main
from ebn_core.ebn.network_file import load_network
from ebn_core.ebn.policy import NetworkPolicy
from ebn_core.learning.tree import TreePolicy
from ebn_testing import REPO

SAMPLE = REPO / "bags" / "sample"


@pytest.fixture(scope="module")
def sample_copy(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Ten of the committed sample bags and a corrupt one, in a fresh folder."""
    if not SAMPLE.is_dir():
        pytest.skip("bags/sample is missing")
    folder = tmp_path_factory.mktemp("bags")
    for bag in sorted(path for path in SAMPLE.iterdir() if path.is_dir())[:10]:
        shutil.copytree(bag, folder / bag.name)
    broken = folder / "zz-broken"
    broken.mkdir()
    (broken / "metadata.yaml").write_text("this is: [not a bag\n")
    return folder


def test_network_learned_from_the_sample_bags_loads_shows_and_runs(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    if not SAMPLE.is_dir():
        pytest.skip("bags/sample is missing")
    output, tree = tmp_path / "net.yaml", tmp_path / "tree.json"
    status = main(["learn", str(SAMPLE), "--goals", "go_to_ball", "-o", str(output), "--tree-out", str(tree)])
    text = capsys.readouterr().out
    assert status == 0
    assert "learned from 30 demonstrations" in text and "links: goal" in text and "accuracy" in text
    network = load_network(output)
    assert len(network.modules) >= 3
    assert network.source["demonstrations"] == 30
    policy = NetworkPolicy(network)
    command = policy([2000.0, 60.0, 5000.0, 0.0])
    assert command.turn == 1  # the ball is far to the left: turn left
    assert TreePolicy(tree)(np.array([2000.0, -60.0, 5000.0, 0.0])).turn == -1
    try:
        from ebn_core.commands import show  # noqa: F401  (the engine engineer's command)
    except ImportError:
        return
    assert main(["show", str(output)]) == 0


def test_a_corrupt_bag_is_skipped_with_one_line_and_exit_3(
    sample_copy: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    output = tmp_path / "net.yaml"
    status = main(["learn", str(sample_copy), "--goals", "go_to_ball", "-o", str(output)])
    text = capsys.readouterr().out
    assert status == 3
    assert output.exists()
    lines = [line for line in text.splitlines() if "zz-broken" in line]
    assert len(lines) == 1 and lines[0].strip().startswith(str(sample_copy / "zz-broken"))


def test_json_report_and_refusing_to_overwrite(
    sample_copy: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    output = tmp_path / "net.yaml"
    assert main(["learn", f"{sample_copy}/exp1*", "--goals", "go_to_ball", "-o", str(output), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["demonstrations"] == 10 and data["skipped"] == []
    assert set(data["times_s"]) >= {"read", "discretize", "modules", "effects"}
    assert data["links"]["goal"] >= 1
    before = output.read_text()
    assert main(["learn", str(sample_copy), "--goals", "go_to_ball", "-o", str(output)]) == 1
    assert "exists; use --force" in capsys.readouterr().err
    assert output.read_text() == before
    assert (
        main(
            [
                "learn",
                str(sample_copy),
                "--goals",
                "go_to_ball",
                "-o",
                str(output),
                "--force",
                "--method",
                "trivial",
                "--discretization",
                "expert",
            ]
        )
        == 3
    )


def test_zero_usable_demonstrations_is_a_clear_error(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    empty = tmp_path / "nothing"
    empty.mkdir()
    assert main(["learn", str(empty), "--goals", "go_to_ball", "-o", str(tmp_path / "n.yaml")]) == 1
    error = capsys.readouterr().err
    assert "no usable demonstrations" in error and "Traceback" not in error
    assert not (tmp_path / "n.yaml").exists()


def test_wrong_skill_and_unknown_goals_are_refused(
    sample_copy: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    status = main(["learn", str(sample_copy), "--goals", "avoid_obstacle", "-o", str(tmp_path / "a.yaml")])
    assert status == 1
    assert "holds skill 'go_to_ball'" in capsys.readouterr().err
    # a goals file that is not there is bad input: status 2, nothing written
    assert main(["learn", str(sample_copy), "--goals", "no_such_goals", "-o", str(tmp_path / "b.yaml")]) == 2
    assert "not a shipped goals name" in capsys.readouterr().err
    assert not (tmp_path / "b.yaml").exists()


def test_a_misspelled_discretization_lists_the_choices(
    sample_copy: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    argv = ["learn", str(sample_copy), "--goals", "go_to_ball", "--discretization", "expret"]
    assert main([*argv, "-o", str(tmp_path / "n.yaml")]) == 1
    error = capsys.readouterr().err
    assert error.count("\n") == 1 and error.startswith("ebn learn: expret:")
    assert "'mdlp'" in error and "'expert'" in error and "discretization file" in error
    assert not (tmp_path / "n.yaml").exists()


def test_learn_and_replay_count_the_same_steps_idle_ones_included(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """The issue's "learn counted 86 steps where replay counted 161 for the same two bags": a
    person's bags hold idle steps (the deadman let go for a while); both commands count every
    recorded step and say how many were idle."""
    from ebn_core.io.bags import write_demonstration_bag
    from ebn_core.worlds.actions import IDLE, Command
    from ebn_core.worlds.episode import run_episode
    from ebn_core.worlds.scenarios import situations
    from ebn_core.worlds.teacher import Teacher

    class Pausing:
        """The scripted teacher who lets go of the stick for ``pause`` steps after step 5."""

        def __init__(self, seed: int, pause: int) -> None:
            self.teacher, self.pause, self.step, self.seed = (
                Teacher(seed=seed, skill="go_to_ball"),
                pause,
                0,
                seed,
            )
            self.uses_exact_percepts = True

        def reset(self, situation: object) -> None:
            self.teacher.reset(situation)  # type: ignore[arg-type]

        def __call__(self, percepts: object) -> Command:
            self.step += 1
            command = self.teacher(percepts)  # type: ignore[arg-type]
            return IDLE if 5 < self.step <= 5 + self.pause else command

    folder = tmp_path / "bags"
    recorded = []
    for k, situation in enumerate(situations("exp1", "train", count=2)):
        episode = run_episode(situation, Pausing(seed=40 + k, pause=20 + 10 * k))
        recorded.append(episode)
        write_demonstration_bag(episode, folder)
    steps = sum(d.steps for d in recorded)
    idle = sum(d.idle_steps for d in recorded)
    assert idle >= 50
    network = tmp_path / "net.yaml"
    assert main(["learn", str(folder), "--goals", "go_to_ball", "-o", str(network), "--json"]) == 0
    learned = json.loads(capsys.readouterr().out)
    assert main(["replay", str(folder), "--network", str(network), "--json"]) == 0
    replayed = json.loads(capsys.readouterr().out)
    assert learned["steps"] == replayed["steps"] == steps
    assert learned["idle_steps"] == replayed["idle_steps"] == idle
    assert learned["pairs"] == steps - idle  # one resource: a pair per step that moved
    assert load_network(network).source["steps"] == steps
    assert main(["learn", str(folder), "--goals", "go_to_ball", "-o", str(network), "--force"]) == 0
    assert f"{steps} steps ({idle} idle: no pair)" in capsys.readouterr().out
    assert main(["replay", str(folder), "--network", str(network)]) == 0
    assert f"overall: {steps} steps over 2 demonstrations" in capsys.readouterr().out


def test_the_help_of_skill_names_every_shipped_skill(capsys: pytest.CaptureFixture[str]) -> None:
    # it named go_to_ball and avoid_obstacle only, while the README learns with --skill striker
    with pytest.raises(SystemExit):
        main(["learn", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    for name in ("go_to_ball", "avoid_obstacle", "striker", "striker_avoid", "striker_filtered"):
        assert f" {name}," in text or f" {name})" in text
