"""The network file: a versioned, human-readable YAML form of a :class:`~ebn_core.ebn.network.Network`.

Layout (version 1)::

    format: ebn-network
    version: 1
    source: {learned_from: bags/go_to_ball, ...}       # free mapping: where it came from; its
                                                        # reaction: {steps, seconds, rate_hz, ...}
                                                        # is the teacher's (ebn learn --reaction)
    skill: {format: ebn-skill, ...}                     # optional: the skill file it was learned with
    percepts: [wall.range, wall.bearing]                # optional: the percept vector's columns
    actions: [forward, left, right]                     # optional: the actions modules may take
    parameters: {beta: 0.5, gamma: 0.9, ...}            # any subset; the rest take their defaults
    propositions:
      - {name: ball_near, membership: {percept: ball.distance, trapezoid: [-.inf, -.inf, 300.0, 400.0]}}
      - {name: scored}                                  # no membership: truth comes from outside
    goals:
      - {name: go_to_ball, condition: [ball_near], importance: 0.8, relevance: []}
    resources:
      - {name: legs, capacity: 1}
    modules:
      - name: approach
        precondition: [ball_visible, not ball_near]
        action: walk
        effects: [{literal: ball_near, probability: 0.9}]
        resources: {legs: 1}                            # omitted or {}: the implicit global resource

Without ``percepts`` and ``actions`` the network reads the paper's four percepts and takes its three
actions (files of the paper's world are written without these keys, as before skills existed).

Loading validates everything and raises :class:`NetworkFileError` naming the file and the entry
(``net.yaml: modules[3].effects[0].probability: 1.7 is outside [0, 1]``), never another exception.
Floats are written with ``repr`` (shortest exact form), so save then load gives the same network.
"""

from __future__ import annotations

import dataclasses
import math
import os
import reprlib
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any, Final, TypeVar

import yaml

from ebn_core.ebn.network import (
    GLOBAL_RESOURCE,
    CompetenceModule,
    Effect,
    Goal,
    Literal,
    Network,
    Parameters,
    Proposition,
    Resource,
    Trapezoid,
)
from ebn_core.io.yaml_files import parse_yaml, read_text
from ebn_core.worlds.actions import ACTIONS
from ebn_core.worlds.protocol import PERCEPT_NAMES

FORMAT_NAME: Final = "ebn-network"
FORMAT_VERSION: Final = 1
MAX_UNITS: Final = 2**31 - 1  # capacities and needs fit the engine's arrays

_CHOICES: Final = {
    "t_norm": ("min", "product"),
    "decay": ("multiplicative", "subtractive"),
    "selection": ("concurrent", "sequential"),
}

T = TypeVar("T")


class NetworkFileError(ValueError):
    """A network file that cannot be read; the message names the file and the offending entry."""


_REPR: Final = reprlib.Repr()  # Python 3.11's Repr takes no keyword arguments
_REPR.maxlevel, _REPR.maxlist, _REPR.maxdict, _REPR.maxset = 3, 6, 4, 6
_REPR.maxstring, _REPR.maxlong, _REPR.maxother = 60, 40, 60
# The safe loader only (no Python tags, nothing that runs code); libyaml's when present: 20x faster.
MAX_SOURCE_VALUES: Final = 10_000  # `source` is a note of provenance, not data


def _short(value: object) -> str:
    """A value for an error message, cut so a huge or recursive entry stays on one line.

    reprlib bounds the work too: YAML aliases can make a 10**9-node value out of a few lines.
    """
    try:
        text = _REPR.repr(value)
    except Exception:  # a value whose repr fails still gets a message
        text = f"<{type(value).__name__}>"
    text = text.replace("\n", " ")
    return text if len(text) <= 60 else text[:57] + "..."


def _type_name(value: object) -> str:
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "a boolean"
    if isinstance(value, int):
        return "an integer"
    if isinstance(value, float):
        return "a number"
    if isinstance(value, str):
        return "a string"
    if isinstance(value, list):
        return "a list"
    if isinstance(value, dict):
        return "a mapping"
    return f"a {type(value).__name__}"


