"""Fuzzy logic of the network: truth of propositions from percepts, literals and t-norms.

A proposition's truth tau(p, s) in [0, 1] comes from a trapezoidal membership over one percept
(``network.Trapezoid``) or, for propositions without a membership, from outside (``extra``). A
literal is p or not p with tau(not p) = 1 - tau(p); a conjunction of literals is a t-norm, min by
default (the paper) or product (Dorer's code). The empty conjunction is true.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from typing import Final

import numpy as np
import numpy.typing as npt

from ebn_core.ebn.network import Literal, Proposition, Trapezoid
from ebn_core.worlds.protocol import PERCEPT_NAMES

T_NORMS: Final = ("min", "product")


class LogicError(ValueError):
    """A proposition, percept or t-norm that the truth functions cannot evaluate."""


def check_t_norm(t_norm: str) -> str:
    """Return ``t_norm`` when it is a known t-norm, else raise :class:`LogicError`."""
    if t_norm not in T_NORMS:
        raise LogicError(f"unknown t-norm {t_norm!r}; expected one of {', '.join(T_NORMS)}")
    return t_norm


def conjunction(values: Iterable[float], t_norm: str = "min") -> float:
    """The fuzzy conjunction of truth values: min or product; 1.0 for no values."""
    check_t_norm(t_norm)
    result = 1.0
    if t_norm == "min":
        for value in values:
            result = min(result, float(value))
    else:
        for value in values:
            result *= float(value)
    return result


def literal_truth(literal: Literal, truth: Mapping[str, float]) -> float:
    """tau of a literal from the truth of its proposition (tau(not p) = 1 - tau(p))."""
    value = float(truth[literal.proposition])
    return 1.0 - value if literal.negated else value


def conjunction_of_literals(
    literals: Sequence[Literal], truth: Mapping[str, float], t_norm: str = "min"
) -> float:
    """tau of a conjunction of literals, e.g. a precondition or a goal's relevance condition."""
    return conjunction((literal_truth(literal, truth) for literal in literals), t_norm)


def trapezoid_membership(trapezoid: Trapezoid, values: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """:meth:`Trapezoid.membership` vectorised over an array of percept values (NaN -> 0).

    The same comparisons and the same arithmetic as the scalar method, so both agree bit for bit.
    """
    x = np.asarray(values, dtype=np.float64)
    a, b, c, d = trapezoid.points
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        rising = (x - a) / (b - a)
        falling = (d - x) / (d - c)
    result = np.ones_like(x)
    below = x < b
    above = x > c
    result = np.where(below, np.where(x <= a, 0.0, rising), result)
    result = np.where(above, np.where(x >= d, 0.0, falling), result)
    # NaN compares false everywhere above and would read as 1.0: a missing percept is not true.
    result = np.where(np.isnan(x), 0.0, result)
    return np.asarray(result, dtype=np.float64)


class TruthFunction:
    """Maps percepts to the truth values of propositions, in proposition order.

    ``percept_names`` gives the columns of a percept vector (the protocol's order by default).
    Propositions without a membership take their truth from the ``extra`` mapping of each call
    (0 when absent).
    """

    def __init__(self, propositions: Sequence[Proposition], percept_names: Sequence[str] = PERCEPT_NAMES):
        self.propositions: tuple[Proposition, ...] = tuple(propositions)
        self.percept_names: tuple[str, ...] = tuple(percept_names)
        column = {name: index for index, name in enumerate(self.percept_names)}
        self._columns: list[int] = []
        for proposition in self.propositions:
            if proposition.membership is None:
                self._columns.append(-1)
                continue
            percept = proposition.membership.percept
            if percept not in column:
                raise LogicError(
                    f"proposition {proposition.name!r}: unknown percept {percept!r}; "
                    f"expected one of {', '.join(self.percept_names)}"
                )
            self._columns.append(column[percept])

    @property
    def names(self) -> tuple[str, ...]:
        """The proposition names, in the order of the truth values."""
        return tuple(proposition.name for proposition in self.propositions)

    def __call__(
        self, percepts: npt.ArrayLike, extra: Mapping[str, float] | None = None
    ) -> npt.NDArray[np.float64]:
        """Truth values: percepts of shape (n_percepts,) -> (P,), or (N, n_percepts) -> (N, P)."""
        x = np.asarray(percepts, dtype=np.float64)
        single = x.ndim == 1
        if single:
            x = x[np.newaxis, :]
        if x.ndim != 2 or x.shape[1] != len(self.percept_names):
            raise LogicError(
                f"percepts must have shape ({len(self.percept_names)},) or (N, {len(self.percept_names)}), "
                f"got {np.shape(percepts)}"
            )
        extra = extra or {}
        if single:
            # One percept vector (a control tick): the scalar membership, which agrees bit for bit
            # with the vectorised one and costs a microsecond instead of a few numpy calls each.
            row = x[0].tolist()
            return np.array(
                [
                    float(extra.get(proposition.name, 0.0))
                    if proposition.membership is None
                    else proposition.membership.membership(row[column])
                    for proposition, column in zip(self.propositions, self._columns, strict=True)
                ],
                dtype=np.float64,
            )
        truth = np.zeros((x.shape[0], len(self.propositions)), dtype=np.float64)
        for index, (proposition, column) in enumerate(zip(self.propositions, self._columns, strict=True)):
            if proposition.membership is None:
                truth[:, index] = float(extra.get(proposition.name, 0.0))
            else:
                truth[:, index] = trapezoid_membership(proposition.membership, x[:, column])
        return truth[0] if single else truth
