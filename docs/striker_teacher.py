"""Measure the striker's scripted teacher on the protocol's 300 test situations.

The rows of the calibration table in ``shared/PROTOCOL_STRIKER.md`` (docs/striker.md, "The teacher
on the 300 test situations"), one JSON line each. Teacher seeds ``teacher_seed(1, index)``, noise
seeds 100000 + index; every run gives the same numbers.

    python docs/striker_teacher.py                      # the table (about 10 CPU minutes)
    python docs/striker_teacher.py --rows clean --phases --situations 60
                                                        # where the steps go (approach, align,
                                                        # push, returns to P)
    python docs/striker_teacher.py --rows noise --step-limit 690
                                                        # under noise, with more time
    python docs/striker_teacher.py --rows noise --noisy ball.bearing
                                                        # only that percept noisy
    python docs/striker_teacher.py --rows obstacles --no-avoidance
                                                        # the striker's rule alone among obstacles
    python docs/striker_teacher.py --rows obstacles --collisions
                                                        # what the collisions are
    python docs/striker_teacher.py --rows clean --variant arrive=0.08 align=goal
                                                        # a silent choice made otherwise
    python docs/striker_teacher.py --rows obstacles --obstacle-spacing gap
                                                        # obstacles 0.5 m apart surface to surface
    python docs/striker_teacher.py --ideal --dribble    # the straight-line bound of the steps;
                                                        # walking into a ball off-centre

``--noisy`` gives the teacher the exact percepts except the named ones, noised by the protocol's
formula (distance (1 + r N), bearing + r 90 deg N) from the teacher's own seeded draws: it tells
which noisy percept costs the teacher its episodes. ``--phases`` counts, per episode, the steps
whose command each phase decided and the returns to P (push -> approach). ``--collisions``
classifies each collision: the obstacle's bearing when it is touched (inside the avoidance's
+-60 deg or beside it), whether the avoidance decided one of the 10 steps before, and whether the
first push had started. ``--variant`` changes one of the choices the protocol leaves to us (the
teacher's rules otherwise as ``StrikerTeacher``): ``arrive=M`` "at P" within M metres (ours
0.15), ``align=goal|both`` at P turn until the goal's bearing (or the ball's and the goal's) is
within t (ours: the ball's), ``push=walk|goal`` during the push only walk, or steer at the goal
(ours: steer at the ball), ``push_tolerance=DEG`` steer at the ball with this tolerance.
``--obstacle-spacing gap`` draws the obstacle situations again from the same seeds, reading the
protocol's "at least 0.5 m from the robot, the ball, the goal mouth and each other" as 0.5 m
between surfaces instead of our 0.5 m between centres (a diagnosis, not the protocol's test set).
``--ideal`` prints the steps of a robot that turns once toward P, walks straight to it, turns to
the ball and pushes it straight in (no servo lag: a lower bound). ``--dribble`` walks the robot
100 steps into a ball lying 0.4 m ahead, on its heading or 1 or 2 cm beside it.
"""

from __future__ import annotations

import argparse
import collections
import json
import math
import random
import time
from collections.abc import Sequence
from dataclasses import replace
from typing import Any

import numpy as np

from ebn_core.analysis.statistics import wilson_interval
from ebn_core.worlds.actions import Command
from ebn_core.worlds.demonstration import Pose, Situation
from ebn_core.worlds.percepts import PerceptVector, bearing_degrees, wrap_degrees
from ebn_core.worlds.striker.episode import run_striker_episode
from ebn_core.worlds.striker.protocol import (
    APPROACH_OFFSET_M,
    ARRIVAL_RADIUS_M,
    BALL_MIN_ROBOT_DISTANCE_M,
    BALL_RADIUS_M,
    BALL_X_M,
    BALL_Y_M,
    CONTROL_PERIOD_S,
    GOAL_CENTRE_M,
    GOAL_LINE_X_M,
    NOISE_BEARING_SCALE_DEG,
    OBSTACLE_RADIUS_M,
    OBSTACLE_SPACING_M,
    OBSTACLE_X_M,
    OBSTACLE_Y_M,
    ROBOT_HEADING_DEG,
    ROBOT_RADIUS_M,
    ROBOT_X_M,
    ROBOT_Y_M,
    STRIKER,
    STRIKER_PERCEPTS,
    TURN_RATE_DEG_S,
    WALK_SPEED_M_S,
)
from ebn_core.worlds.striker.scenarios import TEST_SEED, mouth_distance, striker_situations, uniform
from ebn_core.worlds.striker.teacher import (
    ALIGN,
    APPROACH,
    LOST_BALL_M,
    PUSH,
    PoseLike,
    StrikerTeacher,
    approach_point,
    approach_target,
    avoidance,
    steer,
)
from ebn_core.worlds.striker.world import StrikerWorld
from ebn_core.worlds.teacher import LEFT, RIGHT, WALK, teacher_seed

