"""The skill files' message types read straight from CDR bytes, as rosbags' deserializer reads them.

``ebn learn --skill`` and ``ebn skill check`` decode a skill's source topics with
:data:`ebn_core.io.cdr.MESSAGE_DECODERS` (the project's one bag reader, no rosbags). Each decoder is
checked against rosbags on random messages of its type in both byte orders, field by field, and on
damaged payloads: refused exactly when rosbags refuses, the same values where rosbags reads values.
"""

from __future__ import annotations

import math
import random
from typing import Any

import numpy as np
import pytest

from ebn_core.io import cdr
from ebn_core.io.bags import typestore
from ebn_core.skills.extractors import EXTRACTORS

SEED = 20261219
BASE, NAME, ARRAY, SEQUENCE = 1, 2, 3, 4
_INTEGERS = {
    "int8": (-(2**7), 2**7 - 1),
    "uint8": (0, 2**8 - 1),
    "int16": (-(2**15), 2**15 - 1),
    "uint16": (0, 2**16 - 1),
    "int32": (-(2**31), 2**31 - 1),
    "uint32": (0, 2**32 - 1),
    "int64": (-(2**63), 2**63 - 1),
    "uint64": (0, 2**64 - 1),
}
_NUMPY = {"float32": np.float32, "float64": np.float64, "int32": np.int32, "uint8": np.uint8}


def _fields(msgtype: str) -> list[tuple[str, Any]]:
    return list(typestore().fielddefs[msgtype][1])


def _scalar(kind: str, rng: random.Random) -> Any:
    if kind == "bool":
        return rng.random() < 0.5
    if kind == "string":
        return "".join(rng.choice("ab_/é") for _ in range(rng.randrange(0, 7)))
    if kind in _INTEGERS:
        low, high = _INTEGERS[kind]
        return rng.choice((low, high, 0, rng.randint(low, high)))
    value = rng.choice((0.0, -1.5, math.inf, -math.inf, math.nan, rng.uniform(-1e3, 1e3)))
    return float(np.float32(value)) if kind == "float32" else value


def _random(msgtype: str, rng: random.Random) -> Any:
    """A rosbags message of the type with random values, lengths and strings."""
    values = {}
    for name, (node, detail) in _fields(msgtype):
        if node == BASE:
            values[name] = _scalar(detail[0], rng)
        elif node == NAME:
            values[name] = _random(detail, rng)
        else:
            (element_node, element), size = detail
            count = size if node == ARRAY else rng.randrange(0, 5)
            if element_node == NAME:
                values[name] = [_random(element, rng) for _ in range(count)]
            elif element[0] == "string":
                values[name] = [_scalar("string", rng) for _ in range(count)]
            else:
                items = [_scalar(element[0], rng) for _ in range(count)]
                values[name] = np.array(items, dtype=_NUMPY.get(element[0], np.float64))
    return typestore().types[msgtype](**values)


def _same(a: Any, b: Any) -> bool:
    if isinstance(a, float) or isinstance(b, float):
        return (math.isnan(a) and math.isnan(b)) or a == b
    return bool(a == b)


def _compare(msgtype: str, expected: Any, ours: Any, where: str) -> None:
    """Every field of rosbags' message ``expected`` has the same value in ``ours``."""
    for name, (node, detail) in _fields(msgtype):
        want, got = getattr(expected, name), getattr(ours, name)
        here = f"{where}.{name}"
        if node == BASE:
            assert _same(want, got), here
            assert type(got) in (int, float, bool, str), here
        elif node == NAME:
            _compare(detail, want, got, here)
        else:
            (element_node, element), _ = detail
            assert len(want) == len(got), here
            for index, (w, g) in enumerate(zip(want, got, strict=True)):
                if element_node == NAME:
                    _compare(element, w, g, f"{here}[{index}]")
                else:
                    assert _same(w.item() if hasattr(w, "item") else w, g), f"{here}[{index}]"


# what a skill may declare, the Joy ebn skill check reads and the /cmd_vel of a skill's bag
SKILL_TYPES = sorted({*EXTRACTORS, "sensor_msgs/msg/Joy", "geometry_msgs/msg/TwistStamped"})


def test_every_type_a_skill_may_declare_has_a_decoder() -> None:
    assert set(SKILL_TYPES) <= set(cdr.MESSAGE_DECODERS)


@pytest.mark.parametrize("msgtype", SKILL_TYPES)
@pytest.mark.parametrize("little_endian", [True, False])
def test_each_message_decoder_reads_what_rosbags_reads(msgtype: str, little_endian: bool) -> None:
    rng = random.Random(f"{SEED}{msgtype}{little_endian}")
    store = typestore()
    for _ in range(25):
        message = _random(msgtype, rng)
        data = bytes(store.serialize_cdr(message, msgtype, little_endian=little_endian))
        _compare(msgtype, store.deserialize_cdr(data, msgtype), cdr.MESSAGE_DECODERS[msgtype](data), "msg")


@pytest.mark.parametrize("msgtype", SKILL_TYPES)
def test_a_damaged_message_is_refused_exactly_when_rosbags_refuses_it(msgtype: str) -> None:
    rng = random.Random(f"{SEED}damaged{msgtype}")
    store = typestore()
    refused = read = 0
    for _ in range(10):
        data = bytes(store.serialize_cdr(_random(msgtype, rng), msgtype, little_endian=True))
        damaged = [data[: rng.randrange(len(data))], data + bytes(rng.randrange(1, 12))]
        for _ in range(8):
            flipped = bytearray(data)
            flipped[rng.randrange(len(flipped))] ^= 1 << rng.randrange(8)
            damaged.append(bytes(flipped))
        damaged.append(rng.randbytes(len(data)))
        for payload in damaged:
            try:
                expected = store.deserialize_cdr(payload, msgtype)
            except Exception:
                expected = None
            try:
                ours = cdr.MESSAGE_DECODERS[msgtype](payload)
            except cdr.CdrError as error:
                assert "\n" not in str(error)
                assert expected is None, (msgtype, payload.hex())
                refused += 1
                continue
            assert expected is not None, (msgtype, payload.hex())
            _compare(msgtype, expected, ours, "msg")
            read += 1
    assert refused >= 20 and read >= 10  # both kinds of damage were met
