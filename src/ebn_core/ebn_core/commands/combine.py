"""``ebn combine``: join the networks of two skills into one network file (experiment 3)."""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
from pathlib import Path
from typing import Any

import yaml

from ebn_core.ebn.combine import CombineError, combine_networks, parse_importance, tune_network
from ebn_core.ebn.network import Network
from ebn_core.io.yaml_files import read_yaml
from ebn_core.skills.model import SkillError

_SHIPPED_TUNINGS = Path(__file__).resolve().parents[1] / "data" / "combine"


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
        "--tuning",
        metavar="FILE",
        help=(
            "goal propositions, relevance conditions and parameters Pi to add (YAML); 'exp3' names the"
            " shipped file of experiment 3's variant 'relevance + beta 0.8'"
        ),
    )
    parser.add_argument(
        "--relevance",
        action="append",
        default=[],
        metavar="GOAL=LITERAL[,LITERAL]",
        help="add literals to a goal's relevance condition, e.g. go_to_ball='not obstacle_near' (repeatable)",
    )
    parser.add_argument(
        "--parameters", default="", metavar="NAME=VALUE,...", help="parameters Pi, e.g. beta=0.8,theta=0.6"
    )
    parser.add_argument(
        "-o", "--output", required=True, metavar="BOTH.yaml", help="the network file to write"
    )
    parser.add_argument("--force", action="store_true", help="overwrite an existing output file")
    parser.add_argument("--json", action="store_true", help="print the summary as JSON")


def _tuning_path(name: str) -> Path:
    path = Path(name)
    shipped = _SHIPPED_TUNINGS / f"{name}.yaml"
    return shipped if not path.exists() and shipped.is_file() else path


def _command_line_tuning(args: argparse.Namespace) -> dict[str, Any]:
    tuning: dict[str, Any] = {}
    for item in args.relevance:
        goal, separator, literals = item.partition("=")
        if not separator or not goal.strip():
            raise CombineError(f"--relevance {item!r} must look like goal=literal[,literal]")
        tuning.setdefault("relevance", {}).setdefault(goal.strip(), []).extend(
            part.strip() for part in literals.split(",") if part.strip()
        )
    if args.parameters:
        parameters: dict[str, Any] = {}
        for part in filter(None, (piece.strip() for piece in args.parameters.split(","))):
            name, separator, value = part.partition("=")
            if not separator:
                raise CombineError(f"--parameters entry {part!r} must look like name=value")
            parameters[name.strip()] = yaml.safe_load(value)
        tuning["parameters"] = parameters
    return tuning


def _with_skills(combined: Network, first: Network, second: Network) -> Network:
    """The combined network records the union of its parts' skills (when both have one)."""
    if first.skill is None or second.skill is None:
        return combined
    from ebn_core.skills.combine import combine_skill_documents
    from ebn_core.skills.skill_file import skill_from_dict

    skill = combine_skill_documents(first.skill, second.skill, "combined skill")
    # the network reads its percepts in the order the joined skill forms them (read ones, then
    # derived ones), or a derived percept of the first skill would sit in another's column
    order = skill_from_dict(skill, "combined skill").percept_names
    if sorted(order) != sorted(combined.percept_names):
        raise SkillError(
            f"combined skill: perceives {', '.join(order)}, the networks {', '.join(combined.percept_names)}"
        )
    return dataclasses.replace(combined, skill=skill, percept_names=order)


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
        combined = _with_skills(combined, first, second)
        if args.tuning:
            path = _tuning_path(args.tuning)
            combined = tune_network(combined, read_yaml(path, CombineError), str(path))
        command_line = _command_line_tuning(args)
        if command_line:
            combined = tune_network(combined, command_line, "command line")
    except (NetworkFileError, CombineError, SkillError) as error:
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
