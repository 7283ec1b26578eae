"""``ebn experiment``: the protocol's experiments, or the scripted teacher alone.

    ebn experiment exp1|...|exp7|all [--seeds 3] [--tests 100|500] [--jobs N | --cluster ADDRESS]
                   [--out results/] [--quick] [--teacher scripted|person] [--reaction 0|auto]
    ebn experiment teacher [--tests 100|500] [--quick] [--seed N] [--no-walker] [--json]

Every registered world's experiments (:mod:`ebn_core.worlds.registry`: ``exp1`` .. ``exp4`` the
paper's, ``exp5`` .. ``exp7`` the striker's) learn from the teacher, execute and write one results
folder each (:mod:`ebn_core.experiments`); ``all`` runs them in one pool of processes. ``teacher`` prints the
scripted teacher's own success on every test set (:mod:`ebn_core.experiments.reference`), the
reference the learned behaviours are compared with.

``--teacher person`` teaches with PROTOCOL.md's person teacher (the scripted teacher answering d
steps late); ``--reaction`` is the learner's option (``0``: each command paired with its own step,
``auto``: the reaction estimated). Either one other than the default runs the person teacher's
comparison plan only (exp1 at 90 and 360, exp3's combined network, exp5 at 240:
:data:`ebn_core.experiments.plan.PERSON_PLAN`), on the scripted teacher's situations and seeds.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from collections.abc import Callable
from dataclasses import asdict
from functools import partial
from pathlib import Path

from ebn_core.experiments.plan import PlanError, Settings
from ebn_core.worlds.protocol import MIN_TRAINING_SEEDS, TEST_SITUATIONS, TEST_SITUATIONS_EXTENDED
from ebn_core.worlds.teacher import SCRIPTED_TEACHER, TEACHER_KINDS

QUICK_TESTS = 10


def _add_protocol_arguments(parser: argparse.ArgumentParser) -> None:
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
    parser.add_argument(
        "--cluster",
        metavar="ADDRESS",
        default=None,
        help="run the tasks on the Dask scheduler at ADDRESS (tcp://host:8786) instead of local "
        "processes; same results row for row (needs Dask's distributed on every worker)",
    )
    parser.add_argument(
        "--teacher",
        choices=TEACHER_KINDS,
        default=SCRIPTED_TEACHER,
        help="who teaches: scripted (default) or person (the scripted teacher answering the percepts "
        "of d steps before; runs the person plan only)",
    )
    parser.add_argument(
        "--reaction",
        default="0",
        help="the learner's reaction option: 0 (default: each command with its own step) or auto "
        "(estimated per demonstration; runs the person plan only)",
    )
    parser.add_argument(
        "--plan",
        choices=("protocol", "person"),
        default="protocol",
        help="person: the person teacher's comparison plan only (implied by --teacher person or a "
        "--reaction other than 0), e.g. for the scripted teacher's rows at --reaction 0",
    )
    parser.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")


def _run_protocol(experiment: str, args: argparse.Namespace) -> int:
    """Run ``experiment`` (or ``all``) with the parsed options; print where the results went."""
    from ebn_core.experiments.cluster import ClusterError
    from ebn_core.experiments.runner import InterruptedRunError, run_experiments
    from ebn_core.experiments.trials import ExperimentError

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
    from ebn_core.learning.reaction import MAX_GIVEN_STEPS

    reaction = str(args.reaction).strip()
    if reaction not in ("0", "auto") and not _is_steps(reaction, MAX_GIVEN_STEPS):
        print(
            f"ebn experiment: --reaction must be 0, auto or a number of steps 0..{MAX_GIVEN_STEPS}, "
            f"not {args.reaction!r}",
            file=sys.stderr,
        )
        return 2
    settings = Settings(
        seeds=args.seeds,
        tests=tests,
        quick=args.quick,
        teacher=args.teacher,
        reaction=reaction,
        plan=args.plan,
    )
    processes = args.jobs if args.jobs is not None else (os.cpu_count() or 1)
    quick = " --quick" if args.quick else ""
    on = f" --cluster {args.cluster}" if args.cluster else ""
    teaching = ""
    if settings.person_plan:
        teaching = f" --teacher {settings.teacher} --reaction {settings.reaction} --plan person"
    options = f"--seeds {args.seeds} --tests {tests}{quick}{on}{teaching}"
    line = f"ebn experiment {experiment} {options} --out {args.out}"
    try:
        summaries = run_experiments(
            [experiment],
            settings,
            args.out,
            processes=max(1, processes),
            progress=not args.no_progress,
            command=line,
            cluster=args.cluster,
        )
    except (ExperimentError, PlanError, ClusterError) as error:
        print(f"ebn experiment: {error}", file=sys.stderr)
        return 1
    except InterruptedRunError as stop:
        kept = ", ".join(f"{args.out / name}/" for name in stop.summaries) or "nothing had finished"
        print(
            f"ebn experiment: interrupted by {stop.signal_name} after {stop.finished} of {stop.total} jobs;"
            f" kept: {kept}",
            file=sys.stderr,
        )
        return 130 if stop.signal_name == "SIGINT" else 143
    for name, summary in summaries.items():
        elapsed = summary["metadata"]["elapsed_s"]
        print(f"{name}: {len(summary['points'])} points -> {args.out / name}/ ({elapsed:.0f} s for the run)")
    # The report of these results goes beside them: the default output is the shipped docs/results.md.
    print(f"next: ebn report {args.out} -o {args.out / 'results.md'}")
    return 0


def _is_steps(text: str, largest: int) -> bool:
    return text.isdigit() and int(text) <= largest


def _add_teacher_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--tests",
        type=int,
        choices=(TEST_SITUATIONS, TEST_SITUATIONS_EXTENDED),
        default=None,
        help="test situations of exp1 and exp2 (the paper's 100 or the extended 500; exp3 runs "
        f"300 or 500); default {TEST_SITUATIONS}",
    )
    parser.add_argument(
        "--quick",
        action="store_true",
        help=f"{QUICK_TESTS} test situations per set (exp3 included): a smoke run in seconds",
    )
    parser.add_argument("--seed", type=int, default=1, help="base teacher seed")
    parser.add_argument("--no-walker", action="store_true", help="skip the straight walker on exp3")
    parser.add_argument("--json", action="store_true", help="print the rows as JSON")


def _run_teacher(args: argparse.Namespace) -> int:
    from ebn_core.experiments.reference import format_reference, teacher_reference

    start = time.perf_counter()
    if args.tests is not None:
        tests, exp3_tests = args.tests, None
    elif args.quick:
        tests, exp3_tests = QUICK_TESTS, QUICK_TESTS
    else:
        tests, exp3_tests = TEST_SITUATIONS, None
    rows = teacher_reference(tests, args.seed, walker=not args.no_walker, exp3_tests=exp3_tests)
    if args.json:
        print(json.dumps([asdict(row) for row in rows], indent=2))
    else:
        print(f"The scripted teacher's success (base seed {args.seed}); 'steps' = mean steps of successes")
        print(format_reference(rows))
        print(f"({time.perf_counter() - start:.1f} s)", file=sys.stderr)
    return 0


Subcommand = tuple[str, Callable[[argparse.ArgumentParser], None], Callable[[argparse.Namespace], int]]


def _subcommands() -> dict[str, Subcommand]:
    """sub-command -> (help, add_arguments, run): the teacher, every registered world's experiments
    (their help is their situation set's description), and ``all``."""
    from ebn_core.worlds.registry import registered

    found: dict[str, Subcommand] = {
        "teacher": ("the scripted teacher's success on every test set", _add_teacher_arguments, _run_teacher)
    }
    for world in registered():
        for chosen in world.situation_sets:
            if chosen.experiment:
                run_it = partial(_run_protocol, chosen.name)
                found[chosen.name] = (chosen.description, _add_protocol_arguments, run_it)
    every = "every experiment, in one pool of processes"
    found["all"] = (every, _add_protocol_arguments, partial(_run_protocol, "all"))
    return found


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """One sub-parser per experiment (and one for the teacher alone)."""
    sub = parser.add_subparsers(dest="experiment", metavar="EXPERIMENT", required=True)
    for name, (help_text, add, _run) in _subcommands().items():
        add(sub.add_parser(name, help=help_text, description=help_text))


def run(args: argparse.Namespace) -> int:
    """Run the chosen experiment."""
    return _subcommands()[args.experiment][2](args)
