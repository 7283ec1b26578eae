"""Top-down pictures of situations and demonstrations (PNG) and their animation (GIF).

What a person should see at a glance: where the robot started and how it went (path with a heading
tick per step, the start and end disks), the ball with its goal radius (the robot's centre must
come within 300 mm, facing it within 20 degrees), the obstacles with their collision radius (the
robot's centre inside it means contact), and the outcome in the title and the colour of the end.
Matplotlib with the Agg backend: no display needed. A world with a ``drawing`` of its own draws
its field (the striker's: the whole field with both goals and the ball's track,
:mod:`ebn_core.worlds.striker.drawing`); the others get the paper's robot, ball and obstacles.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Final

import numpy as np
import numpy.typing as npt

from ebn_core.worlds.demonstration import (
    AVOID_OBSTACLE,
    COLLISION,
    INVALID,
    OUT,
    OWN_GOAL,
    SUCCESS,
    TIMEOUT,
    Demonstration,
    Situation,
)
from ebn_core.worlds.protocol import (
    AVOID_OBSTACLE_DISTANCE_MM,
    BALL_RADIUS_MM,
    GO_TO_BALL_DISTANCE_MM,
    OBSTACLE_CLEARANCE_MM,
    OBSTACLE_RADIUS_MM,
    ROBOT_RADIUS_MM,
)

OUTCOME_COLOURS: Final = {
    SUCCESS: "#2e7d32",
    COLLISION: "#c62828",
    TIMEOUT: "#6a1b9a",
    OUT: "#ad1457",
    OWN_GOAL: "#b71c1c",
    INVALID: "#000000",
    None: "#1565c0",
}
_PATH_COLOUR: Final = "#1565c0"
BALL_TRACK_COLOUR: Final = "#ef6c00"
_BALL_COLOUR: Final = "#ff9800"
_OBSTACLE_COLOUR: Final = "#616161"
_TICK_MM: Final = 120.0
_MARGIN_MM: Final = 600.0


def _pyplot() -> Any:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _drawing(situation: Situation) -> Any:
    """The drawing of the situation's world (None: the paper's; also for a set no world names)."""
    from ebn_core.worlds.registry import WorldRegistryError, world_of

    try:
        return world_of(situation.experiment).drawing
    except WorldRegistryError:
        return None


def _extent(situation: Situation, poses: npt.NDArray[np.float64]) -> tuple[float, float, float, float]:
    drawing = _drawing(situation)
    if drawing is not None:
        extent: tuple[float, float, float, float] = drawing.extent(situation, poses)
        return extent
    xs = [situation.ball[0], *(x for x, _ in situation.obstacles), *poses[:, 0].tolist()]
    ys = [situation.ball[1], *(y for _, y in situation.obstacles), *poses[:, 1].tolist()]
    return (min(xs) - _MARGIN_MM, max(xs) + _MARGIN_MM, min(ys) - _MARGIN_MM, max(ys) + _MARGIN_MM)


def _draw_scene(axes: Any, situation: Situation) -> None:
    """Ball with its goal radius, obstacles with their collision (and avoidance) radius."""
    from matplotlib.patches import Circle

    drawing = _drawing(situation)
    if drawing is not None:
        drawing.draw_field(axes, situation)
        return

    for ox, oy in situation.obstacles:
        axes.add_patch(Circle((ox, oy), OBSTACLE_RADIUS_MM, color=_OBSTACLE_COLOUR, alpha=0.85, zorder=2))
        axes.add_patch(
            Circle((ox, oy), OBSTACLE_CLEARANCE_MM, fill=False, ls="--", lw=1.0, ec="#c62828", zorder=2)
        )
        if situation.skill == AVOID_OBSTACLE:
            axes.add_patch(
                Circle(
                    (ox, oy),
                    OBSTACLE_CLEARANCE_MM + AVOID_OBSTACLE_DISTANCE_MM,
                    fill=False,
                    ls=":",
                    lw=1.2,
                    ec="#2e7d32",
                    zorder=2,
                )
            )
    bx, by = situation.ball
    axes.add_patch(
        Circle(
            (bx, by), GO_TO_BALL_DISTANCE_MM, fill=True, fc="#c8e6c9", ec="#2e7d32", ls="--", lw=1.2, zorder=1
        )
    )
    axes.add_patch(Circle((bx, by), BALL_RADIUS_MM, color=_BALL_COLOUR, zorder=4))


def _robot(axes: Any, x: float, y: float, heading: float, colour: str, *, filled: bool) -> list[Any]:
    from matplotlib.patches import Circle

    disk = Circle(
        (x, y), ROBOT_RADIUS_MM, fc=colour if filled else "white", ec=colour, lw=2.0, alpha=0.9, zorder=5
    )
    axes.add_patch(disk)
    angle = math.radians(heading)
    (nose,) = axes.plot(
        [x, x + ROBOT_RADIUS_MM * 1.6 * math.cos(angle)],
        [y, y + ROBOT_RADIUS_MM * 1.6 * math.sin(angle)],
        color="black" if filled else colour,
        lw=2.0,
        zorder=6,
    )
    return [disk, nose]


def _xyh(pose: npt.NDArray[np.float64]) -> tuple[float, float, float]:
    return (float(pose[0]), float(pose[1]), float(pose[2]))


def _heading_ticks(poses: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    """Segments (N, 2, 2) from each pose along its heading."""
    angles = np.radians(poses[:, 2])
    starts = poses[:, :2]
    ends = starts + _TICK_MM * np.column_stack((np.cos(angles), np.sin(angles)))
    return np.stack((starts, ends), axis=1)


def _legend(axes: Any, with_path: bool, situation: Situation) -> None:
    from matplotlib.lines import Line2D

    drawing = _drawing(situation)
    if drawing is not None:
        handles = drawing.legend_handles(situation)
        if with_path:
            handles.append(Line2D([], [], color=_PATH_COLOUR, label="robot path, heading ticks"))
        axes.legend(
            handles=handles, loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=8, borderaxespad=0.0
        )
        return
    handles = [
        Line2D([], [], marker="o", ls="", color=_BALL_COLOUR, label="ball"),
        Line2D([], [], ls="--", color="#2e7d32", label=f"goal radius {GO_TO_BALL_DISTANCE_MM:.0f} mm"),
    ]
    if situation.obstacles:
        handles += [
            Line2D([], [], marker="o", ls="", color=_OBSTACLE_COLOUR, label="obstacle"),
            Line2D([], [], ls="--", color="#c62828", label="collision radius"),
        ]
        if situation.skill == AVOID_OBSTACLE:
            handles.append(Line2D([], [], ls=":", color="#2e7d32", label="avoided beyond"))
    if with_path:
        handles.append(Line2D([], [], color=_PATH_COLOUR, label="robot path, heading ticks"))
    # outside the plot, on the right: it never hides the robot or an obstacle
    axes.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=8, borderaxespad=0.0)


def _draw_ball_track(axes: Any, situation: Situation, balls: npt.NDArray[np.float64] | None) -> None:
    """The ball's path and where it ended (a record with the ball's ground truth: it rolled)."""
    from matplotlib.patches import Circle

    if balls is None or len(balls) == 0:
        return
    radius = float(getattr(_drawing(situation), "BALL_RADIUS_MM", BALL_RADIUS_MM))
    axes.plot(balls[:, 0], balls[:, 1], color=BALL_TRACK_COLOUR, lw=1.6, zorder=4)
    axes.add_patch(Circle(tuple(balls[-1]), radius, color=BALL_TRACK_COLOUR, zorder=5))


def _figure(situation: Situation, poses: npt.NDArray[np.float64], *, width: float = 7.0) -> tuple[Any, Any]:
    plt = _pyplot()
    x0, x1, y0, y1 = _extent(situation, poses)
    height = max(3.5, min(9.0, width * (y1 - y0) / max(x1 - x0, 1.0)))
    legend_width = 2.2  # inches for the legend beside the plot
    figure, axes = plt.subplots(figsize=(width + legend_width, height), dpi=100)
    axes.set_xlim(x0, x1)
    axes.set_ylim(y0, y1)
    axes.set_aspect("equal")
    axes.set_xlabel("x [mm]")
    axes.set_ylabel("y [mm]")
    axes.grid(True, lw=0.4, alpha=0.5)
    _draw_scene(axes, situation)
    return figure, axes


def default_title(demonstration: Demonstration) -> str:
    """``exp1-train-s1000-0003 · go_to_ball · success after 29 steps``."""
    return (
        f"{demonstration.situation.name} · {demonstration.skill} · "
        f"{demonstration.outcome} after {demonstration.steps} steps"
    )


def render_demonstration(demonstration: Demonstration, path: str | Path, *, title: str | None = None) -> Path:
    """Draw a demonstration top-down as a PNG and return the path written.

    Args:
        demonstration: The episode (its situation and ground-truth poses are drawn).
        path: The PNG file to write (its folder is created).
        title: The figure title (default: the situation, skill and outcome).
    """
    from matplotlib.collections import LineCollection

    situation = demonstration.situation
    poses = demonstration.poses
    figure, axes = _figure(situation, poses)
    colour = OUTCOME_COLOURS.get(demonstration.outcome, _PATH_COLOUR)
    # a dot per step so the steps can be counted along straight stretches
    axes.plot(poses[:, 0], poses[:, 1], color=_PATH_COLOUR, lw=1.3, marker="o", ms=2.2, zorder=3)
    axes.add_collection(
        LineCollection(list(_heading_ticks(poses)), colors=_PATH_COLOUR, linewidths=0.9, zorder=3)
    )
    _draw_ball_track(axes, situation, demonstration.balls)
    _robot(axes, *_xyh(poses[0]), _PATH_COLOUR, filled=False)
    _robot(axes, *_xyh(poses[-1]), colour, filled=True)
    axes.annotate("start", poses[0, :2], xytext=(6, 8), textcoords="offset points", fontsize=8, zorder=7)
    _legend(axes, True, situation)
    axes.set_title(title or default_title(demonstration), fontsize=10, color=colour)
    return _save(figure, path)


def render_situation(situation: Situation, path: str | Path, *, title: str | None = None) -> Path:
    """Draw a situation's start (robot pose, ball, obstacles) as a PNG and return the path written."""
    poses = np.array([[situation.robot.x, situation.robot.y, situation.robot.heading]], dtype=np.float64)
    figure, axes = _figure(situation, poses)
    _robot(axes, situation.robot.x, situation.robot.y, situation.robot.heading, _PATH_COLOUR, filled=False)
    _legend(axes, False, situation)
    axes.set_title(title or f"{situation.name} · {situation.skill} · start", fontsize=10)
    return _save(figure, path)


