"""The Extended Behavior Network engine: activation spreading and resource selection (``EBN_SPEC.md``).

:class:`Engine` compiles a network to arrays once; a control tick then runs in one compiled call
(numba, cached on disk) with no per-module Python loop: up to N_max synchronous spreading steps,
each followed by one resource pass, stopping at the first pass in which a module runs. Activations
and thresholds persist from tick to tick until :meth:`Engine.reset`.

The arithmetic is done in the same order as :mod:`ebn_core.reference_engine` (the oracle of the
tests), so both give the same numbers and, above all, the same strongest path when two
contributions are equally strong.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Final

import numpy as np
import numpy.typing as npt

from ebn_core.links import Links, build_links
from ebn_core.logic import check_t_norm
from ebn_core.network import GLOBAL_RESOURCE, Network, Parameters

try:
    from numba import njit
except ImportError:  # pragma: no cover - numba is pinned; this keeps the engine usable without it
    def njit(*_args: Any, **_kwargs: Any) -> Callable[[Callable[..., Any]], Callable[..., Any]]:  # type: ignore[no-redef]
        def identity(function: Callable[..., Any]) -> Callable[..., Any]:
            return function

        return identity


FloatArray = npt.NDArray[np.float64]
DECAY_RULES: Final = ("multiplicative", "subtractive")
SELECTION_MODES: Final = ("concurrent", "sequential")


class EngineError(ValueError):
    """A network or parameters the engine cannot run (unknown names, bad switches, bad input)."""


@dataclass(frozen=True)
class Tick:
    """The outcome of one control tick (or one :meth:`Engine.step`).

    ``ran`` holds the indices of the modules that ran, in binding order; ``activation`` (a),
    ``executability`` (e) and ``execution_value`` (h) are those of the last spreading step, one per
    module; ``thresholds`` the resource thresholds after the last pass; ``steps`` how many
    spreading steps the tick took.
    """

    ran: tuple[int, ...]
    activation: FloatArray
    executability: FloatArray
    execution_value: FloatArray
    thresholds: dict[str, float]
    steps: int


def check_parameters(parameters: Parameters) -> None:
    """Raise :class:`EngineError` when a switch of ``parameters`` has an unknown value."""
    try:
        check_t_norm(parameters.t_norm)
    except ValueError as error:
        raise EngineError(str(error)) from None
    if parameters.decay not in DECAY_RULES:
        raise EngineError(f"unknown decay {parameters.decay!r}; expected one of {', '.join(DECAY_RULES)}")
    if parameters.selection not in SELECTION_MODES:
        raise EngineError(
            f"unknown selection {parameters.selection!r}; expected one of {', '.join(SELECTION_MODES)}"
        )
    if parameters.max_steps < 1:
        raise EngineError(f"max_steps must be at least 1, not {parameters.max_steps}")


def goal_strength(relevance: float, importance: float, p: float) -> float:
    """u_g = (r * i) ** (2 p): the goal's strength from its relevance r and importance i."""
    return float((relevance * importance) ** (2.0 * p))


@njit(cache=True)
def _executability(literal_truth, precondition, product):  # type: ignore[no-untyped-def]
    """e_k = t-norm of the precondition literals (index -1 pads a row; empty -> 1)."""
    modules, width = precondition.shape
    e = np.ones(modules)
    for k in range(modules):
        value = 1.0
        for column in range(width):
            literal = precondition[k, column]
            if literal < 0:
                break
            if product:
                value *= literal_truth[literal]
            elif literal_truth[literal] < value:
                value = literal_truth[literal]
        e[k] = value
    return e


@njit(cache=True)
def _stronger(candidate, best):  # type: ignore[no-untyped-def]
    """The strongest-path order: larger |x|; on equal |x| the larger x (so order never matters)."""
    a = abs(candidate)
    b = abs(best)
    return a > b or (a == b and candidate > best)


@njit(cache=True)
def _goal_base(modules, goals, goal_module, goal_goal, goal_weight, strength):  # type: ignore[no-untyped-def]
    """Strongest goal / protected-goal contribution per (module, goal); constant within a tick."""
    base = np.zeros((modules, goals))
    for i in range(len(goal_module)):
        k = goal_module[i]
        g = goal_goal[i]
        contribution = goal_weight[i] * strength[g]
        if _stronger(contribution, base[k, g]):
            base[k, g] = contribution
    return base


