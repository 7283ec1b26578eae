"""``ebn corrections``: corrections while the network runs against fresh demonstrations.

``--world exp3`` (experiment 3, the default) or ``--world striker`` (the MuJoCo striker);
``--driver ebn|tree`` (striker: what drives and is tested, the EBN by default); ``--teacher
scripted|person`` (striker: who teaches, the person teacher answering d steps late);
``--reaction 0|auto|STEPS`` (how the learner pairs the teacher's commands with the percepts).

See :mod:`ebn_core.experiments.corrections` for what is measured. Prints one row per round (both
arms' pooled success with its Wilson interval, the per-seed range, the recorded steps, McNemar's
mid-p on the paired test episodes) and whether corrections reach the fresh demonstrations'
final success with at most half the recorded steps; writes ``summary.json`` and ``rows.json``.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
from pathlib import Path

from ebn_core.learning.corrections import DEFAULT_CORRECTION_WEIGHT


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``ebn corrections``."""
    parser.add_argument(
        "--world", choices=("exp3", "striker"), default="exp3", help="experiment 3 (default) or the striker"
    )
    parser.add_argument(
        "--driver",
        "--behaviour",
        dest="behaviour",
        choices=("ebn", "tree"),
        default="ebn",
        help="striker: what drives and is tested, the learned EBN (default) or its decision tree",
    )
    parser.add_argument(
        "--teacher",
        choices=("scripted", "person"),
        default="scripted",
        help="striker: who gives the base and fresh demonstrations and corrects, the scripted teacher "
        "(default) or the person teacher (PROTOCOL.md: it answers the percepts of d steps before)",
    )
    parser.add_argument(
        "--reaction",
        default="0",
        help="how the learner pairs commands with percepts (ebn learn --reaction): 0 as recorded "
        "(default), auto (estimated), or a number of steps",
    )
    parser.add_argument("--seeds", type=int, default=3, help="training seeds 1..N (default 3)")
    parser.add_argument("--rounds", type=int, default=5, help="rounds of teaching, k = 1..R (default 5)")
    parser.add_argument(
        "--per-round", type=int, default=10, help="training situations per round (default 10)"
    )
    parser.add_argument(
        "--base-go",
        type=int,
        default=5,
        help="go-to-ball (striker: striker) demonstrations of the base (default 5)",
    )
    parser.add_argument(
        "--base-avoid", type=int, default=5, help="avoid-obstacle demonstrations of the base (default 5)"
    )
    parser.add_argument("--tests", type=int, default=100, help="test situations per seed (default 100)")
    parser.add_argument(
        "--obstacles", type=int, choices=(6, 8, 10), default=10, help="obstacles (default 10)"
    )
    parser.add_argument(
        "--weight",
        type=int,
        default=DEFAULT_CORRECTION_WEIGHT,
        help=f"how many times a corrected step counts (default {DEFAULT_CORRECTION_WEIGHT})",
    )
    parser.add_argument(
        "--settle-walks",
        type=int,
        default=None,
        help="the corrector hands back only after this many walks in a row (default: the rule's, 0)",
    )
    parser.add_argument(
        "--out", default="results/corrections", help="output folder (default results/corrections)"
    )
    parser.add_argument("--quick", action="store_true", help="1 seed, 2 rounds of 4, 20 tests (a smoke run)")
    parser.add_argument("--json", action="store_true", help="print the summary as JSON")


def run(args: argparse.Namespace) -> int:
    """Run the study; exit 0 (whatever the verdict), 2 on bad options."""
    from ebn_core.experiments.corrections import (
        FIGURE_FILE,
        StudySettings,
        format_summary,
        plot_summary,
        run_study,
    )
    from ebn_core.teaching.corrector import CorrectionRule, StrikerCorrectionRule

    if args.quick:
        args.seeds, args.rounds, args.per_round, args.tests = 1, 2, 4, 20
    for name in ("seeds", "rounds", "per_round", "tests"):
        if getattr(args, name) < 1:
            print(f"ebn corrections: --{name.replace('_', '-')} must be >= 1", file=sys.stderr)
            return 2
    if args.weight < 1 or args.base_go < 1 or args.base_avoid < 1:
        print("ebn corrections: --weight, --base-go and --base-avoid must be >= 1", file=sys.stderr)
        return 2
    if args.teacher == "person" and args.world != "striker":
        print(
            "ebn corrections: --teacher person is measured in the striker world only (--world striker)",
            file=sys.stderr,
        )
        return 2
    settings = StudySettings(
        seeds=tuple(range(1, args.seeds + 1)),
        rounds=args.rounds,
        per_round=args.per_round,
        base_go=args.base_go,
        base_avoid=args.base_avoid,
        tests=args.tests,
        obstacles=args.obstacles,
        weight=args.weight,
        world=args.world,
        behaviour=args.behaviour,
        teacher=args.teacher,
        reaction=str(args.reaction),
    )
    if args.settle_walks is not None:
        if args.settle_walks < 0:
            print("ebn corrections: --settle-walks must be >= 0", file=sys.stderr)
            return 2
        settings = dataclasses.replace(
            settings,
            rule=CorrectionRule(settle_walks=args.settle_walks),
            striker_rule=StrikerCorrectionRule(settle_walks=args.settle_walks),
        )
    progress = (lambda _: None) if args.json else (lambda line: print(line, file=sys.stderr, flush=True))
    summary = run_study(settings, Path(args.out), progress)
    plot_summary(summary, Path(args.out) / FIGURE_FILE)
    if args.json:
        print(json.dumps(summary, indent=2))
    else:
        print(format_summary(summary))
        print(f"{summary['seconds']:.0f} s; wrote {Path(args.out) / 'summary.json'} and {FIGURE_FILE}")
    return 0
