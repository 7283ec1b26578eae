"""The cost per step of the paper's experiments' percept path: the skill file against the world's function.

The experiments' episodes (``ebn_core.experiments.paper.run_episode``) read each step's percepts
through the paper's shipped skill file from what the world perceives; before, they took the world's
own function (``ebn_core.worlds.episode.run_episode``, which remains the world layer's runner). Both
run the same episodes here, interleaved round by round in one process, and the percept reading
alone is timed on the same perceived states: CPU microseconds per step (process time, which the
machine's load inflates less than wall time), the median round's.

    python docs/paper_percept_cost.py [--rounds 7] [--situations 40]
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections.abc import Callable, Sequence
from functools import partial
from typing import Any

import numpy as np


def _episodes(
    runner: Callable[..., Any], cases: Sequence[tuple[Any, Callable[[], Any], float]]
) -> tuple[int, float]:
    steps = 0
    start = time.process_time()
    for situation, make, noise in cases:
        steps += runner(situation, make(), seed=situation.index, noise_ratio=noise).steps + 1
    return steps, time.process_time() - start


def main() -> None:
    """Measure and print the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=7, help="interleaved rounds (the median is printed)")
    parser.add_argument("--situations", type=int, default=40, help="test situations per condition")
    args = parser.parse_args()

    from ebn_core.experiments import paper
    from ebn_core.learning.baselines import BallChaser
    from ebn_core.worlds import episode as world_episode
    from ebn_core.worlds.paper import PAPER_WORLD
    from ebn_core.worlds.percepts import percepts_from_positions
    from ebn_core.worlds.scenarios import situations
    from ebn_core.worlds.teacher import make_teacher

    conditions = {
        "exp1, scripted teacher": ([*situations("exp1", "test", count=args.situations)], "teacher", 0.0),
        "exp3, 10 obstacles, teacher": (
            [*situations("exp3", "test", count=args.situations, obstacles=10)],
            "teacher",
            0.0,
        ),
        "exp4, noise 0.15, chaser": ([*situations("exp4", "test", count=args.situations)], "chaser", 0.15),
    }
    from ebn_core.ebn.policy import NetworkPolicy
    from ebn_core.learning.learner import Learner

    # the experiments' own case: experiment 1's network (F&I, 30 scripted demonstrations, seed 1)
    network = Learner(goals="go_to_ball").fit(paper.record_demonstrations("exp1", 30, 1)).network
    policy = NetworkPolicy(network)
    policy(np.array([1000.0, 30.0, 5000.0, 0.0]))  # the engine's JIT before timing
    conditions["exp1, EBN F&I network"] = (
        [*situations("exp1", "test", count=args.situations)],
        "network",
        0.0,
    )
    print(f"{'condition':<30} {'steps':>7} {'world us/step':>14} {'skill us/step':>14} {'ratio':>6}")
    for label, (chosen, kind, noise) in conditions.items():
        cases: list[tuple[Any, Callable[[], Any], float]] = [
            (
                s,
                partial(make_teacher, "scripted", seed=s.index, skill=s.skill)
                if kind == "teacher"
                else BallChaser,
                noise,
            )
            for s in chosen
        ]
        old: list[float] = []
        new: list[float] = []
        steps = 0
        for _ in range(args.rounds):
            steps, seconds = _episodes(world_episode.run_episode, cases)
            old.append(seconds / steps * 1e6)
            steps_new, seconds = _episodes(paper.run_episode, cases)
            assert steps_new == steps
            new.append(seconds / steps * 1e6)
        a, b = statistics.median(old), statistics.median(new)
        print(f"{label:<30} {steps:>7} {a:>14.2f} {b:>14.2f} {b / a:>6.2f}")

    # the reading alone, on every perceived state of experiment 3's episodes at 10 obstacles
    states = []
    for s in situations("exp3", "test", count=args.situations, obstacles=10):
        episode: Any = PAPER_WORLD.start(s)
        teacher = make_teacher("scripted", seed=s.index, skill=s.skill)
        while not episode.done:
            states.append(PAPER_WORLD.perceive(episode))
            episode.step(teacher(episode.percepts()))
    reader = paper.paper_percepts("both")
    world: list[float] = []
    skill: list[float] = []
    messages: list[float] = []
    for _ in range(args.rounds):
        start = time.process_time()
        for state in states:
            percepts_from_positions(state.ball, state.obstacles)
        world.append((time.process_time() - start) / len(states) * 1e6)
        for read, into in ((reader.values, skill), (reader.by_messages, messages)):
            start = time.process_time()
            for state in states:
                read(state)
            into.append((time.process_time() - start) / len(states) * 1e6)
    a = statistics.median(world)
    for label, times in (("reading alone, 10 obstacles", skill), ("  the same by messages", messages)):
        b = statistics.median(times)
        print(f"{label:<30} {len(states):>7} {a:>14.2f} {b:>14.2f} {b / a:>6.2f}")


if __name__ == "__main__":
    main()
