"""``ebn report RESULTS``: write docs/results.md and its figures from ``ebn experiment``'s results.

The default output is the shipped report, so an existing report or figures folder is kept unless
``--force`` is given (``-o`` and ``--figures`` write elsewhere).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``ebn report``."""
    parser.add_argument(
        "results",
        nargs="?",
        default="results",
        type=Path,
        help="the folder 'ebn experiment --out' wrote (default: results)",
    )
    parser.add_argument(
        "-o",
        "--output",
        type=Path,
        default=Path("docs/results.md"),
        help="the markdown report to write (default: docs/results.md)",
    )
    parser.add_argument(
        "--figures",
        type=Path,
        default=None,
        help="where the PNG figures go (default: figures/ beside the report)",
    )
    parser.add_argument(
        "--person",
        type=Path,
        default=None,
        help="the folder of the person teacher's four runs (scripted-reaction0, scripted-auto, "
        "person-reaction0, person-auto): their section, every experiment they hold",
    )
    parser.add_argument("--force", action="store_true", help="overwrite an existing report and its figures")


def run(args: argparse.Namespace) -> int:
    """Write the report; 0 on success, 1 when the results cannot be read or the report exists."""
    from ebn_core.report import ReportError, write_report

    figures = args.figures if args.figures is not None else args.output.parent / "figures"
    existing = [str(path) for path in (args.output, figures) if _holds_something(path)]
    if existing and not args.force:
        print(
            f"ebn report: {' and '.join(existing)} exist; "
            "--force overwrites them, -o/--figures write elsewhere",
            file=sys.stderr,
        )
        return 1
    try:
        path = write_report(args.results, args.output, figures, person=args.person)
    except ReportError as error:
        print(f"ebn report: {error}", file=sys.stderr)
        return 1
    print(f"wrote {path} and its figures in {figures}")
    return 0


def _holds_something(path: Path) -> bool:
    """A file, or a folder that is not empty: what writing the report there would overwrite."""
    return path.is_file() or (path.is_dir() and any(path.iterdir()))
