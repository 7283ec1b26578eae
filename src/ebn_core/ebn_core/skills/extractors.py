"""The fixed set of percept extractors over standard ROS messages (pure functions of message fields).

An extractor turns one deserialized message into one number, or None when the message holds
nothing to perceive (an empty PoseArray, a scan without a valid range in its sector, a joint that is
not in the JointState). It reads attributes only (``msg.point.x``, ``msg.header.frame_id``), so the
same function works on rosbags' deserialized messages, on rclpy messages and on plain objects.

Each extractor has a quantity (length, angle, speed, angular speed, count, or a raw number) whose
declared units pick the conversion from the message's SI units (REP 103: metres, radians). The
conversions are single multiplications (``hypot(x, y) * 1000.0`` for millimetres), so the paper's
percepts come out bit-identical to :func:`ebn_core.worlds.percepts.percepts_from_positions`.

Parameters of an extractor (``clearance`` of a gap, ``sector_deg`` of a scan, ``joint`` of a
JointState, ``radius_m`` of a count) are checked by :func:`build_extractor`, which returns the
compiled function; a wrong one raises :class:`ExtractorError` with the reason (the skill file
reader adds the file and entry).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any, Final

from ebn_core.worlds.percepts import bearing_degrees

Extract = Callable[[Any], float | None]

LENGTH: Final = "length"
ANGLE: Final = "angle"
SPEED: Final = "speed"
ANGULAR_SPEED: Final = "angular speed"
COUNT: Final = "count"
NUMBER: Final = "number"

# units -> factor from the SI unit of the quantity
UNITS: Final[dict[str, dict[str, float]]] = {
    LENGTH: {"m": 1.0, "cm": 100.0, "mm": 1000.0},
    ANGLE: {"rad": 1.0, "deg": 180.0 / math.pi},
    SPEED: {"m/s": 1.0, "mm/s": 1000.0},
    ANGULAR_SPEED: {"rad/s": 1.0, "deg/s": 180.0 / math.pi},
    COUNT: {"1": 1.0},
}

# The plausible range of each quantity in its SI unit: what a robot's sensor can report at all
# (a field, a building: 1 km; one turn either way; a fast vehicle's speeds). A value outside it is
# a fault (a driver's garbage, an overflow, a misconfigured frame), and a step holding one is not
# acted on: the skill's percept is missing, as the README promises for absurd percepts. A skill
# file widens or narrows it per percept (``range: [low, high]`` in the percept's units).
PLAUSIBLE_SI: Final[dict[str, tuple[float, float]]] = {
    LENGTH: (-1000.0, 1000.0),
    ANGLE: (-2.0 * math.pi, 2.0 * math.pi),
    SPEED: (-100.0, 100.0),
    ANGULAR_SPEED: (-100.0, 100.0),
    COUNT: (0.0, 1.0e6),
}


def plausible_range(message_type: str, extractor: str, units: str) -> tuple[float, float]:
    """The default plausible range of an extractor's values in ``units`` (any finite number for a
    raw number: its meaning is the user's)."""
    spec = EXTRACTORS[message_type][extractor]
    if spec.quantity not in PLAUSIBLE_SI:
        return (-math.inf, math.inf)
    low, high = PLAUSIBLE_SI[spec.quantity]
    scale = UNITS[spec.quantity][units]
    return (low * scale, high * scale)


POINT_STAMPED: Final = "geometry_msgs/msg/PointStamped"
POSE_STAMPED: Final = "geometry_msgs/msg/PoseStamped"
POSE_ARRAY: Final = "geometry_msgs/msg/PoseArray"
LASER_SCAN: Final = "sensor_msgs/msg/LaserScan"
RANGE: Final = "sensor_msgs/msg/Range"
ODOMETRY: Final = "nav_msgs/msg/Odometry"
JOINT_STATE: Final = "sensor_msgs/msg/JointState"
BOOL: Final = "std_msgs/msg/Bool"
NUMBER_TYPES: Final = tuple(
    f"std_msgs/msg/{kind}"
    for kind in (
        "Float32",
        "Float64",
        "Int8",
        "Int16",
        "Int32",
        "Int64",
        "UInt8",
        "UInt16",
        "UInt32",
        "UInt64",
    )
)
UNSTAMPED_TYPES: Final = (BOOL, *NUMBER_TYPES)


class ExtractorError(ValueError):
    """An extractor that does not exist for a type, or a parameter it cannot take.

    ``entry`` names the percept's entry at fault (type, extractor, units or parameters).
    """

    def __init__(self, entry: str, reason: str):
        super().__init__(reason)
        self.entry = entry


