"""The striker on noisy percepts with and without the skill's temporal filters (docs/striker.md, exp. 7).

Usage:
    python docs/striker_noise_try.py [options] VARIANT [VARIANT ...]

A variant is ``KIND[:option,...]``: ``ebn`` (the network learned from the demonstrations read
through the skill file's percepts), ``tree`` (that fit's decision tree) or ``teacher`` (the
scripted teacher following its rules on the noisy percepts, seeded as ``ebn experiment`` seeds it).
Options of ``ebn`` and ``tree`` choose the skill's filters (``filters:`` of ``striker_filtered.yaml``,
exp. 7's skill):

    (none)          the shipped skill file as it is
    raw             no filters at all
    ball=G,goal=G   a filter of gain G on the ball's / the goal's point only (either may be left out)
    ball_velocity=H the ball's filter also tracks its velocity with gain H (goal_velocity likewise)
    motion=none     the filters do not compensate the robot's own motion (default: the command)

Every variant runs on the same situations, noise levels, noise seeds and training seeds; each
line gives the success pooled over the training seeds (Wilson 95 %), the outcomes and the paired
exact McNemar test against the first variant at the same noise level (pairs: seed, situation).

Options:
    --situations SETS    comma-separated ``split:first-last`` ranges (default ``train:800-899``:
                         training situations no demonstration up to 800 comes from, the
                         validation set; ``test:0-99`` is the test set)
    --noise R,R,...      percept noise ratios (default 0,0.1,0.15,0.2)
    --seeds S,S,...      training seeds (default 1,2,3): the teacher's demonstrations, the learner,
                         the noise (100000 * seed + the situation's index, as ``ebn experiment``)
    --demonstrations N   training demonstrations per seed (default 240: experiment 7's)
    --jobs J             worker processes (default 2)
    --cache DIR          keep the recorded demonstrations and the fits there
    --cost               instead of episodes, time (CPU) one decision of each ``ebn``/``tree``
                         variant (the skill's columns, filters included, and the policy) over the
                         percept rows of the teacher's first 10 training demonstrations, interleaved
    --against CSV:VARIANT  also pair each level's first variant with a variant of an experiment's
                         results.csv (``ebn experiment exp7``: the same test situations, training
                         seeds and noise seeds), e.g. ``results/exp7/results.csv:ebn``
    --render DIR         draw the first two failed episodes of each variant and noise level
                         (PNG: the robot's path, the ball's track) into DIR
    --flips              for each ``ebn``/``tree`` variant also count, per percept, the steps whose
                         interval (the fit's discretization) differs between the exact percepts and
                         the ones the policy was given, and the steps that reverse a turn
"""

from __future__ import annotations

import argparse
import collections
import dataclasses
import itertools
import math
import multiprocessing
import sys
from collections.abc import Callable
from functools import partial
from pathlib import Path
from typing import Any

import numpy as np

from ebn_core.analysis.statistics import mcnemar_exact, paired_discordance, wilson_interval
from ebn_core.ebn.policy import NetworkPolicy
from ebn_core.experiments import striker as exp
from ebn_core.experiments.behaviours import TEST_TEACHER_BASE
from ebn_core.experiments.trials import NOISE_SEED_STRIDE
from ebn_core.learning.learner import Learner
from ebn_core.learning.tree import TreePolicy
from ebn_core.skills.model import COMMAND, PointFilter
from ebn_core.skills.skill_file import load_skill
from ebn_core.worlds.striker.episode import record_striker_demonstrations, run_striker_episode
from ebn_core.worlds.striker.percepts import percept_names, striker_percepts
from ebn_core.worlds.striker.protocol import GOAL_CENTRE_M
from ebn_core.worlds.striker.scenarios import striker_situations
from ebn_core.worlds.striker.teacher import StrikerTeacher
from ebn_core.worlds.teacher import teacher_seed

PERIOD_S = 0.1  # one command per 0.1 s (PROTOCOL_STRIKER.md)
RAW_NAMES = ("ball.distance", "ball.bearing", "goal.distance", "goal.bearing")


def cached(cache: Path | None, key: str, make: Callable[[], Any]) -> Any:
    """``make()``, kept in ``cache`` (``docs/striker_ebn_try.py``'s cache, this script's prefix)."""
    from striker_ebn_try import cached as kept  # the script beside this one (sys.path[0])

    return kept(cache, key, make, prefix="noise")


