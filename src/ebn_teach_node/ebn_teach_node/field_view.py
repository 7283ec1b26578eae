"""The teleop window's picture of the field (pygame, no rclpy): robot, heading, ball, goal radius,
obstacles and the current action, drawn top-down in world coordinates (x right, y up, mm), and the
teaching session's state (a coloured square in the top right corner: yellow waiting, red
recording, green finished; its two lines of text: demonstration k of n, the counts, the last one's
outcome) and the keys.

Kept apart from the node so a test can draw a known state on an off-screen surface and check its
pixels.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field
from typing import Final

import pygame

from ebn_core.worlds.protocol import (
    BALL_RADIUS_MM,
    GO_TO_BALL_DISTANCE_MM,
    OBSTACLE_RADIUS_MM,
    ROBOT_RADIUS_MM,
)

BACKGROUND: Final = (24, 92, 40)
GRID: Final = (36, 110, 54)
ROBOT: Final = (40, 110, 230)
HEADING: Final = (250, 250, 250)
BALL: Final = (250, 140, 20)
GOAL_RADIUS: Final = (250, 220, 90)
OBSTACLE: Final = (200, 40, 40)
TEXT: Final = (250, 250, 250)
PHASE_COLOURS: Final = {"waiting": (240, 200, 40), "recording": (220, 30, 30), "finished": (60, 200, 90)}
PHASE_SQUARE: Final = 18  # pixels, in the top right corner
KEY_LINES: Final = (
    "drive: i walk, j / l turn, u / o walk+turn (2 resources), k stop",
    "session: Enter start, e end, Backspace discard last, r re-record",
)
_MINIMUM_SPAN_MM: Final = 5000.0
_MARGIN_MM: Final = 600.0


@dataclass
class FieldState:
    """What the window shows: world poses in mm and degrees, and a line about the current action."""

    robot: tuple[float, float, float] | None = None
    ball: tuple[float, float] | None = None
    obstacles: list[tuple[float, float]] = field(default_factory=list)
    action: str = "none"
    info: str = ""
    phase: str = ""  # the teaching session's phase ("" when no session runs)
    session: list[str] = field(default_factory=list)  # its lines of text


def base_link_to_world(
    robot: tuple[float, float, float], point_m: tuple[float, float]
) -> tuple[float, float]:
    """A base_link point (metres, x forward, y left) in world millimetres, given the robot's pose."""
    x, y, heading = robot
    angle = math.radians(heading)
    px, py = point_m[0] * 1000.0, point_m[1] * 1000.0
    return (x + px * math.cos(angle) - py * math.sin(angle), y + px * math.sin(angle) + py * math.cos(angle))


class FieldView:
    """Maps world millimetres to window pixels, keeping everything of interest in view."""

    def __init__(self, size: tuple[int, int]) -> None:
        self.size = size
        self.center = (0.0, 0.0)
        self.span_mm = _MINIMUM_SPAN_MM

    def fit(self, state: FieldState) -> None:
        """Centre and scale the view so robot, ball and obstacles are all visible."""
        points = list(state.obstacles)
        if state.robot is not None:
            points.append(state.robot[:2])
        if state.ball is not None:
            points.append(state.ball)
        if not points:
            return
        xs = [p[0] for p in points]
        ys = [p[1] for p in points]
        self.center = ((min(xs) + max(xs)) / 2.0, (min(ys) + max(ys)) / 2.0)
        extent = max(max(xs) - min(xs), max(ys) - min(ys)) + 2 * _MARGIN_MM
        self.span_mm = max(_MINIMUM_SPAN_MM, extent)

    @property
    def scale(self) -> float:
        """Pixels per millimetre."""
        return min(self.size) / self.span_mm

    def to_pixels(self, point: tuple[float, float]) -> tuple[int, int]:
        """The window pixel of a world point (y up on the screen)."""
        width, height = self.size
        px = width / 2.0 + (point[0] - self.center[0]) * self.scale
        py = height / 2.0 - (point[1] - self.center[1]) * self.scale
        return (round(px), round(py))

    def radius(self, millimetres: float) -> int:
        """A length in pixels, at least one."""
        return max(1, round(millimetres * self.scale))

    def draw(self, surface: pygame.Surface, state: FieldState) -> None:
        """Draw ``state`` on ``surface``: grid, goal radius, ball, obstacles, robot, heading, action."""
        surface.fill(BACKGROUND)
        self._draw_grid(surface)
        if state.ball is not None:
            center = self.to_pixels(state.ball)
            pygame.draw.circle(surface, GOAL_RADIUS, center, self.radius(GO_TO_BALL_DISTANCE_MM), width=2)
            pygame.draw.circle(surface, BALL, center, self.radius(BALL_RADIUS_MM))
        for obstacle in state.obstacles:
            pygame.draw.circle(surface, OBSTACLE, self.to_pixels(obstacle), self.radius(OBSTACLE_RADIUS_MM))
        if state.robot is not None:
            x, y, heading = state.robot
            center = self.to_pixels((x, y))
            pygame.draw.circle(surface, ROBOT, center, self.radius(ROBOT_RADIUS_MM))
            angle = math.radians(heading)
            reach = 1.6 * ROBOT_RADIUS_MM
            tip = self.to_pixels((x + reach * math.cos(angle), y + reach * math.sin(angle)))
            pygame.draw.line(surface, HEADING, center, tip, width=3)
        self._draw_text(surface, f"action: {state.action}", (8, 8))
        if state.info:
            self._draw_text(surface, state.info, (8, 30))
        for row, line in enumerate(state.session):
            self._draw_text(surface, line, (8, 52 + 22 * row))
        if state.phase in PHASE_COLOURS:
            corner = pygame.Rect(self.size[0] - PHASE_SQUARE - 6, 6, PHASE_SQUARE, PHASE_SQUARE)
            pygame.draw.rect(surface, PHASE_COLOURS[state.phase], corner)
        for row, line in enumerate(reversed(KEY_LINES)):
            self._draw_text(surface, line, (8, self.size[1] - 24 - 20 * row))

    def _draw_grid(self, surface: pygame.Surface) -> None:
        # One line per metre, so a person can judge distances.
        half = self.span_mm / 2.0
        start_x = math.floor((self.center[0] - half) / 1000.0) * 1000.0
        start_y = math.floor((self.center[1] - half) / 1000.0) * 1000.0
        width, height = self.size
        for k in range(int(self.span_mm / 1000.0) + 3):
            gx, _ = self.to_pixels((start_x + 1000.0 * k, 0.0))
            _, gy = self.to_pixels((0.0, start_y + 1000.0 * k))
            pygame.draw.line(surface, GRID, (gx, 0), (gx, height))
            pygame.draw.line(surface, GRID, (0, gy), (width, gy))

    @staticmethod
    def _draw_text(surface: pygame.Surface, text: str, position: tuple[int, int]) -> None:
        surface.blit(_font().render(text, True, TEXT), position)


@functools.lru_cache(maxsize=1)
def _font() -> pygame.font.Font:
    if not pygame.font.get_init():
        pygame.font.init()
    return pygame.font.Font(None, 22)
