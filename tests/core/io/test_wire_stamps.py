"""Sim-time layout of a ROS run and raw CDR stamps (ebn_core.io.wire), shared by every node."""

from __future__ import annotations

import struct

import pytest

from ebn_core.io.wire import (
    EPISODE_SPAN_NS,
    cdr_header_stamp,
    episode_of_stamp,
    episode_start_ns,
    step_stamp_ns,
)


def test_every_step_of_an_episode_maps_back_to_its_episode() -> None:
    for episode in (0, 1, 7, 250):
        start = episode_start_ns(episode)
        assert episode_of_stamp(start) == episode
        assert episode_of_stamp(step_stamp_ns(300, start)) == episode  # the longest episode
        assert episode_of_stamp(start + EPISODE_SPAN_NS) == episode + 1


@pytest.mark.parametrize(("encapsulation", "layout"), [(b"\x00\x01", "<iI"), (b"\x00\x00", ">iI")])
def test_cdr_header_stamp_reads_little_and_big_endian(encapsulation: bytes, layout: str) -> None:
    raw = encapsulation + b"\x00\x00" + struct.pack(layout, 12, 345_000_000) + b"\x00" * 8
    assert cdr_header_stamp(raw) == 12_345_000_000


def test_cdr_header_stamp_refuses_a_message_without_header() -> None:
    with pytest.raises(ValueError, match="no header"):
        cdr_header_stamp(b"\x00\x01\x00\x00\x01")


def test_an_episode_start_names_the_wall_clock_rate_only_when_it_has_one() -> None:
    from ebn_core.io.wire import REALTIME_RATE_KEY, STEP_PERIOD_KEY, episode_rate, episode_start_values
    from ebn_core.worlds.scenarios import situation

    start = situation("exp1", "train", 0)
    assert episode_rate(episode_start_values(start)) is None  # lockstep: steps, not seconds
    assert episode_rate(episode_start_values(start, rate_hz=5.0)) == 5.0
    assert episode_rate({STEP_PERIOD_KEY: "250000000"}) == 4.0  # a robot's ticks
    assert episode_rate({REALTIME_RATE_KEY: "fast"}) is None
    assert episode_rate({REALTIME_RATE_KEY: "-2"}) is None
