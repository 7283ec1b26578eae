"""The teleop window's picture of the field (pygame, no rclpy): robot, heading, ball, goal radius,
obstacles and the current action, drawn top-down in world coordinates (x right, y up, mm), and the
striker world's field instead when the state says so (the 9 m x 6 m field, both goals with posts
and walls, the goal centre the percepts aim at, the ball's track since the episode began); and the
teaching session's state (a square in the top right corner, outlined so that it stands out on the
field: yellow waiting, red recording, light green finished; its two lines of text: demonstration k
of n, the counts, the last one's outcome; with corrections a third line: who drives, the network
or the person, and whether the run will be kept) and the keys (the session's only with a session).

Kept apart from the node so a test can draw a known state on an off-screen surface and check its
pixels.
"""

from __future__ import annotations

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
from ebn_core.worlds.striker.protocol import (
    BALL_RADIUS_M,
    FIELD_HALF_LENGTH_M,
    FIELD_HALF_WIDTH_M,
    GOAL_CENTRE_M,
    GOAL_DEPTH_M,
    GOAL_POST_RADIUS_M,
    GOAL_POST_Y_M,
)
from ebn_core.worlds.striker.protocol import OBSTACLE_RADIUS_M as STRIKER_OBSTACLE_RADIUS_M
from ebn_core.worlds.striker.protocol import ROBOT_RADIUS_M as STRIKER_ROBOT_RADIUS_M

