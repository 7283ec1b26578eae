"""Experiment 6's variants on paired situations (docs/striker.md, "Experiment 6").

Usage: python docs/striker_exp6_try.py [options] VARIANT [VARIANT ...]

  --split train|test    the situations (default train: the exp6 training-split situations, which no
                        demonstration starts from, are the validation set; test is the test set)
  --count N             situations 0 .. N-1 per obstacle count (default 40)
  --start K             first situation (default 0)
  --obstacles 3,5       the counts (default both)
  --resources 1|2       of every variant (default 1)
  --seed S              the training seed (default 1: demonstrations, fits, the teacher's seeds)
  --demonstrations N    striker demonstrations (default 240; the avoidance skill: 400, as exp6)
  --avoid               run instead the avoidance network alone (and the teacher) on the avoidance
                        skill's own situations (striker_avoid: one obstacle ahead, 40 steps)
  --render DIR          draw failed episodes there (ebn render's picture; --render-count per failure
                        class and variant, default 2); each line also counts the failures by class
                        (ebn report's taxonomy: timeout stuck, collision, ...)
  --cache DIR           keep the recorded demonstrations, the fits and each variant's outcomes there
                        (pickles, keyed by the goals and skill files', the model's, the tuning
                        files' text and the situations), for runs one after the other

A variant is ``alone`` (the striker network), ``teacher`` (both rules, avoidance first) or
``combined[:option,...]`` (``ebn combine`` of the striker's and the avoidance skill's networks as
``ebn experiment exp6`` builds it: the striker first, --tuning exp6 with one resource, exp6_2 with
two). Options undo or change one step at a time: ``order=avoid`` (as before: the avoidance
network first, so the combination runs with its Pi, the paper's, and without the tuning),
``relevance=gap`` (the avoidance goal relevant with the gap alone, as before), ``beta=0.5`` (or
any parameter of Pi), ``striker_relevance=LITERAL;LITERAL`` (a relevance condition for each of
the striker's goals; ``striker_relevance=`` none, as before exp6_2.yaml),
``avoid_relevance=LITERAL;...`` (the avoidance goal's: ``avoid_relevance=obstacle_within_gap;
obstacle_ahead`` is its goals file's, without exp6.yaml's obstacle_at_hand),
``importance=GOAL:VALUE;...`` (the goals' static importance), ``tuning=FILE`` (a further tuning
file, as ``ebn combine --tuning``: goal propositions, relevance, Pi, ``resources: first``),
``avoid_goals=FILE`` (the avoidance skill learned with another goals file: its split percepts, goal,
relevance), ``avoid_gap=MM`` (the avoidance goal relevant below that gap, fading out over 30 mm
more: ``avoid_gap=200`` is the teacher's distance, the goals file's before it became 50),
``avoid_resources=2`` (the avoidance skill learned from the teacher walking round; with
``--resources 1`` its modules then take the striker's resource, legs: ``resources: first``).
Every variant runs on the same situations (training seed --seed, noise seeds 100000 + index, as ebn
experiment does); each line gives the success with its Wilson interval, the failures, and the
paired McNemar test against the first variant; a variant run (not read from --cache) also prints its
CPU time per decision.
"""

import argparse
import collections
import dataclasses
import hashlib
import math
import pickle
import time
from collections.abc import Callable
from importlib import resources
from pathlib import Path
from typing import Any

from ebn_core.analysis.render import render_demonstration
from ebn_core.analysis.statistics import mcnemar_exact, paired_discordance, wilson_interval
from ebn_core.ebn.combine import CombineError, combine_networks, tune_network
from ebn_core.ebn.goals import load_goals
from ebn_core.ebn.network import Literal, Network, Trapezoid
from ebn_core.ebn.policy import NetworkPolicy
from ebn_core.experiments import striker as exp
from ebn_core.experiments.failures import classify_failure
from ebn_core.experiments.trials import TimedPolicy
from ebn_core.io.yaml_files import read_yaml
from ebn_core.learning.learner import LearnResult
from ebn_core.worlds.actions import Command
from ebn_core.worlds.striker.episode import run_striker_episode
from ebn_core.worlds.striker.percepts import percept_names
from ebn_core.worlds.striker.scenarios import avoid_situation, striker_situations
from ebn_core.worlds.striker.teacher import StrikerTeacher
from ebn_core.worlds.teacher import teacher_seed

