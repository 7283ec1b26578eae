"""Stepping on a robot's own clock (ebn_core.teaching.robot): the tick grid, each source's latest
message, missing and NaN sources, and what each tick is for the demonstration the session runs."""

from __future__ import annotations

import math
from collections.abc import Mapping

import pytest

from ebn_core.io.wire import STEP_PERIOD_KEY, episode_first_stamp, episode_step_period, situation_from_values
from ebn_core.teaching import robot
from ebn_core.teaching.robot import Missing, RobotSteps, RobotTakes, SourceHistory

MS = 1_000_000


def _values(raw: Mapping[str, bytes]) -> list[float]:
    """A stand-in for the skill's extractors: each source's bytes are one number."""
    return [float(raw["/scan"].decode()), float(raw["/odom"].decode())]


def _steps(max_age_s: float = 0.5) -> RobotSteps:
    return RobotSteps(
        ["/scan", "/odom"],
        100 * MS,
        {"/scan": max_age_s, "/odom": max_age_s},
        _values,
        ["front.range", "speed"],
        percept_topics={"front.range": "/scan", "speed": "/odom"},
    )


def test_the_grid_starts_at_the_first_call_and_hands_out_every_tick_once_even_late() -> None:
    steps = _steps()
    assert steps.due(1000 * MS) == [1000 * MS]
    assert steps.due(1050 * MS) == []
    assert steps.due(1100 * MS) == [1100 * MS]
    # a timer 0.25 s late gets the two ticks it missed, on the grid, in order
    assert steps.due(1350 * MS) == [1200 * MS, 1300 * MS]


def test_a_clock_that_jumps_starts_the_grid_afresh_and_says_by_how_much() -> None:
    steps = _steps()
    assert steps.due(1000 * MS) == [1000 * MS] and steps.jumped_ns == 0
    assert steps.due(400 * MS) == [400 * MS] and steps.jumped_ns == -700 * MS  # set back
    assert steps.due(500 * MS) == [500 * MS] and steps.jumped_ns == 0
    later = 500 * MS + robot.CLOCK_JUMP_NS + 200 * MS  # ahead by more than a slow node
    assert steps.due(later) == [later] and steps.jumped_ns == later - 600 * MS


def test_a_tick_reads_each_source_s_latest_message_received_by_then() -> None:
    steps = _steps()
    for k in range(10):  # /scan at 20 Hz, /odom at 50 Hz
        steps.history.add("/scan", 1000 * MS + k * 50 * MS, str(k).encode())
    for k in range(25):
        steps.history.add("/odom", 1000 * MS + k * 20 * MS, str(100 + k).encode())
    # at 1.2 s: the scan of 1.2 s itself (k=4), the odometry of 1.2 s (k=10)
    assert steps.at(1200 * MS) == [4.0, 110.0]
    # a message received after the tick (while the timer was late) does not count
    assert steps.at(1199 * MS) == [3.0, 109.0]


def test_a_source_with_no_message_yet_or_too_old_is_missing_by_name() -> None:
    steps = _steps(max_age_s=0.2)
    steps.history.add("/odom", 1000 * MS, b"1")
    assert steps.at(1000 * MS) == Missing("/scan", robot.NO_MESSAGE_YET)
    steps.history.add("/scan", 1000 * MS, b"2")
    assert steps.at(1100 * MS) == [2.0, 1.0]
    stale = steps.at(1300 * MS)
    assert isinstance(stale, Missing) and stale.topic == "/scan" and "0.30 s" in stale.line()


def test_a_nan_percept_is_no_step_naming_its_topic_and_percept() -> None:
    steps = _steps()
    steps.history.add("/scan", 1000 * MS, b"1.5")
    steps.history.add("/odom", 1000 * MS, b"nan")
    missing = steps.at(1000 * MS)
    assert missing == Missing("/odom", "NaN in percept speed")


