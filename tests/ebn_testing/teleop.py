"""A gamepad as SDL hands it to the teleop window, for tests without a device (no rclpy)."""

from __future__ import annotations

import pygame


class FakeGamepad:
    """A gamepad as SDL hands it out: an instance id per connection; unplugged, reading fails."""

    def __init__(self, instance_id: int, axes: list[float], buttons: list[int]) -> None:
        self.instance_id = instance_id
        self.axes = axes
        self.buttons = buttons
        self.attached = True

    def get_instance_id(self) -> int:
        """SDL's id of this connection."""
        return self.instance_id

    def get_name(self) -> str:
        return "Fake Pad"

    def get_numaxes(self) -> int:
        return len(self.axes)

    def get_axis(self, axis_number: int, /) -> float:
        if not self.attached:
            raise pygame.error("Joystick not initialized")
        return self.axes[axis_number]

    def get_numbuttons(self) -> int:
        return len(self.buttons)

    def get_button(self, button: int, /) -> bool:
        if not self.attached:
            raise pygame.error("Joystick not initialized")
        return bool(self.buttons[button])
