"""``ebn combine`` builds experiment 3's tuned variant from files, and joins two skills."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from ebn_core.cli import main
from ebn_core.ebn.combine import CombineError, combine_networks, tune_network
from ebn_core.ebn.network_file import load_network, save_network
from ebn_core.experiments.behaviours import tune_combination
from ebn_core.learning.learner import Learner
from ebn_core.skills.skill_file import resolve_skill_path
from ebn_core.worlds.episode import record_demonstrations
from ebn_core.worlds.protocol import EXP3_IMPORTANCE


@pytest.fixture(scope="module")
def networks(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    folder = tmp_path_factory.mktemp("nets")
    go = Learner("go_to_ball").fit(record_demonstrations("exp1", 30, seed=1)).network
    avoid = Learner("avoid_obstacle").fit(record_demonstrations("exp2", 40, seed=1)).network
    skill = {
        name: yaml.safe_load(resolve_skill_path(name).read_text())
        for name in ("go_to_ball", "avoid_obstacle")
    }
    from dataclasses import replace

    save_network(replace(go, skill=skill["go_to_ball"]), folder / "go.yaml")
    save_network(replace(avoid, skill=skill["avoid_obstacle"]), folder / "avoid.yaml")
    return folder / "go.yaml", folder / "avoid.yaml"


def test_the_shipped_exp3_tuning_gives_the_experiments_relevance_and_inertia_variant(
    networks: tuple[Path, Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    go, avoid = networks
    out = tmp_path / "both.yaml"
    importance = ",".join(f"{k}={v}" for k, v in EXP3_IMPORTANCE.items())
    assert (
        main(["combine", str(go), str(avoid), "--importance", importance, "--tuning", "exp3", "-o", str(out)])
        == 0
    )
    capsys.readouterr()
    built = load_network(out)
    combined = combine_networks(load_network(go), load_network(avoid), importance=dict(EXP3_IMPORTANCE))
    expected = tune_combination(combined, ("relevance", "inertia"))
    assert built.propositions == expected.propositions
    assert built.goals == expected.goals
    assert built.modules == expected.modules and built.parameters == expected.parameters
    assert built.skill is not None and built.skill["name"] == "go_to_ball.avoid_obstacle"


def test_relevance_and_parameters_from_the_command_line(
    networks: tuple[Path, Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    go, avoid = networks
    out = tmp_path / "both.yaml"
    args = [
        "combine",
        str(go),
        str(avoid),
        "--relevance",
        "go_to_ball=not obstacle_clear",
        "--parameters",
        "beta=0.7",
    ]
    assert main([*args, "-o", str(out)]) == 0
    capsys.readouterr()
    built = load_network(out)
    goal = next(g for g in built.goals if g.name == "go_to_ball")
    assert [str(literal) for literal in goal.relevance] == ["not obstacle_clear"]
    assert built.parameters.beta == 0.7


def test_bad_tuning_entries_are_one_line_naming_the_entry(networks: tuple[Path, Path]) -> None:
    combined = combine_networks(load_network(networks[0]), load_network(networks[1]))
    cases = {
        "relevance: {kick: [obstacle_clear]}": "t.yaml: relevance.kick: no such goal",
        "relevance: {go_to_ball: [nowhere]}": "t.yaml: relevance.go_to_ball: unknown proposition 'nowhere'",
        "parameters: {beta: 2}": "t.yaml: parameters.beta",
        "parameters: {bta: 0.3}": "t.yaml: parameters",
        "propositions: {far: {percept: wall.range, at_least: 1}}": "t.yaml: propositions.far.percept",
        "colour: red": "t.yaml: needs a mapping",
    }
    for text, expected in cases.items():
        with pytest.raises(CombineError) as caught:
            tune_network(combined, yaml.safe_load(text), "t.yaml")
        assert str(caught.value).startswith(expected) and "\n" not in str(caught.value), text


def test_two_skills_declaring_one_percept_differently_cannot_be_joined(
    networks: tuple[Path, Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    go, avoid = networks
    document = yaml.safe_load(avoid.read_text())
    document["skill"]["percepts"]["ball.distance"]["units"] = "m"
    changed = tmp_path / "avoid_m.yaml"
    changed.write_text(yaml.safe_dump(document, sort_keys=False))
    assert main(["combine", str(go), str(changed), "-o", str(tmp_path / "x.yaml")]) == 1
    assert (
        "combined skill: percepts.ball.distance: the two skills declare it differently"
        in capsys.readouterr().err
    )
