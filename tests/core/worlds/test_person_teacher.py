"""The person teacher (PROTOCOL.md, "The person teacher"): the scripted teacher answering d steps late."""

from __future__ import annotations

from collections import Counter

import numpy as np
import pytest

from ebn_core.worlds.demonstration import GO_TO_BALL
from ebn_core.worlds.episode import record_demonstrations
from ebn_core.worlds.protocol import PERSON_REACTION_STEPS
from ebn_core.worlds.striker import protocol as striker_protocol
from ebn_core.worlds.striker.teacher import StrikerTeacher, make_striker_teacher
from ebn_core.worlds.teacher import (
    PERSON_TEACHER,
    REACTION_STEPS_KEY,
    SCRIPTED_TEACHER,
    PersonTeacher,
    Teacher,
    TeacherError,
    make_teacher,
)


def test_at_d_0_it_is_the_scripted_teacher_error_for_error() -> None:
    scripted = Teacher(seed=3, skill=GO_TO_BALL)
    person = PersonTeacher(Teacher(seed=3, skill=GO_TO_BALL), reaction=0)
    scripted.reset()
    person.reset()
    rng = np.random.default_rng(0)
    for _ in range(200):
        percepts = np.array([1500.0, rng.uniform(-180, 180), 5000.0, 0.0])
        assert person(percepts) == scripted(percepts)
        assert person.last_choice == scripted.last_choice


def test_it_answers_the_percepts_of_d_steps_before_the_first_steps_while_fewer_exist() -> None:
    rng = np.random.default_rng(1)
    seen = [np.array([1500.0, rng.uniform(-180, 180), 5000.0, 0.0]) for _ in range(300)]
    for d in (1, 2):
        scripted = Teacher(seed=11, skill=GO_TO_BALL)
        person = PersonTeacher(Teacher(seed=11, skill=GO_TO_BALL), reaction=d)
        scripted.reset()
        person.reset()
        assert person.tolerance == scripted.tolerance  # the same draws from the same seed
        for t, percepts in enumerate(seen):
            assert person(percepts.copy()) == scripted(seen[max(0, t - d)])


def test_d_is_drawn_per_demonstration_from_its_own_stream_uniformly() -> None:
    draws = []
    for seed in range(2000):
        person = make_teacher(PERSON_TEACHER, seed=seed, skill=GO_TO_BALL)
        assert isinstance(person, PersonTeacher)
        person.reset()
        draws.append(person.reaction_steps)
        again = make_teacher(PERSON_TEACHER, seed=seed, skill=GO_TO_BALL)
        assert isinstance(again, PersonTeacher)
        again.reset()
        assert again.reaction_steps == person.reaction_steps  # seeded by the teacher's seed
        # the wrapped teacher's own draws are untouched by d's: the same tolerance as alone
        alone = Teacher(seed=seed, skill=GO_TO_BALL)
        alone.reset()
        assert person.tolerance == alone.tolerance
    counts = Counter(draws)
    assert set(counts) == set(PERSON_REACTION_STEPS) == {1, 2}
    assert abs(counts[1] - 1000) < 4 * np.sqrt(2000 * 0.25)


def test_recorded_demonstrations_carry_d_and_the_scripted_ones_are_unchanged() -> None:
    scripted = record_demonstrations("exp1", 6, seed=1)
    again = record_demonstrations("exp1", 6, seed=1, teacher=SCRIPTED_TEACHER)
    assert all(a.same_as(b) for a, b in zip(scripted, again, strict=True))
    assert all(not d.metadata for d in scripted)
    person = record_demonstrations("exp1", 6, seed=1, teacher=PERSON_TEACHER)
    for demonstration, reference in zip(person, scripted, strict=True):
        d = int(demonstration.metadata[REACTION_STEPS_KEY])
        assert d in PERSON_REACTION_STEPS
        assert demonstration.seed == reference.seed and demonstration.situation == reference.situation
    assert not all(a.same_as(b) for a, b in zip(person, scripted, strict=True))


def test_the_striker_person_teacher_draws_from_its_worlds_set_and_passes_the_pose_late() -> None:
    assert striker_protocol.PERSON_REACTION_STEPS == (2, 3)
    draws = set()
    for seed in range(50):
        person = make_striker_teacher(PERSON_TEACHER, seed=seed)
        assert isinstance(person, PersonTeacher)
        person.reset()
        draws.add(person.reaction_steps)
    assert draws == {2, 3}
    assert isinstance(make_striker_teacher(SCRIPTED_TEACHER, seed=1), StrikerTeacher)
    calls: list[tuple[tuple[float, ...], object]] = []

    class Recording(StrikerTeacher):
        def __call__(self, percepts, pose=None):  # type: ignore[no-untyped-def]
            calls.append((tuple(percepts), pose))
            return super().__call__(percepts, pose)

    person = PersonTeacher(Recording(seed=1), reaction=2)
    person.reset()
    for t in range(5):
        person((1000.0 + t, 0.0, 3000.0, 0.0), pose=(float(t), 0.0, 0.0))
    assert [pose for _, pose in calls] == [(0.0, 0.0, 0.0)] * 3 + [(1.0, 0.0, 0.0), (2.0, 0.0, 0.0)]
    assert [p[0] for p, _ in calls] == [1000.0, 1000.0, 1000.0, 1001.0, 1002.0]


def test_bad_teachers_are_one_clear_error() -> None:
    with pytest.raises(TeacherError, match="unknown teacher 'robot'"):
        make_teacher("robot", seed=1, skill=GO_TO_BALL)
    with pytest.raises(TeacherError, match="reaction must be"):
        PersonTeacher(Teacher(seed=1, skill=GO_TO_BALL), reaction=-1)