def test_the_history_keeps_what_a_bag_opened_at_a_tick_must_hold() -> None:
    history = SourceHistory(["/scan", "/odom"], keep_ns=300 * MS)
    for k in range(20):
        history.add("/scan", k * 50 * MS, b"s%d" % k)
    history.add("/odom", 10 * MS, b"o")
    # forgets what is older than the horizon, but keeps the newest such message
    assert history.latest("/scan", 0) is None
    assert history.latest("/odom", 900 * MS) == (10 * MS, b"o")
    # from each topic's latest message at the tick on, in time order
    since = history.since_latest(900 * MS)
    assert since[0] == ("/odom", 10 * MS, b"o")
    assert [time for topic, time, _ in since if topic == "/scan"] == [900 * MS, 950 * MS]


def test_a_take_begins_at_the_first_tick_that_moves_and_ends_at_the_tick_after_end() -> None:
    takes = RobotTakes()
    fine = [1.0, 2.0]
    missing = Missing("/scan", robot.NO_MESSAGE_YET)
    assert takes.tick(fine, moves=True) == robot.NOTHING  # nobody pressed start
    takes.begin(3)
    assert takes.end(3) is False  # nothing to end yet
    assert takes.tick(fine, moves=False) == robot.NOTHING  # idle before the person drives
    assert takes.tick(missing, moves=True) == robot.HELD  # no step while a source is missing
    assert takes.tick(fine, moves=True) == robot.BEGIN_STEP
    takes.stepped(500, robot.BEGIN_STEP)
    assert (takes.first, takes.steps) == (500, 1)
    assert takes.tick(fine, moves=False) == robot.STEP  # a released deadman is an idle step
    takes.stepped(600, robot.STEP)
    assert takes.end(4) is False and takes.end(3) is True
    assert takes.tick(fine, moves=True) == robot.FINAL
    assert takes.steps == 2


def test_a_source_lost_mid_demonstration_cuts_it() -> None:
    takes = RobotTakes()
    takes.begin(1)
    takes.stepped(0, takes.tick([1.0], moves=True))
    assert takes.tick(Missing("/scan", "no message for 0.60 s"), moves=True) == robot.CUT


def test_the_episode_values_are_what_a_simulator_would_have_said_plus_the_period() -> None:
    situation = robot.robot_situation("keep_clear", 2)
    start = robot.start_values(situation, 123 * MS, 100 * MS, resources=1)
    assert episode_first_stamp(start) == 123 * MS and episode_step_period(start) == 100 * MS
    assert dict(start)[STEP_PERIOD_KEY] == str(100 * MS)
    assert situation_from_values(start) == situation  # a robot's situation names the skill file's skill
    end = dict(robot.end_values(situation, 7, resources=1))
    assert (end["event"], end["steps"], end["outcome"]) == ("end", "7", "success")


def test_the_period_must_be_positive() -> None:
    with pytest.raises(ValueError, match="period"):
        RobotSteps(["/scan"], 0, {"/scan": math.inf}, _values, ["x"])


def test_each_outage_of_a_source_is_said_once_and_its_return_once() -> None:
    warnings = robot.SourceWarnings(grace_ns=500 * MS)
    never = Missing("/scan", robot.NO_MESSAGE_YET)
    assert warnings.update(never, 0) == ([], [])  # discovery: not yet
    assert warnings.update(never, 400 * MS) == ([], [])
    said, _ = warnings.update(never, 500 * MS)
    assert said == ["/scan: no message yet: no step (the robot is not driven)"]
    assert warnings.update(never, 600 * MS) == ([], [])  # once
    assert warnings.update([1.0], 700 * MS) == ([], ["/scan: back"])
    assert warnings.update([1.0], 800 * MS) == ([], [])
    stale = Missing("/scan", "no message for 0.60 s (max age 0.5 s)")
    assert len(warnings.update(stale, 900 * MS)[0]) == 1  # a new outage is said again
    assert warnings.update(Missing("/odom", "NaN in percept speed"), 1000 * MS)[0] == [
        "/odom: NaN in percept speed: no step (the robot is not driven)"
    ]
