"""Corrections while the network runs against the same number of fresh demonstrations.

The question of human-gated DAgger (HG-DAgger, Kelly et al. 2019): does a teacher who takes over
only when the robot goes wrong teach as much as one who demonstrates whole episodes, with fewer
recorded steps? Measured in one process, with the scripted corrector standing in for the person:

- **base**: experiment 3's tuned combined network, learned from only ``base_go`` demonstrations of
  go to ball (exp. 1's training set) and ``base_avoid`` of avoid obstacle (exp. 2's), so that it
  fails often;
- **round k** (1..``rounds``): ``per_round`` new situations of experiment 3's training set
  (seed 3000, apart from the test set's 3001), the same for both arms;

  - *corrections*: the current network drives each situation; the scripted corrector
    (:class:`~ebn_core.teaching.corrector.ScriptedCorrector`) takes over by its rule, arbitrated
    by :class:`~ebn_core.teaching.arbitration.TwistMux` as twist_mux would (joystick over
    navigation; after the deadman's release its zero command holds for the joystick's 0.5 s
    timeout). Each corrected episode is a correction record; its steps are split by
    :func:`skills_of_step` (avoidance turns: avoid obstacle; else go to ball) and folded into
    the two networks' training data with :func:`~ebn_core.learning.corrections.fold_corrections`
    (``weight``);
  - *fresh*: the scripted teacher demonstrates each situation whole; its steps are split and
    folded the same way, counted once;

  then both arms learn again and run the test set. Recorded steps: the corrector's steps (what a
  person would have driven) against every step of the fresh demonstrations.
- **tests**: the first ``tests`` situations of experiment 3's test set with ``obstacles``
  obstacles, per training seed; success pooled over seeds with its Wilson interval, and the two
  arms compared per round on the same (seed, situation) pairs by McNemar's mid-p test.

Every random choice is seeded from the training seed: teachers ``teacher_seed(base + seed,
index)`` with separate bases for the base demonstrations (the experiments' own), the fresh
demonstrations and the corrector.

The same study runs in the striker world (``world="striker"``, :class:`StrikerStudy`): the base is
the striker's tree-based behaviour learned from ``base_go`` of its teacher's demonstrations (no
obstacles), each round adds ``per_round`` training situations from index 500 on (apart from the
base's), the corrector is :class:`~ebn_core.teaching.corrector.StrikerCorrector` (no progress
toward scoring), every step is the striker skill's, and the tests are the first ``tests``
situations of the striker's test set (exp. 5). What drives and is measured is ``behaviour``: the
EBN (default) or the decision tree learned from the same data (the study's first striker run drove
the tree, when the striker's EBN sent no action).

Who teaches is ``teacher``: the scripted teacher (default), or the **person teacher** of
PROTOCOL.md (the scripted teacher answering the percepts of d steps before, d drawn per
demonstration: {2, 3} in the striker world, {1, 2} in the paper's). It gives the base
demonstrations, the fresh demonstrations and the corrector (who then sees everything d steps
late: :mod:`ebn_core.teaching.corrector`), each from its own seeds as before. ``reaction`` is
how the learner pairs a person's commands with the percepts (``ebn learn --reaction``: 0, as
recorded, or ``auto``, estimated from the records).
"""

from __future__ import annotations

import dataclasses
import json
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, Final

import numpy as np

from ebn_core.analysis.statistics import mcnemar_mid_p, paired_discordance, wilson_interval
from ebn_core.ebn.network import Network
from ebn_core.experiments.failures import classify_failure
from ebn_core.learning.corrections import DEFAULT_CORRECTION_WEIGHT, correction_record, fold_corrections
from ebn_core.teaching.arbitration import JOYSTICK, NAVIGATION, TwistMux
from ebn_core.teaching.corrector import (
    CorrectionRule,
    ScriptedCorrector,
    StrikerCorrectionRule,
    StrikerCorrector,
)
from ebn_core.worlds.actions import IDLE, Command
from ebn_core.worlds.demonstration import AVOID_OBSTACLE, BOTH, GO_TO_BALL, Demonstration, Situation
from ebn_core.worlds.percepts import PERCEPT_NAMES
from ebn_core.worlds.protocol import EXP3_IMPORTANCE, STEP_PERIOD_S, TEACHER_AVOID_DISTANCE_MM
from ebn_core.worlds.teacher import (
    PERSON_TEACHER,
    REACTION_STEPS_KEY,
    SCRIPTED_TEACHER,
    TEACHER_KINDS,
    avoid_obstacle_intention,
    make_teacher,
    policy_metadata,
    teacher_seed,
)