def animate_demonstration(
    demonstration: Demonstration,
    path: str | Path,
    *,
    title: str | None = None,
    fps: int = 10,
    max_frames: int = 150,
) -> Path:
    """Animate a demonstration step by step as a GIF and return the path written.

    The scene is drawn once with matplotlib; each frame paints the trail, the robot and the step's
    command onto a copy of it with Pillow (milliseconds per frame instead of a redraw). Long
    episodes are shown every k-th step so the GIF has at most ``max_frames`` frames, and the last
    state is held for a second.
    """
    from PIL import Image, ImageDraw, ImageFont

    situation = demonstration.situation
    poses = demonstration.poses
    figure, axes = _figure(situation, poses, width=5.5)
    _legend(axes, True, situation)
    final_colour = OUTCOME_COLOURS.get(demonstration.outcome, _PATH_COLOUR)
    axes.set_title(title or default_title(demonstration), fontsize=9, color=final_colour)
    figure.set_dpi(80)
    figure.tight_layout()
    figure.canvas.draw()
    background = Image.fromarray(np.asarray(figure.canvas.buffer_rgba())).convert("RGB")
    height = background.height
    # data (mm) -> pixels; matplotlib's origin is bottom-left, Pillow's top-left
    pixels = axes.transData.transform(poses[:, :2])
    pixels[:, 1] = height - pixels[:, 1]
    balls = demonstration.balls
    ball_pixels = None
    if balls is not None:
        ball_pixels = axes.transData.transform(balls)
        ball_pixels[:, 1] = height - ball_pixels[:, 1]
    scale = float(
        axes.transData.transform((ROBOT_RADIUS_MM, 0.0))[0] - axes.transData.transform((0.0, 0.0))[0]
    )
    _pyplot().close(figure)
    font = ImageFont.load_default(size=13)
    stride = max(1, math.ceil(len(poses) / max_frames))
    indices = [*range(0, len(poses), stride)]
    if indices[-1] != len(poses) - 1:
        indices.append(len(poses) - 1)
    frames = []
    for index in indices:
        image = background.copy()
        draw = ImageDraw.Draw(image)
        trail = [tuple(p) for p in pixels[: index + 1].tolist()]
        if len(trail) > 1:
            draw.line(trail, fill=_PATH_COLOUR, width=2)
        last = index == len(poses) - 1
        colour = final_colour if last else _PATH_COLOUR
        if ball_pixels is not None:
            ball_trail = [tuple(p) for p in ball_pixels[: index + 1].tolist()]
            if len(ball_trail) > 1:
                draw.line(ball_trail, fill=BALL_TRACK_COLOUR, width=2)
            bx, by = ball_pixels[index]
            radius = max(2.0, scale / 3.0)
            draw.ellipse((bx - radius, by - radius, bx + radius, by + radius), fill=BALL_TRACK_COLOUR)
        x, y = pixels[index]
        draw.ellipse((x - scale, y - scale, x + scale, y + scale), fill=colour, outline="black")
        angle = math.radians(poses[index, 2])
        draw.line(
            (x, y, x + 1.6 * scale * math.cos(angle), y - 1.6 * scale * math.sin(angle)),
            fill="black",
            width=3,
        )
        if index < demonstration.steps:
            status = f"step {index}/{demonstration.steps}: {demonstration.commands[index].label}"
        else:
            status = f"{demonstration.outcome} after {demonstration.steps} steps"
        draw.text((8, height - 20), status, fill=colour, font=font)
        frames.append(image)
    frames += [frames[-1]] * fps  # hold the end for a second
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    frames[0].save(path, save_all=True, append_images=frames[1:], duration=round(1000 / fps), loop=0)
    return path


def _save(figure: Any, path: str | Path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    try:
        figure.tight_layout()
        figure.savefig(path)
    finally:
        _pyplot().close(figure)
    return path
