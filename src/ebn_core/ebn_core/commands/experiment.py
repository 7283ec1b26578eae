"""``ebn experiment``: the protocol's experiments in one process, one sub-command each.

    ebn experiment teacher [--tests 100|500] [--seed N] [--json]

Each sub-command registers itself in :data:`EXPERIMENTS` (name -> (help, add_arguments, run)); a
new experiment is one more entry.

``teacher``: the scripted teacher's own success rate on each test set with its 95 % Wilson
interval, the reference the learned behaviours are compared with. Test situation i is run by the
teacher seeded with ``teacher_seed(seed, i)``. Experiment 3 also runs the straight-to-the-ball
walker (no avoidance, no errors), the protocol's check of the obstacle placement.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections import Counter
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass
from typing import Any

from ebn_core.worlds.protocol import (
    EXP3_OBSTACLE_COUNTS,
    EXP3_SITUATIONS,
    PROTOCOL_TEACHER_EXP1_MEAN_STEPS,
    PROTOCOL_TEACHER_SUCCESS,
    PROTOCOL_WALKER_SUCCESS_EXP3,
    TEST_SITUATIONS,
    TEST_SITUATIONS_EXTENDED,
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


def _test_sets(tests: int) -> list[tuple[str, str, int | None, int]]:
    """(label, experiment, obstacles, count) of every test set; exp3 has at least its 300."""
    sets: list[tuple[str, str, int | None, int]] = [
        ("exp1 test", "exp1", None, tests),
        ("exp2 test", "exp2", None, tests),
    ]
    for obstacles in EXP3_OBSTACLE_COUNTS:
        sets.append((f"exp3 test, {obstacles} obstacles", "exp3", obstacles, max(tests, EXP3_SITUATIONS)))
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
    tests: int = TEST_SITUATIONS, seed: int = 1, *, walker: bool = True
) -> list[ReferenceRow]:
    """The teacher's success on every test set (and the straight walker's on experiment 3).

    Args:
        tests: Test situations of experiments 1 and 2 (experiment 3 runs max(tests, 300)).
        seed: The base teacher seed; situation i gets ``teacher_seed(seed, i)``.
        walker: Also run the straight-to-the-ball walker on experiment 3.
    """
    from ebn_core.analysis.statistics import wilson_interval
    from ebn_core.learning.baselines import BallChaser
    from ebn_core.worlds.episode import run_episode
    from ebn_core.worlds.scenarios import TEST, situations
    from ebn_core.worlds.teacher import Teacher, teacher_seed

    rows = []
    for label, experiment, obstacles, count in _test_sets(tests):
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


def _add_teacher_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--tests",
        type=int,
        choices=(TEST_SITUATIONS, TEST_SITUATIONS_EXTENDED),
        default=TEST_SITUATIONS,
        help="test situations of exp1 and exp2 (the paper's 100 or the extended 500; exp3 runs 300 or 500)",
    )
    parser.add_argument("--seed", type=int, default=1, help="base teacher seed")
    parser.add_argument("--no-walker", action="store_true", help="skip the straight walker on exp3")
    parser.add_argument("--json", action="store_true", help="print the rows as JSON")


def _run_teacher(args: argparse.Namespace) -> int:
    start = time.perf_counter()
    rows = teacher_reference(args.tests, args.seed, walker=not args.no_walker)
    if args.json:
        print(json.dumps([asdict(row) for row in rows], indent=2))
    else:
        print(f"The scripted teacher's success (base seed {args.seed}); 'steps' = mean steps of successes")
        print(format_reference(rows))
        print(f"({time.perf_counter() - start:.1f} s)", file=sys.stderr)
    return 0


# name -> (help, add_arguments, run)
EXPERIMENTS: dict[
    str, tuple[str, Callable[[argparse.ArgumentParser], None], Callable[[argparse.Namespace], int]]
] = {
    "teacher": ("the scripted teacher's success on every test set", _add_teacher_arguments, _run_teacher),
}


def _register_protocol_experiments() -> None:
    """exp1 .. exp4 and all: learn from the teacher, execute, write results (ebn_core.experiments)."""
    from functools import partial

    from ebn_core.experiments import command

    helps = {"exp1": "go to ball: success vs demonstrations (figure 2, table 1)",
             "exp2": "avoid obstacle: success vs demonstrations (figure 3)",
             "exp3": "both goals among 6/8/10 obstacles (table 2)",
             "exp4": "go to ball with noisy percepts (figure 4)",
             "all": "every experiment, in one pool of processes"}
    for name in command.CHOICES:
        EXPERIMENTS[name] = (helps[name], command.add_arguments, partial(command.run, name))


_register_protocol_experiments()


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """One sub-parser per registered experiment."""
    sub = parser.add_subparsers(dest="experiment", metavar="EXPERIMENT", required=True)
    for name, (help_text, add, _run) in EXPERIMENTS.items():
        add(sub.add_parser(name, help=help_text, description=help_text))


def run(args: argparse.Namespace) -> int:
    """Run the chosen experiment."""
    return EXPERIMENTS[args.experiment][2](args)
