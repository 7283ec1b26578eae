"""Issue 21's reaction goals, in-process, with PROTOCOL.md's person teacher (and the scripted one).

    python docs/reaction_measure.py exp1|exp2|striker[-scripted] N SEEDS [--success]
    python docs/reaction_measure.py exp1 N SEEDS --scripted M      # a folder of two teachers

Per recording seed: how many demonstrations' estimated reaction equals the true d (the person
teacher's metadata, read here only to check: the learner never reads it), the estimate's line,
its time, and the learn time with the estimate and at 0; with ``--success`` (experiment 1) the
network's success on the 100 test situations learned at 0 and with the estimate. With
``--scripted M`` (experiment 1) each folder also holds the scripted teacher's demonstrations of the
next M training situations (teacher seed SEED + 100): one folder of two teachers, d = 0 the truth
of the scripted ones.
"""

from __future__ import annotations

import argparse
import time

from ebn_core.learning.learner import Learner

WORLDS = ("exp1", "exp1-scripted", "exp2", "exp2-scripted", "striker", "striker-scripted")
# the goal each of the paper world's experiments learns (experiment 2: the avoidance, ~10 commands
# a demonstration, shorter than the estimator's MIN_STEPS: they take the folder's estimate)
GOALS = {"exp1": "go_to_ball", "exp2": "avoid_obstacle"}


def main() -> None:
    """Run the measurement the command line names."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("world", choices=WORLDS, help="whose demonstrations: a world and its teacher")
    parser.add_argument("n", type=int, help="demonstrations per recording")
    parser.add_argument("seeds", help="recording seeds, comma-separated (0,1,2)")
    parser.add_argument("--success", action="store_true", help="experiment 1: also the test success")
    parser.add_argument(
        "--scripted",
        type=int,
        default=0,
        metavar="M",
        help="experiment 1: add the scripted teacher's demonstrations of the next M situations",
    )
    args = parser.parse_args()
    world, n, success = args.world, args.n, args.success
    seeds = [int(seed) for seed in args.seeds.split(",")]
    teacher = "scripted" if world.endswith("scripted") else "person"
    total = right = 0
    for seed in seeds:
        if world.startswith("exp"):
            from ebn_core.worlds.episode import record_demonstrations

            experiment = world.split("-")[0]
            demonstrations = record_demonstrations(experiment, n, seed, teacher=teacher)
            if args.scripted:
                others = record_demonstrations(experiment, n + args.scripted, seed + 100)
                demonstrations = list(demonstrations) + list(others[n:])
            learner = Learner(GOALS[experiment], reaction="auto", seed=seed)
            zero = Learner(GOALS[experiment], reaction=0, seed=seed)
        else:
            from ebn_core.experiments.striker import Columns
            from ebn_core.experiments.striker import skill as striker_skill
            from ebn_core.worlds.striker.episode import record_striker_demonstrations
            from ebn_core.worlds.striker.percepts import percept_names

            skill = striker_skill("striker")
            columns = Columns(percept_names(False), skill)
            recorded = record_striker_demonstrations(n, seed, 2, teacher=teacher)
            demonstrations = [columns.demonstration(d) for d in recorded]
            learner = Learner(skill.goals, reaction="auto", seed=seed, skill=skill, resources=2)
            zero = Learner(skill.goals, reaction=0, seed=seed, skill=skill, resources=2)
        truth = [int(d.metadata.get("reaction_steps", 0)) for d in demonstrations]
        started = time.perf_counter()
        result = learner.fit(demonstrations)
        with_s = time.perf_counter() - started
        started = time.perf_counter()
        at_zero = zero.fit(demonstrations)
        without_s = time.perf_counter() - started
        reaction = result.stats["reaction"]
        hits = sum(a == b for a, b in zip(reaction.steps, truth, strict=True))
        total += len(truth)
        right += hits
        line = (
            f"{world} n={n} seed={seed}: {hits}/{len(truth)} right; {reaction.summary()}; estimate "
            f"{1000 * result.times['reaction']:.0f} ms; learn {with_s:.2f} s with it, {without_s:.2f} s at 0"
        )
        if success and world.startswith("exp1"):
            from ebn_core.ebn.policy import NetworkPolicy
            from ebn_core.worlds.episode import run_episode
            from ebn_core.worlds.scenarios import situations

            tests = list(situations("exp1", "test", count=100))
            rates = [
                sum(run_episode(s, NetworkPolicy(fit.network), seed=s.index).succeeded for s in tests)
                for fit in (at_zero, result)
            ]
            line += f"; success {rates[0]}/100 as recorded, {rates[1]}/100 with the estimate"
        print(line, flush=True)
    print(f"{world} n={n}: {right}/{total} = {100 * right / total:.1f} % right")


if __name__ == "__main__":
    main()
