"""Skill files: a skill's percepts, step rule, actions, resources, gamepad and goals in YAML.

```yaml
format: ebn-skill
version: 1
name: go_to_ball
percepts:                      # read from topics, in vector order
  ball.distance: {topic: /ball, type: geometry_msgs/msg/PointStamped, extractor: distance,
                  units: mm, frame: base_link}
  obstacle.distance: {topic: /obstacles, type: geometry_msgs/msg/PoseArray, extractor: nearest_gap,
                      units: mm, frame: base_link, absent: 5000, parameters: {clearance: 300}}
filters:                       # temporal filters of a read point (skills.filters), before derived
  ball: {of: [ball.distance, ball.bearing], gain: 0.4, motion: command, period_s: 0.1}
derived:                       # fixed operations on other percepts (never code)
  bearing.gap: {operation: angle_difference, of: [ball.bearing, obstacle.bearing], units: deg}
step: {match: exact}           # or {match: latest, rate_hz: 10, max_age_s: {default: 0.5, /scan: 0.2}}
                               # (exact may give rate_hz too: the rate its world's protocol fixes)
resources: {legs: 1}
actions:
  walk: {twist: {linear.x: 1.0}, resources: [legs]}
gamepad: {joy: {axes: 8, buttons: 11}, enable_button: 5, axis_linear.x: 1, scale_linear.x: 1.0}
goals: go_to_ball              # a shipped goals name, a file next to this one, or the goals inline
```

A percept may give its plausible range (``range: [low, high]``, default by its extractor's
quantity: :func:`~ebn_core.skills.extractors.plausible_range`); a value read outside it is
missing. A file may ``extends:`` another (a path beside it or a shipped name): see
:func:`_extended` for what merges and what replaces. A derived percept's ``units`` are its
result's; an angle operation's angles take their units from its inputs.

Every problem is one :class:`SkillError` line ``<file>: <entry>: <reason>``. Shipped skill files
(``ebn_core/data/skills/*.yaml``) are found by their name.
"""

from __future__ import annotations

import math
import os
import re
from collections.abc import Mapping
from dataclasses import replace
from importlib import resources
from pathlib import Path
from typing import Any, Final

from ebn_core.ebn.goals import (
    GoalsError,
    GoalSet,
    load_goals,
    packaged_goals,
    parse_goals,
    resolve_goals_path,
)
from ebn_core.io.yaml_files import parse_yaml, read_text, read_yaml
from ebn_core.skills.extractors import (
    EXTRACTORS,
    ExtractorError,
    build_extractor,
    is_stamped,
    message_type_name,
    plausible_range,
)
from ebn_core.skills.model import (
    ANGLE_INPUTS,
    ANGLE_RESULTS,
    ANGLE_UNITS,
    AXIS_OF_FIELD,
    BY_OPERATIONS,
    COMMAND,
    DERIVED_OPERATIONS,
    DISTANCE_INPUTS,
    EXACT,
    FILTER_KEYS,
    LATEST,
    LENGTH_UNITS,
    MATCHES,
    MOTIONS,
    SCALE_OF_FIELD,
    TWIST_FIELDS,
    DerivedPercept,
    Gamepad,
    PerceptSource,
    PointFilter,
    Skill,
    SkillAction,
    SkillError,
    StepRule,
)

FORMAT: Final = "ebn-skill"
VERSION: Final = 1
_NAME: Final = re.compile(r"^[A-Za-z_][A-Za-z0-9_.\-]*$")
_TOPIC: Final = re.compile(r"^/?[A-Za-z_~][A-Za-z0-9_/]*$")
_PERCEPT_KEYS: Final = {
    "topic",
    "type",
    "extractor",
    "units",
    "frame",
    "absent",
    "range",
    "parameters",
    "description",
}
_DERIVED_KEYS: Final = {"operation", "of", "units", "by", "description"}
_TOP_KEYS: Final = {
    "format",
    "extends",
    "version",
    "name",
    "description",
    "percepts",
    "derived",
    "filters",
    "step",
    "resources",
    "actions",
    "gamepad",
    "goals",
}
_GAMEPAD_KEYS: Final = {
    "joy",
    "enable_button",
    "require_enable_button",
    "axis_threshold",
    *AXIS_OF_FIELD.values(),
    *SCALE_OF_FIELD.values(),
}
_MAX_UNITS: Final = 1000
# the sections of named entries that a skill extending another merges entry by entry
MERGED_SECTIONS: Final = ("percepts", "derived", "filters", "actions", "resources")
MAX_EXTENDS: Final = 8  # skill files extending one another
MAX_NAME: Final = 64  # characters of a name (skill, percept, action, resource, filter)
MAX_TEXT: Final = 256  # characters of a topic, message type, extractor, units or frame
# The largest Twist an action may command (ROS units): far above any walking or wheeled robot the
# project knows (the striker walks at 0.3 m/s and turns at 1.05 rad/s), far below a typo's 1e300.
MAX_LINEAR_M_S: Final = 5.0
MAX_ANGULAR_RAD_S: Final = 2.0 * math.pi  # one turn a second


