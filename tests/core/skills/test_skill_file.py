"""Reading skill files: a valid file loads; each bad entry is one line naming file, entry, reason."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest
import yaml

from ebn_core.skills.model import SkillError
from ebn_core.skills.skill_file import load_skill, skill_from_dict
from ebn_testing import DATA

ORIGIN = "robot.yaml"
BASE = DATA / "skills" / "keep_distance.yaml"


def base_document() -> Any:
    """A fresh copy of the valid skill document the tests mutate."""
    return yaml.safe_load(BASE.read_text())


def _error(document: Any) -> str:
    with pytest.raises(SkillError) as caught:
        skill_from_dict(document, ORIGIN)
    message = str(caught.value)
    assert "\n" not in message
    assert message.startswith(f"{ORIGIN}: ")
    return message


def test_a_valid_skill_file_gives_its_percepts_actions_gamepad_and_goals(tmp_path: Path) -> None:
    path = tmp_path / "keep.yaml"
    path.write_text(yaml.safe_dump(base_document(), sort_keys=False))
    skill = load_skill(path)
    assert skill.source == str(path)
    assert skill.percept_names == (
        "marker.distance",
        "marker.bearing",
        "wall.range",
        "marker.error",
        "marker.offset",
    )
    assert skill.percepts[1].message_type == "geometry_msgs/msg/PointStamped"
    assert skill.percepts[2].absent == 10000.0
    assert skill.action_names == ("forward", "back", "left")
    assert skill.action("back").resources == {"base": 1}
    assert skill.gamepad is not None and skill.gamepad.axes == {"linear.x": 1, "angular.z": 0}
    assert skill.goals.names == ("keep_distance",)


def test_a_goals_file_next_to_the_skill_file_is_found(tmp_path: Path) -> None:
    document = base_document()
    (tmp_path / "keep_goals.yaml").write_text(yaml.safe_dump(document.pop("goals")))
    document["goals"] = "keep_goals.yaml"
    (tmp_path / "keep.yaml").write_text(yaml.safe_dump(document, sort_keys=False))
    assert load_skill(tmp_path / "keep.yaml").goals.names == ("keep_distance",)


def test_an_unknown_extractor_names_the_percept_and_the_choices() -> None:
    document = base_document()
    document["percepts"]["wall.range"]["extractor"] = "median_range"
    message = _error(document)
    assert "percepts.wall.range.extractor: unknown extractor 'median_range'" in message
    assert "min_range" in message


def test_a_type_without_extractors_is_rejected() -> None:
    document = base_document()
    document["percepts"]["wall.range"]["type"] = "sensor_msgs/msg/Image"
    assert "percepts.wall.range.type: sensor_msgs/msg/Image has no extractors" in _error(document)


def test_units_that_do_not_fit_the_quantity_are_rejected() -> None:
    document = base_document()
    document["percepts"]["marker.bearing"]["units"] = "mm"
    assert "percepts.marker.bearing.units: units 'mm' do not fit a angle" in _error(document)


def test_a_missing_or_unknown_extractor_parameter_is_rejected() -> None:
    document = base_document()
    document["percepts"]["wall.range"]["parameters"] = {"sector": [0, 1]}
    assert "percepts.wall.range.parameters: unknown parameter 'sector'" in _error(document)
    document["percepts"]["wall.range"]["parameters"] = {"sector_deg": [30, -30]}
    assert "sector_deg: needs [low, high]" in _error(document)


def test_a_derived_percept_naming_an_unknown_percept_is_rejected() -> None:
    document = base_document()
    document["derived"]["marker.error"]["of"] = ["marker.distance", "marker.size"]
    assert "derived.marker.error.of: unknown percept 'marker.size'" in _error(document)


def test_derived_percepts_forming_a_cycle_are_rejected() -> None:
    document = base_document()
    document["derived"]["a"] = {"operation": "absolute", "of": ["b"]}
    document["derived"]["b"] = {"operation": "minimum", "of": ["a", "wall.range"]}
    assert "forms a cycle (a -> b -> a)" in _error(document)
    document = base_document()
    document["derived"]["a"] = {"operation": "absolute", "of": ["a"]}
    assert "derived.a.of: forms a cycle (a -> a)" in _error(document)


def test_a_derived_operation_outside_the_fixed_set_is_rejected_not_evaluated() -> None:
    document = base_document()
    document["derived"]["marker.error"]["operation"] = "__import__('os').system('true')"
    assert "derived.marker.error.operation: " in _error(document)
    document = base_document()
    document["derived"]["angle"] = {
        "operation": "angle_difference",
        "of": ["marker.bearing", "marker.distance"],
    }
    message = "derived.angle.of: angle_difference's angles must all be in deg or all in rad "
    assert message + "(marker.bearing 'deg', marker.distance 'mm')" in _error(document)


def test_an_action_needing_an_undeclared_resource_is_rejected() -> None:
    document = base_document()
    document["actions"]["left"]["resources"] = ["arm"]
    assert "actions.left.resources: needs undeclared resource 'arm' (declared: base)" in _error(document)
    document = base_document()
    document["actions"]["left"]["resources"] = {"base": 2}
    assert "actions.left.resources.base: needs 2 units, the capacity is 1" in _error(document)


def test_an_action_with_an_unknown_or_empty_twist_is_rejected() -> None:
    document = base_document()
    document["actions"]["left"]["twist"] = {"angular.x": 1.0}
    assert "actions.left.twist.angular.x: unknown entry" in _error(document)
    document["actions"]["left"]["twist"] = {"angular.z": 0.0}
    assert "actions.left.twist: must set a non-zero" in _error(document)


def test_a_gamepad_axis_the_joy_does_not_have_is_rejected() -> None:
    document = base_document()
    document["gamepad"]["axis_angular.yaw"] = 4
    assert "gamepad.axis_angular.yaw: axis 4, but the Joy has 4 axes" in _error(document)
    document = base_document()
    document["gamepad"]["enable_button"] = 6
    assert "gamepad.enable_button: button 6, but the Joy has 6 buttons" in _error(document)
    document = base_document()
    del document["gamepad"]["axis_angular.yaw"]
    assert "gamepad.axis_angular.yaw: missing: an action commands angular.z" in _error(document)


def test_exact_matching_needs_stamped_messages_and_latest_needs_a_rate() -> None:
    document = base_document()
    document["percepts"]["battery"] = {
        "topic": "/battery",
        "type": "std_msgs/Float32",
        "extractor": "data",
        "units": "V",
    }
    assert "percepts.battery.type: std_msgs/msg/Float32 has no header stamp" in _error(document)
    document["step"] = {"match": "latest"}
    assert "step.rate_hz: match: latest needs the control rate" in _error(document)
    document["step"] = {
        "match": "latest",
        "rate_hz": 10,
        "max_age_s": {"default": 0.5, "/battery": 2, "/odom": 1},
    }
    assert "step.max_age_s./odom: no percept reads this topic" in _error(document)
    document["step"]["max_age_s"].pop("/odom")
    assert skill_from_dict(document, ORIGIN).step.max_age("/battery") == 2.0


def test_the_format_version_and_goals_are_checked() -> None:
    document = base_document()
    document["format"] = "ebn-network"
    assert "format: must be 'ebn-skill'" in _error(document)
    document = base_document()
    document["version"] = 2
    assert "version: must be 1" in _error(document)
    document = base_document()
    document["goals"]["propositions"]["near"]["percept"] = "ball.distance"
    assert "goals: propositions.near.percept: 'ball.distance' is not one of marker.distance" in _error(
        document
    )
    document["goals"] = "no_such_goals"
    assert "goals: no_such_goals: no such goals file" in _error(document)


def test_unknown_top_level_entries_and_wrong_types_are_named() -> None:
    document = base_document()
    document["percept"] = {}
    assert "file.percept: unknown entry" in _error(document)
    document = base_document()
    document["percepts"]["wall.range"]["absent"] = "far"
    assert "percepts.wall.range.absent: must be a finite number, got 'far'" in _error(document)
    document["percepts"]["wall.range"]["absent"] = float("nan")
    assert "percepts.wall.range.absent: must be a finite number" in _error(document)


def test_a_missing_file_and_bad_yaml_are_one_line(tmp_path: Path) -> None:
    with pytest.raises(SkillError, match="no such skill file, and not a shipped skill"):
        load_skill(tmp_path / "none.yaml")
    bad = tmp_path / "bad.yaml"
    bad.write_text("format: [ebn-skill\n")
    with pytest.raises(SkillError, match=r"bad.yaml: line \d+, column \d+: not valid YAML"):
        load_skill(bad)


def test_a_beyond_operation_needs_its_distance_and_angle_units() -> None:
    four = ["marker.distance", "marker.bearing", "marker.distance", "marker.bearing"]
    document = base_document()
    document["derived"]["p"] = {"operation": "beyond_bearing", "of": four, "units": "deg"}
    assert "derived.p.by: beyond_bearing needs 'by'" in _error(document)
    document["derived"]["p"] = {"operation": "beyond_distance", "of": four[:2], "by": 350, "units": "mm"}
    assert "derived.p.of: beyond_distance takes 4 percepts, got 2" in _error(document)
    document["derived"]["p"] = {"operation": "absolute", "of": ["marker.bearing"], "by": 350}
    assert "derived.p.by: only beyond_distance, beyond_bearing, path_gap take 'by'" in _error(document)
    document["derived"]["p"] = {"operation": "path_gap", "of": four[:2], "units": "mm"}
    assert "derived.p.by: path_gap needs 'by' (the two radii's sum)" in _error(document)
    swapped = ["marker.bearing", "marker.distance", "marker.distance", "marker.bearing"]
    document["derived"]["p"] = {"operation": "beyond_distance", "of": swapped, "by": 350}
    assert "derived.p.of: beyond_distance's angles must all be in deg or all in rad" in _error(document)
    mixed = ["marker.distance", "marker.bearing", "marker.offset", "marker.bearing"]
    document["derived"]["p"] = {"operation": "beyond_distance", "of": mixed, "by": 350}
    assert "derived.p.of: beyond_distance's angles must all be in deg" not in _error(document)
    assert "beyond_distance's distances must share one length unit" in _error(document)


def test_a_length_is_not_labelled_as_its_angles() -> None:
    # path_gap, path_offset and beyond_distance give lengths (their distances' units); the units of
    # their angles come from their inputs: a file saying deg for their result is wrong
    four = ["marker.distance", "marker.bearing", "marker.distance", "marker.bearing"]
    cases = [
        ("beyond_distance", four, 350.0, "mm", "a length"),
        ("path_gap", four[:2], 300.0, "mm", "a length"),
        ("path_offset", four, None, "mm", "a length"),
        ("beyond_bearing", four, 350.0, "deg", "an angle"),
        ("angle_difference", ["marker.bearing", "marker.offset"], None, "deg", "an angle"),
    ]
    for operation, inputs, by, result, kind in cases:
        entry: dict[str, Any] = {"operation": operation, "of": inputs}
        if by is not None:
            entry["by"] = by
        document = base_document()
        document["derived"]["p"] = entry
        skill = skill_from_dict(document, "t.yaml")
        derived = {d.name: d for d in skill.derived}["p"]
        assert (derived.units, derived.angles, skill.units("p")) == (result, "deg", result)
        wrong = "rad" if result == "deg" else "deg"
        document["derived"]["p"] = {**entry, "units": wrong}
        message = (
            f"derived.p.units: {operation} gives {kind} in {result!r} (its inputs' units), not {wrong!r}"
        )
        assert message in _error(document)
        document["derived"]["p"] = {**entry, "units": result}
        assert skill_from_dict(document, "t.yaml") == skill


def test_a_path_offset_needs_four_percepts_and_angle_units_and_no_by() -> None:
    four = ["marker.distance", "marker.bearing", "marker.distance", "marker.bearing"]
    document = base_document()
    document["derived"]["off"] = {"operation": "path_offset", "of": four[:3], "units": "mm"}
    assert "derived.off.of: path_offset takes 4 percepts, got 3" in _error(document)
    document["derived"]["off"] = {"operation": "path_offset", "of": four, "units": "mm", "by": 1}
    message = "derived.off.by: only beyond_distance, beyond_bearing, path_gap take 'by', not path_offset"
    assert message in _error(document)
    document["derived"]["off"] = {"operation": "path_offset", "of": [*four[:3], "nothing"], "units": "mm"}
    assert "derived.off" in _error(document) and "nothing" in _error(document)
