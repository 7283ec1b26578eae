"""CDR decoders of the five message types a demonstration bag holds, to plain values.

rosbags deserializes any ROS type into message objects; a bag reader that needs six numbers of a
message spends most of its time building those objects. These decoders read the needed fields
straight from the CDR bytes (XCDR1 as ROS 2 writes it, either byte order) and validate the rest as
rosbags does: the encapsulation header, every string's length and terminator and UTF-8, every
sequence's length against the bytes that are there, and no more than alignment padding left over.
A damaged payload is a :class:`CdrError`; tests check each decoder against rosbags' deserializer.
"""

from __future__ import annotations

import struct
from collections.abc import Callable
from typing import Any, Final

from ebn_core.io.wire import (
    DIAGNOSTIC_STATUS_TYPE,
    ODOMETRY_TYPE,
    POINT_STAMPED_TYPE,
    POSE_ARRAY_TYPE,
    TWIST_STAMPED_TYPE,
)

_START: Final = 4  # alignment counts from the end of the 4-byte encapsulation header
_POSE_DOUBLES: Final = 7  # position (3) + orientation (4)
_ODOMETRY_DOUBLES: Final = 7 + 36 + 6 + 36  # pose, its covariance, twist, its covariance
_TWIST_DOUBLES: Final = 6
_MIN_KEY_VALUE_BYTES: Final = 2 * (4 + 1)  # two empty strings: a length and a terminator each


class CdrError(Exception):
    """A payload that is not a valid CDR message of its type; the message is one line."""


class _Layouts:
    """The struct layouts of one byte order, built once."""

    def __init__(self, order: str) -> None:
        self.order = order
        self.u32 = struct.Struct(order + "I")
        self.header = struct.Struct(order + "iII")  # stamp sec, nanosec, frame_id length
        self._doubles: dict[int, struct.Struct] = {}

    def doubles(self, count: int) -> struct.Struct:
        """``count`` float64 (one layout per count, kept)."""
        layout = self._doubles.get(count)
        if layout is None:
            layout = self._doubles[count] = struct.Struct(f"{self.order}{count}d")
        return layout


_LITTLE: Final = _Layouts("<")
_BIG: Final = _Layouts(">")


def _layouts(data: bytes) -> _Layouts:
    if len(data) < _START or data[0] != 0 or data[1] not in (0, 1):
        raise CdrError("invalid or unsupported CDR encapsulation")
    return _LITTLE if data[1] else _BIG


def _aligned(position: int, size: int) -> int:
    return position + (-(position - _START) % size)


def _text(data: bytes, start: int, end: int) -> str:
    """The string whose length field is at ``start - 4`` and which ends (terminator included) at ``end``."""
    if end > len(data) or end <= start:
        raise CdrError(f"invalid string length {end - start} at offset {start - 4 - _START}")
    if data[end - 1] != 0:
        raise CdrError(f"missing string terminator at offset {end - 1 - _START}")
    try:
        return data[start : end - 1].decode()
    except UnicodeDecodeError:
        raise CdrError(f"string at offset {start - 4 - _START} is not UTF-8") from None


def _string(data: bytes, position: int, layouts: _Layouts) -> tuple[str, int]:
    position = _aligned(position, 4)
    if position + 4 > len(data):
        raise CdrError(f"string length at offset {position - _START} past the end")
    (length,) = layouts.u32.unpack_from(data, position)
    end = position + 4 + length
    return _text(data, position + 4, end), end


def _count(data: bytes, position: int, layouts: _Layouts, minimum_bytes: int) -> tuple[int, int]:
    """A sequence length, checked against the bytes left (each element takes ``minimum_bytes``)."""
    position = _aligned(position, 4)
    if position + 4 > len(data):
        raise CdrError(f"sequence length at offset {position - _START} past the end")
    (count,) = layouts.u32.unpack_from(data, position)
    position += 4
    if position + count * minimum_bytes > len(data):
        raise CdrError(f"invalid sequence length {count} at offset {position - 4 - _START}")
    return count, position


