"""Bad skill, goals, network, discretization and combine files that used to pass: one line, status 2.

Each case is a file a person could write by mistake (or hand over on purpose): a key given twice,
an alias bomb, a goals file beside the skill file, a misspelt inline goals key, an infinite
``soft``, a Twist of 1e300, ``/dev/zero``, a name of a megabyte. ``ebn skill check`` says what is
wrong in one line naming the file and the entry and exits 2; ``ebn learn`` writes nothing.
"""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Any

import pytest
import yaml

from ebn_core.cli import main
from ebn_core.ebn.goals import GoalsError, load_goals, parse_goals
from ebn_core.ebn.network_file import NetworkFileError, load_network, loads_network
from ebn_core.io.yaml_files import MAX_ALIAS_EXPANSION, parse_yaml, read_text
from ebn_core.learning.discretize import DiscretizationError, load_discretization
from ebn_core.skills.model import SkillError
from ebn_core.skills.skill_file import (
    MAX_ANGULAR_RAD_S,
    MAX_LINEAR_M_S,
    MAX_NAME,
    load_skill,
    resolve_skill_path,
    skill_from_dict,
)
from ebn_testing import REPO

SAMPLE = sorted((REPO / "bags" / "sample").iterdir())[0]
GO_TO_BALL = resolve_skill_path("go_to_ball")


def _document() -> dict[str, Any]:
    return yaml.safe_load(GO_TO_BALL.read_text())


def _check(path: Path, capsys: pytest.CaptureFixture[str]) -> str:
    """``ebn skill check`` of a bad file: status 2, one line naming the file, no traceback."""
    status = main(["skill", "check", str(path)])
    captured = capsys.readouterr()
    assert status == 2, captured
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1, captured.err
    assert lines[0].startswith(f"ebn skill check: {path}: "), lines[0]
    assert "Traceback" not in captured.err and not captured.out
    return lines[0]


def _write(tmp_path: Path, text: str, name: str = "skill.yaml") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def _laughs(levels: int, indent: str = "  ") -> list[str]:
    """Lines of anchors whose aliases expand to 10**levels values (the 'billion laughs')."""
    lines = [f"{indent}l0: &l0 [x, x, x, x, x, x, x, x, x, x]"]
    for level in range(1, levels + 1):
        lines.append(f"{indent}l{level}: &l{level} [" + ", ".join([f"*l{level - 1}"] * 10) + "]")
    return lines


@pytest.mark.parametrize(
    ("old", "new", "key"),
    [
        ("name: go_to_ball\n", "name: go_to_ball\nname: other\n", "'name'"),
        ("  walk:", "  walk: {twist: {linear.x: 0.5}, resources: [translation]}\n  walk:", "'walk'"),
        ("  ball.bearing:", "  ball.distance: {topic: /ball}\n  ball.bearing:", "'ball.distance'"),
    ],
)
def test_a_key_given_twice_is_refused_naming_its_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], old: str, new: str, key: str
) -> None:
    text = GO_TO_BALL.read_text()
    assert old in text
    line = _check(_write(tmp_path, text.replace(old, new, 1)), capsys)
    assert f"duplicate key {key} (first on line " in line


def test_a_key_given_twice_is_refused_in_every_user_yaml_file(tmp_path: Path) -> None:
    goals = _write(tmp_path, "propositions: {}\npropositions: {}\ngoals: []\n", "goals.yaml")
    with pytest.raises(GoalsError, match=r"goals.yaml: line 2, column 1: duplicate key 'propositions'"):
        load_goals(goals)
    network = (REPO / "tests" / "data" / "networks").glob("*.yaml")
    text = next(iter(sorted(network))).read_text()
    with pytest.raises(NetworkFileError, match=r"net.yaml: line \d+, column 1: duplicate key 'version'"):
        loads_network(text + "version: 1\n", "net.yaml")
    cuts = _write(tmp_path, "ball.distance: [300]\nball.distance: [400]\n", "cuts.yaml")
    with pytest.raises(DiscretizationError, match=r"cuts.yaml: line 2, column 1: duplicate key"):
        load_discretization(cuts)
    # the merge key '<<' may still be overridden by the mapping's own keys, as YAML says
    assert parse_yaml("a: &a {x: 1}\nb: {<<: *a, x: 2}\n", "m.yaml", ValueError) == {
        "a": {"x": 1},
        "b": {"x": 2},
    }


