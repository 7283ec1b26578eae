"""A skill file's temporal filters (skills.filters): values on hand-computed sequences, the robot's
own motion, reset between episodes, the same values offline (along a record) and live (step by
step: the executor's reader, the experiments' columns), bad entries, NaN percepts."""

from __future__ import annotations

import math
import random
from dataclasses import replace
from types import SimpleNamespace as NS  # noqa: N814 (short: the tests build many)
from typing import Any

import numpy as np
import pytest
import yaml

from ebn_core.experiments.striker import ByName, Columns
from ebn_core.skills.filters import PerceptFilters, filter_rows
from ebn_core.skills.model import SkillError
from ebn_core.skills.skill_file import load_skill, resolve_skill_path, skill_from_dict
from ebn_core.skills.steps import PerceptReader, filter_demonstration
from ebn_core.worlds.actions import Command
from ebn_core.worlds.demonstration import Demonstration
from ebn_core.worlds.striker.scenarios import TRAIN, striker_situation

RAW = ("ball.distance", "ball.bearing", "goal.distance", "goal.bearing")


def _skill(filters: dict[str, Any] | None) -> Any:
    document = yaml.safe_load(resolve_skill_path("striker").read_text())
    document.pop("filters", None)
    if filters is not None:
        document["filters"] = filters
    return skill_from_dict(document, "striker.yaml")


def _ball(gain: float, motion: str = "none") -> Any:
    entry: dict[str, Any] = {"of": ["ball.distance", "ball.bearing"], "gain": gain, "motion": motion}
    if motion == "command":
        entry["period_s"] = 0.1
    return _skill({"ball": entry})


def _row(skill: Any, ball: tuple[float, float], goal: tuple[float, float] = (3000.0, 0.0)) -> list[float]:
    return [ball[0], ball[1], goal[0], goal[1]] + [math.nan] * len(skill.derived)


def test_a_standing_robot_averages_the_point_exponentially() -> None:
    skill = _ball(0.5)
    state = PerceptFilters(skill)
    seen = []
    for distance, bearing in [(1000.0, 0.0), (2000.0, 0.0), (2000.0, 0.0), (1000.0, 90.0)]:
        values = _row(skill, (distance, bearing))
        state.apply(values)
        seen.append((values[0], values[1]))
    assert seen[:3] == [(1000.0, 0.0), (1500.0, 0.0), (1750.0, 0.0)]
    # (1750, 0) halfway to (0, 1000): (875, 500)
    assert seen[3][0] == pytest.approx(math.hypot(875.0, 500.0), abs=1e-9)
    assert seen[3][1] == pytest.approx(math.degrees(math.atan2(500.0, 875.0)), abs=1e-12)
    assert state.filters[0].name == "ball"


def test_the_robots_commanded_motion_moves_the_point_before_the_measurement() -> None:
    skill = _ball(0.5, motion="command")
    state = PerceptFilters(skill)
    values = _row(skill, (1000.0, 0.0))
    state.apply(values)
    state.commanded(["walk"])  # 0.3 m/s for 0.1 s: 30 mm closer; measured there: unchanged
    values = _row(skill, (970.0, 0.0))
    state.apply(values)
    assert values[0] == pytest.approx(970.0, abs=1e-9) and values[1] == pytest.approx(0.0, abs=1e-12)
    state.commanded(["turn_left"])  # 60 deg/s for 0.1 s: the ball now 6 deg to the right
    values = _row(skill, (970.0, 0.0))  # measured straight ahead: halfway between -6 and 0 degrees
    state.apply(values)
    predicted = (970.0 * math.cos(math.radians(6.0)), -970.0 * math.sin(math.radians(6.0)))
    x, y = (predicted[0] + 970.0) / 2.0, predicted[1] / 2.0
    assert values[0] == pytest.approx(math.hypot(x, y), abs=1e-9)
    assert values[1] == pytest.approx(math.degrees(math.atan2(y, x)), abs=1e-12)
    # walking and turning together: along the arc (3 cm at 6 deg of turn); a point measured where
    # the prediction puts it stays there
    state = PerceptFilters(_ball(0.25, motion="command"))
    values = _row(skill, (1000.0, 30.0))
    state.apply(values)
    state.commanded(["walk", "turn_left"])
    turn = math.radians(6.0)
    dx, dy = 30.0 * math.sin(turn) / turn, 30.0 * (1.0 - math.cos(turn)) / turn
    px, py = 1000.0 * math.cos(math.radians(30.0)) - dx, 1000.0 * math.sin(math.radians(30.0)) - dy
    x, y = math.cos(turn) * px + math.sin(turn) * py, math.cos(turn) * py - math.sin(turn) * px
    values = _row(skill, (math.hypot(x, y), math.degrees(math.atan2(y, x))))
    state.apply(values)
    assert values[0] == pytest.approx(math.hypot(x, y), abs=1e-9)
    assert values[1] == pytest.approx(math.degrees(math.atan2(y, x)), abs=1e-9)
    # a step without commanded() stands still
    values = _row(skill, (math.hypot(x, y), math.degrees(math.atan2(y, x))))
    state.apply(values)
    assert values[0] == pytest.approx(math.hypot(x, y), abs=1e-9)