@njit(cache=True)
def _spread(  # type: ignore[no-untyped-def]
    base, link_target, link_source, link_factor, goal_activation, activation, e, h,
    beta, sigmoid, sigmoid_lambda, sigmoid_mu, scratch,
):
    """One synchronous spreading step; updates goal_activation, activation, h in place."""
    modules, goals = base.shape
    if sigmoid:
        for k in range(modules):
            for g in range(goals):
                scratch[k, g] = 1.0 / (1.0 + math.exp(sigmoid_lambda * (sigmoid_mu - goal_activation[k, g])))
    else:
        scratch[:, :] = goal_activation
    goal_activation[:, :] = base
    for i in range(len(link_target)):
        k = link_target[i]
        l = link_source[i]
        factor = link_factor[i]
        for g in range(goals):
            contribution = factor * scratch[l, g]
            if _stronger(contribution, goal_activation[k, g]):
                goal_activation[k, g] = contribution
    for k in range(modules):
        total = 0.0
        for g in range(goals):
            total += goal_activation[k, g]
        activation[k] = beta * activation[k] + total
        h[k] = activation[k] * e[k]


@njit(cache=True)
def _select(  # type: ignore[no-untyped-def]
    h, need_start, need_resource, need_units, capacities, thresholds,
    theta, theta_decay, subtractive, threshold_floor, epsilon, sequential, ran,
):
    """One resource pass over execution values h; returns how many modules ran (written to ran).

    Candidates (h >= epsilon) in descending h, ties by module order; a candidate runs when for
    every resource it needs h > theta_rho and enough units are free, binding all or nothing.
    Afterwards bound resources reset to theta and resources a tried candidate needed but that
    stayed unbound decay (multiplicatively or subtractively, not below the floor).
    """
    resources = len(capacities)
    free = capacities.copy()
    bound = np.zeros(resources, dtype=np.bool_)
    needed = np.zeros(resources, dtype=np.bool_)
    count = 0
    candidates = np.nonzero(h >= epsilon)[0]
    order = candidates[np.argsort(-h[candidates], kind="mergesort")]
    for k in order:
        runs = True
        for i in range(need_start[k], need_start[k + 1]):
            resource = need_resource[i]
            needed[resource] = True
            if not (h[k] > thresholds[resource] and free[resource] >= need_units[i]):
                runs = False
        if runs:
            for i in range(need_start[k], need_start[k + 1]):
                resource = need_resource[i]
                free[resource] -= need_units[i]
                bound[resource] = True
            ran[count] = k
            count += 1
            if sequential:
                break
    for resource in range(resources):
        if bound[resource]:
            thresholds[resource] = theta
        elif needed[resource]:
            value = thresholds[resource] - theta_decay if subtractive else thresholds[resource] * theta_decay
            thresholds[resource] = max(value, threshold_floor)
    return count


@njit(cache=True)
def _run(  # type: ignore[no-untyped-def]
    steps_allowed, base, link_target, link_source, link_factor, goal_activation, activation, e, h,
    beta, sigmoid, sigmoid_lambda, sigmoid_mu,
    need_start, need_resource, need_units, capacities, thresholds,
    theta, theta_decay, subtractive, threshold_floor, epsilon, sequential, ran,
):
    """Up to ``steps_allowed`` (spreading step + pass); returns (steps taken, modules that ran)."""
    scratch = np.empty_like(goal_activation)
    for step in range(steps_allowed):
        _spread(
            base, link_target, link_source, link_factor, goal_activation, activation, e, h,
            beta, sigmoid, sigmoid_lambda, sigmoid_mu, scratch,
        )
        count = _select(
            h, need_start, need_resource, need_units, capacities, thresholds,
            theta, theta_decay, subtractive, threshold_floor, epsilon, sequential, ran,
        )
        if count > 0:
            return step + 1, count
    return steps_allowed, 0


