"""From messages to percept vectors: the skill's extractors, derived percepts and step rule.

:class:`PerceptReader` compiles a skill once (extractors per topic, derived percepts in an order
that evaluates every input first) and then turns the messages of one step (topic -> message or
None) into a float64 vector in :attr:`Skill.percept_names` order. A percept without a message or
with nothing in it takes its ``absent`` value; without one it is NaN, and :meth:`missing` names it.

Steps are formed as the skill says: :func:`exact_steps` groups messages by ``header.stamp`` (the
lockstep simulator), :func:`latest_steps` samples each source's latest message at the control rate
and drops those older than their maximum age (sensors that are not synchronised).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Collection, Iterable, Mapping, Sequence
from dataclasses import replace
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from ebn_core.io.cdr import MESSAGE_DECODERS
from ebn_core.skills.extractors import Extract, frame_of, stamp_of
from ebn_core.skills.filters import PerceptFilters, filter_rows
from ebn_core.skills.model import EXACT, PATH_CLEAR, Skill, SkillError
from ebn_core.worlds.percepts import wrap_degrees

if TYPE_CHECKING:
    from ebn_core.worlds.demonstration import Demonstration

_NAN = math.nan


def _wrap_radians(angle: float) -> float:
    angle = math.fmod(angle, 2.0 * math.pi)
    if angle <= -math.pi:
        angle += 2.0 * math.pi
    elif angle > math.pi:
        angle -= 2.0 * math.pi
    return angle


def beyond_point(values: list[float], by: float, degrees: bool) -> tuple[float, float]:
    """(distance, bearing) of the point ``by`` beyond a on the line from b through a.

    ``values`` = [a.distance, a.bearing, b.distance, b.bearing] in the robot's frame; bearings
    in degrees or radians. When a and b coincide the line has no direction: a itself.
    """
    scale = math.pi / 180.0 if degrees else 1.0
    ax, ay = values[0] * math.cos(values[1] * scale), values[0] * math.sin(values[1] * scale)
    bx, by_ = values[2] * math.cos(values[3] * scale), values[2] * math.sin(values[3] * scale)
    length = math.hypot(ax - bx, ay - by_)
    if length > 0.0:
        ax, ay = ax + by * (ax - bx) / length, ay + by * (ay - by_) / length
    return math.hypot(ax, ay), math.atan2(ay, ax) / scale


def path_gap(values: list[float], by: float, degrees: bool) -> float:
    """How far a straight walk along the heading goes before it touches a disc.

    ``values`` = [gap, bearing] of the disc (gap = centre distance - ``by``, ``by`` the sum of the
    robot's and the disc's radii); :data:`~ebn_core.skills.model.PATH_CLEAR` when the walk passes
    it (the disc behind, or beside the robot's path by ``by`` or more). Touching already: 0.
    """
    centre = values[0] + by
    angle = values[1] * (math.pi / 180.0 if degrees else 1.0)
    ahead, beside = centre * math.cos(angle), abs(centre * math.sin(angle))
    if ahead <= 0.0 or beside >= by:
        return PATH_CLEAR
    return max(0.0, ahead - math.sqrt(by * by - beside * beside))


def path_offset(values: list[float], degrees: bool) -> float:
    """a's signed distance from the segment from the robot (the origin) to b; > 0: a lies left of it.

    ``values`` = [a.distance, a.bearing, b.distance, b.bearing] in the robot's frame; bearings
    in degrees or radians. Where a's foot on the path's line falls behind the robot or beyond b,
    the distance to that end (signed by the side of the line a lies on; on the line: > 0); when b
    is at the robot, a's distance. Rounded to 1e-6 of the unit: a distance that is constant in
    the geometry (a ball is always ``by`` from its own approach point) is then one value, not a
    spread of rounding errors that a discretization would cut.
    """
    scale = math.pi / 180.0 if degrees else 1.0
    ax, ay = values[0] * math.cos(values[1] * scale), values[0] * math.sin(values[1] * scale)
    bx, by = values[2] * math.cos(values[3] * scale), values[2] * math.sin(values[3] * scale)
    length = math.hypot(bx, by)
    if length == 0.0:
        return round(math.hypot(ax, ay), 6)
    across = (ay * bx - ax * by) / length
    along = (ax * bx + ay * by) / length
    side = -1.0 if across < -1e-9 * length else 1.0  # on the line (to rounding): left
    if along < 0.0:
        offset = side * math.hypot(ax, ay)
    elif along > length:
        offset = side * math.hypot(ax - bx, ay - by)
    else:
        offset = across
    return round(offset, 6)


def _operation(name: str, angles: str, by: float = 0.0) -> Callable[[list[float]], float]:
    if name == "path_gap":
        return lambda v: path_gap(v, by, angles == "deg")
    if name == "path_offset":
        return lambda v: path_offset(v, angles == "deg")
    if name == "beyond_distance":
        return lambda v: beyond_point(v, by, angles == "deg")[0]
    if name == "beyond_bearing":
        return lambda v: beyond_point(v, by, angles == "deg")[1]
    if name == "difference":
        return lambda v: v[0] - v[1]
    if name == "absolute":
        return lambda v: abs(v[0])
    if name == "minimum":
        return min
    if name == "maximum":
        return max
    wrap = wrap_degrees if angles == "deg" else _wrap_radians
    return lambda v: wrap(v[0] - v[1])


class PerceptReader:
    """A skill compiled for reading: messages of one step -> the percept vector.

    ``live``: the reader runs the skill's temporal filters (:mod:`ebn_core.skills.filters`) on
    the steps it is given, in order, between the read and the derived percepts; its caller says
    where an episode starts (:meth:`reset`) and what the robot was sent (:meth:`commanded`). A
    reader that is not live (a bag's steps, read before their commands are known) gives the
    unfiltered values: :func:`filter_demonstration` filters the record.
    """

    def __init__(self, skill: Skill, *, live: bool = False):
        self.skill = skill
        self.filters = PerceptFilters(skill) if live and skill.filters else None
        self.names = skill.percept_names
        index = {name: k for k, name in enumerate(self.names)}
        self._sources: dict[str, list[tuple[int, Extract, str | None, float, str, float, float]]] = {}
        for k, percept in enumerate(skill.percepts):
            if percept.extract is None:
                raise SkillError(f"{skill.source}: percepts.{percept.name}: no compiled extractor")
            absent = _NAN if percept.absent is None else percept.absent
            self._sources.setdefault(percept.topic, []).append(
                (k, percept.extract, percept.frame, absent, percept.name, percept.low, percept.high)
            )
        # the values of the last row that lay outside their percept's plausible range (index ->
        # value), and how many reads each percept had refused so far
        self.implausible: dict[int, float] = {}
        self.refused = [0] * len(skill.percepts)
        self._absent = [_NAN if p.absent is None else float(p.absent) for p in skill.percepts] + [_NAN] * len(
            skill.derived
        )
        self._topics = skill.topics
        self._derived: list[tuple[int, Callable[[list[float]], float], list[int]]] = []
        done = {p.name for p in skill.percepts}
        pending = list(skill.derived)
        while pending:  # the file reader rejected cycles, so each pass places at least one
            for item in list(pending):
                if all(source in done for source in item.inputs):
                    self._derived.append(
                        (
                            index[item.name],
                            _operation(item.operation, item.angles, item.by),
                            [index[s] for s in item.inputs],
                        )
                    )
                    done.add(item.name)
                    pending.remove(item)

    @property
    def topics(self) -> dict[str, str]:
        """Topic -> message type of the sources."""
        return self._topics

    def vector(self, messages: Mapping[str, Any]) -> npt.NDArray[np.float64]:
        """The percepts of one step from each source topic's message (absent: missing or None).

        Raises:
            SkillError: A message's frame differs from the frame its percept declares.
        """
        return np.array(self.row(messages), dtype=np.float64)

    def row(self, messages: Mapping[str, Any]) -> list[float]:
        """:meth:`vector` as a list (what a reader of many steps stacks into one matrix)."""
        values = self._absent.copy()
        if self.implausible:
            self.implausible = {}
        for topic, readers in self._sources.items():
            message = messages.get(topic)
            if message is None:
                continue
            frame_id: str | None = None
            for k, extract, frame, absent, name, low, high in readers:
                if frame is not None:
                    if frame_id is None:
                        frame_id = frame_of(message)  # once per message: rclpy's fields are slow
                    if frame_id != frame:
                        raise SkillError(
                            f"{topic}: frame {frame_id!r}, but {self.skill.source}: "
                            f"percepts.{name} declares {frame!r}"
                        )
                value = extract(message)
                if value is None:
                    values[k] = absent
                elif low <= value <= high:
                    values[k] = value
                elif math.isfinite(value):  # outside its plausible range: a fault, the percept missing
                    values[k] = _NAN
                    self.implausible[k] = value
                    self.refused[k] += 1
                else:  # NaN (missing) and inf (not finite) as they are: their callers refuse both
                    values[k] = value
        if self.filters is not None:
            self.filters.apply(values)
        return self.derive(values)

    def derive(self, values: list[float]) -> list[float]:
        """Fill in the derived percepts of a row whose read percepts are set (in place; the row)."""
        for k, operation, inputs in self._derived:
            arguments = [float(values[i]) for i in inputs]
            values[k] = _NAN if any(math.isnan(a) for a in arguments) else operation(arguments)
        return values

    def reset(self) -> None:
        """A live reader: the next step starts an episode (the filters forget)."""
        if self.filters is not None:
            self.filters.reset()

    def commanded(self, actions: Iterable[str]) -> None:
        """A live reader: the actions the robot was sent after the last step (none: it stood)."""
        if self.filters is not None:
            self.filters.commanded(actions)

    def missing_in(self, values: Sequence[float]) -> list[str]:
        """The names of the percepts a row lacks (NaN: no message and no absent value); of the last
        row :meth:`row` read, a value refused as implausible is named with it and its range."""
        return [self._missing_name(k) for k, value in enumerate(values) if value != value]

    def _missing_name(self, k: int) -> str:
        if k not in self.implausible:
            return self.names[k]
        percept = self.skill.percepts[k]
        return (
            f"{percept.name} (read {self.implausible[k]:g} {percept.units}, outside its plausible "
            f"range {percept.low:g}..{percept.high:g})"
        )

    def missing(self, vector: npt.NDArray[np.float64]) -> list[str]:
        """The names of the percepts a vector lacks (NaN: no message and no absent value)."""
        if not np.isnan(vector).any():
            return []
        return [self.names[k] for k in np.flatnonzero(np.isnan(vector))]


def exact_steps(
    reader: PerceptReader, messages: Iterable[tuple[str, Any]]
) -> list[tuple[int, npt.NDArray[np.float64]]]:
    """(stamp ns, percepts) of each stamp any source carries, in stamp order (exact matching)."""
    return [(stamp, np.array(row, dtype=np.float64)) for stamp, row in exact_rows(reader, messages)]


def messages_by_stamp(
    messages: Iterable[tuple[str, Any]], topics: Collection[str]
) -> dict[int, dict[str, Any]]:
    """The messages of ``topics`` grouped by ``header.stamp`` (exact matching): stamp -> topic ->
    message, the first of a topic and stamp counting.

    Raises:
        SkillError: A message without header.stamp.
    """
    by_stamp: dict[int, dict[str, Any]] = {}
    for topic, message in messages:
        if topic not in topics:
            continue
        stamp = stamp_of(message)
        if stamp is None:
            raise SkillError(f"{topic}: a message without header.stamp cannot be matched exactly")
        step = by_stamp.get(stamp)
        if step is None:
            by_stamp[stamp] = {topic: message}
        elif topic not in step:  # the first of a stamp counts
            step[topic] = message
    return by_stamp


def exact_rows(reader: PerceptReader, messages: Iterable[tuple[str, Any]]) -> list[tuple[int, list[float]]]:
    """:func:`exact_steps` with each step's percepts as a list."""
    by_stamp = messages_by_stamp(messages, reader.topics)
    row = reader.row
    return [(stamp, row(by_stamp[stamp])) for stamp in sorted(by_stamp)]


def latest_steps(
    reader: PerceptReader,
    messages: Iterable[tuple[str, int, Any]],
    *,
    start_ns: int | None = None,
    end_ns: int | None = None,
    period_ns: int | None = None,
) -> list[tuple[int, npt.NDArray[np.float64]]]:
    """(tick ns, percepts) at the skill's control rate from each source's latest message.

    Args:
        reader: The compiled skill (its step rule gives the rate and the maximum ages).
        messages: (topic, time ns, message) in time order; the time is the receive (log) time.
        start_ns: The first tick (default: the first message's time).
        end_ns: The last tick at most (default: the last message's time).
        period_ns: The tick period (default: the skill's rate; given, the skill may match exactly:
            a robot's recording names its own ticks, whatever the skill's step rule).
    """
    rule = reader.skill.step
    if period_ns is None and (rule.match == EXACT or rule.rate_hz is None):
        raise SkillError(f"{reader.skill.source}: step: latest_steps needs match: latest and rate_hz")
    timeline = [(t, topic, m) for topic, t, m in messages if topic in reader.topics]
    if not timeline:
        return []
    timeline.sort(key=lambda item: item[0])
    first = timeline[0][0] if start_ns is None else start_ns
    last = timeline[-1][0] if end_ns is None else end_ns
    if period_ns is None:
        assert rule.rate_hz is not None
        period_ns = round(1e9 / rule.rate_hz)
    period = period_ns
    ages = {topic: rule.max_age(topic) * 1e9 for topic in reader.topics}
    latest: dict[str, tuple[int, Any]] = {}
    steps = []
    position = 0
    tick = first
    while tick <= last:
        while position < len(timeline) and timeline[position][0] <= tick:
            time, topic, message = timeline[position]
            latest[topic] = (time, message)
            position += 1
        fresh = {topic: m for topic, (t, m) in latest.items() if tick - t <= ages[topic]}
        steps.append((tick, reader.vector(fresh)))
        tick += period
    return steps


class RawPercepts:
    """A skill's percept row from raw CDR bytes per source topic (the learner's decoders), for
    nodes that step on their own clock (the teach node on a robot)."""

    def __init__(self, skill: Skill) -> None:
        self.reader = PerceptReader(skill)
        self._decoders = {topic: MESSAGE_DECODERS[kind] for topic, kind in skill.topics.items()}

    def __call__(self, raw: Mapping[str, bytes]) -> list[float]:
        """The row (absent values for topics not given); raises SkillError on a wrong frame."""
        return self.reader.row({topic: self._decoders[topic](data) for topic, data in raw.items()})


class StampedSteps:
    """Live exact matching: each source's message of one ``header.stamp``, handed out once all are in.

    Messages arrive on several topics in any order; a stamp whose set never completes (a lost
    message) is dropped once ``limit`` stamps wait, or when a later stamp completes.
    """

    def __init__(self, topics: Iterable[str], limit: int = 50) -> None:
        self.topics = frozenset(topics)
        self.limit = limit
        self._pending: dict[int, dict[str, Any]] = {}

    def add(self, topic: str, stamp: int, message: Any) -> dict[str, Any] | None:
        """Keep ``message``; the step's messages (topic -> message) once every topic has one."""
        step = self._pending.setdefault(stamp, {})
        step[topic] = message
        if len(step) < len(self.topics):
            if len(self._pending) > self.limit:
                del self._pending[min(self._pending)]
            return None
        for old in [s for s in self._pending if s <= stamp]:
            del self._pending[old]
        return step


def derived_operation(name: str, angles: str, by: float = 0.0) -> Callable[[list[float]], float]:
    """A derived percept's operation as a function of its input values (in ``of`` order);
    ``angles`` are the units of its angle inputs (deg or rad: :attr:`DerivedPercept.angles`)."""
    return _operation(name, angles, by)


def filter_demonstration(skill: Skill, demonstration: Demonstration) -> Demonstration:
    """A demonstration read with ``skill`` (its percept columns, unfiltered) with the skill's
    filters run along it and the derived percepts computed again from the filtered values; the
    same demonstration when the skill has no filters.

    Raises:
        SkillError: The demonstration's percepts are not the skill's.
    """
    if not skill.filters:
        return demonstration
    names = tuple(demonstration.percept_names or ())
    if names != skill.percept_names:
        raise SkillError(
            f"{skill.source}: filters: the demonstration's percepts are {', '.join(names) or 'unnamed'}, "
            f"not the skill's {', '.join(skill.percept_names)}"
        )
    reader = PerceptReader(skill)
    rows = filter_rows(skill, demonstration.percepts.tolist(), demonstration.commands, names)
    return replace(demonstration, percepts=np.array([reader.derive(row) for row in rows], dtype=np.float64))
