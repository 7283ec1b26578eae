"""Corrections while the network runs against the same number of fresh demonstrations (exp. 3).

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
"""

from __future__ import annotations

import dataclasses
import json
import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, Final

import numpy as np

from ebn_core.analysis.statistics import mcnemar_mid_p, paired_discordance, wilson_interval
from ebn_core.ebn.network import Network
from ebn_core.learning.corrections import DEFAULT_CORRECTION_WEIGHT, correction_record, fold_corrections
from ebn_core.teaching.arbitration import JOYSTICK, NAVIGATION, TwistMux
from ebn_core.teaching.corrector import CorrectionRule, ScriptedCorrector
from ebn_core.worlds.actions import IDLE, Command
from ebn_core.worlds.demonstration import AVOID_OBSTACLE, BOTH, GO_TO_BALL, Demonstration, Situation
from ebn_core.worlds.field import World
from ebn_core.worlds.protocol import EXP3_IMPORTANCE, STEP_PERIOD_S, TEACHER_AVOID_DISTANCE_MM
from ebn_core.worlds.teacher import Teacher, avoid_obstacle_intention, teacher_seed

FRESH_TEACHER_BASE: Final = 20_000
CORRECTOR_BASE: Final = 30_000
CORRECTIONS: Final = "corrections"
FRESH: Final = "fresh"
ARMS: Final = (CORRECTIONS, FRESH)
SUMMARY_FILE: Final = "summary.json"
_STEP_NS: Final = round(STEP_PERIOD_S * 1e9)


@dataclass(frozen=True)
class StudySettings:
    """The size of the study (defaults: the one reported in the README)."""

    seeds: tuple[int, ...] = (1, 2, 3)
    rounds: int = 5
    per_round: int = 10
    base_go: int = 5
    base_avoid: int = 5
    tests: int = 100
    obstacles: int = 10
    weight: int = DEFAULT_CORRECTION_WEIGHT
    rule: CorrectionRule = field(default_factory=CorrectionRule)


@dataclass
class CorrectedEpisode:
    """One episode the network drove with the corrector watching."""

    episode: Demonstration
    corrected: dict[str, list[int]]  # skill -> steps the corrector drove under that skill's rule
    takeovers: int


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
    situation: Situation, network: Callable[[np.ndarray], Command], corrector: ScriptedCorrector
) -> CorrectedEpisode:
    """The network drives ``situation``; the corrector takes over by its rule (twist_mux arbitration)."""
    world = World(situation)
    reset = getattr(network, "reset", None)
    if callable(reset):
        reset(situation)
    corrector.reset(situation)
    mux = TwistMux()
    rows, poses, commands = [], [], []
    corrected: dict[str, list[int]] = {GO_TO_BALL: [], AVOID_OBSTACLE: []}
    takeovers, was_holding, step = 0, False, 0
    while True:
        perceived = np.array(world.percept_values(), dtype=np.float64)
        exact = np.array(world.exact_percept_values(), dtype=np.float64)
        rows.append(perceived)
        pose = world.pose
        poses.append((pose.x, pose.y, pose.heading))
        if world.done:
            break
        now = step * _STEP_NS
        proposed = network(perceived)
        mux.offer(NAVIGATION, proposed, now)
        person = corrector.step(exact, proposed)
        if person is not None:
            mux.offer(JOYSTICK, person, now)
            takeovers += not was_holding
        elif was_holding:
            mux.offer(JOYSTICK, IDLE, now)  # teleop_twist_joy's one zero command on release
        was_holding = person is not None
        chosen = mux.select(now)
        command = IDLE if chosen is None else chosen[1]
        if chosen is not None and chosen[0] == JOYSTICK and person is not None:
            for skill in skills_of_step(exact, command):
                corrected[skill].append(step)
        commands.append(command)
        world.step(command)
        step += 1
    assert world.outcome is not None
    episode = Demonstration(
        situation=situation,
        skill=situation.skill,
        seed=corrector.teacher.seed,
        percepts=np.array(rows, dtype=np.float64),
        commands=tuple(commands),
        poses=np.array(poses, dtype=np.float64),
        outcome=world.outcome,
    )
    return CorrectedEpisode(episode, corrected, takeovers)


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
    from ebn_core.worlds.episode import run_episode

    policy = NetworkPolicy(network)
    return [run_episode(situation, policy).succeeded for situation in tests]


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

    @property
    def successes(self) -> int:
        """Test episodes solved."""
        return sum(self.outcomes)


