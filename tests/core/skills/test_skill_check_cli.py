"""``ebn skill check FILE --bag BAG``: what each percept reads, and each misfit as one line."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml

from ebn_core.cli import main
from ebn_core.io.bags import typestore
from ebn_core.skills.bag_source import check_bag, write_bag
from ebn_core.skills.skill_file import load_skill
from ebn_testing import DATA, REPO

BASE = DATA / "skills" / "keep_distance.yaml"
SAMPLE = sorted((REPO / "bags" / "sample").iterdir())[0]


def _header(stamp_ns: int, frame: str) -> Any:
    t = typestore().types
    sec, nanosec = divmod(stamp_ns, 1_000_000_000)
    return t["std_msgs/msg/Header"](
        stamp=t["builtin_interfaces/msg/Time"](sec=sec, nanosec=nanosec), frame_id=frame
    )


def _marker(stamp: int, frame: str = "base_link") -> tuple[str, str, int, Any]:
    t = typestore().types
    point = t["geometry_msgs/msg/Point"](x=1.0, y=0.5, z=0.0)
    message = t["geometry_msgs/msg/PointStamped"](header=_header(stamp, frame), point=point)
    return ("/marker", "geometry_msgs/msg/PointStamped", stamp, message)


def _scan(stamp: int) -> tuple[str, str, int, Any]:
    message = typestore().types["sensor_msgs/msg/LaserScan"](
        header=_header(stamp, "laser"),
        angle_min=-math.pi / 2,
        angle_max=math.pi / 2,
        angle_increment=math.pi / 2,
        time_increment=0.0,
        scan_time=0.1,
        range_min=0.1,
        range_max=10.0,
        ranges=np.array([2.0, 1.5, 3.0], dtype=np.float32),
        intensities=np.array([], dtype=np.float32),
    )
    return ("/scan", "sensor_msgs/msg/LaserScan", stamp, message)


def _joy(stamp: int, axes: int) -> tuple[str, str, int, Any]:
    message = typestore().types["sensor_msgs/msg/Joy"](
        header=_header(stamp, "joy"),
        axes=np.zeros(axes, dtype=np.float32),
        buttons=np.zeros(6, dtype=np.int32),
    )
    return ("/joy", "sensor_msgs/msg/Joy", stamp, message)


@pytest.fixture
def skill_file(tmp_path: Path) -> Path:
    path = tmp_path / "keep.yaml"
    path.write_text(BASE.read_text())
    return path


def _steps(n: int, *, frame: str = "base_link", scan: bool = True, joy_axes: int = 4) -> list[Any]:
    messages = []
    for k in range(n):
        stamp = 1_000_000_000 + k * 100_000_000
        messages.append(_marker(stamp, frame))
        if scan:
            messages.append(_scan(stamp))
        messages.append(_joy(stamp, joy_axes))
    return messages


def test_a_fitting_bag_prints_what_each_percept_reads(
    tmp_path: Path, skill_file: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bag = write_bag(tmp_path / "good", _steps(5))
    assert main(["skill", "check", str(skill_file), "--bag", str(bag)]) == 0
    out = capsys.readouterr().out
    assert "bag " in out and ": 5 steps" in out
    assert "/marker: 5 messages, 10 Hz, frames base_link" in out
    assert f"marker.distance [mm]: min {math.hypot(1.0, 0.5) * 1000:.6g}" in out
    assert "wall.range [mm]: min 1500, mean 1500, max 1500, missing 0" in out


def test_the_paper_skill_fits_a_sample_bag(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["skill", "check", "go_to_ball", "--bag", str(SAMPLE)]) == 0
    assert "obstacle.distance [mm]: min 5000, mean 5000, max 5000, missing 0" in capsys.readouterr().out


def _problems(capsys: pytest.CaptureFixture[str]) -> list[str]:
    return [line for line in capsys.readouterr().err.splitlines() if line]


def test_a_frame_mismatch_is_one_line(
    tmp_path: Path, skill_file: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bag = write_bag(tmp_path / "map", _steps(3, frame="map"))
    assert main(["skill", "check", str(skill_file), "--bag", str(bag)]) == 1
    (line,) = _problems(capsys)
    assert line == (
        f"ebn skill check: {bag}: topic /marker has frame 'map', "
        "percepts.marker.distance declares 'base_link'"
    )


def test_a_type_mismatch_is_one_line(
    tmp_path: Path, skill_file: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    document = yaml.safe_load(skill_file.read_text())
    document["percepts"]["wall.range"] = {
        "topic": "/scan",
        "type": "sensor_msgs/msg/Range",
        "extractor": "range",
        "units": "mm",
        "absent": 0,
    }
    skill_file.write_text(yaml.safe_dump(document, sort_keys=False))
    bag = write_bag(tmp_path / "scan", _steps(3))
    assert main(["skill", "check", str(skill_file), "--bag", str(bag)]) == 1
    assert _problems(capsys)[0] == (
        f"ebn skill check: {bag}: topic /scan has type sensor_msgs/msg/LaserScan, "
        "the skill declares sensor_msgs/msg/Range"
    )


def test_a_missing_source_is_named(
    tmp_path: Path, skill_file: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bag = write_bag(tmp_path / "noscan", _steps(3, scan=False))
    assert main(["skill", "check", str(skill_file), "--bag", str(bag)]) == 1
    assert _problems(capsys)[0] == f"ebn skill check: {bag}: no topic /scan (percepts wall.range read it)"


def test_a_joy_without_the_mapped_axis_is_named(
    tmp_path: Path, skill_file: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bag = write_bag(tmp_path / "joy", _steps(2, joy_axes=1))
    assert main(["skill", "check", str(skill_file), "--bag", str(bag)]) == 1
    assert _problems(capsys) == [
        f"ebn skill check: {bag}: /joy: the mapping of linear.x uses axis 1, the Joy has 1 axes"
    ]


def test_a_bad_skill_file_is_status_2_and_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "bad.yaml"
    document = yaml.safe_load(BASE.read_text())
    document["percepts"]["wall.range"]["extractor"] = "median"
    path.write_text(yaml.safe_dump(document))
    assert main(["skill", "check", str(path)]) == 2
    (line,) = _problems(capsys)
    assert line.startswith(
        f"ebn skill check: {path}: percepts.wall.range.extractor: unknown extractor 'median'"
    )


def test_a_live_check_takes_the_rate_from_the_arrivals_not_the_stamps(tmp_path: Path) -> None:
    # a simulator at half speed: stamps 0.1 s of sim time apart, arriving 0.2 s of wall time apart
    messages = []
    for k in range(6):
        stamp, arrival = 1_000_000_000 + k * 100_000_000, 5_000_000_000 + k * 200_000_000
        for topic, kind, _, message in (_marker(stamp), _scan(stamp)):
            messages.append((topic, kind, arrival, message))
    bag = write_bag(tmp_path / "half_speed", messages)
    skill = load_skill(BASE)
    by_stamps = {t.topic: t.rate_hz for t in check_bag(skill, bag).topics}
    by_arrivals = {t.topic: t.rate_hz for t in check_bag(skill, bag, arrival_rates=True).topics}
    assert by_stamps == {"/marker": pytest.approx(10.0), "/scan": pytest.approx(10.0)}
    assert by_arrivals == {"/marker": pytest.approx(5.0), "/scan": pytest.approx(5.0)}
