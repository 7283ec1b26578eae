"""What `ebn experiment all` costs at the protocol's sizes, measured part by part (CPU seconds).

    python docs/striker_cost.py [--samples 4] [--sizes 30,60,120,240,480] [--processes 2]
                                [--only exp5:trivial,...]

The counts come from the plan (``experiments.plan.jobs`` at ``--seeds 3``, the striker's test
counts and conditions, its training sets and fits, as ``ebn experiment all`` runs them); the costs
are measured in this process in CPU time (``time.process_time``: other work on a shared machine
slows it down only through the caches, not by the time it takes):

1. recording: the teacher's training set of seed 1 for every (skill, resources), per demonstration;
2. fits: every fit kind of the plan (network + tree, kNN, MLP, the avoidance skill's) at seed 1 at
   each size in ``--sizes``; a size left out is extrapolated linearly from the measured ones
   (said in the output); every seed is charged the seed-1 time;
3. test episodes: for every (experiment, variant, size, condition) of the plan, ``--samples`` test
   situations spread evenly over its set, run as the runner runs them (seed 1, its noise,
   ``stop_when_settled``), with the decisions timed apart from the rest (the world, the record):
   CPU per episode times the plan's episode count; a learned variant at a size left out of
   ``--sizes`` is charged its nearest measured size's cost per episode. Exp. 7's noise-free
   episodes are not counted: ``ebn experiment all`` takes them from exp. 5's
   (``experiments.striker.shared_key``).

The total is divided by the cores (``--processes``: a pool with no idle core) and the paper's
experiments 1-4 are added as measured by ``ebn experiment exp1 ... exp4 --tests 100`` (README).
``--only EXPERIMENT:VARIANT,...``: what those variants add to the run: their fits and test
episodes, and the recordings that the rest of the plan does not make anyway (no exp1-4).
It also checks the plan against PROTOCOL_STRIKER.md (sizes x seeds x test counts) and prints it.
"""

from __future__ import annotations

import argparse
import math
import time
from collections import Counter, defaultdict
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ebn_core.experiments import striker
from ebn_core.experiments.plan import Job, Settings, conditions, jobs, variant
from ebn_core.experiments.trials import NOISE_SEED_STRIDE, TimedPolicy
from ebn_core.worlds.registry import world
from ebn_core.worlds.striker.episode import run_striker_episode
from ebn_core.worlds.striker.percepts import percept_names
from ebn_core.worlds.striker.protocol import (
    CURVE_TEST_SITUATIONS,
    EXP5_DEMONSTRATION_COUNTS,
    EXP5_HEADLINE_COUNT,
    NOISE_RATIOS,
    OBSTACLE_COUNTS,
    TEST_SITUATIONS,
)

STRIKER_EXPERIMENTS = world("striker").experiments

PAPER_SECONDS = 127.0  # `ebn experiment exp1 ... exp4 --tests 100`, wall on the 2 cores (README)
SEEDS = 3


def cpu() -> float:
    """CPU seconds of this process."""
    return time.process_time()


@dataclass
class Sample:
    """Measured test episodes of one (experiment, variant, size, condition)."""

    seconds: float = 0.0  # CPU of the whole episodes
    decision: float = 0.0  # CPU inside the policy
    episodes: int = 0
    steps: int = 0
    decisions: int = 0
    wins: int = 0


