"""The paper's world as a registered :class:`~ebn_core.worlds.registry.World` (``world:=paper``).

Its situation sets are the protocol's four experiments (:mod:`ebn_core.worlds.scenarios`), its
episodes the 2D field (:class:`ebn_core.worlds.field.Field`), its teacher the scripted one
(:mod:`ebn_core.worlds.teacher`), its episode runner :func:`ebn_core.worlds.episode.run_episode`.
"""

from __future__ import annotations

from collections.abc import Mapping
from types import MappingProxyType
from typing import Any, Final

from ebn_core.worlds.demonstration import AVOID_OBSTACLE, BOTH, GO_TO_BALL, Demonstration, Situation
from ebn_core.worlds.protocol import EXP3_OBSTACLE_COUNTS, WALK_STEP_MM
from ebn_core.worlds.registry import SCRIPTED, TEST, TRAIN, Perceived, SituationSet, World, WorldEpisode
from ebn_core.worlds.scenarios import DEFAULT_COUNTS
from ebn_core.worlds.teacher import TEACHER_KINDS

PAPER: Final = "paper"
# the paper's world publishes no points of its own; one empty mapping shared by every step
_NO_EXTRA: Final[Mapping[str, tuple[tuple[float, float], str]]] = MappingProxyType({})


class PaperWorld(World):
    """The paper's 2D field, its four experiments and its scripted teacher."""

    name = PAPER
    description = "the paper's 2D world (PROTOCOL.md)"
    moves_by_twist = True
    walk_step_mm = WALK_STEP_MM
    teacher_kinds = TEACHER_KINDS
    situation_sets = (
        SituationSet(
            "exp1",
            "go to ball: success vs demonstrations (figure 2, table 1)",
            GO_TO_BALL,
            training_count=DEFAULT_COUNTS[("exp1", TRAIN)],
        ),
        SituationSet(
            "exp2",
            "avoid obstacle: success vs demonstrations (figure 3)",
            AVOID_OBSTACLE,
            training_count=DEFAULT_COUNTS[("exp2", TRAIN)],
        ),
        SituationSet(
            "exp3",
            "both goals among 6/8/10 obstacles (table 2)",
            BOTH,
            learns_from=("exp1", "exp2"),
            obstacle_counts=tuple(EXP3_OBSTACLE_COUNTS),
        ),
        SituationSet(
            "exp4",
            "go to ball with noisy percepts (figure 4)",
            GO_TO_BALL,
            splits=(TEST,),
            learns_from=("exp1",),
            noisy=True,
        ),
    )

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
        """The protocol's sets (:func:`ebn_core.worlds.scenarios.situations`; ScenarioError)."""
        from ebn_core.worlds.scenarios import situations

        noisy = self.situation_set(name).noisy
        return situations(
            name,
            split,
            count=count,
            seed=seed,
            obstacles=obstacles,
            noise_ratio=noise_ratio if noisy else 0.0,
            start=start,
        )

    def start(
        self,
        situation: Situation,
        *,
        noise_ratio: float | None = None,
        noise_seed: int = 0,
        resources: int = 1,
    ) -> WorldEpisode:
        """The 2D field from ``situation`` (WorldError if refused)."""
        from ebn_core.worlds.field import Field

        return Field(situation, noise_ratio=noise_ratio, noise_seed=noise_seed, resources=resources)

    def perceive(self, episode: WorldEpisode) -> Perceived:
        """The perceived ball and obstacles in base_link (noisy in experiment 4)."""
        ball, obstacles = episode.observe()  # type: ignore[attr-defined]
        return Perceived(ball, tuple(obstacles), _NO_EXTRA)

    def perceive_exact(self, episode: WorldEpisode) -> Perceived:
        """The exact ball and obstacles in base_link: what the scripted teacher decides on
        (PROTOCOL.md: it sees the true state; the robot's :meth:`perceive` is noisy in experiment 4)."""
        ball, obstacles = episode.exact_state()  # type: ignore[attr-defined]
        return Perceived(ball, tuple(obstacles), _NO_EXTRA)

    def teacher(self, situation: Situation, *, seed: int, resources: int = 1, kind: str = SCRIPTED) -> Any:
        """PROTOCOL.md's scripted teacher, or its person teacher (answering d steps late)."""
        from ebn_core.worlds.teacher import make_teacher

        return make_teacher(kind, seed=seed, skill=situation.skill, resources=resources)

    def run_episode(
        self,
        situation: Situation,
        policy: Any,
        *,
        seed: int = 0,
        noise_ratio: float | None = None,
        resources: int = 1,
    ) -> Demonstration:
        """:func:`ebn_core.worlds.episode.run_episode`."""
        from ebn_core.worlds.episode import run_episode

        return run_episode(situation, policy, seed=seed, noise_ratio=noise_ratio, resources=resources)


PAPER_WORLD: Final = PaperWorld()
