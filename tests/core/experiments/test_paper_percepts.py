"""The paper's experiments read each step's percepts through the paper's shipped skill files.

Their episodes (experiments.paper.run_episode, record_demonstrations) read what the world perceives
(PaperWorld.perceive: /ball and /obstacles in base_link, as the sim node publishes them) with the
skill's PerceptReader; the records must be the world's own (worlds.episode) bit for bit, with
noise (experiment 4), obstacles (experiment 3) and both teachers.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from ebn_core.experiments import paper
from ebn_core.experiments.behaviours import Behaviour
from ebn_core.experiments.plan import Job
from ebn_core.experiments.trials import TestSet, evaluate
from ebn_core.learning.baselines import BallChaser
from ebn_core.skills.paper import paper_skill
from ebn_core.worlds import episode as world_episode
from ebn_core.worlds.demonstration import Demonstration
from ebn_core.worlds.registry import Perceived
from ebn_core.worlds.scenarios import situations
from ebn_core.worlds.teacher import make_teacher


def _same(a: Demonstration, b: Demonstration) -> None:
    assert a.situation == b.situation and a.seed == b.seed and a.outcome == b.outcome
    assert a.commands == b.commands and a.metadata == b.metadata and a.skill == b.skill
    assert a.percepts.tobytes() == b.percepts.tobytes()
    assert a.poses.tobytes() == b.poses.tobytes()


@pytest.mark.parametrize(
    ("experiment", "teacher", "resources"), [("exp1", "scripted", 1), ("exp2", "person", 2)]
)
def test_training_sets_are_the_worlds_bit_for_bit(experiment: str, teacher: str, resources: int) -> None:
    ours = paper.record_demonstrations(experiment, 4, 7, resources, teacher=teacher)
    theirs = world_episode.record_demonstrations(experiment, 4, 7, resources, teacher=teacher)
    assert len(ours) == 4
    for a, b in zip(ours, theirs, strict=True):
        _same(a, b)


def test_noisy_crowded_test_episodes_are_the_worlds_bit_for_bit() -> None:
    # experiment 3's ten obstacles, experiment 4's noise on top; the chaser sees the noisy
    # percepts, the scripted teacher the exact ones (read apart only under noise)
    for situation in situations("exp3", "test", count=3, obstacles=10):
        for make in (lambda s: BallChaser(), lambda s: make_teacher("scripted", seed=3, skill=s.skill)):
            ours = paper.run_episode(situation, make(situation), seed=11, noise_ratio=0.15)
            theirs = world_episode.run_episode(situation, make(situation), seed=11, noise_ratio=0.15)
            _same(ours, theirs)
            assert np.isfinite(ours.percepts).all()


def test_the_episode_reads_the_skill_file_not_the_worlds_function() -> None:
    # the same skill with ball.distance in metres and ball.bearing in radians: the row follows it
    skill = paper_skill()
    metres = replace(skill.percepts[0], units="m", low=-1000.0, high=1000.0)
    radians = replace(skill.percepts[1], units="rad", low=-7.0, high=7.0)
    reader = paper.PerceivedPercepts(replace(skill, percepts=(metres, radians, *skill.percepts[2:])))
    row = reader.values(Perceived((3.0, 4.0), ((1.0, 0.0), (0.0, 2.0))))
    assert row == [5.0, math.atan2(4.0, 3.0), 700.0, 0.0]
    assert paper.PerceivedPercepts(skill).values(Perceived((3.0, 4.0), ()))[2:] == [5000.0, 0.0]


def _states(rng: np.random.Generator) -> list[Perceived]:
    states = [
        Perceived((0.0, 0.0), ()),
        Perceived((-1.0, -0.0), ((-2.0, -0.0), (2.0, 0.0))),  # -180 degrees, a tie
        Perceived((2e6, 0.0), ((math.nan, 1.0), (1.0, 1.0))),  # beyond the plausible range, NaN
        Perceived((1.0, math.inf), ((math.inf, 0.0),)),
    ]
    for count in range(12):
        ball = (float(rng.normal(0, 3)), float(rng.normal(0, 3)))
        obstacles = tuple((float(x), float(y)) for x, y in rng.normal(0, 2, (count % 11, 2)))
        states.append(Perceived(ball, obstacles))
    return states


def test_the_compiled_reading_is_the_skill_readers_bit_for_bit() -> None:
    rng = np.random.default_rng(5)
    skill = paper_skill()
    # the paper's skill, and every PointStamped and PoseArray extractor in other units
    other = (
        replace(skill.percepts[0], name="ball.x", extractor="x", units="cm", low=-1e5, high=1e5),
        replace(skill.percepts[1], name="ball.y", extractor="y", units="m", low=-1e3, high=1e3),
        replace(
            skill.percepts[2],
            name="near",
            extractor="nearest_distance",
            units="m",
            absent=None,
            parameters={},
            low=-1e3,
            high=1e3,
        ),
        replace(skill.percepts[3], name="near.bearing", units="rad", low=-7.0, high=7.0),
        replace(
            skill.percepts[2],
            name="count",
            extractor="count_within",
            units="1",
            absent=None,
            parameters={"radius_m": 2.0},
            low=0.0,
            high=1e6,
        ),
    )
    from ebn_core.skills.extractors import build_extractor

    other = tuple(  # type: ignore[assignment]
        replace(p, extract=build_extractor(p.message_type, p.extractor, p.units, p.parameters)) for p in other
    )
    for target in (skill, paper_skill("avoid_obstacle"), replace(skill, percepts=other)):
        reader = paper.PerceivedPercepts(target)
        for state in _states(rng):
            compiled = np.array(reader.values(state))
            reference = np.array(reader.by_messages(state))
            assert compiled.tobytes() == reference.tobytes(), (target.name, state, compiled, reference)


def test_a_skill_reading_a_topic_the_world_does_not_publish_is_refused() -> None:
    skill = paper_skill()
    scan = replace(skill.percepts[2], topic="/scan", message_type="sensor_msgs/msg/LaserScan")
    with pytest.raises(
        ValueError, match="reads /scan as sensor_msgs/msg/LaserScan; the world publishes nothing"
    ):
        paper.PerceivedPercepts(replace(skill, percepts=(*skill.percepts[:2], scan, skill.percepts[3])))
    pose = [replace(p, message_type="geometry_msgs/msg/PoseStamped") for p in skill.percepts[:2]]
    with pytest.raises(ValueError, match="publishes geometry_msgs/msg/PointStamped there"):
        paper.PerceivedPercepts(replace(skill, percepts=(*pose, *skill.percepts[2:])))


def test_the_test_episodes_run_through_the_skill(monkeypatch: pytest.MonkeyPatch) -> None:
    read: list[int] = []
    original = paper.PerceivedPercepts.values

    def counting(self: paper.PerceivedPercepts, perceived: Perceived) -> list[float]:
        read.append(len(perceived.obstacles))
        return original(self, perceived)

    monkeypatch.setattr(paper.PerceivedPercepts, "values", counting)
    job = Job("exp1", "chaser", 0, 1)
    test = situations("exp1", "test", count=2)
    result = evaluate(job, [TestSet("", 0.0, test, Behaviour(lambda s: BallChaser()))], paper.run_episode)
    # every step of every episode read once (its end state too), none by the world's function
    assert sum(row.steps for row in result.rows) + len(result.rows) == len(read)