FRESH_TEACHER_BASE: Final = 20_000
CORRECTOR_BASE: Final = 30_000
CORRECTIONS: Final = "corrections"
FRESH: Final = "fresh"
ARMS: Final = (CORRECTIONS, FRESH)
SUMMARY_FILE: Final = "summary.json"
FIGURE_FILE: Final = "corrections.png"
EXP3: Final = "exp3"
STRIKER_WORLD: Final = "striker"
WORLDS: Final = (EXP3, STRIKER_WORLD)
TREE: Final = "tree"
EBN: Final = "ebn"
STRIKER_ROUND_START: Final = 500  # the rounds' training situations, apart from the base's
STRIKER_SKILL: Final = "striker"
_STEP_NS: Final = round(STEP_PERIOD_S * 1e9)


@dataclass(frozen=True)
class StudySettings:
    """The size of the study (defaults: the one reported in the README)."""

    seeds: tuple[int, ...] = (1, 2, 3)
    rounds: int = 5
    per_round: int = 10
    base_go: int = 5  # exp3: go-to-ball demonstrations of the base; striker: striker demonstrations
    base_avoid: int = 5
    tests: int = 100
    obstacles: int = 10
    weight: int = DEFAULT_CORRECTION_WEIGHT
    rule: CorrectionRule = field(default_factory=CorrectionRule)
    world: str = EXP3
    behaviour: str = EBN  # striker: what drives and is tested (the learned EBN or its tree)
    striker_rule: StrikerCorrectionRule = field(default_factory=StrikerCorrectionRule)
    teacher: str = SCRIPTED_TEACHER  # who teaches: base, fresh demonstrations and the corrector
    reaction: str = "0"  # the learner's pairing (ebn learn --reaction): 0 as recorded, auto, STEPS

    def __post_init__(self) -> None:
        if self.world not in WORLDS:
            raise ValueError(f"world must be one of {', '.join(WORLDS)}, not {self.world!r}")
        if self.behaviour not in (TREE, EBN):
            raise ValueError(f"behaviour must be {TREE} or {EBN}, not {self.behaviour!r}")
        if self.teacher not in TEACHER_KINDS:
            raise ValueError(f"teacher must be one of {', '.join(TEACHER_KINDS)}, not {self.teacher!r}")
        if self.teacher == PERSON_TEACHER and self.world != STRIKER_WORLD:
            raise ValueError("the person teacher is measured in the striker world only (world=striker)")

    def learner_options(self) -> dict[str, Any]:
        """The learner's keyword arguments for ``reaction`` (none for 0: today's pairing)."""
        return {} if str(self.reaction) == "0" else {"reaction": str(self.reaction)}

    def context_steps(self) -> int:
        """How many steps before each correction stretch it keeps, as ``ebn learn`` does: the
        searched range with ``auto``, the reaction given in steps, none at 0 (a person's first
        commands of a stretch answer what they saw before taking over)."""
        from ebn_core.learning.reaction import MAX_STEPS

        text = str(self.reaction).strip()
        if text == "auto":
            return MAX_STEPS
        return int(text) if text.isdigit() else MAX_STEPS


@dataclass
class CorrectedEpisode:
    """One episode the network drove with the corrector watching."""

    episode: Demonstration
    corrected: dict[str, list[int]]  # skill -> steps the corrector drove under that skill's rule
    takeovers: int
    reasons: list[str] = field(default_factory=list)  # why it took over, each time


def skills_of_step(percepts: np.ndarray, command: Command) -> tuple[str, ...]:
    """Which network's training data a teacher's step of experiment 3 belongs to.

    An avoiding turn (the teacher's avoidance rule fired) teaches avoid obstacle; any other step
    teaches go to ball; a walk with an obstacle within the avoidance distance teaches both (it is
    what exp. 2's teacher does once the obstacle is beside: without it the avoidance network
    would see only turns near obstacles).
    """
    if avoid_obstacle_intention(percepts) is not None:
        return (AVOID_OBSTACLE,)
    if command.walk and float(percepts[2]) <= TEACHER_AVOID_DISTANCE_MM:
        return (GO_TO_BALL, AVOID_OBSTACLE)
    return (GO_TO_BALL,)