def _short(value: object) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _one_line(message: str) -> str:
    # names come from the file: a key with a line break must not split the error line
    return message.replace("\r", "\\r").replace("\n", "\\n")


class _Reader:
    """Typed access to a parsed document; every failure names the file and the entry."""

    def __init__(self, origin: str):
        self.origin = origin

    def fail(self, where: str, reason: str) -> SkillError:
        return SkillError(_one_line(f"{self.origin}: {where}: {reason}"))

    def mapping(self, value: object, where: str, allowed: set[str] | None = None) -> dict[str, Any]:
        if not isinstance(value, dict):
            raise self.fail(where, f"must be a mapping, got {_short(value)}")
        for key in value:
            if not isinstance(key, str):
                raise self.fail(where, f"key {_short(key)} must be text")
            if allowed is not None and key not in allowed:
                raise self.fail(
                    f"{where}.{key}", f"unknown entry (expected one of {', '.join(sorted(allowed))})"
                )
        return value

    def text(self, value: object, where: str, *, longest: int = MAX_TEXT) -> str:
        if not isinstance(value, str) or not value.strip():
            raise self.fail(where, f"must be non-empty text, got {_short(value)}")
        if len(value) > longest:
            raise self.fail(where, f"{len(value)} characters, more than the {longest} allowed")
        return value

    def name(self, value: object, where: str) -> str:
        text = self.text(value, where, longest=MAX_NAME)
        if not _NAME.match(text):
            raise self.fail(where, f"{_short(text)} is not a name (letters, digits, '_', '.', '-')")
        return text

    def number(self, value: object, where: str, *, positive: bool = False) -> float:
        if isinstance(value, bool) or not isinstance(value, int | float) or not _finite(value):
            raise self.fail(where, f"must be a finite number, got {_short(value)}")
        if positive and value <= 0:
            raise self.fail(where, f"must be > 0, got {_short(value)}")
        return float(value)

    def integer(self, value: object, where: str, *, low: int = 0, high: int = _MAX_UNITS) -> int:
        if isinstance(value, bool) or not isinstance(value, int) or not low <= value <= high:
            raise self.fail(where, f"must be an integer in [{low}, {high}], got {_short(value)}")
        return value

    def description(self, entry: Mapping[str, Any], where: str) -> None:
        """An entry's optional ``description``: text (a YAML structure there is a mistake)."""
        if "description" in entry and not isinstance(entry["description"], str):
            place = f"{where}.description" if where else "description"
            raise self.fail(place, f"must be text, got {_short(entry['description'])}")

    def boolean(self, value: object, where: str) -> bool:
        if not isinstance(value, bool):
            raise self.fail(where, f"must be true or false, got {_short(value)}")
        return value