def test_without_motion_compensation_a_turn_drags_the_point_behind() -> None:
    state = PerceptFilters(_ball(0.5, motion="none"))
    skill = _ball(0.5)
    values = _row(skill, (1000.0, 0.0))
    state.apply(values)
    state.commanded(["turn_left"])
    values = _row(skill, (1000.0, -6.0))
    state.apply(values)
    assert -6.0 < values[1] < -2.9  # halfway in (x, y), not at the measured -6 degrees


def test_gain_one_is_no_filter_and_reset_forgets_the_point() -> None:
    skill = _ball(1.0, motion="command")
    state = PerceptFilters(skill)
    rng = random.Random(3)
    for _ in range(20):
        measured = (rng.uniform(100.0, 5000.0), rng.uniform(-179.0, 179.0))
        values = _row(skill, measured)
        state.apply(values)
        assert values[0] == pytest.approx(measured[0], rel=1e-12)
        assert values[1] == pytest.approx(measured[1], abs=1e-9)
        state.commanded(rng.choice([["walk"], ["turn_left"], ["turn_right"], []]))
    state = PerceptFilters(_ball(0.2, motion="command"))
    first = _row(skill, (1000.0, 10.0))
    state.apply(first)
    state.commanded(["walk"])
    state.apply(_row(skill, (3000.0, -40.0)))
    state.reset()
    again = _row(skill, (2000.0, 50.0))
    state.apply(again)
    assert again[:2] == [2000.0, 50.0]  # an episode's first step is its measurement
    assert state.state() != PerceptFilters(_ball(0.2, motion="command")).state()
    state.reset()
    assert state.state() == PerceptFilters(_ball(0.2, motion="command")).state()


def _message(point: tuple[float, float], stamp: int, frame: str = "base_link") -> Any:
    return NS(
        header=NS(frame_id=frame, stamp=NS(sec=stamp, nanosec=0)), point=NS(x=point[0], y=point[1], z=0.0)
    )


def _episode(rng: random.Random, steps: int) -> tuple[list[dict[str, Any]], list[Command]]:
    """Noisy ball and goal points in base_link and random commands (1 or 2 actions)."""
    messages, commands = [], []
    for t in range(steps):
        ball = (rng.uniform(-0.5, 3.0), rng.uniform(-2.0, 2.0))
        goal = (rng.uniform(1.0, 8.0), rng.uniform(-3.0, 3.0))
        messages.append({"/ball": _message(ball, t), "/goal": _message(goal, t)})
        commands.append(
            rng.choice([Command(walk=True), Command(turn=1), Command(turn=-1), Command(True, 1), Command()])
        )
    return messages, commands[:-1]


def _demonstration(
    skill: Any, rows: list[list[float]], commands: list[Command], names: tuple[str, ...] | None = None
) -> Demonstration:
    return Demonstration(
        situation=striker_situation(TRAIN, 0),
        skill="striker",
        seed=0,
        percepts=np.array(rows, dtype=np.float64),
        commands=tuple(commands),
        poses=np.zeros((len(rows), 3)),
        outcome="timeout",
        percept_names=skill.percept_names if names is None else names,
    )


SHIPPED_LIKE = {
    "ball": {"of": ["ball.distance", "ball.bearing"], "gain": 0.4, "motion": "command", "period_s": 0.1},
    "goal": {"of": ["goal.distance", "goal.bearing"], "gain": 0.3, "motion": "command", "period_s": 0.1},
}