def skill_variant(options: dict[str, str]) -> Any:
    """The shipped filtered striker skill (exp. 7's) with the filters the options say."""
    skill = load_skill("striker_filtered")
    if not options:
        return skill
    if "raw" in options:
        return dataclasses.replace(skill, filters=())
    motion = options.get("motion", COMMAND)
    period = PERIOD_S if motion == COMMAND else 0.0
    filters = tuple(
        PointFilter(
            name,
            f"{name}.distance",
            f"{name}.bearing",
            float(options[name]),
            motion,
            period,
            float(options.get(f"{name}_velocity", 0.0)),
        )
        for name in ("ball", "goal")
        if name in options
    )
    return dataclasses.replace(skill, filters=filters)


def fit(skill: Any, count: int, seed: int, cache: Path | None) -> Any:
    """The learner's fit (MDLP, 1 resource) on the first ``count`` demonstrations of ``seed``."""
    demonstrated = cached(
        cache, f"demonstrations {count} {seed} 1", lambda: record_striker_demonstrations(count, seed, 1)
    )
    columns = exp.Columns(percept_names(False), skill)
    training = [columns.demonstration(d) for d in demonstrated]
    return Learner(skill.goals, seed=seed, skill=skill, resources=1).fit(training)


class Teacher:
    """The scripted teacher on the situations, seeded per situation as ``ebn experiment`` does."""

    uses_exact_percepts = True
    uses_pose = True
    takes_tuples = True

    def __init__(self, seed: int) -> None:
        self.base = TEST_TEACHER_BASE + seed
        self.teacher: StrikerTeacher | None = None

    def reset(self, situation: Any) -> None:
        seed = teacher_seed(self.base, situation.index)
        self.teacher = StrikerTeacher(seed=seed, skill=situation.skill, resources=1)

    def __call__(self, percepts: Any, pose: Any = None) -> Any:
        assert self.teacher is not None
        return self.teacher(percepts, pose)


class Shown:
    """A policy wrapper that keeps the rows its policy was given (for ``--flips``)."""

    def __init__(self, policy: exp.ByName) -> None:
        self.policy = policy
        self.rows: list[Any] = []

    def reset(self, situation: Any = None) -> None:
        self.rows = []
        self.policy.reset(situation)

    def __call__(self, percepts: Any) -> Any:
        row = self.policy.columns.row(percepts)
        command = self.policy.policy(row)
        self.policy.columns.command(command)
        self.rows.append(row)
        return command


def exact_rows(episode: Any, skill: Any) -> np.ndarray:
    """The exact percepts of an episode's steps in the skill's columns (unfiltered), from its
    poses and the ball's ground truth."""
    raw = []
    for (x, y, heading), (bx, by) in zip(episode.poses, episode.balls, strict=True):
        cos, sin = math.cos(math.radians(heading)), math.sin(math.radians(heading))
        x, y = x / 1000.0, y / 1000.0

        def local(
            px: float, py: float, x: float = x, y: float = y, cos: float = cos, sin: float = sin
        ) -> Any:
            dx, dy = px - x, py - y
            return (cos * dx + sin * dy, cos * dy - sin * dx)

        raw.append(
            striker_percepts(local(bx / 1000.0, by / 1000.0), local(*GOAL_CENTRE_M), [], with_obstacles=False)
        )
    plain = exp.Columns(percept_names(False), dataclasses.replace(skill, filters=()))
    return np.array([plain.row(np.array(r)) for r in raw[:-1]])


_RUN: dict[str, Any] = {}


def _episode(task: tuple[int, float, Any]) -> tuple[bool, str, Any]:
    seed, noise, situation = task
    policy = _RUN["policies"][seed]
    episode = run_striker_episode(
        situation,
        policy,
        seed=seed * NOISE_SEED_STRIDE + situation.index,
        noise_ratio=noise or None,
        teacher_sees_noise=True,
        stop_when_settled=not _RUN["flips"],
    )
    extra: Any = None
    if _RUN["flips"] and isinstance(policy, Shown):
        result = _RUN["results"][seed]
        names = policy.policy.columns.names
        shown = np.array(policy.rows)
        exact = exact_rows(episode, _RUN["skills"][seed])
        bins = result.discretization
        differ = (bins.bins(shown, names) != bins.bins(exact, names)).sum(axis=0)
        turns = [c.turn for c in episode.commands if c.turn != 0]
        reversals = sum(1 for a, b in itertools.pairwise(turns) if a != b)
        extra = (dict(zip(names, differ.tolist(), strict=True)), len(episode.commands), reversals)
    if _RUN["render"]:
        extra = (extra, None if episode.succeeded else episode)
    return episode.succeeded, episode.outcome, extra


