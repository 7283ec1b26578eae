"""``ebn learn``: recorded demonstrations (bags) -> a network file (and the decision tree).

Exit status: 0 learned from every input, 1 error (nothing written), 2 bad input (an option, the
skill or the goals file: nothing written), 3 learned but some inputs were skipped (each named with
its reason).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from dataclasses import replace
from pathlib import Path
from typing import IO, Any

from ebn_core.ebn.goals import GoalsError, load_goals, resolve_goals_path
from ebn_core.io.bag_folders import Progress, load_demonstrations
from ebn_core.learning.corrections import DEFAULT_CORRECTION_WEIGHT, CorrectionError, Folded, fold_corrections
from ebn_core.learning.discretize import DiscretizationError
from ebn_core.learning.effects import DEFAULT_THRESHOLD
from ebn_core.learning.fuzzy import DEFAULT_OVERLAP, FuzzyError
from ebn_core.learning.learner import METHODS, TREE, Learner, LearnError, LearnResult
from ebn_core.learning.reaction import AUTO, MAX_STEPS, Reaction, ReactionError, parse_reaction, rate_problem
from ebn_core.skills.bag_source import demonstration_reader
from ebn_core.skills.model import Skill, SkillError
from ebn_core.skills.paper import paper_skill
from ebn_core.skills.skill_file import load_skill, packaged_skills
from ebn_core.worlds.demonstration import SKILLS

EXIT_SKIPPED = 3
EXIT_BAD_INPUT = 2


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``ebn learn``."""
    parser.add_argument(
        "bags", nargs="+", metavar="BAGS", help="bag directories, .mcap files, folders of bags or globs"
    )
    parser.add_argument(
        "--goals",
        help="goals file, or a shipped name: go_to_ball, avoid_obstacle (default: the --skill file's goals)",
    )
    parser.add_argument(
        "--discretization",
        default="mdlp",
        help="'mdlp' (Fayyad-Irani, default), 'expert' or a discretization file",
    )
    parser.add_argument(
        "--method", choices=METHODS, default=TREE, help="tree (default) or trivial (paper section 3)"
    )
    parser.add_argument(
        "--resources", type=int, choices=(1, 2), default=1, help="1: legs; 2: translation + rotation"
    )
    parser.add_argument(
        "--overlap",
        type=float,
        default=DEFAULT_OVERLAP,
        help=f"soft-edge width, a fraction of the narrower neighbouring interval (default {DEFAULT_OVERLAP})",
    )
    parser.add_argument(
        "--effect-threshold",
        type=float,
        default=DEFAULT_THRESHOLD,
        help=f"truth change that counts as an effect, in [0, 1) (default {DEFAULT_THRESHOLD})",
    )
    parser.add_argument("--seed", type=int, default=0, help="seed of the tree's cross-validation (default 0)")
    parser.add_argument(
        "--skill",
        default=None,
        help=(
            f"a skill file (or a shipped skill: {', '.join(packaged_skills())}): read the percepts from the"
            " recorded messages with its extractors, learn its goals, record it in the network; only"
            " demonstrations of that skill are used (default: the goals' skill; 'any': all, no skill file)"
        ),
    )
    parser.add_argument(
        "--correction-weight",
        type=int,
        default=DEFAULT_CORRECTION_WEIGHT,
        metavar="W",
        help=(
            "how many times each corrected step counts (correction bags, recorded while the network "
            f"drove); 0 leaves corrections out (default {DEFAULT_CORRECTION_WEIGHT})"
        ),
    )
    parser.add_argument(
        "--reaction",
        default=AUTO,
        metavar="auto|STEPS|SECONDS",
        help=(
            "how late the teacher answers what they saw: 'auto' (default) estimates it from the "
            "demonstrations, per demonstration; STEPS (0: each command paired with its own step, as "
            "recorded) or SECONDS (0.3s) gives it. The decision is learned from the percepts the "
            "teacher saw, the effects from what the robot did"
        ),
    )
    parser.add_argument(
        "--rate",
        type=float,
        default=None,
        metavar="HZ",
        help=(
            "the rate the demonstrations were given at, for --reaction SECONDS and the seconds "
            "reported (default: the bags' rate_hz, else the skill's, else 5 Hz: the quickstart's)"
        ),
    )
    parser.add_argument("-o", "--output", required=True, metavar="NET.yaml", help="the network file to write")
    parser.add_argument("--tree-out", metavar="TREE.json", help="also write the decision tree (method tree)")
    parser.add_argument("--force", action="store_true", help="overwrite existing output files")
    parser.add_argument("--json", action="store_true", help="print the report as JSON")
    parser.add_argument("--quiet", action="store_true", help="no progress line while reading the bags")


