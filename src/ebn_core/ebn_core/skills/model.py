"""A skill as data: what the robot perceives, how percepts form a step, what it can do, its goals.

Every object is immutable and holds plain values; :mod:`ebn_core.skills.skill_file` builds them
from a file and checks them, :mod:`ebn_core.skills.steps` turns messages into percept vectors with
them. Units are the file's: a percept declares its own.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, Final

from ebn_core.ebn.goals import GoalSet
from ebn_core.skills.extractors import Extract

EXACT: Final = "exact"
LATEST: Final = "latest"
MATCHES: Final = (EXACT, LATEST)

TWIST_FIELDS: Final = ("linear.x", "linear.y", "angular.z")
# teleop_twist_joy's parameter names for the axis that drives each Twist field
AXIS_OF_FIELD: Final = {
    "linear.x": "axis_linear.x",
    "linear.y": "axis_linear.y",
    "angular.z": "axis_angular.yaw",
}
SCALE_OF_FIELD: Final = {
    "linear.x": "scale_linear.x",
    "linear.y": "scale_linear.y",
    "angular.z": "scale_angular.yaw",
}

DERIVED_OPERATIONS: Final = {
    # name -> (fewest inputs, most inputs)
    "difference": (2, 2),
    "absolute": (1, 1),
    "minimum": (2, 16),
    "maximum": (2, 16),
    "angle_difference": (2, 2),
    # of [a.distance, a.bearing, b.distance, b.bearing]: the point ``by`` beyond a on the line from
    # b through a (a ball's approach point behind it as seen from a goal), its distance / bearing
    "beyond_distance": (4, 4),
    "beyond_bearing": (4, 4),
    # of [a.gap, a.bearing]: how far the robot walks straight ahead before it touches a disc whose
    # gap (centre distance - ``by``) and bearing these are, ``by`` the sum of the two radii;
    # PATH_CLEAR when the straight walk passes it (an obstacle on the way, or not)
    "path_gap": (2, 2),
    # of [a.distance, a.bearing, b.distance, b.bearing]: a's signed distance from the straight path
    # (the segment) from the robot to b, > 0 when a lies left of it (a ball beside or on the way
    # to an approach point), in a's distance units
    "path_offset": (4, 4),
}
# Operations whose inputs include angles: the positions of their angle inputs (deg or rad, one
# unit) and of their distance inputs (one unit), and whether the result is an angle (else a length
# in the distance inputs' units). A derived percept's ``units`` are its result's.
ANGLE_INPUTS: Final = {
    "angle_difference": (0, 1),
    "beyond_distance": (1, 3),
    "beyond_bearing": (1, 3),
    "path_gap": (1,),
    "path_offset": (1, 3),
}
DISTANCE_INPUTS: Final = {
    "beyond_distance": (0, 2),
    "beyond_bearing": (0, 2),
    "path_gap": (0,),
    "path_offset": (0, 2),
}
ANGLE_RESULTS: Final = ("angle_difference", "beyond_bearing")
ANGLE_OPERATIONS: Final = tuple(ANGLE_INPUTS)
# Operations that take ``by``.
BY_OPERATIONS: Final = ("beyond_distance", "beyond_bearing", "path_gap")
PATH_CLEAR: Final = 1.0e6  # path_gap of a disc the straight walk passes (far beyond any field)

# temporal filters of a read point (skills.filters): how the robot's own motion is known
COMMAND: Final = "command"
NONE: Final = "none"
MOTIONS: Final = (COMMAND, NONE)
FILTER_KEYS: Final = {"of", "gain", "velocity_gain", "motion", "period_s", "description"}
LENGTH_UNITS: Final = {"m": 1.0, "cm": 100.0, "mm": 1000.0}  # percept units per metre
ANGLE_UNITS: Final = {"rad": 1.0, "deg": 180.0 / math.pi}  # percept units per radian


@dataclass(frozen=True)
class PointFilter:
    """One ``filters:`` entry: a distance and a bearing percept of one object, smoothed together
    (:mod:`ebn_core.skills.filters`)."""

    name: str
    distance: str
    bearing: str
    gain: float  # 0 < gain <= 1: the weight of each step's measurement
    motion: str = COMMAND
    period_s: float = 0.1  # how long one step's command acts (motion: command)
    velocity_gain: float = 0.0  # 0: the object stands; > 0: its own velocity is tracked (alpha-beta)


class SkillError(ValueError):
    """A skill file that cannot be read or is malformed, or a source that does not fit it (one line
    naming the file, the entry and the reason)."""


@dataclass(frozen=True)
class PerceptSource:
    """A percept read from one topic by one extractor.

    ``absent`` is the value when the source has nothing (no message within its maximum age, or a
    message with nothing in it); None makes such a step unusable. A value read outside
    [``low``, ``high``] (:func:`~ebn_core.skills.extractors.plausible_range`, or the file's
    ``range``) makes the step unusable too.
    """

    name: str
    topic: str
    message_type: str
    extractor: str
    units: str
    absent: float | None = None
    frame: str | None = None
    parameters: Mapping[str, Any] = field(default_factory=dict)
    extract: Extract | None = field(default=None, compare=False, repr=False)
    # the plausible values (percept units): a read outside them is a fault, the percept missing
    low: float = -math.inf
    high: float = math.inf


@dataclass(frozen=True)
class DerivedPercept:
    """A percept computed from other percepts by one fixed operation (never code)."""

    name: str
    operation: str
    inputs: tuple[str, ...]
    units: str = ""  # the result's
    by: float = 0.0  # beyond_*: how far beyond the first point (in its distance's units)
    angles: str = ""  # an angle operation's: the units of its angle inputs (deg or rad)

    @property
    def degrees(self) -> bool:
        """True when the operation's angle inputs are in degrees."""
        return self.angles == "deg"


