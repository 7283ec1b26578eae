"""The teleop window's /joy sources: the keyboard's virtual stick and a gamepad, each its own.

The window publishes one Joy per source and frame, each with its own ``header.frame_id``
(:data:`KEYS_FRAME`, and :func:`gamepad_frame` of the gamepad's SDL instance id), so the teach node
times each source out on its own (:class:`ebn_core.teaching.stick.Stick`): a gamepad that is
unplugged, or that SDL reports as gone, stops being sent at once, and its silence releases the
deadman in the teach node even though the window goes on publishing the keyboard's Joy at its
frame rate. The window cannot tell a frozen gamepad from a steady hand (SDL sends nothing while
nothing changes, as a held stick at its stop does), so it sends a gamepad's state for as long as
SDL has the gamepad.

The session keys (Enter, e, Backspace, r) press the session buttons in the Joy of the source that
drives in the window: the keyboard's while a drive key is held or no gamepad is there, else the
gamepad's (so "end" works while the gamepad holds the deadman; the teach node ignores the others'
buttons meanwhile).

Pure pygame events and a device opener (no rclpy), so a test can plug and unplug a fake gamepad.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Final, Protocol

import pygame

from ebn_core.teaching.session import SessionButtons
from ebn_core.worlds.actions import IDLE
from ebn_teach_node.joy_mapping import JoyLayout, command_to_joy, keys_to_command, press_session_buttons

KEYS_FRAME: Final = "teleop/keys"
GAMEPAD_FRAME_PREFIX: Final = "teleop/gamepad/"


def gamepad_frame(instance_id: int) -> str:
    """The frame_id of a gamepad's Joy (SDL's instance id: a gamepad plugged in again is new)."""
    return f"{GAMEPAD_FRAME_PREFIX}{instance_id}"


class Device(Protocol):
    """What the window reads of a gamepad (pygame.joystick.JoystickType)."""

    def get_instance_id(self) -> int:
        """SDL's id of this connection of the device."""
        ...

    def get_name(self) -> str:
        """The device's name."""
        ...

    def get_numaxes(self) -> int:
        """How many axes."""
        ...

    def get_axis(self, axis_number: int, /) -> float:
        """An axis in [-1, 1] (SDL's sign: forward and left negative)."""
        ...

    def get_numbuttons(self) -> int:
        """How many buttons."""
        ...

    def get_button(self, button: int, /) -> bool:
        """Whether a button is held."""
        ...


@dataclass(frozen=True)
class JoyValues:
    """One Joy the window publishes: its source's frame, axes and buttons."""

    frame_id: str
    axes: list[float]
    buttons: list[int]


class Gamepads:
    """The one gamepad the window passes through: opened when it is plugged in, dropped when it
    is unplugged or cannot be read.

    Args:
        open_device: Opens SDL's device ``index`` (pygame.joystick.Joystick).
        count: How many devices SDL has now (pygame.joystick.get_count).
        log: Called with a line when a gamepad comes or goes.
    """

    def __init__(
        self,
        open_device: Callable[[int], Device],
        count: Callable[[], int],
        log: Callable[[str], None] = lambda line: None,
    ) -> None:
        self._open = open_device
        self._log = log
        self.device: Device | None = None
        if count() > 0:
            self._take(0)

    def _take(self, index: int) -> None:
        try:
            self.device = self._open(index)
        except pygame.error as error:  # unplugged again before it could be opened
            self._log(f"gamepad {index} cannot be opened: {error}")
            return
        self._log(f"gamepad: {self.device.get_name()} ({gamepad_frame(self.device.get_instance_id())})")

    def _drop(self, why: str) -> None:
        if self.device is not None:
            self._log(f"gamepad {gamepad_frame(self.device.get_instance_id())} {why}: its /joy stops")
        self.device = None

    def handle(self, event: pygame.event.Event) -> None:
        """Follow SDL's hot-plug events (a device added, a device removed)."""
        if event.type == pygame.JOYDEVICEADDED and self.device is None:
            self._take(event.device_index)
        elif (
            event.type == pygame.JOYDEVICEREMOVED
            and self.device is not None
            and event.instance_id == self.device.get_instance_id()
        ):
            self._drop("unplugged")

    def read(self) -> JoyValues | None:
        """The gamepad's Joy as joy_node reports it (axes negated to its sign), None without one."""
        device = self.device
        if device is None:
            return None
        try:
            axes = [-device.get_axis(k) for k in range(device.get_numaxes())]
            buttons = [int(device.get_button(k)) for k in range(device.get_numbuttons())]
        except pygame.error as error:  # SDL lost it between its events
            self._drop(f"cannot be read ({error})")
            return None
        return JoyValues(gamepad_frame(device.get_instance_id()), axes, buttons)


def keyboard_joy(pressed: Sequence[str], layout: JoyLayout) -> JoyValues:
    """The keyboard's virtual stick: the held drive key's command with the deadman held, or the
    stick at rest with the deadman released when no drive key is held."""
    command = keys_to_command(pressed, resources=layout.resources)
    axes, buttons = command_to_joy(IDLE if command is None else command, layout)
    if command is None:
        buttons[layout.enable_button] = 0
    return JoyValues(KEYS_FRAME, axes, buttons)


def window_joys(
    gamepad: JoyValues | None,
    pressed: Sequence[str],
    held_session_keys: Sequence[str],
    layout: JoyLayout,
    session: SessionButtons,
) -> list[JoyValues]:
    """Every Joy of one frame: the keyboard's always, the gamepad's while there is one; the held
    session keys pressed in the keyboard's while a drive key is held or no gamepad is there, else
    in the gamepad's."""
    keys = keyboard_joy(pressed, layout)
    if held_session_keys:
        keyboard_drives = gamepad is None or bool(keys.buttons[layout.enable_button])
        if keyboard_drives:
            keys = JoyValues(
                keys.frame_id, keys.axes, press_session_buttons(keys.buttons, held_session_keys, session)
            )
        else:
            assert gamepad is not None
            pressed_buttons = press_session_buttons(gamepad.buttons, held_session_keys, session)
            gamepad = JoyValues(gamepad.frame_id, gamepad.axes, pressed_buttons)
    return [keys] if gamepad is None else [keys, gamepad]
