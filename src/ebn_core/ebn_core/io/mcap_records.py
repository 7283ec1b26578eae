"""MCAP files read record by record, at the speed of the format (https://mcap.dev/spec).

A demonstration bag is a few kilobytes: one chunk of a few hundred small messages. The mcap and
rosbags readers open such a file through its summary, seek to each chunk and build an object per
record; for a few kilobytes that machinery is most of the time. Here the whole file is read in one
call and its data section walked once: the header, the chunks (decompressed, their CRC checked
when written), the schemas, channels, messages and metadata records they hold. The summary section
is an index of the same records and is not needed, but the footer and the closing magic must be
there, so a file cut anywhere is refused rather than read in part.

Every length is checked against the bytes that are there before it is used, so a damaged file is
a :class:`McapError` with one line, never a wrong read past a record's end.
"""

from __future__ import annotations

import struct
import zlib
from dataclasses import dataclass, field
from typing import Final

MAGIC: Final = b"\x89MCAP0\r\n"

_HEADER: Final = 0x01
_FOOTER: Final = 0x02
_SCHEMA: Final = 0x03
_CHANNEL: Final = 0x04
_MESSAGE: Final = 0x05
_CHUNK: Final = 0x06
_METADATA: Final = 0x0C
_DATA_END: Final = 0x0F

_RECORD = struct.Struct("<BQ")  # opcode, content length
_MESSAGE_HEAD = struct.Struct("<HIQQ")  # channel id, sequence, log time, publish time
_CHUNK_HEAD = struct.Struct("<QQQI")  # start time, end time, uncompressed size, uncompressed CRC
_FOOTER_BODY = struct.Struct("<QQI")  # summary start, summary offset start, summary CRC
_U16 = struct.Struct("<H")
_U32 = struct.Struct("<I")
_U64 = struct.Struct("<Q")
_FOOTER_SIZE: Final = _RECORD.size + _FOOTER_BODY.size


class McapError(Exception):
    """A file that is not a complete, well-formed MCAP file; the message is one line."""


@dataclass(frozen=True)
class Channel:
    """A channel: its topic, the name of its schema (the ROS message type) and message encoding."""

    topic: str
    schema: str
    message_encoding: str


@dataclass
class McapContents:
    """What the data section of one MCAP file holds.

    Attributes:
        channels: Channel id -> :class:`Channel`.
        messages: (channel id, log time ns, payload) in file order.
        metadata: Metadata records, name -> key-values.
        library: The writer's library string from the header.
    """

    channels: dict[int, Channel] = field(default_factory=dict)
    messages: list[tuple[int, int, bytes]] = field(default_factory=list)
    metadata: dict[str, dict[str, str]] = field(default_factory=dict)
    library: str = ""


def read_mcap(data: bytes) -> McapContents:
    """Parse a whole MCAP file held in memory.

    Raises:
        McapError: Not an MCAP file, cut short, a record overrunning its bounds, an unknown
            compression, a chunk of the wrong size or CRC, a message on an undeclared channel.
    """
    if len(data) < 2 * len(MAGIC) + _FOOTER_SIZE or data[: len(MAGIC)] != MAGIC:
        raise McapError("not an MCAP file (no MCAP magic at its start; empty or cut short?)")
    if data[-len(MAGIC) :] != MAGIC:
        raise McapError("truncated MCAP file (no closing magic)")
    footer_at = len(data) - len(MAGIC) - _FOOTER_SIZE
    opcode, length = _RECORD.unpack_from(data, footer_at)
    if opcode != _FOOTER or length != _FOOTER_BODY.size:
        raise McapError("truncated MCAP file (no footer before the closing magic)")
    contents = McapContents()
    schemas: dict[int, str] = {}
    end = _walk(data, len(MAGIC), footer_at, contents, schemas, top_level=True)
    if end is None:
        raise McapError("truncated MCAP file (no data end record)")
    return contents


