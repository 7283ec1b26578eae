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


def twist_stamped(data: bytes) -> tuple[int, float, float]:
    """geometry_msgs/TwistStamped: (stamp ns, twist.linear.x, twist.angular.z)."""
    layouts = _layouts(data)
    stamp, position = _header(data, layouts)
    values, position = _doubles(data, position, layouts, _TWIST_DOUBLES)
    _finished(data, position)
    return stamp, values[0], values[5]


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
