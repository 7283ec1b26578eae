"""The teleop window's /joy sources: one frame_id per source, a gamepad dropped when it goes, and
the teach node's stick timing the gamepad out while the window's keyboard goes on publishing."""

from __future__ import annotations

import os

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")  # headless: before pygame starts a display
import pygame

from ebn_core.teaching.session import SessionButtons
from ebn_core.teaching.stick import JoyInput, Stick
from ebn_core.worlds.actions import Command
from ebn_teach_node.joy_mapping import JoyLayout
from ebn_teach_node.teleop_sources import (
    KEYS_FRAME,
    Gamepads,
    JoyValues,
    gamepad_frame,
    keyboard_joy,
    window_joys,
)
from ebn_testing.teleop import FakeGamepad

LAYOUT = JoyLayout(enable_button=0, axis_linear_x=1, axis_angular_yaw=0)
SESSION = SessionButtons()  # start 7, end 6, discard 1, re-record 3


def _plugged(*pads: FakeGamepad) -> tuple[Gamepads, list[str], list[FakeGamepad]]:
    slots = list(pads)  # SDL's device list: index -> device
    lines: list[str] = []
    return Gamepads(lambda index: slots[index], lambda: len(slots), lines.append), lines, slots


def test_a_gamepad_is_sent_under_its_own_frame_and_dropped_when_unplugged() -> None:
    pad = FakeGamepad(7, [0.0, -1.0], [1, 0, 0, 0, 0, 0, 0, 0])  # SDL: stick forward is -1
    gamepads, lines, slots = _plugged(pad)
    reading = gamepads.read()
    assert reading == JoyValues(gamepad_frame(7), [-0.0, 1.0], [1, 0, 0, 0, 0, 0, 0, 0])  # joy_node's sign
    assert reading.frame_id == "teleop/gamepad/7" and reading.frame_id != KEYS_FRAME
    gamepads.handle(pygame.event.Event(pygame.JOYDEVICEREMOVED, instance_id=3))  # another device
    assert gamepads.read() is not None
    gamepads.handle(pygame.event.Event(pygame.JOYDEVICEREMOVED, instance_id=7))
    assert gamepads.read() is None
    assert "teleop/gamepad/7 unplugged: its /joy stops" in lines[-1]
    # plugged in again: a new connection, a new frame (the teach node sees a new source)
    slots[0] = FakeGamepad(8, [0.0, 0.0], [0] * 8)
    gamepads.handle(pygame.event.Event(pygame.JOYDEVICEADDED, device_index=0))
    again = gamepads.read()
    assert again is not None and again.frame_id == "teleop/gamepad/8"


def test_a_gamepad_that_cannot_be_read_any_more_is_dropped() -> None:
    pad = FakeGamepad(4, [0.0, -1.0], [1])
    gamepads, lines, _ = _plugged(pad)
    assert gamepads.read() is not None
    pad.attached = False  # gone between SDL's events
    assert gamepads.read() is None and gamepads.read() is None
    assert "cannot be read" in lines[-1]


def test_without_a_gamepad_only_the_keyboard_is_sent() -> None:
    gamepads, lines, _ = _plugged()
    assert gamepads.read() is None and lines == []
    (keys,) = window_joys(None, [], [], LAYOUT, SESSION)
    assert keys == JoyValues(KEYS_FRAME, [0.0, 0.0], [0])  # stick at rest, deadman released
    (walking,) = window_joys(None, ["i"], [], LAYOUT, SESSION)
    assert walking.buttons[0] == 1 and LAYOUT.command(walking.axes, walking.buttons) == Command(walk=True)


def test_session_keys_press_the_buttons_of_the_source_that_drives_in_the_window() -> None:
    pad = JoyValues(gamepad_frame(7), [0.0, 1.0], [1, 0, 0, 0, 0, 0, 0, 0])
    keys, gamepad = window_joys(pad, [], ["e"], LAYOUT, SESSION)
    assert (keys.frame_id, gamepad.frame_id) == (KEYS_FRAME, "teleop/gamepad/7")
    assert gamepad.buttons[SESSION.end_button] == 1 and len(keys.buttons) == 1  # the gamepad drives
    keys, gamepad = window_joys(pad, ["i"], ["e"], LAYOUT, SESSION)  # a drive key held: the keyboard
    assert keys.buttons[SESSION.end_button] == 1 and gamepad.buttons == pad.buttons
    (alone,) = window_joys(None, [], ["return"], LAYOUT, SESSION)
    assert alone.buttons[SESSION.start_button] == 1 and alone.buttons[0] == 0


def test_the_teach_nodes_stick_releases_a_silent_gamepad_while_the_window_sends_its_keys() -> None:
    """The window's two sources through the teach node's stick: the gamepad holds the deadman and
    walks; unplugged, the window sends only the keyboard's Joy (at 30 Hz) and the stick lets go."""
    stick = Stick(LAYOUT, timeout_s=0.5)
    pad = FakeGamepad(7, [0.0, -1.0], [1, 0, 0, 0, 0, 0, 0, 0])
    gamepads, _, _ = _plugged(pad)
    frame_ns = 33_000_000
    now = 0

    def frame() -> None:
        nonlocal now
        now += frame_ns
        for values in window_joys(gamepads.read(), [], [], LAYOUT, SESSION):
            stick.receive(JoyInput(values.frame_id, values.axes, values.buttons, now), now)

    for _ in range(10):
        frame()
    assert stick.holding and stick.command() == Command(walk=True)
    gamepads.handle(pygame.event.Event(pygame.JOYDEVICEREMOVED, instance_id=7))
    for _ in range(10):  # 0.33 s: not yet the timeout, the gamepad's last message still holds
        frame()
    assert stick.command() == Command(walk=True)
    for _ in range(10):  # past 0.5 s without the gamepad's /joy
        frame()
    assert not stick.holding and stick.command().is_idle


def test_keyboard_joy_holds_the_deadman_only_while_a_drive_key_is_held() -> None:
    assert keyboard_joy([], LAYOUT).buttons == [0]
    assert keyboard_joy(["k"], LAYOUT).buttons == [1]  # k: stop, with the deadman held
    assert keyboard_joy(["x"], LAYOUT).buttons == [0]