class _Reader:
    """Walks the loaded YAML data; every failure becomes a NetworkFileError naming the entry."""

    def __init__(self, origin: str):
        self.origin = origin

    def fail(self, where: str, message: str) -> NetworkFileError:
        place = f"{where}: " if where else ""
        return NetworkFileError(f"{self.origin}: {place}{message}")

    def mapping(
        self, value: object, where: str, required: tuple[str, ...], optional: tuple[str, ...] = ()
    ) -> dict[str, Any]:
        if not isinstance(value, dict):
            raise self.fail(where, f"expected a mapping, got {_type_name(value)}")
        for key in value:
            if not isinstance(key, str):
                raise self.fail(where, f"keys must be strings, got {_short(key)}")
        for key in required:
            if key not in value:
                raise self.fail(where, f"missing key {key!r}")
        allowed = set(required) | set(optional)
        extra = [key for key in value if key not in allowed]
        if extra:
            raise self.fail(where, f"unknown key {extra[0]!r}; expected {', '.join(sorted(allowed))}")
        return value

    def sequence(self, value: object, where: str) -> list[Any]:
        if not isinstance(value, list):
            raise self.fail(where, f"expected a list, got {_type_name(value)}")
        return value

    def string(self, value: object, where: str) -> str:
        if not isinstance(value, str):
            raise self.fail(where, f"expected a string, got {_type_name(value)}")
        return value

    def name(self, value: object, where: str) -> str:
        text = self.string(value, where)
        if not text or text != text.strip() or any(character in text for character in "\n\r\t"):
            raise self.fail(where, f"{_short(text)} is not a valid name (empty, or surrounding blanks)")
        if text == "not" or text.startswith("not "):
            raise self.fail(where, f"{_short(text)} is not a valid name (would read as a negation)")
        return text

    def number(
        self,
        value: object,
        where: str,
        *,
        low: float = -math.inf,
        high: float = math.inf,
        low_open: bool = False,
        high_open: bool = False,
        infinite: bool = False,
    ) -> float:
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise self.fail(where, f"expected a number, got {_type_name(value)}")
        try:
            number = float(value)
        except OverflowError:
            raise self.fail(where, f"{_short(value)} is too large") from None
        if math.isnan(number):
            raise self.fail(where, "NaN is not allowed")
        if math.isinf(number) and not infinite:
            raise self.fail(where, f"{number} is not allowed (must be finite)")
        below = number <= low if low_open else number < low
        above = number >= high if high_open else number > high
        if below or above:
            left = "(" if low_open else "["
            right = ")" if high_open else "]"
            raise self.fail(where, f"{_short(value)} is outside {left}{_bound(low)}, {_bound(high)}{right}")
        return number

    def integer(self, value: object, where: str, *, low: int, high: int = MAX_UNITS) -> int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise self.fail(where, f"expected an integer, got {_type_name(value)}")
        if not low <= value <= high:
            raise self.fail(where, f"{_short(value)} is outside [{low}, {high}]")
        return int(value)

    def boolean(self, value: object, where: str) -> bool:
        if not isinstance(value, bool):
            raise self.fail(where, f"expected true or false, got {_type_name(value)}")
        return value

    def literal(self, value: object, where: str, known: Mapping[str, object]) -> Literal:
        text = self.string(value, where)
        literal = Literal.parse(text)
        if literal.proposition not in known:
            raise self.fail(where, f"unknown proposition {literal.proposition!r}")
        return literal

    def literals(self, value: object, where: str, known: Mapping[str, object]) -> tuple[Literal, ...]:
        items = self.sequence(value, where)
        return tuple(self.literal(item, f"{where}[{i}]", known) for i, item in enumerate(items))

    def unique(self, items: list[T], name_of: Callable[[T], str], where: str) -> None:
        seen: set[str] = set()
        for i, item in enumerate(items):
            name = name_of(item)
            if name in seen:
                raise self.fail(f"{where}[{i}].name", f"duplicate name {name!r}")
            seen.add(name)


def _bound(value: float) -> str:
    if math.isinf(value):
        return "inf" if value > 0 else "-inf"
    return repr(int(value)) if float(value).is_integer() else repr(value)


