"""The scripted teacher follows every rule of the protocol (PROTOCOL.md, "The teacher")."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ebn_core.worlds.actions import Command
from ebn_core.worlds.demonstration import AVOID_OBSTACLE, BOTH, GO_TO_BALL
from ebn_core.worlds.episode import record_demonstrations
from ebn_core.worlds.protocol import (
    TEACHER_LATE_REACTION_PROBABILITY,
    TEACHER_SLIP_PROBABILITY,
    TEACHER_TOLERANCE_DEG,
)
from ebn_core.worlds.teacher import (
    LATE_REACTION,
    SLIP,
    Teacher,
    TeacherError,
    avoid_obstacle_intention,
    go_to_ball_intention,
    teacher_seed,
)

WALK = Command(walk=True)
LEFT = Command(turn=1)
RIGHT = Command(turn=-1)
FAR = 5000.0


def percepts(ball_bearing: float, gap: float = FAR, obstacle_bearing: float = 0.0) -> list[float]:
    return [1500.0, ball_bearing, gap, obstacle_bearing]


def within_binomial(count: int, n: int, p: float, sigmas: float = 4.0) -> bool:
    return abs(count - n * p) <= sigmas * math.sqrt(n * p * (1 - p))


def test_go_to_ball_intention_turns_toward_the_ball_beyond_the_tolerance() -> None:
    assert go_to_ball_intention(percepts(30.0), 15.0) == LEFT
    assert go_to_ball_intention(percepts(-30.0), 15.0) == RIGHT
    assert go_to_ball_intention(percepts(14.9), 15.0) == WALK
    assert go_to_ball_intention(percepts(-15.0), 15.0) == WALK


def test_two_resources_walk_and_turn_below_sixty_degrees() -> None:
    assert go_to_ball_intention(percepts(30.0), 15.0, resources=2) == Command(walk=True, turn=1)
    assert go_to_ball_intention(percepts(-59.0), 15.0, resources=2) == Command(walk=True, turn=-1)
    assert go_to_ball_intention(percepts(75.0), 15.0, resources=2) == LEFT
    assert go_to_ball_intention(percepts(10.0), 15.0, resources=2) == WALK


def test_avoid_intention_turns_away_from_a_close_obstacle_in_front() -> None:
    assert avoid_obstacle_intention(percepts(0.0, 400.0, 30.0)) == RIGHT
    assert avoid_obstacle_intention(percepts(0.0, 400.0, -30.0)) == LEFT
    assert avoid_obstacle_intention(percepts(0.0, 500.0, 69.0)) == RIGHT  # <= 500 still counts
    assert avoid_obstacle_intention(percepts(0.0, 400.0, 70.0)) is None  # beside it: walk on
    assert avoid_obstacle_intention(percepts(0.0, 501.0, 10.0)) is None


def test_dead_ahead_obstacle_turns_toward_the_side_of_the_ball() -> None:
    assert avoid_obstacle_intention(percepts(12.0, 300.0, 2.0)) == LEFT
    assert avoid_obstacle_intention(percepts(-12.0, 300.0, 2.0)) == RIGHT
    assert avoid_obstacle_intention(percepts(-12.0, 300.0, -2.9)) == RIGHT
    assert avoid_obstacle_intention(percepts(-12.0, 300.0, 3.0)) == RIGHT  # not dead ahead: away
    assert avoid_obstacle_intention(percepts(12.0, 300.0, -3.0)) == LEFT


def test_skills_combine_avoidance_first() -> None:
    both = Teacher(seed=1, skill=BOTH)
    both.reset()
    assert both.intention(percepts(40.0, 300.0, 20.0)) == RIGHT  # avoidance wins
    assert both.intention(percepts(40.0, 800.0, 20.0)) == LEFT  # then the ball
    avoid = Teacher(seed=1, skill=AVOID_OBSTACLE)
    avoid.reset()
    assert avoid.intention(percepts(40.0, 800.0, 20.0)) == WALK  # the avoid skill ignores the ball
    go = Teacher(seed=1, skill=GO_TO_BALL)
    go.reset()
    assert go.intention(percepts(40.0, 100.0, 0.0)) == LEFT  # the ball skill ignores obstacles


def test_tolerance_is_drawn_per_episode_within_the_protocol_range() -> None:
    teacher = Teacher(seed=5, skill=GO_TO_BALL)
    tolerances = []
    for _ in range(2000):
        teacher.reset()
        assert teacher.tolerance is not None
        tolerances.append(teacher.tolerance)
    low, high = TEACHER_TOLERANCE_DEG
    assert low <= min(tolerances) and max(tolerances) <= high
    assert np.mean(tolerances) == pytest.approx((low + high) / 2, abs=0.3)
    assert len(set(tolerances)) == len(tolerances)


def test_late_reaction_and_slip_rates_match_the_protocol() -> None:
    rng = np.random.default_rng(11)
    teacher = Teacher(seed=3, skill=BOTH)
    teacher.reset()
    late = slip = chances = slip_chances = 0
    previous = None
    for step in range(40_000):
        if step % 40 == 0:
            teacher.reset()
            previous = None
        p = [
            1500.0,
            float(rng.uniform(-180, 180)),
            float(rng.uniform(0, 1000)),
            float(rng.uniform(-180, 180)),
        ]
        intended = teacher.intention(p)
        command = teacher(p)
        if previous is not None:
            chances += 1
            if teacher.last_choice == LATE_REACTION:
                late += 1
                assert command == previous
        if teacher.last_choice != LATE_REACTION:
            slip_chances += 1
            if teacher.last_choice == SLIP:
                slip += 1
                assert command != intended
            else:
                assert command == intended
        previous = command
    assert within_binomial(late, chances, TEACHER_LATE_REACTION_PROBABILITY)
    assert within_binomial(slip, slip_chances, TEACHER_SLIP_PROBABILITY)


def test_slips_are_uniform_over_the_other_commands() -> None:
    teacher = Teacher(seed=9, skill=GO_TO_BALL, resources=2)
    counts: dict[str, int] = {}
    for _ in range(60_000):
        teacher.reset()  # no previous action: no late reaction, only slips or the intention
        command = teacher(percepts(0.0))  # intention: walk
        if teacher.last_choice == SLIP:
            counts[command.label] = counts.get(command.label, 0) + 1
    assert set(counts) == {"turn_left", "turn_right", "walk+turn_left", "walk+turn_right"}
    total = sum(counts.values())
    assert all(within_binomial(c, total, 0.25) for c in counts.values())


def test_one_resource_teacher_never_combines() -> None:
    demonstrations = record_demonstrations("exp1", 30, seed=2, resources=1)
    assert all(not (c.walk and c.turn) for d in demonstrations for c in d.commands)
    combined = record_demonstrations("exp1", 30, seed=2, resources=2)
    assert any(c.walk and c.turn for d in combined for c in d.commands)


def test_same_seed_gives_the_same_demonstrations() -> None:
    first = record_demonstrations("exp1", 12, seed=4)
    again = record_demonstrations("exp1", 12, seed=4)
    other = record_demonstrations("exp1", 12, seed=5)
    assert all(a.same_as(b) for a, b in zip(first, again, strict=True))
    assert not all(a.same_as(b) for a, b in zip(first, other, strict=True))


def test_teacher_seed_is_reproducible_and_distinct() -> None:
    seeds = {teacher_seed(1, i) for i in range(1000)}
    assert len(seeds) == 1000
    assert teacher_seed(1, 7) == teacher_seed(1, 7)
    assert teacher_seed(1, 7) != teacher_seed(2, 7)


def test_bad_configuration_is_refused() -> None:
    with pytest.raises(TeacherError, match="skill"):
        Teacher(seed=1, skill="dance")
    with pytest.raises(TeacherError, match="resources"):
        Teacher(seed=1, skill=GO_TO_BALL, resources=0)