def _read_percept(reader: _Reader, name: str, value: object, match: str) -> PerceptSource:
    where = f"percepts.{name}"
    entry = reader.mapping(value, where, _PERCEPT_KEYS)
    reader.description(entry, where)
    for key in ("topic", "type", "extractor", "units"):
        if key not in entry:
            raise reader.fail(where, f"needs {key!r}")
    topic = reader.text(entry["topic"], f"{where}.topic")
    if not _TOPIC.match(topic):
        raise reader.fail(f"{where}.topic", f"{_short(topic)} is not a ROS topic name")
    message_type = message_type_name(reader.text(entry["type"], f"{where}.type"))
    if message_type not in EXTRACTORS:
        raise reader.fail(
            f"{where}.type", f"{message_type} has no extractors (supported: {', '.join(sorted(EXTRACTORS))})"
        )
    extractor = reader.text(entry["extractor"], f"{where}.extractor")
    units = reader.text(entry["units"], f"{where}.units")
    parameters = reader.mapping(entry.get("parameters", {}), f"{where}.parameters")
    try:
        extract = build_extractor(message_type, extractor, units, parameters)
    except ExtractorError as error:
        raise reader.fail(f"{where}.{error.entry}", str(error)) from None
    frame = None
    if "frame" in entry:
        frame = reader.text(entry["frame"], f"{where}.frame")
        if not is_stamped(message_type):
            raise reader.fail(f"{where}.frame", f"{message_type} has no header, so no frame to check")
    if match == EXACT and not is_stamped(message_type):
        raise reader.fail(
            f"{where}.type",
            f"{message_type} has no header stamp; exact matching needs one (use match: latest)",
        )
    low, high = plausible_range(message_type, extractor, units)
    if "range" in entry:
        bounds = entry["range"]
        if not isinstance(bounds, list) or len(bounds) != 2:
            raise reader.fail(f"{where}.range", f"must be [low, high], got {_short(bounds)}")
        low = reader.number(bounds[0], f"{where}.range")
        high = reader.number(bounds[1], f"{where}.range")
        if not low < high:
            raise reader.fail(f"{where}.range", f"low {low:g} must lie below high {high:g}")
    absent = None if entry.get("absent") is None else reader.number(entry["absent"], f"{where}.absent")
    if absent is not None and not low <= absent <= high:
        raise reader.fail(f"{where}.absent", f"{absent:g} lies outside the plausible range {low:g}..{high:g}")
    return PerceptSource(
        name, topic, message_type, extractor, units, absent, frame, dict(parameters), extract, low, high
    )


def _read_step(reader: _Reader, value: object) -> StepRule:
    entry = reader.mapping(value, "step", {"match", "rate_hz", "max_age_s"})
    match = entry.get("match", EXACT)
    if match not in MATCHES:
        raise reader.fail("step.match", f"{_short(match)} is not one of {', '.join(MATCHES)}")
    if match == EXACT:
        if "max_age_s" in entry:
            raise reader.fail("step.max_age_s", "only for match: latest (exact matching waits for the stamp)")
        # under exact matching a rate is the one the world's protocol steps at (the striker's 10 Hz):
        # what a reaction in seconds counts in; the steps still come by their stamps
        if "rate_hz" in entry:
            return StepRule(EXACT, reader.number(entry["rate_hz"], "step.rate_hz", positive=True))
        return StepRule(EXACT)
    if "rate_hz" not in entry:
        raise reader.fail("step.rate_hz", "match: latest needs the control rate")
    rate = reader.number(entry["rate_hz"], "step.rate_hz", positive=True)
    ages = reader.mapping(entry.get("max_age_s", {}), "step.max_age_s")
    max_age = {str(k): reader.number(v, f"step.max_age_s.{k}", positive=True) for k, v in ages.items()}
    default = max_age.pop("default", math.inf)
    return StepRule(LATEST, rate, max_age, default)


def _read_derived(reader: _Reader, name: str, value: object) -> DerivedPercept:
    where = f"derived.{name}"
    entry = reader.mapping(value, where, _DERIVED_KEYS)
    reader.description(entry, where)
    operation = entry.get("operation")
    if not isinstance(operation, str) or operation not in DERIVED_OPERATIONS:
        raise reader.fail(
            f"{where}.operation", f"{_short(operation)} is not one of {', '.join(DERIVED_OPERATIONS)}"
        )
    inputs = entry.get("of")
    if isinstance(inputs, str):
        inputs = [inputs]
    if not isinstance(inputs, list) or not all(isinstance(i, str) for i in inputs):
        raise reader.fail(f"{where}.of", "must list the percepts it combines")
    fewest, most = DERIVED_OPERATIONS[operation]
    if not fewest <= len(inputs) <= most:
        count = str(fewest) if fewest == most else f"{fewest} to {most}"
        raise reader.fail(f"{where}.of", f"{operation} takes {count} percepts, got {len(inputs)}")
    units = reader.text(entry["units"], f"{where}.units") if "units" in entry else ""
    by = 0.0
    if operation in BY_OPERATIONS:
        if "by" not in entry:
            what = "the two radii's sum" if operation == "path_gap" else "how far beyond the first point"
            raise reader.fail(f"{where}.by", f"{operation} needs 'by' ({what})")
        by = reader.number(entry["by"], f"{where}.by")
    elif "by" in entry:
        raise reader.fail(f"{where}.by", f"only {', '.join(BY_OPERATIONS)} take 'by', not {operation}")
    return DerivedPercept(name, operation, tuple(inputs), units, by)