def check_plan(settings: Settings) -> list[str]:
    """The plan's striker sizes, seeds and test counts against PROTOCOL_STRIKER.md (problems found)."""
    problems = []
    for job in (job for name in STRIKER_EXPERIMENTS for job in jobs(name, settings)):
        expected = CURVE_TEST_SITUATIONS
        if job.experiment == "exp6" or (
            job.experiment == "exp5" and job.training_size in (0, EXP5_HEADLINE_COUNT)
        ):
            expected = TEST_SITUATIONS
        found = striker.test_count(job.experiment, job.training_size, settings)
        if found != expected:
            problems.append(f"{job}: {found} test situations, the protocol's {expected}")
        spec = variant(job.experiment, job.variant)
        if spec.learns and job.experiment in ("exp6", "exp7") and job.training_size != EXP5_HEADLINE_COUNT:
            problems.append(f"{job}: exp. 6 and 7 run at {EXP5_HEADLINE_COUNT} demonstrations")
        if spec.learns and job.experiment == "exp5" and job.training_size not in EXP5_DEMONSTRATION_COUNTS:
            problems.append(f"{job}: not one of the curve's sizes {EXP5_DEMONSTRATION_COUNTS}")
    for name, expected_levels in (("exp6", len(OBSTACLE_COUNTS)), ("exp7", len(NOISE_RATIOS))):
        if len(conditions(name, settings)) != expected_levels:
            problems.append(f"{name}: {len(conditions(name, settings))} conditions, not {expected_levels}")
    return problems


def linear(measured: dict[int, float], size: int) -> float:
    """A fit's CPU at ``size`` from the measured sizes (exact when measured; else a least-squares line)."""
    if size in measured:
        return measured[size]
    if len(measured) == 1:
        ((known, seconds),) = measured.items()
        return seconds * size / known
    xs, ys = np.array(list(measured)), np.array(list(measured.values()))
    slope, intercept = np.polyfit(xs, ys, 1)
    return float(intercept + slope * size)