STRIKER_GOALS = ("score", "lined_up", "facing_ball", "at_p")
parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("variants", nargs="*")
parser.add_argument("--split", default="train", choices=("train", "test"))
parser.add_argument("--count", type=int, default=40)
parser.add_argument("--start", type=int, default=0)
parser.add_argument("--obstacles", default="3,5")
parser.add_argument("--resources", type=int, default=1, choices=(1, 2))
parser.add_argument("--demonstrations", type=int, default=240)
parser.add_argument("--avoid", action="store_true")
parser.add_argument("--cache", type=Path)
parser.add_argument("--seed", type=int, default=1)
parser.add_argument("--render", type=Path, metavar="DIR")
parser.add_argument("--render-count", type=int, default=2)
args = parser.parse_args()
data = resources.files("ebn_core") / "data"
version = hashlib.sha256(
    b"".join(
        (data / f).read_bytes()
        for f in (
            "goals/striker.yaml",
            "goals/striker_avoid.yaml",
            "skills/striker_avoid.yaml",
            "skills/striker.yaml",
            "striker/field.xml",
        )
    )
).hexdigest()[:12]


model = hashlib.sha256((data / "striker" / "field.xml").read_bytes()).hexdigest()[:12]  # the teacher's


def fit(
    skill_name: str,
    count: int,
    resources: int | None = None,
    goals: str | None = None,
    gap: float | None = None,
) -> LearnResult:
    """The network learned as ebn experiment exp6 learns it (cached in --cache); ``goals``: another
    goals file for the skill (its split percepts, goals, relevance); ``gap``: the avoidance goal
    relevant below this gap (mm; fading out over 30 mm more) instead of the goals file's."""
    resources = args.resources if resources is None else resources
    tag = version
    if goals is not None or gap is not None:
        target = exp.skill(skill_name)
        goal_set = target.goals if goals is None else load_goals(goals, percept_names=target.percept_names)
        tag += "-" + hashlib.sha256(Path(goals).read_bytes()).hexdigest()[:8] if goals else ""
        if gap is not None:
            tag += f"-gap{gap:g}"
            close = Trapezoid("obstacle.distance", -math.inf, -math.inf, gap, gap + 30.0)
            goal_set = dataclasses.replace(
                goal_set,
                propositions=tuple(
                    dataclasses.replace(p, membership=close) if p.name == "obstacle_within_gap" else p
                    for p in goal_set.propositions
                ),
            )
        exp.use_skill(skill_name, dataclasses.replace(target, goals=goal_set))
    seed = args.seed
    tag += "" if seed == 1 else f"-seed{seed}"
    path = args.cache / f"fit-{skill_name}-{count}-{resources}-{tag}.pkl" if args.cache else None
    if path is not None and path.exists():
        found = pickle.loads(path.read_bytes())
        exp.use_skill(skill_name, None)
        return found
    stem = f"demos-{skill_name}-{count}-{resources}-{model}" + ("" if seed == 1 else f"-seed{seed}")
    recorded = args.cache / f"{stem}.pkl" if args.cache else None
    if recorded is not None and recorded.exists():
        loaded = pickle.loads(recorded.read_bytes())
        chunk = (exp.recorded_as(skill_name), seed, resources, 0, len(loaded))
        exp.install_recordings([(chunk, loaded)])
    result = exp.learn_fit(skill_name, "tree", "mdlp", resources, count, seed)[0]
    exp.use_skill(skill_name, None)  # the shipped skill again
    if path is not None and recorded is not None:
        args.cache.mkdir(parents=True, exist_ok=True)
        recorded.write_bytes(pickle.dumps(exp.demonstrations(skill_name, count, seed, resources)))
        path.write_bytes(pickle.dumps(result))
    return result


