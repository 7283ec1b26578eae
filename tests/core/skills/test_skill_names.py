"""A skill's own names end to end: percepts and actions the paper never used, learned, shown,
replayed and combined; a learner never labels percepts with names they do not have."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest
import yaml

from ebn_core.cli import main
from ebn_core.ebn.network_file import load_network
from ebn_core.io.bag_folders import load_demonstrations
from ebn_core.learning.learner import Learner, LearnError
from ebn_core.skills.bag_source import demonstration_reader
from ebn_core.skills.skill_file import resolve_skill_path, skill_from_dict
from ebn_testing import REPO

SAMPLE = REPO / "bags" / "sample"
RATE = 2.9670597283903604  # the paper robot's turn rate (rad/s), as the shipped skills declare it


def _seek_document(actions: dict[str, Any] | None = None) -> dict[str, Any]:
    """A skill no one shipped: the ball as a 'beacon' in cm and its 'heading', and its own actions."""
    document = yaml.safe_load(resolve_skill_path("go_to_ball").read_text())
    ball = document["percepts"]["ball.distance"]
    document["name"] = "seek_beacon"
    document["percepts"] = {
        "beacon.range": {**ball, "extractor": "distance", "units": "cm"},
        "beacon.heading": {**ball, "extractor": "bearing", "units": "deg"},
    }
    document["derived"] = {
        "beacon.off_axis": {"operation": "absolute", "of": ["beacon.heading"], "units": "deg"}
    }
    document["resources"] = {"wheels": 1}
    document["actions"] = actions or {
        "advance": {"twist": {"linear.x": 0.1}, "resources": ["wheels"]},
        "spin_ccw": {"twist": {"angular.z": RATE}, "resources": ["wheels"]},
        "spin_cw": {"twist": {"angular.z": -RATE}, "resources": ["wheels"]},
    }
    document["gamepad"] = None
    del document["gamepad"]
    document["goals"] = {
        "propositions": {
            "close": {"percept": "beacon.range", "at_most": 30, "soft": 10},
            "aligned": {"percept": "beacon.off_axis", "at_most": 20, "soft": 5},
        },
        "goals": [{"name": "seek_beacon", "condition": ["close", "aligned"], "importance": 1.0}],
    }
    return document


@pytest.fixture(scope="module")
def seek(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """The skill file, and the networks learned with it and with the same skill under the paper's
    action names (same Twists)."""
    folder = tmp_path_factory.mktemp("seek")
    files = {"skill": folder / "seek.yaml", "paper_names": folder / "seek_paper_names.yaml"}
    files["skill"].write_text(yaml.safe_dump(_seek_document(), sort_keys=False))
    renamed = _seek_document(
        {
            "walk": {"twist": {"linear.x": 0.1}, "resources": ["wheels"]},
            "turn_left": {"twist": {"angular.z": RATE}, "resources": ["wheels"]},
            "turn_right": {"twist": {"angular.z": -RATE}, "resources": ["wheels"]},
        }
    )
    files["paper_names"].write_text(yaml.safe_dump(renamed, sort_keys=False))
    for name in ("skill", "paper_names"):
        network = folder / f"{name}.net.yaml"
        status = main(["learn", str(SAMPLE), "--skill", str(files[name]), "-o", str(network), "--json"])
        assert status == 0
        files[f"{name}_network"] = network
    return files


def test_the_network_learned_with_a_new_skill_speaks_its_names_and_records_it(
    seek: dict[str, Path], capsys: pytest.CaptureFixture[str]
) -> None:
    capsys.readouterr()
    network = load_network(seek["skill_network"])
    assert network.percept_names == ("beacon.range", "beacon.heading", "beacon.off_axis")
    assert network.action_names == ("advance", "spin_ccw", "spin_cw")
    assert network.skill == yaml.safe_load(seek["skill"].read_text())
    assert {module.action for module in network.modules} <= {"advance", "spin_ccw", "spin_cw"}
    assert {module.name.rsplit("_", 1)[0] for module in network.modules} <= set(network.action_names)
    used = {p.membership.percept for p in network.propositions if p.membership is not None}
    assert used and used <= set(network.percept_names)
    # the same network as with the paper's action names: only the names differ
    same = load_network(seek["paper_names_network"])
    rename = {"walk": "advance", "turn_left": "spin_ccw", "turn_right": "spin_cw"}
    assert [rename[m.action] for m in same.modules] == [m.action for m in network.modules]
    assert same.propositions == network.propositions
    assert main(["show", str(seek["skill_network"])]) == 0
    shown = capsys.readouterr().out
    assert "skill: seek_beacon (recorded in the file)" in shown
    assert "percepts: beacon.range, beacon.heading, beacon.off_axis" in shown
    assert "actions: advance, spin_ccw, spin_cw" in shown
    assert "-> advance ->" in shown and "walk" not in shown and "ball." not in shown


def test_replay_compares_the_teacher_in_the_skills_names(
    seek: dict[str, Path], capsys: pytest.CaptureFixture[str]
) -> None:
    capsys.readouterr()
    assert main(["replay", str(SAMPLE), "--network", str(seek["skill_network"]), "--json"]) == 0
    ours = json.loads(capsys.readouterr().out)
    assert main(["replay", str(SAMPLE), "--network", str(seek["paper_names_network"]), "--json"]) == 0
    paper = json.loads(capsys.readouterr().out)
    assert set(ours["confusion"]["labels"]) <= {"advance", "spin_ccw", "spin_cw", "none"}
    assert "advance" in ours["confusion"]["labels"]
    # the same agreement and the same confusion counts: the teacher's walk is the skill's advance
    assert ours["agreement"] == paper["agreement"] and ours["steps"] == paper["steps"] > 0
    assert ours["confusion"]["matrix"] == paper["confusion"]["matrix"]
    assert main(["replay", str(SAMPLE), "--network", str(seek["skill_network"])]) == 0
    text = capsys.readouterr().out
    assert "advance" in text and "walk" not in text


def test_combine_joins_the_percepts_and_actions_of_two_new_skills(
    seek: dict[str, Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    document = yaml.safe_load(resolve_skill_path("avoid_obstacle").read_text())
    obstacle = document["percepts"]["obstacle.distance"]
    document["name"] = "dodge"
    document["percepts"] = {
        "hazard.gap": obstacle,
        "hazard.bearing": {**document["percepts"]["obstacle.bearing"]},
    }
    document["derived"] = {}
    document["goals"] = {
        "propositions": {"clear": {"percept": "hazard.gap", "at_least": 600, "soft": 100}},
        "goals": [{"name": "dodge", "condition": ["clear"], "importance": 1.0}],
    }
    dodge = tmp_path / "dodge.yaml"
    dodge.write_text(yaml.safe_dump(document, sort_keys=False))
    avoid = tmp_path / "dodge.net.yaml"
    assert main(["learn", str(SAMPLE), "--skill", str(dodge), "-o", str(avoid)]) == 0
    both = tmp_path / "both.yaml"
    assert main(["combine", str(seek["skill_network"]), str(avoid), "-o", str(both)]) == 0
    capsys.readouterr()
    network = load_network(both)
    # in the order the joined skill forms its vectors: read percepts, then the derived one
    order = ("beacon.range", "beacon.heading", "hazard.gap", "hazard.bearing", "beacon.off_axis")
    assert network.percept_names == order
    assert network.action_names == ("advance", "spin_ccw", "spin_cw", "walk", "turn_left", "turn_right")
    assert {goal.name for goal in network.goals} == {"seek_beacon", "dodge"}
    assert network.skill is not None and network.skill["name"] == "seek_beacon.dodge"
    combined = skill_from_dict(network.skill, "both")
    assert combined.percept_names == network.percept_names
    assert combined.action_names == network.action_names
    assert main(["show", str(both)]) == 0
    shown = capsys.readouterr().out
    assert "percepts: " + ", ".join(order) in shown
    assert "actions: advance, spin_ccw, spin_cw, walk, turn_left, turn_right" in shown


def test_a_learner_without_a_skill_takes_the_names_of_the_demonstrations() -> None:
    skill = skill_from_dict(_seek_document(), "seek.yaml")
    demonstrations, _ = load_demonstrations([SAMPLE], read=demonstration_reader(skill))
    # the skill's own actions need the skill (their resources): refused without it, in one line
    with pytest.raises(
        LearnError, match=r"^the demonstrations take actions advance, spin_ccw, spin_cw, which"
    ):
        Learner(skill.goals).fit(demonstrations)
    paper_actions = {
        "walk": {"twist": {"linear.x": 0.1}, "resources": ["wheels"]},
        "turn_left": {"twist": {"angular.z": RATE}, "resources": ["wheels"]},
        "turn_right": {"twist": {"angular.z": -RATE}, "resources": ["wheels"]},
    }
    skill = skill_from_dict(_seek_document(paper_actions), "seek.yaml")
    demonstrations, _ = load_demonstrations([SAMPLE], read=demonstration_reader(skill))
    network = Learner(skill.goals).fit(demonstrations).network
    assert network.percept_names == skill.percept_names and network.skill is None
    with pytest.raises(
        LearnError, match=r"go_to_ball.*goal proposition \w+ reads percept ball\.\w+, which the"
    ):
        Learner("go_to_ball").fit(demonstrations)


def test_a_learner_refuses_demonstrations_read_with_other_percepts_than_its_skill() -> None:
    skill = skill_from_dict(_seek_document(), "seek.yaml")
    paper, _ = load_demonstrations([SAMPLE], read=demonstration_reader())
    with pytest.raises(LearnError) as caught:
        Learner(skill.goals, skill=skill).fit(paper)
    message = str(caught.value)
    assert message.startswith("seek.yaml: the skill perceives beacon.range, beacon.heading, beacon.off_axis")
    assert "the demonstrations ball.distance, ball.bearing" in message and "\n" not in message
