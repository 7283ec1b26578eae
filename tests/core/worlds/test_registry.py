"""The registry of worlds: one list of experiments per world, unique set names, clear errors."""

from __future__ import annotations

import pytest

from ebn_core.experiments.plan import Settings, experiment_names, jobs
from ebn_core.worlds import registry
from ebn_core.worlds.registry import SituationSet, WorldRegistryError


def test_the_core_registers_the_paper_and_the_striker_with_their_experiments_once() -> None:
    names = [world.name for world in registry.registered()]
    assert names[:2] == ["paper", "striker"]
    assert registry.world("paper").experiments == ("exp1", "exp2", "exp3", "exp4")
    assert registry.world("striker").experiments == ("exp5", "exp6", "exp7")
    # striker_avoid is a situation set (the sim node, ebn record, ebn render), not an experiment
    assert "striker_avoid" in registry.world("striker").set_names
    assert "striker_avoid" not in experiment_names()
    assert experiment_names()[:7] == ("exp1", "exp2", "exp3", "exp4", "exp5", "exp6", "exp7")
    assert registry.world_of("striker_avoid").name == "striker"
    assert registry.world_of("exp3").name == "paper"


def test_the_striker_worlds_topics_are_the_wire_formats() -> None:
    from ebn_core.io.wire import BALL_TRUTH_TOPIC, GOAL_TOPIC
    from ebn_core.worlds.striker import adapter

    assert (adapter.GOAL_TOPIC, adapter.BALL_TRUTH_TOPIC) == (GOAL_TOPIC, BALL_TRUTH_TOPIC)


def test_recording_a_set_is_the_teacher_on_its_training_situations() -> None:
    from ebn_core.worlds.episode import record_demonstrations

    by_world = registry.world("paper").record("exp2", 3, seed=7)
    direct = record_demonstrations("exp2", 3, 7)
    assert all(a.same_as(b) for a, b in zip(by_world, direct, strict=True))
    # the teacher is an argument: any (situation, seed, resources) -> policy
    seeds: list[int] = []

    def teacher(situation, seed, resources):  # type: ignore[no-untyped-def]
        seeds.append(seed)
        return registry.world("paper").teacher(situation, seed=seed, resources=resources)

    again = registry.world("paper").record("exp2", 3, seed=7, teacher=teacher)
    assert len(seeds) == 3 and all(a.same_as(b) for a, b in zip(again, direct, strict=True))


def test_a_clashing_or_unloadable_world_is_one_clear_error() -> None:
    paper = registry.world("paper")

    class Copy(type(paper)):  # type: ignore[misc]
        name = "copy"
        situation_sets = (SituationSet("exp1", "again", "go_to_ball", training_count=1),)

    with pytest.raises(WorldRegistryError, match="situation set 'exp1' is world paper's already"):
        registry.register(Copy())
    with pytest.raises(WorldRegistryError, match="a world named 'paper' is registered already"):
        registry.register(type(paper)())
    with pytest.raises(WorldRegistryError, match="expected module:attribute"):
        registry.load("no_colon")
    with pytest.raises(WorldRegistryError, match="cannot import"):
        registry.load("no_such_module_here:WORLD")
    with pytest.raises(WorldRegistryError, match="has no attribute"):
        registry.load("ebn_core.worlds.paper:NOTHING")
    with pytest.raises(WorldRegistryError, match=r"is not an ebn_core\.worlds\.registry\.World"):
        registry.load("ebn_core.worlds.paper:PAPER")
    with pytest.raises(WorldRegistryError, match="no world 'mars'"):
        registry.world("mars")
    assert jobs("exp1", Settings(seeds=1, quick=True))  # nothing half-registered broke the plan


def test_the_failure_classes_take_each_worlds_walk_step_and_outcomes() -> None:
    import numpy as np

    from ebn_core.experiments.failures import FAILURE_OTHER, FAILURE_STUCK, classify_failure, failure_classes
    from ebn_core.worlds.actions import Command
    from ebn_core.worlds.demonstration import GO_TO_BALL, OUT, TIMEOUT, Demonstration, Pose, Situation
    from ebn_core.worlds.striker.protocol import STRIKER

    # 60 steps that move 15 mm each: stuck for the paper's 100 mm walk step, not for the striker's 30
    poses = np.array([[15.0 * k, 0.0, 0.0] for k in range(61)])
    percepts = np.zeros((61, 4))
    for experiment, skill, expected in (
        ("exp1", GO_TO_BALL, FAILURE_STUCK),
        ("exp5", STRIKER, FAILURE_OTHER),
    ):
        situation = Situation(experiment, "test", 0, 1, Pose(0.0, 0.0, 0.0), (3000.0, 0.0), (), skill, 60)
        walks = tuple(Command(walk=True) for _ in range(60))
        record = Demonstration(situation, skill, 1, percepts, walks, poses, TIMEOUT)
        assert classify_failure(record) == expected, experiment
    assert failure_classes(registry.world("striker").outcomes)[:3] == (
        "ball out",
        "own goal",
        "invalid physics",
    )
    assert failure_classes(registry.world("paper").outcomes) == failure_classes()
    assert OUT in registry.world("striker").outcomes