def _derived_units(
    reader: _Reader, percepts: list[PerceptSource], derived: list[DerivedPercept]
) -> list[DerivedPercept]:
    """The derived percepts with their units: an angle operation's from its inputs' units.

    An angle operation's angle inputs must share deg or rad, its distance inputs one unit; its
    result is an angle in the former or a length in the latter (``units``, when the file gives
    them, must say the same: a path_gap is a length, not degrees).
    """
    units = {p.name: p.units for p in percepts}
    by_name = {d.name: d for d in derived}
    done: dict[str, DerivedPercept] = {}

    def settle(item: DerivedPercept) -> DerivedPercept:
        if item.name in done:
            return done[item.name]
        for source in item.inputs:  # the inputs' units first (no cycles: checked before)
            if source in by_name:
                units[source] = settle(by_name[source]).units
        if item.operation not in ANGLE_INPUTS:
            done[item.name] = item
            units[item.name] = item.units
            return item
        where = f"derived.{item.name}"
        angles = {units[item.inputs[k]] for k in ANGLE_INPUTS[item.operation]}
        angle = next(iter(angles))
        if len(angles) != 1 or angle not in ANGLE_UNITS:
            found = ", ".join(
                f"{item.inputs[k]} {units[item.inputs[k]]!r}" for k in ANGLE_INPUTS[item.operation]
            )
            raise reader.fail(
                f"{where}.of", f"{item.operation}'s angles must all be in deg or all in rad ({found})"
            )
        result = angle
        if item.operation in DISTANCE_INPUTS:
            lengths = {units[item.inputs[k]] for k in DISTANCE_INPUTS[item.operation]}
            length = next(iter(lengths))
            if len(lengths) != 1 or length in ANGLE_UNITS:
                found = ", ".join(
                    f"{item.inputs[k]} {units[item.inputs[k]]!r}" for k in DISTANCE_INPUTS[item.operation]
                )
                raise reader.fail(
                    f"{where}.of", f"{item.operation}'s distances must share one length unit ({found})"
                )
            if item.operation not in ANGLE_RESULTS:
                result = length
        if item.units and item.units != result:
            kind = "an angle" if item.operation in ANGLE_RESULTS else "a length"
            raise reader.fail(
                f"{where}.units",
                f"{item.operation} gives {kind} in {result!r} (its inputs' units), not {item.units!r}",
            )
        settled = replace(item, units=result, angles=angle)
        done[item.name] = settled
        units[item.name] = result
        return settled

    return [settle(item) for item in derived]


def _check_derived(reader: _Reader, percepts: list[PerceptSource], derived: list[DerivedPercept]) -> None:
    known = {p.name for p in percepts} | {d.name for d in derived}
    by_name = {d.name: d for d in derived}
    for item in derived:
        for source in item.inputs:
            if source not in known:
                raise reader.fail(f"derived.{item.name}.of", f"unknown percept {source!r}")
    # a derived percept may use another one; the order of evaluation must exist (no cycle)
    state: dict[str, int] = {}

    def visit(name: str, path: list[str]) -> None:
        if state.get(name) == 2 or name not in by_name:
            return
        if state.get(name) == 1:
            cycle = " -> ".join([*path[path.index(name) :], name])
            raise reader.fail(f"derived.{name}.of", f"forms a cycle ({cycle})")
        state[name] = 1
        for source in by_name[name].inputs:
            visit(source, [*path, name])
        state[name] = 2

    for item in derived:
        visit(item.name, [])