class Engine:
    """Runs one Extended Behavior Network: truth values in, the modules that run out.

    The network is compiled to arrays once (links from :func:`ebn_core.links.build_links`);
    ``parameters`` default to the network's own. Modules that declare no resource use the implicit
    global resource (:data:`ebn_core.network.GLOBAL_RESOURCE`, unlimited capacity).
    """

    def __init__(self, network: Network, parameters: Parameters | None = None):
        self.network = network
        self.parameters = parameters if parameters is not None else network.parameters
        check_parameters(self.parameters)
        try:
            self.links: Links = build_links(network)
        except ValueError as error:
            raise EngineError(str(error)) from None
        self._compile()
        self.reset()

    def _compile(self) -> None:
        network, parameters = self.network, self.parameters
        index = network.proposition_index()
        propositions = len(network.propositions)
        self._propositions = propositions

        def literal_index(proposition: str, negated: bool, where: str) -> int:
            if proposition not in index:
                raise EngineError(f"{where}: unknown proposition {proposition!r}")
            # literal truth vector: tau(p) at p, 1 - tau(p) at P + p
            return index[proposition] + (propositions if negated else 0)

        modules = network.modules
        width = max((len(module.precondition) for module in modules), default=0)
        precondition = np.full((len(modules), max(width, 1)), -1, dtype=np.int32)
        for k, module in enumerate(modules):
            for column, literal in enumerate(module.precondition):
                precondition[k, column] = literal_index(
                    literal.proposition, literal.negated, f"module {module.name!r} precondition"
                )
        self._precondition = precondition
        self._product = parameters.t_norm == "product"

        self._relevance = [
            [
                literal_index(literal.proposition, literal.negated, f"goal {goal.name!r} relevance")
                for literal in goal.relevance
            ]
            for goal in network.goals
        ]
        self._importance = [float(goal.importance) for goal in network.goals]

        gamma, delta = parameters.gamma, parameters.delta
        links = self.links
        self._goal_module = np.concatenate([links.goal.module, links.protected_goal.module]).astype(np.int64)
        self._goal_goal = np.concatenate([links.goal.goal, links.protected_goal.goal]).astype(np.int64)
        # same order of multiplication as the reference: (gamma * ex) * u and (-delta * ex) * u
        self._goal_weight = np.concatenate(
            [gamma * links.goal.probability, -delta * links.protected_goal.probability]
        )
        successor, conflictor = links.successor, links.conflictor
        target = np.concatenate([successor.target, conflictor.target]).astype(np.int64)
        order = np.argsort(target, kind="stable")  # grouped by target: writes stay local
        self._link_target = target[order]
        self._link_source = np.concatenate([successor.source, conflictor.source]).astype(np.int64)[order]
        q_literal = np.concatenate([
            successor.proposition + np.where(successor.negated, propositions, 0),
            conflictor.proposition + np.where(conflictor.negated, propositions, 0),
        ]).astype(np.int64)
        self._link_literal = q_literal[order]
        self._link_weight = np.concatenate(
            [gamma * successor.probability, -delta * conflictor.probability]
        )[order]
        self._link_is_successor = np.concatenate(
            [np.ones(len(successor), dtype=np.bool_), np.zeros(len(conflictor), dtype=np.bool_)]
        )[order]

        declared = {resource.name: resource for resource in network.resources}
        names: list[str] = [resource.name for resource in network.resources]
        capacities: list[float] = [float(resource.capacity) for resource in network.resources]
        if any(not module.resources for module in modules) and GLOBAL_RESOURCE not in declared:
            names.append(GLOBAL_RESOURCE)
            capacities.append(math.inf)
        position = {name: r for r, name in enumerate(names)}
        need_start = [0]
        need_resource: list[int] = []
        need_units: list[float] = []
        for module in modules:
            needs = dict(module.resources) or {GLOBAL_RESOURCE: 1}
            for resource, units in needs.items():
                if resource not in position:
                    raise EngineError(f"module {module.name!r}: unknown resource {resource!r}")
                need_resource.append(position[resource])
                need_units.append(float(units))
            need_start.append(len(need_resource))
        self._resource_names = tuple(names)
        self._capacities = np.asarray(capacities, dtype=np.float64)
        self._need_start = np.asarray(need_start, dtype=np.int64)
        self._need_resource = np.asarray(need_resource, dtype=np.int64)
        self._need_units = np.asarray(need_units, dtype=np.float64)
        self._module_names = tuple(module.name for module in modules)
        self._proposition_names = tuple(proposition.name for proposition in network.propositions)

    def reset(self) -> None:
        """Forget all activation and set every threshold back to theta."""
        modules, goals = len(self.network.modules), len(self.network.goals)
        self._goal_activation = np.zeros((modules, goals), dtype=np.float64)
        self._activation = np.zeros(modules, dtype=np.float64)
        self._thresholds = np.full(len(self._resource_names), float(self.parameters.theta), dtype=np.float64)

    @property
    def module_names(self) -> tuple[str, ...]:
        """Module names in network order (the indices of :attr:`Tick.ran`)."""
        return self._module_names

    @property
    def proposition_names(self) -> tuple[str, ...]:
        """Proposition names in the order :meth:`tick` expects truth values."""
        return self._proposition_names

    @property
    def resource_names(self) -> tuple[str, ...]:
        """Resources the engine tracks (declared ones, then the global one when used)."""
        return self._resource_names

    @property
    def thresholds(self) -> dict[str, float]:
        """Current threshold theta_rho per resource."""
        pairs = zip(self._resource_names, self._thresholds, strict=True)
        return {name: float(value) for name, value in pairs}

    @property
    def activation(self) -> FloatArray:
        """Total activation a per module (a copy)."""
        return self._activation.copy()

    @property
    def goal_activation(self) -> FloatArray:
        """Activation per module and goal, A_k[g], shape (modules, goals) (a copy)."""
        return self._goal_activation.copy()

    def _literal_truth(self, truth: npt.ArrayLike) -> FloatArray:
        values = np.asarray(truth, dtype=np.float64)
        if values.shape != (self._propositions,):
            raise EngineError(f"truth must have shape ({self._propositions},), got {values.shape}")
        return np.concatenate([values, 1.0 - values])

    def _strengths(self, literal_truth: FloatArray) -> FloatArray:
        product = self._product
        strengths = np.zeros(len(self._importance), dtype=np.float64)
        for g, (literals, importance) in enumerate(zip(self._relevance, self._importance, strict=True)):
            relevance = 1.0
            for literal in literals:
                value = float(literal_truth[literal])
                relevance = relevance * value if product else min(relevance, value)
            strengths[g] = goal_strength(relevance, importance, self.parameters.p)
        return strengths

    def _advance(self, truth: npt.ArrayLike, steps_allowed: int) -> Tick:
        parameters = self.parameters
        literal_truth = self._literal_truth(truth)
        e = _executability(literal_truth, self._precondition, self._product)
        base = _goal_base(
            len(self._module_names), len(self._importance),
            self._goal_module, self._goal_goal, self._goal_weight, self._strengths(literal_truth),
        )
        q_truth = literal_truth[self._link_literal]
        # (gamma ex)(1 - tau(q)) for successors, (-delta ex) tau(q) for conflictors: fixed in a tick
        link_factor = self._link_weight * np.where(self._link_is_successor, 1.0 - q_truth, q_truth)
        h = np.zeros(len(self._module_names), dtype=np.float64)
        ran = np.zeros(len(self._module_names), dtype=np.int64)
        steps, count = _run(
            steps_allowed, base, self._link_target, self._link_source, link_factor,
            self._goal_activation, self._activation, e, h,
            float(parameters.beta), bool(parameters.sigmoid),
            float(parameters.sigmoid_lambda), float(parameters.sigmoid_mu),
            self._need_start, self._need_resource, self._need_units, self._capacities, self._thresholds,
            float(parameters.theta), float(parameters.theta_decay), parameters.decay == "subtractive",
            float(parameters.threshold_floor), float(parameters.epsilon),
            parameters.selection == "sequential", ran,
        )
        return Tick(
            ran=tuple(int(k) for k in ran[:count]),
            activation=self._activation.copy(),
            executability=e,
            execution_value=h,
            thresholds=self.thresholds,
            steps=int(steps),
        )

    def tick(self, truth: npt.ArrayLike) -> Tick:
        """One control tick: up to N_max spreading steps + passes, until a module runs."""
        return self._advance(truth, int(self.parameters.max_steps))

    def step(self, truth: npt.ArrayLike) -> Tick:
        """Exactly one spreading step and one resource pass."""
        return self._advance(truth, 1)