def _read_parameters(reader: _Reader, value: object) -> Parameters:
    fields = {field.name: field for field in dataclasses.fields(Parameters)}
    data = reader.mapping(value, "parameters", (), tuple(fields))
    defaults = Parameters()
    chosen: dict[str, Any] = {}
    for key, raw in data.items():
        where = f"parameters.{key}"
        if key in _CHOICES:
            text = reader.string(raw, where)
            if text not in _CHOICES[key]:
                raise reader.fail(where, f"{_short(text)} is not one of {', '.join(_CHOICES[key])}")
            chosen[key] = text
        elif key in ("sigmoid", "synchronous"):
            chosen[key] = reader.boolean(raw, where)
        elif key == "max_steps":
            chosen[key] = reader.integer(raw, where, low=1, high=10_000)
        elif key == "beta":
            chosen[key] = reader.number(raw, where, low=0.0, high=1.0, high_open=True)
        elif key in ("gamma", "delta", "epsilon", "threshold_floor", "p"):
            chosen[key] = reader.number(raw, where, low=0.0)
        elif key == "theta" or key == "theta_decay":
            chosen[key] = reader.number(raw, where, low=0.0, low_open=True)
        else:  # sigmoid_lambda, sigmoid_mu
            chosen[key] = reader.number(raw, where)
    parameters = dataclasses.replace(defaults, **chosen)
    if parameters.decay == "multiplicative" and parameters.theta_decay > 1.0:
        raise reader.fail(
            "parameters.theta_decay",
            f"{parameters.theta_decay!r} is outside (0, 1] (a multiplicative decay must not raise θ)",
        )
    return parameters


def _read_membership(
    reader: _Reader, value: object, where: str, percept_names: tuple[str, ...]
) -> Trapezoid | None:
    if value is None:
        return None
    data = reader.mapping(value, where, ("percept", "trapezoid"))
    percept = reader.string(data["percept"], f"{where}.percept")
    if percept not in percept_names:
        expected = ", ".join(percept_names)
        raise reader.fail(f"{where}.percept", f"unknown percept {percept!r}; expected one of {expected}")
    points = reader.sequence(data["trapezoid"], f"{where}.trapezoid")
    if len(points) != 4:
        raise reader.fail(f"{where}.trapezoid", f"expected 4 points [a, b, c, d], got {len(points)}")
    a, b, c, d = (
        reader.number(point, f"{where}.trapezoid[{i}]", infinite=True) for i, point in enumerate(points)
    )
    if not a <= b <= c <= d:
        raise reader.fail(f"{where}.trapezoid", f"needs a <= b <= c <= d, got {[a, b, c, d]}")
    # an infinite edge is only meaningful as an open side: a = b = -inf or c = d = inf
    if math.isinf(a) != math.isinf(b) or math.isinf(c) != math.isinf(d) or b == math.inf or c == -math.inf:
        raise reader.fail(
            f"{where}.trapezoid",
            f"infinite points must open a side (a = b = -.inf or c = d = .inf), got {[a, b, c, d]}",
        )
    return Trapezoid(percept, a, b, c, d)


def _read_proposition(
    reader: _Reader, value: object, where: str, percept_names: tuple[str, ...]
) -> Proposition:
    data = reader.mapping(value, where, ("name",), ("membership", "description"))
    name = reader.name(data["name"], f"{where}.name")
    membership = _read_membership(reader, data.get("membership"), f"{where}.membership", percept_names)
    description = reader.string(data.get("description", ""), f"{where}.description")
    return Proposition(name, membership, description)


def _read_goal(reader: _Reader, value: object, where: str, known: Mapping[str, object]) -> Goal:
    data = reader.mapping(value, where, ("name", "condition", "importance"), ("relevance",))
    name = reader.name(data["name"], f"{where}.name")
    condition = reader.literals(data["condition"], f"{where}.condition", known)
    if not condition:
        raise reader.fail(f"{where}.condition", "a goal needs at least one literal")
    importance = reader.number(data["importance"], f"{where}.importance", low=0.0, high=1.0)
    relevance = reader.literals(data.get("relevance", []), f"{where}.relevance", known)
    return Goal(name, condition, importance, relevance)


def _read_resource(reader: _Reader, value: object, where: str) -> Resource:
    data = reader.mapping(value, where, ("name",), ("capacity",))
    name = reader.name(data["name"], f"{where}.name")
    if name == GLOBAL_RESOURCE:
        raise reader.fail(f"{where}.name", f"{name!r} is reserved for the implicit global resource")
    capacity = reader.integer(data.get("capacity", 1), f"{where}.capacity", low=1)
    return Resource(name, capacity)


