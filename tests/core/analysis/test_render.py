"""Pictures of situations and demonstrations: files are written and show what happened."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from ebn_core.analysis.render import (
    OUTCOME_COLOURS,
    animate_demonstration,
    render_demonstration,
    render_situation,
)
from ebn_core.cli import main
from ebn_core.learning.baselines import BallChaser
from ebn_core.worlds.demonstration import Demonstration
from ebn_core.worlds.episode import record_demonstrations, run_episode
from ebn_core.worlds.scenarios import situation
from ebn_testing import REPO


def colour_pixels(path: Path, hex_colour: str, tolerance: int = 40) -> int:
    """How many pixels of the image are close to the colour."""
    rgb = np.asarray(Image.open(path).convert("RGB")).astype(int)
    target = np.array([int(hex_colour[i : i + 2], 16) for i in (1, 3, 5)])
    return int((np.abs(rgb - target).sum(axis=2) < tolerance).sum())


@pytest.fixture(scope="module")
def go_to_ball() -> Demonstration:
    return record_demonstrations("exp1", 1, seed=1)[0]


def test_demonstration_png_shows_ball_path_and_outcome(tmp_path: Path, go_to_ball: Demonstration) -> None:
    path = render_demonstration(go_to_ball, tmp_path / "pictures" / "demo.png")
    assert path.exists()
    image = Image.open(path)
    assert image.format == "PNG" and image.width >= 500
    assert colour_pixels(path, "#ff9800") > 20  # the ball
    assert colour_pixels(path, OUTCOME_COLOURS["success"]) > 200  # the robot at its goal
    assert colour_pixels(path, "#1565c0") > 100  # the path


def test_collision_is_drawn_in_its_colour(tmp_path: Path) -> None:
    crash = None
    for index in range(40):  # the straight walker runs into an obstacle in most of these
        episode = run_episode(situation("exp3", "test", index, obstacles=10), BallChaser())
        if episode.outcome == "collision":
            crash = episode
            break
    assert crash is not None
    path = render_demonstration(crash, tmp_path / "crash.png", title="a crash")
    assert colour_pixels(path, OUTCOME_COLOURS["collision"]) > 200
    assert colour_pixels(path, "#616161") > 500  # the obstacles


def test_situation_png(tmp_path: Path) -> None:
    path = render_situation(situation("exp2", "test", 0), tmp_path / "start.png")
    assert colour_pixels(path, "#616161") > 50 and colour_pixels(path, "#ff9800") > 20


def _frames(path: Path) -> int:
    """How many frames the image holds (PIL gives ``n_frames`` to the formats that have frames)."""
    with Image.open(path) as image:
        return int(getattr(image, "n_frames", 1))


def test_gif_animates_every_step(tmp_path: Path, go_to_ball: Demonstration) -> None:
    path = animate_demonstration(go_to_ball, tmp_path / "demo.gif")
    image = Image.open(path)
    assert (
        image.format == "GIF" and getattr(image, "n_frames", 1) > 10
    )  # PIL: n_frames on formats with frames


def test_render_command_draws_a_bag_and_a_situation(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bag = sorted((REPO / "bags" / "sample").iterdir())[0]
    assert main(["render", str(bag), "-o", str(tmp_path / "bag.png"), "--gif"]) == 0
    assert (tmp_path / "bag.png").exists() and (tmp_path / "bag.gif").exists()
    out = tmp_path / "exp3.png"
    code = main(["render", "--experiment", "exp3", "--index", "4", "--obstacles", "10", "-o", str(out)])
    assert code == 0 and out.exists()
    assert main(["render", "--experiment", "exp1", "--start-only", "-o", str(tmp_path / "s.png")]) == 0
    capsys.readouterr()
    assert main(["render", str(tmp_path / "missing")]) == 1
    assert "no such file" in capsys.readouterr().err
    assert main(["render", "--experiment", "exp3", "--obstacles", "7", "-o", str(out)]) == 1
    assert main(["render"]) == 1


def test_render_takes_gif_before_or_after_the_bag(tmp_path: Path) -> None:
    bag = sorted((REPO / "bags" / "sample").iterdir())[0]
    assert main(["render", "--gif", str(bag), "-o", str(tmp_path / "first.png")]) == 0
    assert _frames(tmp_path / "first.gif") > 10
    gif_out = ["--gif-out", str(tmp_path / "elsewhere.gif")]
    assert main(["render", str(bag), *gif_out, "-o", str(tmp_path / "b.png")]) == 0
    assert (
        getattr(Image.open(tmp_path / "elsewhere.gif"), "n_frames", 1) > 10
        and not (tmp_path / "b.gif").exists()
    )
