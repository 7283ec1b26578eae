"""``ebn evaluate``: the success of an executor run against the sim, written beside the network.

    ebn evaluate runs/go_to_ball-test.jsonl --network networks/go_to_ball.yaml

reads the sim's ``results_file``, prints the success rate with its 95 % Wilson interval and the
other outcomes, and writes ``networks/go_to_ball.evaluation.json``. Exit 0, or 1 when the file
cannot be read.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``ebn evaluate``."""
    parser.add_argument(
        "results", metavar="RESULTS.jsonl", help="the sim's results_file (one JSON line per episode)"
    )
    parser.add_argument("--network", metavar="NET.yaml", help="write NET.evaluation.json beside this network")
    parser.add_argument("--json", action="store_true", help="print the evaluation as JSON")


def run(args: argparse.Namespace) -> int:
    """Print (and write) the evaluation."""
    from ebn_core.analysis.evaluation import EvaluationError, evaluate_results, write_evaluation

    try:
        evaluation = evaluate_results(args.results)
    except EvaluationError as error:
        print(f"ebn evaluate: {error}", file=sys.stderr)
        return 1
    written = None
    if args.network:
        if not Path(args.network).exists():
            print(f"ebn evaluate: {args.network}: no such network file", file=sys.stderr)
            return 1
        written = write_evaluation(evaluation, args.network)
    if args.json:
        print(json.dumps(evaluation.to_dict(), indent=2))
    else:
        print(evaluation.text())
        if written is not None:
            print(f"wrote {written}")
    return 0
