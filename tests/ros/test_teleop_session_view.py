"""The teleop window shows the teaching session (phase square, lines) and its keys press session buttons."""

from __future__ import annotations

import os

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")  # headless: before pygame starts a display
import pygame

from ebn_core.teaching.session import FINISHED, PHASES, RECORDING, WAITING, SessionButtons, SessionStatus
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


def _contrast(first: tuple[int, int, int], second: tuple[int, int, int]) -> float:
    """WCAG 2 contrast ratio of two sRGB colours (1: the same, 21: black on white)."""

    def luminance(colour: tuple[int, int, int]) -> float:
        linear = [
            c / 255 / 12.92 if c / 255 <= 0.03928 else ((c / 255 + 0.055) / 1.055) ** 2.4 for c in colour
        ]
        return 0.2126 * linear[0] + 0.7152 * linear[1] + 0.0722 * linear[2]

    high, low = sorted((luminance(first), luminance(second)), reverse=True)
    return (high + 0.05) / (low + 0.05)


def test_every_phase_square_stands_out_on_the_field_the_finished_one_too() -> None:
    size, ring = field_view.PHASE_SQUARE, field_view.PHASE_RING
    left = 400 - 6 - size
    for phase in PHASES:
        surface = _pixels(FieldState(robot=(0.0, 0.0, 0.0), phase=phase))
        assert tuple(surface.get_at((left + size // 2, 6 + size // 2)))[:3] == field_view.PHASE_COLOURS[phase]
        for edge in ((left, 6), (left + size - 1, 6 + size - 1), (left + ring - 1, 6 + size // 2)):
            assert tuple(surface.get_at(edge))[:3] == field_view.PHASE_OUTLINE, (phase, edge)
    # the ring is as bright as the field's lines; the finished green is light, not the field's
    for background in (field_view.BACKGROUND, field_view.GRID):
        assert _contrast(field_view.PHASE_OUTLINE, background) > 4.5  # WCAG AA for text, even
        assert _contrast(field_view.PHASE_COLOURS[FINISHED], background) > 4.5


def _lit(surface: pygame.Surface, rows: range) -> int:
    return sum(tuple(surface.get_at((x, y)))[:3] == field_view.TEXT for x in range(8, 300) for y in rows)


def test_the_session_keys_are_listed_only_with_a_session() -> None:
    session_row = range(400 - 44, 400 - 26)  # the line above the drive keys
    drive_row = range(400 - 24, 400 - 6)
    alone = _pixels(FieldState(robot=(0.0, 0.0, 0.0)))
    teaching = _pixels(FieldState(robot=(0.0, 0.0, 0.0), phase=WAITING))
    assert _lit(alone, drive_row) > 100 and _lit(teaching, drive_row) > 100
    assert _lit(alone, session_row) == 0 and _lit(teaching, session_row) > 100


def test_the_corrections_driver_line_is_drawn_below_the_session_lines() -> None:
    status = SessionStatus(RECORDING, 1, 3, 0, 0, 0, corrections=True)
    third = range(52 + 44, 52 + 44 + 18)
    plain = _pixels(FieldState(robot=(0.0, 0.0, 0.0), phase=RECORDING, session=status.lines()))
    driver = "DRIVING: network - not kept unless you take over"
    shown = _pixels(FieldState(robot=(0.0, 0.0, 0.0), phase=RECORDING, session=status.lines(), driver=driver))
    assert _lit(plain, third) == 0 and _lit(shown, third) > 100