def run_corrected_episode(
    situation: Situation,
    network: Callable[[np.ndarray], Command],
    corrector: ScriptedCorrector,
    *,
    world: Any = None,
    skills_of: Callable[[np.ndarray, Command], tuple[str, ...]] = skills_of_step,
) -> CorrectedEpisode:
    """The network drives ``situation``; the corrector takes over by its rule (twist_mux arbitration).

    ``world``: the world to run in (default: the paper's field for ``situation``, its percepts read
    through the paper's skill file (:func:`ebn_core.experiments.paper.paper_percepts`); the striker's
    :class:`~ebn_core.worlds.striker.world.StrikerWorld` works alike); ``skills_of``: which skill's
    data a corrected step is.
    """
    perceive: Callable[[], tuple[float, ...]]
    perceive_exact: Callable[[], tuple[float, ...]]
    if world is None:
        # the paper's world read through its shipped skill file, as the experiments and the executor read it
        from ebn_core.experiments.paper import paper_percepts
        from ebn_core.worlds.paper import PAPER_WORLD

        world = PAPER_WORLD.start(situation)
        read = paper_percepts(situation.skill).values
        episode_world = world

        def perceive() -> tuple[float, ...]:
            return tuple(read(PAPER_WORLD.perceive(episode_world)))

        def perceive_exact() -> tuple[float, ...]:
            return tuple(read(PAPER_WORLD.perceive_exact(episode_world)))
    else:
        perceive, perceive_exact = world.percept_values, world.exact_percept_values
    reset = getattr(network, "reset", None)
    if callable(reset):
        reset(situation)
    corrector.reset(situation)
    mux = TwistMux()
    rows, poses, balls, commands = [], [], [], []
    moving_ball = hasattr(world, "ball")  # the striker's ball rolls: its track is recorded
    corrected: dict[str, list[int]] = {}
    reasons: list[str] = []
    takeovers, was_holding, step = 0, False, 0
    while True:
        perceived = np.array(perceive(), dtype=np.float64)
        exact = np.array(perceive_exact(), dtype=np.float64)
        rows.append(perceived)
        pose = world.pose
        poses.append((pose.x, pose.y, pose.heading))
        if moving_ball:
            balls.append(tuple(world.ball))
        if world.done:
            break
        now = step * _STEP_NS
        proposed = network(perceived)
        mux.offer(NAVIGATION, proposed, now)
        person = corrector.step(exact, proposed, pose)
        if person is not None:
            mux.offer(JOYSTICK, person, now)
            if not was_holding:
                takeovers += 1
                reasons.append(corrector.reason or "")
        elif was_holding:
            mux.offer(JOYSTICK, IDLE, now)  # teleop_twist_joy's one zero command on release
        was_holding = person is not None
        chosen = mux.select(now)
        command = IDLE if chosen is None else chosen[1]
        if chosen is not None and chosen[0] == JOYSTICK and person is not None:
            for skill in skills_of(exact, command):
                corrected.setdefault(skill, []).append(step)
        commands.append(command)
        world.step(command)
        step += 1
    assert world.outcome is not None
    names = getattr(world, "percept_names", None)
    episode = Demonstration(
        situation=situation,
        skill=situation.skill,
        seed=corrector.teacher.seed,
        percepts=np.array(rows, dtype=np.float64),
        commands=tuple(commands),
        poses=np.array(poses, dtype=np.float64),
        outcome=world.outcome,
        percept_names=tuple(names) if names is not None else PERCEPT_NAMES,
        balls=np.array(balls, dtype=np.float64) if moving_ball else None,
        metadata=policy_metadata(corrector.teacher),  # the person teacher's d (the truth, never learned)
    )
    return CorrectedEpisode(episode, corrected, takeovers, reasons)


def split_by_rule(episode: Demonstration, steps: dict[str, list[int]]) -> dict[str, Demonstration]:
    """Per skill, the episode as a correction record of that skill's steps (skills without steps left out)."""
    return {
        skill: correction_record(episode, chosen, skill_rule=skill)
        for skill, chosen in steps.items()
        if chosen
    }


# Each skill's network splits only its own percepts: experiment 3's steps hold obstacles that
# exp. 1's never do, and a go-to-ball tree that splits on them learns accidents of the situations.
SKILL_PERCEPTS: Final = {
    GO_TO_BALL: ("ball.distance", "ball.bearing"),
    AVOID_OBSTACLE: ("obstacle.distance", "obstacle.bearing"),
}


def _learn(skill: str, records: Sequence[Demonstration], weight: int, seed: int) -> Network:
    from ebn_core.ebn.goals import load_goals
    from ebn_core.learning.learner import Learner

    folded = fold_corrections(records, weight=weight)
    goals = dataclasses.replace(load_goals(skill), percepts=SKILL_PERCEPTS[skill])
    return Learner(goals, discretization="expert", seed=seed).fit(folded.training).network


def combined_network(
    go_records: Sequence[Demonstration], avoid_records: Sequence[Demonstration], *, weight: int, seed: int
) -> Network:
    """Experiment 3's tuned combined network (relevance + inertia) learned from both record sets."""
    from ebn_core.ebn.combine import combine_networks
    from ebn_core.experiments.behaviours import tune_combination

    go = _learn(GO_TO_BALL, go_records, weight, seed)
    avoid = _learn(AVOID_OBSTACLE, avoid_records, weight, seed)
    joined = combine_networks(go, avoid, importance=dict(EXP3_IMPORTANCE))
    return tune_combination(joined, ("relevance", "inertia"))


def evaluate(network: Network, tests: Sequence[Situation]) -> list[bool]:
    """Success of the network on each test situation."""
    from ebn_core.ebn.policy import NetworkPolicy
    from ebn_core.experiments.paper import run_episode

    policy = NetworkPolicy(network)
    return [run_episode(situation, policy).succeeded for situation in tests]