def main(argv: list[str]) -> None:
    parser = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    parser.add_argument("variants", nargs="+")
    parser.add_argument("--situations", default="train:800-899")
    parser.add_argument("--noise", default="0,0.1,0.15,0.2")
    parser.add_argument("--seeds", default="1,2,3")
    parser.add_argument("--demonstrations", type=int, default=240)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--cache", type=Path, default=None)
    parser.add_argument("--flips", action="store_true")
    parser.add_argument("--cost", action="store_true")
    parser.add_argument("--render", type=Path, default=None)
    parser.add_argument("--against", default=None)
    args = parser.parse_args(argv)
    chosen = []
    for part in args.situations.split(","):
        split, _, span = part.partition(":")
        first, _, last = span.partition("-")
        chosen += striker_situations(split, count=int(last) + 1, start=int(first))
    levels = [float(r) for r in args.noise.split(",")]
    seeds = [int(s) for s in args.seeds.split(",")]
    firsts: dict[float, list[bool]] = {}
    timed: list[tuple[str, Any]] = []
    for text in args.variants:
        kind, _, rest = text.partition(":")
        options = dict([*part.split("=", 1), ""][:2] for part in rest.split(",") if part)
        policies: dict[int, Any] = {}
        results: dict[int, Any] = {}
        skills: dict[int, Any] = {}
        label = text
        for seed in seeds:
            if kind == "teacher":
                policies[seed] = Teacher(seed)
                continue
            skill = skill_variant(options)
            key = f"fit {args.demonstrations} {seed} {skill.filters!r} {skill.document!r}"
            result = cached(args.cache, key, partial(fit, skill, args.demonstrations, seed, args.cache))
            columns = exp.Columns(percept_names(False), skill)
            skills[seed] = skill
            if kind == "tree":
                policy: Any = exp.ByName(TreePolicy(result.tree), columns, stateless=True)
            else:
                policy = exp.ByName(NetworkPolicy(result.network), columns)
                label = (
                    f"{text} ({len(result.network.modules)} modules, seed {seeds[0]})"
                    if seed == seeds[0]
                    else label
                )
            policies[seed] = Shown(policy) if args.flips else policy
            results[seed] = result
        _RUN.update(policies=policies, results=results, skills=skills, flips=args.flips, render=args.render)
        if args.cost:
            timed.append((label, policies[seeds[0]]))
            continue
        for noise in levels:
            tasks = [(seed, noise, situation) for seed in seeds for situation in chosen]
            if args.jobs <= 1:
                rows = [_episode(task) for task in tasks]
            else:
                with multiprocessing.get_context("fork").Pool(args.jobs) as pool:
                    rows = pool.map(_episode, tasks, chunksize=1)
            successes = [ok for ok, _, _ in rows]
            ok, n = sum(successes), len(rows)
            low, high = wilson_interval(ok, n)
            per_seed = [sum(successes[k * len(chosen) : (k + 1) * len(chosen)]) for k in range(len(seeds))]
            outcomes = dict(collections.Counter(outcome for _, outcome, _ in rows))
            line = (
                f"r={noise:g} {label}: {ok}/{n} = {100 * ok / n:.1f} % [{100 * low:.1f}-{100 * high:.1f}]"
                f" per seed {per_seed} {outcomes}"
            )
            if noise not in firsts:
                firsts[noise] = successes
                if args.against:
                    line += against(
                        args.against, noise, [(s, situation.index) for s, _, situation in tasks], successes
                    )
            else:
                only_this, only_first = paired_discordance(successes, firsts[noise])
                p = mcnemar_exact(only_this, only_first)
                line += f"; vs first: +{only_this} -{only_first}, McNemar p = {p:.3g}"
            print(line, flush=True)
            if args.render:
                failed = [extra[1] for _, _, extra in rows if extra[1] is not None][:2]
                rows = [(ok, outcome, extra[0]) for ok, outcome, extra in rows]
                for episode in failed:
                    render_failure(args.render, text, noise, episode)
            extras = [extra for _, _, extra in rows if extra is not None]
            if extras:
                steps = sum(e[1] for e in extras)
                differ: collections.Counter[str] = collections.Counter()
                for e in extras:
                    differ.update(e[0])
                shares = ", ".join(f"{name} {100 * count / steps:.1f} %" for name, count in differ.items())
                reversals = sum(e[2] for e in extras)
                print(
                    f"    steps whose interval differs from the exact percepts': {shares}; "
                    f"turn reversals {1000 * reversals / steps:.1f} per 1000 steps",
                    flush=True,
                )
    if timed:
        cost(timed, args.cache)