def _read_filters(reader: _Reader, value: object, percepts: list[PerceptSource]) -> list[PointFilter]:
    """``filters:``: each a distance and a bearing percept read from one topic (skills.filters)."""
    entry = reader.mapping(value, "filters")
    by_name = {p.name: p for p in percepts}
    taken: dict[str, str] = {}
    found = []
    for key, raw in entry.items():
        name = reader.name(key, f"filters.{key}")
        where = f"filters.{name}"
        item = reader.mapping(raw, where, FILTER_KEYS)
        reader.description(item, where)
        pair = item.get("of")
        if not isinstance(pair, list) or len(pair) != 2 or not all(isinstance(p, str) for p in pair):
            raise reader.fail(f"{where}.of", "must name [distance, bearing]: two read percepts of one object")
        for percept in pair:
            if percept not in by_name:
                raise reader.fail(
                    f"{where}.of", f"{percept!r} is not a read percept (derived ones are computed after)"
                )
            if percept in taken:
                raise reader.fail(
                    f"{where}.of", f"{percept!r} is already filtered by filters.{taken[percept]}"
                )
            taken[percept] = name
        distance, bearing = by_name[pair[0]], by_name[pair[1]]
        if distance.units not in LENGTH_UNITS:
            raise reader.fail(
                f"{where}.of",
                f"{distance.name} must be a distance (units {', '.join(LENGTH_UNITS)}), "
                f"not {distance.units!r}",
            )
        if bearing.units not in ANGLE_UNITS:
            raise reader.fail(
                f"{where}.of",
                f"{bearing.name} must be a bearing (units {', '.join(ANGLE_UNITS)}), not {bearing.units!r}",
            )
        if distance.topic != bearing.topic:
            raise reader.fail(f"{where}.of", f"{distance.name} and {bearing.name} come from different topics")
        if "gain" not in item:
            raise reader.fail(
                f"{where}.gain", "needs the gain (0 < gain <= 1: the weight of each measurement)"
            )
        gain = reader.number(item["gain"], f"{where}.gain", positive=True)
        if gain > 1.0:
            raise reader.fail(
                f"{where}.gain", f"must be at most 1 (1: no filter), got {_short(item['gain'])}"
            )
        motion = item.get("motion", COMMAND)
        if motion not in MOTIONS:
            raise reader.fail(f"{where}.motion", f"{_short(motion)} is not one of {', '.join(MOTIONS)}")
        period = 0.0
        if motion == COMMAND:
            if "period_s" not in item:
                raise reader.fail(
                    f"{where}.period_s", "motion: command needs period_s (how long a step's command acts)"
                )
            period = reader.number(item["period_s"], f"{where}.period_s", positive=True)
        tracking = 0.0
        if "velocity_gain" in item:
            tracking = reader.number(item["velocity_gain"], f"{where}.velocity_gain")
            if not 0.0 <= tracking < 1.0:
                raise reader.fail(
                    f"{where}.velocity_gain", f"must be in [0, 1), got {_short(item['velocity_gain'])}"
                )
        found.append(PointFilter(name, distance.name, bearing.name, gain, motion, period, tracking))
    return found


def _read_resources(reader: _Reader, value: object) -> dict[str, int]:
    entry = reader.mapping(value, "resources")
    if not entry:
        raise reader.fail("resources", "needs at least one resource with its capacity")
    return {
        reader.name(k, f"resources.{k}"): reader.integer(v, f"resources.{k}", low=1) for k, v in entry.items()
    }


def _read_action(reader: _Reader, name: str, value: object, capacities: Mapping[str, int]) -> SkillAction:
    where = f"actions.{name}"
    entry = reader.mapping(value, where, {"twist", "resources", "description"})
    reader.description(entry, where)
    raw_twist = reader.mapping(entry.get("twist"), f"{where}.twist", set(TWIST_FIELDS))
    twist = {k: reader.number(v, f"{where}.twist.{k}") for k, v in raw_twist.items()}
    for twist_field, value in twist.items():
        _check_speed(reader, f"{where}.twist.{twist_field}", twist_field, value)
    if not any(twist.values()):
        raise reader.fail(f"{where}.twist", "must set a non-zero linear.x, linear.y or angular.z")
    needs = entry.get("resources")
    if isinstance(needs, str):
        needs = [needs]
    if isinstance(needs, list):
        needs = {
            reader.name(item, f"{where}.resources") if not isinstance(item, str) else item: 1
            for item in needs
        }
    needs = reader.mapping(needs, f"{where}.resources")
    if not needs:
        raise reader.fail(f"{where}.resources", "needs at least one resource")
    units = {}
    for resource, amount in needs.items():
        if resource not in capacities:
            declared = ", ".join(capacities)
            raise reader.fail(
                f"{where}.resources", f"needs undeclared resource {resource!r} (declared: {declared})"
            )
        units[resource] = reader.integer(amount, f"{where}.resources.{resource}", low=1)
        if units[resource] > capacities[resource]:
            raise reader.fail(
                f"{where}.resources.{resource}",
                f"needs {units[resource]} units, the capacity is {capacities[resource]}",
            )
    return SkillAction(name, twist, units)


