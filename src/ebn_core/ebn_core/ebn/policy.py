"""A network as a behaviour: percepts in, one command out (the one adapter everyone uses).

The executor node, ``ebn replay`` and the experiments all run a network through
:class:`NetworkPolicy`: percepts -> truth values (:class:`~ebn_core.ebn.logic.TruthFunction`) -> one
control tick (:class:`~ebn_core.ebn.engine.Engine`) -> the actions of the modules that ran.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Final

import numpy as np
import numpy.typing as npt

from ebn_core.ebn.engine import Engine, Tick, njit
from ebn_core.ebn.logic import TruthFunction
from ebn_core.ebn.network import Network, Parameters
from ebn_core.worlds.actions import IDLE, TURN_LEFT, TURN_RIGHT, WALK, Command
from ebn_core.worlds.demonstration import Situation

_PAPER_ACTIONS = frozenset((WALK, TURN_LEFT, TURN_RIGHT))


@njit(cache=True)
def _percept_truth(percepts, columns, points, truth):  # type: ignore[no-untyped-def]
    """tau of every proposition from one percept vector, into ``truth``; False if a percept is not
    finite. The comparisons and the arithmetic of :meth:`~ebn_core.ebn.network.Trapezoid.membership`
    in the same order (so the same values bit for bit); a proposition without a membership
    (column -1) is 0, as :class:`TruthFunction` makes it without ``extra``.
    """
    for j in range(len(percepts)):
        if not math.isfinite(percepts[j]):
            return False
    for index in range(len(columns)):
        column = columns[index]
        if column < 0:
            truth[index] = 0.0
            continue
        value = percepts[column]
        a, b, c, d = points[index, 0], points[index, 1], points[index, 2], points[index, 3]
        if value < b:
            truth[index] = 0.0 if value <= a else (value - a) / (b - a)
        elif value > c:
            truth[index] = 0.0 if value >= d else (d - value) / (d - c)
        else:
            truth[index] = 1.0
    return True


class NetworkPolicy:
    """Runs a network on percept vectors, one control tick per call.

    ``parameters`` override the network's own. :attr:`last_tick` holds the engine's outcome of
    the last call (None before the first, and after a call with invalid percepts).

    A call without ``extra`` takes one compiled path (truth values and the tick in numba, the
    :class:`Tick` built only when :attr:`last_tick` is read); with ``extra`` it goes through
    :class:`TruthFunction`. Both give the same truth values and commands.
    """

    def __init__(self, network: Network, parameters: Parameters | None = None):
        self.network = network
        self.engine = Engine(network, parameters)
        self.truth_function = TruthFunction(network.propositions, network.percept_names)
        self._columns = np.asarray(self.truth_function._columns, dtype=np.int64)
        self._points = np.array(
            [
                (0.0, 0.0, 0.0, 0.0) if proposition.membership is None else proposition.membership.points
                for proposition in network.propositions
            ],
            dtype=np.float64,
        ).reshape(len(network.propositions), 4)
        self._percept_count = len(network.percept_names)
        self._actions: Sequence[str] = tuple(module.action for module in network.modules)
        self._paper_actions = set(network.action_names) <= _PAPER_ACTIONS
        self._tick: Tick | None = None
        self._lazy = False
        self.last_truth: npt.NDArray[np.float64] | None = None

    @property
    def last_tick(self) -> Tick | None:
        """The engine's outcome of the last call (None before the first and after invalid percepts)."""
        if self._lazy:
            self._tick = self.engine.last_tick()
            self._lazy = False
        return self._tick

    @last_tick.setter
    def last_tick(self, tick: Tick | None) -> None:
        self._tick = tick
        self._lazy = False

    @property
    def parameters(self) -> Parameters:
        """The parameters the engine runs with."""
        return self.engine.parameters

    def reset(self, situation: Situation | None = None) -> None:
        """Start a new episode: forget activations and thresholds (the situation is not needed)."""
        del situation  # part of the policy interface; a network has no per-situation state
        self.engine.reset()
        self.last_tick = None
        self.last_truth = None

    def __call__(self, percepts: npt.ArrayLike, extra: Mapping[str, float] | None = None) -> Command:
        """The command for one percept vector (protocol order); idle when percepts are not finite.

        A vector of the wrong shape raises :class:`~ebn_core.ebn.logic.LogicError` (a programming
        error, unlike a lost percept).

        ``extra`` gives the truth of propositions that have no membership (0 when absent).
        """
        values = np.asarray(percepts, dtype=np.float64)
        if extra is None and values.shape == (self._percept_count,):
            values = np.ascontiguousarray(values)
            truth = np.empty(len(self._columns), dtype=np.float64)
            if not _percept_truth(values, self._columns, self._points, truth):
                self.last_tick = None
                self.last_truth = None
                return IDLE
            ran = self.engine.tick_ran(truth)
            self.last_truth = truth
            self._lazy = True
            if self._paper_actions:
                return _command(self._actions, ran.tolist())
            tick = self.last_tick
            assert tick is not None
            return command_of(self.network, tick)
        if not np.all(np.isfinite(values)):
            # a robot that loses its percepts stops rather than acting on stale activation
            self.last_tick = None
            self.last_truth = None
            return IDLE
        truth = self.truth_function(values, extra)
        tick = self.engine.tick(truth)
        self.last_truth = truth
        self.last_tick = tick
        return command_of(self.network, tick)

    def settled_state(self) -> bytes:
        """The engine's state (activations and thresholds) as bytes: with the same truth values,
        the same state gives the same tick and leaves the same state."""
        return self.engine.state_bytes()

    def actions(self) -> tuple[str, ...]:
        """The action names of the last tick (a skill's actions; () before the first)."""
        return () if self.last_tick is None else actions_of(self.network, self.last_tick)

    def ran_names(self) -> tuple[str, ...]:
        """Names of the modules that ran in the last tick."""
        if self.last_tick is None:
            return ()
        names = self.engine.module_names
        return tuple(names[k] for k in self.last_tick.ran)


def actions_of(network: Network, tick: Tick) -> tuple[str, ...]:
    """The actions of the modules that ran, in binding order, each once (any skill's names)."""
    names: list[str] = []
    for k in tick.ran:
        action = network.modules[k].action
        if action not in names:
            names.append(action)
    return tuple(names)


def command_of(network: Network, tick: Tick) -> Command:
    """The command of the modules that ran, in binding order (highest h first).

    A module whose action contradicts one already taken (a turn the other way) is left out: only
    possible when turn left and turn right sit on different resources. A network whose actions are
    not all the paper's (a skill's ``strafe_left``, ``back_up``) gives a command of named actions.
    """
    if not set(network.action_names) <= _PAPER_ACTIONS:
        names = actions_of(network, tick)
        return Command(named=names) if names else IDLE
    return _command([module.action for module in network.modules], tick.ran)


# The six commands of the paper's actions, built once (a Command is frozen: one object serves all)
_COMMANDS: Final = {(walk, turn): Command(walk, turn) for walk in (False, True) for turn in (-1, 0, 1)}


def _command(actions: Sequence[str], ran: Sequence[int]) -> Command:
    """:func:`command_of` from the modules' actions and the indices of those that ran."""
    walk = False
    turn = 0
    for k in ran:
        action = actions[k]
        if action == WALK:
            walk = True
        elif action in (TURN_LEFT, TURN_RIGHT) and turn == 0:
            turn = 1 if action == TURN_LEFT else -1
    return _COMMANDS[(walk, turn)]