def against(spec: str, noise: float, keys: list[tuple[int, int]], successes: list[bool]) -> str:
    """McNemar of ``successes`` (per (seed, situation index)) against a results.csv variant."""
    import csv

    path, _, variant = spec.rpartition(":")
    found: dict[tuple[int, int], bool] = {}
    with open(path, newline="") as stream:
        for row in csv.DictReader(stream):
            if row["variant"] == variant and row["condition"] == f"noise {noise:g}":
                index = int(row["situation"].rsplit("-", 1)[1])
                found[(int(row["training_seed"]), index)] = row["success"] == "1"
    if not all(key in found for key in keys):
        return f"; {variant} of {path}: not every pair there"
    theirs = [found[key] for key in keys]
    only_this, only_that = paired_discordance(successes, theirs)
    p = mcnemar_exact(only_this, only_that)
    theirs_ok = f"{sum(theirs)}/{len(theirs)}"
    return f"; vs {variant} of {path} ({theirs_ok}): +{only_this} -{only_that}, McNemar p = {p:.3g}"


def render_failure(folder: Path, variant: str, noise: float, episode: Any) -> None:
    """One failed episode as a PNG named by the variant, the noise and the situation."""
    from ebn_core.analysis.render import render_demonstration

    turns = [c.turn for c in episode.commands if c.turn != 0]
    reversals = sum(1 for a, b in itertools.pairwise(turns) if a != b)
    walks = sum(1 for c in episode.commands if c.walk)
    name = (
        f"{variant.replace(':', '_').replace(',', '_').replace('=', '')}_r{noise:g}_{episode.situation.name}"
    )
    title = (
        f"{variant}, r = {noise:g}, {episode.situation.name}: {episode.outcome}; "
        f"{walks} walks, {reversals} turn reversals in {len(episode.commands)} steps"
    )
    path = render_demonstration(episode, folder / f"{name}.png", title=title)
    print(f"    {path}: {title}", flush=True)


def cost(timed: list[tuple[str, Any]], cache: Path | None) -> None:
    """CPU per decision of each policy on the same rows, interleaved over 5 rounds (median)."""
    import statistics
    import time

    recorded = cached(cache, "demonstrations 240 1 1", lambda: record_striker_demonstrations(240, 1, 1))
    rows = [np.array(row) for d in recorded[:10] for row in d.percepts]
    spent: dict[str, list[float]] = {label: [] for label, _ in timed}
    for _ in range(5):
        for label, policy in timed:
            policy.reset()
            start = time.process_time()
            for row in rows:
                policy(row)
            spent[label].append((time.process_time() - start) / len(rows) * 1e6)
    for label, values in spent.items():
        print(f"{label}: {statistics.median(values):.1f} us CPU per decision ({len(rows)} rows, 5 rounds)")
    # the shipped skill's filters alone: one step's apply and the command after it
    from ebn_core.skills.filters import PerceptFilters
    from ebn_core.worlds.actions import Command

    state = PerceptFilters(load_skill("striker_filtered"), RAW_NAMES)
    plain = [row.tolist() for row in rows]
    walk = Command(walk=True).actions
    alone = []
    for _ in range(5):
        state.reset()
        start = time.process_time()
        for values in plain:
            state.apply(list(values))
            state.commanded(walk)
        alone.append((time.process_time() - start) / len(plain) * 1e6)
    print(f"the shipped filters alone (apply + commanded): {statistics.median(alone):.1f} us CPU per step")


if __name__ == "__main__":
    main(sys.argv[1:])