def _check_speed(reader: _Reader, where: str, twist_field: str, value: float) -> None:
    """A Twist field within :data:`MAX_LINEAR_M_S` or :data:`MAX_ANGULAR_RAD_S`."""
    angular = twist_field.startswith("angular")
    limit, units = (MAX_ANGULAR_RAD_S, "rad/s") if angular else (MAX_LINEAR_M_S, "m/s")
    if abs(value) > limit:
        raise reader.fail(where, f"{value:g} {units} is beyond the plausible {limit:.4g} {units}")


def _read_gamepad(reader: _Reader, value: object, actions: list[SkillAction]) -> Gamepad:
    entry = reader.mapping(value, "gamepad", _GAMEPAD_KEYS)
    joy = reader.mapping(entry.get("joy", {}), "gamepad.joy", {"axes", "buttons"})
    joy_axes = None if "axes" not in joy else reader.integer(joy["axes"], "gamepad.joy.axes", low=1, high=64)
    joy_buttons = (
        None
        if "buttons" not in joy
        else reader.integer(joy["buttons"], "gamepad.joy.buttons", low=1, high=64)
    )
    used = [f for f in TWIST_FIELDS if any(action.twist.get(f) for action in actions)]
    axes: dict[str, int] = {}
    scales: dict[str, float] = {}
    for twist_field in TWIST_FIELDS:
        axis_key, scale_key = AXIS_OF_FIELD[twist_field], SCALE_OF_FIELD[twist_field]
        if axis_key not in entry:
            if twist_field in used:
                raise reader.fail(f"gamepad.{axis_key}", f"missing: an action commands {twist_field}")
            continue
        axis = reader.integer(entry[axis_key], f"gamepad.{axis_key}", high=63)
        if joy_axes is not None and axis >= joy_axes:
            raise reader.fail(f"gamepad.{axis_key}", f"axis {axis}, but the Joy has {joy_axes} axes")
        axes[twist_field] = axis
        scales[twist_field] = reader.number(entry.get(scale_key, 1.0), f"gamepad.{scale_key}", positive=True)
        # a full stick commands the scale: the same bound as an action's Twist
        _check_speed(reader, f"gamepad.{scale_key}", twist_field, scales[twist_field])
    enable = reader.integer(entry.get("enable_button", 0), "gamepad.enable_button", high=63)
    require = reader.boolean(entry.get("require_enable_button", True), "gamepad.require_enable_button")
    if require and joy_buttons is not None and enable >= joy_buttons:
        raise reader.fail("gamepad.enable_button", f"button {enable}, but the Joy has {joy_buttons} buttons")
    threshold = reader.number(entry.get("axis_threshold", 0.5), "gamepad.axis_threshold")
    if not 0.0 < threshold < 1.0:
        raise reader.fail("gamepad.axis_threshold", f"must lie in (0, 1), got {threshold}")
    return Gamepad(axes, scales, enable, require, threshold, joy_axes, joy_buttons)


def _read_goals(
    reader: _Reader, value: object, names: tuple[str, ...], base: Path | None
) -> tuple[GoalSet, object]:
    """The skill's goals, and what the skill's document records for them.

    A goals file's name is looked up beside the skill file (``base``) when it is not absolute,
    else among the shipped goals. A file's goals are recorded inline (its parsed document), so a
    network learned with the skill carries them and is read alike from any folder; a shipped
    goals name is recorded as the name.
    """
    try:
        if not isinstance(value, str):
            document = reader.mapping(value, "goals")
            return parse_goals(document, f"{reader.origin}: goals", percept_names=names), value
        path = Path(value)
        if base is not None and not path.is_absolute():
            path = base / path
        if not path.is_file() and value in packaged_goals():
            return load_goals(value, percept_names=names), value
        if not path.is_file():
            resolve_goals_path(path)  # its one-line error: no such file, and the shipped names
        found = read_yaml(path, GoalsError)
        return parse_goals(found, str(path), percept_names=names), found
    except GoalsError as error:
        message = str(error)
        if isinstance(value, str):
            message = f"{reader.origin}: goals: {message}"
        raise SkillError(_one_line(message)) from None