@pytest.mark.parametrize("place", ["percept", "action", "proposition"])
def test_an_alias_bomb_in_a_description_is_refused_at_once(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], place: str
) -> None:
    # 10**8 values once anything prints, copies or saves it: refused without being expanded
    document = _document()
    if place == "percept":
        document["percepts"]["ball.distance"]["description"] = "BOMB"
    elif place == "action":
        document["actions"]["walk"]["description"] = "BOMB"
    else:
        document["goals"] = yaml.safe_load(load_goals_text())
        first = next(iter(document["goals"]["propositions"]))
        document["goals"]["propositions"][first]["description"] = "BOMB"
    text = yaml.safe_dump(document, sort_keys=False).replace("BOMB", "*l8")
    path = _write(tmp_path, "\n".join(["anchors:", *_laughs(8)]) + "\n" + text)
    started = time.perf_counter()
    line = _check(path, capsys)
    assert "expand the document by more than" in line and "alias bomb" in line
    output = tmp_path / "net.yaml"
    assert main(["learn", str(SAMPLE), "--skill", str(path), "-o", str(output)]) == 2
    assert "alias bomb" in capsys.readouterr().err
    assert not output.exists()
    assert time.perf_counter() - started < 5.0


def load_goals_text() -> str:
    return (GO_TO_BALL.parent.parent / "goals" / "go_to_ball.yaml").read_text()


def test_a_few_shared_values_are_still_fine_and_a_cycle_is_refused() -> None:
    shared = "p: &p {x: 1, y: 2}\nq: [" + ", ".join(["*p"] * 100) + "]\n"
    assert len(parse_yaml(shared, "s.yaml", ValueError)["q"]) == 100  # type: ignore[index]
    wide = "p: &p [" + ", ".join(["0"] * MAX_ALIAS_EXPANSION) + "]\nq: [*p, *p]\n"
    with pytest.raises(ValueError, match=r"^w.yaml: line 1, column 4: the YAML aliases of this value"):
        parse_yaml(wide, "w.yaml", ValueError)
    with pytest.raises(ValueError, match=r"^c.yaml: line 1, column \d+: a YAML alias contains itself"):
        parse_yaml("a: &a [1, *a]\n", "c.yaml", ValueError)


