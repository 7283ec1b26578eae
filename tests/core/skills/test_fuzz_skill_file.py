"""Fuzzing skill files: a mutated file either loads or raises one SkillError line naming the file.

The valid skill files (a test skill with every section, and the shipped go-to-ball skill) are
mutated (entries deleted, replaced by odd values, renamed, swapped with values from elsewhere,
extra keys, YAML aliases, garbled text) and loaded. The property: loading never raises anything but
:class:`SkillError`, whose message is one line that starts with the file's name; and a skill that
loads can read a step. ``--hypothesis-profile=long`` makes 20,000 new examples per test.
"""

from __future__ import annotations

import copy
import math
import time
from typing import Any

import pytest
import yaml
from hypothesis import given
from hypothesis import strategies as st

from ebn_core.skills.model import SkillError
from ebn_core.skills.skill_file import (
    MAX_ANGULAR_RAD_S,
    MAX_LINEAR_M_S,
    MAX_NAME,
    loads_skill,
    resolve_skill_path,
)
from ebn_core.skills.steps import PerceptReader
from ebn_testing import DATA
from ebn_testing.yaml_fuzz import DUMPER, duplicate_key, fuzz_settings, get_at, mutate, paths, shared_levels

ORIGIN = "fuzz.yaml"
BASES = [
    yaml.safe_load((DATA / "skills" / "keep_distance.yaml").read_text()),
    yaml.safe_load(resolve_skill_path("go_to_ball").read_text()),
]
_fuzz = fuzz_settings


ODD = [
    "",
    " ",
    "not",
    "base",
    "/scan",
    "/ball",
    "marker.distance",
    "ball.bearing",
    "distance",
    "nearest_gap",
    "min_range",
    "geometry_msgs/msg/PoseArray",
    "std_msgs/msg/Bool",
    "mm",
    "deg",
    "m/s",
    "latest",
    "exact",
    "linear.x",
    "angular.z",
    "angle_difference",
    "minimum",
    "go_to_ball",
    "x\ny",
    "ünï",
    "a" * 200,
]
# extra keys: the format's own, and the misspellings and new entries a file may get wrong
EXTRA_KEYS = [
    "format",
    "version",
    "percepts",
    "actions",
    "goals",
    "topic",
    "type",
    "percept",
    "extends",
    "range",
]


@st.composite
def mutated(draw: Any) -> str:
    data = copy.deepcopy(draw(st.sampled_from(BASES)))
    for _ in range(draw(st.integers(1, 3))):
        data = mutate(data, draw, ODD, EXTRA_KEYS)
    try:
        text = yaml.dump(data, Dumper=DUMPER, sort_keys=False, allow_unicode=True)
    except (yaml.YAMLError, RecursionError, ValueError):
        text = "format: ebn-skill\n"
    if draw(st.integers(0, 9)) == 0:  # garble the text itself
        cut = draw(st.integers(0, len(text)))
        text = text[:cut] + draw(st.sampled_from(["\t", ": :", "[", "*x", "&a", "\x00", "'"])) + text[cut:]
    return text


def _check(text: str) -> None:
    try:
        skill = loads_skill(text, ORIGIN)
    except SkillError as error:
        message = str(error)
        assert "\n" not in message, message
        assert message.startswith(f"{ORIGIN}: ") or message.startswith("fuzz.yaml"), message
        return
    reader = PerceptReader(skill)
    vector = reader.vector({})
    assert len(vector) == len(skill.percept_names)
    for value, percept in zip(vector, skill.percepts, strict=False):
        assert math.isnan(value) or value == percept.absent
    # what loads is bounded: names, Twists, ranges, the goals' edges
    assert len(skill.name) <= MAX_NAME and all(len(name) <= MAX_NAME for name in skill.percept_names)
    for action in skill.actions:
        for twist_field, speed in action.twist.items():
            limit = MAX_ANGULAR_RAD_S if twist_field.startswith("angular") else MAX_LINEAR_M_S
            assert abs(speed) <= limit, (action.name, twist_field, speed)
    for percept in skill.percepts:
        assert percept.low < percept.high and not math.isnan(percept.low + percept.high)
    for proposition in skill.goals.propositions:
        assert proposition.membership is not None
        assert not any(math.isnan(point) for point in proposition.membership.points)


@_fuzz(1500)
@given(mutated())
def test_a_mutated_skill_file_loads_or_fails_in_one_line_naming_the_file(text: str) -> None:
    _check(text)


@_fuzz(300)
@given(st.text(max_size=200))
def test_arbitrary_text_loads_or_fails_in_one_line(text: str) -> None:
    _check(text)


def test_an_integer_too_large_for_a_float_fails_in_one_line_wherever_a_number_goes() -> None:
    # Found by the fuzzer: math.isfinite(10**400) raises OverflowError instead of saying no.
    for base in BASES:
        for path in paths(base):
            value = get_at(base, path)
            if isinstance(value, int | float) and not isinstance(value, bool):
                document = copy.deepcopy(base)
                get_at(document, path[:-1])[path[-1]] = 10**400
                _check(yaml.dump(document, Dumper=DUMPER))


@_fuzz(300)
@given(st.sampled_from(BASES), st.floats(0.0, 1.0))
def test_a_key_given_twice_never_loads(base: Any, where: float) -> None:
    text, key = duplicate_key(yaml.dump(base, Dumper=DUMPER, sort_keys=False), where)
    assert key is not None
    with pytest.raises(SkillError) as caught:
        loads_skill(text, ORIGIN)
    message = str(caught.value)
    assert message.startswith(f"{ORIGIN}: line ") and "duplicate key" in message and "\n" not in message


def test_an_alias_bomb_anywhere_is_refused_without_being_expanded() -> None:
    started = time.perf_counter()
    for base in BASES:
        for path in paths(base)[1:]:
            document = copy.deepcopy(base)
            get_at(document, path[:-1])[path[-1]] = shared_levels(7)  # 10**7 leaves
            text = yaml.dump(document, Dumper=DUMPER, sort_keys=False)
            with pytest.raises(SkillError, match=r"^fuzz\.yaml: line \d+, column \d+: the YAML aliases"):
                loads_skill(text, ORIGIN)
    assert time.perf_counter() - started < 10.0