@dataclass
class Learned:
    """What one arm has learned after a round: its driving behaviour and facts about it."""

    policy: Any  # percepts (the world's) -> Command, with reset(situation)
    info: dict[str, float]


class Exp3Study:
    """Experiment 3 (both goals among obstacles): two skills, the tuned combined network."""

    name: Final = EXP3
    skills: Final = (GO_TO_BALL, AVOID_OBSTACLE)

    def __init__(self, settings: StudySettings) -> None:
        self.settings = settings

    def base(self, seed: int) -> dict[str, list[Demonstration]]:
        """The base demonstrations (exp. 1's and exp. 2's training sets, the experiments' seeds)."""
        from ebn_core.experiments.behaviours import demonstrations
        from ebn_core.experiments.plan import Settings

        plan = Settings()
        return {
            GO_TO_BALL: list(demonstrations("exp1", self.settings.base_go, seed, 1, plan)),
            AVOID_OBSTACLE: list(demonstrations("exp2", self.settings.base_avoid, seed, 1, plan)),
        }

    def training(self, start: int, count: int) -> list[Situation]:
        """Training situations ``start .. start + count - 1`` of experiment 3's training set."""
        from ebn_core.worlds.scenarios import TRAIN, situations

        return situations("exp3", TRAIN, count=start + count, obstacles=self.settings.obstacles, start=start)

    def tests(self) -> list[Situation]:
        """The test situations."""
        from ebn_core.worlds.scenarios import TEST, situations

        return situations("exp3", TEST, count=self.settings.tests, obstacles=self.settings.obstacles)

    def learn(self, records: dict[str, list[Demonstration]], weight: int, seed: int) -> Learned:
        """The tuned combined network from both skills' records."""
        from ebn_core.ebn.policy import NetworkPolicy

        network = combined_network(records[GO_TO_BALL], records[AVOID_OBSTACLE], weight=weight, seed=seed)
        modules: dict[str, float] = {}
        for module in network.modules:
            key = f"modules_{module.action}"
            modules[key] = modules.get(key, 0.0) + 1.0
        return Learned(NetworkPolicy(network), {"modules": float(len(network.modules)), **modules})

    def test_episode(self, learned: Learned, situation: Situation, seed: int) -> Demonstration:
        """One test episode of the learned behaviour."""
        from ebn_core.experiments.paper import run_episode

        del seed  # the field's test episodes are noise-free
        return run_episode(situation, learned.policy)

    def corrector(self, seed: int, situation: Situation) -> ScriptedCorrector:
        """The scripted corrector of a training situation."""
        teacher = make_teacher(
            self.settings.teacher, seed=teacher_seed(CORRECTOR_BASE + seed, situation.index), skill=BOTH
        )
        return ScriptedCorrector(teacher, self.settings.rule)

    def watch(self, situation: Situation, policy: Any, corrector: ScriptedCorrector) -> CorrectedEpisode:
        """The network drives, the corrector watches."""
        return run_corrected_episode(situation, policy, corrector, skills_of=self.skills_of)

    def fresh(self, situation: Situation, seed: int) -> Demonstration:
        """The teacher's fresh demonstration of a training situation."""
        from ebn_core.experiments.paper import run_episode

        teacher = make_teacher(
            self.settings.teacher, seed=teacher_seed(FRESH_TEACHER_BASE + seed, situation.index), skill=BOTH
        )
        return run_episode(situation, teacher)

    def skills_of(self, percepts: np.ndarray, command: Command) -> tuple[str, ...]:
        """Which skill's data a teacher's step is."""
        return skills_of_step(percepts, command)


