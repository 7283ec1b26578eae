"""Messages -> percept vectors: absent values, derived percepts, exact and latest matching, frames."""

from __future__ import annotations

import math
from types import SimpleNamespace as NS  # noqa: N814 (short: the tests build many)
from typing import Any

import numpy as np
import pytest
import yaml

from ebn_core.skills.model import SkillError
from ebn_core.skills.skill_file import skill_from_dict
from ebn_core.skills.steps import PerceptReader, exact_steps, latest_steps
from ebn_testing import DATA

BASE = DATA / "skills" / "keep_distance.yaml"


def _skill(change: dict[str, Any] | None = None) -> Any:
    document = yaml.safe_load(BASE.read_text())
    document.update(change or {})
    return skill_from_dict(document, "keep.yaml")


def _marker(x: float, y: float, stamp: int = 0, frame: str = "base_link") -> Any:
    return NS(header=NS(frame_id=frame, stamp=NS(sec=stamp, nanosec=0)), point=NS(x=x, y=y, z=0.0))


def _scan(ranges: list[float], stamp: int = 0) -> Any:
    return NS(
        header=NS(frame_id="laser", stamp=NS(sec=stamp, nanosec=0)),
        angle_min=-math.pi / 2,
        angle_increment=math.pi / 2,
        range_min=0.1,
        range_max=20.0,
        ranges=ranges,
    )


def test_a_step_reads_each_source_and_computes_the_derived_percepts() -> None:
    reader = PerceptReader(_skill())
    vector = reader.vector({"/marker": _marker(0.0, 1.0), "/scan": _scan([3.0, 2.0, 4.0])})
    assert list(vector) == [1000.0, 90.0, 2000.0, -1000.0, 90.0]
    assert reader.missing(vector) == []


def test_a_missing_source_takes_its_absent_value_or_is_missing() -> None:
    reader = PerceptReader(_skill())
    vector = reader.vector({"/marker": _marker(0.0, -1.0)})
    assert vector[2] == 10000.0 and vector[4] == 90.0
    vector = reader.vector({"/scan": _scan([3.0, 2.0, 4.0])})
    assert reader.missing(vector) == ["marker.distance", "marker.bearing", "marker.error", "marker.offset"]


def test_wrapped_angle_difference_minimum_and_maximum() -> None:
    skill = _skill(
        {
            "derived": {
                "turn": {
                    "operation": "angle_difference",
                    "of": ["marker.bearing", "far"],
                    "units": "deg",
                },
                "low": {"operation": "minimum", "of": ["marker.distance", "wall.range", "turn"]},
                "high": {"operation": "maximum", "of": ["marker.distance", "wall.range"]},
                # the wall's range taken as an angle: far outside (-180, 180]
                "far": {"operation": "maximum", "of": ["wall.range", "wall.range"], "units": "deg"},
            }
        }
    )
    reader = PerceptReader(skill)
    # bearing 170 deg, "angle" 2000 -> 170 - 2000 wrapped into (-180, 180]
    vector = reader.vector({"/marker": _marker(-1.0, math.tan(math.radians(10))), "/scan": _scan([3, 2, 4])})
    turn = vector[3]
    assert -180 < turn <= 180 and math.isclose((vector[1] - 2000.0 - turn) % 360.0, 0.0, abs_tol=1e-9)
    assert vector[4] == min(vector[0], 2000.0, turn) and vector[5] == max(vector[0], 2000.0)


def test_a_frame_other_than_the_declared_one_is_refused_naming_topic_and_percept() -> None:
    reader = PerceptReader(_skill())
    with pytest.raises(
        SkillError, match=r"/marker: frame 'map', but keep.yaml: percepts.marker.distance declares"
    ):
        reader.vector({"/marker": _marker(1.0, 0.0, frame="map")})


