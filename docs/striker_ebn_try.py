"""The striker's EBN beside its tree and the teacher on paired situations (docs/striker.md, "The EBN").

Usage:
    python docs/striker_ebn_try.py [options] VARIANT [VARIANT ...]

A variant is ``goals[:name=value,...]``: a goals file (a path, or a shipped name such as
``striker``) and overrides of Pi (``delta=0.1,theta=0.2,beta=0.8``), of the learner
(``overlap=0.5``, ``effect_threshold=0.5``, ``min_effect_probability=0.1``,
``leaf_action_share=0.1``), ``skill=PATH`` (another skill file than the shipped ``striker``) or
``resources=2``. ``tree`` runs the decision tree of the network variant before it; ``teacher``
runs the scripted teacher (seeded as ``ebn experiment`` seeds it on test situations: base
10000 + the training seed, then the situation; it follows its rules on the noisy percepts).

Options:
    --demonstrations N   training demonstrations (default 240: experiment 5's headline size)
    --seed S             the training seed (default 1): the teacher's demonstrations, the learner
    --seeds S,S,...      several training seeds (each its own demonstrations and network): every
                         variant on each, the success pooled over them and per seed, McNemar on
                         the pooled pairs (seed, situation), as ``ebn experiment`` pools them
    --failures N         print the first N failures of each variant (per seed): the situation,
                         the failure class, the last step's percepts (the skill's, derived ones
                         too) and the commands of the last 100 steps (W walk, L/R turn, - none)
    --render DIR         draw every failed episode there (``ebn render``'s picture), named by the
                         variant's place, the seed and the situation
    --situations SETS    comma-separated ``split:first-last`` ranges (default ``test:0-99``);
                         ``train:800-999`` are training situations no demonstration up to 800
                         comes from: the validation set the settings were chosen on
    --noise R            percept noise ratio (default 0); noise seeds as ``ebn experiment``
                         (100000 * seed + the situation's index)
    --jobs J             worker processes (default 2)
    --cache DIR          keep the recorded demonstrations and the fits there (keyed by the model
                         file's hash, the seed, resources and count; a fit also by its goals and
                         skill files' text and options), so that the next run reads them

Each line gives the success with its Wilson interval and outcomes, then the paired exact McNemar
test against the first variant (the same situations, the same noise).

Example (docs/striker.md, "Three seeds on validation situations: the ball beside the path"):

    python docs/striker_ebn_try.py --seeds 1,2,3 --situations train:800-999 --cache /tmp/striker_demos \
        striker striker:skill=striker_pre_offset.yaml
"""

from __future__ import annotations

import argparse
import collections
import dataclasses
import hashlib
import multiprocessing
import pickle
import sys
from collections.abc import Callable
from functools import partial
from pathlib import Path
from typing import Any

from ebn_core.analysis.render import render_demonstration
from ebn_core.analysis.statistics import mcnemar_exact, paired_discordance, wilson_interval
from ebn_core.ebn.goals import load_goals
from ebn_core.ebn.policy import NetworkPolicy
from ebn_core.experiments import striker as exp
from ebn_core.experiments.behaviours import TEST_TEACHER_BASE
from ebn_core.experiments.failures import classify_failure
from ebn_core.experiments.trials import NOISE_SEED_STRIDE
from ebn_core.learning.learner import Learner
from ebn_core.learning.tree import TreePolicy
from ebn_core.skills.skill_file import load_skill
from ebn_core.worlds.striker.episode import record_striker_demonstrations, run_striker_episode
from ebn_core.worlds.striker.model import default_model_path
from ebn_core.worlds.striker.percepts import percept_names
from ebn_core.worlds.striker.scenarios import striker_situations
from ebn_core.worlds.striker.teacher import StrikerTeacher
from ebn_core.worlds.teacher import teacher_seed

LEARNER_OPTIONS = ("overlap", "effect_threshold", "min_effect_probability", "leaf_action_share")


def cached(cache: Path | None, key: str, make: Callable[[], Any], prefix: str = "striker") -> Any:
    """``make()``, kept in ``cache`` under a name hashed from ``key`` and the model file (the
    docs scripts beside this one keep theirs so too, under their own ``prefix``)."""
    if cache is None:
        return make()
    model = default_model_path().read_bytes()
    path = cache / f"{prefix}_{hashlib.sha256(model + key.encode()).hexdigest()[:16]}.pickle"
    if path.exists():
        with path.open("rb") as stream:
            return pickle.load(stream)
    found = make()
    cache.mkdir(parents=True, exist_ok=True)
    with path.open("wb") as stream:
        pickle.dump(found, stream)
    return found