def _doubles(data: bytes, position: int, layouts: _Layouts, count: int) -> tuple[tuple[float, ...], int]:
    position = _aligned(position, 8)
    end = position + 8 * count
    if end > len(data):
        raise CdrError(f"{count} float64 at offset {position - _START} run past the end")
    return layouts.doubles(count).unpack_from(data, position), end


def _header(data: bytes, layouts: _Layouts) -> tuple[int, int]:
    """(stamp ns, position after the header) of a message that starts with std_msgs/Header."""
    if len(data) < _START + 12:
        raise CdrError("header past the end")
    sec, nanosec, length = layouts.header.unpack_from(data, _START)
    _frame_id = _text(data, _START + 12, _START + 12 + length)
    return sec * 1_000_000_000 + nanosec, _START + 12 + length


def header_stamp(data: bytes) -> int:
    """The ``header.stamp`` (ns) of a message that starts with std_msgs/Header (its frame_id checked)."""
    return _header(data, _layouts(data))[0]


def _finished(data: bytes, position: int) -> None:
    # rosbags' rule: up to 3 bytes of padding may follow the last field, nothing more
    if position + 3 < len(data):
        raise CdrError(f"{len(data) - position} bytes left over after the message")


def point_stamped(data: bytes) -> tuple[int, float, float]:
    """geometry_msgs/PointStamped: (stamp ns, point.x, point.y)."""
    layouts = _layouts(data)
    stamp, position = _header(data, layouts)
    (x, y, _z), position = _doubles(data, position, layouts, 3)
    _finished(data, position)
    return stamp, x, y


def pose_array(data: bytes) -> tuple[int, tuple[tuple[float, float], ...]]:
    """geometry_msgs/PoseArray: (stamp ns, the (x, y) of each pose's position)."""
    layouts = _layouts(data)
    stamp, position = _header(data, layouts)
    count, position = _count(data, position, layouts, 8 * _POSE_DOUBLES)
    if count == 0:
        _finished(data, position)
        return stamp, ()
    values, position = _doubles(data, position, layouts, count * _POSE_DOUBLES)
    _finished(data, position)
    return stamp, tuple(zip(values[0::_POSE_DOUBLES], values[1::_POSE_DOUBLES], strict=True))


def odometry(data: bytes) -> tuple[int, tuple[float, float, float, float]]:
    """nav_msgs/Odometry: (stamp ns, (position.x, position.y, orientation.z, orientation.w))."""
    layouts = _layouts(data)
    stamp, position = _header(data, layouts)
    _child_frame_id, position = _string(data, position, layouts)
    values, position = _doubles(data, position, layouts, _ODOMETRY_DOUBLES)
    _finished(data, position)
    return stamp, (values[0], values[1], values[5], values[6])


def twist_stamped(data: bytes) -> tuple[int, float, float, float]:
    """geometry_msgs/TwistStamped: (stamp ns, twist.linear.x, twist.linear.y, twist.angular.z)."""
    layouts = _layouts(data)
    stamp, position = _header(data, layouts)
    values, position = _doubles(data, position, layouts, _TWIST_DOUBLES)
    _finished(data, position)
    return stamp, values[0], values[1], values[5]


def diagnostic_status(data: bytes) -> tuple[str, dict[str, str]]:
    """diagnostic_msgs/DiagnosticStatus: (message, its key-values)."""
    layouts = _layouts(data)
    if len(data) < _START + 1:
        raise CdrError("level past the end")
    position = _START + 1  # level (one byte)
    _name, position = _string(data, position, layouts)
    message, position = _string(data, position, layouts)
    _hardware_id, position = _string(data, position, layouts)
    count, position = _count(data, position, layouts, _MIN_KEY_VALUE_BYTES)
    values: dict[str, str] = {}
    for _ in range(count):
        key, position = _string(data, position, layouts)
        value, position = _string(data, position, layouts)
        values[key] = value
    _finished(data, position)
    return message, values


