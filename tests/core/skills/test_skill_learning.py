"""The core speaks a skill's percepts: learning, network files and the policy under other names."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml

from ebn_core.cli import main
from ebn_core.ebn.network_file import NetworkFileError, dumps_network, load_network, loads_network
from ebn_core.ebn.policy import NetworkPolicy
from ebn_core.io.bag_folders import load_demonstrations
from ebn_core.learning.learner import Learner, LearnError
from ebn_core.learning.tree import TreePolicy, load_tree, save_tree
from ebn_core.skills.bag_source import demonstration_reader
from ebn_core.skills.skill_file import load_skill, resolve_skill_path, skill_from_dict
from ebn_core.worlds.episode import record_demonstrations
from ebn_testing import REPO

SAMPLE = REPO / "bags" / "sample"


def test_learning_with_the_shipped_skill_gives_the_paper_network_plus_the_skill(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    plain, skilled = tmp_path / "plain.yaml", tmp_path / "skilled.yaml"
    assert (
        main(
            [
                "learn",
                str(SAMPLE),
                "--goals",
                "go_to_ball",
                "-o",
                str(plain),
                "--tree-out",
                str(tmp_path / "a.json"),
            ]
        )
        == 0
    )
    assert (
        main(
            [
                "learn",
                str(SAMPLE),
                "--skill",
                "go_to_ball",
                "-o",
                str(skilled),
                "--tree-out",
                str(tmp_path / "b.json"),
            ]
        )
        == 0
    )
    capsys.readouterr()
    a, b = yaml.safe_load(plain.read_text()), yaml.safe_load(skilled.read_text())
    assert "skill" not in a and "percepts" not in a and "actions" not in a
    assert b.pop("skill") == yaml.safe_load(resolve_skill_path("go_to_ball").read_text())
    assert a == b
    assert (tmp_path / "a.json").read_text() == (tmp_path / "b.json").read_text()
    network = load_network(skilled)
    assert network.skill is not None and skill_from_dict(network.skill, "net").name == "go_to_ball"


def _near_skill() -> Any:
    """The go-to-ball skill read with other percepts: the ball's x and y in cm, and a derived one."""
    document = yaml.safe_load(resolve_skill_path("go_to_ball").read_text())
    document["name"] = "ball_xy"
    ball = document["percepts"]["ball.distance"]
    document["percepts"] = {
        "ball.x": {**ball, "extractor": "x", "units": "cm"},
        "ball.y": {**ball, "extractor": "y", "units": "cm"},
        "ball.range": {**ball, "extractor": "distance", "units": "cm"},
    }
    document["derived"] = {"ball.side": {"operation": "absolute", "of": ["ball.y"], "units": "cm"}}
    document["goals"] = {
        "propositions": {
            "near": {"percept": "ball.range", "at_most": 30, "soft": 10},
            "ahead": {"percept": "ball.x", "at_least": 0, "soft": 5},
        },
        "goals": [{"name": "ball_xy", "condition": ["near", "ahead"], "importance": 1.0}],
    }
    return skill_from_dict(document, "ball_xy.yaml")


def test_one_bag_learned_again_with_other_percepts(tmp_path: Path) -> None:
    skill = _near_skill()
    demonstrations, skipped = load_demonstrations([SAMPLE], read=demonstration_reader(skill))
    assert not skipped and len(demonstrations) == 30
    first = demonstrations[0]
    assert first.percept_names == ("ball.x", "ball.y", "ball.range", "ball.side")
    assert np.array_equal(first.percepts[:, 3], np.abs(first.percepts[:, 1]))
    result = Learner(skill.goals, skill=skill).fit(demonstrations)
    network = result.network
    assert network.percept_names == skill.percept_names
    assert {p.membership.percept for p in network.propositions if p.membership} <= set(skill.percept_names)
    text = dumps_network(network)
    again = loads_network(text, "again.yaml")
    assert again == network and "percepts: [ball.x, ball.y, ball.range, ball.side]" in text
    policy = NetworkPolicy(again)
    commands = [policy(row) for row in first.percepts[:-1]]
    assert any(not command.is_idle for command in commands)
    assert result.tree is not None
    save_tree(result.tree, tmp_path / "tree.json")
    tree = load_tree(tmp_path / "tree.json")
    assert tree.percept_names == skill.percept_names
    assert json.loads((tmp_path / "tree.json").read_text())["percept_names"] == list(skill.percept_names)
    TreePolicy(tree)(first.percepts[0])


