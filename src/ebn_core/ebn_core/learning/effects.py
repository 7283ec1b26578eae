"""Effects of actions: the transition function T (paper eq. 7) and effect probabilities.

For each step t of a demonstration, T finds the earliest later step t + i (i > 0, same
demonstration) whose truth values differ from step t's by more than a threshold in at least one
proposition ("due to the multi-valued logic of L this change just needs to be a change in a truth
value bigger than a certain threshold"). The propositions whose truth rose by more than the
threshold give the positive effects, those whose truth fell give the negated ones. A step after
which nothing changes any more (the tail of a demonstration) has no effect.

The probability of an effect of a competence module k is estimated over D_k, the demonstration
pairs whose state matches k's (broader) precondition and whose action is k's action: the share of
those pairs whose transition shows the effect (paper section 3). A pair without a transition
counts in D_k with no effect.

T is one compiled loop over the steps: each looks ahead row by row and stops at the first
proposition that changed, so the work is the sum of the offsets found (its first version, offset
i = 1, 2, ... tried in numpy for every step still unresolved, is kept as
:func:`effect_targets_vectorised`; a test compares them).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Final

import numpy as np
import numpy.typing as npt

from ebn_core.ebn.jit import COMPILED_FROM_ROWS, lazy_njit
from ebn_core.ebn.network import Effect, Literal

# A fifth of full truth: low enough that T sees a proposition entering a soft edge (so a turn gets
# credit for bringing the ball into the goal's bearing even when another cut is crossed later),
# high enough to ignore drift inside an interval. Measured (exp1, 2 resources, 90 demonstrations,
# 4 teacher seeds, 300 test situations): 0.5 -> 97.1 %, 0.3 -> 99.8 %, 0.2 -> 99.8 %; experiment 3
# (90 + 400 demonstrations, 6/8/10 obstacles): 0.5 -> 76/66/44 %, 0.2 -> 87/78/67 %.
DEFAULT_THRESHOLD: Final = 0.2


class EffectsError(ValueError):
    """Inputs the transition function cannot use."""


@dataclass(frozen=True)
class Transitions:
    """T over the steps: ``target[s]`` is the row index of step s's changed state (-1: none).

    ``rise[s, p]`` / ``fall[s, p]``: proposition p's truth rose / fell by more than the threshold
    between step s and its target. Steps are indexed as ``steps`` (rows of the truth matrix).
    """

    steps: npt.NDArray[np.int64]
    target: npt.NDArray[np.int64]
    rise: npt.NDArray[np.bool_]
    fall: npt.NDArray[np.bool_]


def transitions(
    truth: npt.NDArray[np.float64],
    steps: npt.NDArray[np.int64],
    last_rows: npt.NDArray[np.int64],
    threshold: float = DEFAULT_THRESHOLD,
) -> Transitions:
    """The transition function T for the given steps.

    Args:
        truth: truth values of the effect vocabulary, one row per percept row, shape (R, P).
        steps: the rows that are steps (they have a command), shape (S,).
        last_rows: for each step, the last row of its demonstration (T never looks past it).
        threshold: a truth value must change by more than this to count as a change.

    Returns:
        The target row of each step and its risen and fallen propositions.
    """
    truth = np.asarray(truth, dtype=np.float64)
    steps = np.asarray(steps, dtype=np.int64)
    last_rows = np.asarray(last_rows, dtype=np.int64)
    if steps.shape != last_rows.shape:
        raise EffectsError(
            f"steps and last_rows must have one shape, got {steps.shape} and {last_rows.shape}"
        )
    if not 0.0 <= threshold < 1.0:
        raise EffectsError(f"the effect threshold must lie in [0, 1), got {threshold}")
    # the compiled loop on large sets; numpy's offset-by-offset reference (equal, tested) on small
    # ones, which then never load numba (ebn learn on a few bags)
    compute = effect_targets if len(steps) >= COMPILED_FROM_ROWS else effect_targets_vectorised
    target = compute(truth, steps, last_rows, float(threshold))
    found = target >= 0
    delta = np.zeros((len(steps), truth.shape[1]), dtype=np.float64)
    delta[found] = truth[target[found]] - truth[steps[found]]
    return Transitions(steps, target, delta > threshold, delta < -threshold)


@lazy_njit
def effect_targets(truth, steps, last_rows, threshold):  # type: ignore[no-untyped-def]
    """Each step's target row: the first later row (up to its last row) where some proposition's
    truth differs from the step's by more than ``threshold`` (``abs(a - b) > threshold``, as
    numpy computes it); -1 for none."""
    target = np.full(len(steps), -1, dtype=np.int64)
    width = truth.shape[1]
    if width == 0:
        return target
    for k in range(len(steps)):
        step = steps[k]
        for row in range(step + 1, last_rows[k] + 1):
            for p in range(width):
                if abs(truth[row, p] - truth[step, p]) > threshold:
                    target[k] = row
                    break
            if target[k] >= 0:
                break
    return target


def effect_targets_vectorised(
    truth: npt.NDArray[np.float64],
    steps: npt.NDArray[np.int64],
    last_rows: npt.NDArray[np.int64],
    threshold: float,
) -> npt.NDArray[np.int64]:
    """:func:`effect_targets` in numpy, offset by offset for every step still unresolved (the reference)."""
    target = np.full(len(steps), -1, dtype=np.int64)
    pending = np.arange(len(steps))
    offset = 1
    while pending.size and truth.shape[1]:
        candidate = steps[pending] + offset
        inside = candidate <= last_rows[pending]
        pending, candidate = pending[inside], candidate[inside]
        if not pending.size:
            break
        changed = (np.abs(truth[candidate] - truth[steps[pending]]) > threshold).any(axis=1)
        target[pending[changed]] = candidate[changed]
        pending = pending[~changed]
        offset += 1
    return target


def effect_probabilities(
    found: Transitions,
    pair_steps: npt.NDArray[np.int64],
    members: npt.NDArray[np.bool_] | npt.NDArray[np.int64],
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], int]:
    """P(p becomes true | D_k), P(p becomes false | D_k) per proposition, and |D_k|.

    Args:
        found: T over the steps.
        pair_steps: for each demonstration pair, its index into ``found``'s steps.
        members: which pairs belong to D_k: a mask over the pairs, or their indices in ascending
            order (the same D_k gives the same numbers either way).
    """
    given = np.asarray(members)
    chosen = np.asarray(pair_steps)[given if given.dtype.kind in "iu" else given.astype(bool)]
    size = len(chosen)
    if size == 0:
        zeros = np.zeros(found.rise.shape[1])
        return zeros, zeros.copy(), 0
    return found.rise[chosen].mean(axis=0), found.fall[chosen].mean(axis=0), size


def effects_of(
    rise: npt.NDArray[np.float64],
    fall: npt.NDArray[np.float64],
    propositions: Sequence[str],
    *,
    min_probability: float = 0.0,
    decimals: int = 4,
) -> tuple[Effect, ...]:
    """Effects (literal, probability) with probability above ``min_probability``, in vocabulary order.

    Probabilities are rounded to ``decimals`` so that files stay readable and identical inputs
    give identical files.
    """
    effects: list[Effect] = []
    rise, fall = np.asarray(rise), np.asarray(fall)
    # only where either is above 0 (what rounds to 0 is left out anyway): a trivial network's
    # modules have a few effects among hundreds of propositions
    for index in np.flatnonzero((rise > 0) | (fall > 0)).tolist():
        name = propositions[index]
        for probability, negated in ((rise[index], False), (fall[index], True)):
            value = round(float(probability), decimals)
            if value > 0 and value > min_probability:
                effects.append(Effect(Literal(name, negated), value))
    return tuple(effects)
