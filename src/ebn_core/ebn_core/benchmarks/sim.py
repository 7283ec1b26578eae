"""``ebn bench sim``: the simulator's speed beside its targets (issue 3).

- the world alone: steps per second with 10 obstacles (target: a step in <= 10 us);
- the teacher on experiment 1's 100 test situations (target: <= 0.5 s for all of them);
- the teacher on experiment 3 with 10 obstacles (episodes per second, up to 300 steps each);
- the striker world (MuJoCo, :mod:`ebn_core.benchmarks.striker`): simulated seconds per wall second
  of whole teacher episodes (targets >= 800x, >= 400x with 5 obstacles) and one control step's cost
  beside a bare ``mujoco.mj_step`` loop;
- any other registered world (:mod:`ebn_core.worlds.registry`): its teacher's episodes on the first
  ``--episodes`` test situations of each of its experiments, through the world interface
  (episodes and steps per second).

Each measurement is the best of ``--repeat`` runs (the least disturbed by other processes).
"""

from __future__ import annotations

import argparse
import json
import time
from collections.abc import Callable
from functools import partial
from typing import TYPE_CHECKING, Any, Final

if TYPE_CHECKING:
    from ebn_core.worlds.demonstration import Situation
    from ebn_core.worlds.registry import World

WORLD_STEP_TARGET_US: Final = 10.0
EXP1_TEST_TARGET_S: Final = 0.5


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``ebn bench sim``."""
    parser.add_argument("--steps", type=int, default=200_000, help="world steps to time (default 200000)")
    parser.add_argument("--repeat", type=int, default=3, help="runs per measurement; the best counts")
    parser.add_argument("--json", action="store_true", help="print the results as JSON")
    from ebn_core.worlds.registry import registered

    names = [world.name for world in registered()]
    parser.add_argument(
        "--world",
        choices=(*names, "all"),
        default="all",
        help="which world to measure: the paper's 2D one, the striker's MuJoCo one, any other "
        "registered one, or all of them (default)",
    )
    parser.add_argument(
        "--episodes",
        type=int,
        default=30,
        help="striker: teacher episodes per obstacle count; another world: per experiment (default 30)",
    )


def _best(repeat: int, work: Callable[[], Any]) -> float:
    best = float("inf")
    for _ in range(max(1, repeat)):
        start = time.perf_counter()
        work()
        best = min(best, time.perf_counter() - start)
    return best


def measure(steps: int = 200_000, repeat: int = 3) -> dict[str, float]:
    """The simulator's speeds: world step time, episodes per second of the teacher."""
    from ebn_core.worlds.actions import Command
    from ebn_core.worlds.episode import run_episode
    from ebn_core.worlds.field import Field
    from ebn_core.worlds.scenarios import TEST, situations
    from ebn_core.worlds.teacher import Teacher, teacher_seed

    exp3 = situations("exp3", TEST, count=100, obstacles=10)
    # a fixed pattern of walks and turns; a new world whenever an episode ends
    pattern = [Command(walk=True)] * 3 + [Command(turn=1)] + [Command(walk=True)] * 2 + [Command(turn=-1)]

    def world_steps() -> None:
        k = 0
        world = Field(exp3[0])
        for i in range(steps):
            if world.done:
                k += 1
                world = Field(exp3[k % len(exp3)])
            world.step(pattern[i % len(pattern)])

    def percepts_steps() -> None:
        world = Field(exp3[0])
        for i in range(steps // 4):
            if world.done:
                world = Field(exp3[0])
            world.step(pattern[i % len(pattern)])
            world.percepts()

    exp1 = situations("exp1", TEST)

    def teacher_exp1() -> None:
        for s in exp1:
            run_episode(s, Teacher(seed=teacher_seed(1, s.index), skill=s.skill))

    def teacher_exp3() -> None:
        for s in exp3:
            run_episode(s, Teacher(seed=teacher_seed(1, s.index), skill=s.skill))

    world_time = _best(repeat, world_steps)
    percepts_time = _best(repeat, percepts_steps)
    exp1_time = _best(repeat, teacher_exp1)
    exp3_time = _best(repeat, teacher_exp3)
    return {
        "world_step_us": world_time / steps * 1e6,
        "world_steps_per_s": steps / world_time,
        "world_step_with_percepts_array_us": percepts_time / (steps // 4) * 1e6,
        "exp1_test_100_episodes_s": exp1_time,
        "exp1_episodes_per_s": len(exp1) / exp1_time,
        "exp3_10_obstacles_episodes_per_s": len(exp3) / exp3_time,
    }


def measure_world(world: World, episodes: int, repeat: int = 1) -> dict[str, float]:
    """Any world's speed through its interface: its teacher on the first ``episodes`` test
    situations of each experiment (episodes and steps per second, the best of ``repeat``)."""
    from ebn_core.worlds.registry import TEST

    results: dict[str, float] = {}
    for name in world.experiments:
        situations = world.situations(name, TEST, count=episodes)
        steps = sum(_teacher_episodes(world, situations))
        elapsed = _best(repeat, partial(_teacher_episodes, world, situations))
        results[f"{world.name}.{name}.episodes_per_s"] = len(situations) / elapsed
        results[f"{world.name}.{name}.steps_per_s"] = steps / elapsed
    return results


def _teacher_episodes(world: World, situations: list[Situation]) -> list[int]:
    """The steps of the world's teacher's episode on each situation."""
    from ebn_core.worlds.teacher import teacher_seed

    return [world.run_episode(s, world.teacher(s, seed=teacher_seed(1, s.index))).steps for s in situations]


def world_report(world: World, results: dict[str, float]) -> list[str]:
    """The lines of :func:`measure_world`'s results."""
    lines = [f"{world.name} world ({world.description}): the teacher through the world interface"]
    for name in world.experiments:
        episodes = results[f"{world.name}.{name}.episodes_per_s"]
        steps = results[f"{world.name}.{name}.steps_per_s"]
        lines.append(f"  {name:<44} {episodes:>9.1f} episodes/s  {steps:>12,.0f} steps/s")
    return lines


def run(args: argparse.Namespace) -> int:
    """Measure and print the simulator's speeds beside the targets."""
    from ebn_core.benchmarks import striker
    from ebn_core.worlds.registry import registered

    # the core's worlds have their own measurements (with targets); any other world the generic one
    others = [w for w in registered() if w.name not in ("paper", "striker") and args.world in (w.name, "all")]
    results: dict[str, float] = {}
    if args.world in ("paper", "all"):
        results.update(measure(args.steps, args.repeat))
    if args.world in ("striker", "all"):
        results.update(striker.measure(args.episodes, repeat=1 if args.world == "all" else args.repeat))
    for world in others:
        results.update(measure_world(world, args.episodes, args.repeat))
    if args.json:
        print(json.dumps(results, indent=2))
        return 0
    if args.world == "striker":
        print("\n".join(striker.report(results)))
        return 0
    if args.world != "paper" and args.world != "all":
        print("\n".join(line for world in others for line in world_report(world, results)))
        return 0
    step_ok = "ok" if results["world_step_us"] <= WORLD_STEP_TARGET_US else "MISSED"
    exp1_ok = "ok" if results["exp1_test_100_episodes_s"] <= EXP1_TEST_TARGET_S else "MISSED"
    print(f"{'measurement':<46} {'measured':>14}   target")
    print(
        f"{'world step, 10 obstacles':<46} {results['world_step_us']:>11.2f} us   "
        f"<= {WORLD_STEP_TARGET_US:g} us  {step_ok}  ({results['world_steps_per_s']:,.0f} steps/s)"
    )
    with_array = results["world_step_with_percepts_array_us"]
    print(f"{'world step + percepts array, 10 obstacles':<46} {with_array:>11.2f} us")
    print(
        f"{'teacher, exp1 test (100 episodes)':<46} {results['exp1_test_100_episodes_s']:>12.3f} s   "
        f"<= {EXP1_TEST_TARGET_S:g} s  {exp1_ok}  ({results['exp1_episodes_per_s']:,.0f} episodes/s)"
    )
    exp3_rate = results["exp3_10_obstacles_episodes_per_s"]
    print(f"{'teacher, exp3 with 10 obstacles':<46} {exp3_rate:>7.0f} episodes/s")
    if args.world == "all":
        print("\n".join(striker.report(results)))
        for world in others:
            print("\n".join(world_report(world, results)))
    return 0
