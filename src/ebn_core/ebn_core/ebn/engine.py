"""The Extended Behavior Network engine: activation spreading and resource selection (``EBN_SPEC.md``).

:class:`Engine` compiles a network to arrays once; a control tick then runs in one compiled call
(numba, cached on disk) with no per-module Python loop: up to N_max spreading steps (synchronous,
or in place with ``Parameters.synchronous=False``), each followed by one resource pass, stopping at
the first pass in which a module runs. Activations and thresholds persist from tick to tick until
:meth:`Engine.reset`. Synchronous steps spread through the precondition literals (a step's cost
grows with the modules, not with their links: see :class:`Engine`'s ``spreading``).

The arithmetic is done in the same order as :mod:`ebn_core.ebn.reference_engine` (the oracle of the
tests), so both give the same numbers and, above all, the same strongest path when two
contributions are equally strong.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Final

import numpy as np
import numpy.typing as npt

from ebn_core.ebn.jit import njit
from ebn_core.ebn.links import Links, build_links
from ebn_core.ebn.logic import check_t_norm
from ebn_core.ebn.network import GLOBAL_RESOURCE, Literal, Network, Parameters

FloatArray = npt.NDArray[np.float64]
DECAY_RULES: Final = ("multiplicative", "subtractive")
SELECTION_MODES: Final = ("concurrent", "sequential")
LITERALS: Final = "literals"
LINKS: Final = "links"
SPREADING_MODES: Final = (LITERALS, LINKS)
# By default synchronous steps spread through the literals when the network has at least this
# many module links per entry and holder they read instead; below it the per-link passes (four
# goals per pass over the links) are faster. Measured (CPU per tick, spreading="literals" /
# "links"): the striker's EBN, 165 modules and 4 links per entry/holder: 82 / 63 us; synthetic
# trivial networks at 8, 15, 30, 60 links per entry/holder: 43 / 30, 66 / 69, 84 / 186, 158 /
# 1015 us; the striker's trivial network of 30 demonstrations (81): 338 / 4547 us.
LINKS_PER_LITERAL_READ: Final = 12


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


# The kernels below are compiled by numba, which types them from the arrays they are called with
# (float64 values, int32/int64 indices, bool switches); mypy sees them as untyped functions.


@njit(cache=True)
def _conjunctions(literal_truth, rows, product):  # type: ignore[no-untyped-def]
    """The t-norm of each row of literal indices (-1 pads a row; an empty row is true)."""
    count, width = rows.shape
    result = np.ones(count)
    for row in range(count):
        value = 1.0
        for column in range(width):
            literal = rows[row, column]
            if literal < 0:
                break
            value = value * literal_truth[literal] if product else min(value, literal_truth[literal])
        result[row] = value
    return result


@njit(cache=True)
def _candidates(h, epsilon):  # type: ignore[no-untyped-def]
    """Modules with h >= epsilon in descending h, ties in module order (a stable merge sort).

    Written out rather than np.argsort: numba compiles this in a fraction of the time.
    """
    count = 0
    for k in range(len(h)):
        if h[k] >= epsilon:
            count += 1
    order = np.empty(count, dtype=np.int64)
    count = 0
    for k in range(len(h)):
        if h[k] >= epsilon:
            order[count] = k
            count += 1
    buffer = np.empty(count, dtype=np.int64)
    width = 1
    while width < count:
        for low in range(0, count, 2 * width):
            middle = min(low + width, count)
            high = min(low + 2 * width, count)
            left, right, out = low, middle, low
            while left < middle and right < high:
                # take from the right run only when strictly larger: equal h keep their order
                if h[order[right]] > h[order[left]]:
                    buffer[out] = order[right]
                    right += 1
                else:
                    buffer[out] = order[left]
                    left += 1
                out += 1
            while left < middle:
                buffer[out] = order[left]
                left += 1
                out += 1
            while right < high:
                buffer[out] = order[right]
                right += 1
                out += 1
        order, buffer = buffer, order
        width *= 2
    return order


@njit(cache=True)
def _select(  # type: ignore[no-untyped-def]
    h, need_start, need_resource, need_units, capacities, thresholds, settings, switches, ran, free
):
    """One resource pass over execution values h; returns how many modules ran (written to ran).

    Candidates (h >= epsilon) in descending h, ties by module order; a candidate runs when for
    every resource it needs h > theta_rho and enough units are free, binding all or nothing.
    Afterwards bound resources reset to theta, and resources that a tried candidate needed but
    that stayed unbound decay (multiplicatively or subtractively, not below the floor).
    """
    theta, theta_decay, threshold_floor, epsilon = settings[4], settings[5], settings[6], settings[7]
    subtractive, sequential = switches[2], switches[3]
    resources = len(capacities)
    # plain loops instead of array expressions: they compile much faster
    bound = np.empty(resources, dtype=np.bool_)
    needed = np.empty(resources, dtype=np.bool_)
    for resource in range(resources):
        free[resource] = capacities[resource]
        bound[resource] = False
        needed[resource] = False
    count = 0
    for k in _candidates(h, epsilon):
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
def _sigma(value, sigmoid, sigmoid_lambda, sigmoid_mu):  # type: ignore[no-untyped-def]
    """sigma(A): the identity, or the sigmoid 1 / (1 + exp(lambda (mu - A)))."""
    if sigmoid:
        return 1.0 / (1.0 + math.exp(sigmoid_lambda * (sigmoid_mu - value)))
    return value


@njit(cache=True)
def _strongest_four_goals(  # type: ignore[no-untyped-def]
    g, base_positive, base_negative, module_group_start, active_group, active_factor,
    group_link_start, link_source, link_weight,
    source, goal_activation, in_place, sigmoid, sigmoid_lambda, sigmoid_mu,
):
    """A_k[g'] for every module k and the four goals g' = g .. g + 3.

    For each goal the strongest of the module's goal and module contributions (largest |x|, its
    sign kept): the larger of the largest positive and the most negative contribution, the
    positive one on a tie; both start at 0, the value of a module without links. A module's links
    come in groups of one literal q, whose factor F (1 - tau(q) or tau(q)) is common: only the
    groups with F != 0 are listed (``active_group``, per module from ``module_group_start``), and a
    link contributes (weight F) sigma(A_l[g']), the reference's product. A link of factor 0 would
    contribute 0, which never changes the strongest positive (>= 0) or most negative (<= 0) one;
    max and min do not depend on the order of the links, so the numbers are the reference's.
    One pass over the links serves four goals (large networks are bound by reading the links
    from memory). In place (not synchronous), a module's new value is what the modules after it read.
    """
    modules = len(module_group_start) - 1
    for k in range(modules):
        p0 = base_positive[k, g]
        n0 = base_negative[k, g]
        p1 = base_positive[k, g + 1]
        n1 = base_negative[k, g + 1]
        p2 = base_positive[k, g + 2]
        n2 = base_negative[k, g + 2]
        p3 = base_positive[k, g + 3]
        n3 = base_negative[k, g + 3]
        for a in range(module_group_start[k], module_group_start[k + 1]):
            group = active_group[a]
            factor_of_group = active_factor[a]
            for i in range(group_link_start[group], group_link_start[group + 1]):
                factor = link_weight[i] * factor_of_group
                l = link_source[i]
                c0 = factor * source[l, g]
                c1 = factor * source[l, g + 1]
                c2 = factor * source[l, g + 2]
                c3 = factor * source[l, g + 3]
                p0 = max(p0, c0)
                n0 = min(n0, c0)
                p1 = max(p1, c1)
                n1 = min(n1, c1)
                p2 = max(p2, c2)
                n2 = min(n2, c2)
                p3 = max(p3, c3)
                n3 = min(n3, c3)
        goal_activation[k, g] = p0 if p0 >= -n0 else n0
        goal_activation[k, g + 1] = p1 if p1 >= -n1 else n1
        goal_activation[k, g + 2] = p2 if p2 >= -n2 else n2
        goal_activation[k, g + 3] = p3 if p3 >= -n3 else n3
        if in_place:
            for j in range(4):
                source[k, g + j] = _sigma(goal_activation[k, g + j], sigmoid, sigmoid_lambda, sigmoid_mu)


@njit(cache=True)
def _strongest_one_goal(  # type: ignore[no-untyped-def]
    g, base_positive, base_negative, module_group_start, active_group, active_factor,
    group_link_start, link_source, link_weight,
    source, goal_activation, in_place, sigmoid, sigmoid_lambda, sigmoid_mu,
):
    """:func:`_strongest_four_goals` for goal g alone, in four independent max/min chains (one chain
    would be bound by its latency)."""
    modules = len(module_group_start) - 1
    for k in range(modules):
        p0 = base_positive[k, g]
        n0 = base_negative[k, g]
        p1 = p2 = p3 = 0.0
        n1 = n2 = n3 = 0.0
        for a in range(module_group_start[k], module_group_start[k + 1]):
            group = active_group[a]
            factor_of_group = active_factor[a]
            i = group_link_start[group]
            end = group_link_start[group + 1]
            while i + 4 <= end:
                c0 = (link_weight[i] * factor_of_group) * source[link_source[i], g]
                c1 = (link_weight[i + 1] * factor_of_group) * source[link_source[i + 1], g]
                c2 = (link_weight[i + 2] * factor_of_group) * source[link_source[i + 2], g]
                c3 = (link_weight[i + 3] * factor_of_group) * source[link_source[i + 3], g]
                p0 = max(p0, c0)
                p1 = max(p1, c1)
                p2 = max(p2, c2)
                p3 = max(p3, c3)
                n0 = min(n0, c0)
                n1 = min(n1, c1)
                n2 = min(n2, c2)
                n3 = min(n3, c3)
                i += 4
            while i < end:
                c0 = (link_weight[i] * factor_of_group) * source[link_source[i], g]
                p0 = max(p0, c0)
                n0 = min(n0, c0)
                i += 1
        positive = max(max(p0, p1), max(p2, p3))
        negative = min(min(n0, n1), min(n2, n3))
        goal_activation[k, g] = positive if positive >= -negative else negative
        if in_place:
            source[k, g] = _sigma(goal_activation[k, g], sigmoid, sigmoid_lambda, sigmoid_mu)


@njit(cache=True)
def _strongest_two_goals(  # type: ignore[no-untyped-def]
    g, base_positive, base_negative, module_group_start, active_group, active_factor,
    group_link_start, link_source, link_weight,
    source, goal_activation, in_place, sigmoid, sigmoid_lambda, sigmoid_mu,
):
    """:func:`_strongest_four_goals` for goals g and g + 1."""
    modules = len(module_group_start) - 1
    h = g + 1
    for k in range(modules):
        pg0 = base_positive[k, g]
        ng0 = base_negative[k, g]
        ph0 = base_positive[k, h]
        nh0 = base_negative[k, h]
        for a in range(module_group_start[k], module_group_start[k + 1]):
            group = active_group[a]
            factor_of_group = active_factor[a]
            for i in range(group_link_start[group], group_link_start[group + 1]):
                factor = link_weight[i] * factor_of_group
                l = link_source[i]
                cg0 = factor * source[l, g]
                ch0 = factor * source[l, h]
                pg0 = max(pg0, cg0)
                ng0 = min(ng0, cg0)
                ph0 = max(ph0, ch0)
                nh0 = min(nh0, ch0)
        goal_activation[k, g] = pg0 if pg0 >= -ng0 else ng0
        goal_activation[k, h] = ph0 if ph0 >= -nh0 else nh0
        if in_place:
            source[k, g] = _sigma(goal_activation[k, g], sigmoid, sigmoid_lambda, sigmoid_mu)
            source[k, h] = _sigma(goal_activation[k, h], sigmoid, sigmoid_lambda, sigmoid_mu)


@njit(cache=True)
def _strongest_through_literals(  # type: ignore[no-untyped-def]
    base_positive, base_negative, entry_start, active_entry, active_factor, entry_literal, entry_self,
    literal_needed, holder_start, holder_module, source, goal_activation,
    best, best_module, second, worst, worst_module, second_worst,
):
    """A_k[g] for every module k and goal g, factorised through the literals (synchronous only).

    A module link l -> k of literal q contributes F sigma(A_l[g]) with F = (weight) times the
    tick's factor of q (1 - tau(q) or tau(q)), the same F for every holder l of q in its
    precondition: k's effect j is linked to all of them but k itself. Rounding is monotone, so
    for F > 0 the largest of the F sigma(A_l[g]) is F times the largest sigma(A_l[g]) and the
    smallest F times the smallest, exchanged for F < 0: bit for bit the values the per-link
    passes take as max and min. So each literal's holders are read once per step (their largest
    and smallest sigma(A_l[g]), and the runners-up for the one holder that is k itself), and
    each module reads one entry per effect and link kind instead of one per link: a trivial
    network's millions of links become its modules' precondition literals.
    """
    literals, goals = best.shape
    for q in range(literals):
        if not literal_needed[q]:
            continue
        for g in range(goals):
            high, runner_up, high_module = -np.inf, -np.inf, -1
            low, runner_down, low_module = np.inf, np.inf, -1
            for i in range(holder_start[q], holder_start[q + 1]):
                l = holder_module[i]
                value = source[l, g]
                # equal values fall to the runner-up: it then equals the best
                if value > high:
                    runner_up = high
                    high = value
                    high_module = l
                elif value > runner_up:
                    runner_up = value
                if value < low:
                    runner_down = low
                    low = value
                    low_module = l
                elif value < runner_down:
                    runner_down = value
            best[q, g] = high
            second[q, g] = runner_up
            best_module[q, g] = high_module
            worst[q, g] = low
            second_worst[q, g] = runner_down
            worst_module[q, g] = low_module
    modules = len(entry_start) - 1
    for k in range(modules):
        for g in range(goals):
            positive = base_positive[k, g]
            negative = base_negative[k, g]
            for a in range(entry_start[k], entry_start[k + 1]):
                entry = active_entry[a]
                factor = active_factor[a]
                q = entry_literal[entry]
                high = best[q, g]
                low = worst[q, g]
                if entry_self[entry]:  # k holds q itself: it never links to itself
                    if best_module[q, g] == k:
                        high = second[q, g]
                    if worst_module[q, g] == k:
                        low = second_worst[q, g]
                if factor >= 0.0:
                    positive = max(positive, factor * high)
                    negative = min(negative, factor * low)
                else:
                    positive = max(positive, factor * low)
                    negative = min(negative, factor * high)
            goal_activation[k, g] = positive if positive >= -negative else negative


@njit(cache=True)
def _tick_kernel(  # type: ignore[no-untyped-def]
    truth, steps_allowed,
    precondition, relevance, importance,
    goal_module, goal_goal, goal_weight,
    module_group_start, group_link_start, group_factor_index, link_source, link_weight,
    entry_start, entry_literal, entry_factor_index, entry_weight, entry_self, holder_start, holder_module,
    need_start, need_resource, need_units, capacities,
    goal_activation, activation, thresholds,
    settings, switches,
    e, h, ran,
):
    """Up to ``steps_allowed`` (spreading step + resource pass) for one truth vector.

    Updates goal_activation, activation and thresholds in place, writes e and h of the last step
    and the modules that ran; returns (steps taken, how many ran). Synchronous steps spread
    through the literals (:func:`_strongest_through_literals`: ``entry_*`` and ``holder_*``), in
    place ones over the grouped links (``module_group_start`` .. ``link_weight``), whose values
    change while a step runs.
    """
    beta, p, sigmoid_lambda, sigmoid_mu = settings[0], settings[1], settings[2], settings[3]
    product, sigmoid, in_place, by_literals = switches[0], switches[1], switches[4], switches[5]
    propositions = len(truth)
    modules, goals = goal_activation.shape

    for index in range(propositions):
        if not math.isfinite(truth[index]):
            return -1, 0  # the caller reports it; nothing has been changed
    # Everything that depends only on the situation is computed once per tick.
    literal_truth = np.empty(2 * propositions)
    for index in range(propositions):
        literal_truth[index] = truth[index]
        literal_truth[propositions + index] = 1.0 - truth[index]
    executability = _conjunctions(literal_truth, precondition, product)
    for k in range(modules):
        e[k] = executability[k]
    strength = _conjunctions(literal_truth, relevance, product)
    for g in range(goals):
        strength[g] = (strength[g] * importance[g]) ** (2.0 * p)
    # goal and protected-goal contributions are fixed within a tick (see _strongest_four_goals)
    base_positive = np.zeros((modules, goals))
    base_negative = np.zeros((modules, goals))
    for i in range(len(goal_module)):
        k = goal_module[i]
        g = goal_goal[i]
        contribution = goal_weight[i] * strength[g]
        base_positive[k, g] = max(base_positive[k, g], contribution)
        base_negative[k, g] = min(base_negative[k, g], contribution)
    # A link's factor is (gamma ex)(1 - tau(q)) for a successor and (-delta ex) tau(q) for a
    # conflictor: its weight times an entry of this table of 1 - tau for every literal followed
    # by tau for every literal. The links of a module are grouped by that entry, and it is fixed
    # within a tick: only the groups whose entry is not 0 are kept for the spreading steps (about
    # half of the links in a learned network: a successor whose effect already holds, a
    # conflictor whose condition does not), without reading their links.
    factor_table = np.empty(4 * propositions)
    for index in range(2 * propositions):
        factor_table[index] = 1.0 - literal_truth[index]
        factor_table[2 * propositions + index] = literal_truth[index]
    active_start = np.empty(modules + 1, dtype=np.int64)
    active_group = np.empty(len(group_factor_index), dtype=np.int64)
    active_factor = np.empty(len(group_factor_index))
    kept = 0
    for k in range(modules):
        active_start[k] = kept
        for group in range(module_group_start[k], module_group_start[k + 1]):
            factor = factor_table[group_factor_index[group]]
            if factor != 0.0:
                active_group[kept] = group
                active_factor[kept] = factor
                kept += 1
    active_start[modules] = kept
    # the same for the entries of the synchronous pass (one per effect and link kind), whose
    # factor is the link's weight times the table's entry, in the per-link passes' order
    literals = len(holder_start) - 1
    entry_active_start = np.empty(modules + 1, dtype=np.int64)
    active_entry = np.empty(len(entry_literal), dtype=np.int64)
    active_entry_factor = np.empty(len(entry_literal))
    literal_needed = np.zeros(literals, dtype=np.bool_)
    kept = 0
    for k in range(modules):
        entry_active_start[k] = kept
        for entry in range(entry_start[k], entry_start[k + 1]):
            factor = factor_table[entry_factor_index[entry]]
            if factor != 0.0:
                active_entry[kept] = entry
                active_entry_factor[kept] = entry_weight[entry] * factor
                literal_needed[entry_literal[entry]] = True
                kept += 1
    entry_active_start[modules] = kept
    best = np.empty((literals, goals))
    second = np.empty((literals, goals))
    worst = np.empty((literals, goals))
    second_worst = np.empty((literals, goals))
    best_module = np.empty((literals, goals), dtype=np.int64)
    worst_module = np.empty((literals, goals), dtype=np.int64)

    free = np.empty(len(capacities))
    source = np.empty((modules, goals))  # sigma(A_l[g]) of the previous step
    previous = np.empty((modules, goals))
    # Within a tick the truth is fixed, so a step's A_k[g] depend only on the step before's: once a
    # step leaves every A_k[g] as it found it (bit for bit, the sign of a zero too), every later
    # step of the tick would too, and only a_k, h_k and the thresholds still change. Those steps
    # skip the spreading (a network that stands still runs all N_max steps of every tick). Checked
    # from the second step on: a tick whose first pass runs a module (most) pays nothing for it.
    fixed = False
    for step in range(steps_allowed):
        if not fixed:
            if step > 0:
                for l in range(modules):
                    for g in range(goals):
                        previous[l, g] = goal_activation[l, g]
            # synchronous: every module reads the previous step's A_l[g] (in place: see the passes)
            for l in range(modules):
                for g in range(goals):
                    source[l, g] = _sigma(goal_activation[l, g], sigmoid, sigmoid_lambda, sigmoid_mu)
            if by_literals:
                _strongest_through_literals(
                    base_positive, base_negative, entry_active_start, active_entry, active_entry_factor,
                    entry_literal, entry_self, literal_needed, holder_start, holder_module, source,
                    goal_activation, best, best_module, second, worst, worst_module, second_worst,
                )
            else:
                for g in range(0, goals - 3, 4):
                    _strongest_four_goals(
                        g, base_positive, base_negative, active_start, active_group,
                        active_factor, group_link_start, link_source, link_weight,
                        source, goal_activation, in_place, sigmoid, sigmoid_lambda, sigmoid_mu,
                    )
                if goals % 4 >= 2:
                    _strongest_two_goals(
                        goals - goals % 4, base_positive, base_negative, active_start, active_group,
                        active_factor, group_link_start, link_source, link_weight,
                        source, goal_activation, in_place, sigmoid, sigmoid_lambda, sigmoid_mu,
                    )
                if goals % 2 == 1:
                    _strongest_one_goal(
                        goals - 1, base_positive, base_negative, active_start, active_group,
                        active_factor, group_link_start, link_source, link_weight,
                        source, goal_activation, in_place, sigmoid, sigmoid_lambda, sigmoid_mu,
                    )
            fixed = step > 0
            for l in range(modules if step > 0 else 0):
                for g in range(goals):
                    now, before = goal_activation[l, g], previous[l, g]
                    if now != before or math.copysign(1.0, now) != math.copysign(1.0, before):
                        fixed = False
                        break
                if not fixed:
                    break
        for k in range(modules):
            total = 0.0
            for g in range(goals):
                total += goal_activation[k, g]
            activation[k] = beta * activation[k] + total
            h[k] = activation[k] * e[k]
        count = _select(
            h, need_start, need_resource, need_units, capacities, thresholds, settings, switches, ran, free
        )
        if count > 0:
            return step + 1, count
    return steps_allowed, 0


@dataclass(frozen=True)
class Selection:
    """The outcome of one resource pass: who ran, the thresholds after it, the units left free."""

    ran: tuple[int, ...]
    thresholds: dict[str, float]
    free: dict[str, float]


def select(
    execution_values: Sequence[float],
    needs: Sequence[Mapping[str, int]],
    capacities: Mapping[str, float],
    thresholds: Mapping[str, float],
    parameters: Parameters | None = None,
) -> Selection:
    """One resource pass (the engine's own) over given execution values h, as a pure function.

    ``needs[k]`` maps resource names to the units module k needs (empty: the implicit global
    resource, unlimited, starting at theta unless ``thresholds`` says otherwise).
    """
    parameters = parameters if parameters is not None else Parameters()
    check_parameters(parameters)
    names = list(capacities)
    capacity = [float(capacities[name]) for name in names]
    if any(not need for need in needs) and GLOBAL_RESOURCE not in capacities:
        names.append(GLOBAL_RESOURCE)
        capacity.append(math.inf)
    position = {name: r for r, name in enumerate(names)}
    need_start, need_resource, need_units = [0], [], []
    for k, need in enumerate(needs):
        for name, units in (dict(need) or {GLOBAL_RESOURCE: 1}).items():
            if name not in position:
                raise EngineError(f"module {k}: unknown resource {name!r}")
            need_resource.append(position[name])
            need_units.append(float(units))
        need_start.append(len(need_resource))
    current = np.array([float(thresholds.get(name, parameters.theta)) for name in names], dtype=np.float64)
    h = np.ascontiguousarray(execution_values, dtype=np.float64)
    if h.shape != (len(needs),):
        raise EngineError(f"{len(needs)} modules need {len(needs)} execution values, got shape {h.shape}")
    ran = np.empty(len(needs), dtype=np.int64)
    free = np.empty(len(names), dtype=np.float64)
    count = _select(
        h, np.asarray(need_start, dtype=np.int64), np.asarray(need_resource, dtype=np.int64),
        np.asarray(need_units, dtype=np.float64), np.asarray(capacity, dtype=np.float64), current,
        _settings(parameters), _switches(parameters), ran, free,
    )
    return Selection(
        ran=tuple(ran[:count].tolist()),
        thresholds=dict(zip(names, current.tolist(), strict=True)),
        free=dict(zip(names, free.tolist(), strict=True)),
    )


def _settings(parameters: Parameters) -> FloatArray:
    """The kernel's real-valued parameters, in the order it reads them."""
    return np.array(
        [
            parameters.beta, parameters.p, parameters.sigmoid_lambda, parameters.sigmoid_mu,
            parameters.theta, parameters.theta_decay, parameters.threshold_floor, parameters.epsilon,
        ],
        dtype=np.float64,
    )


def _switches(parameters: Parameters, by_literals: bool = False) -> npt.NDArray[np.bool_]:
    """The kernel's switches: product t-norm, sigmoid, subtractive decay, sequential, in place,
    spreading through the literals (else over the grouped links)."""
    return np.array(
        [
            parameters.t_norm == "product", bool(parameters.sigmoid),
            parameters.decay == "subtractive", parameters.selection == "sequential",
            not parameters.synchronous, by_literals,
        ],
        dtype=np.bool_,
    )


class Engine:
    """Runs one Extended Behavior Network: truth values in, the modules that run out.

    The network is compiled to arrays once; ``parameters`` default to the network's own. Modules
    that declare no resource use the implicit global resource
    (:data:`ebn_core.ebn.network.GLOBAL_RESOURCE`, unlimited capacity).

    ``spreading``: how activation goes from module to module. ``literals`` reads each
    precondition literal's holders once per step and each module one entry per effect and link
    kind (:func:`_strongest_through_literals`): its cost grows with the modules, not with the
    links, which a trivial network has millions of. ``links`` reads the links
    (:func:`ebn_core.ebn.links.build_links`) one by one, grouped per module; in place
    (``synchronous=False``) only that is possible, a module's new activation being read by the
    ones after it in the same step. Both give the same numbers, bit for bit. None (default):
    ``literals`` for synchronous steps where the network has at least
    :data:`LINKS_PER_LITERAL_READ` links per value that reads, else ``links``
    (:attr:`spreading` says which).
    """

    def __init__(
        self, network: Network, parameters: Parameters | None = None, *, spreading: str | None = None
    ):
        self.network = network
        self.parameters = parameters if parameters is not None else network.parameters
        check_parameters(self.parameters)
        if spreading is not None and spreading not in SPREADING_MODES:
            expected = ", ".join(SPREADING_MODES)
            raise EngineError(f"unknown spreading {spreading!r}; expected one of {expected}")
        if spreading == LITERALS and not self.parameters.synchronous:
            raise EngineError("spreading through the literals needs synchronous steps (in place reads links)")
        self._links: Links | None = None
        try:
            # every name is checked here; the module links are built only where they are read
            self._goal_links = build_links(network, module_links=False)
        except ValueError as error:
            raise EngineError(str(error)) from None
        self.spreading = self._compile(spreading)
        self.reset()

    @property
    def links(self) -> Links:
        """All links of the network (:func:`ebn_core.ebn.links.build_links`; built on first use
        where synchronous steps spread through the literals and do not read them)."""
        if self._links is None:
            self._links = build_links(self.network)
        return self._links

    def _compile(self, spreading: str | None) -> str:
        network, parameters = self.network, self.parameters
        index = network.proposition_index()
        propositions = len(network.propositions)
        if len(index) != propositions:
            listed = [proposition.name for proposition in network.propositions]
            duplicate = next(name for name in listed if listed.count(name) > 1)
            raise EngineError(f"proposition {duplicate!r} is listed twice")
        self._propositions = propositions

        def literal_rows(rows: list[tuple[Literal, ...]], where: list[str]) -> npt.NDArray[np.int32]:
            # literal truth vector: tau(p) at p, 1 - tau(p) at P + p; -1 pads a row
            width = max((len(row) for row in rows), default=0)
            table = np.full((len(rows), max(width, 1)), -1, dtype=np.int32)
            for r, row in enumerate(rows):
                for column, literal in enumerate(row):
                    if literal.proposition not in index:
                        raise EngineError(f"{where[r]}: unknown proposition {literal.proposition!r}")
                    table[r, column] = index[literal.proposition] + (propositions if literal.negated else 0)
            return table

        modules = network.modules
        self._precondition = literal_rows(
            [module.precondition for module in modules], [f"module {m.name!r} precondition" for m in modules]
        )
        self._relevance = literal_rows(
            [goal.relevance for goal in network.goals], [f"goal {g.name!r} relevance" for g in network.goals]
        )
        self._importance = np.array([float(goal.importance) for goal in network.goals], dtype=np.float64)

        gamma, delta = float(parameters.gamma), float(parameters.delta)
        links = self._goal_links
        self._goal_module = np.concatenate([links.goal.module, links.protected_goal.module]).astype(np.int32)
        self._goal_goal = np.concatenate([links.goal.goal, links.protected_goal.goal]).astype(np.int32)
        # same order of multiplication as the reference: (gamma ex) u and (-delta ex) u
        self._goal_weight = np.concatenate(
            [gamma * links.goal.probability, -delta * links.protected_goal.probability]
        )
        module_links = self._compile_entries(index)
        work = len(self._entry_literal) + len(self._holder_module)
        if spreading is None:  # through the literals where that reads fewer values
            by_literals = parameters.synchronous and module_links >= LINKS_PER_LITERAL_READ * work
            spreading = LITERALS if by_literals else LINKS
        if spreading == LITERALS:
            self._compile_groups(None)
        else:
            self._compile_entries(None)
            self._links = build_links(network)
            self._compile_groups(self._links)

        declared = {resource.name for resource in network.resources}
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
        self._settings = _settings(parameters)
        self._switches = _switches(parameters, spreading == LITERALS)
        self._max_steps = int(parameters.max_steps)
        self._module_names = tuple(module.name for module in modules)
        self._proposition_names = tuple(proposition.name for proposition in network.propositions)
        return spreading

    def _compile_groups(self, links: Links | None) -> None:
        """The module links for spreading over links, grouped per receiving module by their
        literal's factor (None: no links, for spreading through the literals)."""
        propositions, modules = self._propositions, len(self.network.modules)
        if links is None:
            self._link_source = np.zeros(0, dtype=np.int32)
            self._link_weight = np.zeros(0, dtype=np.float64)
            self._group_link_start = np.zeros(1, dtype=np.int64)
            self._group_factor_index = np.zeros(0, dtype=np.int32)
            self._module_group_start = np.zeros(modules + 1, dtype=np.int64)
            return
        gamma, delta = float(self.parameters.gamma), float(self.parameters.delta)
        successor, conflictor = links.successor, links.conflictor
        target = np.concatenate([successor.target, conflictor.target]).astype(np.int64)
        q_literal = np.concatenate([
            successor.proposition + np.where(successor.negated, propositions, 0),
            conflictor.proposition + np.where(conflictor.negated, propositions, 0),
        ]).astype(np.int64)
        # index into the kernel's factor table: 1 - tau(q) for successors, tau(q) for conflictors
        conflictor_offset = np.concatenate(
            [np.zeros(len(successor), dtype=np.int64), np.full(len(conflictor), 2 * propositions)]
        )
        factor_index = q_literal + conflictor_offset
        # grouped by receiving module (CSR rows), within a module by factor-table entry
        order = np.lexsort((factor_index, target))
        target, factor_index = target[order], factor_index[order]
        self._link_source = np.concatenate([successor.source, conflictor.source])[order].astype(np.int32)
        self._link_weight = np.concatenate(
            [gamma * successor.probability, -delta * conflictor.probability]
        )[order]
        first = np.ones(len(target), dtype=np.bool_)
        first[1:] = (target[1:] != target[:-1]) | (factor_index[1:] != factor_index[:-1])
        starts = np.flatnonzero(first)
        self._group_link_start = np.append(starts, len(target)).astype(np.int64)
        self._group_factor_index = factor_index[starts].astype(np.int32)
        self._module_group_start = np.zeros(modules + 1, dtype=np.int64)
        np.cumsum(np.bincount(target[starts], minlength=modules), out=self._module_group_start[1:])

    def _compile_entries(self, index: Mapping[str, int] | None) -> int:
        """The links for synchronous steps, factorised through the literals: which modules hold
        each literal in their precondition (``holder_*``, each once) and, per receiving module,
        one entry per effect and link kind (``entry_*``: the literal q, its factor's index in the
        kernel's table, the weight gamma ex or -delta ex, whether the module holds q itself). An
        effect whose literal no other module holds (or its inverse, for a conflictor) has no link
        and no entry. None: no entries, for spreading over links. Returns the number of module
        links (successors and conflictors) the entries stand for.
        """
        network, propositions = self.network, self._propositions
        modules = network.modules
        literals = 2 * propositions
        if index is None:
            self._holder_start = np.zeros(literals + 1, dtype=np.int64)
            self._holder_module = np.zeros(0, dtype=np.int32)
            self._entry_start = np.zeros(len(modules) + 1, dtype=np.int64)
            self._entry_literal = np.zeros(0, dtype=np.int64)
            self._entry_factor_index = np.zeros(0, dtype=np.int64)
            self._entry_weight = np.zeros(0, dtype=np.float64)
            self._entry_self = np.zeros(0, dtype=np.bool_)
            return 0

        def literal(of: Literal) -> int:
            return index[of.proposition] + (propositions if of.negated else 0)

        held = [dict.fromkeys(literal(q) for q in module.precondition) for module in modules]
        holders: list[list[int]] = [[] for _ in range(literals)]
        for l, keys in enumerate(held):
            for q in keys:
                holders[q].append(l)
        counts = np.array([len(row) for row in holders], dtype=np.int64)
        self._holder_start = np.zeros(literals + 1, dtype=np.int64)
        np.cumsum(counts, out=self._holder_start[1:])
        self._holder_module = np.array([l for row in holders for l in row], dtype=np.int32)
        gamma, delta = float(self.parameters.gamma), float(self.parameters.delta)
        entry_start = [0]
        entry_literal: list[int] = []
        entry_factor_index: list[int] = []
        entry_weight: list[float] = []
        entry_self: list[bool] = []
        module_links = 0
        for k, module in enumerate(modules):
            for effect in module.effects:
                ex = float(effect.probability)
                same = literal(effect.literal)
                inverse = same - propositions if same >= propositions else same + propositions
                # successor: q is the effect, factor 1 - tau(q); conflictor: q is its inverse, tau(q)
                for q, factor_index, weight in (
                    (same, same, gamma * ex), (inverse, literals + inverse, -delta * ex)
                ):
                    holds = q in held[k]
                    if counts[q] - holds > 0:
                        module_links += int(counts[q] - holds)
                        entry_literal.append(q)
                        entry_factor_index.append(factor_index)
                        entry_weight.append(weight)
                        entry_self.append(holds)
            entry_start.append(len(entry_literal))
        self._entry_start = np.asarray(entry_start, dtype=np.int64)
        self._entry_literal = np.asarray(entry_literal, dtype=np.int64)
        self._entry_factor_index = np.asarray(entry_factor_index, dtype=np.int64)
        self._entry_weight = np.asarray(entry_weight, dtype=np.float64)
        self._entry_self = np.asarray(entry_self, dtype=np.bool_)
        return module_links

    @property
    def nbytes(self) -> int:
        """Bytes held by the compiled arrays and the state (the engine's memory for a network)."""
        return sum(
            value.nbytes for value in vars(self).values() if isinstance(value, np.ndarray)
        )

    def reset(self) -> None:
        """Forget all activation and set every threshold back to theta."""
        modules, goals = len(self.network.modules), len(self.network.goals)
        self._goal_activation = np.zeros((modules, goals), dtype=np.float64)
        self._activation = np.zeros(modules, dtype=np.float64)
        self._thresholds = np.full(len(self._resource_names), float(self.parameters.theta), dtype=np.float64)
        self._pending: tuple[FloatArray, FloatArray, npt.NDArray[np.int64], int] | None = None

    def state_bytes(self) -> bytes:
        """Everything a tick reads besides the truth values: A_k[g], a_k and the thresholds."""
        return self._goal_activation.tobytes() + self._activation.tobytes() + self._thresholds.tobytes()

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
        return dict(zip(self._resource_names, self._thresholds.tolist(), strict=True))

    @property
    def activation(self) -> FloatArray:
        """Total activation a per module (a copy)."""
        return self._activation.copy()

    @property
    def goal_activation(self) -> FloatArray:
        """Activation per module and goal, A_k[g], shape (modules, goals) (a copy)."""
        return self._goal_activation.copy()

    def _run_kernel(
        self, truth: npt.NDArray[np.float64], steps_allowed: int
    ) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], npt.NDArray[np.int64], int]:
        """One tick in the compiled kernel: executability, execution values, the modules that ran
        (binding order) and the spreading steps taken."""
        modules = len(self._module_names)
        e = np.empty(modules, dtype=np.float64)
        h = np.zeros(modules, dtype=np.float64)
        ran = np.empty(modules, dtype=np.int64)
        steps, count = _tick_kernel(
            truth, steps_allowed,
            self._precondition, self._relevance, self._importance,
            self._goal_module, self._goal_goal, self._goal_weight,
            self._module_group_start, self._group_link_start, self._group_factor_index,
            self._link_source, self._link_weight,
            self._entry_start, self._entry_literal, self._entry_factor_index, self._entry_weight,
            self._entry_self, self._holder_start, self._holder_module,
            self._need_start, self._need_resource, self._need_units, self._capacities,
            self._goal_activation, self._activation, self._thresholds,
            self._settings, self._switches,
            e, h, ran,
        )
        if steps < 0:
            raise EngineError("truth values must be finite (NaN or inf given)")
        return e, h, ran[:count], int(steps)

    def _advance(self, truth: npt.ArrayLike, steps_allowed: int) -> Tick:
        values = np.ascontiguousarray(truth, dtype=np.float64)
        if values.shape != (self._propositions,):
            raise EngineError(f"truth must have shape ({self._propositions},), got {values.shape}")
        e, h, ran, steps = self._run_kernel(values, steps_allowed)
        self._pending = None  # last_tick() is tick_ran's
        return Tick(
            ran=tuple(ran.tolist()),
            activation=self._activation.copy(),
            executability=e,
            execution_value=h,
            thresholds=self.thresholds,
            steps=steps,
        )

    def tick(self, truth: npt.ArrayLike) -> Tick:
        """One control tick: up to N_max spreading steps + passes, until a module runs."""
        return self._advance(truth, int(self.parameters.max_steps))

    def tick_ran(self, truth: npt.NDArray[np.float64]) -> npt.NDArray[np.int64]:
        """:meth:`tick` for a control loop: the indices of the modules that ran (binding order).

        ``truth`` must already be a contiguous float64 vector of the right shape (finite values are
        still checked). The :class:`Tick` of the call is built only when :meth:`last_tick` asks
        for it, so a loop that needs only who ran pays for no copies.
        """
        e, h, ran, steps = self._run_kernel(truth, self._max_steps)
        self._pending = (e, h, ran, steps)
        return ran

    def last_tick(self) -> Tick | None:
        """The :class:`Tick` of the last :meth:`tick_ran` (None before one, or after a reset)."""
        if self._pending is None:
            return None
        e, h, ran, steps = self._pending
        return Tick(
            ran=tuple(ran.tolist()),
            activation=self._activation.copy(),
            executability=e,
            execution_value=h,
            thresholds=self.thresholds,
            steps=steps,
        )

    def step(self, truth: npt.ArrayLike) -> Tick:
        """Exactly one spreading step and one resource pass."""
        return self._advance(truth, 1)


def warm_up() -> float:
    """Load (or, the first time on a machine, compile) the engine's kernels; returns the seconds.

    Numba caches the compiled kernels on disk, so this costs about 3 s of CPU once per source
    version and a fraction of a second afterwards. A node that must answer its first percepts in
    time calls it before it starts listening.
    """
    from ebn_core.ebn.network import CompetenceModule, Effect, Goal, Proposition, Resource

    started = time.perf_counter()
    goal = Literal("done")
    network = Network(
        propositions=(Proposition("done"),),
        goals=(Goal("goal", (goal,), 1.0),),
        modules=(CompetenceModule("module", (), "walk", (Effect(goal, 1.0),), {"legs": 1}),),
        resources=(Resource("legs"),),
    )
    Engine(network).tick(np.zeros(1))
    select([1.0], [{}], {}, {})
    return time.perf_counter() - started
