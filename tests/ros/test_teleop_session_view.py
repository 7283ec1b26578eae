"""The teleop window shows the teaching session (phase square, lines) and its keys press session buttons."""

from __future__ import annotations

import os

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")  # headless: before pygame starts a display
import pygame

from ebn_core.teaching.session import RECORDING, WAITING, SessionButtons, SessionStatus
from ebn_teach_node import field_view
from ebn_teach_node.field_view import FieldState, FieldView
from ebn_teach_node.joy_mapping import SESSION_KEYS, press_session_buttons


def _pixels(state: FieldState) -> pygame.Surface:
    pygame.init()
    surface = pygame.Surface((400, 400))
    view = FieldView((400, 400))
    view.fit(state)
    view.draw(surface, state)
    return surface


def test_the_phase_square_is_yellow_while_waiting_and_red_while_recording() -> None:
    corner = (400 - 6 - field_view.PHASE_SQUARE // 2, 6 + field_view.PHASE_SQUARE // 2)
    for phase in (WAITING, RECORDING):
        status = SessionStatus(phase, 2, 5, 1, 0, 0, "exp1-train-s1000-0001", "1 success, kept")
        surface = _pixels(FieldState(robot=(0.0, 0.0, 0.0), phase=phase, session=status.lines()))
        assert tuple(surface.get_at(corner))[:3] == field_view.PHASE_COLOURS[phase]
    plain = _pixels(FieldState(robot=(0.0, 0.0, 0.0)))
    assert tuple(plain.get_at(corner))[:3] != field_view.PHASE_COLOURS[WAITING]


def test_the_session_lines_are_drawn_below_the_action() -> None:
    status = SessionStatus(WAITING, 3, 10, 2, 1, 0, "", "2 timeout, discarded")
    with_lines = _pixels(FieldState(robot=(0.0, 0.0, 0.0), phase=WAITING, session=status.lines()))
    without = _pixels(FieldState(robot=(0.0, 0.0, 0.0)))
    band = [(x, y) for x in range(8, 300) for y in range(52, 92)]
    lit = [sum(1 for p in band if tuple(s.get_at(p))[:3] == field_view.TEXT) for s in (with_lines, without)]
    assert lit[0] > 100 and lit[0] > 5 * max(lit[1], 1)
    assert status.lines()[0] == "WAITING - demonstration 3 of 10: press start when ready"


def test_session_keys_press_the_configured_joy_buttons() -> None:
    buttons = SessionButtons(start_button=4, end_button=5, discard_button=6, rerecord_button=7)
    assert set(SESSION_KEYS) == {"return", "e", "backspace", "r"}
    assert press_session_buttons([1], ["return"], buttons) == [1, 0, 0, 0, 1, 0, 0, 0]
    assert press_session_buttons([0, 0], ["backspace", "r", "i"], buttons) == [0, 0, 0, 0, 0, 0, 1, 1]
    assert press_session_buttons([0], [], buttons) == [0] * 8