def _finite(value: int | float) -> bool:
    try:
        return math.isfinite(value)
    except OverflowError:  # an integer beyond any float (a fuzzed or mistyped file)
        return False


def _parent_path(reader: _Reader, value: object, base: Path | None) -> Path:
    """The skill file ``extends:`` names: a path (beside the extending file when relative) or the
    name of a shipped skill."""
    text = reader.text(value, "extends")
    path = Path(text)
    if base is not None and not path.is_absolute():
        path = base / path
    if path.is_file():
        return path
    shipped = packaged_skills()
    if text in shipped:
        return shipped[text]
    if path.exists():
        raise reader.fail("extends", f"{path}: not a regular file")
    raise reader.fail(
        "extends", f"{path}: no such skill file, and not a shipped skill ({', '.join(shipped) or 'none'})"
    )


def _extended(
    reader: _Reader, top: dict[str, Any], base: Path | None, chain: tuple[Path, ...]
) -> dict[str, Any]:
    """The document of a skill that ``extends:`` another: the parent's, merged with its own.

    The parent is read and checked as a skill of its own first (its errors name its file). Then
    the sections of named entries (:data:`MERGED_SECTIONS`) merge entry by entry: an entry of the
    extending file replaces the parent's entry of that name whole, in the parent's place (the
    percept vector keeps its order), ``null`` removes it, a new one comes after the parent's.
    Every other key (name, description, step, gamepad, goals) replaces the parent's value whole;
    ``gamepad: null`` removes the gamepad.
    """
    if "name" not in top:
        raise reader.fail("name", "a skill that extends another needs a name of its own")
    path = _parent_path(reader, top["extends"], base)
    resolved = path.resolve()
    if resolved in chain:
        names = " -> ".join(str(link) for link in (*chain, resolved))
        raise reader.fail("extends", f"{top['extends']}: extends itself ({names})")
    if len(chain) >= MAX_EXTENDS:
        raise reader.fail("extends", f"more than {MAX_EXTENDS} skill files extend one another")
    parent_document = parse_yaml(read_text(path, SkillError), str(path), SkillError)
    parent = _skill_from_dict(parent_document, str(path), path.parent, (*chain, resolved)).document
    merged = dict(parent)
    for key, value in top.items():
        if key == "extends":
            continue
        if key not in MERGED_SECTIONS or value is None:
            merged[key] = value
            continue
        section = dict(parent.get(key) or {})
        for name, entry in reader.mapping(value, key).items():
            if entry is not None:
                section[name] = entry
            elif name in section:
                del section[name]
            else:
                raise reader.fail(f"{key}.{name}", f"null removes an inherited entry, but {path} has none")
        merged[key] = section
    return merged


def skill_from_dict(document: object, origin: str = "<skill>", *, base: Path | None = None) -> Skill:
    """A checked :class:`Skill` from a parsed skill document.

    Args:
        document: The parsed YAML.
        origin: The file's name, the start of every error line.
        base: The folder a referenced goals file (or the file ``extends:`` names) is looked up in
            (the skill file's).

    Raises:
        SkillError: One line naming ``origin``, the entry and the reason.
    """
    return _skill_from_dict(document, origin, base, ())