BACKGROUND: Final = (24, 92, 40)
FIELD_LINE: Final = (235, 235, 235)
GOAL: Final = (255, 255, 255)
BALL_TRACK: Final = (255, 190, 110)
GRID: Final = (36, 110, 54)
ROBOT: Final = (40, 110, 230)
HEADING: Final = (250, 250, 250)
BALL: Final = (250, 140, 20)
GOAL_RADIUS: Final = (250, 220, 90)
OBSTACLE: Final = (200, 40, 40)
TEXT: Final = (250, 250, 250)
# The finished green is light (WCAG contrast 6.9 against the field; the darker (60, 200, 90) of
# before had 3.7 and the field's hue, so it vanished), and every square has a white ring.
PHASE_COLOURS: Final = {"waiting": (240, 200, 40), "recording": (220, 30, 30), "finished": (170, 255, 200)}
PHASE_OUTLINE: Final = (250, 250, 250)
PHASE_SQUARE: Final = 22  # pixels, in the top right corner, the ring included
PHASE_RING: Final = 3  # pixels of the ring
DRIVE_KEYS: Final = "drive: i walk, j / l turn, u / o walk+turn (2 resources), k stop"
SESSION_KEYS_LINE: Final = "session: Enter start, e end, Backspace discard last, r re-record"
_MINIMUM_SPAN_MM: Final = 5000.0
_MARGIN_MM: Final = 600.0
_STRIKER_MARGIN_MM: Final = 200.0
STRIKER_BALL_RADIUS_MM: Final = BALL_RADIUS_M * 1000.0
STRIKER_ROBOT_RADIUS_MM: Final = STRIKER_ROBOT_RADIUS_M * 1000.0
STRIKER_OBSTACLE_RADIUS_MM: Final = STRIKER_OBSTACLE_RADIUS_M * 1000.0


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
    driver: str = ""  # corrections: who drives and whether the run is kept ("" otherwise)
    striker: bool = False  # the striker world's field (MuJoCo): goals, and the ball rolls
    ball_track: list[tuple[float, float]] = field(default_factory=list)  # striker: ground truth, mm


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
        self._font: pygame.font.Font | None = None

    def fit(self, state: FieldState) -> None:
        """Centre and scale the view so robot, ball and obstacles are all visible (the striker's
        whole field with its goals)."""
        if state.striker:
            self.center = (0.0, 0.0)
            self.span_mm = 2.0 * (FIELD_HALF_LENGTH_M + GOAL_DEPTH_M) * 1000.0 + 2 * _STRIKER_MARGIN_MM
            return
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
        if state.striker:
            self._draw_striker_field(surface)
            if len(state.ball_track) > 1:
                track = [self.to_pixels(point) for point in state.ball_track]
                pygame.draw.lines(surface, BALL_TRACK, False, track, width=2)
        if state.ball is not None:
            center = self.to_pixels(state.ball)
            if not state.striker:
                pygame.draw.circle(surface, GOAL_RADIUS, center, self.radius(GO_TO_BALL_DISTANCE_MM), width=2)
            ball_mm = STRIKER_BALL_RADIUS_MM if state.striker else BALL_RADIUS_MM
            pygame.draw.circle(surface, BALL, center, max(3, self.radius(ball_mm)))
        obstacle_mm = STRIKER_OBSTACLE_RADIUS_MM if state.striker else OBSTACLE_RADIUS_MM
        for obstacle in state.obstacles:
            pygame.draw.circle(surface, OBSTACLE, self.to_pixels(obstacle), self.radius(obstacle_mm))
        if state.robot is not None:
            x, y, heading = state.robot
            center = self.to_pixels((x, y))
            robot_mm = STRIKER_ROBOT_RADIUS_MM if state.striker else ROBOT_RADIUS_MM
            pygame.draw.circle(surface, ROBOT, center, self.radius(robot_mm))
            angle = math.radians(heading)
            reach = 1.6 * robot_mm
            tip = self.to_pixels((x + reach * math.cos(angle), y + reach * math.sin(angle)))
            pygame.draw.line(surface, HEADING, center, tip, width=3)
        self._draw_text(surface, f"action: {state.action}", (8, 8))
        if state.info:
            self._draw_text(surface, state.info, (8, 30))
        lines = [*state.session, state.driver] if state.driver else state.session
        for row, line in enumerate(lines):
            self._draw_text(surface, line, (8, 52 + 22 * row))
        if state.phase in PHASE_COLOURS:
            corner = pygame.Rect(self.size[0] - PHASE_SQUARE - 6, 6, PHASE_SQUARE, PHASE_SQUARE)
            pygame.draw.rect(surface, PHASE_OUTLINE, corner)
            pygame.draw.rect(
                surface, PHASE_COLOURS[state.phase], corner.inflate(-2 * PHASE_RING, -2 * PHASE_RING)
            )
        # the session's keys only while a session runs (/teach/session said so): else they do nothing
        keys = [DRIVE_KEYS, SESSION_KEYS_LINE] if state.phase else [DRIVE_KEYS]
        for row, line in enumerate(reversed(keys)):
            self._draw_text(surface, line, (8, self.size[1] - 24 - 20 * row))

    def _draw_striker_field(self, surface: pygame.Surface) -> None:
        # The field's outline and centre line, both goals (the attacked one on the right, +x) as
        # their walls and posts, and the goal centre behind the mouth that the percepts aim at.
        length, width = FIELD_HALF_LENGTH_M * 1000.0, FIELD_HALF_WIDTH_M * 1000.0
        corners = [(-length, -width), (length, -width), (length, width), (-length, width)]
        pygame.draw.lines(surface, FIELD_LINE, True, [self.to_pixels(c) for c in corners], width=2)
        pygame.draw.line(surface, FIELD_LINE, self.to_pixels((0.0, -width)), self.to_pixels((0.0, width)))
        post, depth = GOAL_POST_Y_M * 1000.0, GOAL_DEPTH_M * 1000.0
        for sign in (1.0, -1.0):
            line, back = sign * length, sign * (length + depth)
            walls = [(line, post), (back, post), (back, -post), (line, -post)]
            pygame.draw.lines(surface, GOAL, False, [self.to_pixels(w) for w in walls], width=3)
            for y in (post, -post):
                pygame.draw.circle(
                    surface, GOAL, self.to_pixels((line, y)), max(2, self.radius(GOAL_POST_RADIUS_M * 1000.0))
                )
        aim = self.to_pixels((GOAL_CENTRE_M[0] * 1000.0, GOAL_CENTRE_M[1] * 1000.0))
        pygame.draw.circle(surface, GOAL_RADIUS, aim, 4, width=2)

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

    def _draw_text(self, surface: pygame.Surface, text: str, position: tuple[int, int]) -> None:
        if self._font is None:
            # the view's own font: one made before a pygame.quit() (a window closed) is freed, and
            # drawing with it crashes the process
            if not pygame.font.get_init():
                pygame.font.init()
            self._font = pygame.font.Font(None, 22)
        surface.blit(self._font.render(text, True, TEXT), position)