def run_seed(
    seed: int, settings: StudySettings, progress: Callable[[str], None] = lambda _: None
) -> list[ArmRound]:
    """Both arms, every round, for one training seed."""
    from ebn_core.experiments.behaviours import demonstrations
    from ebn_core.experiments.plan import Settings
    from ebn_core.worlds.scenarios import TEST, TRAIN, situations

    tests = situations("exp3", TEST, count=settings.tests, obstacles=settings.obstacles)
    plan = Settings()
    base_go = demonstrations("exp1", settings.base_go, seed, 1, plan)
    base_avoid = demonstrations("exp2", settings.base_avoid, seed, 1, plan)
    records = {arm: {GO_TO_BALL: list(base_go), AVOID_OBSTACLE: list(base_avoid)} for arm in ARMS}
    weights = {CORRECTIONS: settings.weight, FRESH: 1}
    networks = {arm: combined_network(base_go, base_avoid, weight=1, seed=seed) for arm in ARMS}
    base_outcomes = evaluate(networks[CORRECTIONS], tests)
    results = [ArmRound(arm, 0, seed, 0, 0, 0, base_outcomes) for arm in ARMS]
    recorded = dict.fromkeys(ARMS, 0)
    takeovers = 0
    for round_ in range(1, settings.rounds + 1):
        start = (round_ - 1) * settings.per_round
        batch = situations(
            "exp3", TRAIN, count=start + settings.per_round, obstacles=settings.obstacles, start=start
        )
        from ebn_core.ebn.policy import NetworkPolicy

        policy = NetworkPolicy(networks[CORRECTIONS])
        for situation in batch:
            corrector = ScriptedCorrector(
                Teacher(seed=teacher_seed(CORRECTOR_BASE + seed, situation.index), skill=BOTH), settings.rule
            )
            watched = run_corrected_episode(situation, policy, corrector)
            takeovers += watched.takeovers
            recorded[CORRECTIONS] += sum(len(steps) for steps in watched.corrected.values())
            for skill, record in split_by_rule(watched.episode, watched.corrected).items():
                records[CORRECTIONS][skill].append(record)
            fresh = _fresh_demonstration(situation, seed)
            recorded[FRESH] += fresh.steps
            rules = {GO_TO_BALL: [], AVOID_OBSTACLE: []}  # type: dict[str, list[int]]
            for step, command in enumerate(fresh.commands):
                for skill in skills_of_step(fresh.percepts[step], command):
                    rules[skill].append(step)
            for skill, record in split_by_rule(fresh, rules).items():
                records[FRESH][skill].append(record)
        for arm in ARMS:
            networks[arm] = combined_network(
                records[arm][GO_TO_BALL], records[arm][AVOID_OBSTACLE], weight=weights[arm], seed=seed
            )
            outcomes = evaluate(networks[arm], tests)
            results.append(
                ArmRound(
                    arm,
                    round_,
                    seed,
                    recorded[arm],
                    round_ * settings.per_round,
                    takeovers if arm == CORRECTIONS else 0,
                    outcomes,
                )
            )
        progress(
            f"seed {seed} round {round_}: "
            + ", ".join(
                f"{r.arm} {r.successes}/{len(r.outcomes)} ({r.recorded_steps} steps)" for r in results[-2:]
            )
        )
    return results


def _fresh_demonstration(situation: Situation, seed: int) -> Demonstration:
    from ebn_core.worlds.episode import run_episode

    teacher = Teacher(seed=teacher_seed(FRESH_TEACHER_BASE + seed, situation.index), skill=BOTH)
    return run_episode(situation, teacher)


def summarize(rows: Sequence[ArmRound], settings: StudySettings) -> dict[str, Any]:
    """Pooled success, intervals, steps, the paired tests per round, and the goal's verdict."""
    table: list[dict[str, Any]] = []
    pooled: dict[tuple[str, int], list[bool]] = {}
    steps: dict[tuple[str, int], list[int]] = {}
    for row in rows:
        pooled.setdefault((row.arm, row.round), []).extend(row.outcomes)
        steps.setdefault((row.arm, row.round), []).append(row.recorded_steps)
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
            }
    return {"fresh_success": target, "fresh_steps": target_steps, "corrections_round": None, "met": False}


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
    lines = [
        "round | corrections: success [95 % Wilson] (seeds), steps "
        "| fresh: success [95 % Wilson] (seeds), steps | only c / only f, mid-p"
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
    return "\n".join(lines)