def test_exact_matching_groups_by_header_stamp() -> None:
    reader = PerceptReader(_skill())
    messages = [
        ("/marker", _marker(1.0, 0.0, stamp=1)),
        ("/scan", _scan([5.0, 5.0, 5.0], stamp=1)),
        ("/other", object()),
        ("/marker", _marker(2.0, 0.0, stamp=2)),  # its scan was lost
    ]
    steps = exact_steps(reader, messages)
    assert [stamp for stamp, _ in steps] == [1_000_000_000, 2_000_000_000]
    assert steps[0][1][2] == 5000.0 and steps[1][1][2] == 10000.0


def test_latest_matching_samples_at_the_rate_and_drops_stale_sources() -> None:
    skill = _skill({"step": {"match": "latest", "rate_hz": 10, "max_age_s": {"/scan": 0.15, "default": 1.0}}})
    reader = PerceptReader(skill)
    ms = 1_000_000
    messages = [
        ("/marker", 0, _marker(1.0, 0.0)),
        ("/scan", 10 * ms, _scan([1.0, 1.0, 1.0])),
        ("/marker", 250 * ms, _marker(2.0, 0.0)),
    ]
    steps = latest_steps(reader, messages, end_ns=400 * ms)
    assert [t // ms for t, _ in steps] == [0, 100, 200, 300, 400]
    distances = [v[0] for _, v in steps]
    scans = [v[2] for _, v in steps]
    assert distances == [1000.0, 1000.0, 1000.0, 2000.0, 2000.0]
    # the scan at 10 ms is fresh at 100 ms, stale (older than 0.15 s) from 200 ms on
    assert scans == [10000.0, 1000.0, 10000.0, 10000.0, 10000.0]
    assert np.isnan(latest_steps(reader, [("/scan", 0, _scan([1.0, 1.0, 1.0]))])[0][1][0])


def test_the_path_gap_is_how_far_a_straight_walk_goes_before_it_touches_a_disc() -> None:
    from ebn_core.skills.model import PATH_CLEAR
    from ebn_core.skills.steps import derived_operation, path_gap

    # radii summing to 300 mm: a disc dead ahead with a 150 mm gap is touched after 150 mm
    assert path_gap([150.0, 0.0], 300.0, degrees=True) == pytest.approx(150.0)
    # 30 deg off: the centre 450 mm away is 225 mm beside the path, touched after
    # 450 cos 30 - sqrt(300^2 - 225^2) = 191.3 mm
    expected = 450.0 * math.cos(math.radians(30.0)) - math.sqrt(300.0**2 - 225.0**2)
    assert path_gap([150.0, -30.0], 300.0, degrees=True) == pytest.approx(expected)
    assert path_gap([150.0, math.radians(30.0)], 300.0, degrees=False) == pytest.approx(expected)
    # 45 deg off it is 318 mm beside the path, behind the robot it is not on the way: clear
    assert path_gap([150.0, 45.0], 300.0, degrees=True) == PATH_CLEAR
    assert path_gap([10.0, 180.0], 300.0, degrees=True) == PATH_CLEAR
    assert path_gap([-5.0, 0.0], 300.0, degrees=True) == 0.0  # touching already
    assert derived_operation("path_gap", "deg", 300.0)([150.0, 0.0]) == pytest.approx(150.0)


def test_the_point_beyond_a_on_the_line_from_b() -> None:
    from ebn_core.skills.steps import beyond_point, derived_operation

    # a (a ball) 1000 mm ahead, b (a goal) at (1000, 2000): 350 beyond a, away from b, is (1000, -350)
    values = [1000.0, 0.0, math.hypot(1000.0, 2000.0), math.degrees(math.atan2(2000.0, 1000.0))]
    distance, bearing = beyond_point(values, 350.0, degrees=True)
    assert math.isclose(distance, math.hypot(1000.0, 350.0)) and math.isclose(
        bearing, math.degrees(math.atan2(-350, 1000))
    )
    assert math.isclose(derived_operation("beyond_distance", "deg", 350.0)(values), distance)
    assert math.isclose(derived_operation("beyond_bearing", "deg", 350.0)(values), bearing)
    # radians give the same point; a and b in one place: a itself
    radians = [values[0], 0.0, values[2], math.radians(values[3])]
    assert math.isclose(beyond_point(radians, 350.0, degrees=False)[1], math.radians(bearing))
    assert beyond_point([500.0, 90.0, 500.0, 90.0], 350.0, degrees=True) == pytest.approx((500.0, 90.0))
    # a skill file's derived percept computes it
    skill = _skill(
        {
            "derived": {
                "behind.bearing": {
                    "operation": "beyond_bearing",
                    "of": ["marker.distance", "marker.bearing", "wall.range", "marker.bearing"],
                    "by": 100,
                    "units": "deg",
                }
            }
        }
    )
    vector = PerceptReader(skill).vector({"/marker": _marker(0.0, 1.0), "/scan": _scan([3.0, 2.0, 4.0])})
    # marker 1000 mm at 90 deg, b 2000 mm at 90 deg: 100 beyond the marker, toward the robot
    assert vector[3] == pytest.approx(90.0)


def test_the_balls_offset_from_the_path_to_a_point() -> None:
    from ebn_core.skills.steps import derived_operation, path_offset

    # b (an approach point) 2000 mm ahead: a ball at (1000, 500) lies 500 mm left of the path,
    # at (1000, -300) 300 mm right of it, at (1000, 0) on it
    ahead = [2000.0, 0.0]
    assert path_offset([math.hypot(1000, 500), math.degrees(math.atan2(500, 1000)), *ahead], True) == (
        pytest.approx(500.0)
    )
    assert path_offset([math.hypot(1000, 300), math.degrees(math.atan2(-300, 1000)), *ahead], True) == (
        pytest.approx(-300.0)
    )
    assert path_offset([1000.0, 0.0, *ahead], True) == pytest.approx(0.0)
    # beyond b or behind the robot: the distance to that end, signed by the side
    assert path_offset([math.hypot(2300, 400), math.degrees(math.atan2(400, 2300)), *ahead], True) == (
        pytest.approx(500.0)
    )
    assert path_offset([600.0, -90.0 - 30.0, *ahead], True) == pytest.approx(-600.0)
    # the path turned: b at 90 deg (left), a ball 1000 mm at 45 deg lies right of it
    assert path_offset([1000.0, 45.0, 2000.0, 90.0], True) == pytest.approx(-1000.0 * math.sqrt(0.5))
    # radians give the same; b at the robot: a's distance
    assert path_offset([1000.0, math.radians(45.0), 2000.0, math.pi / 2], False) == pytest.approx(-707.10678)
    assert path_offset([700.0, 10.0, 0.0, 0.0], True) == 700.0
    assert derived_operation("path_offset", "deg")([1000.0, 0.0, *ahead]) == pytest.approx(0.0)
    # a skill file's derived percept of derived percepts (the point behind the marker) computes it
    skill = _skill(
        {
            "derived": {
                "behind.distance": {
                    "operation": "beyond_distance",
                    "of": ["marker.distance", "marker.bearing", "wall.range", "marker.bearing"],
                    "by": 100,
                    "units": "mm",
                },
                "marker.offset": {
                    "operation": "path_offset",
                    "of": ["marker.distance", "marker.bearing", "behind.distance", "marker.bearing"],
                    "units": "mm",
                },
            }
        }
    )
    vector = PerceptReader(skill).vector({"/marker": _marker(0.0, 1.0), "/scan": _scan([3.0, 2.0, 4.0])})
    names = list(skill.percept_names)
    # the marker 1000 mm at 90 deg, the point 100 mm before it (900 mm at 90 deg): the marker lies
    # on the path's line beyond its end, 100 mm from it
    assert vector[names.index("behind.distance")] == pytest.approx(900.0)
    assert vector[names.index("marker.offset")] == pytest.approx(100.0)