def _skill_from_dict(document: object, origin: str, base: Path | None, chain: tuple[Path, ...]) -> Skill:
    reader = _Reader(origin)
    top = reader.mapping(document, "file", _TOP_KEYS)
    reader.description(top, "")
    if top.get("format") != FORMAT:
        raise reader.fail("format", f"must be {FORMAT!r}, got {_short(top.get('format'))}")
    if top.get("version") != VERSION or isinstance(top.get("version"), bool):
        raise reader.fail(
            "version", f"must be {VERSION}, got {_short(top.get('version'))} (newer than this ebn?)"
        )
    if "extends" in top:
        top = _extended(reader, top, base, chain)
        document = top  # what a network learned with it records: the whole skill, no parent to find
    name = reader.name(top.get("name"), "name")
    step = _read_step(reader, top.get("step", {}))
    raw_percepts = reader.mapping(top.get("percepts"), "percepts")
    if not raw_percepts:
        raise reader.fail("percepts", "needs at least one percept")
    percepts = [
        _read_percept(reader, reader.name(k, f"percepts.{k}"), v, step.match) for k, v in raw_percepts.items()
    ]
    raw_derived = reader.mapping(top.get("derived", {}) or {}, "derived")
    derived = []
    read_names = {p.name for p in percepts}
    for key, value in raw_derived.items():
        item = _read_derived(reader, reader.name(key, f"derived.{key}"), value)
        if item.name in read_names:
            raise reader.fail(f"derived.{item.name}", "a read percept has the same name")
        derived.append(item)
    _check_derived(reader, percepts, derived)
    derived = _derived_units(reader, percepts, derived)
    filters = _read_filters(reader, top.get("filters", {}) or {}, percepts)
    for topic in step.max_age_s:
        if topic not in {p.topic for p in percepts}:
            raise reader.fail(f"step.max_age_s.{topic}", "no percept reads this topic")
    capacities = _read_resources(reader, top.get("resources"))
    raw_actions = reader.mapping(top.get("actions"), "actions")
    if not raw_actions:
        raise reader.fail("actions", "needs at least one action")
    actions = [
        _read_action(reader, reader.name(k, f"actions.{k}"), v, capacities) for k, v in raw_actions.items()
    ]
    gamepad = None if top.get("gamepad") is None else _read_gamepad(reader, top["gamepad"], actions)
    if "goals" not in top:
        raise reader.fail("goals", "needs the skill's goals (a goals file's name or path, or inline)")
    names = tuple(p.name for p in percepts) + tuple(d.name for d in derived)
    goals, recorded_goals = _read_goals(reader, top["goals"], names, base)
    if isinstance(document, dict) and recorded_goals is not top["goals"]:
        document = {**document, "goals": recorded_goals}
    return Skill(
        name=name,
        percepts=tuple(percepts),
        derived=tuple(derived),
        step=step,
        actions=tuple(actions),
        resources=capacities,
        goals=goals,
        gamepad=gamepad,
        source=origin,
        filters=tuple(filters),
        document=document if isinstance(document, dict) else {},
    )


def loads_skill(text: str, origin: str = "<skill>", *, base: Path | None = None) -> Skill:
    """A skill from YAML text."""
    return skill_from_dict(parse_yaml(text, origin, SkillError), origin, base=base)


def packaged_skills() -> dict[str, Path]:
    """Name -> path of the skill files shipped in ``ebn_core/data/skills``."""
    folder = Path(str(resources.files("ebn_core") / "data" / "skills"))
    return {path.stem: path for path in sorted(folder.glob("*.yaml"))}


def resolve_skill_path(name_or_path: str | os.PathLike[str]) -> Path:
    """A skill file's path: an existing file, or the name of a shipped one (``go_to_ball``)."""
    path = Path(name_or_path)
    if path.is_file():
        return path
    shipped = packaged_skills()
    if str(name_or_path) in shipped:
        return shipped[str(name_or_path)]
    if path.is_dir():
        raise SkillError(f"{name_or_path}: is a directory, not a skill file")
    if path.exists():
        raise SkillError(f"{name_or_path}: not a regular file (a device or a pipe?), not a skill file")
    raise SkillError(
        f"{name_or_path}: no such skill file, and not a shipped skill ({', '.join(shipped) or 'none'})"
    )


def load_skill(name_or_path: str | os.PathLike[str]) -> Skill:
    """Read a skill file, or a shipped one by name (``go_to_ball``, ``avoid_obstacle``).

    A shipped skill keeps its name as its source, so files that record it do not depend on where
    the package is installed.
    """
    path = resolve_skill_path(name_or_path)
    document = parse_yaml(read_text(path, SkillError), str(path), SkillError)
    skill = _skill_from_dict(document, str(path), path.parent, (path.resolve(),))
    shipped = not Path(name_or_path).is_file() and str(name_or_path) in packaged_skills()
    return replace(skill, source=str(name_or_path)) if shipped else skill