def reading_progress(stream: IO[str], *, quiet: bool = False) -> Progress | None:
    """A progress line for reading bags on a terminal (rewritten at most 10 times a second, then
    cleared); None on a pipe or file, whose readers want the report only."""
    if quiet or not stream.isatty():
        return None
    shown = [0.0]

    def show(done: int, total: int) -> None:
        now = time.monotonic()
        if done == total:
            stream.write("\r\033[K")
        elif now - shown[0] >= 0.1:
            shown[0] = now
            stream.write(f"\r\033[Kreading bags: {done:,} of {total:,}")
        else:
            return
        stream.flush()

    return show


def _fail(message: str) -> int:
    print(f"ebn learn: {message}", file=sys.stderr)
    return 1


def _skill(args: argparse.Namespace, skill_file: Skill | None) -> str | None:
    """The demonstrations' skill to keep (None: all)."""
    if args.skill == "any":
        return None
    if skill_file is not None:
        return skill_file.name if skill_file.name in SKILLS else None
    stem = resolve_goals_path(args.goals).stem
    return stem if stem in SKILLS else None


def report(
    result: LearnResult, skipped: list[tuple[str, str]], read_seconds: float, folded: Folded | None = None
) -> dict[str, Any]:
    """The learn report as plain data (what ``--json`` prints).

    With ``folded``, demonstrations and corrections are counted apart (the learner's own counts
    are of training records: each correction's stretches, ``weight`` times).
    """
    stats = result.stats
    times = {"read": read_seconds, **result.times}
    kept_apart = (
        {
            "demonstrations": folded.demonstrations,
            "demonstration_steps": folded.demonstration_steps,
            "corrections": folded.corrections,
            "corrected_steps": folded.corrected_steps,
            "correction_weight": folded.weight,
        }
        if folded is not None
        else {"demonstrations": stats["demonstrations"]}
    )
    return {
        **kept_apart,
        "steps": stats["steps"],
        "idle_steps": stats["idle_steps"],
        "pairs": stats["pairs"],
        "actions": stats["actions"],
        "skipped": [{"path": path, "reason": reason} for path, reason in skipped],
        "discretization": result.discretization.method,
        "propositions": stats["propositions"],
        "unsplit_percepts": stats["unsplit_percepts"],
        "network_propositions": stats["network_propositions"],
        "modules": stats["modules"],
        "modules_by_action": stats["modules_by_action"],
        "links": stats["links"],
        "trees": stats["trees"],
        "reaction": _reaction_report(stats["reaction"]),
        "times_s": {stage: round(seconds, 4) for stage, seconds in times.items()},
        "total_s": round(sum(times.values()), 4),
    }


def _reaction_report(reaction: Reaction) -> dict[str, Any]:
    """The reaction as ``--json`` prints it: the network file's entry, its line and its warnings."""
    return {
        **reaction.to_source(),
        "per_demonstration_steps": list(reaction.steps),
        "line": reaction.summary(),
        "warnings": reaction.warnings(),
    }


def _times(weight: float) -> str:
    """How often a corrected step counts: ``once``, ``2 times``, ``1.5 times``."""
    return "once" if weight == 1 else f"{weight:g} times"


def _print_text(data: dict[str, Any], outputs: list[str]) -> None:
    corrections = ""
    if data.get("corrections"):
        corrections = (
            f" and {data['corrections']} corrections ({data['corrected_steps']} corrected steps, "
            f"each counted {_times(data['correction_weight'])})"
        )
    idle = f" ({data['idle_steps']} idle: no pair)" if data["idle_steps"] else ""
    print(
        f"learned from {data['demonstrations']} demonstrations{corrections}: {data['steps']} steps{idle}, "
        f"{data['pairs']} pairs ({', '.join(f'{a} {n}' for a, n in data['actions'].items())})"
    )
    print(data["reaction"]["line"])
    for warning in data["reaction"]["warnings"]:
        print(f"  {warning}")
    if data["skipped"]:
        print(f"skipped {len(data['skipped'])} input(s):")
        for entry in data["skipped"]:
            print(f"  {entry['path']}: {entry['reason']}")
    print(f"propositions ({data['discretization']}):")
    for percept, entry in data["propositions"].items():
        cuts = ", ".join(f"{cut:g}" for cut in entry["cuts"])
        print(f"  {percept}: {len(entry['intervals'])} intervals, cuts at {cuts}")
    for percept in data["unsplit_percepts"]:
        print(f"  {percept}: not split (no cut accepted), no proposition")
    for percept in data.get("left_out_percepts", ()):
        print(f"  {percept}: not discretized (the goals' percepts list leaves it out), no proposition")
    by_action = ", ".join(f"{action} {count}" for action, count in data["modules_by_action"].items())
    print(
        f"network: {data['modules']} competence modules ({by_action}), "
        f"{data['network_propositions']} propositions"
    )
    print("links: " + ", ".join(f"{kind} {count}" for kind, count in data["links"].items()))
    for tree in data["trees"]:
        accuracy = "n/a" if tree["cv_accuracy"] is None else f"{100 * tree['cv_accuracy']:.1f} %"
        name = f" ({tree['resource']})" if tree["resource"] else ""
        print(
            f"tree{name}: {tree['leaves']} leaves, accuracy {accuracy} by {tree['cv_folds']}-fold CV "
            f"grouped by demonstration (min_samples_leaf {tree['min_samples_leaf']}, "
            f"ccp_alpha {tree['ccp_alpha']:.4g})"
        )
    times = ", ".join(f"{stage} {seconds:.3f}" for stage, seconds in data["times_s"].items())
    print(f"time (s): {times}; total {data['total_s']:.3f}")
    print("wrote " + ", ".join(outputs))


