"""How the striker world is drawn (its ``drawing``: :mod:`ebn_core.analysis.render` calls these).

The whole field (9 m x 6 m) with its lines, both goals (posts, side and back walls; the attacked
one on the right), the goal centre the percepts aim at, obstacles with their collision radius,
and the ball: its start, its track (from the record's ball ground truth) and where it ended.
"""

from __future__ import annotations

from typing import Any, Final

import numpy as np
import numpy.typing as npt

from ebn_core.worlds.demonstration import Situation
from ebn_core.worlds.striker.protocol import (
    BALL_RADIUS_M,
    FIELD_HALF_LENGTH_M,
    FIELD_HALF_WIDTH_M,
    GOAL_CENTRE_M,
    GOAL_DEPTH_M,
    GOAL_POST_RADIUS_M,
    GOAL_POST_Y_M,
    OBSTACLE_CLEARANCE_M,
    OBSTACLE_RADIUS_M,
)

_MM: Final = 1000.0
BALL_RADIUS_MM: Final = BALL_RADIUS_M * _MM  # the ball track's end (analysis.render)
BALL_TRACK_COLOUR: Final = "#ef6c00"  # as analysis.render's ball track
_FIELD_COLOUR: Final = "#e8f5e9"
_LINE_COLOUR: Final = "#9e9e9e"
_GOAL_COLOUR: Final = "#424242"
_OBSTACLE_COLOUR: Final = "#616161"


def extent(situation: Situation, poses: npt.NDArray[np.float64]) -> tuple[float, float, float, float]:
    """The drawn area (mm): the field, the goals behind it and a margin (whatever the situation)."""
    del situation, poses
    x = (FIELD_HALF_LENGTH_M + GOAL_DEPTH_M + 0.3) * _MM
    y = (FIELD_HALF_WIDTH_M + 0.3) * _MM
    return (-x, x, -y, y)


def draw_field(axes: Any, situation: Situation) -> None:
    """The field, both goals, the goal centre, the obstacles and the ball's start."""
    from matplotlib.patches import Circle, Rectangle

    length, width = FIELD_HALF_LENGTH_M * _MM, FIELD_HALF_WIDTH_M * _MM
    axes.add_patch(
        Rectangle(
            (-length, -width),
            2 * length,
            2 * width,
            fc=_FIELD_COLOUR,
            ec=_LINE_COLOUR,
            lw=1.5,
            zorder=0,
        )
    )
    axes.plot([0, 0], [-width, width], color=_LINE_COLOUR, lw=1.0, zorder=0)
    post, depth = GOAL_POST_Y_M * _MM, GOAL_DEPTH_M * _MM
    for sign in (1.0, -1.0):  # the attacked goal (+x) and the own goal (-x)
        line = sign * length
        back = sign * (length + depth)
        axes.plot(
            [line, back, back, line],
            [post, post, -post, -post],
            color=_GOAL_COLOUR,
            lw=2.5,
            zorder=2,
        )
        for y in (post, -post):
            axes.add_patch(Circle((line, y), GOAL_POST_RADIUS_M * _MM, color=_GOAL_COLOUR, zorder=3))
    axes.plot(*(v * _MM for v in GOAL_CENTRE_M), marker="x", color=_GOAL_COLOUR, ms=7, zorder=3)
    for ox, oy in situation.obstacles:
        axes.add_patch(
            Circle((ox, oy), OBSTACLE_RADIUS_M * _MM, color=_OBSTACLE_COLOUR, alpha=0.85, zorder=2)
        )
        axes.add_patch(
            Circle(
                (ox, oy),
                OBSTACLE_CLEARANCE_M * _MM,
                fill=False,
                ls="--",
                lw=1.0,
                ec="#c62828",
                zorder=2,
            )
        )
    axes.add_patch(
        Circle(situation.ball, BALL_RADIUS_M * _MM, fc="white", ec=BALL_TRACK_COLOUR, lw=1.5, zorder=4)
    )


def legend_handles(situation: Situation) -> list[Any]:
    """The legend entries of a striker picture."""
    from matplotlib.lines import Line2D

    handles = [
        Line2D([], [], color=BALL_TRACK_COLOUR, marker="o", label="ball track"),
        Line2D([], [], color=_GOAL_COLOUR, lw=2.5, label="goals (attack: right)"),
        Line2D([], [], color=_GOAL_COLOUR, marker="x", ls="", label="goal centre (percepts)"),
    ]
    if situation.obstacles:
        handles.append(Line2D([], [], marker="o", ls="", color=_OBSTACLE_COLOUR, label="obstacle"))
    return handles