class StrikerStudy:
    """The striker world (experiment 5's task, no obstacles): one skill, its tree or its EBN."""

    name: Final = STRIKER_WORLD
    skills: Final = (STRIKER_SKILL,)

    def __init__(self, settings: StudySettings) -> None:
        self.settings = settings

    def base(self, seed: int) -> dict[str, list[Demonstration]]:
        """The first ``base_go`` striker demonstrations of the teacher seeded ``seed`` (experiment 5's
        training set and seeds; the person teacher: the same teachers answering d steps late)."""
        from ebn_core.experiments.striker import demonstrations
        from ebn_core.worlds.striker.episode import record_striker_demonstrations

        count = self.settings.base_go
        if self.settings.teacher == SCRIPTED_TEACHER:
            return {STRIKER_SKILL: list(demonstrations(STRIKER_SKILL, count, seed, 1))}
        return {STRIKER_SKILL: record_striker_demonstrations(count, seed, 1, teacher=self.settings.teacher)}

    def training(self, start: int, count: int) -> list[Situation]:
        """The rounds' training situations, from index 500 on."""
        from ebn_core.worlds.striker.scenarios import TRAIN, striker_situations

        first = STRIKER_ROUND_START + start
        return striker_situations(TRAIN, count=first + count, start=first)

    def tests(self) -> list[Situation]:
        """The first ``tests`` situations of the striker's test set (exp. 5, no obstacles)."""
        from ebn_core.worlds.striker.scenarios import TEST, striker_situations

        return striker_situations(TEST, count=self.settings.tests, experiment="exp5")

    def learn(self, records: dict[str, list[Demonstration]], weight: int, seed: int) -> Learned:
        """The striker skill learned (MDLP, as experiment 5's tree and EBN) from the records."""
        from ebn_core.ebn.policy import NetworkPolicy
        from ebn_core.experiments.striker import ByName, Columns, skill
        from ebn_core.learning.learner import Learner
        from ebn_core.learning.tree import TreePolicy
        from ebn_core.worlds.striker.percepts import percept_names

        target = skill(STRIKER_SKILL)
        columns = Columns(percept_names(False), target)
        folded = fold_corrections(
            records[STRIKER_SKILL], weight=weight, context=self.settings.context_steps()
        )
        training = [columns.demonstration(d) for d in folded.training]
        options = self.settings.learner_options()
        result = Learner(goals=target.goals, discretization="mdlp", seed=seed, skill=target, **options).fit(
            training
        )
        if self.settings.behaviour == TREE:
            assert result.tree is not None  # the tree method always has one
            policy: Any = TreePolicy(result.tree)
        else:
            policy = NetworkPolicy(result.network)
        stateless = self.settings.behaviour == TREE  # a tree's command is a function of its percepts
        info = {"modules": float(len(result.network.modules)), **_reaction_info(result.stats, training)}
        return Learned(ByName(policy, columns, stateless=stateless), info)

    def test_episode(self, learned: Learned, situation: Situation, seed: int) -> Demonstration:
        """One test episode (percept noise seeded as experiment 5's)."""
        from ebn_core.experiments.trials import NOISE_SEED_STRIDE
        from ebn_core.worlds.striker.episode import run_striker_episode

        # a settled episode (nothing moves, the policy's state fixed) is completed without running it
        return run_striker_episode(
            situation, learned.policy, seed=seed * NOISE_SEED_STRIDE + situation.index, stop_when_settled=True
        )

    def corrector(self, seed: int, situation: Situation) -> ScriptedCorrector:
        """The striker's corrector of a training situation."""
        from ebn_core.worlds.striker.teacher import make_striker_teacher

        teacher = make_striker_teacher(
            self.settings.teacher,
            seed=teacher_seed(CORRECTOR_BASE + seed, situation.index),
            skill=situation.skill,
        )
        return StrikerCorrector(teacher, self.settings.striker_rule)

    def watch(self, situation: Situation, policy: Any, corrector: ScriptedCorrector) -> CorrectedEpisode:
        """The learned behaviour drives in the MuJoCo world, the corrector watches."""
        from ebn_core.worlds.striker.world import StrikerWorld

        world = StrikerWorld(situation, noise_seed=0)
        return run_corrected_episode(situation, policy, corrector, world=world, skills_of=self.skills_of)

    def fresh(self, situation: Situation, seed: int) -> Demonstration:
        """The striker teacher's fresh demonstration of a training situation."""
        from ebn_core.worlds.striker.episode import run_striker_episode
        from ebn_core.worlds.striker.teacher import make_striker_teacher

        teacher = make_striker_teacher(
            self.settings.teacher,
            seed=teacher_seed(FRESH_TEACHER_BASE + seed, situation.index),
            skill=situation.skill,
        )
        return run_striker_episode(situation, teacher)

    def skills_of(self, percepts: np.ndarray, command: Command) -> tuple[str, ...]:
        """Every step is the striker's."""
        del percepts, command
        return (STRIKER_SKILL,)


def _reaction_info(stats: dict[str, Any], training: Sequence[Demonstration]) -> dict[str, float]:
    """The learner's reaction (folder's d) and how many records' d is the teacher's true one."""
    reaction = stats.get("reaction")
    steps = getattr(reaction, "steps", None)
    if reaction is None or steps is None:
        return {}
    info = {"reaction_steps": float(reaction.folder)}
    truth = [record.metadata.get(REACTION_STEPS_KEY) for record in training]
    known = [(int(true), int(found)) for true, found in zip(truth, steps, strict=True) if true is not None]
    if known:
        info["reaction_records"] = float(len(known))
        info["reaction_true"] = float(sum(true == found for true, found in known))
    return info


def study_world(settings: StudySettings) -> Exp3Study | StrikerStudy:
    """The study's world."""
    return StrikerStudy(settings) if settings.world == STRIKER_WORLD else Exp3Study(settings)


