"""The striker world as a registered :class:`~ebn_core.worlds.registry.World` (``world:=striker``).

Its situation sets: experiments 5-7 (``exp5`` without obstacles, ``exp6`` among 3 or 5 standing
robots, ``exp7`` exp5's with noisy percepts) and the avoidance skill's own set ``striker_avoid``
(experiment 6's second skill; a set, not an experiment). Episodes are :class:`StrikerWorld`, the
teacher :class:`StrikerTeacher`, the runner :func:`run_striker_episode`; the sim node adds
``/goal`` (the perceived goal centre, base_link) and ``/sim/ball_truth`` (the rolling ball's
ground truth, odom) to the paper's topics.
"""

from __future__ import annotations

from dataclasses import replace
from types import ModuleType
from typing import Any, Final

from ebn_core.worlds.demonstration import INVALID, OUT, OWN_GOAL, Demonstration, Situation
from ebn_core.worlds.registry import SCRIPTED, TEST, TRAIN, Perceived, SituationSet, World, WorldEpisode
from ebn_core.worlds.striker.protocol import (
    AVOID_TRAIN_DEMONSTRATIONS,
    CONTROL_PERIOD_S,
    OBSTACLE_COUNTS,
    STRIKER,
    STRIKER_AVOID,
    STRIKER_BOTH,
    TEST_SITUATIONS,
    TRAIN_SITUATIONS,
    WALK_SPEED_M_S,
)
from ebn_core.worlds.teacher import TEACHER_KINDS

# The world's own topics (the same names as ebn_core.io.wire's GOAL_TOPIC and BALL_TRUTH_TOPIC,
# which the bag reader uses; tests/core/worlds checks that they agree) and their frames.
GOAL_TOPIC: Final = "/goal"
BALL_TRUTH_TOPIC: Final = "/sim/ball_truth"
BASE_FRAME: Final = "base_link"
ODOM_FRAME: Final = "odom"


class StrikerWorldAdapter(World):
    """The MuJoCo striker field of PROTOCOL_STRIKER.md behind the one world interface."""

    name = "striker"
    description = "the striker's MuJoCo field (PROTOCOL_STRIKER.md)"
    extra_topics = (BALL_TRUTH_TOPIC, GOAL_TOPIC)
    teacher_kinds = TEACHER_KINDS
    outcomes = (OUT, OWN_GOAL, INVALID)
    ball_rolls = True
    walk_step_mm = WALK_SPEED_M_S * CONTROL_PERIOD_S * 1000.0  # 30 mm in a control period
    marker_style = "striker_field"
    situation_sets = (
        SituationSet(
            "exp5",
            "striker (MuJoCo): success vs demonstrations, 30-480 (PROTOCOL_STRIKER.md)",
            STRIKER,
            training_count=TRAIN_SITUATIONS,
        ),
        SituationSet(
            "exp6",
            "striker among 3 / 5 standing robots: alone vs combined with avoidance",
            STRIKER_BOTH,
            learns_from=("exp5", STRIKER_AVOID),
            obstacle_counts=tuple(OBSTACLE_COUNTS),
        ),
        SituationSet(
            "exp7",
            "striker at 240 demonstrations with noisy percepts, r = 0-0.20",
            STRIKER,
            learns_from=("exp5",),
            noisy=True,
        ),
        SituationSet(
            STRIKER_AVOID,
            "the striker's avoidance skill: one obstacle ahead (experiment 6's second skill)",
            STRIKER_AVOID,
            training_count=AVOID_TRAIN_DEMONSTRATIONS,
            experiment=False,
        ),
    )

    @property
    def drawing(self) -> ModuleType:
        """:mod:`ebn_core.worlds.striker.drawing`: the whole field, both goals, the ball's track."""
        from ebn_core.worlds.striker import drawing

        return drawing

    def situations(
        self,
        name: str,
        split: str,
        *,
        count: int | None = None,
        start: int = 0,
        seed: int | None = None,
        obstacles: int | None = None,
        noise_ratio: float = 0.0,
    ) -> list[Situation]:
        """exp5 (no obstacles), exp6 (3 or 5, default 5), exp7 (exp5's, with the noise ratio), and
        the avoidance skill's (one obstacle ahead). StrikerScenarioError (a ValueError) if refused."""
        from ebn_core.worlds.striker.scenarios import (
            StrikerScenarioError,
            avoid_situation,
            striker_situations,
        )

        chosen = self.situation_set(name)
        if split not in (TRAIN, TEST):
            raise StrikerScenarioError(f"unknown split {split!r}; expected {TRAIN} or {TEST}")
        if obstacles and not chosen.obstacle_counts:
            which = "one obstacle per situation" if name == STRIKER_AVOID else "none (exp6 has 3 or 5)"
            raise StrikerScenarioError(f"no obstacle count for {name}: {name} has {which}")
        if name == STRIKER_AVOID:
            last = (TRAIN_SITUATIONS if split == TRAIN else TEST_SITUATIONS) if count is None else count
            return [avoid_situation(split, k, seed=seed) for k in range(start, last)]
        placed = (obstacles or chosen.obstacle_counts[-1]) if chosen.obstacle_counts else 0
        found = striker_situations(
            split, count=count, obstacles=placed, seed=seed, start=start, experiment=name
        )
        if chosen.noisy and noise_ratio:
            found = [replace(situation, noise_ratio=noise_ratio) for situation in found]
        return found

    def start(
        self,
        situation: Situation,
        *,
        noise_ratio: float | None = None,
        noise_seed: int = 0,
        resources: int = 1,
    ) -> WorldEpisode:
        """A :class:`StrikerWorld` episode (StrikerWorldError if refused)."""
        from ebn_core.worlds.striker.world import StrikerWorld

        return StrikerWorld(situation, noise_ratio=noise_ratio, noise_seed=noise_seed, resources=resources)

    def perceive(self, episode: WorldEpisode) -> Perceived:
        """Ball and obstacles as perceived; the goal centre (base_link) and the ball's truth (odom)."""
        ball, goal, obstacles = episode.perceived_points()  # type: ignore[attr-defined]
        world_ball, _ = episode.world_positions()
        return Perceived(
            ball, obstacles, {BALL_TRUTH_TOPIC: (world_ball, ODOM_FRAME), GOAL_TOPIC: (goal, BASE_FRAME)}
        )

    def teacher(self, situation: Situation, *, seed: int, resources: int = 1, kind: str = SCRIPTED) -> Any:
        """The scripted human-like striker (with its avoidance rule), or that teacher answering d
        steps late (the person teacher)."""
        from ebn_core.worlds.striker.teacher import make_striker_teacher

        return make_striker_teacher(kind, seed=seed, skill=situation.skill, resources=resources)

    def run_episode(
        self,
        situation: Situation,
        policy: Any,
        *,
        seed: int = 0,
        noise_ratio: float | None = None,
        resources: int = 1,
    ) -> Demonstration:
        """:func:`ebn_core.worlds.striker.episode.run_striker_episode`; every policy (the teacher too)
        sees the perceived percepts, as over ROS, where the teacher reads the published ones."""
        from ebn_core.worlds.striker.episode import run_striker_episode

        return run_striker_episode(
            situation,
            policy,
            seed=seed,
            noise_ratio=noise_ratio,
            resources=resources,
            teacher_sees_noise=True,
        )


STRIKER_WORLD: Final = StrikerWorldAdapter()