def demonstrations(count: int, seed: int, resources: int, cache: Path | None) -> list[Any]:
    """The teacher's first ``count`` training demonstrations (read from / written to ``cache``)."""
    key = f"demonstrations {count} {seed} {resources}"
    found: list[Any] = cached(cache, key, lambda: record_striker_demonstrations(count, seed, resources))
    return found


def fit(
    args: argparse.Namespace, goals: Any, skill: Any, columns: Any, resources: int, options: dict[str, Any]
) -> Any:
    """The learner's fit on the training demonstrations (the skill's columns); ``options``: the
    learner's keyword arguments as named on the command line (the Learner refuses unknown ones)."""
    demonstrated = demonstrations(args.demonstrations, args.seed, resources, args.cache)
    training = [columns.demonstration(d) for d in demonstrated]
    return Learner(goals, seed=args.seed, skill=skill, resources=resources, **options).fit(training)


def situations(sets: str) -> list[Any]:
    """The situations of ``split:first-last,...``."""
    found = []
    for part in sets.split(","):
        split, _, span = part.partition(":")
        first, _, last = span.partition("-")
        found += striker_situations(split, count=int(last) + 1, start=int(first))
    return found


class Teacher:
    """The scripted teacher on test situations, seeded per situation as ``ebn experiment`` does."""

    uses_exact_percepts = True
    uses_pose = True
    takes_tuples = True

    def __init__(self, seed: int, resources: int) -> None:
        self.base, self.resources = TEST_TEACHER_BASE + seed, resources
        self.teacher: StrikerTeacher | None = None

    def reset(self, situation: Any) -> None:
        seed = teacher_seed(self.base, situation.index)
        self.teacher = StrikerTeacher(seed=seed, skill=situation.skill, resources=self.resources)

    def __call__(self, percepts: Any, pose: Any = None) -> Any:
        assert self.teacher is not None
        return self.teacher(percepts, pose)


_RUN: dict[str, Any] = {}
Row = tuple[bool, str, int, str]  # success, outcome, steps, a failure's description ("" else)


def _command_letter(command: Any) -> str:
    return ("W" if command.walk else "") + {1: "L", -1: "R", 0: ""}[command.turn] or "-"


def _describe(episode: Any) -> str:
    """A failed episode: its class, the last step's percepts (the policy's columns), the commands."""
    columns = getattr(_RUN["policy"], "columns", None)
    last = episode.percepts[-1]
    if columns is not None:
        values = zip(columns.names, columns.row(last), strict=True)
    else:
        values = zip(episode.percept_names, last, strict=True)
    state = " ".join(f"{name}={value:.0f}" for name, value in values)
    letters = collections.Counter(_command_letter(c) for c in episode.commands[-100:])
    return f"{classify_failure(episode)}: {state}; last 100 commands {dict(sorted(letters.items()))}"


def _episode(situation: Any) -> Row:
    episode = run_striker_episode(
        situation,
        _RUN["policy"],
        seed=_RUN["seed"] * NOISE_SEED_STRIDE + situation.index,
        noise_ratio=_RUN["noise"],
        resources=_RUN["resources"],
        teacher_sees_noise=True,
        stop_when_settled=True,
    )
    described = "" if episode.succeeded or not _RUN["failures"] else _describe(episode)
    if not episode.succeeded and _RUN["render"] is not None:
        name = f"{_RUN['variant']}_seed{_RUN['seed']}_{situation.split}{situation.index}.png"
        title = f"{_RUN['label']}, seed {_RUN['seed']}: {classify_failure(episode)}"
        render_demonstration(episode, _RUN["render"] / name, title=title)
    return episode.succeeded, episode.outcome, len(episode.commands), described