@dataclass
class ArmRound:
    """One arm after one round, for one training seed."""

    arm: str
    round: int
    seed: int
    recorded_steps: int  # cumulative steps the teacher drove
    episodes: int  # cumulative training situations taught
    takeovers: int
    outcomes: list[bool]
    info: dict[str, float] = field(default_factory=dict)  # the learned behaviour, its data
    failures: dict[str, int] = field(default_factory=dict)  # test outcomes other than success

    @property
    def successes(self) -> int:
        """Test episodes solved."""
        return sum(self.outcomes)


@dataclass
class RoundState:
    """Both arms after a round of teaching (round 0: the base), for one training seed."""

    round: int
    records: dict[str, dict[str, list[Demonstration]]]  # arm -> skill -> training records
    learned: dict[str, Learned]
    recorded: dict[str, int]
    takeovers: int
    watched: list[CorrectedEpisode]  # this round's corrected episodes


def _data_info(records: dict[str, list[Demonstration]], weight: int) -> dict[str, float]:
    """How much each skill's training data holds, and how much of it came from corrections."""
    info: dict[str, float] = {}
    for skill, skill_records in records.items():
        folded = fold_corrections(skill_records, weight=weight)
        info[f"{skill}_steps"] = float(sum(d.steps for d in folded.training))
        info[f"{skill}_corrected_steps"] = float(folded.corrected_steps * weight)
        for record in folded.training:
            for command in record.commands:
                key = f"{skill}_{command.label}"
                info[key] = info.get(key, 0.0) + 1.0
    return info


def teach_rounds(seed: int, settings: StudySettings) -> Iterator[RoundState]:
    """The base and every round of both arms' teaching, for one training seed (no tests run)."""
    world = study_world(settings)
    base = world.base(seed)
    records = {arm: {skill: list(base[skill]) for skill in world.skills} for arm in ARMS}
    weights = {CORRECTIONS: settings.weight, FRESH: 1}
    learned_base = world.learn(base, 1, seed)
    learned = dict.fromkeys(ARMS, learned_base)
    recorded = dict.fromkeys(ARMS, 0)
    takeovers = 0
    yield RoundState(0, records, learned, dict(recorded), 0, [])
    for round_ in range(1, settings.rounds + 1):
        batch = world.training((round_ - 1) * settings.per_round, settings.per_round)
        policy = learned[CORRECTIONS].policy
        watched_round: list[CorrectedEpisode] = []
        for situation in batch:
            watched = world.watch(situation, policy, world.corrector(seed, situation))
            watched_round.append(watched)
            takeovers += watched.takeovers
            recorded[CORRECTIONS] += len({step for steps in watched.corrected.values() for step in steps})
            for skill, record in split_by_rule(watched.episode, watched.corrected).items():
                records[CORRECTIONS][skill].append(record)
            fresh = world.fresh(situation, seed)
            recorded[FRESH] += fresh.steps
            rules: dict[str, list[int]] = {}
            for step, command in enumerate(fresh.commands):
                for skill in world.skills_of(fresh.percepts[step], command):
                    rules.setdefault(skill, []).append(step)
            for skill, record in split_by_rule(fresh, rules).items():
                records[FRESH][skill].append(record)
        learned = {arm: world.learn(records[arm], weights[arm], seed) for arm in ARMS}
        yield RoundState(round_, records, learned, dict(recorded), takeovers, watched_round)


def run_seed(
    seed: int, settings: StudySettings, progress: Callable[[str], None] = lambda _: None
) -> list[ArmRound]:
    """Both arms, every round, for one training seed."""
    world = study_world(settings)
    tests = world.tests()
    weights = {CORRECTIONS: settings.weight, FRESH: 1}
    results: list[ArmRound] = []
    base_episodes: list[Demonstration] | None = None
    for state in teach_rounds(seed, settings):
        for arm in ARMS:
            if state.round == 0 and base_episodes is not None:
                episodes = base_episodes  # the same base network in both arms
            else:
                episodes = [world.test_episode(state.learned[arm], situation, seed) for situation in tests]
                base_episodes = episodes if state.round == 0 else base_episodes
            failures: dict[str, int] = {}
            for episode in episodes:
                if not episode.succeeded:  # the experiments' failure classes (experiments.failures)
                    kind = classify_failure(episode)
                    failures[kind] = failures.get(kind, 0) + 1
            watched = {}
            if arm == CORRECTIONS and state.watched:  # this round's corrected training episodes
                watched = {"watched_successes": float(sum(w.episode.succeeded for w in state.watched))}
            results.append(
                ArmRound(
                    arm,
                    state.round,
                    seed,
                    state.recorded[arm],
                    state.round * settings.per_round,
                    state.takeovers if arm == CORRECTIONS else 0,
                    [episode.succeeded for episode in episodes],
                    {**state.learned[arm].info, **_data_info(state.records[arm], weights[arm]), **watched},
                    failures,
                )
            )
        if state.round:
            progress(
                f"{settings.world} seed {seed} round {state.round}: "
                + ", ".join(
                    f"{r.arm} {r.successes}/{len(r.outcomes)} ({r.recorded_steps} steps)"
                    for r in results[-2:]
                )
            )
    return results


