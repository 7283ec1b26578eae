"""The robot's discrete actions and the command of one step (protocol: walk, turn left, turn right)."""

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

    def __post_init__(self) -> None:
        if self.turn not in (-1, 0, 1):
            raise ValueError(f"Command.turn must be -1, 0 or 1, not {self.turn!r}")

    @classmethod
    def from_actions(cls, actions: Iterable[str]) -> Command:
        """The command that runs the given action names (at most one turn)."""
        walk, turn = False, 0
        for action in actions:
            if action == WALK:
                walk = True
            elif action in (TURN_LEFT, TURN_RIGHT):
                new_turn = 1 if action == TURN_LEFT else -1
                if turn not in (0, new_turn):
                    raise ValueError("a command cannot turn left and right at once")
                turn = new_turn
            else:
                raise ValueError(f"unknown action {action!r}; expected one of {', '.join(ACTIONS)}")
        return cls(walk, turn)

    @classmethod
    def from_label(cls, label: str) -> Command:
        """Inverse of :attr:`label`."""
        return cls() if label == "none" else cls.from_actions(label.split("+"))

    @property
    def actions(self) -> tuple[str, ...]:
        """The action names of this command, walk first."""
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
        return not self.walk and self.turn == 0


IDLE: Final = Command()
