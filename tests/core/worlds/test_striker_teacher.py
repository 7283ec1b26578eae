"""The striker teacher's rules (PROTOCOL_STRIKER.md, "The scripted teacher"), percept by percept."""

from __future__ import annotations

import math

from ebn_core.worlds.striker.protocol import STRIKER, STRIKER_AVOID, STRIKER_BOTH
from ebn_core.worlds.striker.teacher import ALIGN, APPROACH, PUSH, StrikerTeacher
from ebn_core.worlds.teacher import LEFT, RIGHT, WALK, WALK_LEFT, WALK_RIGHT

GOAL = (4.75, 0.0)


def _percepts(
    pose: tuple[float, float, float], ball: tuple[float, float], obstacle: tuple[float, float] | None = None
) -> tuple[float, ...]:
    """The exact percepts of a robot at ``pose`` (m, m, deg) with the ball at ``ball`` (field, m);
    ``obstacle`` is the nearest obstacle's (gap mm, bearing deg)."""
    x, y, heading = pose
    values: list[float] = []
    for px, py in (ball, GOAL):
        dx, dy = px - x, py - y
        bearing = math.degrees(math.atan2(dy, dx)) - heading
        values += [math.hypot(dx, dy) * 1000.0, (bearing + 180.0) % 360.0 - 180.0]
    return (*values, *obstacle) if obstacle is not None else tuple(values)


def _step(teacher: StrikerTeacher, pose: tuple[float, float, float], ball: tuple[float, float]) -> object:
    return teacher(_percepts(pose, ball), pose=(pose[0] * 1000.0, pose[1] * 1000.0, pose[2]))


def test_at_p_the_teacher_turns_to_the_ball_then_pushes_and_returns_to_p_when_the_ball_drifts() -> None:
    teacher = StrikerTeacher(seed=1, skill=STRIKER, errors=False)
    # at P (0.35 m behind the ball on its line to the goal) but facing the field's side: turn first
    assert _step(teacher, (0.0, 0.0, 90.0), (0.35, 0.0)) == RIGHT
    assert teacher.phase == ALIGN
    # facing the goal through the ball: push (walk), the push line y = 0 fixed now
    assert _step(teacher, (0.0, 0.0, 0.0), (0.35, 0.0)) == WALK
    assert teacher.phase == PUSH
    # the ball 0.20 m off that line, ahead: still the push (it turns toward the ball)
    assert _step(teacher, (1.0, 0.0, 0.0), (1.2, 0.2)) == LEFT
    assert teacher.phase == PUSH
    # 0.30 m off it: back to P (behind the ball, so the robot turns round toward it)
    _step(teacher, (1.0, 0.0, 0.0), (1.2, 0.3))
    assert teacher.phase == APPROACH


def test_the_teacher_walks_to_p_and_not_to_the_ball() -> None:
    # the ball at the origin, P = (-0.35, 0) behind it; the robot 0.8 m from P, P dead ahead and the
    # ball 23.6 deg right of its heading (beyond any tolerance t in 9-20 deg): walk on to P
    teacher = StrikerTeacher(seed=1, skill=STRIKER, errors=False)
    assert _step(teacher, (-0.35, -0.8, 90.0), (0.0, 0.0)) == WALK
    # facing 30 deg right of P (the ball 6.4 deg left of the heading, within t): turn toward P
    teacher = StrikerTeacher(seed=1, skill=STRIKER, errors=False)
    assert _step(teacher, (-0.35, -0.8, 60.0), (0.0, 0.0)) == LEFT


def test_the_avoidance_turns_away_from_a_near_obstacle_ahead_and_ignores_one_beside_or_far() -> None:
    one = StrikerTeacher(seed=1, skill=STRIKER_AVOID, errors=False)
    two = StrikerTeacher(seed=1, skill=STRIKER_AVOID, resources=2, errors=False)
    pose, ball = (0.0, 0.0, 0.0), (2.0, 0.0)
    assert one(_percepts(pose, ball, (150.0, 20.0))) == RIGHT  # left ahead: turn right
    assert one(_percepts(pose, ball, (150.0, -50.0))) == LEFT
    assert one(_percepts(pose, ball, (150.0, 65.0))) == WALK  # beyond +-60 deg
    assert one(_percepts(pose, ball, (250.0, 10.0))) == WALK  # gap above 0.2 m
    assert two(_percepts(pose, ball, (150.0, 20.0))) == RIGHT  # within 30 deg: turn only
    assert two(_percepts(pose, ball, (150.0, 40.0))) == WALK_RIGHT  # beyond 30 deg: walk while turning
    assert two(_percepts(pose, ball, (150.0, -40.0))) == WALK_LEFT
    # dead ahead: toward the ball's side
    assert one(_percepts(pose, (2.0, -1.0), (150.0, 1.0))) == RIGHT
    assert one(_percepts(pose, (2.0, 1.0), (150.0, -1.0))) == LEFT


def test_among_obstacles_the_teacher_avoids_first_and_plays_the_striker_otherwise() -> None:
    teacher = StrikerTeacher(seed=1, skill=STRIKER_BOTH, errors=False)
    pose, ball = (0.0, 0.0, 0.0), (0.35, 0.0)
    assert teacher(_percepts(pose, ball, (150.0, -20.0)), pose=(0.0, 0.0, 0.0)) == LEFT
    assert teacher(_percepts(pose, ball, (900.0, -20.0)), pose=(0.0, 0.0, 0.0)) == WALK  # at P, facing: push
    assert teacher.phase == PUSH
