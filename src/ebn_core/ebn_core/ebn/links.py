"""The links of an Extended Behavior Network, built once from its structure (``EBN_SPEC.md``).

For modules k != l, each effect j = (literal, ex) of k and each precondition literal q of l:

- goal link g -> k: the effect's literal is a literal of the goal's condition (activating);
- protected-goal link g -> k: the effect's literal is the inverse of one (inhibiting);
- successor link l -> k: the effect's literal equals q (activating);
- conflictor link l -> k: the effect's literal is the inverse of q (inhibiting).

Activation flows from goals backwards, so a module link is stored as (target k, source l): k
receives activation from l. Links are kept as arrays (the engine reads them directly; a random
network of 10 000 modules has millions of them) with one row per link, sorted by target module.
A literal that appears twice in one precondition or goal condition makes one link, not two.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from typing import Final

import numpy as np
import numpy.typing as npt

from ebn_core.ebn.network import Literal, Network

GOAL: Final = "goal"
PROTECTED_GOAL: Final = "protected_goal"
SUCCESSOR: Final = "successor"
CONFLICTOR: Final = "conflictor"
LINK_KINDS: Final = (GOAL, PROTECTED_GOAL, SUCCESSOR, CONFLICTOR)
ACTIVATING_KINDS: Final = (GOAL, SUCCESSOR)

IntArray = npt.NDArray[np.int32]
FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]


class LinkError(ValueError):
    """A network whose links cannot be built (a name that is not declared)."""


@dataclass(frozen=True)
class GoalLinks:
    """Goal (or protected-goal) links: goal ``goal[i]`` -> module ``module[i]`` via its ``effect[i]``."""

    module: IntArray
    goal: IntArray
    effect: IntArray
    probability: FloatArray

    def __len__(self) -> int:
        return len(self.module)


@dataclass(frozen=True)
class ModuleLinks:
    """Successor (or conflictor) links: ``target[i]`` gets activation from ``source[i]``.

    ``effect[i]`` is the effect of the target that matches the source's precondition literal q,
    given as ``proposition[i]`` (an index into the network's propositions) and ``negated[i]``.
    """

    target: IntArray
    source: IntArray
    effect: IntArray
    proposition: IntArray
    negated: BoolArray
    probability: FloatArray

    def __len__(self) -> int:
        return len(self.target)


@dataclass(frozen=True)
class LinkView:
    """One link, for reading (``ebn show``, ``ebn dot``): ``start`` sends activation to ``end``.

    ``start`` is a goal name for goal links and a module name otherwise; ``end`` is the module
    that receives; ``literal`` is the receiving module's effect; ``probability`` its ex.
    """

    kind: str
    start: str
    end: str
    literal: Literal
    probability: float

    @property
    def activating(self) -> bool:
        """True for goal and successor links, False for the inhibiting kinds."""
        return self.kind in ACTIVATING_KINDS


@dataclass(frozen=True)
class Links:
    """All links of a network, per kind."""

    goal: GoalLinks
    protected_goal: GoalLinks
    successor: ModuleLinks
    conflictor: ModuleLinks

    @property
    def counts(self) -> dict[str, int]:
        """Number of links per kind, in :data:`LINK_KINDS` order."""
        return {
            GOAL: len(self.goal),
            PROTECTED_GOAL: len(self.protected_goal),
            SUCCESSOR: len(self.successor),
            CONFLICTOR: len(self.conflictor),
        }

    @property
    def total(self) -> int:
        """Number of links of all kinds."""
        return sum(self.counts.values())

    def views(self, network: Network) -> Iterator[LinkView]:
        """Every link as a :class:`LinkView`, kind by kind (for display, not for the engine)."""
        modules = network.modules
        goals = network.goals
        for kind, goal_links in ((GOAL, self.goal), (PROTECTED_GOAL, self.protected_goal)):
            rows = zip(goal_links.module, goal_links.goal, goal_links.effect, strict=True)
            for module, goal, effect in rows:
                chosen = modules[module].effects[effect]
                yield LinkView(
                    kind, goals[goal].name, modules[module].name, chosen.literal, chosen.probability
                )
        for kind, module_links in ((SUCCESSOR, self.successor), (CONFLICTOR, self.conflictor)):
            for target, source, effect in zip(
                module_links.target, module_links.source, module_links.effect, strict=True
            ):
                chosen = modules[target].effects[effect]
                yield LinkView(
                    kind, modules[source].name, modules[target].name, chosen.literal, chosen.probability
                )


def _literal_key(literal: Literal, index: dict[str, int], where: str) -> tuple[int, bool]:
    if literal.proposition not in index:
        raise LinkError(f"{where}: unknown proposition {literal.proposition!r}")
    return index[literal.proposition], literal.negated


def _goal_conditions(network: Network, index: dict[str, int]) -> list[set[tuple[int, bool]]]:
    """Each goal's condition as literal keys; every condition and relevance literal checked."""
    conditions = [
        {_literal_key(literal, index, f"goal {goal.name!r} condition") for literal in goal.condition}
        for goal in network.goals
    ]
    for goal in network.goals:
        for literal in goal.relevance:
            _literal_key(literal, index, f"goal {goal.name!r} relevance")
    return conditions


def _goal_links(module: list[int], goal: list[int], effect: list[int], probability: list[float]) -> GoalLinks:
    return GoalLinks(
        np.asarray(module, dtype=np.int32),
        np.asarray(goal, dtype=np.int32),
        np.asarray(effect, dtype=np.int32),
        np.asarray(probability, dtype=np.float64),
    )


def _module_links(parts: list[tuple[int, int, float, int, bool, npt.NDArray[np.int64]]]) -> ModuleLinks:
    """Concatenate per-effect blocks (target, effect, ex, proposition, negated, sources)."""
    if not parts:
        empty_int = np.zeros(0, dtype=np.int32)
        return ModuleLinks(
            empty_int,
            empty_int.copy(),
            empty_int.copy(),
            empty_int.copy(),
            np.zeros(0, dtype=np.bool_),
            np.zeros(0, dtype=np.float64),
        )
    sizes = np.array([len(part[5]) for part in parts], dtype=np.int64)
    return ModuleLinks(
        target=np.repeat(np.array([part[0] for part in parts], dtype=np.int32), sizes),
        source=np.concatenate([part[5] for part in parts]).astype(np.int32),
        effect=np.repeat(np.array([part[1] for part in parts], dtype=np.int32), sizes),
        proposition=np.repeat(np.array([part[3] for part in parts], dtype=np.int32), sizes),
        negated=np.repeat(np.array([part[4] for part in parts], dtype=np.bool_), sizes),
        probability=np.repeat(np.array([part[2] for part in parts], dtype=np.float64), sizes),
    )


def build_links(network: Network, *, module_links: bool = True) -> Links:
    """Build every link of ``network`` from its structure (never from a module to itself).

    ``module_links=False``: the goal and protected-goal links alone (every name is still
    checked), for an engine that spreads between modules through their literals instead.
    """
    index = network.proposition_index()
    # literal -> the modules whose precondition holds it (each module once per literal)
    holders: dict[tuple[int, bool], list[int]] = {}
    for l, module in enumerate(network.modules):
        keys = dict.fromkeys(
            _literal_key(q, index, f"module {module.name!r} precondition") for q in module.precondition
        )
        for key in keys:
            holders.setdefault(key, []).append(l)
    holder_arrays = {key: np.asarray(value, dtype=np.int64) for key, value in holders.items()}
    goal_conditions = _goal_conditions(network, index)

    goal_parts: tuple[list[int], list[int], list[int], list[float]] = ([], [], [], [])
    protected_parts: tuple[list[int], list[int], list[int], list[float]] = ([], [], [], [])
    successor_parts: list[tuple[int, int, float, int, bool, npt.NDArray[np.int64]]] = []
    conflictor_parts: list[tuple[int, int, float, int, bool, npt.NDArray[np.int64]]] = []
    for k, module in enumerate(network.modules):
        for j, effect in enumerate(module.effects):
            proposition, negated = _literal_key(effect.literal, index, f"module {module.name!r} effect {j}")
            ex = float(effect.probability)
            for g, condition in enumerate(goal_conditions):
                for sign, parts_of_kind in ((negated, goal_parts), (not negated, protected_parts)):
                    if (proposition, sign) in condition:
                        parts_of_kind[0].append(k)
                        parts_of_kind[1].append(g)
                        parts_of_kind[2].append(j)
                        parts_of_kind[3].append(ex)
            if not module_links:
                continue
            for same, parts in ((True, successor_parts), (False, conflictor_parts)):
                # q equals the effect (successor) or is its inverse (conflictor); q's sign is q's own.
                q_negated = negated if same else not negated
                sources = holder_arrays.get((proposition, q_negated))
                if sources is None:
                    continue
                sources = sources[sources != k]
                if len(sources):
                    parts.append((k, j, ex, proposition, q_negated, sources))
    return Links(
        goal=_goal_links(*goal_parts),
        protected_goal=_goal_links(*protected_parts),
        successor=_module_links(successor_parts),
        conflictor=_module_links(conflictor_parts),
    )


def link_counts(network: Network) -> dict[str, int]:
    """:attr:`Links.counts` of ``network`` without building its links (names are checked alike).

    A module link is one (effect of k, holder l != k of the literal): per effect, the holders of
    its literal (successor) or of the inverse (conflictor) less k itself. A trivial network of
    15,000 modules has 60 million links, which :func:`build_links` holds as arrays of about 1.5
    GB; this counts them in the time of one pass over the effects.
    """
    index = network.proposition_index()
    held: list[set[tuple[int, bool]]] = []
    holders: dict[tuple[int, bool], int] = {}
    for module in network.modules:
        keys = {_literal_key(q, index, f"module {module.name!r} precondition") for q in module.precondition}
        held.append(keys)
        for key in keys:
            holders[key] = holders.get(key, 0) + 1
    goal_conditions = _goal_conditions(network, index)
    counts = dict.fromkeys(LINK_KINDS, 0)
    for k, module in enumerate(network.modules):
        for j, effect in enumerate(module.effects):
            proposition, negated = _literal_key(effect.literal, index, f"module {module.name!r} effect {j}")
            for condition in goal_conditions:
                counts[GOAL] += (proposition, negated) in condition
                counts[PROTECTED_GOAL] += (proposition, not negated) in condition
            for kind, q in ((SUCCESSOR, (proposition, negated)), (CONFLICTOR, (proposition, not negated))):
                counts[kind] += holders.get(q, 0) - (q in held[k])
    return counts