DECODERS: Final[dict[str, Callable[[bytes], Any]]] = {
    POINT_STAMPED_TYPE: point_stamped,
    POSE_ARRAY_TYPE: pose_array,
    ODOMETRY_TYPE: odometry,
    TWIST_STAMPED_TYPE: twist_stamped,
    DIAGNOSTIC_STATUS_TYPE: diagnostic_status,
}


# --- The skill files' message types as plain message objects -------------------------------------
#
# A skill's extractors read attributes (``message.point.x``, ``message.header.frame_id``), so the
# decoders below build small slotted objects with the ROS field names, for the fixed set of types a
# skill file may declare (and sensor_msgs/Joy, which ``ebn skill check`` reads). They validate as
# the decoders above do (encapsulation, strings, sequence lengths, what is left over), so a damaged
# payload is a :class:`CdrError` where rosbags' deserializer refuses it.


class Fields:
    """A decoded message (or part of one): its ROS fields as attributes."""

    def __init__(self, **fields: Any) -> None:
        self.__dict__.update(fields)

    def __repr__(self) -> str:
        inside = ", ".join(f"{name}={value!r}" for name, value in self.__dict__.items())
        return f"Fields({inside})"

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Fields) and self.__dict__ == other.__dict__

    __hash__ = None  # type: ignore[assignment]


class Time:
    """builtin_interfaces/Time."""

    __slots__ = ("nanosec", "sec")

    def __init__(self, sec: int, nanosec: int) -> None:
        self.sec = sec
        self.nanosec = nanosec


class Header:
    """std_msgs/Header."""

    __slots__ = ("frame_id", "stamp")

    def __init__(self, stamp: Time, frame_id: str) -> None:
        self.stamp = stamp
        self.frame_id = frame_id


class Vector:
    """geometry_msgs/Point or Vector3 (x, y, z)."""

    __slots__ = ("x", "y", "z")

    def __init__(self, x: float, y: float, z: float) -> None:
        self.x = x
        self.y = y
        self.z = z


class Quaternion:
    """geometry_msgs/Quaternion."""

    __slots__ = ("w", "x", "y", "z")

    def __init__(self, x: float, y: float, z: float, w: float) -> None:
        self.x = x
        self.y = y
        self.z = z
        self.w = w


class Pose:
    """geometry_msgs/Pose."""

    __slots__ = ("orientation", "position")

    def __init__(self, position: Vector, orientation: Quaternion) -> None:
        self.position = position
        self.orientation = orientation


class PointStamped:
    """geometry_msgs/PointStamped (slotted: the hot path of a skill's read)."""

    __slots__ = ("header", "point")

    def __init__(self, header: Header, point: Vector) -> None:
        self.header = header
        self.point = point


class PoseArray:
    """geometry_msgs/PoseArray (slotted)."""

    __slots__ = ("header", "poses")

    def __init__(self, header: Header, poses: list[Pose]) -> None:
        self.header = header
        self.poses = poses


class _Cursor:
    """A position in one payload and the byte order's layouts."""

    __slots__ = ("data", "layouts", "position")

    def __init__(self, data: bytes) -> None:
        self.layouts = _layouts(data)
        self.data = data
        self.position = _START

    def header(self) -> Header:
        data = self.data
        position = _aligned(self.position, 4)
        if position + 12 > len(data):
            raise CdrError("header past the end")
        sec, nanosec, length = self.layouts.header.unpack_from(data, position)
        end = position + 12 + length
        frame_id = _text(data, position + 12, end)
        self.position = end
        return Header(Time(sec, nanosec), frame_id)

    def string(self) -> str:
        text, self.position = _string(self.data, self.position, self.layouts)
        return text

    def doubles(self, count: int) -> tuple[float, ...]:
        values, self.position = _doubles(self.data, self.position, self.layouts, count)
        return values

    def scalars(self, code: str, size: int, count: int = 1) -> tuple[Any, ...]:
        """``count`` values of struct ``code`` (``size`` bytes each), aligned to their size."""
        position = _aligned(self.position, size) if size > 1 else self.position
        end = position + size * count
        if end > len(self.data):
            raise CdrError(f"{count} {code!r} values at offset {position - _START} run past the end")
        self.position = end
        return _scalars(self.layouts.order, code, count).unpack_from(self.data, position)

    def sequence(self, code: str, size: int) -> tuple[Any, ...]:
        count, self.position = _count(self.data, self.position, self.layouts, size)
        return self.scalars(code, size, count) if count else ()

    def strings(self) -> tuple[str, ...]:
        count, self.position = _count(self.data, self.position, self.layouts, 5)
        return tuple(self.string() for _ in range(count))

    def finish(self) -> None:
        _finished(self.data, self.position)


