"""A robot's recording (no simulator): what the teach node read at each tick is what the learner reads.

The recorder of ``episodes:=session`` (:class:`ebn_teach_node.recorder.RobotRecorder`) is fed as
the node feeds it: a LaserScan at 20 Hz and odometry at 50 Hz with their receive times, ticks at
10 Hz from :class:`ebn_core.teaching.robot.RobotSteps`, a command per step. ``ebn learn
--skill``'s reader must give every step the percepts the node computed at its tick and the
command it answered with, from the keep_clear skill file as the tutorial wrote it (exact
matching: a robot's bag names its own ticks).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from ebn_core.io.bag_folders import load_demonstrations
from ebn_core.io.bags import header_message, typestore
from ebn_core.skills.bag_source import check_bag, demonstration_reader
from ebn_core.skills.skill_file import load_skill
from ebn_core.skills.steps import RawPercepts
from ebn_core.teaching import robot
from ebn_core.teaching.robot import RobotSteps, RobotTakes
from ebn_core.worlds.actions import Command
from ebn_testing import REPO

KEEP_CLEAR = REPO / "tests" / "data" / "skills" / "keep_clear.yaml"
MS = 1_000_000
T0 = 1_700_000_000 * 1_000_000_000  # a robot's clock: the time of day


def _scan(stamp: int, distance: float, bearing_deg: float) -> bytes:
    ranges = np.full(360, math.inf, dtype=np.float32)
    ranges[round(bearing_deg) % 360] = distance
    message = typestore().types["sensor_msgs/msg/LaserScan"](
        header=header_message(stamp, "base_link"),
        angle_min=0.0,
        angle_max=math.radians(359.0),
        angle_increment=math.radians(1.0),
        time_increment=0.0,
        scan_time=0.05,
        range_min=0.05,
        range_max=5.0,
        ranges=ranges,
        intensities=np.array([], dtype=np.float32),
    )
    return bytes(typestore().serialize_cdr(message, "sensor_msgs/msg/LaserScan"))


def _odom(stamp: int, x: float) -> bytes:
    from ebn_core.io.bags import odometry_message

    return bytes(
        typestore().serialize_cdr(odometry_message(stamp, (x, 0.0, 0.0, 1.0)), "nav_msgs/msg/Odometry")
    )


def _twist(stamp: int, linear_x: float, linear_y: float) -> bytes:
    t = typestore().types
    twist = t["geometry_msgs/msg/Twist"](
        linear=t["geometry_msgs/msg/Vector3"](x=linear_x, y=linear_y, z=0.0),
        angular=t["geometry_msgs/msg/Vector3"](x=0.0, y=0.0, z=0.0),
    )
    message = t["geometry_msgs/msg/TwistStamped"](header=header_message(stamp, "base_link"), twist=twist)
    return bytes(typestore().serialize_cdr(message, "geometry_msgs/msg/TwistStamped"))


def _session(
    tmp_path: Path, commands: list[tuple[float, float]], *, cut: bool = False
) -> tuple[Any, list[Any]]:
    """One demonstration as the node runs it; (the recorder, the rows the node read at its steps)."""
    from ebn_teach_node.recorder import PERSON, RobotRecorder

    skill = load_skill(str(KEEP_CLEAR))
    types = {"/sim/episode": "diagnostic_msgs/msg/DiagnosticStatus", "/odom": "nav_msgs/msg/Odometry",
             **skill.topics, "/cmd_vel": "geometry_msgs/msg/TwistStamped"}  # fmt: skip
    recorder = RobotRecorder(tmp_path, teacher=PERSON, skill=skill.name, types=types, log=lambda line: None)
    steps = RobotSteps(
        list(skill.topics),
        100 * MS,
        {"/scan": 0.5},
        RawPercepts(skill),
        skill.percept_names,
        recorded=["/odom"],
    )
    takes = RobotTakes()
    rows: list[Any] = []
    events: list[tuple[int, str, bytes]] = []
    for k in range(60):  # 3 s of scans at 20 Hz (3 ms late: a driver's latency) and odometry at 50 Hz
        events.append((T0 + k * 50 * MS + 3 * MS, "/scan", _scan(T0 + k * 50 * MS, 0.3 + 0.01 * k, 10.0 + k)))
    for k in range(150):
        events.append((T0 + k * 20 * MS, "/odom", _odom(T0 + k * 20 * MS, 0.001 * k)))
    events.sort(key=lambda item: item[0])
    situation = robot.robot_situation(skill.name, 1)
    pending = list(commands)
    position = 0
    for now in range(T0, T0 + 3000 * MS, 7 * MS):  # the timer fires late, by up to 7 ms
        while position < len(events) and events[position][0] <= now:
            time, topic, raw = events[position]
            steps.history.add(topic, time, raw)
            recorder.message(topic, raw, time)
            position += 1
        for tick in steps.due(now):
            if tick == T0 + 500 * MS:
                takes.begin(1)  # start pressed
            percepts = steps.at(tick)
            move = pending[0] if pending else (0.0, 0.0)
            kind = takes.tick(percepts, moves=move != (0.0, 0.0))
            if kind == robot.BEGIN_STEP:
                start = robot.start_values(situation, tick, steps.period_ns, 1)
                recorder.begin(1, situation, tick, start, steps.history.since_latest(tick))
            if kind in (robot.BEGIN_STEP, robot.STEP):
                rows.append(percepts)
                recorder.command(_twist(tick, *pending.pop(0)), tick)
                takes.stepped(tick, kind)
                if not pending:
                    if cut:
                        recorder.set_apart(1, "interrupted", "the session was stopped")
                        return recorder, rows
                    takes.end(1)
            elif kind == robot.FINAL:
                rows.append(percepts)
                recorder.end(1, tick, robot.end_values(situation, takes.steps, 1))
                takes.forget()
    return recorder, rows


def test_the_learner_reads_each_step_as_the_node_read_it_at_its_tick(tmp_path: Path) -> None:
    commands = [(-1.0, 0.0)] * 4 + [(0.0, 1.0)] * 3 + [(0.0, 0.0)] + [(0.0, -1.0)] * 2
    recorder, rows = _session(tmp_path, commands)
    (path,) = recorder.finished
    assert path.parent == tmp_path / "keep_clear"
    skill = load_skill(str(KEEP_CLEAR))
    demonstration = demonstration_reader(skill)(path)
    assert demonstration.steps == len(commands) and demonstration.outcome == "success"
    np.testing.assert_array_equal(demonstration.percepts, np.array(rows))
    expected = {(-1.0, 0.0): ("back_up",), (0.0, 1.0): ("strafe_left",), (0.0, -1.0): ("strafe_right",)}
    assert demonstration.commands == tuple(Command.from_actions(expected.get(c, ())) for c in commands)
    assert demonstration.situation.experiment == "robot" and demonstration.skill == "keep_clear"
    assert not np.isnan(demonstration.poses).any()  # /odom at the ticks, as received
    # ebn skill check --bag reads it at the same ticks
    assert check_bag(skill, path).steps == demonstration.steps + 1


def test_a_demonstration_cut_short_is_kept_apart_and_never_learned(tmp_path: Path) -> None:
    recorder, _ = _session(tmp_path, [(-1.0, 0.0)] * 3, cut=True)
    assert recorder.finished == []
    (kept,) = recorder.set_apart_bags
    assert kept.parent == tmp_path / "keep_clear" / "interrupted" and (kept / "metadata.yaml").exists()
    skill = load_skill(str(KEEP_CLEAR))
    found, skipped = load_demonstrations([tmp_path / "keep_clear"], read=demonstration_reader(skill))
    assert found == [] and [reason for _, reason in skipped] == ["an empty folder, no bags"]
