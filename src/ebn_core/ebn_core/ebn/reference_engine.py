"""A plain implementation of ``EBN_SPEC.md``: dicts and loops, written to be read, not to be fast.

It builds its own links and follows the spec line by line; the tests use it as the oracle of
:class:`ebn_core.ebn.engine.Engine` (both agree to 1e-9 on random networks) and ``ebn bench engine``
as the baseline. Products are written in the same order as the engine's (weight, then the truth
factor, then the source's activation) so that both pick the same strongest path on exact ties.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np
import numpy.typing as npt

from ebn_core.ebn.engine import EngineError, Selection, Tick, check_parameters, goal_strength
from ebn_core.ebn.network import GLOBAL_RESOURCE, Literal, Network, Parameters


def select(
    execution_values: Sequence[float],
    needs: Sequence[Mapping[str, float]],
    capacities: Mapping[str, float],
    thresholds: Mapping[str, float],
    parameters: Parameters | None = None,
) -> Selection:
    """One resource pass, step by step as the spec words it (same contract as ``engine.select``)."""
    parameters = parameters if parameters is not None else Parameters()
    h = [float(value) for value in execution_values]
    needs = [dict(need) or {GLOBAL_RESOURCE: 1.0} for need in needs]
    capacity = dict(capacities)
    if any(GLOBAL_RESOURCE in need for need in needs):
        capacity.setdefault(GLOBAL_RESOURCE, math.inf)
    theta = {name: float(thresholds.get(name, parameters.theta)) for name in capacity}
    # 1. every resource starts the pass with all its units free
    free = {name: float(units) for name, units in capacity.items()}
    bound: set[str] = set()
    needed: set[str] = set()
    # 2. candidates: h >= epsilon, in descending h, ties by module order
    candidates = [k for k in range(len(h)) if h[k] >= parameters.epsilon]
    candidates.sort(key=lambda k: (-h[k], k))
    ran: list[int] = []
    # 3. a candidate runs when, for every resource it needs, h > theta_rho and enough units are free
    for k in candidates:
        for name in needs[k]:
            if name not in capacity:
                raise EngineError(f"module {k}: unknown resource {name!r}")
        needed.update(needs[k])
        if all(h[k] > theta[name] and free[name] >= units for name, units in needs[k].items()):
            for name, units in needs[k].items():
                free[name] -= units
                bound.add(name)
            ran.append(k)
            if parameters.selection == "sequential":
                break
    # 4. bound resources reset to theta; needed but unbound ones decay, not below the floor
    for name in theta:
        if name in bound:
            theta[name] = parameters.theta
        elif name in needed:
            if parameters.decay == "subtractive":
                decayed = theta[name] - parameters.theta_decay
            else:
                decayed = theta[name] * parameters.theta_decay
            theta[name] = max(decayed, parameters.threshold_floor)
    return Selection(tuple(ran), theta, free)


class ReferenceEngine:
    """Same interface as :class:`ebn_core.ebn.engine.Engine`, straight from the spec."""

    def __init__(self, network: Network, parameters: Parameters | None = None):
        self.network = network
        self.parameters = parameters if parameters is not None else network.parameters
        check_parameters(self.parameters)
        self._index = network.proposition_index()
        if len(self._index) != len(network.propositions):
            raise EngineError("a proposition is listed twice")
        for module in network.modules:
            for literal in (*module.precondition, *(effect.literal for effect in module.effects)):
                self._check(literal, f"module {module.name!r}")
        for goal in network.goals:
            for literal in (*goal.condition, *goal.relevance):
                self._check(literal, f"goal {goal.name!r}")

        # Links, as lists per receiving module k. Goal links: (goal g, ex, sign);
        # module links: (source l, literal q of l's precondition, ex, sign); sign +1 activates.
        # holders[q]: the modules l whose precondition holds the literal q (each l once)
        holders: dict[Literal, list[int]] = {}
        for l, other in enumerate(network.modules):
            for q in set(other.precondition):
                holders.setdefault(q, []).append(l)
        self.goal_links: list[list[tuple[int, float, int]]] = []
        self.module_links: list[list[tuple[int, Literal, float, int]]] = []
        for k, module in enumerate(network.modules):
            goal_links: list[tuple[int, float, int]] = []
            module_links: list[tuple[int, Literal, float, int]] = []
            for effect in module.effects:
                for g, goal in enumerate(network.goals):
                    condition = set(goal.condition)
                    if effect.literal in condition:  # goal link
                        goal_links.append((g, effect.probability, +1))
                    if effect.literal.inverse() in condition:  # protected-goal link
                        goal_links.append((g, effect.probability, -1))
                for l in holders.get(effect.literal, []):  # successor link: the effect equals q
                    if l != k:
                        module_links.append((l, effect.literal, effect.probability, +1))
                inverse = effect.literal.inverse()
                for l in holders.get(inverse, []):  # conflictor link: the effect is the inverse of q
                    if l != k:
                        module_links.append((l, inverse, effect.probability, -1))
            self.goal_links.append(goal_links)
            self.module_links.append(module_links)

        self.resource_capacity: dict[str, float] = {
            resource.name: float(resource.capacity) for resource in network.resources
        }
        if any(not module.resources for module in network.modules):
            self.resource_capacity.setdefault(GLOBAL_RESOURCE, math.inf)
        self.needs: list[dict[str, float]] = []
        for module in network.modules:
            needs = {name: float(units) for name, units in module.resources.items()} or {GLOBAL_RESOURCE: 1.0}
            for name in needs:
                if name not in self.resource_capacity:
                    raise EngineError(f"module {module.name!r}: unknown resource {name!r}")
            self.needs.append(needs)
        self.reset()

    def _check(self, literal: Literal, where: str) -> None:
        if literal.proposition not in self._index:
            raise EngineError(f"{where}: unknown proposition {literal.proposition!r}")

    def reset(self) -> None:
        """Forget all activation; every threshold back to theta."""
        goals = len(self.network.goals)
        self.A: list[list[float]] = [[0.0] * goals for _ in self.network.modules]
        self.a: list[float] = [0.0 for _ in self.network.modules]
        self.theta: dict[str, float] = {name: float(self.parameters.theta) for name in self.resource_capacity}

    @property
    def module_names(self) -> tuple[str, ...]:
        """Module names in network order."""
        return tuple(module.name for module in self.network.modules)

    @property
    def proposition_names(self) -> tuple[str, ...]:
        """Proposition names in truth-vector order."""
        return tuple(proposition.name for proposition in self.network.propositions)

    @property
    def thresholds(self) -> dict[str, float]:
        """Current threshold per resource."""
        return dict(self.theta)

    @property
    def activation(self) -> npt.NDArray[np.float64]:
        """Total activation a per module."""
        return np.array(self.a, dtype=np.float64)

    @property
    def goal_activation(self) -> npt.NDArray[np.float64]:
        """A_k[g], shape (modules, goals)."""
        return np.array(self.A, dtype=np.float64).reshape(len(self.network.modules), len(self.network.goals))

    def _tau(self, literal: Literal, truth: list[float]) -> float:
        value = truth[self._index[literal.proposition]]
        return 1.0 - value if literal.negated else value

    def _conjunction(self, literals: tuple[Literal, ...], truth: list[float]) -> float:
        result = 1.0
        for literal in literals:
            if self.parameters.t_norm == "product":
                result = result * self._tau(literal, truth)
            else:
                result = min(result, self._tau(literal, truth))
        return result

    def _sigma(self, x: float) -> float:
        parameters = self.parameters
        if not parameters.sigmoid:
            return x
        return 1.0 / (1.0 + math.exp(parameters.sigmoid_lambda * (parameters.sigmoid_mu - x)))

    def _spreading_step(self, truth: list[float]) -> tuple[list[float], list[float]]:
        parameters = self.parameters
        gamma, delta = parameters.gamma, parameters.delta
        network = self.network
        e = [self._conjunction(module.precondition, truth) for module in network.modules]
        u = [
            goal_strength(self._conjunction(goal.relevance, truth), goal.importance, parameters.p)
            for goal in network.goals
        ]
        # synchronous: read a copy of the previous step; in place: read self.A as it is rewritten
        previous = [row[:] for row in self.A] if parameters.synchronous else self.A
        for k in range(len(network.modules)):
            row: list[float] = []
            for g in range(len(network.goals)):
                contributions: list[float] = []
                for goal, ex, sign in self.goal_links[k]:
                    if goal == g:
                        weight = gamma * ex if sign > 0 else -delta * ex
                        contributions.append(weight * u[g])
                for l, q, ex, sign in self.module_links[k]:
                    source = self._sigma(previous[l][g])
                    if sign > 0:  # successor: +gamma sigma(A_l[g]) ex (1 - tau(q))
                        contributions.append(gamma * ex * (1.0 - self._tau(q, truth)) * source)
                    else:  # conflictor: -delta sigma(A_l[g]) ex tau(q)
                        contributions.append(-delta * ex * self._tau(q, truth) * source)
                strongest = 0.0
                for contribution in contributions:
                    # largest |x|; on equal |x| the larger x, so the listing order never matters
                    if abs(contribution) > abs(strongest) or (
                        abs(contribution) == abs(strongest) and contribution > strongest
                    ):
                        strongest = contribution
                row.append(strongest)
            self.A[k] = row
        h = []
        for k in range(len(network.modules)):
            self.a[k] = parameters.beta * self.a[k] + sum(self.A[k])
            h.append(self.a[k] * e[k])
        return e, h

    def _pass(self, h: list[float]) -> list[int]:
        selection = select(h, self.needs, self.resource_capacity, self.theta, self.parameters)
        self.theta = selection.thresholds
        return list(selection.ran)

    def _advance(self, truth: npt.ArrayLike, steps_allowed: int) -> Tick:
        values = [float(value) for value in np.asarray(truth, dtype=np.float64).reshape(-1)]
        if len(values) != len(self.network.propositions):
            raise EngineError(f"truth must have {len(self.network.propositions)} values, got {len(values)}")
        steps = 0
        ran: list[int] = []
        e: list[float] = []
        h: list[float] = []
        while steps < steps_allowed:
            e, h = self._spreading_step(values)
            steps += 1
            ran = self._pass(h)
            if ran:
                break
        return Tick(
            ran=tuple(ran),
            activation=self.activation,
            executability=np.array(e, dtype=np.float64),
            execution_value=np.array(h, dtype=np.float64),
            thresholds=self.thresholds,
            steps=steps,
        )

    def tick(self, truth: npt.ArrayLike) -> Tick:
        """One control tick: up to N_max spreading steps + passes, until a module runs."""
        return self._advance(truth, int(self.parameters.max_steps))

    def step(self, truth: npt.ArrayLike) -> Tick:
        """Exactly one spreading step and one resource pass."""
        return self._advance(truth, 1)
