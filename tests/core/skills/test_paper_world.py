"""The paper's world read through its shipped skill files; network files without a skill map to them."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from types import SimpleNamespace

import pytest

from ebn_core.ebn.network_file import load_network, save_network
from ebn_core.skills.model import SkillError
from ebn_core.skills.paper import PAPER_SKILL, network_skill, paper_skill, paper_skill_for
from ebn_core.skills.skill_file import load_skill
from ebn_core.skills.steps import PerceptReader
from ebn_core.worlds.percepts import percepts_from_positions
from ebn_core.worlds.protocol import PERCEPT_NAMES
from ebn_testing.networks import hand_built_network, network_file


def test_the_paper_skill_is_the_shipped_file_read_once() -> None:
    skill = paper_skill()
    assert skill is paper_skill(PAPER_SKILL)
    assert skill == load_skill(PAPER_SKILL)
    assert skill.source == PAPER_SKILL
    assert skill.percept_names == PERCEPT_NAMES
    assert skill.action_names == ("walk", "turn_left", "turn_right")
    assert paper_skill("avoid_obstacle").goals.names == ("avoid_obstacle",)
    with pytest.raises(SkillError, match="striker: not a skill of the paper's world"):
        paper_skill("striker")


def test_old_network_files_without_a_skill_read_the_paper_skill_by_their_percepts() -> None:
    for name, skill_name in (
        ("go_to_ball_hand_made", "go_to_ball"),
        ("go_to_ball_two_resources", "go_to_ball"),
        ("avoid_obstacle_hand_made", "avoid_obstacle"),
    ):
        text = network_file(name).read_text()
        assert "\nskill:" not in text and "\npercepts:" not in text  # written before skills existed
        network = load_network(network_file(name))
        assert network.skill is None
        skill = network_skill(network, str(network_file(name)))
        assert skill == paper_skill(skill_name)
        assert skill.percept_names == network.percept_names


def test_a_network_of_other_percepts_without_a_skill_is_refused_in_one_line(tmp_path: Path) -> None:
    network = hand_built_network("go_to_ball_hand_made")
    other = dataclasses.replace(network, percept_names=("ball.distance", "ball.bearing", "a", "b"))
    with pytest.raises(SkillError) as raised:
        network_skill(other, "net.yaml")
    assert "\n" not in str(raised.value)
    assert str(raised.value).startswith("net.yaml: the network reads ball.distance, ball.bearing, a, b")
    assert paper_skill_for(other.percept_names) is None


def test_a_recorded_skill_is_the_networks_from_any_folder_and_must_perceive_its_percepts(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    recorded = dict(paper_skill("avoid_obstacle").document)  # what ebn learn --skill writes
    network = dataclasses.replace(hand_built_network("go_to_ball_hand_made"), skill=recorded)
    save_network(network, tmp_path / "net.yaml")
    monkeypatch.chdir(tmp_path)
    skill = network_skill(load_network(tmp_path / "net.yaml"), "net.yaml")
    assert skill.name == "avoid_obstacle"  # the recorded one, not the default the goals would pick
    assert skill.source == "net.yaml: skill"
    percepts = recorded["percepts"]
    order = ("ball.bearing", *(name for name in percepts if name != "ball.bearing"))
    reordered = dict(recorded, percepts={name: percepts[name] for name in order})
    refused = r"^net.yaml: skill: perceives ball.bearing, ball.distance, .*, the network reads ball.distance"
    with pytest.raises(SkillError, match=refused):
        network_skill(dataclasses.replace(network, skill=reordered), "net.yaml")


def _pose(x: float, y: float) -> SimpleNamespace:
    return SimpleNamespace(position=SimpleNamespace(x=x, y=y, z=0.0))


def _step(ball: tuple[float, float], obstacles: list[tuple[float, float]]) -> dict[str, SimpleNamespace]:
    header = SimpleNamespace(frame_id="base_link", stamp=SimpleNamespace(sec=1, nanosec=0))
    return {
        "/ball": SimpleNamespace(header=header, point=SimpleNamespace(x=ball[0], y=ball[1], z=0.0)),
        "/obstacles": SimpleNamespace(header=header, poses=[_pose(x, y) for x, y in obstacles]),
    }


def test_an_unknown_obstacle_position_is_a_missing_percept_never_no_obstacle() -> None:
    reader = PerceptReader(paper_skill())
    ball = (2.0, 0.5)
    assert reader.row(_step(ball, [(1.0, 1.0)])) == list(percepts_from_positions(ball, [(1.0, 1.0)]))
    assert reader.row(_step(ball, [])) == list(percepts_from_positions(ball, []))  # absent: 5000, 0
    for unknown in ((math.nan, 0.0), (math.inf, 1.0)):
        for obstacles in ([unknown], [(1.0, 1.0), unknown], [unknown, (1.0, 1.0)]):
            row = reader.row(_step(ball, obstacles))
            # the executor holds a zero command on a missing percept (it would walk on "no obstacle")
            assert reader.missing_in(row) == ["obstacle.distance", "obstacle.bearing"], obstacles
    # a finite position whose distance in mm overflows: an infinite gap, which the executor refuses
    assert math.isinf(reader.row(_step(ball, [(1e308, 1e308)]))[2])
