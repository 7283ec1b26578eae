"""The robot's discrete actions and the command of one step (protocol: walk, turn left, turn right).

A skill file may declare other actions (``strafe_left``, ``back_up``: any name, any Twist): a
command of such a skill holds its action names in :attr:`Command.named` and leaves ``walk`` and
``turn`` unset, so the paper's commands, and everything recorded with them, stay as they were.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from typing import Final

WALK: Final = "walk"
TURN_LEFT: Final = "turn_left"
TURN_RIGHT: Final = "turn_right"
ACTIONS: Final = (WALK, TURN_LEFT, TURN_RIGHT)


@dataclass(frozen=True, slots=True)
class Command:
    """What the robot does in one step: walk or not, and turn left (+1), right (-1) or not (0).

    With one resource a command holds at most one action; with two, walk may be combined with a
    turn (turn first, then walk along the new heading).
    """

    walk: bool = False
    turn: int = 0
    named: tuple[str, ...] = ()  # a skill's actions by name, when they are not all the paper's

    def __post_init__(self) -> None:
        if self.turn not in (-1, 0, 1):
            raise ValueError(f"Command.turn must be -1, 0 or 1, not {self.turn!r}")
        if self.named and (self.walk or self.turn):
            raise ValueError("a command holds either walk and a turn or a skill's named actions")
        if len(set(self.named)) != len(self.named) or not all(self.named):
            raise ValueError(f"Command.named must be distinct non-empty names, not {self.named!r}")

    @classmethod
    def from_actions(cls, actions: Iterable[str]) -> Command:
        """The command that runs the given action names (at most one turn).

        Names beyond walk, turn_left and turn_right (a skill's own actions) give a command of
        :attr:`named` actions, in the order given.
        """
        actions = tuple(actions)
        if any(action not in ACTIONS for action in actions):
            return cls(named=actions)
        walk, turn = False, 0
        for action in actions:
            if action == WALK:
                walk = True
            else:
                new_turn = 1 if action == TURN_LEFT else -1
                if turn not in (0, new_turn):
                    raise ValueError("a command cannot turn left and right at once")
                turn = new_turn
        return cls(walk, turn)

    @classmethod
    def from_label(cls, label: str) -> Command:
        """Inverse of :attr:`label`."""
        return cls() if label == "none" else cls.from_actions(label.split("+"))

    @property
    def actions(self) -> tuple[str, ...]:
        """The action names of this command, walk first (a skill's named actions as given)."""
        if self.named:
            return self.named
        names: list[str] = []
        if self.walk:
            names.append(WALK)
        if self.turn == 1:
            names.append(TURN_LEFT)
        elif self.turn == -1:
            names.append(TURN_RIGHT)
        return tuple(names)

    @property
    def label(self) -> str:
        """A stable text name: ``walk``, ``turn_left``, ``walk+turn_right``, or ``none``."""
        return "+".join(self.actions) or "none"

    @property
    def is_idle(self) -> bool:
        """True when the command does nothing (a zero command)."""
        return not self.walk and self.turn == 0 and not self.named


IDLE: Final = Command()
