"""The ``ebn experiment exp1|exp2|exp3|exp4|all`` subcommands (wired into ``commands/experiment.py``)."""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from ebn_core.experiments.plan import EXPERIMENTS, PlanError, Settings
from ebn_core.worlds.protocol import MIN_TRAINING_SEEDS, TEST_SITUATIONS, TEST_SITUATIONS_EXTENDED

CHOICES = (*EXPERIMENTS, "all")
QUICK_TESTS = 10


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of one experiment subcommand."""
    parser.add_argument(
        "--seeds",
        type=int,
        default=MIN_TRAINING_SEEDS,
        help=f"training sets (teacher seeds 1..N) per point (default {MIN_TRAINING_SEEDS})",
    )
    parser.add_argument(
        "--tests",
        type=int,
        default=None,
        help=f"test situations per set: {TEST_SITUATIONS} (the paper's) or "
        f"{TEST_SITUATIONS_EXTENDED} (extended); experiment 3 always has 300 "
        f"(default {TEST_SITUATIONS}; {QUICK_TESTS} with --quick)",
    )
    parser.add_argument(
        "--jobs",
        type=int,
        default=None,
        help="worker processes (default: the number of cores); results do not depend on it",
    )
    parser.add_argument(
        "--out",
        type=Path,
        default=Path("results"),
        help="results folder; each experiment writes its own subfolder (default results/)",
    )
    parser.add_argument(
        "--quick",
        action="store_true",
        help="tiny sizes and few tests: a smoke run of the whole pipeline in seconds",
    )
    parser.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")


def run(experiment: str, args: argparse.Namespace) -> int:
    """Run ``experiment`` (or ``all``) with the parsed options; print where the results went."""
    from ebn_core.experiments.runner import ExperimentError, run_experiments

    if args.seeds < 1:
        print(f"ebn experiment: --seeds must be at least 1, not {args.seeds}", file=sys.stderr)
        return 2
    tests = args.tests if args.tests is not None else (QUICK_TESTS if args.quick else TEST_SITUATIONS)
    if tests < 1:
        print(f"ebn experiment: --tests must be at least 1, not {tests}", file=sys.stderr)
        return 2
    if args.seeds < MIN_TRAINING_SEEDS and not args.quick:
        print(
            f"ebn experiment: note: the protocol asks for at least {MIN_TRAINING_SEEDS} training seeds",
            file=sys.stderr,
        )
    settings = Settings(seeds=args.seeds, tests=tests, quick=args.quick)
    processes = args.jobs if args.jobs is not None else (os.cpu_count() or 1)
    try:
        quick = " --quick" if args.quick else ""
        line = f"ebn experiment {experiment} --seeds {args.seeds} --tests {tests}{quick} --out {args.out}"
        summaries = run_experiments(
            [experiment],
            settings,
            args.out,
            processes=max(1, processes),
            progress=not args.no_progress,
            command=line,
        )
    except (ExperimentError, PlanError) as error:
        print(f"ebn experiment: {error}", file=sys.stderr)
        return 1
    for name, summary in summaries.items():
        elapsed = summary["metadata"]["elapsed_s"]
        print(f"{name}: {len(summary['points'])} points -> {args.out / name}/ ({elapsed:.0f} s for the run)")
    print(f"next: ebn report {args.out}")
    return 0


def standalone_main(argv: list[str] | None = None) -> int:
    """``python -m ebn_core.experiments.command exp1 ...`` (before the ``ebn`` wiring exists)."""
    parser = argparse.ArgumentParser(prog="ebn experiment")
    parser.add_argument("experiment", choices=CHOICES)
    add_arguments(parser)
    args = parser.parse_args(argv)
    return run(args.experiment, args)


if __name__ == "__main__":
    sys.exit(standalone_main())