def spread(situations: Sequence[Any], samples: int) -> list[Any]:
    """``samples`` situations spread evenly over a test set (its first, then every n/samples-th)."""
    count = min(samples, len(situations))
    return [situations[int(i * len(situations) / count)] for i in range(count)]


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--samples", type=int, default=4, help="test episodes per (variant, size, condition)")
    parser.add_argument(
        "--sizes", default=",".join(map(str, EXP5_DEMONSTRATION_COUNTS)), help="fit sizes measured"
    )
    parser.add_argument("--processes", type=int, default=2, help="cores the run spreads over")
    parser.add_argument(
        "--only", default="", help="EXPERIMENT:VARIANT,...: the cost these variants add to the run"
    )
    args = parser.parse_args(argv)
    sizes = sorted({int(size) for size in args.sizes.split(",")})
    settings = Settings(seeds=SEEDS)
    planned = [job for name in STRIKER_EXPERIMENTS for job in jobs(name, settings)]
    only = {tuple(part.split(":", 1)) for part in args.only.split(",") if part.strip()}
    rest: list[Job] = []
    if only:
        unknown = only - {(job.experiment, job.variant) for job in planned}
        if unknown:
            parser.error(f"--only: not in the plan: {', '.join(':'.join(pair) for pair in sorted(unknown))}")
        rest = [job for job in planned if (job.experiment, job.variant) not in only]
        planned = [job for job in planned if (job.experiment, job.variant) in only]

    problems = check_plan(settings)
    episodes_of: Counter[tuple[str, str, int, str]] = Counter()
    reused = 0
    for job in planned:
        for label, noise_ratio, _ in conditions(job.experiment, settings):
            count = striker.test_count(job.experiment, job.training_size, settings)
            if job.experiment == "exp7" and noise_ratio == 0.0 and striker.shared_key(job, settings):
                reused += count  # exp. 5's episodes, found in the task they share (not run again)
                continue
            episodes_of[(job.experiment, job.variant, job.training_size, label)] += count
    by_experiment = Counter({name: 0 for name in STRIKER_EXPERIMENTS})
    for (experiment, *_), count in episodes_of.items():
        by_experiment[experiment] += count
    print(
        f"plan: {len(planned)} striker jobs ({SEEDS} training seeds), "
        f"{sum(episodes_of.values())} test episodes "
        f"({', '.join(f'{k} {v}' for k, v in by_experiment.items())})"
    )
    print(
        "  against PROTOCOL_STRIKER.md: " + ("as required" if not problems else "; ".join(problems)),
        flush=True,
    )
    print(f"  beside them, exp. 7's {reused} noise-free episodes: exp. 5's, not run again", flush=True)

    # 1. recording
    largest: dict[tuple[str, int], int] = {}
    demonstrations: Counter[tuple[str, int]] = Counter()
    made_anyway = set(striker.recording_tasks(rest)) if only else set()
    for skill_name, seed, resources, first, stop in striker.recording_tasks(planned + rest):
        if only and (skill_name, seed, resources, first, stop) in made_anyway:
            continue
        demonstrations[(skill_name, resources)] += stop - first
        if seed == 1:
            largest[(skill_name, resources)] = max(largest.get((skill_name, resources), 0), stop)
    recording = 0.0
    for key, count in sorted(demonstrations.items()):
        wanted = min(largest[key], max(sizes)) if key[0] == "striker" else largest[key]
        began = cpu()
        striker.demonstrations(key[0], wanted, 1, key[1])
        each = (cpu() - began) / wanted
        recording += each * count
        print(
            f"recording {key[0]}, {key[1]} resource(s): {each * 1e3:.0f} ms CPU each "
            f"x {count} = {each * count:.0f} s",
            flush=True,
        )

    # 2. fits
    fit_keys = striker.fit_tasks(planned)
    kinds: dict[tuple[str, str, str, int], Counter[int]] = defaultdict(Counter)
    for skill_name, method, discretization, resources, size, _ in fit_keys:
        kinds[(skill_name, method, discretization, resources)][size] += 1
    failed: list[str] = []
    learning = 0.0
    learning_by: dict[str, float] = defaultdict(float)
    for kind, counts in kinds.items():
        measured: dict[int, float] = {}
        for size in sorted(counts):
            if size in sizes or kind[0] != "striker" or not (set(counts) & set(sizes)):
                striker.demonstrations(kind[0], size, 1, kind[3])  # recorded outside the fit's time
                began = cpu()
                try:
                    striker.learn_fit(*kind, size, 1)
                except Exception as error:  # a fit that fails fails the run: said, its time kept
                    failed.append(
                        f"fit {'/'.join(map(str, kind))} at {size}: {type(error).__name__}: {error}"
                    )
                    print(f"  FAILED: {failed[-1]}", flush=True)
                measured[size] = cpu() - began
        parts = []
        for size, count in sorted(counts.items()):
            seconds = linear(measured, size)
            learning += seconds * count
            learning_by[kind[1]] += seconds * count
            parts.append(f"{size}: {seconds:.1f} s{'' if size in measured else ' (extrapolated)'} x {count}")
        print(f"fit {'/'.join(map(str, kind))}: " + ", ".join(parts), flush=True)
    print(
        f"learning: {len(fit_keys)} fits, {learning:.0f} CPU s "
        f"({', '.join(f'{k} {v:.0f}' for k, v in learning_by.items())})",
        flush=True,
    )

    # 3. test episodes (after loading the engine's compiled kernels, which a worker does once)
    from ebn_core.ebn.engine import warm_up

    warm_up()
    samples: dict[tuple[str, str, int, str], Sample] = {}
    for experiment, name, size, label in sorted(episodes_of):
        spec = variant(experiment, name)
        measured_size = (
            size if not spec.learns or size in sizes else min(sizes, key=lambda s: (abs(s - size), s))
        )
        where = (experiment, name, measured_size, label)
        if where in samples:
            continue
        _, noise_ratio, obstacles = next(c for c in conditions(experiment, settings) if c[0] == label)
        job = Job(experiment, name, measured_size, 1)
        try:
            behaviour = striker.build_behaviour(job, settings, percept_names(obstacles > 0))
        except Exception as error:
            failed.append(f"{experiment} {name} at {measured_size}: {type(error).__name__}: {error}")
            print(f"  FAILED (not counted): {failed[-1]}", flush=True)
            continue
        situations = striker.test_situations(experiment, size, settings, obstacles)
        sample = samples[where] = Sample()
        for situation in spread(situations, args.samples):
            policy = TimedPolicy(behaviour.make_policy(situation), clock=time.process_time_ns)
            began = cpu()
            record = run_striker_episode(
                situation,
                policy,
                seed=NOISE_SEED_STRIDE + situation.index,
                noise_ratio=noise_ratio,
                resources=behaviour.resources,
                teacher_sees_noise=True,
                stop_when_settled=True,
            )
            sample.seconds += cpu() - began
            sample.decision += policy.nanoseconds / 1e9
            sample.episodes += 1
            sample.steps += record.steps
            sample.decisions += policy.calls
            sample.wins += record.succeeded
    parts_of: dict[str, list[float]] = defaultdict(lambda: [0.0, 0.0, 0.0])  # episodes, decision s, world s
    print(
        f"{'experiment variant size condition':44s} {'won':>5s} {'steps':>5s} {'us/decision':>11s} "
        f"{'us/step rest':>12s} {'s/episode':>9s} {'episodes':>8s} {'CPU s':>6s}"
    )
    episodes_total = 0.0
    for (experiment, name, size, label), count in sorted(episodes_of.items()):
        spec = variant(experiment, name)
        measured_size = (
            size if not spec.learns or size in sizes else min(sizes, key=lambda s: (abs(s - size), s))
        )
        found = samples.get((experiment, name, measured_size, label))
        if found is None:
            continue
        sample = found
        per_episode = sample.seconds / sample.episodes
        decision_share = sample.decision / sample.seconds if sample.seconds else 0.0
        cost = per_episode * count
        episodes_total += cost
        part = spec.kind if not (experiment == "exp6" and spec.kind == "ebn") else "ebn (exp6)"
        parts_of[part][0] += count
        parts_of[part][1] += cost * decision_share
        parts_of[part][2] += cost * (1 - decision_share)
        rest_us = (sample.seconds - sample.decision) / max(sample.steps, 1) * 1e6
        per_decision = sample.decision / max(sample.decisions, 1) * 1e6
        size_text = f"{size}" if measured_size == size else f"{size}(~{measured_size})"
        print(
            f"{experiment} {name:14s} {size_text:9s} {label or '-':13s} "
            f"{sample.wins:2d}/{sample.episodes:<2d} "
            f"{sample.steps / sample.episodes:5.0f} {per_decision:11.0f} {rest_us:12.0f} {per_episode:9.3f} "
            f"{count:8d} {cost:6.0f}",
            flush=True,
        )
    print(
        "episodes by behaviour: "
        + "; ".join(
            f"{kind} {int(n)} episodes, decisions {d:.0f} s + world {w:.0f} s"
            for kind, (n, d, w) in sorted(parts_of.items())
        )
    )
    total = recording + learning + episodes_total
    if only:
        print(
            f"added by {args.only}: recording {recording:.0f} + learning {learning:.0f} + episodes "
            f"{episodes_total:.0f} = {total:.0f} CPU s -> {total / args.processes:.0f} s on "
            f"{args.processes} cores"
        )
        if failed:
            raise SystemExit(1)
        return
    wall = total / args.processes + PAPER_SECONDS
    print(
        f"striker: recording {recording:.0f} + learning {learning:.0f} + episodes {episodes_total:.0f} "
        f"= {total:.0f} CPU s -> {total / args.processes:.0f} s on {args.processes} cores; with exp1-4 "
        f"({PAPER_SECONDS:.0f} s): {wall / 60:.1f} min for `ebn experiment all`"
    )
    if failed:
        print(f"{len(failed)} parts FAILED (ebn experiment all would stop):\n  " + "\n  ".join(failed))
    if failed or not math.isfinite(wall):
        raise SystemExit(1)


if __name__ == "__main__":
    main()
