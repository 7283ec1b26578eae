"""PROTOCOL.md's calibration of the person teacher, measured with this implementation.

    python docs/person_teacher_calibration.py exp1 --tests 500      # d = 0..4, exp1's test distribution
    python docs/person_teacher_calibration.py striker --tests 100   # d = 0..4, exp5's test situations
    python docs/person_teacher_calibration.py expert --reactions 1,2  # the expert network, d given

The person teacher at a fixed d (the scripted teacher deciding on the percepts of d steps before),
teacher seeds ``teacher_seed(1, i)`` on test situation i; prints success and mean steps (all
episodes, and the successes alone) beside PROTOCOL.md's numbers of an independent implementation.
``expert``: 90 exp1 demonstrations of the person teacher all at one d (teacher seed 2), learned
with the expert discretization and ``reaction`` d given (not estimated), the network on 100 test
situations: whether the expert network's failure with the person teacher is the estimate's.
"""

from __future__ import annotations

import argparse
import time

from ebn_core.worlds.protocol import (
    PROTOCOL_PERSON_TEACHER_EXP1_MEAN_STEPS,
    PROTOCOL_PERSON_TEACHER_EXP1_SUCCESS,
)
from ebn_core.worlds.striker.protocol import PROTOCOL_PERSON_TEACHER_SUCCESS
from ebn_core.worlds.teacher import PERSON_TEACHER, make_teacher, teacher_seed


def main() -> None:
    """Run the calibration of one world and print one line per d."""
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("world", choices=("exp1", "striker", "expert"))
    parser.add_argument("--tests", type=int, default=None, help="test situations (exp1 500, striker 100)")
    parser.add_argument("--reactions", default="0,1,2,3,4", help="the d to measure")
    args = parser.parse_args()
    reactions = [int(d) for d in args.reactions.split(",")]
    start = time.perf_counter()
    for d in reactions:
        if args.world == "expert":
            _expert(d, args.tests or 100)
            continue
        if args.world == "exp1":
            from ebn_core.worlds.episode import run_episode
            from ebn_core.worlds.scenarios import situations

            tests = list(situations("exp1", "test", count=args.tests or 500))
            records = [
                run_episode(
                    s, make_teacher(PERSON_TEACHER, seed=teacher_seed(1, s.index), skill=s.skill, reaction=d)
                )
                for s in tests
            ]
            reference = PROTOCOL_PERSON_TEACHER_EXP1_SUCCESS.get(d)
            steps = PROTOCOL_PERSON_TEACHER_EXP1_MEAN_STEPS.get(d)
        else:
            from ebn_core.worlds.striker.episode import run_striker_episode
            from ebn_core.worlds.striker.scenarios import TEST, striker_situations
            from ebn_core.worlds.striker.teacher import make_striker_teacher

            tests = striker_situations(TEST, count=args.tests or 100, obstacles=0, experiment="exp5")
            records = [
                run_striker_episode(
                    s,
                    make_striker_teacher(
                        PERSON_TEACHER, seed=teacher_seed(1, s.index), skill=s.skill, reaction=d
                    ),
                )
                for s in tests
            ]
            reference, steps = PROTOCOL_PERSON_TEACHER_SUCCESS.get(d), None
        successes = [r for r in records if r.succeeded]
        protocol = "" if reference is None else f"; PROTOCOL.md {100 * reference:.1f} %"
        protocol += "" if steps is None else f", {steps:.0f} steps"
        rate = 100 * len(successes) / len(records)
        print(
            f"{args.world} d = {d}: {len(successes)}/{len(records)} = {rate:.1f} %, "
            f"mean steps {sum(r.steps for r in records) / len(records):.1f} "
            f"(successes {sum(r.steps for r in successes) / max(1, len(successes)):.1f}){protocol}",
            flush=True,
        )
    print(f"({time.perf_counter() - start:.0f} s)")


def _expert(d: int, count: int) -> None:
    from ebn_core.ebn.policy import NetworkPolicy
    from ebn_core.learning.learner import Learner
    from ebn_core.worlds.episode import run_episode
    from ebn_core.worlds.scenarios import TRAIN, situations

    demonstrations = [
        run_episode(s, make_teacher(PERSON_TEACHER, seed=teacher_seed(2, s.index), skill=s.skill, reaction=d))
        for s in situations("exp1", TRAIN, count=90)
    ]
    result = Learner(goals="go_to_ball", discretization="expert", seed=2, reaction=d).fit(demonstrations)
    tests = list(situations("exp1", "test", count=count))
    successes = sum(run_episode(s, NetworkPolicy(result.network)).succeeded for s in tests)
    walk = [m.precondition[0].proposition for m in result.network.modules if m.action == "walk"]
    print(f"expert network, 90 demonstrations at d = {d}, --reaction {d}: {successes}/{count}; walk: {walk}")


if __name__ == "__main__":
    main()
