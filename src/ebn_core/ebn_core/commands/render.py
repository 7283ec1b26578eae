"""``ebn render``: a situation or a recorded demonstration as a top-down PNG (and a GIF).

    ebn render bags/sample/exp1-train-s1000-0000-t1835504127 -o out/demo.png --gif
    ebn render --experiment exp3 --split test --index 4 --obstacles 10 -o out/exp3-4.png
    ebn render --experiment exp6 --index 3 --obstacles 5 --gif      (the striker's MuJoCo world)

A situation is run by the scripted teacher (``--teacher-seed``) unless ``--start-only``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ebn_core.worlds.demonstration import Demonstration, Situation


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``ebn render``."""
    from ebn_core.worlds.registry import set_names

    parser.add_argument("bag", nargs="?", type=Path, help="a demonstration bag (directory or .mcap)")
    parser.add_argument(
        "--experiment",
        choices=set_names(),
        help="draw a situation of any registered world's set instead (exp5-exp7, striker_avoid: the "
        "striker world)",
    )
    parser.add_argument("--split", choices=("train", "test"), default="test", help="the situation's set")
    parser.add_argument("--index", type=int, default=0, help="the situation's index in its set")
    parser.add_argument(
        "--obstacles", type=int, default=None, help="exp3: 6, 8 or 10 obstacles; exp6: 3 or 5"
    )
    parser.add_argument("--seed", type=int, default=None, help="the set's generator seed (default: fixed)")
    parser.add_argument("--noise", type=float, default=0.0, help="exp4, exp7: the noise ratio")
    parser.add_argument("--teacher-seed", type=int, default=1, help="seed of the teacher that runs it")
    parser.add_argument("--resources", type=int, choices=(1, 2), default=1, help="the teacher's resources")
    parser.add_argument("--start-only", action="store_true", help="draw the start, do not run the teacher")
    parser.add_argument(
        "-o", "--out", type=Path, default=None, help="the PNG to write (default out/NAME.png)"
    )
    # A flag, not an option with an optional value: `ebn render --gif BAG` must not read BAG as the GIF.
    parser.add_argument("--gif", action="store_true", help="also write an animation beside the PNG")
    parser.add_argument(
        "--gif-out", type=Path, default=None, metavar="GIF", help="write the animation here (implies --gif)"
    )
    parser.add_argument("--title", default=None, help="the picture's title")


def run(args: argparse.Namespace) -> int:
    """Draw; exit status 0, or 1 with a one-line message on a bad bag or situation."""
    from ebn_core.analysis.render import animate_demonstration, render_demonstration, render_situation
    from ebn_core.io.bags import BagError
    from ebn_core.skills.bag_source import read_demonstration_bag

    if (args.bag is None) == (args.experiment is None):
        print("ebn render: give either a BAG or --experiment (with --split, --index)", file=sys.stderr)
        return 1
    demonstration: Demonstration | None = None
    if args.bag is not None:
        try:
            demonstration = read_demonstration_bag(args.bag)
        except BagError as error:
            print(f"ebn render: {error}", file=sys.stderr)
            return 1
        name = demonstration.situation.name
    else:
        try:
            start, demonstration = _situation(args)
        except ValueError as error:  # the worlds' scenario, world and teacher errors
            print(f"ebn render: {error}", file=sys.stderr)
            return 1
        name = start.name
    out: Path = args.out if args.out is not None else Path("out") / f"{name}.png"
    gif: Path | None = args.gif_out or (out.with_suffix(".gif") if args.gif else None)
    if demonstration is None:
        print(render_situation(start, out, title=args.title))
        if gif is not None:
            print("ebn render: --gif needs an episode; drop --start-only", file=sys.stderr)
            return 1
        return 0
    print(render_demonstration(demonstration, out, title=args.title))
    if gif is not None:
        print(animate_demonstration(demonstration, gif, title=args.title))
    return 0


def _situation(args: argparse.Namespace) -> tuple[Situation, Demonstration | None]:
    """A situation of its world's set and (unless --start-only) the world's teacher's episode from it."""
    from ebn_core.worlds.registry import world_of
    from ebn_core.worlds.teacher import teacher_seed

    world = world_of(args.experiment)
    if args.noise and not world.situation_set(args.experiment).noisy:
        noisy = [s.name for w in (world,) for s in w.situation_sets if s.noisy]
        raise ValueError(
            f"--noise {args.noise:g}: {args.experiment}'s situations have no noise "
            f"(this world's noisy sets: {', '.join(noisy) or 'none'})"
        )
    (start,) = world.situations(
        args.experiment,
        args.split,
        count=args.index + 1,
        start=args.index,
        seed=args.seed,
        obstacles=args.obstacles,
        noise_ratio=args.noise,
    )
    if args.start_only:
        return start, None
    teacher = world.teacher(
        start, seed=teacher_seed(args.teacher_seed, start.index), resources=args.resources
    )
    return start, world.run_episode(start, teacher, resources=args.resources)
