"""The corrections study's fresh arm learned at once, under several pairings (docs/striker.md).

The base demonstrations and every fresh demonstration of a training seed (8 + 50 with the study's
default sizes), recorded by one teacher, learned with each ``--reaction`` given, and run on the
study's test situations:

    python docs/striker_corrections_fresh.py --seed 3 --teacher person --reactions auto,0,2,3
    python docs/striker_corrections_fresh.py --seed 3 --teacher scripted --reactions 0
"""

from __future__ import annotations

import argparse
from collections import Counter

from ebn_core.experiments.corrections import STRIKER_SKILL, STRIKER_WORLD, StudySettings, study_world
from ebn_core.experiments.failures import classify_failure


def main() -> None:
    """Print one line per pairing: the teacher's own successes, the EBN's, its failure classes."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seed", type=int, default=3)
    parser.add_argument("--teacher", choices=("scripted", "person"), default="person")
    parser.add_argument("--reactions", default="auto,0", help="comma-separated --reaction values")
    parser.add_argument("--base-go", type=int, default=8)
    parser.add_argument("--fresh", type=int, default=50, help="fresh demonstrations (rounds x per round)")
    parser.add_argument("--tests", type=int, default=100)
    args = parser.parse_args()
    for reaction in args.reactions.split(","):
        settings = StudySettings(
            world=STRIKER_WORLD,
            teacher=args.teacher,
            reaction=reaction,
            base_go=args.base_go,
            tests=args.tests,
            seeds=(args.seed,),
        )
        world = study_world(settings)
        base = world.base(args.seed)[STRIKER_SKILL]
        fresh = [world.fresh(situation, args.seed) for situation in world.training(0, args.fresh)]
        learned = world.learn({STRIKER_SKILL: base + fresh}, 1, args.seed)
        episodes = [world.test_episode(learned, situation, args.seed) for situation in world.tests()]
        failures = Counter(classify_failure(e) for e in episodes if not e.succeeded)
        print(
            f"{args.teacher}, reaction {reaction}: the teacher solved {sum(f.succeeded for f in fresh)}/"
            f"{len(fresh)} fresh situations; the EBN from {len(base) + len(fresh)} demonstrations "
            f"{sum(e.succeeded for e in episodes)}/{len(episodes)} ({dict(failures)}; {learned.info})",
            flush=True,
        )


if __name__ == "__main__":
    main()
