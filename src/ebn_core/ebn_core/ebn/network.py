"""The Extended Behavior Network EBN = (G, M, R, Pi) as data (paper section 2, ``EBN_SPEC.md``).

Pure data: propositions with their fuzzy membership over percepts, goals, competence modules,
resources and the parameters Pi. The engine (:mod:`ebn_core.ebn.engine`) compiles a network into
arrays; the network file (:mod:`ebn_core.ebn.network_file`) saves and loads it; the learner builds it.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Final

from ebn_core.worlds.actions import ACTIONS
from ebn_core.worlds.protocol import PERCEPT_NAMES

GLOBAL_RESOURCE: Final = "_global"  # the implicit resource of modules that declare none


@dataclass(frozen=True, slots=True)
class Literal:
    """A proposition or its negation; tau(not p) = 1 - tau(p)."""

    proposition: str
    negated: bool = False

    def inverse(self) -> Literal:
        """The literal with the opposite sign."""
        return Literal(self.proposition, not self.negated)

    def __str__(self) -> str:
        return f"not {self.proposition}" if self.negated else self.proposition

    @classmethod
    def parse(cls, text: str) -> Literal:
        """``"ball_near"`` or ``"not ball_near"``."""
        text = text.strip()
        if text.startswith("not "):
            return cls(text[4:].strip(), True)
        return cls(text, False)


@dataclass(frozen=True, slots=True)
class Trapezoid:
    """A trapezoidal membership over one percept: 0 up to ``a``, 1 from ``b`` to ``c``, 0 from ``d``.

    ``a == b == -inf`` opens it to the left, ``c == d == inf`` to the right. Neighbouring intervals
    of one percept share their soft edges so that their memberships sum to 1.
    """

    percept: str
    a: float
    b: float
    c: float
    d: float

    def __post_init__(self) -> None:
        if not (self.a <= self.b <= self.c <= self.d):
            raise ValueError(f"trapezoid on {self.percept} needs a <= b <= c <= d, got {self.points}")

    @property
    def points(self) -> tuple[float, float, float, float]:
        """(a, b, c, d)."""
        return (self.a, self.b, self.c, self.d)

    def membership(self, value: float) -> float:
        """tau of this interval for a percept value."""
        if math.isnan(value):
            return 0.0
        if value < self.b:
            if value <= self.a:
                return 0.0
            return (value - self.a) / (self.b - self.a)
        if value > self.c:
            if value >= self.d:
                return 0.0
            return (self.d - value) / (self.d - self.c)
        return 1.0


@dataclass(frozen=True, slots=True)
class Proposition:
    """A named statement; its truth comes from a membership over a percept, or from outside."""

    name: str
    membership: Trapezoid | None = None
    description: str = ""


@dataclass(frozen=True)
class Goal:
    """A goal: a condition to achieve, a static importance i and a relevance condition (RCon)."""

    name: str
    condition: tuple[Literal, ...]
    importance: float
    relevance: tuple[Literal, ...] = ()


@dataclass(frozen=True, slots=True)
class Effect:
    """An expected consequence of a module's action and its probability ex = P(effect | precondition)."""

    literal: Literal
    probability: float


@dataclass(frozen=True)
class CompetenceModule:
    """A competence module: precondition, action, effects and the resources its action needs.

    ``resources`` maps resource names to units; empty means the implicit global resource.
    """

    name: str
    precondition: tuple[Literal, ...]
    action: str
    effects: tuple[Effect, ...]
    resources: Mapping[str, int] = field(default_factory=dict)


@dataclass(frozen=True, slots=True)
class Resource:
    """A resource with a capacity in units (its threshold theta_rho starts at theta)."""

    name: str
    capacity: int = 1


@dataclass(frozen=True)
class Parameters:
    """Pi and the spec's switches; the defaults are the paper's values and EBN_SPEC.md's choices."""

    beta: float = 0.5  # inertia
    gamma: float = 0.9  # activation weight
    delta: float = 0.8  # inhibition weight
    theta: float = 0.6  # initial (maximum) threshold
    theta_decay: float = 0.9  # Theta, threshold reduction per failed pass
    p: float = 0.5  # risk readiness in u = (r i)^(2p)
    t_norm: str = "min"  # "min" | "product"
    sigmoid: bool = False  # sigma is the identity unless set
    sigmoid_lambda: float = 5.0
    sigmoid_mu: float = 0.55
    decay: str = "multiplicative"  # "multiplicative" | "subtractive"
    selection: str = "concurrent"  # "concurrent" | "sequential"
    max_steps: int = 10  # N_max spreading steps per control tick
    epsilon: float = 0.01  # candidates need h >= epsilon
    threshold_floor: float = 1e-5
    synchronous: bool = True  # Jacobi: step t reads only step t - 1; False: in place, in module order


@dataclass(frozen=True)
class Network:
    """EBN = (G, M, R, Pi) over a vocabulary of propositions; ``source`` says where it came from.

    ``percept_names`` are the columns of the percept vectors it reads and ``action_names`` the
    actions its modules may take: the paper's by default, a skill file's otherwise. ``skill`` is
    that skill file's document as plain data (None for the paper's world), so a network carries
    what the executor must subscribe to and publish.
    """

    propositions: tuple[Proposition, ...]
    goals: tuple[Goal, ...]
    modules: tuple[CompetenceModule, ...]
    resources: tuple[Resource, ...] = ()
    parameters: Parameters = Parameters()
    source: Mapping[str, object] = field(default_factory=dict)
    percept_names: tuple[str, ...] = PERCEPT_NAMES
    action_names: tuple[str, ...] = ACTIONS
    skill: Mapping[str, object] | None = None

    def proposition_index(self) -> dict[str, int]:
        """Proposition name -> its position in :attr:`propositions`."""
        return {proposition.name: index for index, proposition in enumerate(self.propositions)}
