"""``ebn skill check FILE [--bag BAG ...]``: validate a skill file, and a bag against it.

Without a bag it reads and checks the file and prints the skill (percepts with their sources,
derived percepts, step rule, actions, resources, goals). With bags it also checks each bag: the
source topics are there with the declared types, frames match, rates fit the control rate, no
percept is missing; and it prints what each percept reads (missing, min, mean, max). The status is
0 when everything fits, 1 when a bag does not, 2 when the file is bad. ``--live [SECONDS]`` checks
the topics a running robot (or the simulator) publishes the same way, plus their publishers'
types; it needs rclpy, so it lives in the ROS library package, registered through the entry-point
group ``ebn.skill_checks`` (``live``), and this module never imports it.
"""

from __future__ import annotations

import argparse
import functools
import math
import sys
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

from ebn_core.skills.model import EXACT, Skill, SkillError

if TYPE_CHECKING:
    from ebn_core.skills.bag_source import CheckReport

LIVE_CHECKS = "ebn.skill_checks"


def _live_checker() -> Any:
    """The live check a ROS package registers (``ebn.skill_checks``: ``live``), or None."""
    import importlib.metadata

    for entry in importlib.metadata.entry_points(group=LIVE_CHECKS):
        if entry.name == "live":
            return entry.load()
    return None


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``ebn skill``."""
    sub = parser.add_subparsers(dest="action", metavar="ACTION", required=True)
    check = sub.add_parser("check", help="validate a skill file (and bags against it)")
    check.add_argument("skill", metavar="FILE", help="skill file, or a shipped skill's name (go_to_ball)")
    check.add_argument(
        "--bag", action="append", default=[], metavar="BAG", help="a bag to check (repeatable)"
    )
    check.add_argument(
        "--live",
        nargs="?",
        type=float,
        const=3.0,
        default=None,
        metavar="SECONDS",
        help="listen to the live topics for SECONDS (3) and check them (needs ebn_ros)",
    )


def describe(skill: Skill) -> str:
    """The text ``ebn skill check`` prints for a skill."""
    lines = [
        f"skill {skill.name} ({skill.source}): {len(skill.percept_names)} percepts, "
        f"{len(skill.actions)} actions, goals {', '.join(skill.goals.names)}"
    ]
    for percept in skill.percepts:
        extra = [f"frame {percept.frame}"] if percept.frame else []
        extra += [f"{k}={v}" for k, v in percept.parameters.items()]
        if percept.absent is not None:
            extra.append(f"absent {percept.absent:g}")
        note = f" ({', '.join(extra)})" if extra else ""
        source = f"{percept.topic} {percept.message_type} {percept.extractor}"
        lines.append(f"  {percept.name} [{percept.units}] <- {source}{note}")
    for derived in skill.derived:
        lines.append(f"  {derived.name} [{derived.units}] = {derived.operation}({', '.join(derived.inputs)})")
    if skill.step.match == EXACT:
        at = "" if skill.step.rate_hz is None else f" (its world steps at {skill.step.rate_hz:g} Hz)"
        lines.append(f"step: exact header.stamp match{at}")
    else:
        ages = ", ".join(f"{t} {a:g} s" for t, a in skill.step.max_age_s.items())
        default = (
            ""
            if math.isinf(skill.step.default_max_age_s)
            else f", default {skill.step.default_max_age_s:g} s"
        )
        lines.append(f"step: latest at {skill.step.rate_hz:g} Hz, max age {ages or 'none'}{default}")
    lines.append(
        "resources: " + ", ".join(f"{name} {capacity}" for name, capacity in skill.resources.items())
    )
    for action in skill.actions:
        twist = ", ".join(f"{k} {v:g}" for k, v in action.twist.items())
        needs = ", ".join(f"{k} {v}" for k, v in action.resources.items())
        lines.append(f"  action {action.name}: {twist} (needs {needs})")
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    """Run ``ebn skill``."""
    from ebn_core.skills.bag_source import check_bag
    from ebn_core.skills.skill_file import load_skill

    try:
        skill = load_skill(args.skill)
    except SkillError as error:
        print(f"ebn skill check: {error}", file=sys.stderr)
        return 2
    print(describe(skill))
    status = 0
    reports: list[tuple[str, Callable[[], CheckReport]]] = [
        (f"bag {bag}", functools.partial(check_bag, skill, bag)) for bag in args.bag
    ]
    if args.live is not None:
        if not args.live > 0:
            print("ebn skill check: --live: SECONDS must be > 0", file=sys.stderr)
            return 2
        check_live = _live_checker()
        if check_live is None:
            print(
                f"ebn skill check: --live needs ebn_ros (no {LIVE_CHECKS} entry point 'live')",
                file=sys.stderr,
            )
            return 2
        reports.append((f"live topics ({args.live:g} s)", functools.partial(check_live, skill, args.live)))
    for title, make in reports:
        try:
            report = make()
        except SkillError as error:
            print(f"ebn skill check: {error}", file=sys.stderr)
            status = 1
            continue
        print(f"\n{title}: {report.steps} steps")
        for topic in report.topics:
            frames = ", ".join(sorted(topic.frames)) or "-"
            print(f"  {topic.topic}: {topic.messages} messages, {topic.rate_hz:.3g} Hz, frames {frames}")
        for name, units, missing, low, mean, high in report.percepts:
            print(f"  {name} [{units}]: min {low:.6g}, mean {mean:.6g}, max {high:.6g}, missing {missing}")
        for problem in report.problems:
            print(f"ebn skill check: {problem}", file=sys.stderr)
        if not report.ok:
            status = 1
    return status
