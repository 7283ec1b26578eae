"""``ebn record``: any registered world's teacher demonstrations as rosbag2 bags, without ROS.

    ebn record --experiment exp1 --n 360 --seed 1          # -> bags/go_to_ball/, where teach records too
    ebn record --experiment exp1 --n 90 --teacher person   # PROTOCOL.md's person teacher: d steps late
    ebn record --experiment exp5 --n 240                   # the striker's training set -> bags/striker/
    ebn record --experiment exp6 --n 60                    # -> bags/striker/ and bags/striker_avoid/
    ebn record --experiment exp5 --n 30 --skill my_striker.yaml   # -> bags/my_striker/, read back with it

An experiment's training sets are its world's (:mod:`ebn_core.worlds.registry`: a set's
``training_sets``; exp3 learns from exp1's and exp2's, exp6 from the striker's and its avoidance
skill's); each goes to ``bags/<skill>/``, where the teach node records it (with ``--out`` and one
set: OUT/, with several: OUT/<skill>/). The bags are the teach node's in form: each step as the
sim node publishes it (the striker's /goal and /sim/ball_truth too), one bag per demonstration
(:mod:`ebn_core.io.world_bags`).

Demonstration i is the teacher seeded with ``teacher_seed(seed, i)`` on training situation i, one
bag directory per demonstration, named after the situation and the teacher seed. A name that is
taken gets a numeric suffix: an existing bag is never overwritten. An interrupted recording keeps
every finished bag: Ctrl-C or SIGTERM stops it between two bags. The person teacher
(``--teacher person``) is that scripted teacher answering the percepts of d steps before, d drawn
per demonstration; its bags say ``teacher: person`` and carry d as ``metadata.reaction_steps``
(the truth a reaction estimate is checked against; the learner never reads it).

``--skill FILE`` records for any skill whose topics the world publishes (a skill file extending a
shipped one, with other percepts, filters or goals): the bags are labelled with the skill's name
and go to ``bags/<its name>/``, and each is read back through the skill as ``ebn learn --skill
FILE`` will read it; a skill that cannot read what the world publishes stops the recording with
one line (status 2), before a bag it cannot read is kept.
"""

from __future__ import annotations

import argparse
import signal
import sys
import time
from pathlib import Path
from types import FrameType
from typing import TYPE_CHECKING

from ebn_core.worlds.protocol import PERSON_REACTION_STEPS
from ebn_core.worlds.striker.protocol import PERSON_REACTION_STEPS as STRIKER_REACTION_STEPS
from ebn_core.worlds.teacher import SCRIPTED_TEACHER, TEACHER_KINDS

