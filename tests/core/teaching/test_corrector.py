"""The scripted corrector takes over by its stated rule and hands back when the trouble is over."""

from __future__ import annotations

import numpy as np

from ebn_core.teaching.corrector import DANGER, STALL, CorrectionRule, ScriptedCorrector
from ebn_core.worlds.actions import Command
from ebn_core.worlds.teacher import Teacher

WALK = Command(walk=True)
LEFT = Command(turn=1)


def percepts(ball: float, bearing: float, gap: float = 5000.0, obstacle_bearing: float = 0.0) -> np.ndarray:
    return np.array([ball, bearing, gap, obstacle_bearing])


def corrector(**rule: float) -> ScriptedCorrector:
    made = ScriptedCorrector(Teacher(seed=4, skill="both"), CorrectionRule(**rule))  # type: ignore[arg-type]
    made.reset()
    return made


def test_walking_into_a_close_obstacle_makes_it_take_over_with_an_avoiding_turn() -> None:
    watcher = corrector(hold_steps=3)
    assert watcher.step(percepts(2000, 0, gap=800), WALK) is None  # far away: the network drives
    assert watcher.step(percepts(2000, 0, gap=200, obstacle_bearing=20), LEFT) is None  # turning away
    command = watcher.step(percepts(2000, 0, gap=200, obstacle_bearing=20), WALK)
    assert watcher.holding and watcher.reason == DANGER and command is not None


def test_it_holds_at_least_hold_steps_then_hands_back_once_settled() -> None:
    watcher = corrector(hold_steps=3)
    watcher.step(percepts(2000, 0, gap=200, obstacle_bearing=20), WALK)
    calm = percepts(2000, 0.0)
    assert watcher.step(calm, WALK) is not None
    assert watcher.step(calm, WALK) is not None
    assert watcher.step(calm, WALK) is None and not watcher.holding


def test_no_progress_toward_the_ball_makes_it_take_over() -> None:
    watcher = corrector(stall_steps=5, stall_progress_mm=200.0)
    for _ in range(5):
        assert watcher.step(percepts(2000, 90.0), LEFT) is None
    assert watcher.step(percepts(1990, 90.0), LEFT) is not None
    assert watcher.reason == STALL


def test_steady_progress_never_triggers_it() -> None:
    watcher = corrector(stall_steps=5)
    assert all(watcher.step(percepts(3000 - 100 * k, 0.0), WALK) is None for k in range(25))


def test_it_hands_back_after_max_hold_steps_even_if_the_trouble_lasts() -> None:
    watcher = corrector(hold_steps=2, max_hold_steps=4)
    trapped = percepts(2000, 120.0, gap=200, obstacle_bearing=10)  # never settles
    held = [watcher.step(trapped, WALK) is not None for _ in range(6)]
    assert held[:4] == [True] * 4 and held[4] is False