@dataclass(frozen=True)
class ExtractorSpec:
    """One extractor: its quantity, its parameters (name -> required) and its factory."""

    quantity: str
    parameters: Mapping[str, bool]
    factory: Callable[[float, Mapping[str, Any]], Extract]
    description: str


def message_type_name(text: str) -> str:
    """The full type name: ``geometry_msgs/PointStamped`` -> ``geometry_msgs/msg/PointStamped``."""
    parts = text.split("/")
    if len(parts) == 2:
        return f"{parts[0]}/msg/{parts[1]}"
    return text


def _bearing_in(scale: float) -> Callable[[float, float], float]:
    # degrees go through the protocol's own bearing function (bit-identical, -180 mapped to 180)
    if scale == UNITS[ANGLE]["deg"]:
        return bearing_degrees

    def bearing(x: float, y: float) -> float:
        angle = math.atan2(y, x)
        return math.pi if angle == -math.pi else angle

    return bearing


def _angle(scale: float, radians: float) -> float:
    return math.degrees(radians) if scale == UNITS[ANGLE]["deg"] else radians


def _yaw(q: Any) -> float:
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def _point_of(kind: str) -> Callable[[Any], Any]:
    if kind == "point":
        return lambda message: message.point
    return lambda message: message.pose.position


def _planar(kind: str) -> dict[str, ExtractorSpec]:
    """distance, bearing, x, y of a PointStamped (``point``) or PoseStamped (``pose``)."""
    point_of = _point_of(kind)

    def distance(scale: float, _: Mapping[str, Any]) -> Extract:
        def extract(message: Any) -> float:
            p = point_of(message)
            return math.hypot(p.x, p.y) * scale

        return extract

    def bearing(scale: float, _: Mapping[str, Any]) -> Extract:
        of = _bearing_in(scale)

        def extract(message: Any) -> float:
            p = point_of(message)
            return of(p.x, p.y)

        return extract

    def coordinate(axis: str) -> Callable[[float, Mapping[str, Any]], Extract]:
        def factory(scale: float, _: Mapping[str, Any]) -> Extract:
            return lambda message: float(getattr(point_of(message), axis)) * scale

        return factory

    specs = {
        "distance": ExtractorSpec(LENGTH, {}, distance, "distance from the frame's origin (x, y)"),
        "bearing": ExtractorSpec(ANGLE, {}, bearing, "bearing from the frame's x axis, left positive"),
        "x": ExtractorSpec(LENGTH, {}, coordinate("x"), "x in the message's frame"),
        "y": ExtractorSpec(LENGTH, {}, coordinate("y"), "y in the message's frame"),
    }
    if kind == "pose":
        specs["yaw"] = ExtractorSpec(
            ANGLE, {}, lambda scale, _: lambda m: _angle(scale, _yaw(m.pose.orientation)), "the pose's yaw"
        )
    return specs


# The last message _nearest saw and its answer: a PoseArray's distance and bearing extractors run on
# the same message one after the other. The message itself is held (not its id), so a new message
# can never be mistaken for it.
_last_nearest: list[Any] = [None, None]


def _nearest(message: Any) -> tuple[float, float, float] | None:
    """(centre distance m, x, y) of the nearest pose; ties go to the first, as in the paper's world."""
    if _last_nearest[0] is message:
        return _last_nearest[1]
    found = _nearest_of(message)
    _last_nearest[0], _last_nearest[1] = message, found
    return found


def _nearest_of(message: Any) -> tuple[float, float, float] | None:
    nearest = math.inf
    nx = ny = 0.0
    for pose in message.poses:
        p = pose.position
        distance = math.hypot(p.x, p.y)
        if distance < nearest:
            nearest, nx, ny = distance, p.x, p.y
        elif not distance < math.inf:  # NaN or inf: which pose is nearest is unknown, not absent
            return (math.nan, math.nan, math.nan)
    return None if nearest == math.inf else (nearest, nx, ny)