def _read_module(
    reader: _Reader,
    value: object,
    where: str,
    known: Mapping[str, object],
    resources: Mapping[str, object],
    actions: tuple[str, ...],
) -> CompetenceModule:
    data = reader.mapping(value, where, ("name", "precondition", "action", "effects"), ("resources",))
    name = reader.name(data["name"], f"{where}.name")
    precondition = reader.literals(data["precondition"], f"{where}.precondition", known)
    action = reader.string(data["action"], f"{where}.action")
    if action not in actions:
        expected = ", ".join(actions)
        raise reader.fail(f"{where}.action", f"unknown action {action!r}; expected one of {expected}")
    effects = []
    for j, item in enumerate(reader.sequence(data["effects"], f"{where}.effects")):
        entry = f"{where}.effects[{j}]"
        effect = reader.mapping(item, entry, ("literal", "probability"))
        literal = reader.literal(effect["literal"], f"{entry}.literal", known)
        probability = reader.number(effect["probability"], f"{entry}.probability", low=0.0, high=1.0)
        effects.append(Effect(literal, probability))
    needs: dict[str, int] = {}
    raw_needs = data.get("resources", {})
    if raw_needs is None:
        raw_needs = {}
    if not isinstance(raw_needs, dict):
        raise reader.fail(
            f"{where}.resources", f"expected a mapping resource: units, got {_type_name(raw_needs)}"
        )
    for resource, units in raw_needs.items():
        if not isinstance(resource, str):
            raise reader.fail(f"{where}.resources", f"resource names must be strings, got {_short(resource)}")
        if resource not in resources:
            raise reader.fail(f"{where}.resources", f"unknown resource {resource!r}")
        needs[resource] = reader.integer(units, f"{where}.resources.{resource}", low=1)
    return CompetenceModule(name, precondition, action, tuple(effects), needs)


def parameters_from_dict(data: object, origin: str = "<memory>") -> Parameters:
    """The parameters Pi from a mapping of any subset of them (as a network file's ``parameters``).

    The rest take their defaults (the paper's values). Raises :class:`NetworkFileError` naming
    ``origin`` and the entry for an unknown name or a value out of range.
    """
    return _read_parameters(_Reader(origin), data)


def network_from_dict(data: object, origin: str = "<memory>") -> Network:
    """Build a network from the loaded YAML data, validating every entry.

    Raises :class:`NetworkFileError` (message ``origin: entry: what is wrong``) for anything
    that is not a valid network of this format version.
    """
    reader = _Reader(origin)
    try:
        return _network_from_dict(reader, data)
    except NetworkFileError:
        raise
    except (ValueError, TypeError, KeyError, AttributeError, RecursionError, OverflowError) as error:
        # Validation above should catch everything; this keeps the loader total if it misses a case.
        raise reader.fail("", f"invalid network: {_short(str(error))}") from None


