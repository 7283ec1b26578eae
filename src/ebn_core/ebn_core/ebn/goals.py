"""Goals files: a skill's goals as fuzzy conditions over the percepts (paper section 2).

The paper leaves the goals to the user ("the deduction of goals themselves from demonstrated
behavior is not covered here"). A goals file names goal propositions, each a soft-edged condition
on one percept, and goals built from them:

```yaml
propositions:
  ball_close:   {percept: ball.distance, at_most: 300, soft: 100}
  ball_in_front: {percept: ball.bearing, between: [-20, 20], soft: 5}
goals:
  - name: go_to_ball
    condition: [ball_close, ball_in_front]
    importance: 1.0
    relevance: []            # literals; "not p" negates
```

An optional ``parameters`` mapping chooses Pi for the skill (any subset of
``beta, gamma, delta, theta, theta_decay, ...``, as in a network file; the rest keep the paper's
values): the paper leaves Pi to the specialist, "to find a trade-off between reactivity and
robustness", so it belongs with the goals. The learner gives it to the networks it learns unless
it is told other parameters.

An optional ``learning: {leaf_action_share: s}`` gives the learner's option of that name (see
:class:`ebn_core.learning.learner.Learner`): also a module for every action the teacher took in at
least a share s of a tree leaf's pairs.

An optional ``percepts`` list names the percepts the skill's behaviour depends on (default: all
four); the learner discretizes only those. It is the user's knowledge of the task, like the
goals: in experiment 2 the ball always lies straight behind the obstacle, so the demonstrations
cannot tell "turn away from the obstacle" from "turn away from the ball", and a network that
learned the latter fails once the two part (experiment 3).

A proposition's membership is 1 wherever its crisp condition holds and falls to 0 across
``soft`` outside it, so a goal the protocol calls reached is fully true. The goal propositions are
added to the vocabulary in which the learner estimates effects, so a module whose action makes
them true gets a goal link. Shipped files (``data/goals/*.yaml``) are found by their name.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from importlib import resources
from pathlib import Path
from typing import Any

from ebn_core.ebn.network import Goal, Literal, Parameters, Proposition, Trapezoid
from ebn_core.io.yaml_files import read_yaml
from ebn_core.worlds.protocol import PERCEPT_NAMES

_TOP_KEYS = ("propositions", "goals", "percepts", "parameters", "learning", "description")
_PROPOSITION_KEYS = ("percept", "at_most", "at_least", "between", "soft", "description")
_GOAL_KEYS = ("name", "condition", "importance", "relevance", "description")


class GoalsError(ValueError):
    """A goals file that cannot be read or is malformed (the message names the file and field)."""


@dataclass(frozen=True)
class GoalSet:
    """The goal propositions and goals of one goals file."""

    propositions: tuple[Proposition, ...]
    goals: tuple[Goal, ...]
    source: str = ""
    percepts: tuple[str, ...] = PERCEPT_NAMES
    parameters: Parameters | None = None  # Pi the file chooses for the skill (None: the paper's)
    leaf_action_share: float | None = None  # learning.leaf_action_share (None: the paper's rule)

    @property
    def names(self) -> tuple[str, ...]:
        """The goals' names."""
        return tuple(goal.name for goal in self.goals)


def packaged_goals() -> dict[str, Path]:
    """Name -> path of the goals files shipped in ``ebn_core/data/goals``."""
    folder = Path(str(resources.files("ebn_core") / "data" / "goals"))
    return {path.stem: path for path in sorted(folder.glob("*.yaml"))}


def resolve_goals_path(name_or_path: str | Path) -> Path:
    """A goals file path: an existing file, or the name of a shipped one (``go_to_ball``)."""
    path = Path(name_or_path)
    if path.is_file():
        return path
    shipped = packaged_goals()
    if str(name_or_path) in shipped:
        return shipped[str(name_or_path)]
    if path.is_dir():
        raise GoalsError(f"{name_or_path}: is a directory, not a goals file")
    if path.exists():
        raise GoalsError(f"{name_or_path}: not a regular file (a device or a pipe?), not a goals file")
    raise GoalsError(
        f"{name_or_path}: no such goals file, and not a shipped goals name ({', '.join(shipped) or 'none'})"
    )


def _short(value: Any) -> str:
    text = " ".join(repr(value).split())
    return text if len(text) <= 60 else text[:57] + "..."