def _pose_array() -> dict[str, ExtractorSpec]:
    def distance(scale: float, _: Mapping[str, Any]) -> Extract:
        def extract(message: Any) -> float | None:
            nearest = _nearest(message)
            return None if nearest is None else nearest[0] * scale

        return extract

    def gap(scale: float, parameters: Mapping[str, Any]) -> Extract:
        clearance = float(parameters["clearance"])

        def extract(message: Any) -> float | None:
            nearest = _nearest(message)
            # (distance * scale) - clearance, in that order: the paper's gap, bit for bit
            return None if nearest is None else nearest[0] * scale - clearance

        return extract

    def bearing(scale: float, _: Mapping[str, Any]) -> Extract:
        of = _bearing_in(scale)

        def extract(message: Any) -> float | None:
            nearest = _nearest(message)
            return None if nearest is None else of(nearest[1], nearest[2])

        return extract

    def count(_scale: float, parameters: Mapping[str, Any]) -> Extract:
        radius = float(parameters["radius_m"])

        def extract(message: Any) -> float:
            return float(sum(1 for p in message.poses if math.hypot(p.position.x, p.position.y) <= radius))

        return extract

    return {
        "nearest_distance": ExtractorSpec(LENGTH, {}, distance, "centre distance of the nearest pose"),
        "nearest_gap": ExtractorSpec(
            LENGTH, {"clearance": True}, gap, "nearest centre distance minus clearance (percept units)"
        ),
        "nearest_bearing": ExtractorSpec(ANGLE, {}, bearing, "bearing of the nearest pose"),
        "count_within": ExtractorSpec(COUNT, {"radius_m": True}, count, "poses within radius_m metres"),
    }


def _sector(parameters: Mapping[str, Any]) -> tuple[float, float]:
    low, high = parameters.get("sector_deg", (-180.0, 180.0))
    return math.radians(float(low)), math.radians(float(high))


def _scan_minimum(message: Any, low: float, high: float) -> tuple[float, float] | None:
    """(range m, angle rad) of the shortest valid return within [low, high] (first on ties)."""
    best = math.inf
    best_angle = 0.0
    angle = float(message.angle_min)
    step = float(message.angle_increment)
    range_min, range_max = float(message.range_min), float(message.range_max)
    for index, value in enumerate(message.ranges):
        theta = angle + index * step
        if low <= theta <= high and range_min <= value <= range_max and value < best:
            best, best_angle = float(value), theta
    return None if best == math.inf else (best, best_angle)


def _laser_scan() -> dict[str, ExtractorSpec]:
    def minimum(scale: float, parameters: Mapping[str, Any]) -> Extract:
        low, high = _sector(parameters)

        def extract(message: Any) -> float | None:
            found = _scan_minimum(message, low, high)
            return None if found is None else found[0] * scale

        return extract

    def bearing(scale: float, parameters: Mapping[str, Any]) -> Extract:
        low, high = _sector(parameters)

        def extract(message: Any) -> float | None:
            found = _scan_minimum(message, low, high)
            return None if found is None else _angle(scale, found[1])

        return extract

    return {
        "min_range": ExtractorSpec(
            LENGTH, {"sector_deg": False}, minimum, "shortest valid range within sector_deg [low, high]"
        ),
        "min_range_bearing": ExtractorSpec(
            ANGLE, {"sector_deg": False}, bearing, "bearing of that shortest range"
        ),
    }


def _range() -> dict[str, ExtractorSpec]:
    def distance(scale: float, _: Mapping[str, Any]) -> Extract:
        def extract(message: Any) -> float | None:
            value = float(message.range)
            if not (float(message.min_range) <= value <= float(message.max_range)):
                return None  # +inf / -inf / outside the sensor's span: nothing detected
            return value * scale

        return extract

    return {"range": ExtractorSpec(LENGTH, {}, distance, "the measured range (None outside its span)")}


def _odometry() -> dict[str, ExtractorSpec]:
    def speed(scale: float, _: Mapping[str, Any]) -> Extract:
        return lambda m: math.hypot(m.twist.twist.linear.x, m.twist.twist.linear.y) * scale

    def linear_x(scale: float, _: Mapping[str, Any]) -> Extract:
        return lambda m: float(m.twist.twist.linear.x) * scale

    def yaw_rate(scale: float, _: Mapping[str, Any]) -> Extract:
        return lambda m: _angle(scale, float(m.twist.twist.angular.z))

    def coordinate(axis: str) -> Callable[[float, Mapping[str, Any]], Extract]:
        return lambda scale, _: lambda m: float(getattr(m.pose.pose.position, axis)) * scale

    return {
        "speed": ExtractorSpec(SPEED, {}, speed, "planar speed of the twist"),
        "linear_x": ExtractorSpec(SPEED, {}, linear_x, "forward speed"),
        "yaw_rate": ExtractorSpec(ANGULAR_SPEED, {}, yaw_rate, "angular.z of the twist"),
        "x": ExtractorSpec(LENGTH, {}, coordinate("x"), "position x"),
        "y": ExtractorSpec(LENGTH, {}, coordinate("y"), "position y"),
        "yaw": ExtractorSpec(
            ANGLE, {}, lambda scale, _: lambda m: _angle(scale, _yaw(m.pose.pose.orientation)), "heading"
        ),
    }