def _network_from_dict(reader: _Reader, data: object) -> Network:
    top = reader.mapping(
        data,
        "",
        ("format", "version", "propositions", "goals", "modules"),
        ("resources", "parameters", "source", "percepts", "actions", "skill"),
    )
    if top["format"] != FORMAT_NAME:
        raise reader.fail("format", f"{_short(top['format'])} is not {FORMAT_NAME!r}")
    version = top["version"]
    if isinstance(version, bool) or not isinstance(version, int) or version != FORMAT_VERSION:
        raise reader.fail(
            "version", f"unknown version {_short(version)}; this program reads version {FORMAT_VERSION}"
        )
    percept_names = _read_names(reader, top.get("percepts"), "percepts", PERCEPT_NAMES)
    action_names = _read_names(reader, top.get("actions"), "actions", ACTIONS)
    skill = top.get("skill")
    if skill is not None:
        if not isinstance(skill, dict):
            raise reader.fail("skill", f"expected the skill file's mapping, got {_type_name(skill)}")
        _check_source(reader, skill, "skill")
    propositions = [
        _read_proposition(reader, item, f"propositions[{i}]", percept_names)
        for i, item in enumerate(reader.sequence(top["propositions"], "propositions"))
    ]
    reader.unique(propositions, lambda proposition: proposition.name, "propositions")
    known = {proposition.name: proposition for proposition in propositions}
    goals = [
        _read_goal(reader, item, f"goals[{i}]", known)
        for i, item in enumerate(reader.sequence(top["goals"], "goals"))
    ]
    reader.unique(goals, lambda goal: goal.name, "goals")
    raw_resources = top.get("resources", [])
    resources = [
        _read_resource(reader, item, f"resources[{i}]")
        for i, item in enumerate(reader.sequence([] if raw_resources is None else raw_resources, "resources"))
    ]
    reader.unique(resources, lambda resource: resource.name, "resources")
    resource_names = {resource.name: resource for resource in resources}
    modules = [
        _read_module(reader, item, f"modules[{i}]", known, resource_names, action_names)
        for i, item in enumerate(reader.sequence(top["modules"], "modules"))
    ]
    reader.unique(modules, lambda module: module.name, "modules")
    raw_parameters = top.get("parameters", {})
    parameters = _read_parameters(reader, {} if raw_parameters is None else raw_parameters)
    source = top.get("source", {})
    if source is None:
        source = {}
    if not isinstance(source, dict):
        raise reader.fail("source", f"expected a mapping, got {_type_name(source)}")
    for key in source:
        if not isinstance(key, str):
            raise reader.fail("source", f"keys must be strings, got {_short(key)}")
    _check_source(reader, source)
    _check_reaction(reader, source.get("reaction"))
    return Network(
        tuple(propositions),
        tuple(goals),
        tuple(modules),
        tuple(resources),
        parameters,
        dict(source),
        percept_names,
        action_names,
        None if skill is None else dict(skill),
    )


def _read_names(reader: _Reader, value: object, where: str, default: tuple[str, ...]) -> tuple[str, ...]:
    """The percept or action names a network declares (a skill's); the paper's when absent."""
    if value is None:
        return default
    names = tuple(reader.name(item, f"{where}[{i}]") for i, item in enumerate(reader.sequence(value, where)))
    if not names:
        raise reader.fail(where, "needs at least one name")
    if len(set(names)) != len(names):
        raise reader.fail(where, "names must be unique")
    return names


def _check_reaction(reader: _Reader, reaction: object) -> None:
    """``source.reaction`` (ebn learn's estimate of the teacher's reaction, read by ``ebn replay``):
    a mapping with ``steps`` a whole number of steps and ``rate_hz`` a positive rate, when present."""
    if reaction is None:
        return
    if not isinstance(reaction, dict):
        raise reader.fail("source.reaction", f"expected a mapping, got {_type_name(reaction)}")
    if "steps" in reaction:
        reader.integer(reaction["steps"], "source.reaction.steps", low=0)
    if "rate_hz" in reaction:
        reader.number(reaction["rate_hz"], "source.reaction.rate_hz", low=0.0, low_open=True)


def _check_source(reader: _Reader, source: dict[str, Any], where: str = "source") -> None:
    """``source`` (and ``skill``) must be a finite tree: YAML aliases can make it cyclic or expand
    it enormously, and such a network could be loaded but never saved or printed again."""
    count = 0
    stack: list[tuple[object, tuple[int, ...]]] = [(source, ())]
    while stack:
        node, above = stack.pop()
        count += 1
        if count > MAX_SOURCE_VALUES:
            raise reader.fail(where, f"more than {MAX_SOURCE_VALUES} values (expanded YAML aliases?)")
        if isinstance(node, dict | list):
            if id(node) in above:
                raise reader.fail(where, "contains itself (a YAML alias cycle)")
            children = node.values() if isinstance(node, dict) else node
            stack.extend((child, (*above, id(node))) for child in children)


def _float(value: float) -> float:
    return float(value)


def _plain(value: object) -> object:
    """Free-form ``source`` data as what safe YAML can write (numpy scalars, tuples, paths...)."""
    if value is None or isinstance(value, bool | int | float | str):
        return value
    if isinstance(value, Mapping):
        return {str(key): _plain(item) for key, item in value.items()}
    if isinstance(value, list | tuple):
        return [_plain(item) for item in value]
    item = getattr(value, "item", None)  # numpy scalars
    if callable(item):
        try:
            return _plain(item())
        except (TypeError, ValueError):
            pass
    return str(value)