def test_offline_along_a_record_equals_live_step_by_step() -> None:
    skill = _skill(SHIPPED_LIKE)
    rng = random.Random(11)
    for episode in range(3):
        messages, commands = _episode(rng, 40)
        # live, as the executor runs it: reset at the episode's start, each step's row, then the
        # actions sent
        live = PerceptReader(skill, live=True)
        if episode:
            live.commanded(["walk"])  # left over from an earlier episode: reset forgets it
        live.reset()
        live_rows = []
        for t, step in enumerate(messages):
            live_rows.append(live.row(step))
            if t < len(commands):
                live.commanded(commands[t].actions)
        # offline, as a bag is read: the unfiltered rows and the commands of one record
        plain = PerceptReader(skill)
        recorded = _demonstration(skill, [plain.row(step) for step in messages], commands)
        offline = filter_demonstration(skill, recorded)
        assert offline.percepts.tolist() == live_rows  # the same floats, derived percepts included
        assert offline.percepts.tolist() != recorded.percepts.tolist()
        # the experiments' columns: the world's four values per step, learned and run
        columns = Columns(RAW, skill)
        world = _demonstration(skill, [row[:4] for row in recorded.percepts.tolist()], commands, RAW)
        assert columns.demonstration(world).percepts.tolist() == live_rows
        answers = iter([*commands, Command()])
        running = ByName(lambda row, answers=answers: next(answers), columns)
        running.reset()
        assert [running(np.array(row[:4])).actions for row in recorded.percepts.tolist()][:-1] == [
            c.actions for c in commands
        ]
        columns.reset()
        again = [columns.row(np.array(row[:4])) for row in recorded.percepts.tolist()[:1]]
        assert again[0].tolist() == live_rows[0]
        assert (
            filter_rows(skill, recorded.percepts.tolist(), commands, skill.percept_names)[5][:4]
            == live_rows[5][:4]
        )


def test_a_skill_without_filters_reads_as_before() -> None:
    skill = _skill(None)
    messages, commands = _episode(random.Random(2), 5)
    rows = [PerceptReader(skill).row(step) for step in messages]
    live = PerceptReader(skill, live=True)
    assert [live.row(step) for step in messages] == rows
    recorded = _demonstration(skill, rows, commands)
    assert filter_demonstration(skill, recorded) is recorded


def test_a_lost_percept_is_nan_and_the_filter_starts_again_when_it_comes_back() -> None:
    skill = _skill(SHIPPED_LIKE)
    live = PerceptReader(skill, live=True)
    live.row({"/ball": _message((1.0, 0.0), 0), "/goal": _message((4.0, 0.0), 0)})
    live.commanded(["walk"])
    row = live.row({"/goal": _message((3.97, 0.0), 1)})  # no ball this step (no absent value)
    assert math.isnan(row[0]) and math.isnan(row[1])
    lacking = live.missing_in(row)
    assert lacking[:2] == ["ball.distance", "ball.bearing"] and "p.distance" in lacking
    # the executor holds a zero command on missing percepts: the robot stands, and the filter
    # takes the ball's next measurement as it is
    row = live.row({"/ball": _message((0.0, 2.0), 2), "/goal": _message((3.97, 0.0), 2)})
    assert row[0] == pytest.approx(2000.0) and row[1] == pytest.approx(90.0)
    assert not live.missing_in(row)
    state = PerceptFilters(skill)
    values = _row(skill, (math.nan, 0.0))
    state.apply(values)
    assert math.isnan(values[0]) and math.isnan(values[1]) and values[2] == 3000.0