_SCALARS: dict[tuple[str, str, int], struct.Struct] = {}


def _scalars(order: str, code: str, count: int) -> struct.Struct:
    layout = _SCALARS.get((order, code, count))
    if layout is None:
        layout = _SCALARS[(order, code, count)] = struct.Struct(f"{order}{count}{code}")
    return layout


def _pose(values: tuple[float, ...], at: int = 0) -> Pose:
    return Pose(
        Vector(values[at], values[at + 1], values[at + 2]),
        Quaternion(values[at + 3], values[at + 4], values[at + 5], values[at + 6]),
    )


def _header_message(data: bytes, layouts: _Layouts) -> tuple[Header, int]:
    """(std_msgs/Header, position after it) of a message that starts with one."""
    if len(data) < _START + 12:
        raise CdrError("header past the end")
    sec, nanosec, length = layouts.header.unpack_from(data, _START)
    end = _START + 12 + length
    return Header(Time(sec, nanosec), _text(data, _START + 12, end)), end


def point_stamped_message(data: bytes) -> PointStamped:
    """geometry_msgs/PointStamped as a message object (the hot path of a skill's read: direct)."""
    layouts = _layouts(data)
    header, position = _header_message(data, layouts)
    (x, y, z), position = _doubles(data, position, layouts, 3)
    _finished(data, position)
    return PointStamped(header, Vector(x, y, z))


def pose_stamped_message(data: bytes) -> Fields:
    """geometry_msgs/PoseStamped as a message object."""
    cursor = _Cursor(data)
    header = cursor.header()
    pose = _pose(cursor.doubles(_POSE_DOUBLES))
    cursor.finish()
    return Fields(header=header, pose=pose)


def pose_array_message(data: bytes) -> PoseArray:
    """geometry_msgs/PoseArray as a message object (direct, as :func:`point_stamped_message`)."""
    layouts = _layouts(data)
    header, position = _header_message(data, layouts)
    count, position = _count(data, position, layouts, 8 * _POSE_DOUBLES)
    poses: list[Pose] = []
    if count:
        values, position = _doubles(data, position, layouts, count * _POSE_DOUBLES)
        poses = [_pose(values, k) for k in range(0, len(values), _POSE_DOUBLES)]
    _finished(data, position)
    return PoseArray(header, poses)


def laser_scan_message(data: bytes) -> Fields:
    """sensor_msgs/LaserScan as a message object (ranges and intensities as tuples)."""
    cursor = _Cursor(data)
    header = cursor.header()
    angle_min, angle_max, increment, time_increment, scan_time, range_min, range_max = cursor.scalars(
        "f", 4, 7
    )
    ranges = cursor.sequence("f", 4)
    intensities = cursor.sequence("f", 4)
    cursor.finish()
    return Fields(
        header=header,
        angle_min=angle_min,
        angle_max=angle_max,
        angle_increment=increment,
        time_increment=time_increment,
        scan_time=scan_time,
        range_min=range_min,
        range_max=range_max,
        ranges=ranges,
        intensities=intensities,
    )