def test_a_goals_file_beside_the_skill_file_is_read_from_any_folder(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    folder = tmp_path / "my_skill"
    folder.mkdir()
    (folder / "my_goals.yaml").write_text(load_goals_text())
    document = _document()
    document["goals"] = "my_goals.yaml"
    (folder / "skill.yaml").write_text(yaml.safe_dump(document, sort_keys=False))
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    (elsewhere / "my_goals.yaml").write_text("not: goals\n")  # the folder one starts in is not read
    monkeypatch.chdir(elsewhere)
    skill = load_skill("../my_skill/skill.yaml")
    assert skill.goals.names == ("go_to_ball",)
    output = tmp_path / "net.yaml"
    assert main(["learn", str(SAMPLE), "--skill", "../my_skill/skill.yaml", "-o", str(output)]) == 0
    capsys.readouterr()
    # the network records the goals themselves: replay and the executor read it from anywhere
    monkeypatch.chdir(tmp_path)
    network = load_network(output)
    assert network.skill is not None and isinstance(network.skill["goals"], dict)
    assert skill_from_dict(network.skill, "net.yaml: skill").goals.goals == skill.goals.goals
    assert main(["replay", "--network", str(output), str(SAMPLE)]) == 0
    # a shipped goals name stays a name
    assert load_skill("go_to_ball").document["goals"] == "go_to_ball"


def test_a_goals_file_that_is_not_beside_the_skill_file_names_where_it_was_looked_for(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    document = _document()
    document["goals"] = "missing_goals.yaml"
    path = _write(tmp_path, yaml.safe_dump(document, sort_keys=False))
    line = _check(path, capsys)
    assert f"goals: {tmp_path / 'missing_goals.yaml'}: no such goals file" in line


@pytest.mark.parametrize(
    ("change", "expected"),
    [
        ({"percept": ["ball.distance"]}, "goals: percept: unknown entry"),
        ({"goal": []}, "goals: goal: unknown entry"),
        ({"propositions.ball_close.soft": float("inf")}, "soft: must be a finite number, got inf"),
        ({"propositions.ball_close.soft": float("nan")}, "soft: must be a finite number, got nan"),
        ({"propositions.ball_close.soft": -1}, "soft: must be >= 0, got -1.0"),
        ({"propositions.ball_close.at_most": float("inf")}, "at_most: must be a finite number"),
        (
            {"propositions.ball_close.at_most": 1.7e308, "propositions.ball_close.soft": 1e308},
            "soft: the condition's bound plus soft",
        ),
        ({"propositions.ball_close.softness": 3}, "propositions.ball_close.softness: unknown entry"),
        ({"propositions.ball_close.description": [1, 2]}, "ball_close.description: must be text"),
        ({"goals[0].importanc": 1}, "goals.go_to_ball.importanc: unknown entry"),
    ],
)
def test_inline_goals_refuse_unknown_keys_and_infinite_edges(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], change: dict[str, Any], expected: str
) -> None:
    goals = yaml.safe_load(load_goals_text())
    for dotted, value in change.items():
        if dotted.startswith("goals[0]."):
            goals["goals"][0][dotted.split(".", 1)[1]] = value
        elif dotted.startswith("propositions."):
            _, name, key = dotted.split(".", 2)
            assert name in goals["propositions"], sorted(goals["propositions"])
            goals["propositions"][name][key] = value
        else:
            goals[dotted] = value
    document = _document()
    document["goals"] = goals
    line = _check(_write(tmp_path, yaml.safe_dump(document, sort_keys=False)), capsys)
    assert expected in line, line
    # the same mistake in a goals file of its own names that file
    path = _write(tmp_path, yaml.safe_dump(goals, sort_keys=False), "goals.yaml")
    with pytest.raises(GoalsError, match=f"^{path}: "):
        load_goals(path, percept_names=load_skill("go_to_ball").percept_names)


def test_parse_goals_takes_the_shipped_files_as_they_are() -> None:
    folder = GO_TO_BALL.parent.parent / "goals"
    for path in sorted(folder.glob("*.yaml")):
        document = yaml.safe_load(path.read_text())
        names = tuple(
            {
                entry["percept"]
                for entry in document["propositions"].values()
                if isinstance(entry, dict) and "percept" in entry
            }
            | set(document.get("percepts", []))
        )
        assert parse_goals(document, str(path), percept_names=names).goals


@pytest.mark.parametrize(
    ("where", "value", "expected"),
    [
        ("walk.linear.x", 1.0e300, f"beyond the plausible {MAX_LINEAR_M_S:g} m/s"),
        ("walk.linear.x", -6.0, "actions.walk.twist.linear.x: -6 m/s is beyond"),
        ("turn_left.angular.z", 7.0, f"beyond the plausible {MAX_ANGULAR_RAD_S:.4g} rad/s"),
        ("gamepad.scale_linear.x", 100.0, "gamepad.scale_linear.x: 100 m/s is beyond"),
    ],
)
def test_an_implausible_twist_is_refused(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], where: str, value: float, expected: str
) -> None:
    document = _document()
    if where.startswith("gamepad."):
        document["gamepad"][where.split(".", 1)[1]] = value
    else:
        action, twist_field = where.split(".", 1)
        document["actions"][action]["twist"] = {twist_field: value}
    path = _write(tmp_path, yaml.safe_dump(document, sort_keys=False))
    line = _check(path, capsys)
    assert expected in line, line
    output = tmp_path / "net.yaml"
    assert main(["learn", str(SAMPLE), "--skill", str(path), "-o", str(output)]) == 2
    capsys.readouterr()
    assert not output.exists()


