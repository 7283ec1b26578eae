"""``ebn record``: the scripted (or the person) teacher's demonstrations as rosbag2 bags, without ROS.

    ebn record --experiment exp1 --n 360 --seed 1          # -> bags/go_to_ball/, where teach records too
    ebn record --experiment exp1 --n 90 --teacher person   # PROTOCOL.md's person teacher: d steps late

Demonstration i is the teacher seeded with ``teacher_seed(seed, i)`` on training situation i, one
bag directory per demonstration, named after the situation and the teacher seed. A name that is
taken gets a numeric suffix: an existing bag is never overwritten. An interrupted recording keeps
every finished bag: Ctrl-C or SIGTERM stops it between two bags. The person teacher
(``--teacher person``) is that scripted teacher answering the percepts of d steps before, d drawn
per demonstration; its bags say ``teacher: person`` and carry d as ``metadata.reaction_steps``
(the truth a reaction estimate is checked against; the learner never reads it).
"""

from __future__ import annotations

import argparse
import signal
import sys
import time
from pathlib import Path
from types import FrameType

from ebn_core.worlds.protocol import EXP2_TRAIN_DEMONSTRATIONS, PERSON_REACTION_STEPS
from ebn_core.worlds.teacher import SCRIPTED_TEACHER, TEACHER_KINDS

RECORDABLE: tuple[str, ...] = ("exp1", "exp2")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``ebn record``."""
    parser.add_argument(
        "--experiment", choices=RECORDABLE, default="exp1", help="training set (default exp1)"
    )
    parser.add_argument(
        "--n",
        type=int,
        default=None,
        help=f"number of demonstrations (default: all, 360 or {EXP2_TRAIN_DEMONSTRATIONS})",
    )
    parser.add_argument("--seed", type=int, default=1, help="the recording's base teacher seed")
    parser.add_argument(
        "--teacher",
        choices=TEACHER_KINDS,
        default=SCRIPTED_TEACHER,
        help="scripted (default), or person: the scripted teacher answering the percepts of d steps "
        f"before, d drawn per demonstration from {{{', '.join(map(str, PERSON_REACTION_STEPS))}}}",
    )
    parser.add_argument(
        "--resources", type=int, choices=(1, 2), default=1, help="2: walk and turn in one step"
    )
    parser.add_argument(
        "--scenario-seed",
        type=int,
        default=None,
        help="generator seed of the training situations (default: the protocol's fixed seed)",
    )
    parser.add_argument(
        "--out",
        type=Path,
        default=None,
        help="output directory (default bags/SKILL/: bags/go_to_ball/ for exp1, where teach records)",
    )
    parser.add_argument("--quiet", action="store_true", help="no progress line")


class _StopRequest:
    """Set by SIGINT/SIGTERM; the loop stops between two bags, so no bag is cut in half."""

    def __init__(self) -> None:
        self.signal: int | None = None

    def __call__(self, signum: int, frame: FrameType | None) -> None:
        del frame
        self.signal = signum


def run(args: argparse.Namespace) -> int:
    """Record the demonstrations; exit status 0, or 1 on a usage error."""
    from ebn_core.io.bags import BagError, demonstration_bag_name, write_demonstration_bag
    from ebn_core.worlds.episode import record_demonstrations
    from ebn_core.worlds.scenarios import DEFAULT_COUNTS, TRAIN, ScenarioError

    total = DEFAULT_COUNTS[(args.experiment, TRAIN)] if args.n is None else args.n
    if total < 1:
        print(f"ebn record: --n must be at least 1, not {total}", file=sys.stderr)
        return 1
    from ebn_core.worlds.scenarios import SKILL_OF

    # bags/<skill>/, where the teach node records (bag_dir/<skill>/): one place for a skill's bags
    out: Path = args.out if args.out is not None else Path("bags") / SKILL_OF[args.experiment]
    if out.exists() and not out.is_dir():
        print(f"ebn record: --out {out} is a file, not a directory", file=sys.stderr)
        return 1
    # Ctrl-C and SIGTERM end the recording after the bag being written: every bag is whole
    stop = _StopRequest()
    previous = {sig: signal.signal(sig, stop) for sig in (signal.SIGINT, signal.SIGTERM)}
    show = not args.quiet
    tty = sys.stderr.isatty()
    start = time.perf_counter()
    written = renamed = successes = 0
    try:
        for index in range(total):
            if stop.signal is not None:
                break
            try:
                (demonstration,) = record_demonstrations(
                    args.experiment,
                    index + 1,
                    args.seed,
                    args.resources,
                    scenario_seed=args.scenario_seed,
                    start=index,
                    teacher=args.teacher,
                )
                path = write_demonstration_bag(demonstration, out, teacher=args.teacher)
            except (ScenarioError, BagError) as error:
                print(f"\nebn record: {error}", file=sys.stderr)
                return 1
            written += 1
            successes += demonstration.succeeded
            renamed += path.name != demonstration_bag_name(demonstration)
            # on a terminal one line that updates; in a log a line per tenth of the work
            if show and (tty or written == total or written % max(1, total // 10) == 0):
                elapsed = time.perf_counter() - start
                print(
                    ("\r" if tty else "") + f"recording {args.experiment}: {written}/{total} demonstrations, "
                    f"{successes} reached the goal, {elapsed:.1f} s",
                    end="" if tty else "\n",
                    file=sys.stderr,
                    flush=True,
                )
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
        if show and tty and written:
            print(file=sys.stderr)
    if stop.signal is not None:
        print(f"ebn record: interrupted; kept the {written} finished bags in {out}/", file=sys.stderr)
        return 130
    print(f"wrote {written} bags to {out}/ ({successes} of {written} demonstrations reached the goal)")
    if renamed:
        print(f"note: {renamed} names were taken, those bags got a numeric suffix (nothing was overwritten)")
    return 0