def run(args: argparse.Namespace) -> int:
    """Learn a network from bags; see the module docstring for the exit status."""
    from ebn_core.ebn.network_file import save_network
    from ebn_core.learning.tree import save_tree

    try:
        reaction = parse_reaction(args.reaction)
    except ReactionError as error:
        print(f"ebn learn: {error}", file=sys.stderr)
        return EXIT_BAD_INPUT
    if args.rate is not None and (problem := rate_problem(args.rate)) is not None:
        print(f"ebn learn: {problem}", file=sys.stderr)
        return EXIT_BAD_INPUT
    outputs = [Path(args.output)] + ([Path(args.tree_out)] if args.tree_out else [])
    for output in outputs:
        if output.exists() and not args.force:
            return _fail(f"{output} exists; use --force to overwrite it")
    try:
        # a skill or goals file that cannot be used is bad input: one line, status 2, nothing written
        skill_file = None if args.skill in (None, "any") else load_skill(args.skill)
        # the percepts come from the recorded messages through a skill file's extractors: --skill's,
        # else the paper's world's shipped go_to_ball.yaml (the protocol's percepts, bit for bit)
        reading = paper_skill() if skill_file is None else skill_file
        goals = None if args.goals is None else load_goals(args.goals, percept_names=reading.percept_names)
    except (SkillError, GoalsError) as error:
        print(f"ebn learn: {error}", file=sys.stderr)
        return EXIT_BAD_INPUT
    try:
        if goals is None:
            if skill_file is None:
                return _fail("needs --goals, or --skill with a skill file (whose goals are learned)")
            goals = skill_file.goals
        skill = _skill(args, skill_file)
        started = time.perf_counter()
        progress = reading_progress(sys.stderr, quiet=args.quiet)
        read = demonstration_reader(reading)
        demonstrations, skipped = load_demonstrations(args.bags, skill=skill, progress=progress, read=read)
        read_seconds = time.perf_counter() - started
        if not demonstrations:
            for path, reason in skipped:
                print(f"ebn learn: skipped {path}: {reason}", file=sys.stderr)
            return _fail(f"no usable demonstrations in {' '.join(args.bags)}")
        learner = Learner(
            goals,
            discretization=args.discretization,
            method=args.method,
            resources=args.resources,
            overlap=args.overlap,
            effect_threshold=args.effect_threshold,
            seed=args.seed,
            skill=skill_file,
            reaction=reaction,
            rate_hz=args.rate,
        )
        context = MAX_STEPS
        if not reaction.auto:
            try:  # a reaction in seconds beyond the range at this rate: bad input, not a failed fit
                context = reaction.given_steps(learner.rate_of(demonstrations))
            except ReactionError as error:
                print(f"ebn learn: {error}", file=sys.stderr)
                return EXIT_BAD_INPUT
        # a person's stretch of a correction run answers what they saw before taking over: the
        # stretches keep the steps before them that the reaction may reach back to (none at 0)
        folded = fold_corrections(demonstrations, weight=args.correction_weight, context=context)
        if not folded.training:
            return _fail("nothing to learn from: only corrections, and --correction-weight 0")
        result = learner.fit(folded.training)
    except (GoalsError, DiscretizationError, FuzzyError, LearnError, CorrectionError, SkillError) as error:
        return _fail(str(error))
    if args.tree_out and result.tree is None:
        return _fail("--tree-out needs --method tree (the trivial method learns no tree)")
    for output in outputs:
        output.parent.mkdir(parents=True, exist_ok=True)
    # Where it was learned from: the inputs as given, and how many were skipped.
    source = {
        **result.network.source,
        "inputs": [str(bag) for bag in args.bags],
        "skipped": len(skipped),
        "demonstrations": folded.demonstrations,
    }
    if folded.corrections:
        source.update(corrections=folded.corrections, correction_weight=folded.weight)
    save_network(replace(result.network, source=source), outputs[0])
    if args.tree_out and result.tree is not None:
        save_tree(result.tree, outputs[1])
    data = report(result, skipped, read_seconds, folded)
    # a percept the goals' percepts list leaves out is not discretized at all: say so, not "no cut"
    unsplit = data["unsplit_percepts"]
    data["unsplit_percepts"] = [name for name in unsplit if name in goals.percepts]
    data["left_out_percepts"] = [name for name in unsplit if name not in goals.percepts]
    data["outputs"] = [str(output) for output in outputs]
    if args.json:
        print(json.dumps(data, indent=2))
    else:
        _print_text(data, data["outputs"])
    return EXIT_SKIPPED if skipped else 0