def network_to_dict(network: Network) -> dict[str, Any]:
    """The network as plain data in the file's layout (what :func:`save_network` writes)."""
    propositions: list[dict[str, Any]] = []
    for proposition in network.propositions:
        entry: dict[str, Any] = {"name": proposition.name}
        if proposition.membership is not None:
            membership = proposition.membership
            entry["membership"] = {
                "percept": membership.percept,
                "trapezoid": [_float(point) for point in membership.points],
            }
        if proposition.description:
            entry["description"] = proposition.description
        propositions.append(entry)
    goals = [
        {
            "name": goal.name,
            "condition": [str(literal) for literal in goal.condition],
            "importance": _float(goal.importance),
            "relevance": [str(literal) for literal in goal.relevance],
        }
        for goal in network.goals
    ]
    resources = [
        {"name": resource.name, "capacity": int(resource.capacity)} for resource in network.resources
    ]
    modules = [
        {
            "name": module.name,
            "precondition": [str(literal) for literal in module.precondition],
            "action": module.action,
            "effects": [
                {"literal": str(effect.literal), "probability": _float(effect.probability)}
                for effect in module.effects
            ],
            "resources": {name: int(units) for name, units in module.resources.items()},
        }
        for module in network.modules
    ]
    parameters: dict[str, Any] = {}
    for field in dataclasses.fields(Parameters):
        value = getattr(network.parameters, field.name)
        parameters[field.name] = _float(value) if isinstance(value, float) else value
    document: dict[str, Any] = {
        "format": FORMAT_NAME,
        "version": FORMAT_VERSION,
        "source": _plain(dict(network.source)),
    }
    # written only when they differ from the paper's world, so its network files stay as they were
    if network.skill is not None:
        document["skill"] = _plain(dict(network.skill))
    if network.percept_names != PERCEPT_NAMES:
        document["percepts"] = list(network.percept_names)
    if network.action_names != ACTIONS:
        document["actions"] = list(network.action_names)
    document.update(
        {
            "parameters": parameters,
            "propositions": propositions,
            "goals": goals,
            "resources": resources,
            "modules": modules,
        }
    )
    return document


class _Dumper(yaml.SafeDumper):
    """Block style for the sections, flow style for short leaf lists and mappings."""


def _represent_list(dumper: yaml.SafeDumper, data: list[Any]) -> yaml.Node:
    flow = all(not isinstance(item, dict | list) for item in data)
    return dumper.represent_sequence("tag:yaml.org,2002:seq", data, flow_style=flow)


def _represent_dict(dumper: yaml.SafeDumper, data: dict[str, Any]) -> yaml.Node:
    flow = (
        len(data) <= 2
        and all(not isinstance(item, dict) for item in data.values())
        and all(not isinstance(item, list) or len(item) <= 4 for item in data.values())
    )
    return dumper.represent_mapping("tag:yaml.org,2002:map", data.items(), flow_style=flow)


_Dumper.add_representer(list, _represent_list)
_Dumper.add_representer(dict, _represent_dict)


def dumps_network(network: Network) -> str:
    """The network file's text."""
    text = yaml.dump(network_to_dict(network), Dumper=_Dumper, sort_keys=False, allow_unicode=True, width=100)
    return "# Extended Behavior Network (ebn-network v1); see ebn_core/ebn/network_file.py\n" + text


def loads_network(text: str, origin: str = "<memory>") -> Network:
    """Parse and validate a network file's text."""
    return network_from_dict(parse_yaml(text, origin, NetworkFileError), origin)


def save_network(network: Network, path: str | os.PathLike[str]) -> None:
    """Write ``network`` to ``path`` (YAML), replacing the file atomically."""
    target = Path(path)
    text = dumps_network(network)
    temporary = target.with_name(f".{target.name}.tmp{os.getpid()}")
    temporary.write_text(text, encoding="utf-8")
    os.replace(temporary, target)


def load_network(path: str | os.PathLike[str]) -> Network:
    """Read and validate a network file; raises :class:`NetworkFileError` naming the entry."""
    return loads_network(read_text(path, NetworkFileError), str(path))
