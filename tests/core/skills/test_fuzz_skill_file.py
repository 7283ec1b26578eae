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
from typing import Any

import yaml
from hypothesis import given
from hypothesis import strategies as st

from ebn_core.skills.model import SkillError
from ebn_core.skills.skill_file import loads_skill, resolve_skill_path
from ebn_core.skills.steps import PerceptReader
from ebn_testing import DATA
from ebn_testing.yaml_fuzz import DUMPER, fuzz_settings, get_at, mutate, paths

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
EXTRA_KEYS = ["format", "version", "percepts", "actions", "goals", "topic", "type"]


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
