"""The scripted teacher's own success on each test set: the reference of every learned behaviour.

Each test set's success rate with its 95 % Wilson interval, beside what ``PROTOCOL.md`` reports.
Test situation i is run by the teacher seeded with ``teacher_seed(seed, i)``. Experiment 3 also
runs the straight-to-the-ball walker (no avoidance, no errors), the protocol's check of the
obstacle placement.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

from ebn_core.worlds.protocol import (
    EXP3_OBSTACLE_COUNTS,
    EXP3_SITUATIONS,
    PROTOCOL_TEACHER_EXP1_MEAN_STEPS,
    PROTOCOL_TEACHER_SUCCESS,
    PROTOCOL_WALKER_SUCCESS_EXP3,
    TEST_SITUATIONS,
)


@dataclass(frozen=True)
class ReferenceRow:
    """One test set's success of one behaviour."""

    test_set: str
    behaviour: str
    situations: int
    successes: int
    collisions: int
    timeouts: int
    rate: float
    wilson_low: float
    wilson_high: float
    mean_steps: float  # of the successful episodes
    protocol: str  # what PROTOCOL.md reports for it


def _test_sets(tests: int, exp3_tests: int) -> list[tuple[str, str, int | None, int]]:
    """(label, experiment, obstacles, count) of every test set."""
    sets: list[tuple[str, str, int | None, int]] = [
        ("exp1 test", "exp1", None, tests),
        ("exp2 test", "exp2", None, tests),
    ]
    for obstacles in EXP3_OBSTACLE_COUNTS:
        sets.append((f"exp3 test, {obstacles} obstacles", "exp3", obstacles, exp3_tests))
    return sets


def _protocol_text(experiment: str, behaviour: str, obstacles: int | None) -> str:
    if behaviour == "walker":
        assert obstacles is not None
        return f"{100 * PROTOCOL_WALKER_SUCCESS_EXP3[obstacles]:.0f} %"
    low, high = PROTOCOL_TEACHER_SUCCESS[experiment]
    text = f"{100 * low:.0f} %" if low == high else f"{100 * low:.0f}-{100 * high:.0f} %"
    if experiment == "exp1":
        text += f", ~{PROTOCOL_TEACHER_EXP1_MEAN_STEPS:.0f} steps"
    return text


def teacher_reference(
    tests: int = TEST_SITUATIONS,
    seed: int = 1,
    *,
    walker: bool = True,
    exp3_tests: int | None = None,
) -> list[ReferenceRow]:
    """The teacher's success on every test set (and the straight walker's on experiment 3).

    Args:
        tests: Test situations of experiments 1 and 2.
        seed: The base teacher seed; situation i gets ``teacher_seed(seed, i)``.
        walker: Also run the straight-to-the-ball walker on experiment 3.
        exp3_tests: Test situations of each obstacle count of experiment 3 (default: the
            protocol's 300, or ``tests`` if that is more).
    """
    from ebn_core.analysis.statistics import wilson_interval
    from ebn_core.experiments.paper import run_episode  # the percepts through the paper's skill
    from ebn_core.learning.baselines import BallChaser
    from ebn_core.worlds.scenarios import TEST, situations
    from ebn_core.worlds.teacher import Teacher, teacher_seed

    rows = []
    exp3_count = exp3_tests if exp3_tests is not None else max(tests, EXP3_SITUATIONS)
    for label, experiment, obstacles, count in _test_sets(tests, exp3_count):
        test_situations = situations(experiment, TEST, count=count, obstacles=obstacles)
        behaviours: list[tuple[str, Callable[[Any], Any]]] = [
            ("teacher", lambda s: Teacher(seed=teacher_seed(seed, s.index), skill=s.skill))
        ]
        if walker and experiment == "exp3":
            behaviours.append(("walker", lambda s: BallChaser()))
        for behaviour, make in behaviours:
            episodes = [run_episode(s, make(s)) for s in test_situations]
            outcomes = Counter(d.outcome for d in episodes)
            successes = outcomes["success"]
            low, high = wilson_interval(successes, len(episodes))
            steps = [d.steps for d in episodes if d.succeeded]
            rows.append(
                ReferenceRow(
                    test_set=label,
                    behaviour=behaviour,
                    situations=len(episodes),
                    successes=successes,
                    collisions=outcomes["collision"],
                    timeouts=outcomes["timeout"],
                    rate=successes / len(episodes),
                    wilson_low=low,
                    wilson_high=high,
                    mean_steps=sum(steps) / len(steps) if steps else float("nan"),
                    protocol=_protocol_text(experiment, behaviour, obstacles),
                )
            )
    return rows


def format_reference(rows: Sequence[ReferenceRow]) -> str:
    """The rows as an aligned text table."""
    header = (
        f"{'test set':<26} {'behaviour':<9} {'n':>4} {'success':>8} {'95 % Wilson':>15} "
        f"{'collisions':>10} {'timeouts':>8} {'steps':>6}  protocol"
    )
    lines = [header, "-" * len(header)]
    for row in rows:
        lines.append(
            f"{row.test_set:<26} {row.behaviour:<9} {row.situations:>4} {100 * row.rate:>7.1f}% "
            f"[{100 * row.wilson_low:5.1f}, {100 * row.wilson_high:5.1f}] {row.collisions:>10} "
            f"{row.timeouts:>8} {row.mean_steps:>6.1f}  {row.protocol}"
        )
    return "\n".join(lines)
