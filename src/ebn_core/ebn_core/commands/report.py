"""``ebn report RESULTS``: write docs/results.md and its figures from ``ebn experiment``'s results."""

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


def run(args: argparse.Namespace) -> int:
    """Write the report; 0 on success, 1 when the results cannot be read."""
    from ebn_core.report import ReportError, write_report

    figures = args.figures if args.figures is not None else args.output.parent / "figures"
    try:
        path = write_report(args.results, args.output, figures)
    except ReportError as error:
        print(f"ebn report: {error}", file=sys.stderr)
        return 1
    print(f"wrote {path} and its figures in {figures}")
    return 0
