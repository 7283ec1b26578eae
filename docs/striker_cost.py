"""What `ebn experiment all` costs at the protocol's sizes, from measured samples (CPU seconds).

    python docs/striker_cost.py [episodes per behaviour, default 6] [training size of the fits, default 120]

Measures, in this process and in CPU time (so that other work on a shared machine does not count):
one training demonstration of each set, one fit of each kind at one training size, and a few
test episodes of every striker behaviour of the plan; then multiplies each by how often the
plan (`experiments.plan.jobs`, 3 training seeds) needs it and divides by the two cores. The
paper's experiments 1-4 are added as measured by `ebn experiment exp1 ... exp4` (README). Fits at
other sizes are scaled linearly with the number of demonstrations (an assumption, printed).
"""

from __future__ import annotations

import sys
import time
from collections import Counter, defaultdict

from ebn_core.experiments import striker
from ebn_core.experiments.plan import STRIKER_EXPERIMENTS, Settings, conditions, jobs, variant
from ebn_core.experiments.runner import TestSet, evaluate

PAPER_SECONDS = 127.0  # `ebn experiment exp1..exp4 --tests 100` here (README, Results)
CORES = 2


def cpu() -> float:
    return time.process_time()


def main() -> None:
    sample = int(sys.argv[1]) if len(sys.argv) > 1 else 6
    fit_size = int(sys.argv[2]) if len(sys.argv) > 2 else 120
    settings = Settings(seeds=3)
    planned = [job for name in STRIKER_EXPERIMENTS for job in jobs(name, settings)]
    # 1. recording: CPU per demonstration of each training set
    recordings = striker.recording_tasks(planned)
    demos: Counter[tuple[str, int]] = Counter()
    for skill_name, _, resources, start, stop in recordings:
        demos[(skill_name, resources)] += stop - start
    record_cost = {}
    for skill_name, resources in demos:
        start = cpu()
        striker.demonstrations(skill_name, fit_size, 1, resources)
        record_cost[(skill_name, resources)] = (cpu() - start) / fit_size
    recording = sum(record_cost[key] * count for key, count in demos.items())
    print(f"recording: {sum(demos.values())} demonstrations, {recording:.0f} CPU s", flush=True)
    # 2. fits: CPU of one fit per kind at fit_size, scaled by size
    fit_cost = {}
    fits = striker.fit_tasks(planned)
    for skill_name, method, discretization, resources, _, _ in fits:
        kind = (skill_name, method, discretization, resources)
        if kind not in fit_cost:
            start = cpu()
            try:
                striker._learn(skill_name, method, discretization, resources, fit_size, 1)
            except Exception as error:  # counted at the cost it took; its jobs are skipped below
                print(f"  fit {kind}: {type(error).__name__}: {error}")
            fit_cost[kind] = (cpu() - start) / fit_size
            print(f"  fit {kind} at {fit_size}: {fit_cost[kind] * fit_size:.1f} CPU s", flush=True)
    learning = sum(fit_cost[key[:4]] * key[4] for key in fits)
    print(f"learning: {len(fits)} fits, {learning:.0f} CPU s (linear in the demonstrations)", flush=True)
    # 3. test episodes: CPU per episode of each behaviour (at the fit size), times the plan's count
    from ebn_core.experiments.striker import build_behaviour, test_count, test_situations
    from ebn_core.worlds.striker.episode import run_striker_episode
    from ebn_core.worlds.striker.percepts import percept_names

    per_episode: dict[tuple[str, str, str], float] = {}
    episodes = 0.0
    count_of: dict[tuple[str, str, str], int] = defaultdict(int)
    for job in planned:
        for label, _, _ in conditions(job.experiment, settings):
            count_of[(job.experiment, job.variant, label)] += test_count(
                job.experiment, job.training_size, settings
            )
    from functools import partial

    quick = Settings(seeds=1, tests=sample, quick=True)
    for experiment, name, label in count_of:
        spec = variant(experiment, name)
        size = fit_size if spec.learns else 0
        condition = next(c for c in conditions(experiment, settings) if c[0] == label)
        try:
            behaviour = build_behaviour(
                type(planned[0])(experiment, name, size, 1), settings, percept_names(condition[2] > 0)
            )
        except Exception as error:
            print(f"  {experiment} {name}: {type(error).__name__}: {error} (not counted)")
            continue
        situations = test_situations(experiment, size, quick, condition[2])
        start = cpu()
        result = evaluate(
            type(planned[0])(experiment, name, size, 1),
            [TestSet(label, condition[1], situations, behaviour)],
            partial(run_striker_episode, teacher_sees_noise=True, stop_when_settled=True),
        )
        per_episode[(experiment, name, label)] = (cpu() - start) / len(situations)
        cost = per_episode[(experiment, name, label)] * count_of[(experiment, name, label)]
        episodes += cost
        steps = sum(row.steps for row in result.rows) / len(result.rows)
        wins = sum(row.success for row in result.rows)
        print(
            f"  {experiment} {name:14s} {label or '-':12s} {per_episode[(experiment, name, label)]:6.3f} s/episode "
            f"({wins}/{len(result.rows)} won, {steps:.0f} steps) x {count_of[(experiment, name, label)]} = {cost:6.0f} s",
            flush=True,
        )
    total = recording + learning + episodes
    print(f"episodes: {sum(count_of.values())}, {episodes:.0f} CPU s")
    print(
        f"striker total {total:.0f} CPU s -> {total / CORES:.0f} s on {CORES} cores; with exp1-4 "
        f"({PAPER_SECONDS:.0f} s): {(total / CORES + PAPER_SECONDS) / 60:.1f} min"
    )


if __name__ == "__main__":
    main()