def summarize(rows: Sequence[ArmRound], settings: StudySettings) -> dict[str, Any]:
    """Pooled success, intervals, steps, the paired tests per round, and the goal's verdict."""
    table: list[dict[str, Any]] = []
    pooled: dict[tuple[str, int], list[bool]] = {}
    steps: dict[tuple[str, int], list[int]] = {}
    failures: dict[tuple[str, int], dict[str, int]] = {}
    for row in rows:
        pooled.setdefault((row.arm, row.round), []).extend(row.outcomes)
        steps.setdefault((row.arm, row.round), []).append(row.recorded_steps)
        pooled_failures = failures.setdefault((row.arm, row.round), {})
        for kind, count in row.failures.items():
            pooled_failures[kind] = pooled_failures.get(kind, 0) + count
    for round_ in range(settings.rounds + 1):
        entry: dict[str, Any] = {"round": round_}
        for arm in ARMS:
            outcomes = pooled[(arm, round_)]
            low, high = wilson_interval(sum(outcomes), len(outcomes))
            per_seed = [r.successes / len(r.outcomes) for r in rows if r.arm == arm and r.round == round_]
            entry[arm] = {
                "success": sum(outcomes) / len(outcomes),
                "wilson": [low, high],
                "seed_range": [min(per_seed), max(per_seed)],
                "recorded_steps_mean": float(np.mean(steps[(arm, round_)])),
                "failures": dict(sorted(failures[(arm, round_)].items(), key=lambda item: -item[1])),
            }
        only_c, only_f = paired_discordance(pooled[(CORRECTIONS, round_)], pooled[(FRESH, round_)])
        entry["only_corrections"], entry["only_fresh"] = only_c, only_f
        entry["mid_p"] = mcnemar_mid_p(only_c, only_f)
        table.append(entry)
    return {"settings": _settings_dict(settings), "rounds": table, "goal": _goal(table, settings)}


def _goal(table: list[dict[str, Any]], settings: StudySettings) -> dict[str, Any]:
    """Do corrections reach the fresh demonstrations' final success with at most half the steps?"""
    final = table[-1][FRESH]
    target, target_steps = final["success"], final["recorded_steps_mean"]
    # a round that reaches it may fall back after: from which round on do corrections stay there,
    # and at which later rounds are they significantly below fresh on the paired episodes?
    stays_from = None
    for entry in reversed(table[1:]):
        if entry[CORRECTIONS]["success"] < target:
            break
        stays_from = entry["round"]
    below = [
        entry["round"]
        for entry in table[1:]
        if entry["only_fresh"] > entry["only_corrections"] and entry["mid_p"] < 0.05
    ]
    for entry in table[1:]:
        mine = entry[CORRECTIONS]
        if mine["success"] >= target:
            ratio = mine["recorded_steps_mean"] / target_steps if target_steps else float("inf")
            return {
                "fresh_success": target,
                "fresh_steps": target_steps,
                "corrections_round": entry["round"],
                "corrections_success": mine["success"],
                "corrections_steps": mine["recorded_steps_mean"],
                "steps_ratio": ratio,
                "met": ratio <= 0.5,
                "stays_from": stays_from,
                "significantly_below": below,
            }
    return {
        "fresh_success": target,
        "fresh_steps": target_steps,
        "corrections_round": None,
        "met": False,
        "stays_from": None,
        "significantly_below": below,
    }


def _settings_dict(settings: StudySettings) -> dict[str, Any]:
    data = asdict(settings)
    data["seeds"] = list(settings.seeds)
    return data


def run_study(
    settings: StudySettings, out: Path | None = None, progress: Callable[[str], None] = print
) -> dict[str, Any]:
    """Run every seed, summarise, and write ``summary.json`` (plus ``rows.json``) under ``out``."""
    started = time.perf_counter()
    rows: list[ArmRound] = []
    for seed in settings.seeds:
        rows.extend(run_seed(seed, settings, progress))
    summary = summarize(rows, settings)
    summary["seconds"] = round(time.perf_counter() - started, 1)
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        (out / SUMMARY_FILE).write_text(json.dumps(summary, indent=2) + "\n")
        (out / "rows.json").write_text(
            json.dumps([{**asdict(r), "successes": r.successes} for r in rows]) + "\n"
        )
    return summary