if TYPE_CHECKING:
    from ebn_core.skills.model import Skill
    from ebn_core.worlds.registry import World


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``ebn record``."""
    from ebn_core.worlds.registry import registered

    recordable = [name for world in registered() for name in world.recordable]
    sizes = ", ".join(
        f"{chosen.name} {chosen.training_count}"
        for world in registered()
        for chosen in world.situation_sets
        if chosen.training_count
    )
    parser.add_argument(
        "--experiment",
        choices=recordable,
        default="exp1",
        help="whose training sets (default exp1; any registered world's experiment or set)",
    )
    parser.add_argument(
        "--n",
        type=int,
        default=None,
        help=f"demonstrations per training set (default: all of it: {sizes})",
    )
    parser.add_argument("--seed", type=int, default=1, help="the recording's base teacher seed")
    parser.add_argument(
        "--teacher",
        choices=TEACHER_KINDS,
        default=SCRIPTED_TEACHER,
        help="scripted (default), or person: the scripted teacher answering the percepts of d steps "
        f"before, d drawn per demonstration from {{{', '.join(map(str, PERSON_REACTION_STEPS))}}} "
        f"(the paper's world; the striker's {{{', '.join(map(str, STRIKER_REACTION_STEPS))}}})",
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
        help="output directory (default bags/SKILL/: bags/go_to_ball/ for exp1, where teach records; "
        "with several training sets OUT/SKILL/)",
    )
    parser.add_argument(
        "--skill",
        default=None,
        metavar="FILE",
        help="record for this skill file (or shipped skill): bags labelled with its name, in "
        "bags/<its name>/, each read back through it (its topics must be what the world publishes); "
        "one training set only",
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
    """Record the demonstrations; exit status 0, 2 on bad input (one line, nothing written), 1 when a
    bag cannot be written."""
    from ebn_core.worlds.registry import world_of

    world = world_of(args.experiment)
    if args.teacher not in world.teacher_kinds:
        print(
            f"ebn record: --teacher {args.teacher}: the {world.name} world's teachers are "
            f"{', '.join(world.teacher_kinds)}",
            file=sys.stderr,
        )
        return 2
    sets = [world.situation_set(name) for name in world.situation_set(args.experiment).training_sets]
    if args.n is not None and args.n < 1:
        print(f"ebn record: --n must be at least 1, not {args.n}", file=sys.stderr)
        return 2
    skill: Skill | None = None
    if args.skill is not None:
        from ebn_core.skills.model import SkillError
        from ebn_core.skills.skill_file import load_skill

        if len(sets) != 1:
            names = ", ".join(chosen.name for chosen in sets)
            print(
                f"ebn record: --skill: {args.experiment} records {len(sets)} training sets ({names}); "
                "name one of them",
                file=sys.stderr,
            )
            return 2
        try:
            skill = load_skill(args.skill)
        except SkillError as error:
            print(f"ebn record: {error}", file=sys.stderr)
            return 2
    for chosen in sets:
        # bags/<skill>/, where the teach node records (bag_dir/<skill>/): one place for a skill's bags
        if args.out is None:
            out = Path("bags") / (chosen.skill if skill is None else skill.name)
        else:
            out = args.out if len(sets) == 1 else args.out / chosen.skill
        if out.exists() and not out.is_dir():
            print(f"ebn record: --out {out} is a file, not a directory", file=sys.stderr)
            return 2
        total = chosen.training_count if args.n is None else args.n
        status = _record_set(world, chosen.name, total, out, args, skill)
        if status:
            return status
    return 0


def _record_set(
    world: World, name: str, total: int, out: Path, args: argparse.Namespace, skill: Skill | None
) -> int:
    """Record ``total`` demonstrations of set ``name``'s training situations into ``out`` (read
    back through ``skill``, when one is given)."""
    import shutil

    from ebn_core.io.bags import BagError, demonstration_bag_name
    from ebn_core.io.world_bags import write_world_bag
    from ebn_core.skills.bag_source import read_demonstration_bag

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
                (demonstration,) = world.record(
                    name,
                    index + 1,
                    args.seed,
                    args.resources,
                    start=index,
                    scenario_seed=args.scenario_seed,
                    teacher=args.teacher,
                )
                path = write_world_bag(
                    world,
                    demonstration,
                    out,
                    teacher=args.teacher,
                    skill=None if skill is None else skill.name,
                )
            except BagError as error:  # a bag not written
                print(f"\nebn record: {error}", file=sys.stderr)
                return 1
            except ValueError as error:  # the worlds' scenario errors: bad input (--scenario-seed ...)
                print(f"\nebn record: {error}", file=sys.stderr)
                return 2
            if skill is not None:
                try:
                    read_demonstration_bag(path, skill)
                except BagError as error:  # the skill cannot read what this world publishes
                    shutil.rmtree(path, ignore_errors=True)
                    print(
                        f"\nebn record: --skill {args.skill}: cannot read what the {world.name} world "
                        f"publishes ({error}); kept the {written} bags before in {out}/",
                        file=sys.stderr,
                    )
                    return 2
            written += 1
            successes += demonstration.succeeded
            renamed += path.name != demonstration_bag_name(demonstration)
            # on a terminal one line that updates; in a log a line per tenth of the work
            if show and (tty or written == total or written % max(1, total // 10) == 0):
                elapsed = time.perf_counter() - start
                print(
                    ("\r" if tty else "") + f"recording {name}: {written}/{total} demonstrations, "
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