def _number(value: Any, where: str) -> float:
    """A finite number: an infinite or NaN bound or edge makes the truth NaN outside the interval."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise GoalsError(f"{where}: must be a number, got {_short(value)}")
    try:
        number = float(value)
    except OverflowError:  # an integer beyond any float
        raise GoalsError(f"{where}: must be a number, got an integer too large for a float") from None
    if not math.isfinite(number):
        raise GoalsError(f"{where}: must be a finite number, got {number}")
    return number


def _known_keys(entry: dict[Any, Any], allowed: tuple[str, ...], where: str) -> None:
    """Refuse a misspelt key (``percept:`` for ``percepts:`` would silently change what is learned)."""
    for key in entry:
        if key not in allowed:
            raise GoalsError(f"{where}.{key}: unknown entry (expected one of {', '.join(allowed)})")


def _description(entry: dict[Any, Any], where: str) -> str:
    description = entry.get("description", "")
    if not isinstance(description, str):
        raise GoalsError(f"{where}.description: must be text, got {_short(description)}")
    return description


def _membership(name: str, entry: Any, where: str, percept_names: tuple[str, ...]) -> Trapezoid:
    if not isinstance(entry, dict):
        raise GoalsError(f"{where}: needs 'percept' and one of 'at_most', 'at_least', 'between'")
    _known_keys(entry, _PROPOSITION_KEYS, where)
    percept = entry.get("percept")
    if percept not in percept_names:
        raise GoalsError(f"{where}.percept: {_short(percept)} is not one of {', '.join(percept_names)}")
    soft = _number(entry.get("soft", 0.0), f"{where}.soft")
    if soft < 0:
        raise GoalsError(f"{where}.soft: must be >= 0, got {soft}")
    kinds = [key for key in ("at_most", "at_least", "between") if key in entry]
    if len(kinds) != 1:
        raise GoalsError(f"{where}: needs exactly one of 'at_most', 'at_least', 'between'")
    kind = kinds[0]
    if kind == "at_most":
        low, high = -math.inf, _number(entry[kind], f"{where}.at_most")
    elif kind == "at_least":
        low, high = _number(entry[kind], f"{where}.at_least"), math.inf
    else:
        bounds = entry[kind]
        if not isinstance(bounds, list) or len(bounds) != 2:
            raise GoalsError(f"{where}.between: needs [low, high]")
        low, high = _number(bounds[0], f"{where}.between"), _number(bounds[1], f"{where}.between")
        if high < low:
            raise GoalsError(f"{where}.between: low {low} is above high {high}")
    # the soft edges must be numbers too: a bound near the float's limit plus soft overflows
    if math.isinf(low - soft) != math.isinf(low) or math.isinf(high + soft) != math.isinf(high):
        raise GoalsError(f"{where}.soft: the condition's bound plus soft {soft:g} overflows a float")
    return Trapezoid(percept, low - soft, low, high, high + soft)


def _literals(value: Any, where: str, known: set[str]) -> tuple[Literal, ...]:
    if value is None:
        return ()
    if isinstance(value, str):
        value = [value]
    if not isinstance(value, list):
        raise GoalsError(f"{where}: must be a list of literals")
    literals = []
    for item in value:
        if not isinstance(item, str):
            raise GoalsError(f"{where}: literal {item!r} must be text like 'p' or 'not p'")
        literal = Literal.parse(item)
        if literal.proposition not in known:
            raise GoalsError(f"{where}: unknown proposition {literal.proposition!r}")
        literals.append(literal)
    return tuple(literals)


def parse_propositions(
    raw: Any, source: str, *, percept_names: tuple[str, ...] = PERCEPT_NAMES
) -> list[Proposition]:
    """Goal propositions (``name: {percept, at_most | at_least | between, soft}``) of a document."""
    raw_propositions = raw or {}
    if not isinstance(raw_propositions, dict):
        raise GoalsError(f"{source}: 'propositions' must map names to conditions")
    propositions = []
    for name, entry in raw_propositions.items():
        where = f"{source}: propositions.{name}"
        try:
            description = _description(entry, where) if isinstance(entry, dict) else ""
            membership = _membership(str(name), entry, where, percept_names)
        except GoalsError:
            raise
        except ValueError as error:  # Trapezoid's own check
            raise GoalsError(f"{where}: {error}") from error
        propositions.append(Proposition(str(name), membership, description))
    return propositions


def parse_goals(
    document: Any, source: str = "<goals>", *, percept_names: tuple[str, ...] = PERCEPT_NAMES
) -> GoalSet:
    """A :class:`GoalSet` from a parsed goals document; errors name ``source`` and the field.

    ``percept_names`` are the percepts the conditions may name: the paper's four, or a skill's.
    """
    if not isinstance(document, dict):
        raise GoalsError(f"{source}: needs a mapping with 'propositions' and 'goals'")
    for key in document:
        if key not in _TOP_KEYS:
            raise GoalsError(f"{source}: {key}: unknown entry (expected one of {', '.join(_TOP_KEYS)})")
    propositions = parse_propositions(document.get("propositions"), source, percept_names=percept_names)
    known = {proposition.name for proposition in propositions}
    raw_goals = document.get("goals")
    if not isinstance(raw_goals, list) or not raw_goals:
        raise GoalsError(f"{source}: 'goals' must be a non-empty list")
    goals = []
    for index, entry in enumerate(raw_goals):
        where = f"{source}: goals[{index}]"
        if not isinstance(entry, dict) or not isinstance(entry.get("name"), str):
            raise GoalsError(f"{where}: needs a 'name'")
        where = f"{source}: goals.{entry['name']}"
        _known_keys(entry, _GOAL_KEYS, where)
        _description(entry, where)
        condition = _literals(entry.get("condition"), f"{where}.condition", known)
        if not condition:
            raise GoalsError(f"{where}.condition: needs at least one literal")
        importance = _number(entry.get("importance", 1.0), f"{where}.importance")
        if not 0.0 <= importance <= 1.0:
            raise GoalsError(f"{where}.importance: must lie in [0, 1], got {importance}")
        relevance = _literals(entry.get("relevance"), f"{where}.relevance", known)
        goals.append(Goal(entry["name"], condition, importance, relevance))
    names = [goal.name for goal in goals]
    if len(set(names)) != len(names):
        raise GoalsError(f"{source}: goal names must be unique")
    raw_percepts = document.get("percepts", list(percept_names))
    if not isinstance(raw_percepts, list) or not raw_percepts:
        raise GoalsError(f"{source}: 'percepts' must be a non-empty list of percept names")
    for percept in raw_percepts:
        if percept not in percept_names:
            raise GoalsError(f"{source}: percepts: {percept!r} is not one of {', '.join(percept_names)}")
    percepts = tuple(name for name in percept_names if name in raw_percepts)
    return GoalSet(
        tuple(propositions),
        tuple(goals),
        source,
        percepts,
        _parameters(document, source),
        _leaf_action_share(document, source),
    )


def _leaf_action_share(document: dict[str, Any], source: str) -> float | None:
    """``learning: {leaf_action_share: s}``: the learner's option of that name (0 < s <= 1)."""
    learning = document.get("learning")
    if learning is None:
        return None
    if not isinstance(learning, dict) or set(learning) - {"leaf_action_share"}:
        raise GoalsError(f"{source}: learning: may hold leaf_action_share only")
    if "leaf_action_share" not in learning:
        return None
    share = _number(learning["leaf_action_share"], f"{source}: learning.leaf_action_share")
    if not 0.0 < share <= 1.0:
        raise GoalsError(f"{source}: learning.leaf_action_share: must lie in (0, 1], got {share}")
    return share


def _parameters(document: dict[str, Any], source: str) -> Parameters | None:
    """The optional ``parameters`` of a goals file: any subset of Pi, as in a network file."""
    if document.get("parameters") is None:
        return None
    from ebn_core.ebn.network_file import NetworkFileError, parameters_from_dict

    try:
        return parameters_from_dict(document["parameters"], source)
    except NetworkFileError as error:
        raise GoalsError(str(error)) from None


def load_goals(name_or_path: str | Path, *, percept_names: tuple[str, ...] = PERCEPT_NAMES) -> GoalSet:
    """Read a goals file, or a shipped one by name (``go_to_ball``, ``avoid_obstacle``)."""
    path = resolve_goals_path(name_or_path)
    document = read_yaml(path, GoalsError)
    goals = parse_goals(document, str(path), percept_names=percept_names)
    # A shipped file is recorded by its name, so learned network files do not depend on where
    # the package is installed.
    shipped = not Path(name_or_path).is_file() and str(name_or_path) in packaged_goals()
    return replace(goals, source=str(name_or_path)) if shipped else goals