@dataclass(frozen=True)
class StepRule:
    """How the percepts form one step.

    ``exact``: the messages of every source carrying one ``header.stamp`` (the lockstep simulator).
    ``latest``: at ``rate_hz``, each source's latest message, missing when older than its max age.
    Under ``exact`` a ``rate_hz`` is the one its world's protocol steps at (the striker's 10 Hz),
    what a reaction in seconds is counted in (None: the protocol fixes none).
    """

    match: str = EXACT
    rate_hz: float | None = None
    max_age_s: Mapping[str, float] = field(default_factory=dict)
    default_max_age_s: float = math.inf

    def max_age(self, topic: str) -> float:
        """The maximum age (s) of ``topic``'s latest message."""
        return self.max_age_s.get(topic, self.default_max_age_s)


@dataclass(frozen=True)
class SkillAction:
    """An action: the Twist it commands (fields of :data:`TWIST_FIELDS`) and the resources it needs."""

    name: str
    twist: Mapping[str, float]
    resources: Mapping[str, int]


@dataclass(frozen=True)
class Gamepad:
    """The teleop_twist_joy mapping of a gamepad to the skill's Twist fields."""

    axes: Mapping[str, int]  # Twist field -> Joy axis index
    scales: Mapping[str, float]  # Twist field -> scale
    enable_button: int = 0
    require_enable_button: bool = True
    axis_threshold: float = 0.5
    joy_axes: int | None = None  # how many axes the Joy has, when declared
    joy_buttons: int | None = None


@dataclass(frozen=True)
class Skill:
    """One skill: percepts (read, filtered and derived), the step rule, actions, resources, gamepad,
    goals."""

    name: str
    percepts: tuple[PerceptSource, ...]
    derived: tuple[DerivedPercept, ...]
    step: StepRule
    actions: tuple[SkillAction, ...]
    resources: Mapping[str, int]
    goals: GoalSet
    gamepad: Gamepad | None = None
    source: str = ""
    filters: tuple[PointFilter, ...] = ()  # temporal filters of read percepts (skills.filters)
    document: Mapping[str, Any] = field(default_factory=dict, compare=False, repr=False)

    @property
    def percept_names(self) -> tuple[str, ...]:
        """All percept names in vector order: the read ones, then the derived ones, as declared."""
        return tuple(p.name for p in self.percepts) + tuple(d.name for d in self.derived)

    @property
    def action_names(self) -> tuple[str, ...]:
        """The action names, as declared."""
        return tuple(action.name for action in self.actions)

    @property
    def topics(self) -> dict[str, str]:
        """Topic -> message type of every source, in declaration order."""
        return {p.topic: p.message_type for p in self.percepts}

    def action(self, name: str) -> SkillAction:
        """The action called ``name``."""
        for action in self.actions:
            if action.name == name:
                return action
        raise KeyError(name)

    def units(self, name: str) -> str:
        """The units of a percept."""
        for percept in self.percepts:
            if percept.name == name:
                return percept.units
        for derived in self.derived:
            if derived.name == name:
                return derived.units
        raise KeyError(name)