def test_demonstrations_of_different_percepts_are_not_learned_together() -> None:
    skill = _near_skill()
    other, _ = load_demonstrations([SAMPLE], read=demonstration_reader(skill))
    paper = record_demonstrations("exp1", 3, seed=1)
    with pytest.raises(LearnError, match="demonstrations perceive different percepts"):
        Learner("go_to_ball").fit([*paper, other[0]])


def test_a_skill_with_actions_beyond_the_papers_learns_with_its_own_resources() -> None:
    document = yaml.safe_load(resolve_skill_path("go_to_ball").read_text())
    document["actions"]["jump"] = {"twist": {"linear.x": 3.0}, "resources": ["translation"]}
    skill = skill_from_dict(document, "jump.yaml")
    # the bags' /cmd_vel read through the skill's actions: a walk is no jump (3 m/s), so none
    demonstrations, _ = load_demonstrations([SAMPLE], read=demonstration_reader(skill))
    network = Learner(skill.goals, skill=skill).fit(demonstrations).network
    assert [r.name for r in network.resources] == ["translation", "rotation"]
    assert network.action_names == ("walk", "turn_left", "turn_right", "jump")
    needs = {module.action: module.resources for module in network.modules}
    assert needs["walk"] == {"translation": 1} and needs["turn_left"] == {"rotation": 1}
    assert "jump" not in needs


def test_a_network_file_checks_memberships_and_actions_against_its_declared_names() -> None:
    network = Learner("go_to_ball").fit(record_demonstrations("exp1", 6, seed=2)).network
    renamed = replace(network, percept_names=("a", "b", "c", "d"))
    with pytest.raises(
        NetworkFileError, match=r"membership.percept: unknown percept 'ball.\w+'; expected one of a, b"
    ):
        loads_network(dumps_network(renamed), "n.yaml")
    other = replace(network, action_names=("forward",))
    with pytest.raises(NetworkFileError, match=r"action: unknown action '\w+'; expected one of forward"):
        loads_network(dumps_network(other), "n.yaml")
    document = yaml.safe_load(dumps_network(network))
    document["percepts"] = ["ball.distance", "ball.distance"]
    with pytest.raises(NetworkFileError, match="percepts: names must be unique"):
        loads_network(yaml.safe_dump(document), "n.yaml")
    document["percepts"] = None
    document["skill"] = "go_to_ball"
    with pytest.raises(NetworkFileError, match="skill: expected the skill file's mapping"):
        loads_network(yaml.safe_dump(document), "n.yaml")


def test_ebn_learn_with_a_new_skill_file_and_a_bag_without_its_topic(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    document = yaml.safe_load(resolve_skill_path("go_to_ball").read_text())
    document["name"] = "scan_skill"
    document["percepts"]["wall.range"] = {
        "topic": "/scan",
        "type": "sensor_msgs/msg/LaserScan",
        "extractor": "min_range",
        "units": "mm",
    }
    path = tmp_path / "scan.yaml"
    path.write_text(yaml.safe_dump(document, sort_keys=False))
    load_skill(path)
    status = main(["learn", str(SAMPLE), "--skill", str(path), "-o", str(tmp_path / "n.yaml")])
    err = capsys.readouterr().err
    assert status == 1
    assert "no topic /scan (the skill scan_skill reads it)" in err
