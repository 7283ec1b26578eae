"""``extends:``: a skill file that is another one plus or minus a few entries.

The merge: sections of named entries (percepts, derived, filters, actions, resources) merge entry
by entry (an entry replaces the parent's of its name in its place, ``null`` removes it, a new one
comes last); every other key replaces the parent's value whole. Cycles, missing parents and a
parent's own mistakes are one line naming the file.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest
import yaml

from ebn_core.cli import main
from ebn_core.ebn.network_file import load_network
from ebn_core.skills.model import SkillError
from ebn_core.skills.skill_file import MAX_EXTENDS, load_skill, resolve_skill_path, skill_from_dict
from ebn_testing import REPO

SAMPLE = sorted((REPO / "bags" / "sample").iterdir())[0]
HEAD = {"format": "ebn-skill", "version": 1}


def _write(path: Path, document: dict[str, Any]) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(yaml.safe_dump(document, sort_keys=False))
    return path


def _parent(tmp_path: Path) -> Path:
    document = yaml.safe_load(resolve_skill_path("go_to_ball").read_text())
    return _write(tmp_path / "parent" / "base.yaml", document)


def test_named_entries_merge_in_place_and_other_keys_replace(tmp_path: Path) -> None:
    parent = load_skill(_parent(tmp_path))
    child = _write(
        tmp_path / "child.yaml",
        {
            **HEAD,
            "extends": "parent/base.yaml",
            "name": "slow_go_to_ball",
            "percepts": {
                "ball.bearing": {  # replaced in its place: the vector keeps its order
                    "topic": "/ball",
                    "type": "geometry_msgs/msg/PointStamped",
                    "extractor": "bearing",
                    "units": "rad",
                    "frame": "base_link",
                },
                "obstacle.bearing": None,  # removed
                "ball.far": {  # new: last
                    "topic": "/ball",
                    "type": "geometry_msgs/msg/PointStamped",
                    "extractor": "distance",
                    "units": "m",
                    "frame": "base_link",
                },
            },
            "actions": {"walk": {"twist": {"linear.x": 0.2}, "resources": ["translation"]}},
            "step": {"match": "exact"},
            "gamepad": None,
        },
    )
    skill = load_skill(child)
    names = list(parent.percept_names)
    names.remove("obstacle.bearing")
    names.insert(len(skill.percepts) - 1, "ball.far")
    assert skill.percept_names == tuple(names)
    assert dict((p.name, p.units) for p in skill.percepts)["ball.bearing"] == "rad"
    assert skill.action("walk").twist == {"linear.x": 0.2}
    assert skill.action("turn_left") == parent.action("turn_left")
    assert skill.gamepad is None and parent.gamepad is not None
    assert skill.goals.goals == parent.goals.goals and skill.name == "slow_go_to_ball"
    # the document a network records is the whole skill: no parent to find later
    assert "extends" not in skill.document
    assert skill_from_dict(skill.document, str(child)) == skill


def test_a_network_learned_with_an_extending_skill_records_the_whole_skill(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    _parent(tmp_path)
    child = _write(tmp_path / "child.yaml", {**HEAD, "extends": "parent/base.yaml", "name": "same_skill"})
    output = tmp_path / "net.yaml"
    assert main(["learn", str(SAMPLE), "--skill", str(child), "-o", str(output)]) == 0
    capsys.readouterr()
    (tmp_path / "parent" / "base.yaml").unlink()  # the network does not need it any more
    monkeypatch.chdir(REPO)
    recorded = load_network(output).skill
    assert recorded is not None and "extends" not in recorded and recorded["name"] == "same_skill"
    assert main(["replay", "--network", str(output), str(SAMPLE)]) == 0


def test_a_parents_goals_file_is_looked_up_beside_the_parent(tmp_path: Path) -> None:
    goals = (resolve_skill_path("go_to_ball").parent.parent / "goals" / "go_to_ball.yaml").read_text()
    (tmp_path / "parent").mkdir()
    (tmp_path / "parent" / "goals.yaml").write_text(goals)
    document = yaml.safe_load(resolve_skill_path("go_to_ball").read_text())
    document["goals"] = "goals.yaml"
    _write(tmp_path / "parent" / "base.yaml", document)
    skill = load_skill(_write(tmp_path / "child.yaml", {**HEAD, "extends": "parent/base.yaml", "name": "c"}))
    assert skill.goals.names == ("go_to_ball",) and isinstance(skill.document["goals"], dict)


def test_a_shipped_skill_can_be_extended_by_its_name(tmp_path: Path) -> None:
    skill = load_skill(_write(tmp_path / "c.yaml", {**HEAD, "extends": "striker", "name": "mine"}))
    assert skill.percept_names == load_skill("striker").percept_names


@pytest.mark.parametrize(
    ("child", "expected"),
    [
        ({"extends": "nowhere.yaml", "name": "c"}, "c.yaml: extends: {tmp}/nowhere.yaml: no such skill file"),
        ({"extends": "parent/base.yaml"}, "c.yaml: name: a skill that extends another needs a name"),
        ({"extends": ["parent/base.yaml"], "name": "c"}, "c.yaml: extends: must be non-empty text"),
        (
            {"extends": "parent/base.yaml", "name": "c", "actions": {"jump": None}},
            "c.yaml: actions.jump: null removes an inherited entry, but",
        ),
        ({"extends": "parent", "name": "c"}, "c.yaml: extends: {tmp}/parent: not a regular file"),
    ],
)
def test_a_wrong_extends_is_one_line_naming_the_file(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], child: dict[str, Any], expected: str
) -> None:
    _parent(tmp_path)
    path = _write(tmp_path / "c.yaml", {**HEAD, **child})
    assert main(["skill", "check", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert f"ebn skill check: {tmp_path}/" + expected.format(tmp=tmp_path) in err, err


def test_cycles_and_long_chains_are_refused(tmp_path: Path) -> None:
    _write(tmp_path / "a.yaml", {**HEAD, "extends": "b.yaml", "name": "a"})
    _write(tmp_path / "b.yaml", {**HEAD, "extends": "a.yaml", "name": "b"})
    with pytest.raises(
        SkillError,
        match=r"b\.yaml: extends: a\.yaml: extends itself \(.*a\.yaml -> .*b\.yaml -> .*a\.yaml\)$",
    ):
        load_skill(tmp_path / "a.yaml")
    _write(tmp_path / "self.yaml", {**HEAD, "extends": "self.yaml", "name": "s"})
    with pytest.raises(SkillError, match=r"self\.yaml: extends: self\.yaml: extends itself"):
        load_skill(tmp_path / "self.yaml")
    _parent(tmp_path)
    previous = "parent/base.yaml"
    for level in range(MAX_EXTENDS + 1):
        _write(tmp_path / f"l{level}.yaml", {**HEAD, "extends": previous, "name": f"l{level}"})
        previous = f"l{level}.yaml"
    load_skill(tmp_path / f"l{MAX_EXTENDS - 2}.yaml")
    with pytest.raises(SkillError, match=f"more than {MAX_EXTENDS} skill files extend one another"):
        load_skill(tmp_path / f"l{MAX_EXTENDS}.yaml")


def test_a_mistake_in_the_parent_names_the_parent(tmp_path: Path) -> None:
    document = yaml.safe_load(resolve_skill_path("go_to_ball").read_text())
    document["actions"]["walk"]["twist"] = {"linear.x": 1e300}
    _write(tmp_path / "parent" / "base.yaml", document)
    child = _write(tmp_path / "c.yaml", {**HEAD, "extends": "parent/base.yaml", "name": "c"})
    with pytest.raises(SkillError, match=f"^{tmp_path}/parent/base.yaml: actions.walk.twist.linear.x: "):
        load_skill(child)