@pytest.mark.parametrize(
    ("entry", "where", "reason"),
    [
        ({"ball": {"of": ["ball.distance", "ball.bearing"]}}, "filters.ball.gain", "needs the gain"),
        (
            {"ball": {"of": ["ball.distance", "ball.bearing"], "gain": 1.5, "motion": "none"}},
            "filters.ball.gain",
            "at most 1",
        ),
        (
            {"ball": {"of": ["ball.distance", "ball.bearing"], "gain": 0, "motion": "none"}},
            "filters.ball.gain",
            "> 0",
        ),
        (
            {"ball": {"of": ["ball.distance", "ball.bearing"], "gain": "x"}},
            "filters.ball.gain",
            "finite number",
        ),
        ({"ball": {"of": ["ball.distance"], "gain": 0.5}}, "filters.ball.of", "[distance, bearing]"),
        (
            {"ball": {"of": ["ball.distance", "nothing"], "gain": 0.5}},
            "filters.ball.of",
            "'nothing' is not a read percept",
        ),
        ({"ball": {"of": ["p.distance", "p.bearing"], "gain": 0.5}}, "filters.ball.of", "derived ones"),
        (
            {"ball": {"of": ["ball.bearing", "ball.distance"], "gain": 0.5}},
            "filters.ball.of",
            "must be a distance",
        ),
        (
            {"ball": {"of": ["ball.distance", "goal.bearing"], "gain": 0.5, "motion": "none"}},
            "filters.ball.of",
            "different topics",
        ),
        (
            {"ball": {"of": ["ball.distance", "ball.bearing"], "gain": 0.5, "motion": "odometry"}},
            "filters.ball.motion",
            "not one of",
        ),
        (
            {"ball": {"of": ["ball.distance", "ball.bearing"], "gain": 0.5, "motion": "command"}},
            "filters.ball.period_s",
            "needs period_s",
        ),
        (
            {"ball": {"of": ["ball.distance", "ball.bearing"], "gain": 0.5, "motion": "none", "window": 3}},
            "filters.ball.window",
            "unknown entry",
        ),
        (
            {
                "ball": {"of": ["ball.distance", "ball.bearing"], "gain": 0.5, "motion": "none"},
                "again": {"of": ["ball.distance", "ball.bearing"], "gain": 0.5, "motion": "none"},
            },
            "filters.again.of",
            "already filtered by filters.ball",
        ),
        ([1, 2], "filters", "must be a mapping"),
    ],
)
def test_a_bad_filter_entry_is_one_line_naming_the_field(entry: Any, where: str, reason: str) -> None:
    with pytest.raises(SkillError) as error:
        _skill(entry)
    message = str(error.value)
    assert message.startswith(f"striker.yaml: {where}: ") and reason in message and "\n" not in message


def test_a_filter_needs_its_pair_in_the_row_and_known_actions() -> None:
    skill = _skill(SHIPPED_LIKE)
    with pytest.raises(SkillError, match=r"filters\.ball\.of: no percept 'ball\.distance' in the row"):
        PerceptFilters(skill, ["goal.distance", "goal.bearing"])
    with pytest.raises(ValueError, match="no action 'jump'"):
        PerceptFilters(skill).commanded(["jump"])
    with pytest.raises(SkillError, match="the demonstration's percepts are"):
        recorded = _demonstration(skill, [[1.0] * len(skill.percept_names)], [])
        filter_demonstration(skill, replace(recorded, percept_names=RAW + skill.percept_names[4:][::-1]))


def test_a_tracked_velocity_follows_a_rolling_ball_without_the_averages_lag() -> None:
    lagging, tracking = (
        _ball(0.4),
        _skill(
            {
                "ball": {
                    "of": ["ball.distance", "ball.bearing"],
                    "gain": 0.4,
                    "velocity_gain": 0.1,
                    "motion": "none",
                }
            }
        ),
    )
    assert tracking.filters[0].velocity_gain == 0.1
    seen = {}
    for skill in (lagging, tracking):
        state = PerceptFilters(skill)
        for t in range(80):  # rolling 20 mm a step toward the robot, straight ahead
            values = _row(skill, (3000.0 - 20.0 * t, 0.0))
            state.apply(values)
        seen[skill.filters[0].velocity_gain] = values[0] - (3000.0 - 20.0 * 79)
    # the average lags (1 - g) / g steps behind: 30 mm; the alpha-beta filter catches up
    assert seen[0.0] == pytest.approx(30.0, abs=0.01)
    assert abs(seen[0.1]) < 0.01
    with pytest.raises(SkillError, match=r"filters\.ball\.velocity_gain: must be in \[0, 1\)"):
        _skill(
            {
                "ball": {
                    "of": ["ball.distance", "ball.bearing"],
                    "gain": 0.4,
                    "velocity_gain": 1,
                    "motion": "none",
                }
            }
        )


def test_the_filtered_striker_skill_is_the_striker_skill_with_filters() -> None:
    # experiment 7's skill file extends striker.yaml by its name and its filters: nothing else
    written = yaml.safe_load(resolve_skill_path("striker_filtered").read_text())
    assert set(written) == {"format", "version", "extends", "name", "filters"}
    assert written["extends"] == "striker.yaml"
    plain, filtered = load_skill("striker"), load_skill("striker_filtered")
    assert set(filtered.document["filters"]) == {"ball", "goal"} and "filters" not in plain.document
    document = dict(filtered.document)
    del document["filters"]
    assert document == {**plain.document, "name": "striker_filtered"}
    assert (filtered.percepts, filtered.derived, filtered.actions) == (
        plain.percepts,
        plain.derived,
        plain.actions,
    )
    assert (filtered.step, filtered.resources, filtered.gamepad, filtered.goals) == (
        plain.step,
        plain.resources,
        plain.gamepad,
        plain.goals,
    )
