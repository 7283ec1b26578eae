"""``ebn combine``: join the networks of two skills into one network file (experiment 3)."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

from ebn_core.ebn.combine import CombineError, combine_networks, parse_importance


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``ebn combine``."""
    parser.add_argument("first", metavar="A.yaml", help="one skill's network file")
    parser.add_argument("second", metavar="B.yaml", help="the other skill's network file")
    parser.add_argument(
        "--importance",
        default="",
        help="static importance per goal, e.g. avoid_obstacle=1.0,go_to_ball=0.6 (default: the files' own)",
    )
    parser.add_argument(
        "-o", "--output", required=True, metavar="BOTH.yaml", help="the network file to write"
    )
    parser.add_argument("--force", action="store_true", help="overwrite an existing output file")
    parser.add_argument("--json", action="store_true", help="print the summary as JSON")


def run(args: argparse.Namespace) -> int:
    """Combine two network files; 0 on success, 1 on an error (nothing written)."""
    from ebn_core.ebn.links import build_links
    from ebn_core.ebn.network_file import NetworkFileError, load_network, save_network

    output = Path(args.output)
    if output.exists() and not args.force:
        print(f"ebn combine: {output} exists; use --force to overwrite it", file=sys.stderr)
        return 1
    try:
        first, second = load_network(args.first), load_network(args.second)
        combined = combine_networks(first, second, importance=parse_importance(args.importance))
    except (NetworkFileError, CombineError) as error:
        print(f"ebn combine: {error}", file=sys.stderr)
        return 1
    output.parent.mkdir(parents=True, exist_ok=True)
    save_network(combined, output)
    summary: dict[str, Any] = {
        "goals": {goal.name: goal.importance for goal in combined.goals},
        "modules": len(combined.modules),
        "propositions": len(combined.propositions),
        "resources": [resource.name for resource in combined.resources],
        "links": build_links(combined).counts,
        "output": str(output),
    }
    if args.json:
        print(json.dumps(summary, indent=2))
    else:
        goals = ", ".join(f"{name} (importance {value:g})" for name, value in summary["goals"].items())
        links = ", ".join(f"{kind} {count}" for kind, count in summary["links"].items())
        print(
            f"combined: goals {goals}; {summary['modules']} modules, {summary['propositions']} propositions"
        )
        print(f"links: {links}")
        print(f"wrote {output}")
    return 0