def _joint_state() -> dict[str, ExtractorSpec]:
    def field(name: str, quantity: str) -> ExtractorSpec:
        def factory(scale: float, parameters: Mapping[str, Any]) -> Extract:
            joint = str(parameters["joint"])

            def extract(message: Any) -> float | None:
                names = list(message.name)
                values = getattr(message, name)
                if joint not in names:
                    return None
                index = names.index(joint)
                return float(values[index]) * scale if index < len(values) else None

            return extract

        return ExtractorSpec(quantity, {"joint": True}, factory, f"the named joint's {name}")

    return {
        "position": field("position", NUMBER),
        "velocity": field("velocity", NUMBER),
        "effort": field("effort", NUMBER),
    }


def _number_data() -> dict[str, ExtractorSpec]:
    return {"data": ExtractorSpec(NUMBER, {}, lambda _s, _p: lambda m: float(m.data), "the number")}


def _bool_data() -> dict[str, ExtractorSpec]:
    return {"data": ExtractorSpec(NUMBER, {}, lambda _s, _p: lambda m: 1.0 if m.data else 0.0, "1 or 0")}


EXTRACTORS: Final[dict[str, dict[str, ExtractorSpec]]] = {
    POINT_STAMPED: _planar("point"),
    POSE_STAMPED: _planar("pose"),
    POSE_ARRAY: _pose_array(),
    LASER_SCAN: _laser_scan(),
    RANGE: _range(),
    ODOMETRY: _odometry(),
    JOINT_STATE: _joint_state(),
    BOOL: _bool_data(),
    **{kind: _number_data() for kind in NUMBER_TYPES},
}


def is_stamped(message_type: str) -> bool:
    """True when messages of the type carry ``header.stamp`` (exact matching needs it)."""
    return message_type not in UNSTAMPED_TYPES


def _check_parameters(spec: ExtractorSpec, parameters: Mapping[str, Any]) -> None:
    for name in parameters:
        if name not in spec.parameters:
            allowed = ", ".join(spec.parameters) or "none"
            raise ExtractorError(
                "parameters", f"unknown parameter {name!r} (this extractor takes: {allowed})"
            )
    for name, required in spec.parameters.items():
        if required and name not in parameters:
            raise ExtractorError("parameters", f"needs the parameter {name!r}")
    for name, value in parameters.items():
        if name == "joint":
            if not isinstance(value, str) or not value:
                raise ExtractorError("parameters", "joint: must be a joint's name")
        elif name == "sector_deg":
            if (
                not isinstance(value, list)
                or len(value) != 2
                or not all(_finite(v) for v in value)
                or not -360.0 <= value[0] <= value[1] <= 360.0
            ):
                raise ExtractorError("parameters", "sector_deg: needs [low, high] degrees with low <= high")
        elif not _finite(value):
            raise ExtractorError("parameters", f"{name}: must be a finite number, got {value!r}")
        elif name == "radius_m" and value < 0:
            raise ExtractorError("parameters", f"radius_m: must be >= 0, got {value!r}")


def _finite(value: Any) -> bool:
    if isinstance(value, bool) or not isinstance(value, int | float):
        return False
    try:
        return math.isfinite(value)
    except OverflowError:  # an integer beyond any float (a fuzzed or mistyped file)
        return False


def build_extractor(message_type: str, name: str, units: str, parameters: Mapping[str, Any]) -> Extract:
    """The compiled extractor ``name`` of ``message_type`` answering in ``units``.

    Raises:
        ExtractorError: The type has no such extractor, the units do not fit its quantity or a
            parameter is unknown, missing or malformed.
    """
    table = EXTRACTORS.get(message_type)
    if table is None:
        raise ExtractorError(
            "type", f"no extractors for type {message_type!r} (supported: {', '.join(sorted(EXTRACTORS))})"
        )
    spec = table.get(name)
    if spec is None:
        raise ExtractorError(
            "extractor", f"unknown extractor {name!r} for {message_type} (one of {', '.join(table)})"
        )
    scale = 1.0
    if spec.quantity in UNITS:
        choices = UNITS[spec.quantity]
        if units not in choices:
            raise ExtractorError(
                "units", f"units {units!r} do not fit a {spec.quantity} (one of {', '.join(choices)})"
            )
        scale = choices[units]
    _check_parameters(spec, parameters)
    return spec.factory(scale, parameters)


def frame_of(message: Any) -> str | None:
    """``header.frame_id`` of a stamped message, None for an unstamped one."""
    header = getattr(message, "header", None)
    return None if header is None else str(header.frame_id)


def stamp_of(message: Any) -> int | None:
    """``header.stamp`` in ns, None for an unstamped message."""
    header = getattr(message, "header", None)
    if header is None:
        return None
    return int(header.stamp.sec) * 1_000_000_000 + int(header.stamp.nanosec)
