"""Why an episode failed: a taxonomy computed from the episode record alone.

Every failed episode gets exactly one class, tested in this order:

- ``collision``: the episode ended with the robot touching an obstacle (gap <= 0).
- ``timeout stuck``: it ran out of steps and, over its last :data:`WINDOW_STEPS` steps, its centre
  moved less than :data:`STUCK_TRAVEL_FRACTION` of the distance that walking every step would
  cover: it turned on the spot or oscillated between turns (and, among obstacles, between turning
  away and turning back).
- ``timeout circling``: it ran out of steps while walking, and over the same window its heading
  turned by at least :data:`CIRCLING_TURN_DEG` in one direction: it orbits without closing in.
- ``lost the ball behind``: it ran out of steps with the ball behind it (|ball.bearing| > 90 in the
  last percepts): it walked past or away from the ball and did not turn back.
- ``timeout other``: any other timeout (e.g. still approaching when the step limit came).

A world whose episodes end in more outcomes (:attr:`ebn_core.worlds.registry.World.outcomes`; the
striker's, experiments 5-7) adds their classes first: ``ball out`` (the ball left the field beside
the goal or over a side line), ``own goal``, ``invalid physics`` (the simulation diverged); its
timeouts are classed as above, with its own walk step (``walk_step_mm``: the striker's 30 mm).
"""

from __future__ import annotations

from typing import Final

import numpy as np

from ebn_core.worlds.demonstration import COLLISION, INVALID, OUT, OWN_GOAL, SUCCESS, Demonstration
from ebn_core.worlds.protocol import WALK_STEP_MM

WINDOW_STEPS: Final = 60
STUCK_TRAVEL_FRACTION: Final = 0.25
CIRCLING_TURN_DEG: Final = 360.0
BEHIND_BEARING_DEG: Final = 90.0

NONE: Final = ""
FAILURE_COLLISION: Final = "collision"
FAILURE_STUCK: Final = "timeout stuck"
FAILURE_CIRCLING: Final = "timeout circling"
FAILURE_BEHIND: Final = "lost the ball behind"
FAILURE_OTHER: Final = "timeout other"
FAILURE_CLASSES: Final = (FAILURE_COLLISION, FAILURE_STUCK, FAILURE_CIRCLING, FAILURE_BEHIND, FAILURE_OTHER)
FAILURE_OUT: Final = "ball out"
FAILURE_OWN_GOAL: Final = "own goal"
FAILURE_INVALID: Final = "invalid physics"
# the classes of the outcomes beyond success, collision and timeout (a world's ``outcomes``)
OUTCOME_CLASSES: Final = {OUT: FAILURE_OUT, OWN_GOAL: FAILURE_OWN_GOAL, INVALID: FAILURE_INVALID}
EVERY_FAILURE_CLASS: Final = (*OUTCOME_CLASSES.values(), *FAILURE_CLASSES)


def failure_classes(outcomes: tuple[str, ...] = ()) -> tuple[str, ...]:
    """The classes of a world whose episodes also end in ``outcomes`` (theirs first)."""
    return (
        *(OUTCOME_CLASSES[outcome] for outcome in outcomes if outcome in OUTCOME_CLASSES),
        *FAILURE_CLASSES,
    )


def _walk_step_mm(demonstration: Demonstration) -> float:
    """The walk step of the episode's world (the paper's 100 mm for a set no world names)."""
    from ebn_core.worlds.registry import WorldRegistryError, world_of

    try:
        return world_of(demonstration.situation.experiment).walk_step_mm
    except WorldRegistryError:
        return WALK_STEP_MM


def _wrap_degrees(values: np.ndarray) -> np.ndarray:
    """Angles wrapped to (-180, 180]."""
    wrapped = np.mod(values + 180.0, 360.0) - 180.0
    return np.where(wrapped == -180.0, 180.0, wrapped)


def classify_failure(demonstration: Demonstration) -> str:
    """The failure class of an episode (``""`` when it succeeded); see the module docstring."""
    if demonstration.outcome == SUCCESS:
        return NONE
    if demonstration.outcome == COLLISION:
        return FAILURE_COLLISION
    if demonstration.outcome in OUTCOME_CLASSES:
        return OUTCOME_CLASSES[demonstration.outcome]
    walk_step = _walk_step_mm(demonstration)
    poses = np.asarray(demonstration.poses, dtype=np.float64)
    window = poses[-(min(WINDOW_STEPS, demonstration.steps) + 1) :]
    steps = len(window) - 1
    if steps <= 0:
        return FAILURE_OTHER
    travel = float(np.hypot(np.diff(window[:, 0]), np.diff(window[:, 1])).sum())
    if travel < STUCK_TRAVEL_FRACTION * steps * walk_step:
        return FAILURE_STUCK
    turned = float(_wrap_degrees(np.diff(window[:, 2])).sum())
    if abs(turned) >= CIRCLING_TURN_DEG:
        return FAILURE_CIRCLING
    if abs(float(demonstration.percepts[-1, 1])) > BEHIND_BEARING_DEG:
        return FAILURE_BEHIND
    return FAILURE_OTHER
