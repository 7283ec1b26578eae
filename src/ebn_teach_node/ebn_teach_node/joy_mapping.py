"""Joystick and keyboard to the protocol's discrete actions (pure Python, no rclpy).

The joystick mapping follows teleop_twist_joy: parameter names ``enable_button``,
``require_enable_button``, ``axis_linear.x``, ``axis_angular.yaw`` and its deadman behaviour (while
the enable button is held the stick commands the robot; on release exactly one zero command, then
nothing until it is held again). Stick deflections are cut into the protocol's discrete actions:
walk when the linear axis is pushed forward past ``axis_threshold``, a turn when the yaw axis is
pushed past it (left positive, as REP 103 and a gamepad's left stick). With one resource a step holds
one action, the axis pushed further wins; with two, walk and a turn combine.

The keyboard follows teleop_twist_keyboard's layout (u i o / j k l / m , .). The robot cannot walk
backwards, so the bottom row keeps only its rotation: ``m`` turns right, ``.`` turns left, ``,``
stops, like ``k``. The teaching session's buttons have keys too (:data:`SESSION_KEYS`: Enter
start, ``e`` end, Backspace discard, ``r`` re-record); the window presses the session button of a
held key in the Joy it publishes, as a gamepad would.

A skill file's gamepad (:class:`SkillJoy`) maps the stick to that skill's actions instead.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Final

from ebn_core.skills.action_twists import actions_of_twist, twist_of, twist_of_joy
from ebn_core.skills.model import AXIS_OF_FIELD, Gamepad, Skill
from ebn_core.teaching.session import DISCARD, END, RERECORD, START, SessionButtons
from ebn_core.teaching.stick import Deadman as Deadman  # teleop_twist_joy's deadman (the teleop window's too)
from ebn_core.worlds.actions import ACTIONS, IDLE, Command

# teleop_twist_keyboard's moveBindings as (forward, turn); backward motion dropped (see above).
KEY_BINDINGS: Final[dict[str, tuple[int, int]]] = {
    "u": (1, 1),
    "i": (1, 0),
    "o": (1, -1),
    "j": (0, 1),
    "k": (0, 0),
    "l": (0, -1),
    "m": (0, -1),
    ",": (0, 0),
    ".": (0, 1),
}


# key name (pygame.key.name) -> session button
SESSION_KEYS: Final[dict[str, str]] = {"return": START, "e": END, "backspace": DISCARD, "r": RERECORD}


def press_session_buttons(buttons: list[int], held: Sequence[str], session: SessionButtons) -> list[int]:
    """``buttons`` with the session buttons of the held session keys pressed (the list grows as needed)."""
    indices = session.indices()
    pressed = [indices[SESSION_KEYS[key]] for key in held if key in SESSION_KEYS]
    out = list(buttons) + [0] * max(0, max(indices.values()) + 1 - len(buttons))
    for index in pressed:
        out[index] = 1
    return out


@dataclass(frozen=True)
class JoyLayout:
    """Which axes and button of a Joy message command the robot (teleop_twist_joy's names)."""

    enable_button: int = 0
    require_enable_button: bool = True
    axis_linear_x: int = 1
    axis_angular_yaw: int = 0
    axis_threshold: float = 0.5
    resources: int = 1

    def __post_init__(self) -> None:
        if self.enable_button < 0 or self.axis_linear_x < 0 or self.axis_angular_yaw < 0:
            raise ValueError("enable_button, axis_linear.x and axis_angular.yaw must be indices >= 0")
        if not 0.0 < self.axis_threshold < 1.0:
            raise ValueError(f"axis_threshold must be in (0, 1), not {self.axis_threshold}")
        if self.resources not in (1, 2):
            raise ValueError(f"resources must be 1 or 2, not {self.resources}")

    def shortfall(self, axes: Sequence[float], buttons: Sequence[int]) -> str | None:
        """Why a Joy message cannot be read with this layout, or None when it can."""
        needed_axes = max(self.axis_linear_x, self.axis_angular_yaw) + 1
        if len(axes) < needed_axes:
            return f"Joy has {len(axes)} axes, axis_linear.x/axis_angular.yaw need {needed_axes}"
        if self.require_enable_button and len(buttons) <= self.enable_button:
            return f"Joy has {len(buttons)} buttons, enable_button is {self.enable_button}"
        return None

    def enabled(self, buttons: Sequence[int]) -> bool:
        """True while the deadman (enable button) is held, or always when it is not required."""
        return not self.require_enable_button or bool(buttons[self.enable_button])

    def command(self, axes: Sequence[float], buttons: Sequence[int]) -> Command:
        """The discrete command of the stick's position (idle while the deadman is released)."""
        if not self.enabled(buttons):
            return IDLE
        linear = float(axes[self.axis_linear_x])
        yaw = float(axes[self.axis_angular_yaw])
        walk = linear >= self.axis_threshold
        turn = 0 if abs(yaw) < self.axis_threshold else (1 if yaw > 0 else -1)
        if self.resources == 1 and walk and turn:
            # One action per step: the axis pushed further wins, walking on a tie.
            if abs(yaw) > linear:
                walk = False
            else:
                turn = 0
        return Command(walk, turn)


def command_to_joy(command: Command, layout: JoyLayout = JoyLayout()) -> tuple[list[float], list[int]]:
    """The Joy axes and buttons a gamepad sends for ``command`` (deadman held) under ``layout``."""
    axes = [0.0] * (max(layout.axis_linear_x, layout.axis_angular_yaw) + 1)
    buttons = [0] * (layout.enable_button + 1)
    buttons[layout.enable_button] = 1
    if command.walk:
        axes[layout.axis_linear_x] = 1.0
    if command.turn:
        axes[layout.axis_angular_yaw] = float(command.turn)
    return axes, buttons


def keys_to_command(pressed: Sequence[str], *, resources: int = 1) -> Command | None:
    """The command of the held teleop_twist_keyboard keys, or None when none of them is held.

    With several keys held the last one listed wins; with one resource a diagonal key (u, o) keeps
    only its turn, so a person steering never sends what the robot cannot do.
    """
    binding: tuple[int, int] | None = None
    for key in pressed:
        if key in KEY_BINDINGS:
            binding = KEY_BINDINGS[key]
    if binding is None:
        return None
    forward, turn = binding
    if resources == 1 and forward and turn:
        forward = 0
    return Command(bool(forward), turn)


class SkillJoy:
    """A skill file's gamepad mapping (teleop_twist_joy's names) read as discrete actions.

    The stick gives a Twist under the skill's ``gamepad`` (:func:`ebn_core.skills.action_twists.
    twist_of_joy`: axes, scales, enable button, threshold); the Twist gives the skill's actions by
    sign within the resources' capacities (:func:`~ebn_core.skills.action_twists.actions_of_twist`),
    so a stick pushed left with ``axis_linear.y`` strafes left if the skill declares such an
    action. The same interface as :class:`JoyLayout`, for the teach node.

    A skill whose actions are the paper's walk and turns is taught as the paper's robot:
    ``resources`` 1 keeps one action a step (the one pushed furthest relative to its speed, as
    :class:`JoyLayout` does), 2 lets walk and a turn combine; any other skill uses its own resources.
    """

    def __init__(self, skill: Skill, resources: int = 1) -> None:
        if skill.gamepad is None:
            raise ValueError(f"{skill.source}: gamepad: missing; teaching needs the stick's mapping")
        self.skill = skill
        self.gamepad: Gamepad = skill.gamepad
        self.enable_button = self.gamepad.enable_button
        self.require_enable_button = self.gamepad.require_enable_button
        self.paper = set(skill.action_names) <= set(ACTIONS)
        self.resources = resources if self.paper else len(skill.resources)

    def shortfall(self, axes: Sequence[float], buttons: Sequence[int]) -> str | None:
        """Why a Joy message cannot drive the mapping (naming the skill file's entry), or None."""
        for twist_field, axis in self.gamepad.axes.items():
            if axis >= len(axes):
                return (
                    f"Joy has {len(axes)} axes, {self.skill.source}: gamepad.{AXIS_OF_FIELD[twist_field]} "
                    f"is axis {axis}"
                )
        if self.require_enable_button and self.enable_button >= len(buttons):
            return (
                f"Joy has {len(buttons)} buttons, {self.skill.source}: gamepad.enable_button is "
                f"{self.enable_button}"
            )
        return None

    def enabled(self, buttons: Sequence[int]) -> bool:
        """True while the deadman is held, or always when it is not required."""
        return not self.require_enable_button or bool(buttons[self.enable_button])

    def command(self, axes: Sequence[float], buttons: Sequence[int]) -> Command:
        """The skill's actions the stick's position commands (idle while the deadman is released)."""
        twist = twist_of_joy(self.gamepad, axes, buttons)
        if twist is None:
            return IDLE
        actions = actions_of_twist(self.skill, twist)
        if self.paper and self.resources == 1 and len(actions) > 1:
            actions = (max(actions, key=lambda name: self._pushed(name, twist)),)
        return Command.from_actions(actions) if actions else IDLE

    def _pushed(self, name: str, twist: dict[str, float]) -> float:
        """How far the stick commands an action, relative to the action's own speed."""
        declared = self.skill.action(name).twist
        return min(twist.get(f, 0.0) / value for f, value in declared.items() if value)

    def twist(self, command: Command) -> dict[str, float]:
        """The Twist fields the skill declares for a command's actions."""
        return twist_of(self.skill, command.actions)