# (resources, obstacles, noise ratio) of each row
ROWS = {
    "clean": [(1, 0, 0.0), (2, 0, 0.0)],
    "noise": [(1, 0, 0.10), (1, 0, 0.15)],
    "obstacles": [(1, 3, 0.0), (1, 5, 0.0), (2, 3, 0.0), (2, 5, 0.0)],
}
NOISE_SEED_BASE = 100000


class TracedTeacher(StrikerTeacher):
    """The teacher, counting the steps each phase decided and its returns to P (no other change)."""

    def reset(self, situation: Any = None) -> None:
        super().reset(situation)
        self.counts: collections.Counter[str] = collections.Counter()
        self.trail: list[tuple[bool, float, int]] = []  # (avoidance decided, obstacle bearing, pushes)

    def __call__(self, percepts: PerceptVector, pose: PoseLike | None = None) -> Command:
        before = self.phase
        command = super().__call__(percepts, pose)
        self.counts[f"steps_{self.phase}"] += 1
        if before == PUSH and self.phase == APPROACH:
            self.counts["returns_to_p"] += 1
        if before != PUSH and self.phase == PUSH:
            self.counts["pushes"] += 1
        if not self.counts["pushes"]:
            self.counts["steps_before_the_first_push"] += 1
        if len(percepts) >= 6:
            avoiding = avoidance(percepts, float(percepts[1]), self.resources) is not None
            self.trail.append((avoiding, float(percepts[5]), self.counts["pushes"]))
        return command

    def collision_kind(self) -> list[str]:
        """What a collision at the episode's last step was (see the module docstring)."""
        _, bearing, pushes = self.trail[-1]
        return [
            "touched within +-60 deg" if abs(bearing) < 60.0 else "touched 60 deg or more off the heading",
            "avoidance in the 10 steps before"
            if any(a for a, _, _ in self.trail[-10:])
            else "no avoidance before",
            "before the first push" if pushes == 0 else "after the first push",
        ]


class VariantTeacher(TracedTeacher):
    """The teacher's striker rule with one choice of ours made otherwise (``--variant``)."""

    def __init__(self, *, options: dict[str, Any], **kwargs: Any) -> None:
        self.options = options
        super().__init__(**kwargs)

    def _striker(self, ball: tuple[float, float], goal: tuple[float, float], pose: Any) -> Command:
        arrive = float(self.options.get("arrive", ARRIVAL_RADIUS_M))
        point = approach_point(ball, goal)
        if self.phase == PUSH and (math.hypot(*ball) > LOST_BALL_M or self._drifted(ball, pose)):
            self.phase = APPROACH
        if self.phase == ALIGN and math.hypot(*point) > 2.0 * arrive:
            self.phase = APPROACH
        if self.phase == APPROACH and math.hypot(*point) <= arrive:
            self.phase = ALIGN
        ball_bearing, goal_bearing = bearing_degrees(*ball), bearing_degrees(*goal)
        if self.phase == ALIGN:
            align = self.options.get("align", "ball")
            off = ball_bearing if align == "ball" else goal_bearing
            if align == "both" and abs(ball_bearing) > self.tolerance:
                off = ball_bearing
            elif align == "both" and abs(goal_bearing - ball_bearing) > 2.0 * self.tolerance:
                off = 0.0  # both cannot be within t from here: push as the ball is faced
            if abs(off) > self.tolerance:
                return LEFT if off > 0.0 else RIGHT
            self.phase = PUSH
            self._line = self._push_line(ball, pose)
        if self.phase == PUSH:
            push = self.options.get("push", "ball")
            if push == "walk":
                return WALK
            tolerance = float(self.options.get("push_tolerance", self.tolerance))
            return steer(goal_bearing if push == "goal" else ball_bearing, tolerance, self.resources)
        target = approach_target(ball, point)
        return steer(bearing_degrees(*target), self.tolerance, self.resources)


class PartlyNoisy:
    """Wraps a teacher: exact percepts, except the named ones noised as the protocol's noise."""

    uses_exact_percepts = True
    uses_pose = True
    takes_tuples = True

    def __init__(self, teacher: StrikerTeacher, names: Sequence[str], ratio: float, seed: int) -> None:
        self.teacher, self.ratio, self.seed = teacher, ratio, teacher.seed
        self.columns = [STRIKER_PERCEPTS.index(name) for name in names]
        self._draw = random.Random(seed)

    def reset(self, situation: Any = None) -> None:
        self.teacher.reset(situation)

    def __call__(self, percepts: PerceptVector, pose: PoseLike | None = None) -> Command:
        values = list(percepts)
        for column in self.columns:
            normal = self._draw.gauss(0.0, 1.0)
            if STRIKER_PERCEPTS[column].endswith(".bearing"):
                values[column] = wrap_degrees(values[column] + self.ratio * NOISE_BEARING_SCALE_DEG * normal)
            else:
                values[column] = max(0.0, values[column] * (1.0 + self.ratio * normal))
        return self.teacher(tuple(values), pose)


