"""Pictures of the striker world: its field, goals and the ball's track; the animation."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from ebn_core.analysis.render import animate_demonstration, render_demonstration
from ebn_core.cli import main
from ebn_core.worlds.striker.episode import run_striker_episode
from ebn_core.worlds.striker.scenarios import striker_situation
from ebn_core.worlds.striker.teacher import StrikerTeacher


def _orange_pixels(path: Path) -> int:
    pixels = np.asarray(Image.open(path).convert("RGB")).reshape(-1, 3).astype(int)
    r, g, b = pixels[:, 0], pixels[:, 1], pixels[:, 2]
    return int(((r > 220) & (g > 90) & (g < 130) & (b < 40)).sum())


def test_a_striker_episode_is_drawn_on_its_field_with_the_ball_track(tmp_path: Path) -> None:
    situation = striker_situation("test", 1)
    episode = run_striker_episode(situation, StrikerTeacher(seed=1), seed=0)
    png = render_demonstration(episode, tmp_path / "e.png")
    assert _orange_pixels(png) > 100  # the ball's track (#ef6c00) is there
    without = run_striker_episode(situation, StrikerTeacher(seed=1))
    object.__setattr__(without, "balls", None)
    assert _orange_pixels(render_demonstration(without, tmp_path / "n.png")) < _orange_pixels(png)


def test_a_striker_episode_animates_with_the_ball(tmp_path: Path) -> None:
    episode = run_striker_episode(
        striker_situation("test", 2, obstacles=3), StrikerTeacher(seed=2, skill="striker_both")
    )
    gif = animate_demonstration(episode, tmp_path / "e.gif", max_frames=20)
    with Image.open(gif) as image:
        assert getattr(image, "n_frames", 1) >= 20  # PIL: n_frames on formats with frames


def test_ebn_render_draws_a_striker_situation_and_refuses_a_bad_count(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "s.png"
    assert (
        main(["render", "--experiment", "exp6", "--index", "0", "--obstacles", "3", "-o", str(out), "--gif"])
        == 0
    )
    assert out.is_file() and out.with_suffix(".gif").is_file()
    assert main(["render", "--experiment", "exp6", "--obstacles", "4", "-o", str(out)]) == 1
    assert "obstacle count 4" in capsys.readouterr().err
