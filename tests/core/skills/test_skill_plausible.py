"""Absurd percepts: a value outside its percept's plausible range is missing, wherever a step is read.

The README promises a zero command for absurd percepts; the skill path checked only that they were
finite, so a ball 1e299 m away kept the robot walking. Each read percept has a plausible range
(per quantity and units, or the file's ``range``); the step reader (the executor's, the bags',
the teach node's) and the experiments' columns take a value outside it as missing, and the
executor then holds a zero command and names the value and the range in its warning.
"""

from __future__ import annotations

import math
import re
from pathlib import Path
from typing import Any

import pytest
import yaml

from ebn_core.cli import main
from ebn_core.experiments.striker import Columns
from ebn_core.io.bags import typestore
from ebn_core.skills.bag_source import check_bag, write_bag
from ebn_core.skills.extractors import PLAUSIBLE_SI, plausible_range
from ebn_core.skills.model import SkillError
from ebn_core.skills.skill_file import load_skill, resolve_skill_path, skill_from_dict
from ebn_core.skills.steps import PerceptReader
from ebn_testing import REPO

GO_TO_BALL = resolve_skill_path("go_to_ball")


def _point(x: float, y: float, stamp: int = 0) -> Any:
    t = typestore().types
    sec, nanosec = divmod(stamp, 1_000_000_000)
    header = t["std_msgs/msg/Header"](
        stamp=t["builtin_interfaces/msg/Time"](sec=sec, nanosec=nanosec), frame_id="base_link"
    )
    return t["geometry_msgs/msg/PointStamped"](
        header=header, point=t["geometry_msgs/msg/Point"](x=x, y=y, z=0.0)
    )


def _no_obstacles(stamp: int = 0) -> Any:
    t = typestore().types
    sec, nanosec = divmod(stamp, 1_000_000_000)
    header = t["std_msgs/msg/Header"](
        stamp=t["builtin_interfaces/msg/Time"](sec=sec, nanosec=nanosec), frame_id="base_link"
    )
    return t["geometry_msgs/msg/PoseArray"](header=header, poses=[])


def test_the_defaults_follow_the_quantity_and_the_units() -> None:
    assert plausible_range("geometry_msgs/msg/PointStamped", "distance", "mm") == (-1.0e6, 1.0e6)
    assert plausible_range("geometry_msgs/msg/PointStamped", "distance", "m") == (-1000.0, 1000.0)
    low, high = plausible_range("geometry_msgs/msg/PointStamped", "bearing", "deg")
    assert (low, high) == pytest.approx((-360.0, 360.0))
    assert plausible_range("std_msgs/msg/Float64", "data", "anything") == (-math.inf, math.inf)
    assert set(PLAUSIBLE_SI) == {"length", "angle", "speed", "angular speed", "count"}


def test_a_ball_1e299_m_away_is_missing_and_named_with_its_range() -> None:
    reader = PerceptReader(load_skill("go_to_ball"))
    row = reader.row({"/ball": _point(1.0e299, 0.0), "/obstacles": _no_obstacles()})
    assert math.isnan(row[0]) and row[1] == 0.0
    (name,) = reader.missing_in(row)
    assert name == "ball.distance (read 1e+302 mm, outside its plausible range -1e+06..1e+06)"
    # the next step's sane ball is read again, and its row names nothing
    row = reader.row({"/ball": _point(1.0, 0.0), "/obstacles": _no_obstacles()})
    assert row[0] == 1000.0 and reader.missing_in(row) == []
    assert reader.refused == [1, 0, 0, 0]


def test_a_skill_file_sets_a_percepts_range(tmp_path: Path) -> None:
    document = yaml.safe_load(GO_TO_BALL.read_text())
    document["percepts"]["ball.distance"]["range"] = [0, 9000]
    skill = skill_from_dict(document, "s.yaml")
    reader = PerceptReader(skill)
    assert reader.row({"/ball": _point(8.9, 0.0), "/obstacles": _no_obstacles()})[0] == pytest.approx(8900.0)
    assert math.isnan(reader.row({"/ball": _point(9.5, 0.0), "/obstacles": _no_obstacles()})[0])
    for bad, message in [
        ([1, 0], "percepts.ball.distance.range: low 1 must lie below high 0"),
        ([0, math.inf], "percepts.ball.distance.range: must be a finite number, got inf"),
        ("0..9", "percepts.ball.distance.range: must be [low, high], got '0..9'"),
    ]:
        document["percepts"]["ball.distance"]["range"] = bad
        with pytest.raises(SkillError, match=re.escape(f"s.yaml: {message}")):
            skill_from_dict(document, "s.yaml")
    document["percepts"]["ball.distance"]["range"] = [0, 9000]
    document["percepts"]["obstacle.distance"]["range"] = [0, 4000]  # its absent value is 5000
    with pytest.raises(
        SkillError, match=r"obstacle.distance.absent: 5000 lies outside the plausible range 0..4000"
    ):
        skill_from_dict(document, "s.yaml")


def test_ebn_skill_check_names_implausible_reads_of_a_bag(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    messages = []
    for k in range(4):
        stamp = 1_000_000_000 + k * 100_000_000
        x = 1.0e299 if k == 2 else 1.0
        messages.append(("/ball", "geometry_msgs/msg/PointStamped", stamp, _point(x, 0.0, stamp)))
        messages.append(("/obstacles", "geometry_msgs/msg/PoseArray", stamp, _no_obstacles(stamp)))
    bag = write_bag(tmp_path / "bag", messages)
    assert main(["skill", "check", "go_to_ball", "--bag", str(bag)]) == 1
    err = capsys.readouterr().err
    assert err == (
        f"ebn skill check: {bag}: percept ball.distance: 1 reads outside its plausible range "
        "-1e+06..1e+06 mm (taken as missing)\n"
    )


def test_the_experiments_columns_take_an_implausible_value_as_missing() -> None:
    skill = load_skill("striker")
    world = [p.name for p in skill.percepts]
    columns = Columns(world, skill)
    sane = columns.values([1000.0, 10.0, 3000.0, -5.0])
    assert not any(math.isnan(v) for v in sane)
    absurd = columns.values([1.0e302, 10.0, 3000.0, -5.0])
    assert math.isnan(absurd[0]) and absurd[1:4] == sane[1:4]
    assert math.isnan(absurd[world.index("ball.distance")])
    assert all(
        math.isnan(absurd[k]) for k in range(4, len(absurd)) if "ball" in skill.derived[k - 4].inputs[0]
    )


def test_the_sample_bags_read_without_a_refusal() -> None:
    # the defaults are far from what the worlds produce: the experiments' results stay the same
    skill = load_skill("go_to_ball")
    for bag in sorted((REPO / "bags" / "sample").iterdir())[:3]:
        report = check_bag(skill, bag)
        assert report.ok and report.steps > 10, report.problems
