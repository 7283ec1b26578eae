"""Joining the networks of two skills into one (paper section 4, experiment 3).

Extended Behavior Networks are built to pursue several goals: the combined network has one
vocabulary (the union of both networks' propositions), both networks' goals (with the importance
the user gives each), all competence modules and the union of the resources. Links are never
stored: they are rebuilt from the structure (:func:`ebn_core.ebn.links.build_links`), so a module of
one skill links to the other skill's goal exactly when one of its effects is a literal of it.

Names: module names are prefixed with their network's skill (its first goal's name), e.g.
``go_to_ball.walk_1``, so both skills' ``walk_1`` survive. A proposition that both networks
define identically is shared; one that both name but define differently (two discretizations of
the same percept) is kept twice, the second network's copy suffixed with ``@<skill>``.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import replace

from ebn_core.ebn.links import build_links
from ebn_core.ebn.network import CompetenceModule, Effect, Goal, Literal, Network, Proposition, Resource


class CombineError(ValueError):
    """Two networks that cannot be joined, or an importance for a goal that does not exist."""


def _skill(network: Network, fallback: str) -> str:
    return network.goals[0].name if network.goals else fallback


def _renamed(literal: Literal, names: Mapping[str, str]) -> Literal:
    return Literal(names.get(literal.proposition, literal.proposition), literal.negated)


def combine_networks(
    first: Network, second: Network, *, importance: Mapping[str, float] | None = None
) -> Network:
    """One network pursuing the goals of both (experiment 3: avoid obstacle 1.0, go to ball 0.6).

    Args:
        first: one skill's network; its parameters Pi are the combined network's.
        second: the other skill's network.
        importance: goal name -> static importance i in [0, 1], overriding the networks' own.

    Raises:
        CombineError: both networks have a goal of one name, a resource of one name with two
            capacities, or ``importance`` names a goal neither has or a value outside [0, 1].
    """
    importance = dict(importance or {})
    first_skill, second_skill = _skill(first, "first"), _skill(second, "second")
    if first_skill == second_skill:
        second_skill = f"{second_skill}_2"
    propositions: dict[str, Proposition] = {p.name: p for p in first.propositions}
    second_names: dict[str, str] = {}
    for proposition in second.propositions:
        existing = propositions.get(proposition.name)
        if existing is None or existing == proposition:
            propositions[proposition.name] = proposition
            continue
        new_name = f"{proposition.name}@{second_skill}"
        second_names[proposition.name] = new_name
        propositions[new_name] = replace(proposition, name=new_name)
    goals: list[Goal] = list(first.goals)
    for goal in second.goals:
        if any(other.name == goal.name for other in goals):
            raise CombineError(f"both networks have a goal named {goal.name!r}")
        goals.append(
            Goal(
                goal.name,
                tuple(_renamed(literal, second_names) for literal in goal.condition),
                goal.importance,
                tuple(_renamed(literal, second_names) for literal in goal.relevance),
            )
        )
    unknown = sorted(set(importance) - {goal.name for goal in goals})
    if unknown:
        known = ", ".join(goal.name for goal in goals)
        raise CombineError(f"importance for unknown goal(s) {', '.join(unknown)}; the goals are {known}")
    for name, value in importance.items():
        if not 0.0 <= float(value) <= 1.0:
            raise CombineError(f"importance of {name} must lie in [0, 1], not {value}")
    goals = [replace(goal, importance=float(importance.get(goal.name, goal.importance))) for goal in goals]
    resources: dict[str, Resource] = {}
    for resource in (*first.resources, *second.resources):
        existing_resource = resources.get(resource.name)
        if existing_resource is not None and existing_resource.capacity != resource.capacity:
            raise CombineError(
                f"resource {resource.name!r} has capacity {existing_resource.capacity} in one network "
                f"and {resource.capacity} in the other"
            )
        resources[resource.name] = resource
    modules: list[CompetenceModule] = []
    for skill, network, names in ((first_skill, first, {}), (second_skill, second, second_names)):
        for module in network.modules:
            modules.append(
                CompetenceModule(
                    f"{skill}.{module.name}",
                    tuple(_renamed(literal, names) for literal in module.precondition),
                    module.action,
                    tuple(Effect(_renamed(e.literal, names), e.probability) for e in module.effects),
                    dict(module.resources),
                )
            )
    combined = Network(
        tuple(propositions.values()),
        tuple(goals),
        tuple(modules),
        tuple(resources.values()),
        first.parameters,
        {
            "combined": [dict(first.source), dict(second.source)],
            "importance": {goal.name: goal.importance for goal in goals},
            # what the first part's actions need, for the tuning ``resources: first``
            "first_resources": {resource.name: resource.capacity for resource in first.resources},
            "first_needs": {module.action: dict(module.resources) for module in first.modules},
        },
        # the union of both skills' percepts and actions (the paper's two skills share all of them)
        (*first.percept_names, *(n for n in second.percept_names if n not in first.percept_names)),
        (*first.action_names, *(n for n in second.action_names if n not in first.action_names)),
    )
    build_links(combined)  # validates every name; the engine rebuilds the links itself
    return combined


def parse_importance(text: str) -> dict[str, float]:
    """``"avoid_obstacle=1.0,go_to_ball=0.6"`` -> ``{"avoid_obstacle": 1.0, "go_to_ball": 0.6}``."""
    result: dict[str, float] = {}
    for part in filter(None, (piece.strip() for piece in text.split(","))):
        name, separator, value = part.partition("=")
        if not separator or not name.strip():
            raise CombineError(f"importance entry {part!r} must look like goal=value")
        try:
            result[name.strip()] = float(value)
        except ValueError as error:
            raise CombineError(f"importance of {name.strip()}: {value!r} is not a number") from error
    return result


def tune_network(network: Network, document: object, origin: str) -> Network:
    """A combined network with the goals' relevance conditions and Pi a user gives.

    ``document`` (a small YAML file, or built from the command line)::

        propositions:   # new goal propositions, as in a goals file
          obstacle_far: {percept: obstacle.distance, at_least: 580, soft: 100}
        relevance:      # literals added to each goal's relevance condition
          go_to_ball: [obstacle_far]
        parameters: {beta: 0.8}   # any of Pi, as in a network file
        resources: first          # one robot: every action needs what the first part's needs

    ``resources: first``: the combined network has the first part's resources, and every module
    (of either part) needs for its action what the first part's modules need for it. Two
    networks learned with different resources (the striker with one, ``legs``; its avoidance
    skill with two, walking while it turns) then share one robot's actuators: a module of the
    second part competes with the first part's for them, as the selection of EBN_SPEC.md does.

    Raises:
        CombineError: One line naming ``origin`` and the entry.
    """
    from ebn_core.ebn.goals import GoalsError, parse_propositions
    from ebn_core.ebn.network_file import NetworkFileError, network_from_dict, network_to_dict

    if not isinstance(document, dict) or not set(document) <= {
        "propositions",
        "relevance",
        "parameters",
        "resources",
    }:
        raise CombineError(
            f"{origin}: needs a mapping of 'propositions', 'relevance', 'parameters' and 'resources'"
        )
    if "resources" in document:
        network = _first_resources(network, document["resources"], origin)
    try:
        added = parse_propositions(document.get("propositions"), origin, percept_names=network.percept_names)
    except GoalsError as error:
        raise CombineError(str(error)) from None
    taken = {p.name for p in network.propositions}
    for proposition in added:
        if proposition.name in taken:
            raise CombineError(f"{origin}: propositions.{proposition.name}: the network has one of that name")
    known = taken | {p.name for p in added}
    relevance = document.get("relevance") or {}
    if not isinstance(relevance, dict):
        raise CombineError(f"{origin}: relevance: must map goal names to literals")
    goals = {goal.name: goal for goal in network.goals}
    for name, literals in relevance.items():
        if name not in goals:
            raise CombineError(f"{origin}: relevance.{name}: no such goal (the goals are {', '.join(goals)})")
        items = [literals] if isinstance(literals, str) else literals
        if not isinstance(items, list) or not all(isinstance(item, str) for item in items):
            raise CombineError(f"{origin}: relevance.{name}: must list literals like 'p' or 'not p'")
        parsed = tuple(Literal.parse(item) for item in items)
        for literal in parsed:
            if literal.proposition not in known:
                raise CombineError(f"{origin}: relevance.{name}: unknown proposition {literal.proposition!r}")
        goals[name] = replace(goals[name], relevance=(*goals[name].relevance, *parsed))
    tuned = replace(network, propositions=(*network.propositions, *added), goals=tuple(goals.values()))
    parameters = document.get("parameters") or {}
    if parameters:
        if not isinstance(parameters, dict):
            raise CombineError(f"{origin}: parameters: must map names of Pi to values")
        data = network_to_dict(tuned)
        data["parameters"] = {**data["parameters"], **parameters}
        try:  # the network file's reader checks every parameter, naming it
            tuned = replace(tuned, parameters=network_from_dict(data, origin).parameters)
        except NetworkFileError as error:
            raise CombineError(str(error)) from None
    build_links(tuned)
    return tuned


def _first_resources(network: Network, value: object, origin: str) -> Network:
    """The tuning ``resources: first`` (see :func:`tune_network`)."""
    if value != "first":
        raise CombineError(f"{origin}: resources: must be 'first' (the first part's), not {value!r}")
    capacities = network.source.get("first_resources")
    needs = network.source.get("first_needs")
    if not isinstance(capacities, dict) or not isinstance(needs, dict):
        raise CombineError(f"{origin}: resources: first: the network is not one ebn combine joined")
    modules = []
    for module in network.modules:
        if module.action not in needs:
            raise CombineError(
                f"{origin}: resources: first: the first part has no module for action {module.action!r}"
            )
        modules.append(replace(module, resources={k: int(v) for k, v in needs[module.action].items()}))
    resources = tuple(Resource(name, int(capacity)) for name, capacity in capacities.items())
    return replace(network, modules=tuple(modules), resources=resources)