def format_summary(summary: dict[str, Any]) -> str:
    """The study as a text table and its verdict."""
    settings = summary["settings"]
    lines = [
        f"world {settings['world']}, driver {settings.get('behaviour', EBN)}, teacher "
        f"{settings.get('teacher', SCRIPTED_TEACHER)}, reaction {settings.get('reaction', '0')}, "
        f"base {settings['base_go']}, {len(settings['seeds'])} seeds x {settings['tests']} tests",
        "round | corrections: success [95 % Wilson] (seeds), steps "
        "| fresh: success [95 % Wilson] (seeds), steps | only c / only f, mid-p",
    ]
    for entry in summary["rounds"]:
        cells = []
        for arm in ARMS:
            data = entry[arm]
            low, high = data["wilson"]
            seed_low, seed_high = data["seed_range"]
            cells.append(
                f"{100 * data['success']:.1f} % [{100 * low:.1f}-{100 * high:.1f}] "
                f"({100 * seed_low:.0f}-{100 * seed_high:.0f}), {data['recorded_steps_mean']:.0f}"
            )
        lines.append(
            f"{entry['round']} | {cells[0]} | {cells[1]} | "
            f"{entry['only_corrections']} / {entry['only_fresh']}, {entry['mid_p']:.3g}"
        )
    lines.append("failures (pooled over seeds; experiments.failures' classes):")
    for entry in summary["rounds"]:
        cells = [
            f"{arm} "
            + (", ".join(f"{kind} {count}" for kind, count in entry[arm].get("failures", {}).items()) or "-")
            for arm in ARMS
        ]
        lines.append(f"  {entry['round']}: " + "; ".join(cells))
    goal = summary["goal"]
    if goal["corrections_round"] is None:
        lines.append(
            "goal not met: corrections never reached the fresh demonstrations' "
            f"{100 * goal['fresh_success']:.1f} %"
        )
    else:
        lines.append(
            f"corrections reach the fresh demonstrations' final {100 * goal['fresh_success']:.1f} % "
            f"({goal['fresh_steps']:.0f} steps) at round {goal['corrections_round']} with "
            f"{goal['corrections_steps']:.0f} steps: {100 * goal['steps_ratio']:.0f} % of the steps "
            f"(goal <= 50 %: {'met' if goal['met'] else 'not met'})"
        )
    if goal.get("corrections_round") is not None:
        stays = goal.get("stays_from")
        lines.append(
            f"corrections stay at or above it from round {stays} on"
            if stays is not None
            else "corrections fall below it again by the last round"
        )
    below = goal.get("significantly_below", [])
    lines.append(
        "corrections significantly below fresh (paired, mid-p < 0.05) at rounds "
        + (", ".join(str(r) for r in below) if below else "none")
    )
    return "\n".join(lines)


def plot_summary(summary: dict[str, Any], path: Path) -> None:
    """Success against the steps a person drove, both arms, one point per round (the figure).

    Each point is a round's success pooled over the seeds with its Wilson interval, at the mean
    recorded steps per seed (the corrector's steps; every step of the fresh demonstrations); the
    round's number is written beside it.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    settings = summary["settings"]
    figure, axis = plt.subplots(figsize=(8, 4.8))
    styles = {
        CORRECTIONS: ("tab:blue", "o", "corrections (the network drives)"),
        FRESH: ("tab:orange", "s", "fresh demonstrations"),
    }
    for arm in ARMS:
        color, marker, label = styles[arm]
        xs = [entry[arm]["recorded_steps_mean"] for entry in summary["rounds"]]
        ys = [100 * entry[arm]["success"] for entry in summary["rounds"]]
        low = [y - 100 * entry[arm]["wilson"][0] for y, entry in zip(ys, summary["rounds"], strict=True)]
        high = [100 * entry[arm]["wilson"][1] - y for y, entry in zip(ys, summary["rounds"], strict=True)]
        axis.errorbar(xs, ys, yerr=[low, high], color=color, marker=marker, capsize=3, label=label)
        for x, y, entry in zip(xs, ys, summary["rounds"], strict=True):
            axis.annotate(
                str(entry["round"]),
                (x, y),
                textcoords="offset points",
                xytext=(5, 4),
                fontsize=8,
                color=color,
            )
    teacher = settings.get("teacher", SCRIPTED_TEACHER)
    world = settings["world"]
    driver = settings.get("behaviour", EBN) if world == STRIKER_WORLD else "tuned combined EBN"
    axis.set_title(
        f"corrections vs fresh demonstrations: {world}, {driver} drives, {teacher} teacher, "
        f"reaction {settings.get('reaction', '0')}",
        fontsize=10,
    )
    axis.set_xlabel("steps the teacher drove (mean per seed; numbers: rounds)")
    axis.set_ylabel(f"success (%), {len(settings['seeds'])} seeds x {settings['tests']} tests")
    axis.set_ylim(0, 105)
    axis.grid(alpha=0.3)
    axis.legend(loc="lower right", fontsize=8)
    figure.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(path, dpi=110)
    plt.close(figure)