def range_message(data: bytes) -> Fields:
    """sensor_msgs/Range as a message object."""
    cursor = _Cursor(data)
    header = cursor.header()
    (radiation_type,) = cursor.scalars("B", 1)
    field_of_view, min_range, max_range, value, variance = cursor.scalars("f", 4, 5)
    cursor.finish()
    return Fields(
        header=header,
        radiation_type=radiation_type,
        field_of_view=field_of_view,
        min_range=min_range,
        max_range=max_range,
        range=value,
        variance=variance,
    )


def odometry_message(data: bytes) -> Fields:
    """nav_msgs/Odometry as a message object."""
    cursor = _Cursor(data)
    header = cursor.header()
    child_frame_id = cursor.string()
    values = cursor.doubles(_ODOMETRY_DOUBLES)
    cursor.finish()
    twist_at = _POSE_DOUBLES + 36
    twist = Fields(
        linear=Vector(values[twist_at], values[twist_at + 1], values[twist_at + 2]),
        angular=Vector(values[twist_at + 3], values[twist_at + 4], values[twist_at + 5]),
    )
    return Fields(
        header=header,
        child_frame_id=child_frame_id,
        pose=Fields(pose=_pose(values), covariance=values[_POSE_DOUBLES:twist_at]),
        twist=Fields(twist=twist, covariance=values[twist_at + 6 :]),
    )


def joint_state_message(data: bytes) -> Fields:
    """sensor_msgs/JointState as a message object (names and values as tuples)."""
    cursor = _Cursor(data)
    header = cursor.header()
    name = cursor.strings()
    position = cursor.sequence("d", 8)
    velocity = cursor.sequence("d", 8)
    effort = cursor.sequence("d", 8)
    cursor.finish()
    return Fields(header=header, name=name, position=position, velocity=velocity, effort=effort)


def twist_stamped_message(data: bytes) -> Fields:
    """geometry_msgs/TwistStamped as a message object (a skill bag's /cmd_vel)."""
    cursor = _Cursor(data)
    header = cursor.header()
    values = cursor.doubles(_TWIST_DOUBLES)
    cursor.finish()
    twist = Fields(linear=Vector(*values[:3]), angular=Vector(*values[3:]))
    return Fields(header=header, twist=twist)


def joy_message(data: bytes) -> Fields:
    """sensor_msgs/Joy as a message object."""
    cursor = _Cursor(data)
    header = cursor.header()
    axes = cursor.sequence("f", 4)
    buttons = cursor.sequence("i", 4)
    cursor.finish()
    return Fields(header=header, axes=axes, buttons=buttons)


def _number(code: str, size: int) -> Callable[[bytes], Fields]:
    def decode(data: bytes) -> Fields:
        cursor = _Cursor(data)
        (value,) = cursor.scalars(code, size)
        cursor.finish()
        return Fields(data=bool(value) if code == "?" else value)

    return decode


MESSAGE_DECODERS: Final[dict[str, Callable[[bytes], Any]]] = {
    POINT_STAMPED_TYPE: point_stamped_message,
    "geometry_msgs/msg/PoseStamped": pose_stamped_message,
    POSE_ARRAY_TYPE: pose_array_message,
    "sensor_msgs/msg/LaserScan": laser_scan_message,
    "sensor_msgs/msg/Range": range_message,
    ODOMETRY_TYPE: odometry_message,
    "sensor_msgs/msg/JointState": joint_state_message,
    "sensor_msgs/msg/Joy": joy_message,
    TWIST_STAMPED_TYPE: twist_stamped_message,
    "std_msgs/msg/Bool": _number("?", 1),
    **{
        f"std_msgs/msg/{kind}": _number(code, size)
        for kind, code, size in (
            ("Float32", "f", 4),
            ("Float64", "d", 8),
            ("Int8", "b", 1),
            ("Int16", "h", 2),
            ("Int32", "i", 4),
            ("Int64", "q", 8),
            ("UInt8", "B", 1),
            ("UInt16", "H", 2),
            ("UInt32", "I", 4),
            ("UInt64", "Q", 8),
        )
    },
}
"""Message type -> decoder of its CDR payload into a message object with the ROS field names."""