def relevance(network: Network, names: tuple[str, ...], literals: list[str]) -> Network:
    goals = tuple(
        dataclasses.replace(goal, relevance=tuple(Literal.parse(text) for text in literals))
        if goal.name in names
        else goal
        for goal in network.goals
    )
    return dataclasses.replace(network, goals=goals)


def behaviour(text: str) -> exp.ByName | None:
    name, _, rest = text.partition(":")
    options = dict(part.split("=", 1) for part in rest.split(",") if part)
    if name == "teacher":
        return None
    striker_network = fit("striker", args.demonstrations).network
    if name == "alone":
        return exp.ByName(
            NetworkPolicy(striker_network), exp.Columns(percept_names(True), exp.skill("striker"))
        )
    assert name == "combined", f"unknown variant {text!r}"
    avoid_resources = int(options.pop("avoid_resources", args.resources))
    gap = float(options.pop("avoid_gap")) if "avoid_gap" in options else None
    avoid_network = fit(exp.AVOID_SKILL, 400, avoid_resources, options.pop("avoid_goals", None), gap).network
    if options.pop("relevance", None) == "gap":
        avoid_network = relevance(avoid_network, ("avoid_obstacle",), ["obstacle_within_gap"])
    if options.pop("order", None) == "avoid":  # as before: the avoidance network's Pi, no tuning
        joined = combine_networks(avoid_network, striker_network, importance=exp.COMBINED_IMPORTANCE)
        network = dataclasses.replace(joined, percept_names=exp.skill(exp.AVOID_SKILL).percept_names)
    else:
        network = exp.combined_network(striker_network, avoid_network)
        if avoid_resources != args.resources:  # one robot: the striker's resources (legs)
            network = tune_network(network, {"resources": "first"}, "avoid_resources")
    if "striker_relevance" in options:
        literals = [text for text in options.pop("striker_relevance").split(";") if text]
        network = relevance(network, STRIKER_GOALS, literals)
    if "avoid_relevance" in options:
        literals = [text for text in options.pop("avoid_relevance").split(";") if text]
        network = relevance(network, ("avoid_obstacle",), literals)
    if "importance" in options:
        values = dict(item.split(":") for item in options.pop("importance").split(";"))
        goals = tuple(
            dataclasses.replace(goal, importance=float(values.get(goal.name, goal.importance)))
            for goal in network.goals
        )
        network = dataclasses.replace(network, goals=goals)
    if "tuning" in options:  # a further tuning file (propositions, relevance, Pi), as ebn combine --tuning
        path = options.pop("tuning")
        network = tune_network(network, read_yaml(path, CombineError), path)
    # Pi's names as given on the command line: replace() refuses one that Parameters does not have
    pi: dict[str, Any] = {key: float(value) for key, value in options.items()}
    network = dataclasses.replace(network, parameters=dataclasses.replace(network.parameters, **pi))
    return exp.combined_policy(network, percept_names(True))


def run(text: str, situations: list) -> list[str]:
    """Each situation's outcome; a failure's class (ebn report's taxonomy) after a colon (cached in
    --cache by the variant, its files' text and the situations, unless --render)."""
    files = b"".join(
        Path(part.split("=", 1)[1]).read_bytes()
        for part in text.partition(":")[2].split(",")
        if part.startswith(("tuning=", "avoid_goals="))
    )
    first = situations[0]
    where = f"{args.split}-{first.index}-{len(situations)}-{len(first.obstacles)}-{args.resources}"
    where += "" if args.seed == 1 else f"-seed{args.seed}"
    files += (data / "combine" / f"{exp.COMBINED_TUNING[args.resources]}.yaml").read_bytes()
    key = hashlib.sha256(text.encode() + files + where.encode() + version.encode()).hexdigest()[:16]
    stored = args.cache / f"outcomes-{key}.pkl" if args.cache and args.render is None else None
    if stored is not None and stored.exists():
        found: list[str] = pickle.loads(stored.read_bytes())
        return found
    outcomes = _run(text, situations)
    if stored is not None:
        stored.write_bytes(pickle.dumps(outcomes))
    return outcomes