def measure(resources: int, obstacles: int, noise: float, args: argparse.Namespace) -> dict[str, Any]:
    """One row: the teacher on the first ``args.situations`` test situations."""
    started = time.perf_counter()
    outcomes: collections.Counter[str] = collections.Counter()
    counts: collections.Counter[str] = collections.Counter()
    kinds: collections.Counter[str] = collections.Counter()
    steps: list[int] = []
    simulated = 0
    situations = striker_situations("test", obstacles=obstacles)[: args.situations]
    for situation in situations:
        if args.obstacle_spacing == "gap" and situation.obstacles:
            situation = gap_spaced(situation)
        if args.step_limit:
            situation = replace(situation, step_limit=args.step_limit)
        skill = STRIKER if args.no_avoidance else situation.skill
        seed, errors = teacher_seed(1, situation.index), not args.error_free
        teacher: TracedTeacher
        if args.variant:
            teacher = VariantTeacher(
                options=args.variant, seed=seed, skill=skill, resources=resources, errors=errors
            )
        else:
            teacher = TracedTeacher(seed=seed, skill=skill, resources=resources, errors=errors)
        policy: Any = teacher
        noise_seed = NOISE_SEED_BASE + situation.index
        if args.noisy:
            policy = PartlyNoisy(teacher, args.noisy, noise, noise_seed)
        demonstration = run_striker_episode(
            situation,
            policy,
            resources=resources,
            noise_ratio=0.0 if args.noisy else noise,
            seed=noise_seed,
            teacher_sees_noise=True,
        )
        outcomes[demonstration.outcome] += 1
        counts.update(teacher.counts)
        if args.collisions and demonstration.outcome == "collision":
            kinds.update(teacher.collision_kind())
        simulated += demonstration.steps
        if demonstration.succeeded:
            steps.append(demonstration.steps)
    wall = time.perf_counter() - started
    n = len(situations)
    low, high = wilson_interval(outcomes["success"], n)
    row: dict[str, Any] = {
        "resources": resources,
        "obstacles": obstacles,
        "noise": noise,
        "success": round(outcomes["success"] / n, 3),
        "wilson": [round(float(low), 3), round(float(high), 3)],
        "mean_steps": round(sum(steps) / max(1, len(steps)), 1),
        "outcomes": dict(outcomes),
        "wall_s": round(wall, 1),
        "x_real_time": round(simulated * 0.1 / wall),
    }
    if args.phases:
        row["per_episode"] = {key: round(value / n, 2) for key, value in sorted(counts.items())}
    if args.collisions:
        row["collisions"] = dict(sorted(kinds.items()))
    if args.variant:
        row["variant"] = args.variant
    return row


def gap_spaced(situation: Situation) -> Situation:
    """``situation`` drawn again with its obstacles 0.5 m from robot, ball, mouth and each other
    surface to surface (``striker_situation``'s draws in its order, only the spacing tests differ)."""
    count = len(situation.obstacles)
    rng = np.random.default_rng([TEST_SEED, situation.index, count])
    robot = (uniform(rng, ROBOT_X_M), uniform(rng, ROBOT_Y_M))
    uniform(rng, ROBOT_HEADING_DEG)
    while True:
        ball = (uniform(rng, BALL_X_M), uniform(rng, BALL_Y_M))
        if math.dist(ball, robot) >= BALL_MIN_ROBOT_DISTANCE_M:
            break
    gap = OBSTACLE_SPACING_M
    placed: list[tuple[float, float]] = []
    while len(placed) < count:
        candidate = (uniform(rng, OBSTACLE_X_M), uniform(rng, OBSTACLE_Y_M))
        if (
            math.dist(candidate, robot) >= gap + OBSTACLE_RADIUS_M + ROBOT_RADIUS_M
            and math.dist(candidate, ball) >= gap + OBSTACLE_RADIUS_M + BALL_RADIUS_M
            and mouth_distance(*candidate) >= gap + OBSTACLE_RADIUS_M
            and all(math.dist(candidate, other) >= gap + 2.0 * OBSTACLE_RADIUS_M for other in placed)
        ):
            placed.append(candidate)
    assert (robot[0] * 1000.0, robot[1] * 1000.0) == (situation.robot.x, situation.robot.y)
    return replace(situation, obstacles=tuple((x * 1000.0, y * 1000.0) for x, y in placed))