def _walk(
    data: bytes,
    position: int,
    limit: int,
    contents: McapContents,
    schemas: dict[int, str],
    *,
    top_level: bool,
) -> int | None:
    """Walk the records in ``data[position:limit]``; returns where DataEnd is (None: not seen)."""
    record_unpack = _RECORD.unpack_from
    message_unpack = _MESSAGE_HEAD.unpack_from
    channels = contents.channels
    messages = contents.messages
    first = top_level
    while position < limit:
        if position + _RECORD.size > limit:
            raise McapError(f"record at byte {position} cut short")
        opcode, length = record_unpack(data, position)
        body = position + _RECORD.size
        position = body + length
        if position > limit:
            raise McapError(f"record at byte {body - _RECORD.size} (opcode {opcode:#x}) overruns its bounds")
        if first:
            if opcode != _HEADER:
                raise McapError("the first record is not a header")
            (_profile, contents.library), _ = _strings(data, body, position, 2)
            first = False
        elif opcode == _MESSAGE:
            if length < _MESSAGE_HEAD.size:
                raise McapError(f"message record at byte {body - _RECORD.size} too short")
            channel_id, _sequence, log_time, _publish_time = message_unpack(data, body)
            if channel_id not in channels:
                raise McapError(f"message on channel {channel_id}, which no channel record declares")
            messages.append((channel_id, log_time, data[body + _MESSAGE_HEAD.size : position]))
        elif opcode == _CHUNK:
            if not top_level:
                raise McapError("a chunk inside a chunk")
            _chunk(data, body, position, contents, schemas)
        elif opcode == _SCHEMA:
            (schema_id,) = _U16.unpack_from(data, body) if length >= 2 else (None,)
            if schema_id is None:
                raise McapError("schema record too short")
            (name, _encoding), _ = _strings(data, body + 2, position, 2)
            schemas[schema_id] = name
        elif opcode == _CHANNEL:
            if length < 4:
                raise McapError("channel record too short")
            channel_id, schema_id = struct.unpack_from("<HH", data, body)
            (topic, encoding), _ = _strings(data, body + 4, position, 2)
            if schema_id != 0 and schema_id not in schemas:
                raise McapError(f"channel {topic} names schema {schema_id}, which no schema record declares")
            channels[channel_id] = Channel(topic, schemas.get(schema_id, ""), encoding)
        elif opcode == _METADATA:
            (name,), after = _strings(data, body, position, 1)
            contents.metadata[name] = _string_map(data, after, position)
        elif opcode == _DATA_END:
            if top_level:
                (crc,) = _U32.unpack_from(data, body) if length >= 4 else (0,)
                if crc and zlib.crc32(data[: body - _RECORD.size]) != crc:
                    raise McapError("data section CRC mismatch")
                return position
            raise McapError("a data end record inside a chunk")
        elif opcode in (_HEADER, _FOOTER):
            raise McapError(
                f"a second {'header' if opcode == _HEADER else 'footer'} record at byte {body - 9}"
            )
        # message indexes, attachments and records of later versions: skipped, as the spec asks
    return None


def _chunk(data: bytes, body: int, end: int, contents: McapContents, schemas: dict[int, str]) -> None:
    if end - body < _CHUNK_HEAD.size + 4:
        raise McapError("chunk record too short")
    _start, _stop, size, crc = _CHUNK_HEAD.unpack_from(data, body)
    (compression,), at = _strings(data, body + _CHUNK_HEAD.size, end, 1)
    if at + 8 > end:
        raise McapError("chunk record too short")
    (compressed_size,) = _U64.unpack_from(data, at)
    at += 8
    if at + compressed_size != end:
        raise McapError("chunk's records do not fill the chunk record")
    records = _decompress(compression, data[at:end], size)
    if len(records) != size:
        raise McapError(f"chunk decompresses to {len(records)} bytes, its record says {size}")
    if crc and zlib.crc32(records) != crc:
        raise McapError("chunk CRC mismatch")
    _walk(records, 0, len(records), contents, schemas, top_level=False)


def _decompress(compression: str, payload: bytes, size: int) -> bytes:
    try:
        if compression == "zstd":
            import zstandard

            return zstandard.ZstdDecompressor().decompress(payload, max_output_size=size)
        if compression == "lz4":
            import lz4.frame  # type: ignore[import-untyped]

            return bytes(lz4.frame.decompress(payload))
    except Exception as error:  # zstandard.ZstdError, RuntimeError of lz4: the bytes are damaged
        raise McapError(f"chunk does not decompress ({compression}: {error})") from None
    if compression == "":
        return payload
    raise McapError(f"unsupported chunk compression {compression!r}")


def _strings(data: bytes, position: int, limit: int, count: int) -> tuple[list[str], int]:
    """``count`` length-prefixed UTF-8 strings from ``position``; also where they end."""
    values = []
    for _ in range(count):
        if position + 4 > limit:
            raise McapError(f"string at byte {position} cut short")
        (length,) = _U32.unpack_from(data, position)
        position += 4
        if position + length > limit:
            raise McapError(f"string at byte {position - 4} overruns its record")
        try:
            values.append(data[position : position + length].decode())
        except UnicodeDecodeError:
            raise McapError(f"string at byte {position - 4} is not UTF-8") from None
        position += length
    return values, position


def _string_map(data: bytes, position: int, limit: int) -> dict[str, str]:
    if position + 4 > limit:
        raise McapError(f"map at byte {position} cut short")
    (size,) = _U32.unpack_from(data, position)
    position += 4
    end = position + size
    if end > limit:
        raise McapError(f"map at byte {position - 4} overruns its record")
    values: dict[str, str] = {}
    while position < end:
        (key, value), position = _strings(data, position, end, 2)
        values[key] = value
    return values
