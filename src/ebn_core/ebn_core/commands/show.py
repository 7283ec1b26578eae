"""``ebn show NET``: a readable summary of a network file.

Goals (condition, importance, relevance), competence modules (precondition -> action -> effects
with their probabilities, and resources), resources, parameters and the number of links by kind.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import sys
from collections.abc import Iterable

from ebn_core.ebn.links import LINK_KINDS, build_links
from ebn_core.ebn.network import GLOBAL_RESOURCE, Literal, Network, Parameters
from ebn_core.ebn.network_file import NetworkFileError, load_network
from ebn_core.worlds.protocol import PERCEPT_NAMES


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``ebn show``."""
    parser.add_argument("network", metavar="NET", help="network file (YAML)")
    parser.add_argument("--links", action="store_true", help="also list every link (long for big networks)")


def _literals(literals: Iterable[Literal], empty: str) -> str:
    text = " and ".join(str(literal) for literal in literals)
    return text or empty


def _number(value: float) -> str:
    if math.isinf(value):
        return "inf" if value > 0 else "-inf"
    return f"{value:g}"


def summary(network: Network, title: str = "network", *, links: bool = False) -> str:
    """The text ``ebn show`` prints for ``network``."""
    built = build_links(network)
    lines = [
        f"{title}: {len(network.propositions)} propositions, {len(network.goals)} goals, "
        f"{len(network.modules)} competence modules, {len(network.resources)} resources, "
        f"{built.total} links"
    ]
    if network.source:
        lines.append("source: " + ", ".join(f"{key}={value}" for key, value in network.source.items()))
    if network.skill is not None:
        lines.append(f"skill: {network.skill.get('name', '?')} (recorded in the file)")
    if network.skill is not None or network.percept_names != PERCEPT_NAMES:
        lines.append("percepts: " + ", ".join(network.percept_names))
        lines.append("actions: " + ", ".join(network.action_names))

    lines += ["", "Propositions"]
    for proposition in network.propositions:
        membership = proposition.membership
        if membership is None:
            shape = "truth given from outside"
        else:
            points = ", ".join(_number(point) for point in membership.points)
            shape = f"{membership.percept} trapezoid [{points}]"
        note = f"  ({proposition.description})" if proposition.description else ""
        lines.append(f"  {proposition.name}: {shape}{note}")

    lines += ["", "Goals"]
    for goal in network.goals:
        lines.append(
            f"  {goal.name}: condition {_literals(goal.condition, 'true')}; "
            f"importance {_number(goal.importance)}; relevance {_literals(goal.relevance, 'always')}"
        )

    lines += ["", "Competence modules (precondition -> action -> effects (probability))  [resources]"]
    for module in network.modules:
        effects = ", ".join(f"{effect.literal} ({effect.probability:.3g})" for effect in module.effects)
        needs = ", ".join(f"{name} {units}" for name, units in module.resources.items()) or GLOBAL_RESOURCE
        lines.append(
            f"  {module.name}: {_literals(module.precondition, 'always')} -> {module.action} -> "
            f"{effects or 'no effects'}  [{needs}]"
        )

    lines += ["", "Resources"]
    for resource in network.resources:
        lines.append(f"  {resource.name}: capacity {resource.capacity}")
    if any(not module.resources for module in network.modules):
        lines.append(f"  {GLOBAL_RESOURCE}: implicit, unlimited (modules that declare no resource)")
    if not network.resources and all(module.resources for module in network.modules):
        lines.append("  none")

    lines += ["", "Parameters"]
    defaults = Parameters()
    for field in dataclasses.fields(Parameters):
        value = getattr(network.parameters, field.name)
        default = getattr(defaults, field.name)
        mark = "" if value == default else f"  (default {default})"
        lines.append(f"  {field.name}: {value}{mark}")

    lines += ["", "Links"]
    counts = built.counts
    lines.append("  " + ", ".join(f"{kind} {counts[kind]}" for kind in LINK_KINDS) + f"; total {built.total}")
    if links:
        parameters = network.parameters
        for view in built.views(network):
            weight = (parameters.gamma if view.activating else -parameters.delta) * view.probability
            lines.append(
                f"  {view.kind}: {view.start} -> {view.end} via {view.literal} (weight {weight:.3g})"
            )
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    """Print the summary of one network file; 1 when it cannot be loaded."""
    try:
        network = load_network(args.network)
    except NetworkFileError as error:
        print(f"ebn show: {error}", file=sys.stderr)
        return 1
    print(summary(network, args.network, links=args.links))
    return 0