def _run(text: str, situations: list) -> list[str]:
    made = behaviour(text)
    policy = None if made is None else TimedPolicy(made, time.process_time_ns)
    outcomes = []
    drawn: collections.Counter[str] = collections.Counter()
    for situation in situations:
        acting: Callable[..., Command]
        if policy is None:
            teacher_of = teacher_seed(exp.TEST_TEACHER_BASE + args.seed, situation.index)
            acting = StrikerTeacher(seed=teacher_of, skill=situation.skill, resources=args.resources)
        else:
            acting = policy
        episode = run_striker_episode(
            situation,
            acting,
            seed=100_000 + situation.index,
            resources=args.resources,
            teacher_sees_noise=True,
            stop_when_settled=True,
        )
        if episode.outcome == "success":
            outcomes.append("success")
            continue
        kind = classify_failure(episode)
        outcomes.append(f"{episode.outcome}:{kind}")
        if args.render is not None and drawn[kind] < args.render_count:
            drawn[kind] += 1
            label = text.replace(":", "_").replace("/", "_")
            name = f"{label}-{len(situation.obstacles)}obst-{situation.index}"
            title = f"{text}, {situation.split} {situation.index}: {kind}"
            render_demonstration(episode, args.render / f"{name}.png", title=title)
    if policy is not None and policy.calls:
        print(f"  ({text}: {policy.nanoseconds / policy.calls / 1000:.0f} us CPU per decision)", flush=True)
    return outcomes


def avoid_check() -> None:
    """The avoidance network on its own skill's situations: success = the obstacle more than 60 deg
    off the heading or its gap above 1.0 m within 40 steps, without touching it."""
    network = fit(exp.AVOID_SKILL, 400).network
    policy = exp.ByName(NetworkPolicy(network), exp.Columns(percept_names(True), exp.skill(exp.AVOID_SKILL)))
    first: list[bool] | None = None
    for name in ("network", "teacher"):
        outcomes = []
        for index in range(args.start, args.start + args.count):
            situation = avoid_situation(args.split, index)
            acting: Callable[..., Command] = policy
            if name == "teacher":
                seed = teacher_seed(exp.TEST_TEACHER_BASE + args.seed, index)
                acting = StrikerTeacher(seed=seed, skill=situation.skill, resources=args.resources)
            episode = run_striker_episode(situation, acting, seed=100_000 + index, resources=args.resources)
            outcomes.append(episode.outcome)
        successes = [outcome == "success" for outcome in outcomes]
        line = f"striker_avoid, {args.resources} resource(s), {name}: {sum(successes)}/{len(successes)}"
        line += f" {dict(collections.Counter(outcomes))}"
        if first is None:
            first = successes
        else:
            only_this, only_first = paired_discordance(successes, first)
            line += f"; vs the network: +{only_this} -{only_first}"
        print(line, flush=True)
    for module in network.modules:
        precondition = ", ".join(str(literal.proposition) for literal in module.precondition)
        print(f"  {module.name}: {precondition} -> {module.action}")


if args.avoid:
    avoid_check()
    raise SystemExit(0)
for count in (int(c) for c in args.obstacles.split(",")):
    situations = striker_situations(
        args.split, count=args.start + args.count, obstacles=count, start=args.start
    )
    first: list[bool] | None = None
    for text in args.variants:
        outcomes = run(text, situations)
        successes = [outcome == "success" for outcome in outcomes]
        ok, n = sum(successes), len(successes)
        outcomes = [outcome.partition(":")[2] or outcome for outcome in outcomes]  # by class
        low, high = wilson_interval(ok, n)
        failures = dict(collections.Counter(o for o in outcomes if o != "success"))
        line = (
            f"{count} obstacles, {args.resources} resource(s), {text}: {ok}/{n} = {100 * ok / n:.1f} % "
            f"[{100 * low:.1f}-{100 * high:.1f}] {failures}"
        )
        if first is None:
            first = successes
        else:
            only_this, only_first = paired_discordance(successes, first)
            p = mcnemar_exact(only_this, only_first)
            line += f"; vs first: +{only_this} -{only_first}, McNemar p = {p:.3g}"
        print(line, flush=True)