def test_the_largest_plausible_twist_still_loads(tmp_path: Path) -> None:
    document = _document()
    document["actions"]["walk"]["twist"] = {"linear.x": MAX_LINEAR_M_S}
    document["actions"]["turn_left"]["twist"] = {"angular.z": MAX_ANGULAR_RAD_S}
    assert skill_from_dict(document, "ok.yaml").action("walk").twist == {"linear.x": MAX_LINEAR_M_S}


def test_a_device_is_not_read_and_not_called_a_directory(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    status = main(["skill", "check", "/dev/zero"])
    err = capsys.readouterr().err
    assert status == 2
    assert err == "ebn skill check: /dev/zero: not a regular file (a device or a pipe?), not a skill file\n"
    with pytest.raises(GoalsError, match=r"^/dev/zero: not a regular file"):
        read_text("/dev/zero", GoalsError)
    with pytest.raises(
        GoalsError, match=r"^/dev/zero: not a regular file \(a device or a pipe\?\), not a goals"
    ):
        load_goals("/dev/zero")
    with pytest.raises(GoalsError, match=r"is a directory, not a goals file"):
        load_goals(tmp_path)
    assert main(["skill", "check", str(tmp_path)]) == 2
    assert "is a directory" in capsys.readouterr().err


def test_names_are_bounded(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    document = _document()
    document["name"] = "n" * 1_000_000
    line = _check(_write(tmp_path, yaml.safe_dump(document, sort_keys=False)), capsys)
    assert f"name: 1000000 characters, more than the {MAX_NAME} allowed" in line and len(line) < 300
    document = _document()
    document["actions"]["w" * (MAX_NAME + 1)] = document["actions"].pop("walk")
    line = _check(_write(tmp_path, yaml.safe_dump(document, sort_keys=False)), capsys)
    assert "more than the 64 allowed" in line
    document = _document()
    document["name"] = "n" * MAX_NAME
    assert skill_from_dict(document, "ok.yaml").name == "n" * MAX_NAME


def test_a_description_that_is_not_text_is_refused(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    document = _document()
    document["percepts"]["ball.distance"]["description"] = {"a": [1, 2]}
    line = _check(_write(tmp_path, yaml.safe_dump(document, sort_keys=False)), capsys)
    assert "percepts.ball.distance.description: must be text" in line
    with pytest.raises(SkillError, match=r"^x\.yaml: description: must be text"):
        skill_from_dict({**_document(), "description": [1]}, "x.yaml")


def test_the_learn_report_says_why_a_percept_has_no_proposition(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # avoid_obstacle's goals discretize the obstacle's percepts only: the ball's are left out, not
    # "not split" (no cut was ever tried on them)
    output = tmp_path / "net.yaml"
    learn = ["learn", str(SAMPLE.parent), "--goals", "avoid_obstacle", "--skill", "any", "-o", str(output)]
    status = main(learn)
    out = capsys.readouterr().out
    assert status == 0
    left_out = ": not discretized (the goals' percepts list leaves it out), no proposition"
    assert f"  ball.distance{left_out}" in out and f"  ball.bearing{left_out}" in out
    assert "ball.distance: not split" not in out
    assert main([*learn, "--force", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["left_out_percepts"] == ["ball.distance", "ball.bearing"]
    assert not set(data["unsplit_percepts"]) & {"ball.distance", "ball.bearing"}