def ideal_steps() -> dict[str, float]:
    """Mean steps over the test situations of the straight-line play (see ``--ideal``)."""
    walk_step, turn_step = WALK_SPEED_M_S * CONTROL_PERIOD_S, TURN_RATE_DEG_S * CONTROL_PERIOD_S
    approach, push = [], []
    for situation in striker_situations("test"):
        x, y, heading = situation.robot.x / 1000.0, situation.robot.y / 1000.0, situation.robot.heading
        ball = (situation.ball[0] / 1000.0, situation.ball[1] / 1000.0)
        point = approach_point(ball, GOAL_CENTRE_M)
        way = math.degrees(math.atan2(point[1] - y, point[0] - x))
        face = math.degrees(math.atan2(ball[1] - point[1], ball[0] - point[0]))
        turns = abs(wrap_degrees(way - heading)) + abs(wrap_degrees(face - way))
        approach.append(math.dist((x, y), point) / walk_step + turns / turn_step)
        # the robot's centre from P to where the ball's centre crosses x = 4.5 on the line to the goal
        line = math.dist(ball, GOAL_CENTRE_M) * (GOAL_LINE_X_M - ball[0]) / (GOAL_CENTRE_M[0] - ball[0])
        push.append((line + APPROACH_OFFSET_M - ROBOT_RADIUS_M - BALL_RADIUS_M) / walk_step)
    mean = {"approach_and_turns": sum(approach) / len(approach), "push": sum(push) / len(push)}
    return {key: round(value, 1) for key, value in {**mean, "total": sum(mean.values())}.items()}


def dribble() -> list[dict[str, float]]:
    """The robot walks 100 steps into a ball 0.4 m ahead and 0, 1 or 2 cm beside its heading: where
    the ball ends, and its fastest speed over one step."""
    base = striker_situations("test")[0]
    rows = []
    for offset_mm in (0.0, 10.0, 20.0):
        situation = replace(base, robot=Pose(-2000.0, 0.0, 0.0), ball=(-1600.0, offset_mm), obstacles=())
        world = StrikerWorld(situation)
        peak, previous = 0.0, world.ball
        for _ in range(100):
            if world.step(WALK) is not None:
                break
            peak = max(peak, math.dist(world.ball, previous) / 1000.0 / CONTROL_PERIOD_S)
            previous = world.ball
        ball_x, ball_y = world.ball
        rows.append(
            {
                "offset_mm": offset_mm,
                "ball_travel_m": round((ball_x + 1600.0) / 1000.0, 3),
                "ball_sideways_m": round((ball_y - offset_mm) / 1000.0, 3),
                "ball_peak_speed_m_s": round(peak, 3),
            }
        )
    return rows


def _variant(text: str) -> tuple[str, Any]:
    key, _, value = text.partition("=")
    choices = {"arrive": float, "push_tolerance": float, "align": str, "push": str}
    if key not in choices or not value:
        raise argparse.ArgumentTypeError(
            f"--variant {text!r}: expected one of {', '.join(choices)} as KEY=VALUE"
        )
    return key, choices[key](value)


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rows", nargs="+", choices=sorted(ROWS), default=["clean", "noise", "obstacles"])
    parser.add_argument("--resources", type=int, choices=(1, 2), help="only the rows of 1 or 2 resources")
    parser.add_argument("--situations", type=int, default=300, help="the first N test situations")
    parser.add_argument("--step-limit", type=int, default=0, help="another step limit (diagnosis; 0: 600)")
    parser.add_argument("--phases", action="store_true", help="count steps per phase and returns to P")
    parser.add_argument("--error-free", action="store_true", help="no late reactions or slips")
    parser.add_argument(
        "--no-avoidance", action="store_true", help="the striker's rule alone among obstacles"
    )
    parser.add_argument("--noisy", nargs="+", choices=STRIKER_PERCEPTS, help="only these percepts noisy")
    parser.add_argument("--obstacle-spacing", choices=("centre", "gap"), default="centre", help="see above")
    parser.add_argument("--collisions", action="store_true", help="classify the collisions")
    parser.add_argument("--variant", nargs="+", type=_variant, default=[], help="KEY=VALUE choices of ours")
    parser.add_argument(
        "--ideal", action="store_true", help="the straight-line bound of the steps, then stop"
    )
    parser.add_argument("--dribble", action="store_true", help="walk into a ball off-centre, then stop")
    args = parser.parse_args(argv)
    args.variant = dict(args.variant)
    if args.ideal or args.dribble:
        if args.ideal:
            print(json.dumps({"ideal_mean_steps": ideal_steps()}))
        for row in dribble() if args.dribble else []:
            print(json.dumps(row))
        return
    for name in args.rows:
        for resources, obstacles, noise in ROWS[name]:
            if args.resources and resources != args.resources:
                continue
            print(json.dumps(measure(resources, obstacles, noise, args)), flush=True)


if __name__ == "__main__":
    main()