def run(policy: Any, chosen: list[Any], args: argparse.Namespace, resources: int) -> list[Row]:
    """Every situation's (success, outcome, steps, failure), in order, on ``args.jobs`` forked workers."""
    _RUN.update(
        policy=policy, seed=args.seed, noise=args.noise or None, resources=resources, failures=args.failures
    )
    if args.render is not None:
        args.render.mkdir(parents=True, exist_ok=True)
    if args.jobs <= 1:
        return [_episode(situation) for situation in chosen]
    with multiprocessing.get_context("fork").Pool(args.jobs) as pool:
        return pool.map(_episode, chosen, chunksize=1)


def policy_of(text: str, args: argparse.Namespace, learned: Any) -> tuple[Any, Any, str, int]:
    """The behaviour a variant names (for ``args.seed``): (policy, learned, its label, resources)."""
    name, _, rest = text.partition(":")
    overrides = dict(part.split("=", 1) for part in rest.split(",") if part)
    resources = int(overrides.pop("resources", 1))
    if name == "teacher":
        return Teacher(args.seed, resources), learned, text, resources
    if name == "tree":
        assert learned is not None, "tree needs a network variant before it"
        return exp.ByName(TreePolicy(learned[0].tree), learned[1], stateless=True), learned, text, resources
    skill = load_skill(overrides.pop("skill", "striker"))
    columns = exp.Columns(percept_names(False), skill)
    goals = load_goals(name, percept_names=skill.percept_names)
    options = {k: float(v) for k, v in overrides.items() if k in LEARNER_OPTIONS}
    key = f"fit {args.demonstrations} {args.seed} {resources} {goals!r} {skill.document!r} {options}"
    result = cached(args.cache, key, partial(fit, args, goals, skill, columns, resources, options))
    pi = {k: float(v) for k, v in overrides.items() if k not in LEARNER_OPTIONS}
    network = result.network
    network = dataclasses.replace(network, parameters=dataclasses.replace(network.parameters, **pi))
    label = f"{text} ({len(network.modules)} modules)"
    return exp.ByName(NetworkPolicy(network), columns), (result, columns), label, resources


def main(argv: list[str]) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("variants", nargs="+")
    parser.add_argument("--demonstrations", type=int, default=240)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--seeds", default=None)
    parser.add_argument("--situations", default="test:0-99")
    parser.add_argument("--noise", type=float, default=0.0)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--cache", type=Path, default=None)
    parser.add_argument("--failures", type=int, default=0)
    parser.add_argument("--render", type=Path, default=None)
    args = parser.parse_args(argv)
    seeds = [int(s) for s in args.seeds.split(",")] if args.seeds else [args.seed]
    chosen = situations(args.situations)
    first: list[bool] | None = None
    learned: dict[int, Any] = {}
    _RUN["render"] = args.render
    for place, text in enumerate(args.variants):
        _RUN.update(variant=place, label=text)
        successes: list[bool] = []
        outcomes: collections.Counter[str] = collections.Counter()
        per_seed, labels, failed = [], [], []
        for seed in seeds:
            args.seed = seed
            policy, learned[seed], label, resources = policy_of(text, args, learned.get(seed))
            labels.append(label)
            rows = run(policy, chosen, args, resources)
            successes += [ok for ok, _, _, _ in rows]
            outcomes.update(outcome for _, outcome, _, _ in rows)
            per_seed.append(f"seed {seed}: {sum(ok for ok, _, _, _ in rows)}")
            failed += [
                f"  seed {seed}, {situation.split} {situation.index}: {described}"
                for situation, (_, _, _, described) in zip(chosen, rows, strict=True)
                if described
            ][: args.failures]
        ok, n = sum(successes), len(successes)
        low, high = wilson_interval(ok, n)
        line = f"{labels[0]}: {ok}/{n} = {100 * ok / n:.1f} % [{100 * low:.1f}-{100 * high:.1f}]"
        line += f" {dict(outcomes)}"
        if len(seeds) > 1:
            modules = [label.rpartition("(")[2].rstrip(")") for label in labels if label.endswith("modules)")]
            line += f" ({'; '.join([', '.join(per_seed), *([', '.join(modules)] if modules else [])])})"
        if first is None:
            first = successes
        else:
            only_this, only_first = paired_discordance(successes, first)
            p = mcnemar_exact(only_this, only_first)
            line += f"; vs first: +{only_this} -{only_first}, McNemar p = {p:.3g}"
        print(line, flush=True)
        for failure in failed:
            print(failure, flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
